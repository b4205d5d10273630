//! The graph model: the RON document, the node declarations it is checked against, and
//! the checked [`Graph`] the planner consumes.
//!
//! Invariant: this module knows nothing of wgpu, egui or node implementations; it gets
//! the node kinds through the [`Catalog`] trait.

mod carried;
mod check;
mod document;
pub mod edit;
mod error;
mod locate;
mod params;
mod spec;

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

pub use check::check;
pub use document::{
    GraphDocument, Meta, NodeDocument, ParamValue, SyntaxError, ViewFlag, FORMAT_VERSION,
    OLDEST_VERSION,
};
pub use error::{Diagnostic, GraphError};
pub use params::{check_value, default_value, to_document_value, ParamSet, Value};
pub use spec::{quoted_list, Catalog, NodeSpec, ParamSpec, ParamType, SocketSpec, SocketType};

/// A socket of a node instance: `node.socket`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Endpoint {
    /// Node id.
    pub node: String,
    /// Socket name.
    pub socket: String,
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.node, self.socket)
    }
}

/// A checked link from an output socket to an input socket of the same type.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// The output end.
    pub from: Endpoint,
    /// The input end.
    pub to: Endpoint,
}

/// A checked node instance.
#[derive(Clone, Debug)]
pub struct Node {
    /// Stable id.
    pub id: String,
    /// Its kind's declaration.
    pub spec: &'static NodeSpec,
    /// Every parameter, defaults filled in, ranges checked.
    pub params: ParamSet,
    /// Editor position.
    pub pos: (f32, f32),
    /// Muted: the planner bypasses it, passing its first input of the output's type
    /// through (see [`Node::mute_passthrough`]).
    pub muted: bool,
    /// Collapsed in the editor (drawn as its title); nothing else reads it, it is
    /// carried so that a save keeps it.
    pub collapsed: bool,
    /// Its thumbnail hidden in the editor (which then does not render it); carried so
    /// that a save keeps it, as `collapsed` is.
    pub thumbnail_hidden: bool,
}

impl Node {
    /// The (input, output) sockets a muted node passes through: the first output that
    /// has an input of the same type, with the first such input that is connected in
    /// `graph`. `None` when nothing can pass (a scene node has no inputs): then the node
    /// runs although muted, and [`crate::graph::edit`] says so when it is muted.
    pub fn mute_passthrough(&self, graph: &Graph) -> Option<(&'static str, &'static str)> {
        self.spec.outputs.iter().find_map(|out| {
            self.spec
                .inputs
                .iter()
                .find(|i| i.ty == out.ty && graph.source_of(&self.id, i.name).is_some())
                .map(|i| (i.name, out.name))
        })
    }
}

/// A graph whose names, types, ranges and acyclicity have been checked.
#[derive(Clone, Debug)]
pub struct Graph {
    /// Name and description.
    pub meta: Meta,
    /// Node instances by id.
    pub nodes: BTreeMap<String, Node>,
    /// Links between frame sockets, each input driven at most once: the textures the
    /// planner and the runtime see.
    pub links: Vec<Link>,
    /// Links between parameter sockets ([`NodeSpec::param_inputs`]), each input driven
    /// at most once: each carries its producer's parameters to its consumer
    /// ([`Graph::with_params_carried`]), and no texture.
    pub param_links: Vec<Link>,
    /// The socket shown as the image.
    pub output: Endpoint,
    /// The directory of the graph file, against which relative paths in `Path` parameters
    /// (paper textures) resolve; `None` for graphs not read from a file (then relative
    /// paths resolve against the working directory).
    pub base_dir: Option<PathBuf>,
    /// What reading the file changed, one line each, for the reader to pass on as
    /// warnings (an older file's `tam_hatch` given a `tam` node,
    /// [`GraphDocument::migrate`]); empty for a file of this version.
    pub notes: Vec<String>,
}

