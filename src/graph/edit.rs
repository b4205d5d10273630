//! Edits as values: every change the editor makes to a graph document (add or remove a
//! node, connect, disconnect, set a parameter, set the output, move, mute) is an
//! [`Edit`] applied through [`Edit::apply`], which refuses what cannot be (a wrong-typed
//! link, a cycle, an out-of-range value) with the reason, and otherwise returns the
//! diagnostics the edit causes and its exact inverse. Undo/redo is then a stack of edits
//! ([`History`]); a slider drag coalesces into one step.
//!
//! Edits work on the [`GraphDocument`], not on the checked graph: an editor must be able
//! to hold (and show) a graph with problems, half-wired nodes included. Plain data: no
//! egui, no wgpu.

use std::collections::{BTreeMap, BTreeSet};

use super::document::{GraphDocument, NodeDocument, ViewFlag, FORMAT_VERSION};
use super::error::Diagnostic;
use super::params::{check_value, default_value, to_document_value, Value};
use super::spec::{Catalog, NodeSpec, SocketType};
use super::{check, Endpoint};

/// One change to a graph document.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Adds a node under a new id.
    AddNode {
        /// The new id (letters, digits, `_`, `-`).
        id: String,
        /// Its kind, position, parameters and mute flag.
        node: NodeDocument,
    },
    /// Removes a node and every wire touching it.
    RemoveNode {
        /// The node.
        id: String,
    },
    /// Wires an output socket to an input socket of the same type. An input never has
    /// two wires: connecting replaces the input's current wire.
    Connect {
        /// The output end.
        from: Endpoint,
        /// The input end.
        to: Endpoint,
    },
    /// Removes the wire into an input.
    Disconnect {
        /// The input end.
        to: Endpoint,
    },
    /// Sets a parameter to a typed value inside its declared range (a value equal to the
    /// default is removed from the file, as a save would).
    SetParam {
        /// The node.
        node: String,
        /// The parameter name.
        param: String,
        /// The new value.
        value: Value,
    },
    /// Chooses the socket whose texture is the image.
    SetOutput {
        /// An existing output socket.
        output: Endpoint,
    },
    /// Moves a node in the editor.
    Move {
        /// The node.
        node: String,
        /// Its new top-left corner.
        pos: (f32, f32),
    },
    /// Mutes (bypasses) or unmutes a node.
    SetMuted {
        /// The node.
        node: String,
        /// The new flag.
        muted: bool,
    },
    /// Sets or clears a flag of how the editor draws a node: collapsed to its title (its
    /// wires stay), its thumbnail hidden.
    SetViewFlag {
        /// The node.
        node: String,
        /// Which flag.
        flag: ViewFlag,
        /// Its new value.
        on: bool,
    },
    /// Several edits as one step (paste, duplicate, remove a selection). All or none:
    /// when one is refused, those before it are undone.
    Batch(Vec<Edit>),
    /// Restores the wire list exactly as it was (the inverse of wiring edits, so undo
    /// gives back the same bytes, wire order included).
    RestoreLinks(Vec<String>),
    /// Restores the output text exactly as it was (the inverse of [`Edit::SetOutput`]).
    RestoreOutput(String),
}

/// An edit that was applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Applied {
    /// The edit that undoes it.
    pub inverse: Edit,
    /// Problems the graph has after the edit that it did not have before, plus notes the
    /// edit itself raises (a muted node with nothing to pass through).
    pub diagnostics: Vec<Diagnostic>,
}

