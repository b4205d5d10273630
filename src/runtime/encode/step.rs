//! Encoding one node's own passes (a node not fused with others): its context, with its
//! inputs, outputs, parameter buffer and marks, and its kind's `encode`, inside error
//! scopes of its own so a wgpu error names it.

use std::path::Path;

use crate::graph::Node;
use crate::plan::{Plan, Step};

use super::super::error::ErrorScopes;
use super::super::finite::{can_be_non_finite, FiniteChecks};
use super::super::formats::MODEL_DEPTH_FORMAT;
use super::super::frame::FrameUniforms;
use super::super::kind::{kind_shape, NodeKind};
use super::super::pass::{NodeParts, PassContext};
use super::super::pool::TextureKey;
use super::super::region::Region;
use super::super::renderer::Renderer;
use super::super::resources::params_buffer;
use super::super::RuntimeError;
use super::FrameState;

impl Renderer {
    /// Encodes one node's passes inside its own error scopes, so a wgpu error names it.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn encode_step(
        &mut self,
        (plan, index, scissor): (&Plan, usize, Option<Region>),
        (node, kind): (&Node, &'static dyn NodeKind),
        uniform: &[u8],
        frame: &FrameUniforms,
        base_dir: Option<&Path>,
        written: &[Option<wgpu::TextureView>],
        state: &mut FrameState,
    ) -> Result<(), RuntimeError> {
        let step = &plan.steps[index];
        let params = params_buffer(&mut self.params_buffers, &self.gpu, &step.node, uniform);
        let input_types = step
            .inputs
            .iter()
            .zip(node.spec.inputs)
            .map(|(rid, socket)| rid.map_or(socket.ty, |rid| plan.resources[rid].ty))
            .collect();
        // A kind that marks its ink, drawn in a region, read by a fused pass whose kept
        // background varies with it (and may vary with that output alone).
        let marked = match step.outputs.iter().flatten().collect::<Vec<_>>()[..] {
            [rid]
                if scissor.is_some()
                    && kind.hints().marks(&node.params)
                    && state.backdrop_inputs.contains(rid) =>
            {
                Some(*rid)
            }
            _ => None,
        };
        let marks = marked.map(|_| {
            self.pool.acquire_scratch(
                &self.gpu.device,
                TextureKey {
                    format: MODEL_DEPTH_FORMAT,
                    width: frame.size.x as u32,
                    height: frame.size.y as u32,
                },
            )
        });
        let device = self.gpu.device.clone();
        let (parts, lookups) = self.frame_parts(state, frame, (index, true));
        let inputs = step
            .inputs
            .iter()
            .zip(node.spec.inputs)
            .map(|(rid, socket)| match rid {
                Some(rid) => lookups.texture(*rid),
                None => &lookups.neutral[&socket.ty],
            })
            .collect();
        let mut ctx = PassContext::new(
            parts,
            NodeParts {
                node,
                kind: kind_shape(kind),
                inputs,
                input_types,
                connected: step.inputs.iter().map(Option::is_some).collect(),
                outputs: written.iter().map(Option::as_ref).collect(),
                params: &params,
                marks: marks.as_ref(),
                scissor,
                base_dir,
            },
        );
        let encoded = ErrorScopes::around(&device, &step.node, || kind.encode(&mut ctx));
        if let (Some(rid), Some(marks)) = (marked, marks) {
            state.marks.insert(rid, marks);
        }
        encoded
    }

    /// Records the NaN/Inf check of each float output the step wrote.
    pub(super) fn check_outputs(
        &mut self,
        checks: &mut FiniteChecks,
        step: &Step,
        plan: &Plan,
        state: &mut FrameState,
    ) -> Result<(), RuntimeError> {
        for rid in step.outputs.iter().flatten() {
            let resource = &plan.resources[*rid];
            if !can_be_non_finite(resource.ty) {
                continue;
            }
            let (_, view) = state.textures[*rid].as_ref().expect("just written");
            checks.record(
                (&self.gpu.device, &self.gpu.queue),
                &mut self.pipelines,
                &mut state.encoder,
                (
                    resource.producer.clone(),
                    view,
                    (resource.extent.width, resource.extent.height),
                ),
            )?;
        }
        Ok(())
    }
}