impl Graph {
    /// The output socket that drives `node.input`, if connected.
    pub fn source_of(&self, node: &str, input: &str) -> Option<&Endpoint> {
        self.links
            .iter()
            .find(|l| l.to.node == node && l.to.socket == input)
            .map(|l| &l.from)
    }

    /// Ids of the nodes the output depends on (the output node included).
    pub fn live_nodes(&self) -> BTreeSet<String> {
        self.live_nodes_from(std::slice::from_ref(&self.output))
    }

    /// Ids of the nodes any of `roots` depends on (the roots' nodes included).
    pub fn live_nodes_from(&self, roots: &[Endpoint]) -> BTreeSet<String> {
        let mut live = BTreeSet::new();
        let mut todo: Vec<String> = roots.iter().map(|r| r.node.clone()).collect();
        while let Some(id) = todo.pop() {
            if self.nodes.contains_key(&id) && live.insert(id.clone()) {
                todo.extend(
                    self.links
                        .iter()
                        .filter(|l| l.to.node == id)
                        .map(|l| l.from.node.clone()),
                );
            }
        }
        live
    }

    /// Sets one parameter from its written form (`--set node.param=value`), checked like
    /// the file's values.
    pub fn set_param(&mut self, node: &str, param: &str, text: &str) -> Result<(), String> {
        let ids: Vec<&str> = self.nodes.keys().map(String::as_str).collect();
        let hint = nearest(node, ids.iter().copied()).map(|n| format!(" (did you mean \"{n}\"?)"));
        let Some(kind) = self.nodes.get(node).map(|n| n.spec) else {
            return Err(format!("no node \"{node}\"{}", hint.unwrap_or_default()));
        };
        let Some(spec) = kind.param(param) else {
            return Err(self.no_such_param(node, kind, param));
        };
        // Bare words are accepted for choices and paths: `--set shadow.filter=pcf3`.
        let value = ron::from_str::<ParamValue>(text)
            .ok()
            .filter(|v| !matches!(v, ParamValue::Text(_)) || text.trim_start().starts_with('"'))
            .unwrap_or_else(|| ParamValue::Text(text.to_string()));
        let value = match (&spec.ty, value) {
            (ParamType::Vec3 { .. }, ParamValue::Text(t)) => {
                parse_list(&t).unwrap_or(ParamValue::Text(t))
            }
            (_, v) => v,
        };
        let checked = check_value(spec, &value).map_err(|e| format!("{node}.{param}: {e}"))?;
        if let Some(n) = self.nodes.get_mut(node) {
            n.params.set(param, checked);
        }
        Ok(())
    }

    /// Why `node` (of `kind`) has no parameter `param`: the nearest name, or the node
    /// a parameter input of it is linked to when `param` is that node's.
    fn no_such_param(&self, node: &str, kind: &NodeSpec, param: &str) -> String {
        let carrier = kind.param_inputs.iter().find_map(|input| {
            let from = self.param_source_of(node, input.name)?;
            let producer = self.nodes.get(&from.node)?;
            producer.spec.param(param).map(|_| (input.name, &from.node))
        });
        if let Some((input, producer)) = carrier {
            return format!(
                "node \"{node}\" ({}) has no parameter \"{param}\": it is a parameter of \"{producer}\", linked to its \"{input}\" input (set {producer}.{param})",
                kind.kind
            );
        }
        let names: Vec<&str> = kind.params.iter().map(|p| p.name).collect();
        let hint = nearest(param, names.iter().copied())
            .map(|x| format!(" (did you mean \"{x}\"?)"))
            .unwrap_or_else(|| format!(" (known: {})", names.join(", ")));
        format!(
            "node \"{node}\" ({}) has no parameter \"{param}\"{hint}",
            kind.kind
        )
    }

