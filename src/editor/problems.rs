//! What is wrong with the document, as the editor shows it: per node (on the node and
//! over its parameters) and for the graph as a whole (under the preview). Separate
//! because it is derived state, recomputed from the document after every change and
//! read by three panels; and what of the document still renders despite them.

use std::collections::{BTreeMap, BTreeSet};

use crate::graph::edit::{parse_link, problems};
use crate::graph::{Catalog, GraphDocument};

/// The document's problems, with the messages `inkgraph validate` prints.
#[derive(Default)]
pub(super) struct Problems {
    /// Per node id.
    pub(super) nodes: BTreeMap<String, Vec<String>>,
    /// Not about one node of the document.
    pub(super) graph: Vec<String>,
    /// Every problem as a line of `inkgraph validate` (and of the status bar).
    pub(super) texts: BTreeSet<String>,
}

impl Problems {
    /// The problems of `doc`.
    pub(super) fn of(doc: &GraphDocument, catalog: &dyn Catalog) -> Problems {
        let mut out = Problems::default();
        for d in problems(doc, catalog) {
            out.texts.insert(d.to_string());
            match &d.node {
                Some(node) if doc.nodes.contains_key(node) => out
                    .nodes
                    .entry(node.clone())
                    .or_default()
                    .push(d.message.clone()),
                _ => out.graph.push(d.to_string()),
            }
        }
        out
    }

    /// Whether there is any.
    pub(super) fn any(&self) -> bool {
        !self.nodes.is_empty() || !self.graph.is_empty()
    }
}

/// `doc` less the `broken` nodes, every node they feed (directly or through others) and
/// the links that touch them: what still renders when no broken node reaches the
/// output, so that a stray node with an unknown kind or a missing input does not hold
/// up the preview, as the planner culls what does not reach the output.
pub(super) fn without_broken(
    doc: &GraphDocument,
    broken: impl IntoIterator<Item = String>,
) -> GraphDocument {
    let links: Vec<_> = doc.links.iter().filter_map(|l| parse_link(l)).collect();
    let mut gone: BTreeSet<String> = broken.into_iter().collect();
    let mut grown = true;
    while grown {
        grown = false;
        for (from, to) in &links {
            if gone.contains(&from.node) && !gone.contains(&to.node) {
                gone.insert(to.node.clone());
                grown = true;
            }
        }
    }
    let mut kept = doc.clone();
    kept.nodes.retain(|id, _| !gone.contains(id));
    kept.links.retain(|l| {
        parse_link(l)
            .is_some_and(|(from, to)| !gone.contains(&from.node) && !gone.contains(&to.node))
    });
    kept
}
