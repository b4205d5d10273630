//! A parameter socket shown (the editor's thumbnail and preview of a `tam` node): it
//! carries its node's parameters, not a texture of the frame, so there is no frame to
//! render; its kind draws what they make on the CPU ([`NodeKind::picture`](super::NodeKind::picture)),
//! which becomes a display texture like any socket's.

use crate::graph::{Endpoint, Graph};
use crate::plan::PlanError;

use super::display::DisplayTexture;
use super::renderer::Renderer;
use super::RuntimeError;

impl Renderer {
    /// The display texture of `socket`, a parameter output of `graph`
    /// ([`crate::graph::NodeSpec::param_outputs`]): its kind's picture of the node's
    /// parameters, images read from the graph's folder as confined. An error names the
    /// node: a kind with nothing to show says so, never a blank texture.
    pub fn picture(
        &mut self,
        graph: &Graph,
        socket: &Endpoint,
    ) -> Result<DisplayTexture, RuntimeError> {
        let node = graph
            .nodes
            .get(&socket.node)
            .filter(|n| n.spec.socket(true, &socket.socket).is_some())
            .ok_or_else(|| PlanError::UnknownRoot(socket.to_string()))?;
        let failed = |message: String| RuntimeError::Texture {
            node: node.id.clone(),
            message,
        };
        if node.spec.output(&socket.socket).is_some() {
            return Err(failed(format!(
                "{socket} is an image of the frame, not a parameter socket: render it"
            )));
        }
        let kind =
            self.kinds
                .implementation(node.spec.kind)
                .ok_or_else(|| RuntimeError::UnknownKind {
                    node: node.id.clone(),
                    kind: node.spec.kind.to_string(),
                })?;
        let (images, base_dir) = (&mut self.images, graph.base_dir.as_deref());
        let mut load = |param: &str| images.decoded_param(base_dir, &node.params, param);
        let picture = kind
            .picture(&node.params, &mut load)
            .map_err(failed)?
            .ok_or_else(|| {
                failed(format!(
                    "kind \"{}\" draws nothing of its output \"{}\"",
                    node.spec.kind, socket.socket
                ))
            })?;
        Ok(self.displays.upload(&self.gpu, socket, picture))
    }
}
