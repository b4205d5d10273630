//! Encoding one node's own passes (a node not fused with others): its context, with its
//! inputs, outputs, parameter buffer and marks, and its kind's `encode`, inside error
//! scopes of its own so a wgpu error names it.

use std::path::Path;

use crate::graph::Node;
use crate::plan::{Plan, Step};

use super::super::error::ErrorScopes;
use super::super::finite::{can_be_non_finite, FiniteChecks};
use super::super::formats::COVER_DEPTH;
use super::super::frame::FrameUniforms;
use super::super::kind::{kind_shape, NodeKind};
use super::super::pass::{PassContext, StepTimer};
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
        let inputs = step
            .inputs
            .iter()
            .zip(node.spec.inputs)
            .map(|(rid, socket)| match rid {
                Some(rid) => {
                    &state.textures[*rid]
                        .as_ref()
                        .expect("inputs are produced by earlier steps")
                        .1
                }
                None => &self.neutral[&socket.ty],
            })
            .collect();
        let input_types = step
            .inputs
            .iter()
            .zip(node.spec.inputs)
            .map(|(rid, socket)| rid.map_or(socket.ty, |rid| plan.resources[rid].ty))
            .collect();
        let outputs = written.iter().map(Option::as_ref).collect();
        // A kind that marks its ink, drawn in a region, read by a fused pass whose kept
        // background varies with it (and may vary with that output alone).
        let marked = match step.outputs.iter().flatten().collect::<Vec<_>>()[..] {
            [rid]
                if scissor.is_some()
                    && kind.marks(&node.params)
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
                    format: COVER_DEPTH,
                    width: frame.size.x as u32,
                    height: frame.size.y as u32,
                },
            )
        });
        let (passes, conversion_passes) = &mut state.passes;
        let mut ctx = PassContext {
            gpu: &self.gpu,
            encoder: &mut state.encoder,
            node,
            inputs,
            input_types,
            connected: step.inputs.iter().map(Option::is_some).collect(),
            outputs,
            params: &params,
            frame_bind_group: &self.frame_bind_group,
            frame_layout: &self.frame_layout,
            frame,
            scene: &self.scene,
            pipelines: &mut self.pipelines,
            pool: &mut self.pool,
            timer: state.timer.as_ref().map(|t| StepTimer {
                queries: &t.queries,
                begin: index as u32 * 2,
            }),
            passes,
            conversion_passes,
            cover: &mut state.cover,
            marks: marks.as_ref(),
            scissor,
            kind: kind_shape(kind),
            images: &mut self.images,
            base_dir,
        };
        let node_scope = ErrorScopes::push(&self.gpu.device);
        let encoded = kind.encode(&mut ctx);
        if let (Some(rid), Some(marks)) = (marked, marks) {
            state.marks.insert(rid, marks);
        }
        match node_scope.pop() {
            Some(message) if encoded.is_ok() => Err(RuntimeError::NodeGpu {
                node: step.node.clone(),
                message,
            }),
            _ => encoded,
        }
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
