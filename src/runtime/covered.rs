//! Covered passes: the camera's depth of the model ("the model depth", drawn once a frame and
//! kept while camera, model and size stay), and the passes that shade only the pixels it
//! covers, over a backdrop for the rest. On a software adapter a shader costs every
//! instruction on every pixel of a full-screen pass, so leaving the background to a
//! clear, a kept copy or a draw over a region is where the fused frames' time goes.

use super::formats::MODEL_DEPTH_FORMAT;
use super::frame::FrameUniforms;
use super::gpu_scene::MeshPipeline;
use super::pass::{color_attachments, PassContext};
use super::pipelines::{PipelineKey, Variant};
use super::region::{Rect, Region};
use super::RuntimeError;

/// The depth test and clear of [`PassContext::model_depth`] for a frame: the G-buffer's
/// (`Greater` and 0 for reversed-Z).
fn model_depth_test(frame: &FrameUniforms) -> (wgpu::CompareFunction, f32) {
    if frame.depth_range.w > 0.5 {
        (wgpu::CompareFunction::Greater, 0.0)
    } else {
        (wgpu::CompareFunction::Less, 1.0)
    }
}

/// The runtime's depth-only pass of the model ([`PassContext::model_depth`]).
const MODEL_DEPTH_WGSL: &str = include_str!("../../shaders/runtime/model_depth.wgsl");

