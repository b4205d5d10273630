//! Encoding a fused group's one generated pass (`runtime::generate`) at its root step:
//! its members' own resources prepared first, then the pass drawn over its background
//! (cleared to a uniform value, drawn, or kept and drawn again only where inputs vary).

use std::collections::HashMap;

use crate::graph::{Graph, Node, SocketSpec, SocketType};
use crate::plan::{Group, Plan};

use super::super::background::{background_key, off_model, Background};
use super::super::covered::Backdrop;
use super::super::error::ErrorScopes;
use super::super::formats::{format_of, MODEL_DEPTH_FORMAT};
use super::super::frame::FrameUniforms;
use super::super::frame_plan::Kinds;
use super::super::generate::{generate, Binding, FusedPass, Generated};
use super::super::kind::{kind_shape, NodeKind, Prepared};
use super::super::pass::{color_attachments, NodeParts, PassContext};
use super::super::pipelines::check_target_limits;
use super::super::pool::{PooledTexture, TextureKey};
use super::super::readback::{decode, map_read, record_copy};
use super::super::region::Rect;
use super::super::renderer::Renderer;
use super::super::resources::params_buffer;
use super::super::RuntimeError;
use super::{produced, FrameState};

/// A fused group's pass as this frame draws it: its code and pipelines, the parameter
/// buffers of its members (then of the drawn values' producer, `Generated::surface`),
/// what group 1 binds, and the members' own resources.
struct FusedDraw {
    generated: Generated,
    pass: FusedPass,
    buffers: Vec<wgpu::Buffer>,
    /// Group 1's textures: the pass's inputs, then the members' own.
    views: Vec<wgpu::TextureView>,
    samplers: Vec<wgpu::Sampler>,
    bind_group: wgpu::BindGroup,
    prepared: Vec<Prepared>,
    /// The formats of the root's outputs written this frame.
    targets: Vec<Option<wgpu::TextureFormat>>,
    /// Whether the pass still opens the step's timing (no member resource drew first).
    first: bool,
}

