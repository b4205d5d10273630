//! Turns a parsed [`GraphDocument`] into a checked [`Graph`], or into every problem at
//! once: unknown kinds, sockets and parameters (with the nearest known name), wrong
//! socket types, doubly-driven or missing inputs, cycles and out-of-range values.

use std::collections::{BTreeMap, BTreeSet};

use super::document::{GraphDocument, NodeDocument, FORMAT_VERSION, OLDEST_VERSION};
use super::error::Diagnostic;
use super::params::{check_value, ParamSet};
use super::spec::{Catalog, NodeSpec};
use super::{locate, nearest, Endpoint, Graph, Link, Node};

/// Collects diagnostics with positions looked up in the source text (when there is one).
struct Report<'a> {
    source: Option<(&'a str, locate::Positions<'a>)>,
    diagnostics: Vec<Diagnostic>,
    /// Nodes an older file's migration added, by the node whose text holds what they
    /// were made from ([`GraphDocument::migrate`]): their problems are that node's.
    written: BTreeMap<String, String>,
}

impl Report<'_> {
    /// The id of the node whose text holds node `id`'s (itself, but for a node a
    /// migration added).
    fn written(&self, id: &str) -> String {
        self.written
            .get(id)
            .cloned()
            .unwrap_or_else(|| id.to_string())
    }

    fn push(&mut self, node: Option<&str>, position: Option<(usize, usize)>, message: String) {
        self.diagnostics.push(Diagnostic {
            position,
            node: node.map(str::to_string),
            message,
        });
    }

    /// The offset `find` gives in the source.
    fn offset<F: Fn(&str) -> Option<usize>>(&self, find: F) -> Option<usize> {
        self.source.as_ref().and_then(|(text, _)| find(text))
    }

    /// The line:column of an offset in the source.
    fn position(&self, offset: Option<usize>) -> Option<(usize, usize)> {
        let (_, positions) = self.source.as_ref()?;
        offset.map(|offset| positions.of(offset))
    }

    /// The line:column of the offset `find` gives in the source.
    fn at<F: Fn(&str) -> Option<usize>>(&self, find: F) -> Option<(usize, usize)> {
        self.position(self.offset(find))
    }
}

/// Checks a document against the node kinds of `catalog`. `source` is the RON text the
/// document came from, used only to give diagnostics a line:column.
pub fn check(
    doc: &GraphDocument,
    catalog: &dyn Catalog,
    source: Option<&str>,
) -> Result<Graph, Vec<Diagnostic>> {
    let mut report = Report {
        source: source.map(|text| (text, locate::Positions::new(text))),
        diagnostics: Vec::new(),
        written: doc.migration_sources().into_iter().collect(),
    };
    if !(OLDEST_VERSION..=FORMAT_VERSION).contains(&doc.version) {
        let pos = report.at(|t| t.find("version"));
        report.push(
            None,
            pos,
            format!(
                "unsupported format version {}: this inkgraph reads version {OLDEST_VERSION} to {FORMAT_VERSION}",
                doc.version
            ),
        );
    } else {
        // A flag newer than the file's version: the file was hand-edited, or written by
        // a build that disagrees about the version.
        let flags: [Flag; 3] = [
            ("muted", 2, |n| n.muted),
            ("collapsed", 3, |n| n.collapsed),
            ("thumbnail_hidden", 3, |n| n.thumbnail_hidden),
        ];
        for (flag, version, set) in flags.into_iter().filter(|f| doc.version < f.1) {
            for (id, _) in doc.nodes.iter().filter(|(_, n)| set(n)) {
                let pos = report.at(|t| locate::node_field(t, id, flag));
                report.push(
                    Some(id),
                    pos,
                    format!("`{flag}` needs format version {version}: write `version: {FORMAT_VERSION}`"),
                );
            }
        }
    }

    // An older file is checked as what it means in this version (its positions are
    // still found: a migration only adds nodes and links, and moves parameters).
    let notes = doc.migration_notes();
    let migrated;
    let doc = if doc.version < FORMAT_VERSION {
        migrated = doc.clone().migrate();
        &migrated
    } else {
        doc
    };

    let nodes = check_nodes(doc, catalog, &mut report);
    let (links, param_links) = check_links(doc, &nodes, &mut report);
    let output = check_output(doc, &nodes, &mut report);

    let graph = Graph {
        meta: doc.meta.clone(),
        nodes,
        links,
        param_links,
        output,
        base_dir: None,
        notes,
    };
    if let Some(cycle) = find_cycle(&graph) {
        let pos = report.at(|t| locate::node(t, &cycle[0]));
        report.push(
            None,
            pos,
            format!("the links form a cycle: {}", cycle.join(" -> ")),
        );
    } else if report.diagnostics.is_empty() {
        check_required_inputs(&graph, &mut report);
    }

    if report.diagnostics.is_empty() {
        Ok(graph)
    } else {
        Err(report.diagnostics)
    }
}

