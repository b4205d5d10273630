//! Parameter sockets: what a link between a parameter output and a parameter input
//! (`tam.map -> tam_hatch.map`, [`super::NodeSpec::param_inputs`]) means. It carries the
//! producer's parameters, not a texture: [`Graph::with_params_carried`] is the graph a
//! frame runs, each consumer holding its producers' parameters beside its own.
//!
//! Why parameters and not a texture: a tonal art map is not frame-sized and depends on
//! nothing of the frame, so it has no place in the planner's textures or the pool, and
//! the node that binds it already keeps it as a texture of its own across frames. With
//! the parameters carried, the planner, fusion and the runtime run the consumer as
//! before (its pass, its uniform, its kept texture, its cache key, which hashes its
//! parameters and so the carried ones), and the producer has no pass: the planner says
//! `folded` while a running node reads it, `culled` otherwise.

use super::{Graph, Link};

impl Graph {
    /// The graph with every parameter link applied: each consumer's parameters with its
    /// producer's after them ([`super::ParamSet::with_carried`]); `None` when there is
    /// no parameter link (the graph runs as it is). The consumer's own names win, so a
    /// kind never takes a carried value for one of its own.
    pub fn with_params_carried(&self) -> Option<Graph> {
        if self.param_links.is_empty() {
            return None;
        }
        let mut carried = self.clone();
        for Link { from, to } in &self.param_links {
            let (Some(producer), Some(consumer)) =
                (self.nodes.get(&from.node), carried.nodes.get_mut(&to.node))
            else {
                continue;
            };
            consumer.params = consumer.params.with_carried(&producer.params);
        }
        Some(carried)
    }

    /// The node whose parameters `node.input`, a parameter input, carries, if linked.
    pub fn param_source_of(&self, node: &str, input: &str) -> Option<&super::Endpoint> {
        self.param_links
            .iter()
            .find(|l| l.to.node == node && l.to.socket == input)
            .map(|l| &l.from)
    }
}