/// Why an edit was refused; the document is unchanged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EditError {
    /// No node with this id.
    #[error("no node \"{0}\"")]
    NoNode(String),
    /// The id is taken or not a valid id.
    #[error("cannot add node \"{id}\": {why}")]
    BadId {
        /// The id.
        id: String,
        /// What is wrong with it.
        why: String,
    },
    /// The kind is not in the catalog (or the node's kind is unknown, so its sockets and
    /// parameters are too).
    #[error("unknown node kind \"{0}\"")]
    UnknownKind(String),
    /// The node has no such socket.
    #[error("kind \"{kind}\" has no {direction} socket \"{socket}\"")]
    NoSocket {
        /// The node's kind.
        kind: String,
        /// `input` or `output`.
        direction: &'static str,
        /// The socket asked for.
        socket: String,
    },
    /// The two ends carry different types.
    #[error("{from} is {from_ty} but {to} expects {to_ty}")]
    WrongType {
        /// The output end.
        from: Endpoint,
        /// Its type.
        from_ty: SocketType,
        /// The input end.
        to: Endpoint,
        /// Its type.
        to_ty: SocketType,
    },
    /// The wire would close a loop.
    #[error("a wire {from} -> {to} would make a cycle: {}", path.join(" -> "))]
    Cycle {
        /// The output end.
        from: Endpoint,
        /// The input end.
        to: Endpoint,
        /// The loop, first node repeated at the end.
        path: Vec<String>,
    },
    /// Nothing is wired into this input.
    #[error("input {0} has no wire")]
    NotConnected(Endpoint),
    /// The node's kind has no such parameter.
    #[error("kind \"{kind}\" has no parameter \"{param}\"")]
    NoParam {
        /// The node's kind.
        kind: String,
        /// The parameter asked for.
        param: String,
    },
    /// The value has the wrong type or is out of range.
    #[error("{node}.{param}: {why}")]
    BadValue {
        /// The node.
        node: String,
        /// The parameter.
        param: String,
        /// What was expected.
        why: String,
    },
}

impl Edit {
    /// Applies the edit to `doc`, or refuses it leaving `doc` unchanged.
    pub fn apply(
        &self,
        doc: &mut GraphDocument,
        catalog: &dyn Catalog,
    ) -> Result<Applied, EditError> {
        let before = problems(doc, catalog);
        let (inverse, mut notes) = self.apply_inner(doc, catalog)?;
        let after = problems(doc, catalog);
        let mut diagnostics: Vec<Diagnostic> =
            after.into_iter().filter(|d| !before.contains(d)).collect();
        diagnostics.append(&mut notes);
        Ok(Applied {
            inverse,
            diagnostics,
        })
    }

    /// Applies the edit, returning its inverse and the notes it raises itself (the
    /// diagnostics [`Edit::apply`] adds are the graph's); `doc` is unchanged on error.
    fn apply_inner(
        &self,
        doc: &mut GraphDocument,
        catalog: &dyn Catalog,
    ) -> Result<(Edit, Vec<Diagnostic>), EditError> {
        let inverse = match self {
            Edit::AddNode { id, node } => add_node(doc, catalog, id, node)?,
            Edit::RemoveNode { id } => remove_node(doc, id)?,
            Edit::Connect { from, to } => connect(doc, catalog, from, to)?,
            Edit::Disconnect { to } => disconnect(doc, to)?,
            Edit::SetParam { node, param, value } => set_param(doc, catalog, node, param, value)?,
            Edit::SetOutput { output } => {
                socket_type(doc, catalog, output, false)?;
                let old = std::mem::replace(&mut doc.output, output.to_string());
                Edit::RestoreOutput(old)
            }
            Edit::Move { node, pos } => move_node(doc, node, *pos)?,
            Edit::SetMuted { node, muted } => return set_muted(doc, catalog, node, *muted),
            Edit::SetViewFlag { node, flag, on } => {
                let n = doc
                    .nodes
                    .get_mut(node)
                    .ok_or_else(|| EditError::NoNode(node.to_owned()))?;
                Edit::SetViewFlag {
                    node: node.to_owned(),
                    flag: *flag,
                    on: std::mem::replace(flag.of(n), *on),
                }
            }
            Edit::Batch(edits) => return apply_batch(doc, catalog, edits),
            Edit::RestoreLinks(links) => {
                let old = std::mem::replace(&mut doc.links, links.clone());
                Edit::RestoreLinks(old)
            }
            Edit::RestoreOutput(text) => {
                let old = std::mem::replace(&mut doc.output, text.clone());
                Edit::RestoreOutput(old)
            }
        };
        Ok((inverse, Vec::new()))
    }

    /// For coalescing: two edits with the same key change the same value (a drag of one
    /// slider, a drag of one node or of the same selected nodes together), so consecutive
    /// ones merge into one undo step.
    pub fn coalesce_key(&self) -> Option<String> {
        match self {
            Edit::SetParam { node, param, .. } => Some(format!("param {node}.{param}")),
            Edit::Move { node, .. } => Some(format!("move {node}")),
            Edit::Batch(edits) if edits.iter().all(|e| matches!(e, Edit::Move { .. })) => {
                let keys: Option<Vec<String>> = edits.iter().map(Edit::coalesce_key).collect();
                keys.map(|k| k.join(" "))
            }
            _ => None,
        }
    }
}