    /// The document form of this graph (for saving after an edit).
    pub fn to_document(&self) -> GraphDocument {
        let nodes = self
            .nodes
            .values()
            .map(|n| {
                let params = n
                    .params
                    .iter()
                    .filter(|(name, value)| {
                        n.spec.param(name).map(|s| default_value(&s.ty)) != Some((*value).clone())
                    })
                    .map(|(name, value)| (name.to_string(), to_document_value(value)))
                    .collect();
                (
                    n.id.clone(),
                    NodeDocument {
                        kind: n.spec.kind.to_string(),
                        pos: n.pos,
                        params,
                        muted: n.muted,
                        collapsed: n.collapsed,
                        thumbnail_hidden: n.thumbnail_hidden,
                    },
                )
            })
            .collect();
        GraphDocument {
            version: FORMAT_VERSION,
            meta: self.meta.clone(),
            nodes,
            links: self
                .links
                .iter()
                .chain(&self.param_links)
                .map(|l| format!("{} -> {}", l.from, l.to))
                .collect(),
            output: self.output.to_string(),
        }
    }
}

/// `1,2,3` (as typed on a command line) as a list value.
fn parse_list(text: &str) -> Option<ParamValue> {
    let items: Result<Vec<f64>, _> = text.split(',').map(|s| s.trim().parse::<f64>()).collect();
    items.ok().map(ParamValue::List)
}

/// The known name closest to `name`, if it is close enough to be a likely typo.
pub fn nearest<'a>(name: &str, known: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    known
        .map(|k| (strsim::levenshtein(name, k), k))
        .filter(|(d, k)| *d <= (k.len().max(name.len()) / 3).max(2))
        .min()
        .map(|(_, k)| k)
}

/// Parses and checks graph text; `path` is only used to name the file in errors.
pub fn load_str(text: &str, path: &Path, catalog: &dyn Catalog) -> Result<Graph, GraphError> {
    if text.trim().is_empty() {
        return Err(GraphError::Syntax {
            path: path.to_path_buf(),
            line: 1,
            column: 1,
            message: format!("the file is empty: expected a graph `(version: {FORMAT_VERSION}, nodes: {{ ... }}, links: [ ... ], output: \"node.socket\")`"),
        });
    }
    let doc = GraphDocument::from_ron(text).map_err(|e| GraphError::Syntax {
        path: path.to_path_buf(),
        line: e.line,
        column: e.column,
        message: e.message,
    })?;
    check(&doc, catalog, Some(text)).map_err(|mut diagnostics| {
        // In the order a reader meets them in the file; problems without a place
        // (whole-graph ones) after those that have one. The sort is stable, so
        // problems at the same place keep the checker's order.
        diagnostics.sort_by_key(|d| d.position.unwrap_or((usize::MAX, usize::MAX)));
        GraphError::Invalid {
            path: path.to_path_buf(),
            diagnostics,
        }
    })
}

/// The largest graph file read: a look is a few KiB; the cap keeps a wrong path (a
/// disk image, a device) from being read whole, with room for generated graphs.
pub const MAX_GRAPH_FILE_BYTES: u64 = 64 << 20;

/// Reads, parses and checks a graph file (a regular file of at most
/// [`MAX_GRAPH_FILE_BYTES`]: a FIFO or `/dev/stdin` is refused, not waited on); the
/// graph's [`Graph::base_dir`] is the file's directory.
pub fn load_file(path: &Path, catalog: &dyn Catalog) -> Result<Graph, GraphError> {
    let bytes =
        crate::untrusted::read_file(path, MAX_GRAPH_FILE_BYTES).map_err(|e| GraphError::Read {
            path: path.to_path_buf(),
            // The OS's words for the common case, as every other tool says it.
            reason: match e {
                crate::untrusted::ReadError::NotFound => "No such file or directory".to_owned(),
                other => other.to_string(),
            },
        })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let valid = std::str::from_utf8(&e.as_bytes()[..offset]).unwrap_or_default();
        let (line, column) = locate::line_column(valid, offset);
        GraphError::NotText {
            path: path.to_path_buf(),
            line,
            column,
            offset,
        }
    })?;
    let mut graph = load_str(&text, path, catalog)?;
    graph.base_dir = Some(
        path.parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf(),
    );
    Ok(graph)
}