fn check_nodes(
    doc: &GraphDocument,
    catalog: &dyn Catalog,
    report: &mut Report<'_>,
) -> BTreeMap<String, Node> {
    let mut nodes = BTreeMap::new();
    for (id, node_doc) in &doc.nodes {
        if id.is_empty()
            || !id
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            let pos = report.at(|t| locate::node(t, id));
            report.push(
                Some(id),
                pos,
                "node ids may use only letters, digits, `_` and `-`".to_string(),
            );
            continue;
        }
        let Some(spec) = catalog.spec(&node_doc.kind) else {
            let hint = nearest(&node_doc.kind, catalog.kinds().into_iter())
                .map(|n| format!(" (did you mean \"{n}\"?)"))
                .unwrap_or_default();
            let pos = report.at(|t| locate::node_field(t, id, "kind"));
            report.push(
                Some(id),
                pos,
                format!(
                    "unknown node kind \"{}\"{hint}; `inkgraph nodes` lists them",
                    node_doc.kind
                ),
            );
            continue;
        };
        let mut params = ParamSet::defaults(spec.params);
        let written = report.written(id);
        for (name, value) in &node_doc.params {
            let pos = report.at(|t| locate::param(t, &written, name));
            let Some(param_spec) = spec.param(name) else {
                let known: Vec<&str> = spec.params.iter().map(|p| p.name).collect();
                let hint = match (
                    nearest(name, known.iter().copied()),
                    carrier(spec, name, catalog),
                ) {
                    (_, Some(hint)) => hint,
                    (Some(n), None) => format!(" (did you mean \"{n}\"?)"),
                    (None, None) if known.is_empty() => {
                        " (this kind has no parameters)".to_string()
                    }
                    (None, None) => format!(" (known: {})", known.join(", ")),
                };
                report.push(
                    Some(&written),
                    pos,
                    format!(
                        "unknown parameter \"{name}\" for kind \"{}\"{hint}",
                        spec.kind
                    ),
                );
                continue;
            };
            match check_value(param_spec, value) {
                Ok(v) => params.set(name, v),
                Err(why) => {
                    report.push(Some(&written), pos, format!("parameter \"{name}\": {why}"))
                }
            }
        }
        for (name, why) in catalog.check_params(spec.kind, &params) {
            let pos = report.at(|t| locate::param(t, &written, name));
            report.push(Some(&written), pos, format!("parameter \"{name}\": {why}"));
        }
        nodes.insert(
            id.clone(),
            Node {
                id: id.clone(),
                spec,
                params,
                pos: node_doc.pos,
                muted: node_doc.muted,
                collapsed: node_doc.collapsed,
                thumbnail_hidden: node_doc.thumbnail_hidden,
            },
        );
    }
    nodes
}

/// Where a parameter `name` that `spec` lacks belongs when a kind linked to one of its
/// parameter inputs declares it (`tones` on `tam_hatch`: the `tam` node's): the hint
/// for the message.
fn carrier(spec: &NodeSpec, name: &str, catalog: &dyn Catalog) -> Option<String> {
    spec.param_inputs.iter().find_map(|input| {
        let source = catalog
            .kinds()
            .into_iter()
            .filter_map(|k| catalog.spec(k))
            .find(|s| {
                s.param_outputs.iter().any(|o| o.ty == input.ty) && s.param(name).is_some()
            })?;
        Some(format!(
            " (it is a parameter of the \"{}\" node linked to its \"{}\" input: set it there)",
            source.kind, input.name
        ))
    })
}