// The edits that need more than a line, one function each: each checks everything
// before it changes `doc`, and returns the edit that undoes it.

/// [`Edit::AddNode`]: the id must be free and valid, and the kind known.
fn add_node(
    doc: &mut GraphDocument,
    catalog: &dyn Catalog,
    id: &str,
    node: &NodeDocument,
) -> Result<Edit, EditError> {
    if doc.nodes.contains_key(id) {
        return Err(EditError::BadId {
            id: id.to_owned(),
            why: "the id is taken".to_string(),
        });
    }
    if !valid_id(id) {
        return Err(EditError::BadId {
            id: id.to_owned(),
            why: "ids may use only letters, digits, `_` and `-`".to_string(),
        });
    }
    if catalog.spec(&node.kind).is_none() {
        return Err(EditError::UnknownKind(node.kind.clone()));
    }
    doc.nodes.insert(id.to_owned(), node.clone());
    Ok(Edit::RemoveNode { id: id.to_owned() })
}

/// [`Edit::RemoveNode`], with every wire touching the node; the inverse puts the node
/// back and the wire list as it was.
fn remove_node(doc: &mut GraphDocument, id: &str) -> Result<Edit, EditError> {
    let node = doc
        .nodes
        .remove(id)
        .ok_or_else(|| EditError::NoNode(id.to_owned()))?;
    let old_links = doc.links.clone();
    doc.links
        .retain(|l| parse_link(l).is_none_or(|(f, t)| f.node != id && t.node != id));
    Ok(Edit::Batch(vec![
        Edit::AddNode {
            id: id.to_owned(),
            node,
        },
        Edit::RestoreLinks(old_links),
    ]))
}

/// [`Edit::Connect`]: both sockets must exist with one type, and the wire must not
/// close a loop. It replaces the input's wire in its place in the list (a diff shows
/// one line), or is added at the end.
fn connect(
    doc: &mut GraphDocument,
    catalog: &dyn Catalog,
    from: &Endpoint,
    to: &Endpoint,
) -> Result<Edit, EditError> {
    let from_ty = socket_type(doc, catalog, from, false)?;
    let to_ty = socket_type(doc, catalog, to, true)?;
    if from_ty != to_ty {
        return Err(EditError::WrongType {
            from: from.clone(),
            from_ty,
            to: to.clone(),
            to_ty,
        });
    }
    if let Some(path) = path_between(doc, &to.node, &from.node) {
        let mut cycle = path;
        cycle.push(to.node.clone());
        return Err(EditError::Cycle {
            from: from.clone(),
            to: to.clone(),
            path: cycle,
        });
    }
    let old_links = doc.links.clone();
    let text = format!("{from} -> {to}");
    match wire_into(doc, to) {
        Some(i) => doc.links[i] = text,
        None => doc.links.push(text),
    }
    Ok(Edit::RestoreLinks(old_links))
}

/// [`Edit::Disconnect`]: the input must have a wire.
fn disconnect(doc: &mut GraphDocument, to: &Endpoint) -> Result<Edit, EditError> {
    let i = wire_into(doc, to).ok_or_else(|| EditError::NotConnected(to.clone()))?;
    let old_links = doc.links.clone();
    doc.links.remove(i);
    Ok(Edit::RestoreLinks(old_links))
}

/// Where in the wire list the wire into `to` is.
fn wire_into(doc: &GraphDocument, to: &Endpoint) -> Option<usize> {
    doc.links
        .iter()
        .position(|l| parse_link(l).is_some_and(|(_, t)| t == *to))
}

