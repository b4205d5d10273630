//! Positions read as their depth: a pass that rebuilds each position it loads from the
//! linear view depth at that pixel (`KindHints::rebuilds_position`: the tangent-plane
//! outline) reads the producer's depth output instead of its positions. The producer
//! then stores 4 bytes a pixel, often ones it writes anyway, not 16: on lavapipe the
//! scene pass's cost is mostly clearing and storing its targets.

use super::{Extent, Plan, Resource, ResourceId};
use crate::graph::{Endpoint, Graph, SocketType};

impl Plan {
    /// The plan with every position input that `rebuilds` (node id, input index)
    /// reading the depth output `depth_of` names for its producer, made and written
    /// where nothing read it; a position no one reads any more is no longer written.
    /// Runs before fusion, in every mode, so fused and unfused frames rebuild alike.
    pub fn positions_from_depth(
        mut self,
        graph: &Graph,
        rebuilds: &dyn Fn(&str, usize) -> bool,
        depth_of: &dyn Fn(&Endpoint) -> Option<Endpoint>,
        storage_class: &dyn Fn(SocketType) -> u32,
    ) -> Plan {
        let mut changed = false;
        for i in 0..self.steps.len() {
            for input in 0..self.steps[i].inputs.len() {
                let Some(rid) = self.steps[i].inputs[input] else {
                    continue;
                };
                let position = &self.resources[rid];
                if position.ty != SocketType::Position || !rebuilds(&self.steps[i].node, input) {
                    continue;
                }
                let Some(depth) = depth_of(&position.producer) else {
                    continue;
                };
                let extent = position.extent;
                self.steps[i].inputs[input] = Some(self.resource_of(graph, &depth, extent));
                changed = true;
            }
        }
        if changed {
            self.drop_unread();
            self.allocate_textures(storage_class);
        }
        self
    }

    /// The resource `socket` writes; made, and written by its step, if nothing read it.
    fn resource_of(&mut self, graph: &Graph, socket: &Endpoint, extent: Extent) -> ResourceId {
        if let Some(rid) = self.resources.iter().position(|r| &r.producer == socket) {
            return rid;
        }
        let outputs = graph.nodes[&socket.node].spec.outputs;
        let index = outputs
            .iter()
            .position(|o| o.name == socket.socket)
            .expect("depth_of names an output of the producer");
        let rid = self.resources.len();
        self.resources.push(Resource {
            producer: socket.clone(),
            ty: outputs[index].ty,
            extent,
            first_use: 0,
            last_use: 0,
            slot: 0,
            drawn: false,
        });
        self.steps
            .iter_mut()
            .find(|s| s.node == socket.node)
            .expect("the producer of a read resource runs")
            .outputs[index] = Some(rid);
        rid
    }

    /// Forgets the resources no step reads and the frame does not return: their
    /// producers no longer write them.
    fn drop_unread(&mut self) {
        let mut ids = Vec::with_capacity(self.resources.len());
        let mut kept = 0;
        for rid in 0..self.resources.len() {
            let read = self.outputs.contains(&rid)
                || self.steps.iter().any(|s| s.inputs.contains(&Some(rid)));
            ids.push(read.then(|| {
                kept += 1;
                kept - 1
            }));
        }
        for step in &mut self.steps {
            for rid in step.inputs.iter_mut().chain(step.outputs.iter_mut()) {
                *rid = rid.and_then(|r| ids[r]);
            }
        }
        let renumber = |rid: ResourceId| ids[rid].expect("the frame's outputs are kept");
        self.output = renumber(self.output);
        self.outputs = self.outputs.iter().map(|r| renumber(*r)).collect();
        let mut index = 0;
        self.resources.retain(|_| {
            index += 1;
            ids[index - 1].is_some()
        });
    }
}