/// Parses `node.socket` and checks that the node exists (it may have been rejected
/// above, in which case the caller stays quiet to avoid repeating the same problem).
fn parse_endpoint(text: &str) -> Result<Endpoint, String> {
    let (node, socket) = text
        .trim()
        .split_once('.')
        .ok_or_else(|| format!("\"{text}\" is not `node.socket`"))?;
    if node.is_empty() || socket.is_empty() || socket.contains('.') {
        return Err(format!("\"{text}\" is not `node.socket`"));
    }
    Ok(Endpoint {
        node: node.to_string(),
        socket: socket.to_string(),
    })
}

/// The links between frame sockets and those between parameter sockets (the socket
/// type says which: a link joins sockets of one type).
fn check_links(
    doc: &GraphDocument,
    nodes: &BTreeMap<String, Node>,
    report: &mut Report<'_>,
) -> (Vec<Link>, Vec<Link>) {
    let mut links: Vec<Link> = Vec::new();
    let mut param_links: Vec<Link> = Vec::new();
    // The links are written in their order: each is looked for after the one before,
    // so a link written twice is reported at its second place (not at the first one
    // again), and a million links take one pass over the text.
    let mut cursor = report.offset(|t| t.find("links")).unwrap_or(0);
    for text in &doc.links {
        let offset = report.offset(|t| locate::literal(t, text, cursor));
        if let Some(offset) = offset {
            cursor = offset + 1;
        }
        let pos = report.position(offset);
        let Some((from, to)) = text.split_once("->") else {
            report.push(
                None,
                pos,
                format!("link \"{text}\" is not `from_node.socket -> to_node.socket`"),
            );
            continue;
        };
        let (from, to) = match (parse_endpoint(from), parse_endpoint(to)) {
            (Ok(f), Ok(t)) => (f, t),
            (Err(e), _) | (_, Err(e)) => {
                report.push(None, pos, format!("link \"{text}\": {e}"));
                continue;
            }
        };
        let Some(from_ty) = socket_type(&from, nodes, false, doc, report, pos, text) else {
            continue;
        };
        let Some(to_ty) = socket_type(&to, nodes, true, doc, report, pos, text) else {
            continue;
        };
        if from_ty != to_ty {
            report.push(
                Some(&to.node),
                pos,
                format!(
                    "link \"{text}\": wrong socket type: {} is {from_ty} but {} expects {to_ty}",
                    from.socket, to.socket
                ),
            );
            continue;
        }
        let list = match from_ty.carries_params() {
            true => &mut param_links,
            false => &mut links,
        };
        if let Some(other) = list.iter().find(|l| l.to == to) {
            report.push(
                Some(&to.node),
                pos,
                format!(
                    "input \"{}\" is driven twice: by {} and by {}",
                    to.socket, other.from, from
                ),
            );
            continue;
        }
        list.push(Link { from, to });
    }
    (links, param_links)
}

/// The type of a link end, or a diagnostic for an unknown node or socket.
fn socket_type(
    end: &Endpoint,
    nodes: &BTreeMap<String, Node>,
    is_input: bool,
    doc: &GraphDocument,
    report: &mut Report<'_>,
    pos: Option<(usize, usize)>,
    link_text: &str,
) -> Option<super::SocketType> {
    let Some(node) = nodes.get(&end.node) else {
        if !doc.nodes.contains_key(&end.node) {
            let hint = nearest(&end.node, nodes.keys().map(String::as_str))
                .map(|n| format!(" (did you mean \"{n}\"?)"))
                .unwrap_or_default();
            report.push(
                None,
                pos,
                format!("link \"{link_text}\": no node \"{}\"{hint}", end.node),
            );
        }
        return None;
    };
    let what = if is_input { "input" } else { "output" };
    match node.spec.socket(!is_input, &end.socket) {
        Some(s) => Some(s.ty),
        None => {
            let names: Vec<&str> = node.spec.sockets(!is_input).map(|s| s.name).collect();
            let hint = match nearest(&end.socket, names.iter().copied()) {
                Some(n) => format!(" (did you mean \"{n}\"?)"),
                None if names.is_empty() => format!(" (it has no {what}s)"),
                None => format!(" (its {what}s: {})", names.join(", ")),
            };
            report.push(
                Some(&end.node),
                pos,
                format!(
                    "link \"{link_text}\": kind \"{}\" has no {what} socket \"{}\"{hint}",
                    node.spec.kind, end.socket
                ),
            );
            None
        }
    }
}