/// [`Edit::SetParam`]: the kind must have the parameter and the value must fit it. A
/// value equal to the default is removed from the file, as a save would.
fn set_param(
    doc: &mut GraphDocument,
    catalog: &dyn Catalog,
    node: &str,
    param: &str,
    value: &Value,
) -> Result<Edit, EditError> {
    let spec = node_spec(doc, catalog, node)?;
    let pspec = spec.param(param).ok_or_else(|| EditError::NoParam {
        kind: spec.kind.to_string(),
        param: param.to_owned(),
    })?;
    let written = to_document_value(value);
    check_value(pspec, &written).map_err(|why| EditError::BadValue {
        node: node.to_owned(),
        param: param.to_owned(),
        why,
    })?;
    let params = &mut doc.nodes.get_mut(node).expect("checked above").params;
    let old = params.get(param).cloned();
    let old_value = old
        .as_ref()
        .and_then(|v| check_value(pspec, v).ok())
        .unwrap_or_else(|| default_value(&pspec.ty));
    if *value == default_value(&pspec.ty) {
        params.remove(param);
    } else {
        params.insert(param.to_owned(), written);
    }
    // An old value the file wrote in another form (`1` for `1.0`) is restored in
    // canonical form; a save writes that form anyway.
    Ok(Edit::SetParam {
        node: node.to_owned(),
        param: param.to_owned(),
        value: old_value,
    })
}

/// [`Edit::Move`].
fn move_node(doc: &mut GraphDocument, node: &str, pos: (f32, f32)) -> Result<Edit, EditError> {
    let n = doc
        .nodes
        .get_mut(node)
        .ok_or_else(|| EditError::NoNode(node.to_owned()))?;
    let old = std::mem::replace(&mut n.pos, pos);
    Ok(Edit::Move {
        node: node.to_owned(),
        pos: old,
    })
}

/// [`Edit::SetMuted`], with a note when a muted node has nothing to pass through (it
/// then still runs).
fn set_muted(
    doc: &mut GraphDocument,
    catalog: &dyn Catalog,
    node: &str,
    muted: bool,
) -> Result<(Edit, Vec<Diagnostic>), EditError> {
    let n = doc
        .nodes
        .get_mut(node)
        .ok_or_else(|| EditError::NoNode(node.to_owned()))?;
    let old = std::mem::replace(&mut n.muted, muted);
    let mut notes = Vec::new();
    if muted && mute_passthrough(doc, catalog, node).is_none() {
        notes.push(Diagnostic {
            position: None,
            node: Some(node.to_owned()),
            message: "muted, but no wired input has the type of an output: \
                      the node still runs"
                .to_string(),
        });
    }
    Ok((
        Edit::SetMuted {
            node: node.to_owned(),
            muted: old,
        },
        notes,
    ))
}

/// [`Edit::Batch`]: the edits in order, all or none. When one is refused, the inverses
/// of those before it are applied, last first, and its error returned; the inverse of
/// the whole is theirs in reverse order.
fn apply_batch(
    doc: &mut GraphDocument,
    catalog: &dyn Catalog,
    edits: &[Edit],
) -> Result<(Edit, Vec<Diagnostic>), EditError> {
    let mut inverses = Vec::with_capacity(edits.len());
    let mut notes = Vec::new();
    for edit in edits {
        match edit.apply_inner(doc, catalog) {
            Ok((inverse, mut n)) => {
                inverses.push(inverse);
                notes.append(&mut n);
            }
            Err(e) => {
                for inverse in inverses.iter().rev() {
                    inverse
                        .apply_inner(doc, catalog)
                        .expect("the inverse of an applied edit applies");
                }
                return Err(e);
            }
        }
    }
    inverses.reverse();
    Ok((Edit::Batch(inverses), notes))
}

/// Every problem of the document as `inkgraph validate` reports it (without positions:
/// an edited document has no text yet).
pub fn problems(doc: &GraphDocument, catalog: &dyn Catalog) -> Vec<Diagnostic> {
    match check(doc, catalog, None) {
        Ok(_) => Vec::new(),
        Err(diagnostics) => diagnostics,
    }
}

/// The canonical text of a document: what `load → to_document → to_ron` (the CLI's round
/// trip) gives, in the current format version. A document with problems is written as
/// it is, at the current version, so that a save never loses work.
pub fn canonical_ron(doc: &GraphDocument, catalog: &dyn Catalog) -> String {
    match check(doc, catalog, None) {
        Ok(graph) => graph.to_document().to_ron(),
        Err(_) => {
            let mut doc = doc.clone();
            doc.version = FORMAT_VERSION;
            doc.to_ron()
        }
    }
}

/// `from.socket -> to.socket` as two endpoints, if it has that shape.
pub fn parse_link(text: &str) -> Option<(Endpoint, Endpoint)> {
    let (from, to) = text.split_once("->")?;
    Some((parse_endpoint(from)?, parse_endpoint(to)?))
}