impl Renderer {
    /// Encodes a fused group's one generated pass (at its root step `index`) inside its
    /// own error scopes; an error names the root node.
    pub(super) fn encode_group(
        &mut self,
        (index, group, key): (usize, &Group, u64),
        (graph, plan, kinds): (&Graph, &Plan, &Kinds<'_>),
        frame: &FrameUniforms,
        written: &[Option<wgpu::TextureView>],
        state: &mut FrameState,
    ) -> Result<(), RuntimeError> {
        let device = self.gpu.device.clone();
        ErrorScopes::around(&device, &plan.steps[index].node, || {
            let draw =
                self.fused_draw((index, group), (graph, plan, kinds), frame, written, state)?;
            let background = self.fused_background(
                &draw,
                (index, group, key),
                (graph, plan, kinds),
                frame,
                written,
                state,
            )?;
            let draw_root = (&graph.nodes[&plan.steps[index].node], kinds, index);
            self.draw_fused(
                &draw,
                background,
                draw_root,
                (graph, plan),
                frame,
                written,
                state,
            )?;
            self.release_prepared(draw.prepared);
            Ok(())
        })
    }

    /// The group's generated pass, built (or found) for the targets written, with its
    /// members' own resources prepared (their passes open the group's timing) and
    /// group 1 bound.
    fn fused_draw(
        &mut self,
        (index, group): (usize, &Group),
        (graph, plan, kinds): (&Graph, &Plan, &Kinds<'_>),
        frame: &FrameUniforms,
        written: &[Option<wgpu::TextureView>],
        state: &mut FrameState,
    ) -> Result<FusedDraw, RuntimeError> {
        let generated = generate(graph, plan, group, &|id| kinds[id], &|rid| {
            off_model(graph, plan, kinds, rid)
        });
        let members: Vec<&'static dyn NodeKind> = generated
            .members
            .iter()
            .map(|id| kinds[id.as_str()])
            .collect();
        // The drawn values' producer's params follow the members' (`Generated::surface`).
        let buffers: Vec<wgpu::Buffer> = generated
            .members
            .iter()
            .chain(&generated.surface)
            .map(|id| {
                let uniform = kinds[id.as_str()].uniform(&graph.nodes[id].params);
                params_buffer(&mut self.params_buffers, &self.gpu, id, &uniform)
            })
            .collect();
        let texture_types: Vec<SocketType> = generated
            .textures
            .iter()
            .map(|b| match b {
                Binding::Resource(rid) => plan.resources[*rid].ty,
                Binding::Open(ty) => *ty,
            })
            .collect();
        let root = &plan.steps[index];
        let targets = target_formats(&graph.nodes[&root.node], written);
        check_target_limits(&root.node, &targets, &self.gpu)?;
        let pass = self.fused.pipeline(
            &mut self.pipelines,
            &self.gpu.device,
            (&self.frame_layout, &self.scene.material_layout),
            &generated,
            &members,
            &texture_types,
            targets.clone(),
        )?;
        let passes_before = state.passes.0;
        let prepared =
            self.prepare_members(&generated, &buffers, (graph, kinds), frame, index, state)?;
        let first = state.passes.0 == passes_before;
        let mut views: Vec<wgpu::TextureView> = generated
            .textures
            .iter()
            .map(|binding| match binding {
                Binding::Resource(rid) => produced(&state.textures, *rid).clone(),
                Binding::Open(ty) => self.neutral[ty].clone(),
            })
            .collect();
        views.extend(prepared.iter().flat_map(|p| p.views.iter().cloned()));
        let samplers: Vec<wgpu::Sampler> = prepared
            .iter()
            .flat_map(|p| p.samplers.iter().cloned())
            .collect();
        let bind_group = self.fused_group(&root.node, &pass, (&buffers, &views, &samplers));
        Ok(FusedDraw {
            generated,
            pass,
            buffers,
            views,
            samplers,
            bind_group,
            prepared,
            targets,
            first,
        })
    }

    /// Group 1 of a fused pass over these buffers, views and samplers (cached).
    fn fused_group(
        &mut self,
        root: &str,
        pass: &FusedPass,
        (buffers, views, samplers): (&[wgpu::Buffer], &[wgpu::TextureView], &[wgpu::Sampler]),
    ) -> wgpu::BindGroup {
        let buffers: Vec<&wgpu::Buffer> = buffers.iter().collect();
        let views: Vec<&wgpu::TextureView> = views.iter().collect();
        self.pipelines.bind_group(
            &self.gpu.device,
            root,
            &pass.layout,
            (&buffers, &views, samplers),
        )
    }

    /// The members' own resources ([`NodeKind::prepare`]), in the order the pass binds
    /// them: their inputs are neutral here (the pass reads the real ones).
    fn prepare_members(
        &mut self,
        generated: &Generated,
        buffers: &[wgpu::Buffer],
        (graph, kinds): (&Graph, &Kinds<'_>),
        frame: &FrameUniforms,
        index: usize,
        state: &mut FrameState,
    ) -> Result<Vec<Prepared>, RuntimeError> {
        let passes_before = state.passes.0;
        let mut prepared = Vec::with_capacity(generated.preparing.len());
        for id in &generated.preparing {
            let member = generated.members.iter().position(|m| m == id);
            let node = &graph.nodes[id];
            let begun = state.passes.0 > passes_before;
            let (parts, lookups) = self.frame_parts(state, frame, (index, !begun));
            let mut ctx = PassContext::new(
                parts,
                NodeParts {
                    node,
                    kind: kind_shape(kinds[id.as_str()]),
                    inputs: node
                        .spec
                        .inputs
                        .iter()
                        .map(|s| &lookups.neutral[&s.ty])
                        .collect(),
                    input_types: node.spec.inputs.iter().map(|s| s.ty).collect(),
                    connected: vec![false; node.spec.inputs.len()],
                    outputs: vec![None; node.spec.outputs.len()],
                    params: &buffers[member.expect("a member")],
                    marks: None,
                    scissor: None,
                    base_dir: graph.base_dir.as_deref(),
                },
            );
            prepared.push(kinds[id.as_str()].prepare(&mut ctx)?);
        }
        Ok(prepared)
    }

    /// How a covered pass's targets get the pixels off the model: a background of one
    /// value is cleared to (found once by drawing it into one pixel, instead of drawing
    /// it on every pixel each frame), one that varies by pixel drawn or kept
    /// ([`Backgrounds::kept`](super::super::background::Backgrounds::kept)); `None`
    /// for a pass that is not covered.
    fn fused_background(
        &mut self,
        draw: &FusedDraw,
        (index, group, key): (usize, &Group, u64),
        (graph, plan, kinds): (&Graph, &Plan, &Kinds<'_>),
        frame: &FrameUniforms,
        written: &[Option<wgpu::TextureView>],
        state: &mut FrameState,
    ) -> Result<Option<Background>, RuntimeError> {
        if draw.pass.background.is_none() {
            return Ok(None);
        }
        let root = &plan.steps[index];
        if !draw.generated.uniform_background {
            let model_version = self.model_version;
            return Ok(Some(self.backgrounds.kept(
                (&mut self.pool, &self.gpu.device),
                || {
                    background_key(
                        ((&draw.generated, group), graph, plan, kinds),
                        (frame, model_version),
                        (&state.regions, &state.cleared),
                        written,
                    )
                },
                written,
            )));
        }
        let node = &graph.nodes[&root.node];
        let uniform_key = (key, draw.targets.clone());
        let clears = match self.backgrounds.uniform.get(&uniform_key) {
            Some(clears) => clears.clone(),
            None => {
                let clears = self.background_values(
                    &draw.pass,
                    &draw.bind_group,
                    (node.spec.outputs, &uniform_key.1),
                    state,
                )?;
                self.backgrounds
                    .remember_uniform(uniform_key, clears.clone());
                clears
            }
        };
        for (rid, clear) in root.outputs.iter().zip(&clears) {
            if let Some(rid) = rid {
                state.cleared.insert(*rid, *clear);
            }
        }
        Ok(Some(Background::Clear(clears)))
    }

    /// Records the fused pass: full-screen where it is not covered, else on the model's
    /// pixels over its backdrop. A kept background seen for the second time is drawn
    /// whole first, with the inputs that vary by region bound to zeros, their value off
    /// it: then a frame's own values need drawing again only where those inputs are
    /// not 0 (`Backdrop::OverMarks`), or over the region.
    #[allow(clippy::too_many_arguments)]
    fn draw_fused(
        &mut self,
        draw: &FusedDraw,
        background: Option<Background>,
        (node, kinds, index): (&Node, &Kinds<'_>, usize),
        (graph, plan): (&Graph, &Plan),
        frame: &FrameUniforms,
        written: &[Option<wgpu::TextureView>],
        state: &mut FrameState,
    ) -> Result<(), RuntimeError> {
        let zeros = match &background {
            Some(Background::Kept {
                fresh: true,
                varying,
                ..
            }) => Some(self.zeros(varying, plan, frame)),
            _ => None,
        };
        let zero_group = zeros.as_ref().map(|zeros| {
            let views: Vec<wgpu::TextureView> = draw
                .generated
                .textures
                .iter()
                .zip(&draw.views)
                .map(|(binding, view)| match binding {
                    Binding::Resource(rid) => zeros.get(rid).map_or(view, |z| &z.view).clone(),
                    Binding::Open(_) => view.clone(),
                })
                .chain(draw.views[draw.generated.textures.len()..].iter().cloned())
                .collect();
            self.fused_group(
                &node.id,
                &draw.pass,
                (&draw.buffers, &views, &draw.samplers),
            )
        });
        let outputs: Vec<Option<&wgpu::TextureView>> = written.iter().map(Option::as_ref).collect();
        let (parts, lookups) = self.frame_parts(state, frame, (index, true));
        let mut ctx = PassContext::new(
            parts,
            NodeParts {
                node,
                kind: kind_shape(kinds[node.id.as_str()]),
                inputs: Vec::new(),
                input_types: Vec::new(),
                connected: Vec::new(),
                outputs: outputs.clone(),
                params: &draw.buffers[draw.generated.members.len() - 1],
                marks: None,
                scissor: None,
                base_dir: graph.base_dir.as_deref(),
            },
        );
        let groups = (&[&draw.bind_group][..], draw.generated.surface.is_some());
        let Some(background) = background else {
            ctx.draw_fullscreen_with(
                &draw.pass.main,
                &[&draw.bind_group],
                &outputs,
                (draw.first, true),
            );
            return Ok(());
        };
        let (model_depth, mut first) = ctx.model_depth(draw.first)?;
        let fs_background = draw.pass.background.as_ref().expect("a covered pass");
        let backdrop = match &background {
            Background::Clear(clears) => Backdrop::Clear(clears),
            Background::Draw => Backdrop::Draw(fs_background),
            Background::Kept {
                region,
                fresh,
                varying,
            } => {
                let kept = lookups.backgrounds.kept.last().expect("just kept");
                let textures: Vec<&PooledTexture> =
                    kept.textures.iter().flatten().flatten().collect();
                if *fresh {
                    let views: Vec<Option<&wgpu::TextureView>> = kept
                        .textures
                        .iter()
                        .flatten()
                        .map(|t| t.as_ref().map(|t| &t.view))
                        .collect();
                    let zeros = zeros.as_ref().expect("made for a fresh background");
                    for zero in zeros.values() {
                        ctx.clear_target(&zero.view, wgpu::Color::TRANSPARENT);
                    }
                    let zero_group = zero_group.as_ref().expect("made with the zeros");
                    ctx.draw_background(
                        fs_background,
                        (&[zero_group], groups.1),
                        &views,
                        &model_depth,
                        (&[Rect::whole(frame)], true),
                        first,
                    );
                    first = false;
                }
                for (from, to) in textures.iter().zip(written.iter().flatten()) {
                    ctx.encoder.copy_texture_to_texture(
                        from.texture.as_image_copy(),
                        to.texture().as_image_copy(),
                        from.texture.size(),
                    );
                }
                let marks = match varying[..] {
                    [rid] => lookups.marks.get(&rid),
                    _ => None,
                };
                // One varying input, so a region: the marks lie in it.
                match (marks, *region) {
                    (Some(marks), Some(region)) => Backdrop::OverMarks(
                        draw.pass
                            .background_marked
                            .as_ref()
                            .expect("a covered pass"),
                        region,
                        &marks.view,
                    ),
                    _ => Backdrop::Over(fs_background, *region),
                }
            }
        };
        ctx.draw_cover(
            (&draw.pass.main, backdrop),
            groups,
            &outputs,
            &model_depth,
            (first, true),
        );
        drop(ctx);
        for zero in zeros.into_iter().flat_map(HashMap::into_values) {
            self.pool.release(zero);
        }
        Ok(())
    }

    /// The values of a uniform background ([`Generated::uniform_background`]): its
    /// `fs_background` drawn into one pixel of each target (`outputs`: the root's
    /// sockets, `targets` their formats where written), read back after submitting
    /// the frame so far. One short wait the first time a pass's key is seen; then the
    /// clear costs nothing, where the draw cost a full-screen pass on lavapipe.
    fn background_values(
        &mut self,
        pass: &FusedPass,
        bind_group: &wgpu::BindGroup,
        (outputs, targets): (&[SocketSpec], &[Option<wgpu::TextureFormat>]),
        state: &mut FrameState,
    ) -> Result<Vec<wgpu::Color>, RuntimeError> {
        let device = &self.gpu.device;
        let pixels: Vec<Option<PooledTexture>> = targets
            .iter()
            .map(|f| {
                f.map(|format| {
                    self.pool.acquire(
                        device,
                        TextureKey {
                            format,
                            width: 1,
                            height: 1,
                        },
                    )
                })
            })
            .collect();
        let depth = self.pool.acquire(
            device,
            TextureKey {
                format: MODEL_DEPTH_FORMAT,
                width: 1,
                height: 1,
            },
        );
        let views: Vec<Option<&wgpu::TextureView>> =
            pixels.iter().map(|t| t.as_ref().map(|t| &t.view)).collect();
        let attachments = color_attachments(
            &views,
            views
                .iter()
                .map(|_| wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)),
        );
        let mut render = state
            .encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("background"),
                color_attachments: &attachments,
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth.view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
        render.set_pipeline(pass.background.as_ref().expect("a covered pass"));
        render.set_bind_group(0, &self.frame_bind_group, &[]);
        render.set_bind_group(1, bind_group, &[]);
        if let Some(material) = self.scene.materials.first() {
            // The layout has the materials where the pass draws values (none read here).
            render.set_bind_group(2, material, &[]);
        }
        render.draw(0..3, 0..1);
        drop(render);
        state.passes.0 += 1;
        state.passes.1 += 1;
        let copies: Vec<Option<(wgpu::Buffer, SocketType)>> = pixels
            .iter()
            .zip(outputs)
            .map(|(t, socket)| {
                t.as_ref().map(|t| {
                    let texel = format_of(socket.ty)
                        .block_copy_size(None)
                        .expect("uncompressed format");
                    let (buffer, _) =
                        record_copy(device, &mut state.encoder, &t.texture, texel, None);
                    (buffer, socket.ty)
                })
            })
            .collect();
        let encoder = std::mem::replace(
            &mut state.encoder,
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame.encoder"),
            }),
        );
        self.gpu.queue.submit([encoder.finish()]);
        let mut clears = Vec::with_capacity(copies.len());
        for copy in copies {
            clears.push(match copy {
                Some((buffer, ty)) => {
                    let bytes = map_read(device, &buffer)?;
                    let [r, g, b, a] = decode(&bytes, 1, 1, ty)
                        .and_then(|image| image.pixels.first().copied())
                        .ok_or_else(|| RuntimeError::Memory("reading a background".into()))?;
                    wgpu::Color {
                        r: f64::from(r),
                        g: f64::from(g),
                        b: f64::from(b),
                        a: f64::from(a),
                    }
                }
                None => wgpu::Color::TRANSPARENT,
            });
        }
        pixels
            .into_iter()
            .flatten()
            .chain([depth])
            .for_each(|t| self.pool.release(t));
        Ok(clears)
    }
}

/// The formats of the root's outputs this frame writes (`None` where none is written).
fn target_formats(
    root: &Node,
    written: &[Option<wgpu::TextureView>],
) -> Vec<Option<wgpu::TextureFormat>> {
    root.spec
        .outputs
        .iter()
        .zip(written)
        .map(|(socket, view)| view.as_ref().map(|_| format_of(socket.ty)))
        .collect()
}