fn check_output(
    doc: &GraphDocument,
    nodes: &BTreeMap<String, Node>,
    report: &mut Report<'_>,
) -> Endpoint {
    let pos = report.at(|t| t.find("output"));
    let end = match parse_endpoint(&doc.output) {
        Ok(end) => end,
        Err(e) => {
            report.push(None, pos, format!("output: {e}"));
            return Endpoint {
                node: String::new(),
                socket: String::new(),
            };
        }
    };
    if let Some(node) = nodes.get(&end.node) {
        if let Some(socket) = node.spec.param_output(&end.socket) {
            report.push(
                Some(&end.node),
                pos,
                format!(
                    "output: \"{}\" is a {}, which carries node \"{}\"'s parameters, not an \
                     image: output the image of a node it feeds (its outputs: {})",
                    doc.output.trim(),
                    socket.ty,
                    end.node,
                    frame_outputs(node)
                ),
            );
        } else if node.spec.output(&end.socket).is_none() {
            report.push(
                Some(&end.node),
                pos,
                format!(
                    "output: kind \"{}\" has no output socket \"{}\" (its outputs: {})",
                    node.spec.kind,
                    end.socket,
                    frame_outputs(node)
                ),
            );
        }
    } else if !doc.nodes.contains_key(&end.node) {
        let hint = nearest(&end.node, nodes.keys().map(String::as_str))
            .map(|n| format!(" (did you mean \"{n}\"?)"))
            .unwrap_or_default();
        report.push(None, pos, format!("output: no node \"{}\"{hint}", end.node));
    }
    end
}

/// A node's frame outputs, for messages: `a, b`, or `none` for a node whose outputs
/// all carry parameters.
fn frame_outputs(node: &Node) -> String {
    match node.spec.outputs {
        [] => "none".to_string(),
        outputs => outputs
            .iter()
            .map(|s| s.name)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// A cycle as node ids, first repeated at the end, or `None`.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Unseen,
        OnStack,
        Done,
    }
    fn visit<'a>(
        id: &'a str,
        graph: &'a Graph,
        marks: &mut BTreeMap<&'a str, Mark>,
        stack: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        marks.insert(id, Mark::OnStack);
        stack.push(id);
        let links = graph.links.iter().chain(&graph.param_links);
        for link in links.filter(|l| l.from.node == id) {
            let next = link.to.node.as_str();
            match marks.get(next).copied().unwrap_or(Mark::Unseen) {
                Mark::OnStack => {
                    let start = stack.iter().position(|n| *n == next).unwrap_or(0);
                    let mut cycle: Vec<String> =
                        stack[start..].iter().map(|s| s.to_string()).collect();
                    cycle.push(next.to_string());
                    return Some(cycle);
                }
                Mark::Unseen => {
                    if let Some(c) = visit(next, graph, marks, stack) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        marks.insert(id, Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    for id in graph.nodes.keys() {
        if marks.get(id.as_str()).copied().unwrap_or(Mark::Unseen) == Mark::Unseen {
            if let Some(c) = visit(id, graph, &mut marks, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// Required inputs must be connected on every node that feeds the output; a node that
/// is not live may be half-wired (as in an editor session) without failing the render.
/// The nodes whose parameters a live node reads count as live.
fn check_required_inputs(graph: &Graph, report: &mut Report<'_>) {
    let mut live: BTreeSet<String> = graph.live_nodes();
    let carried: Vec<String> = graph
        .param_links
        .iter()
        .filter(|l| live.contains(&l.to.node))
        .map(|l| l.from.node.clone())
        .collect();
    live.extend(carried);
    for id in &live {
        let node = &graph.nodes[id];
        for input in node.spec.sockets(false).filter(|s| !s.optional) {
            let source = match input.ty.carries_params() {
                true => graph.param_source_of(id, input.name),
                false => graph.source_of(id, input.name),
            };
            if source.is_none() {
                let pos = report.at(|t| locate::node(t, id));
                report.push(
                    Some(id),
                    pos,
                    format!(
                        "required input \"{}\" ({}) is not connected: link a {} output to \"{id}.{}\"",
                        input.name, input.ty, input.ty, input.name
                    ),
                );
            }
        }
    }
}

/// A node flag newer than version 1: its name, the version that added it, and whether a
/// node has it set.
type Flag = (&'static str, u32, fn(&NodeDocument) -> bool);