/// `node.socket` as an endpoint, if it has that shape.
pub fn parse_endpoint(text: &str) -> Option<Endpoint> {
    let (node, socket) = text.trim().split_once('.')?;
    (!node.is_empty() && !socket.is_empty() && !socket.contains('.')).then(|| Endpoint {
        node: node.to_string(),
        socket: socket.to_string(),
    })
}

/// A free id for a new node of `kind`: the kind itself, else `kind_2`, `kind_3`, ….
pub fn fresh_id(doc: &GraphDocument, kind: &str) -> String {
    if !doc.nodes.contains_key(kind) {
        return kind.to_string();
    }
    (2..)
        .map(|i| format!("{kind}_{i}"))
        .find(|id| !doc.nodes.contains_key(id))
        .expect("some suffix is free")
}

/// The (input, output) a muted node passes through (see [`super::Node::mute_passthrough`]),
/// on the document.
pub fn mute_passthrough(
    doc: &GraphDocument,
    catalog: &dyn Catalog,
    node: &str,
) -> Option<(&'static str, &'static str)> {
    let spec = catalog.spec(&doc.nodes.get(node)?.kind)?;
    let wired: BTreeSet<String> = doc
        .links
        .iter()
        .filter_map(|l| parse_link(l))
        .filter(|(_, t)| t.node == node)
        .map(|(_, t)| t.socket)
        .collect();
    spec.outputs.iter().find_map(|out| {
        spec.inputs
            .iter()
            .find(|i| i.ty == out.ty && wired.contains(i.name))
            .map(|i| (i.name, out.name))
    })
}

/// The nodes `ids` with the wires among them, as a document (the clipboard's RON text:
/// a selection pasted into a chat can be pasted back).
pub fn fragment(doc: &GraphDocument, ids: &BTreeSet<String>) -> GraphDocument {
    GraphDocument {
        version: FORMAT_VERSION,
        meta: Default::default(),
        nodes: doc
            .nodes
            .iter()
            .filter(|(id, _)| ids.contains(*id))
            .map(|(id, n)| (id.clone(), n.clone()))
            .collect(),
        links: doc
            .links
            .iter()
            .filter(|l| {
                parse_link(l).is_some_and(|(f, t)| ids.contains(&f.node) && ids.contains(&t.node))
            })
            .cloned()
            .collect(),
        output: String::new(),
    }
}

/// The edit that pastes `fragment` into `doc`: every node under a fresh id, moved so the
/// fragment's top-left node lands at `at`, with its inner wires. Returns the edit and the
/// new ids (to select them).
pub fn paste(doc: &GraphDocument, fragment: &GraphDocument, at: (f32, f32)) -> (Edit, Vec<String>) {
    let min = fragment.nodes.values().fold((f32::MAX, f32::MAX), |m, n| {
        (m.0.min(n.pos.0), m.1.min(n.pos.1))
    });
    let mut taken = doc.clone();
    let mut renamed: BTreeMap<&str, String> = BTreeMap::new();
    let mut edits = Vec::new();
    for (id, node) in &fragment.nodes {
        let new_id = fresh_id(
            &taken,
            id.trim_end_matches(|c: char| c.is_ascii_digit() || c == '_'),
        );
        let mut node = node.clone();
        node.pos = (node.pos.0 - min.0 + at.0, node.pos.1 - min.1 + at.1);
        taken.nodes.insert(new_id.clone(), node.clone());
        renamed.insert(id, new_id.clone());
        edits.push(Edit::AddNode { id: new_id, node });
    }
    for (from, to) in fragment.links.iter().filter_map(|l| parse_link(l)) {
        if let (Some(f), Some(t)) = (
            renamed.get(from.node.as_str()),
            renamed.get(to.node.as_str()),
        ) {
            edits.push(Edit::Connect {
                from: Endpoint {
                    node: f.clone(),
                    socket: from.socket,
                },
                to: Endpoint {
                    node: t.clone(),
                    socket: to.socket,
                },
            });
        }
    }
    (Edit::Batch(edits), renamed.into_values().collect())
}

fn valid_id(id: &str) -> bool {
    !id.is_empty()
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn node_spec(
    doc: &GraphDocument,
    catalog: &dyn Catalog,
    id: &str,
) -> Result<&'static NodeSpec, EditError> {
    let node = doc
        .nodes
        .get(id)
        .ok_or_else(|| EditError::NoNode(id.to_string()))?;
    catalog
        .spec(&node.kind)
        .ok_or_else(|| EditError::UnknownKind(node.kind.clone()))
}

