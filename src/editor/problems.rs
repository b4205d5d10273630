//! What is wrong with the document, as the editor shows it: per node (on the node and
//! over its parameters) and for the graph as a whole (under the preview). Separate
//! because it is derived state, recomputed from the document after every change and
//! read by three panels.

use std::collections::BTreeMap;

use crate::graph::edit::problems;
use crate::graph::{Catalog, GraphDocument};

/// The document's problems, with the messages `inkgraph validate` prints.
#[derive(Default)]
pub(super) struct Problems {
    /// Per node id.
    pub(super) nodes: BTreeMap<String, Vec<String>>,
    /// Not about one node of the document.
    pub(super) graph: Vec<String>,
}

impl Problems {
    /// The problems of `doc`.
    pub(super) fn of(doc: &GraphDocument, catalog: &dyn Catalog) -> Problems {
        let mut out = Problems::default();
        for d in problems(doc, catalog) {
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