/// What a covered pass ([`PassContext::draw_cover`]) puts under the model, as the pass
/// draws it: the encoder's side of the renderer's decision, `background::Background`
/// (cleared, drawn, or kept and drawn again over a region or marks), with the pipelines
/// and textures that decision needs.
pub enum Backdrop<'p> {
    /// The targets cleared to one value each: a uniform background.
    Clear(&'p [wgpu::Color]),
    /// The targets cleared, then `fs_background` (this pipeline) drawn on every pixel.
    Draw(&'p wgpu::RenderPipeline),
    /// The targets as they are (a kept background copied in), with `fs_background`
    /// (this pipeline) drawn again over the region where inputs vary this frame.
    Over(&'p wgpu::RenderPipeline, Option<Region>),
    /// The same, drawn (this pipeline: `fs_background` under an `Equal` test) only on
    /// the pixels of the region marked in this depth ([`KindHints::marks`](crate::runtime::KindHints::marks)): elsewhere
    /// the one input that varies there is 0, as off the region.
    OverMarks(&'p wgpu::RenderPipeline, Region, &'p wgpu::TextureView),
}

impl PassContext<'_> {
    /// The camera's depth of the model (the runtime's `shaders/runtime/model_depth.wgsl`, the
    /// G-buffer's transform) in one depth-only pass. A pass that then draws the model
    /// again under an `Equal` test against it ([`PassContext::draw_cover`]) shades each pixel the G-buffer covers once, and no
    /// other: on a software adapter, where a shader costs its every instruction on every
    /// pixel of a full-screen pass, branches included, that leaves the background to the
    /// clear. One per frame: the first step that asks draws it (each draw cost about
    /// 0.65 ms on lavapipe at 512²), the later ones reuse it. `first`: this step's timing
    /// is still to be opened; returned with whether it still is (nothing drawn).
    pub fn model_depth(&mut self, first: bool) -> Result<(wgpu::TextureView, bool), RuntimeError> {
        if let Some(depth) = &self.model_depth {
            return Ok((depth.view.clone(), first));
        }
        let (compare, clear) = model_depth_test(self.frame);
        let key = PipelineKey {
            kind: "runtime/model_depth",
            // The depth test is part of the pipeline: one variant per direction.
            variant: Variant::Own(if compare == wgpu::CompareFunction::Greater {
                "reversed-z"
            } else {
                "z"
            }),
            targets: Vec::new(),
        };
        let device = &self.gpu.device;
        let frame_layout = self.frame_layout;
        let pipeline = self.pipelines.pipeline(key, |cache| {
            let module = cache.module(device, "runtime/model_depth", MODEL_DEPTH_WGSL)?;
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("model_depth"),
                bind_group_layouts: &[Some(frame_layout)],
                immediate_size: 0,
            });
            Ok(MeshPipeline {
                label: "model_depth",
                layout: &layout,
                module: &module,
                vertex_entry: "vs_model_depth",
                fragment: None,
                depth_format: MODEL_DEPTH_FORMAT,
                depth_compare: compare,
            }
            .build(device))
        })?;
        let (width, height) = (self.frame.size.x as u32, self.frame.size.y as u32);
        let depth = self.scratch(MODEL_DEPTH_FORMAT, width, height);
        self.draw_model_depth(&pipeline, &depth.view, clear, first);
        let view = depth.view.clone();
        *self.model_depth = Some(depth);
        Ok((view, false))
    }

    /// Records a generated pass's `fs_main` on the model's pixels (`pipeline`,
    /// `generate::FusedPass::main`) into `outputs` over what `backdrop` puts under it
    /// (the pixels off the model), over `depth` (from [`PassContext::model_depth`]);
    /// `groups` bind from group 1 on. With `materials` (the pass computes drawn values
    /// from the mesh) the model is drawn under an `Equal` test, else one full-screen
    /// triangle at the cleared depth under `NotEqual`: on lavapipe, which shades each
    /// triangle's 4×4 blocks on their own, a dense mesh's many small triangles cost a
    /// model pixel several times over (the bunny's 70k triangles ~5×).
    pub fn draw_cover(
        &mut self,
        (pipeline, backdrop): (&wgpu::RenderPipeline, Backdrop<'_>),
        (groups, materials): (&[&wgpu::BindGroup], bool),
        outputs: &[Option<&wgpu::TextureView>],
        depth: &wgpu::TextureView,
        (mut first, last): (bool, bool),
    ) {
        if let Backdrop::OverMarks(background, region, marks) = backdrop {
            // The marks confine the background to its region: one scissor of its bounds.
            let rects = [region.bounds()];
            self.draw_background(
                background,
                (groups, materials),
                outputs,
                marks,
                (&rects, false),
                first,
            );
            first = false;
        }
        let (loads, background, rects): (Vec<wgpu::LoadOp<wgpu::Color>>, _, Vec<Rect>) =
            match backdrop {
                Backdrop::Clear(clears) => (
                    clears.iter().map(|c| wgpu::LoadOp::Clear(*c)).collect(),
                    None,
                    Vec::new(),
                ),
                Backdrop::Draw(background) => (
                    vec![wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT); outputs.len()],
                    Some(background),
                    vec![Rect::whole(self.frame)],
                ),
                Backdrop::Over(background, region) => (
                    vec![wgpu::LoadOp::Load; outputs.len()],
                    Some(background),
                    region.map(|r| r.rects()).unwrap_or_default(),
                ),
                Backdrop::OverMarks(..) => {
                    (vec![wgpu::LoadOp::Load; outputs.len()], None, Vec::new())
                }
            };
        let mut pass = self.begin_covered(outputs, loads, depth, (first, last));
        let material_group = self.bind_covered(&mut pass, groups, materials);
        if let Some(background) = background {
            self.draw_in(&mut pass, background, &rects);
        }
        pass.set_pipeline(pipeline);
        if materials {
            self.scene.draw(&mut pass, material_group);
        } else {
            pass.draw(0..3, 0..1);
        }
        drop(pass);
        *self.passes += 1;
    }

    /// Records `background` (a covered pass's `fs_background`) into `outputs` over each
    /// of `rects`, in a pass of its own over `depth`: the outputs cleared first where
    /// `clear` (a kept background being drawn, its varying inputs bound as zeros, over
    /// the whole frame), else loaded (drawn again over marked pixels); `first` opens the
    /// step's timing.
    pub fn draw_background(
        &mut self,
        background: &wgpu::RenderPipeline,
        (groups, materials): (&[&wgpu::BindGroup], bool),
        outputs: &[Option<&wgpu::TextureView>],
        depth: &wgpu::TextureView,
        (rects, clear): (&[Rect], bool),
        first: bool,
    ) {
        let load = if clear {
            wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)
        } else {
            wgpu::LoadOp::Load
        };
        let mut pass =
            self.begin_covered(outputs, vec![load; outputs.len()], depth, (first, false));
        self.bind_covered(&mut pass, groups, materials);
        self.draw_in(&mut pass, background, rects);
        drop(pass);
        *self.passes += 1;
    }

    /// Draws `pipeline`'s full-screen triangle once in each of `rects` (a scissor
    /// each), then opens the scissor to the whole frame again.
    fn draw_in(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipeline: &wgpu::RenderPipeline,
        rects: &[Rect],
    ) {
        pass.set_pipeline(pipeline);
        for rect in rects {
            let (x, y, width, height) = rect.scissor();
            pass.set_scissor_rect(x, y, width, height);
            pass.draw(0..3, 0..1);
        }
        let (x, y, width, height) = Rect::whole(self.frame).scissor();
        pass.set_scissor_rect(x, y, width, height);
    }

    /// A pass into `outputs` (each loaded as `loads` says) over a depth made before
    /// (`depth`, loaded and kept), `first`/`last` opening and closing the step's timing:
    /// the covered passes' (drawn where an earlier pass left a depth to test) and any
    /// kind's that shades only the pixels its own depth marks.
    pub fn begin_covered(
        &mut self,
        outputs: &[Option<&wgpu::TextureView>],
        loads: Vec<wgpu::LoadOp<wgpu::Color>>,
        depth: &wgpu::TextureView,
        (first, last): (bool, bool),
    ) -> wgpu::RenderPass<'static> {
        let attachments = color_attachments(outputs, loads.into_iter());
        let timestamp_writes = self.timestamps(first, last);
        self.encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(&self.node.id),
                color_attachments: &attachments,
                // Kept: later steps of the frame test the same depth.
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime()
    }

    /// Binds the frame, `groups` from group 1 on and, with `materials`, the model's
    /// first material (the background reads none but shares the layout): returns the
    /// material group's index, bound per draw of the model.
    pub fn bind_covered(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        groups: &[&wgpu::BindGroup],
        materials: bool,
    ) -> Option<u32> {
        pass.set_bind_group(0, self.frame_bind_group, &[]);
        for (index, group) in groups.iter().enumerate() {
            pass.set_bind_group(index as u32 + 1, *group, &[]);
        }
        let material_group = materials.then_some(groups.len() as u32 + 1);
        if let (Some(group), Some(first)) = (material_group, self.scene.materials.first()) {
            pass.set_bind_group(group, first, &[]);
        }
        material_group
    }
}