fn socket_type(
    doc: &GraphDocument,
    catalog: &dyn Catalog,
    end: &Endpoint,
    is_input: bool,
) -> Result<SocketType, EditError> {
    let spec = node_spec(doc, catalog, &end.node)?;
    let direction = if is_input { "input" } else { "output" };
    spec.socket(!is_input, &end.socket)
        .map(|s| s.ty)
        .ok_or_else(|| EditError::NoSocket {
            kind: spec.kind.to_string(),
            direction,
            socket: end.socket.clone(),
        })
}

/// A path of wires from node `from` down to node `to` (both included), if any.
fn path_between(doc: &GraphDocument, from: &str, to: &str) -> Option<Vec<String>> {
    let edges: Vec<(Endpoint, Endpoint)> = doc.links.iter().filter_map(|l| parse_link(l)).collect();
    let mut previous: BTreeMap<String, String> = BTreeMap::new();
    let mut todo = vec![from.to_string()];
    let mut seen = BTreeSet::from([from.to_string()]);
    while let Some(id) = todo.pop() {
        if id == to {
            let mut path = vec![id.clone()];
            let mut at = id;
            while let Some(p) = previous.get(&at) {
                path.push(p.clone());
                at = p.clone();
            }
            path.reverse();
            return Some(path);
        }
        for (_, t) in edges.iter().filter(|(f, _)| f.node == id) {
            if seen.insert(t.node.clone()) {
                previous.insert(t.node.clone(), id.clone());
                todo.push(t.node.clone());
            }
        }
    }
    None
}

/// Undo and redo stacks of edits. Each step keeps the edit that redoes it and the one
/// that undoes it; consecutive edits with the same [`Edit::coalesce_key`] while a drag is
/// open merge into one step (the undo of the first, the redo of the last).
#[derive(Debug, Default)]
pub struct History {
    undo: Vec<Step>,
    redo: Vec<Step>,
    /// The coalesce key of the open drag, if one is open.
    open: Option<String>,
}

#[derive(Debug)]
struct Step {
    redo: Edit,
    undo: Edit,
}

impl History {
    /// Applies `edit` and records it. `dragging` says the edit is part of a continuous
    /// gesture (a slider or node drag): it merges with the previous step of the same key
    /// until [`History::end_drag`].
    pub fn apply(
        &mut self,
        edit: Edit,
        dragging: bool,
        doc: &mut GraphDocument,
        catalog: &dyn Catalog,
    ) -> Result<Vec<Diagnostic>, EditError> {
        let applied = edit.apply(doc, catalog)?;
        let key = edit.coalesce_key();
        let merge = dragging && key.is_some() && self.open == key && !self.undo.is_empty();
        if merge {
            self.undo.last_mut().expect("checked non-empty").redo = edit;
        } else {
            self.undo.push(Step {
                redo: edit,
                undo: applied.inverse,
            });
        }
        self.open = if dragging { key } else { None };
        self.redo.clear();
        Ok(applied.diagnostics)
    }

    /// Ends the current drag: the next edit starts a new step.
    pub fn end_drag(&mut self) {
        self.open = None;
    }

    /// Undoes the last step; `false` when there is none.
    pub fn undo(&mut self, doc: &mut GraphDocument, catalog: &dyn Catalog) -> bool {
        self.open = None;
        let Some(step) = self.undo.pop() else {
            return false;
        };
        step.undo
            .apply(doc, catalog)
            .expect("an undo edit applies to the document it was made on");
        self.redo.push(step);
        true
    }

    /// Redoes the last undone step; `false` when there is none.
    pub fn redo(&mut self, doc: &mut GraphDocument, catalog: &dyn Catalog) -> bool {
        self.open = None;
        let Some(step) = self.redo.pop() else {
            return false;
        };
        step.redo
            .apply(doc, catalog)
            .expect("a redo edit applies to the document it was undone on");
        self.undo.push(step);
        true
    }

    /// Whether there is something to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Forgets every step (a new file was opened).
    pub fn clear(&mut self) {
        *self = History::default();
    }
}

#[cfg(test)]
mod tests;
