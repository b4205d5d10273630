//! The context a node kind's passes are encoded in: [`PassContext`] hands a pass its
//! input and output views, its parameter buffer, scratch textures from the pool and the
//! frame's shared state, and records full-screen passes for it. The covered passes (the
//! model's pixels only) are in `covered.rs`; float targets a GL adapter cannot render are
//! unpacked here too (`float_targets`).

use std::path::Path;

use crate::graph::{Node, SocketType};

use super::float_targets::{needs_packing, Unpack, PACKED_FORMAT, UNPACK_WGSL};
use super::formats::texture_2d;
use super::frame::FrameUniforms;
use super::gpu::Gpu;
use super::gpu_scene::GpuScene;
use super::images::{ImageCache, ImageTexture};
use super::kind_shaders::{pass_source, KindShaders};
use super::pipelines::{
    check_target_limits, fullscreen_render_pipeline_from, one_target_pass, texture_entry,
    DepthTest, Fullscreen, OwnResource, PipelineCache, PipelineKey, SamplerSpec, Variant,
};
use super::pool::{PooledTexture, TextureKey, TexturePool};
use super::region::Region;
use super::RuntimeError;

/// What the runtime builds and binds a kind's passes from: its shaders and what it binds
/// besides its sockets (`kind::kind_shape` takes it from the kind).
#[derive(Clone, Copy)]
pub struct KindShape {
    /// Its pass shader and pointwise module.
    pub shaders: KindShaders,
    /// Samplers bound after its inputs ([`NodeKind::samplers`](super::NodeKind::samplers)).
    pub samplers: &'static [SamplerSpec],
    /// Its own textures and samplers ([`NodeKind::own_resources`](super::NodeKind::own_resources)).
    pub own_resources: &'static [OwnResource],
}

/// Timestamp slots of the current step, when the adapter can time passes.
pub struct StepTimer<'a> {
    /// The frame's query set.
    pub queries: &'a wgpu::QuerySet,
    /// Index of this step's "begin" query; "end" is the next one.
    pub begin: u32,
}

/// Everything a node's `encode` may use. Its fields are the runtime's: a kind reads
/// them through the methods below (which lend the frame's references for the whole
/// step, so a kind can hold the device while it borrows the pipeline cache), and records
/// passes through the `draw_*`/`fullscreen*` methods, which keep the frame's pass counts,
/// timing and scissor right.
pub struct PassContext<'a> {
    // Read by the kinds through the methods of the same names.
    pub(super) gpu: &'a Gpu,
    /// Replaced mid-frame only where a uniform background is read back (`encode/group.rs`).
    pub(super) encoder: &'a mut wgpu::CommandEncoder,
    pub(super) node: &'a Node,
    pub(super) inputs: Vec<&'a wgpu::TextureView>,
    pub(super) input_types: Vec<SocketType>,
    pub(super) connected: Vec<bool>,
    pub(super) outputs: Vec<Option<&'a wgpu::TextureView>>,
    pub(super) params: &'a wgpu::Buffer,
    pub(super) frame_bind_group: &'a wgpu::BindGroup,
    pub(super) frame_layout: &'a wgpu::BindGroupLayout,
    pub(super) frame: &'a FrameUniforms,
    pub(super) scene: &'a GpuScene,
    pub(super) pipelines: &'a mut PipelineCache,
    pub(super) marks: Option<&'a PooledTexture>,
    // The frame's bookkeeping, the runtime's alone.
    /// Scratch textures.
    pub(super) pool: &'a mut TexturePool,
    /// GPU timing of this step, if available.
    pub(super) timer: Option<StepTimer<'a>>,
    /// Passes encoded so far this frame.
    pub(super) passes: &'a mut u32,
    /// Of those, float-target conversions (unpacking, separate clears).
    pub(super) conversion_passes: &'a mut u32,
    /// The frame's [`PassContext::model_depth`], once a step has drawn it.
    pub(super) model_depth: &'a mut Option<PooledTexture>,
    /// Where this step's outputs can be other than 0 ([`KindHints::reach`](crate::runtime::KindHints::reach)): its
    /// full-screen draws are cut to it; `None`: the whole frame.
    pub(super) scissor: Option<Region>,
    /// What this node's kind binds and builds its pipelines from.
    pub(super) kind: KindShape,
    /// Image files loaded by path (paper textures).
    pub(super) images: &'a mut ImageCache,
    /// Where relative `Path` parameters resolve (the graph file's directory).
    pub(super) base_dir: Option<&'a Path>,
}

/// The colour and depth attachments of a pass that draws the model
/// ([`PassContext::draw_model`]).
pub type ModelAttachments<'p> = (
    &'p [Option<wgpu::RenderPassColorAttachment<'p>>],
    Option<wgpu::RenderPassDepthStencilAttachment<'p>>,
);

/// What every pass of a frame shares, lent to each step's [`PassContext`] in turn
/// (`Renderer::frame_parts`).
pub(super) struct FrameParts<'a> {
    pub(super) gpu: &'a Gpu,
    pub(super) encoder: &'a mut wgpu::CommandEncoder,
    pub(super) frame_bind_group: &'a wgpu::BindGroup,
    pub(super) frame_layout: &'a wgpu::BindGroupLayout,
    pub(super) frame: &'a FrameUniforms,
    pub(super) scene: &'a GpuScene,
    pub(super) pipelines: &'a mut PipelineCache,
    pub(super) pool: &'a mut TexturePool,
    pub(super) images: &'a mut ImageCache,
    pub(super) passes: &'a mut u32,
    pub(super) conversion_passes: &'a mut u32,
    pub(super) model_depth: &'a mut Option<PooledTexture>,
    pub(super) timer: Option<StepTimer<'a>>,
}

/// A step's own part of its [`PassContext`]: the fields of the same names.
pub(super) struct NodeParts<'a> {
    pub(super) node: &'a Node,
    pub(super) kind: KindShape,
    pub(super) inputs: Vec<&'a wgpu::TextureView>,
    pub(super) input_types: Vec<SocketType>,
    pub(super) connected: Vec<bool>,
    pub(super) outputs: Vec<Option<&'a wgpu::TextureView>>,
    pub(super) params: &'a wgpu::Buffer,
    pub(super) marks: Option<&'a PooledTexture>,
    pub(super) scissor: Option<Region>,
    pub(super) base_dir: Option<&'a Path>,
}

impl<'a> PassContext<'a> {
    /// The context of one step: the frame's shared parts and the node's own.
    pub(super) fn new(frame: FrameParts<'a>, node: NodeParts<'a>) -> Self {
        PassContext {
            gpu: frame.gpu,
            encoder: frame.encoder,
            node: node.node,
            inputs: node.inputs,
            input_types: node.input_types,
            connected: node.connected,
            outputs: node.outputs,
            params: node.params,
            frame_bind_group: frame.frame_bind_group,
            frame_layout: frame.frame_layout,
            frame: frame.frame,
            scene: frame.scene,
            pipelines: frame.pipelines,
            pool: frame.pool,
            timer: frame.timer,
            passes: frame.passes,
            conversion_passes: frame.conversion_passes,
            model_depth: frame.model_depth,
            marks: node.marks,
            scissor: node.scissor,
            kind: node.kind,
            images: frame.images,
            base_dir: node.base_dir,
        }
    }

    /// The node being encoded: its id, spec and checked parameters.
    pub fn node(&self) -> &'a Node {
        self.node
    }

    /// Device, queue and what the adapter can do.
    pub fn gpu(&self) -> &'a Gpu {
        self.gpu
    }

    /// This frame's uniform values (the CPU copy, for kinds that derive matrices).
    pub fn frame(&self) -> &'a FrameUniforms {
        self.frame
    }

    /// The frame's size in pixels (the supersampled size where the frame is).
    pub fn size(&self) -> (u32, u32) {
        (self.frame.size.x as u32, self.frame.size.y as u32)
    }

    /// The model on the GPU.
    pub fn scene(&self) -> &'a GpuScene {
        self.scene
    }

    /// One view per input socket (a neutral 1×1 texture where an optional input is open).
    pub fn inputs(&self) -> &[&'a wgpu::TextureView] {
        &self.inputs
    }

    /// What input `index`'s texture holds: its socket's type, or `Depth` for a position
    /// read as its depth ([`KindHints::rebuilds_position`](crate::runtime::KindHints::rebuilds_position)).
    pub fn input_type(&self, index: usize) -> SocketType {
        self.input_types[index]
    }

    /// Whether input `index` is its producer's texture: false where an optional input is
    /// open (or in the `prepare` of a fused pass's member, whose inputs are all neutral).
    pub fn is_connected(&self, index: usize) -> bool {
        self.connected[index]
    }

    /// One view per output socket, `None` when nothing reads that output.
    pub fn outputs(&self) -> &[Option<&'a wgpu::TextureView>] {
        &self.outputs
    }

    /// The node's parameter uniform buffer ([`NodeKind::uniform`](super::NodeKind::uniform)'s bytes).
    pub fn params_buffer(&self) -> &'a wgpu::Buffer {
        self.params
    }

    /// Group 0, the frame uniforms, and its layout: for a kind that builds its own
    /// pipelines (the model's draws).
    pub fn frame_group(&self) -> (&'a wgpu::BindGroup, &'a wgpu::BindGroupLayout) {
        (self.frame_bind_group, self.frame_layout)
    }

    /// Where this kind marks its output's ink, when it [`KindHints::marks`](crate::runtime::KindHints::marks) and a
    /// covered pass reading it can use that: cleared and written by its last pass.
    pub fn marks(&self) -> Option<&'a PooledTexture> {
        self.marks
    }

    /// The frame's command encoder, for a pass the kind records itself (then
    /// [`PassContext::count_pass`] it).
    pub fn encoder(&mut self) -> &mut wgpu::CommandEncoder {
        self.encoder
    }

    /// Shader, layout and pipeline caches, for a kind's own pipelines.
    pub fn pipelines(&mut self) -> &mut PipelineCache {
        self.pipelines
    }

    /// Timestamp writes for a pass of this step: `first` records the begin, `last` the end;
    /// a pass in the middle of a multi-pass step records nothing.
    pub fn timestamps(
        &self,
        first: bool,
        last: bool,
    ) -> Option<wgpu::RenderPassTimestampWrites<'a>> {
        if !(first || last) {
            return None;
        }
        let timer = self.timer.as_ref()?;
        Some(wgpu::RenderPassTimestampWrites {
            query_set: timer.queries,
            beginning_of_pass_write_index: first.then_some(timer.begin),
            end_of_pass_write_index: last.then_some(timer.begin + 1),
        })
    }

    /// Passes encoded so far this frame: a step that encodes none recorded nothing.
    pub fn passes_so_far(&self) -> u32 {
        *self.passes
    }

    /// Counts a pass the kind recorded itself (on `encoder`, not through a `draw_*`).
    pub fn count_pass(&mut self) {
        *self.passes += 1;
    }

    /// The texture this node kept across frames under `key` (the light's depth map, the
    /// antialias coverage: static data of the camera, model and size), if the key is
    /// the same.
    pub fn kept_texture(&self, name: &str, key: u64) -> Option<wgpu::TextureView> {
        self.images.kept(name, key)
    }

    /// Keeps a texture of this node's across frames under `key` ([`PassContext::kept_texture`]).
    pub fn keep_texture(&mut self, name: &str, key: u64, view: wgpu::TextureView) {
        self.images.keep(name, key, view);
    }

    /// The frame's model depth ([`PassContext::model_depth`]), where a step drew one already
    /// (this frame, or the last of the same camera, model and size).
    pub fn drawn_model_depth(&self) -> Option<wgpu::TextureView> {
        self.model_depth.as_ref().map(|depth| depth.view.clone())
    }

    /// Makes `depth` the frame's model depth ([`PassContext::model_depth`]): the scene's own
    /// depth, drawn with the model depth's format and transform, which later covered passes
    /// test instead of drawing one.
    pub fn set_model_depth(&mut self, depth: PooledTexture) {
        *self.model_depth = Some(depth);
    }

    /// The formats of the outputs that are rendered this frame.
    pub fn output_formats(&self) -> Vec<Option<wgpu::TextureFormat>> {
        self.node
            .spec
            .outputs
            .iter()
            .zip(&self.outputs)
            .map(|(socket, view)| view.map(|_| super::formats::format_of(socket.ty)))
            .collect()
    }

    /// A scratch texture from the pool, for the duration of this step.
    pub fn scratch(
        &mut self,
        format: wgpu::TextureFormat,
        width: u32,
        height: u32,
    ) -> PooledTexture {
        self.pool.acquire_scratch(
            &self.gpu.device,
            TextureKey {
                format,
                width,
                height,
            },
        )
    }

    /// Returns a scratch texture to the pool.
    pub fn release(&mut self, texture: PooledTexture) {
        self.pool.release(texture);
    }

    /// The luminance texture named by the `Path` parameter `param`, or `None` when it is
    /// empty (the kind's built-in). Loaded once and cached; a file that cannot be read
    /// is an error naming the node, the parameter and the file.
    pub fn image_texture(&mut self, param: &str) -> Result<Option<ImageTexture>, RuntimeError> {
        let written = self.node.params.path(param);
        if written.is_empty() {
            return Ok(None);
        }
        self.images
            .luminance(self.gpu, self.base_dir, written)
            .map(Some)
            .map_err(|message| RuntimeError::Texture {
                node: self.node.id.clone(),
                message: format!("{param}: {message}"),
            })
    }

    /// The kind's texture `name`, rendered by its fragment entry `entry` into a
    /// `width`×`height` `Rgba16Float` target (with `groups` bound from group 1 on, as
    /// `extra` lays out group 2) the first time it is asked for, then kept by the
    /// renderer across frames: static data a procedural pattern does not recompute
    /// (the paper grain).
    pub fn baked_texture(
        &mut self,
        name: &'static str,
        entry: &'static str,
        (width, height): (u32, u32),
        extra: Option<&wgpu::BindGroupLayout>,
        groups: &[&wgpu::BindGroup],
    ) -> Result<ImageTexture, RuntimeError> {
        if let Some(texture) = self.images.baked(name) {
            return Ok(texture);
        }
        let format = wgpu::TextureFormat::Rgba16Float;
        let texture = self.gpu.device.create_texture(&texture_2d(
            name,
            (width, height),
            format,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        ));
        let baked = ImageTexture {
            view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            width,
            height,
        };
        let pipeline =
            self.fullscreen_pipeline(Fullscreen::fragment(entry), vec![Some(format)], extra)?;
        self.draw_fullscreen_with(&pipeline, groups, &[Some(&baked.view)], (true, false));
        self.images.insert_baked(name, baked.clone());
        Ok(baked)
    }

    /// The node's group-1 bind group over the given input views and the kind's samplers
    /// after them (cached while the same resources are bound).
    pub fn node_bind_group(&mut self, inputs: &[&wgpu::TextureView]) -> wgpu::BindGroup {
        let samplers = self.kind.samplers;
        let layout = self
            .pipelines
            .node_layout(&self.gpu.device, self.node.spec, samplers);
        let samplers: Vec<wgpu::Sampler> = samplers
            .iter()
            .map(|s| self.pipelines.sampler(&self.gpu.device, *s))
            .collect();
        self.pipelines.bind_group(
            &self.gpu.device,
            self.node.spec.kind,
            &layout,
            (&[self.params], inputs, &samplers),
        )
    }

    /// Whether a kernel over a pixel's adjacent neighbours may gather them
    /// (`shaders/shared/fullscreen.wgsl`): the adapter gathers ([`Gpu::gathers`]) and the
    /// frame is not supersampled, where its neighbours lie k pixels apart.
    pub fn gathers_neighbours(&self) -> bool {
        self.gpu.gathers && self.frame.supersample.x <= 1.0
    }

    /// A bind group of the kind's own (group 2 on, `layout` from
    /// [`PipelineCache::extra_layout`]) over `buffers` at bindings 0.., then `views`, then
    /// `samplers`; cached like the node groups, so a steady frame creates none.
    pub fn own_bind_group(
        &mut self,
        layout: &wgpu::BindGroupLayout,
        buffers: &[&wgpu::Buffer],
        views: &[&wgpu::TextureView],
        samplers: &[wgpu::Sampler],
    ) -> wgpu::BindGroup {
        self.pipelines.bind_group(
            &self.gpu.device,
            self.node.spec.kind,
            layout,
            (buffers, views, samplers),
        )
    }

    /// The full-screen pipeline of this kind with these entry points and depth use, for
    /// the given target formats, with a group 2 of the kind's own (`extra`, from
    /// [`PipelineCache::extra_layout`]) after the frame and node groups where given.
    /// Drawn by [`PassContext::draw_fullscreen_with`], or over a depth attachment by
    /// [`PassContext::draw_fullscreen_over`]. Cached by the typed key: a kind uses one
    /// `extra` layout per entry.
    pub fn fullscreen_pipeline(
        &mut self,
        entries: Fullscreen,
        targets: Vec<Option<wgpu::TextureFormat>>,
        extra: Option<&wgpu::BindGroupLayout>,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        let spec = self.node.spec;
        let device = &self.gpu.device;
        let frame_layout = self.frame_layout;
        let shaders = self.kind.shaders;
        let samplers = self.kind.samplers;
        let key = PipelineKey {
            kind: spec.kind,
            variant: Variant::Fullscreen(entries),
            targets: targets.clone(),
        };
        let pointwise = self.kind.shaders.pointwise;
        self.pipelines.pipeline(key, |cache| {
            if let Some(source) = pointwise {
                cache.add_pointwise(spec.kind, source)?;
            }
            let module = cache.module(device, spec.kind, &pass_source(&shaders))?;
            let node_layout = cache.node_layout(device, spec, samplers);
            let mut groups = vec![Some(frame_layout), Some(&node_layout)];
            groups.extend(extra.map(Some));
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(spec.kind),
                bind_group_layouts: &groups,
                immediate_size: 0,
            });
            Ok(fullscreen_render_pipeline_from(
                device,
                spec.kind,
                Some(&layout),
                (&module, entries.vertex, entries.fragment),
                &targets,
                entries.depth.map(DepthTest::state),
            ))
        })
    }

    /// One full-screen pass of fragment entry `fragment`: all inputs bound, all read
    /// outputs written. Where `fragment` is `fs_main` and the
    /// adapter cannot render an output's 32-bit float format, the kind's `fs_packed`
    /// entry writes it as bytes and a compute pass unpacks it (`float_targets`).
    pub fn fullscreen(&mut self, fragment: &'static str) -> Result<(), RuntimeError> {
        let targets = self.output_formats();
        check_target_limits(&self.node.id, &targets, self.gpu)?;
        let float32 = self.gpu.targets.float32;
        let packed: Vec<bool> = targets
            .iter()
            .map(|f| f.is_some_and(|f| needs_packing(float32, f)))
            .collect();
        let inputs = self.inputs.clone();
        let bind_group = self.node_bind_group(&inputs);
        let outputs = self.outputs.clone();
        if !packed.contains(&true) {
            let pipeline =
                self.fullscreen_pipeline(Fullscreen::fragment(fragment), targets, None)?;
            self.draw_fullscreen(&pipeline, &bind_group, &outputs, (true, true));
            return Ok(());
        }
        let single_channel = targets
            .iter()
            .zip(&packed)
            .all(|(f, p)| !p || *f == Some(wgpu::TextureFormat::R32Float));
        if fragment != "fs_main" || !single_channel {
            return Err(RuntimeError::Limits {
                node: self.node.id.clone(),
                message: format!(
                    "{} cannot render to {:?}, and this pass has no packed form",
                    self.gpu.describe(),
                    targets
                ),
            });
        }
        let packed_targets: Vec<Option<wgpu::TextureFormat>> = targets
            .iter()
            .zip(&packed)
            .map(|(f, p)| if *p { Some(PACKED_FORMAT) } else { *f })
            .collect();
        let pipeline =
            self.fullscreen_pipeline(Fullscreen::fragment("fs_packed"), packed_targets, None)?;
        let (width, height) = (self.frame.size.x as u32, self.frame.size.y as u32);
        let scratch: Vec<Option<PooledTexture>> = packed
            .iter()
            .map(|p| p.then(|| self.scratch(PACKED_FORMAT, width, height)))
            .collect();
        let views: Vec<Option<&wgpu::TextureView>> = outputs
            .iter()
            .zip(&scratch)
            .map(|(out, s)| s.as_ref().map(|s| &s.view).or(*out))
            .collect();
        self.draw_fullscreen(&pipeline, &bind_group, &views, (true, false));
        let unpacks: Vec<(&wgpu::TextureView, &wgpu::TextureView)> = scratch
            .iter()
            .zip(&outputs)
            .filter_map(|(s, out)| Some((&s.as_ref()?.view, (*out)?)))
            .collect();
        let count = unpacks.len();
        for (i, (from, to)) in unpacks.into_iter().enumerate() {
            self.unpack(Unpack::R32, from, to, i + 1 == count)?;
        }
        scratch.into_iter().flatten().for_each(|t| self.release(t));
        Ok(())
    }

    /// The group-2 layout of the kind's [`NodeKind::own_resources`] (cached by kind).
    pub fn own_resources_layout(&mut self) -> wgpu::BindGroupLayout {
        let entries: Vec<wgpu::BindGroupLayoutEntry> = self
            .kind
            .own_resources
            .iter()
            .enumerate()
            .map(|(binding, r)| r.layout_entry(binding as u32))
            .collect();
        self.pipelines
            .extra_layout(&self.gpu.device, self.node.spec.kind, &entries)
    }

    /// Records the model drawn with `pipeline` (depth only, the frame as group 0) into
    /// `depth`, cleared to `clear` first and kept; `first` opens the step's timing. The
    /// model depth, the light's depth map.
    pub fn draw_model_depth(
        &mut self,
        pipeline: &wgpu::RenderPipeline,
        depth: &wgpu::TextureView,
        clear: f32,
        first: bool,
    ) {
        let depth = wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        };
        let label = self.node.id.clone();
        self.draw_model(
            &label,
            pipeline,
            (&[], Some(depth)),
            (&[], None),
            (first, false),
        );
    }

    /// Records one pass that draws the model with `pipeline` into `attachments` (colour,
    /// depth): the frame as group 0, `groups` at their indices, each primitive's material
    /// at group `materials` where `pipeline` binds one (the G-buffer), `timing` as in
    /// [`PassContext::draw_fullscreen_with`]. A kind's draws of the model go through here.
    pub fn draw_model(
        &mut self,
        label: &str,
        pipeline: &wgpu::RenderPipeline,
        (color, depth): ModelAttachments<'_>,
        (groups, materials): (&[(u32, &wgpu::BindGroup)], Option<u32>),
        (first, last): (bool, bool),
    ) {
        let timestamp_writes = self.timestamps(first, last);
        let mut pass = self.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: color,
            depth_stencil_attachment: depth,
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, self.frame_bind_group, &[]);
        for (index, group) in groups {
            pass.set_bind_group(*index, *group, &[]);
        }
        self.scene.draw(&mut pass, materials);
        drop(pass);
        *self.passes += 1;
    }

    /// Clears one colour target in a pass of its own (no draw), counted as a
    /// conversion: GL's separate G-buffer clears, a kept background's zeros.
    pub fn clear_target(&mut self, view: &wgpu::TextureView, clear: wgpu::Color) {
        one_target_pass(self.encoder, "clear", (view, clear));
        *self.passes += 1;
        *self.conversion_passes += 1;
    }

    /// Records one full-screen triangle into `outputs` (cleared first).
    pub fn draw_fullscreen(
        &mut self,
        pipeline: &wgpu::RenderPipeline,
        bind_group: &wgpu::BindGroup,
        outputs: &[Option<&wgpu::TextureView>],
        timing: (bool, bool),
    ) {
        self.draw_fullscreen_with(pipeline, &[bind_group], outputs, timing);
    }

    /// Records one full-screen triangle into `outputs` (cleared first) with `groups`
    /// bound from group 1 on (the node group, then the kind's own). `first`/`last` say
    /// whether this pass opens or closes the step's timing.
    pub fn draw_fullscreen_with(
        &mut self,
        pipeline: &wgpu::RenderPipeline,
        groups: &[&wgpu::BindGroup],
        outputs: &[Option<&wgpu::TextureView>],
        timing: (bool, bool),
    ) {
        self.draw_fullscreen_over(&[pipeline], groups, outputs, None, timing);
    }

    /// [`PassContext::draw_fullscreen_with`] over a depth attachment (a pipeline from
    /// [`PassContext::fullscreen_pipeline`] with a [`DepthTest`]): `depth` is the texture ([`MODEL_DEPTH_FORMAT`])
    /// and whether this pass clears it first (to 1, unmarked); it is kept either way.
    /// A pass that discards where its output is the clear and writes depth 0 elsewhere
    /// marks the pixels a second pass testing `Equal` then shades alone (the despeckle
    /// pass, or a covered pass's background: [`PassContext::marks`]). `pipelines` are
    /// drawn in order in the one pass, each testing what the ones before wrote; over
    /// marks loaded from an earlier pass they test those, so a region step draws them
    /// under one scissor of its region's bounds, not one per band.
    pub fn draw_fullscreen_over(
        &mut self,
        pipelines: &[&wgpu::RenderPipeline],
        groups: &[&wgpu::BindGroup],
        outputs: &[Option<&wgpu::TextureView>],
        depth: Option<(&PooledTexture, bool)>,
        (first, last): (bool, bool),
    ) {
        let attachments = color_attachments(
            outputs,
            std::iter::repeat(wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)),
        );
        let timestamp_writes = self.timestamps(first, last);
        let mut pass = self.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(&self.node.id),
            color_attachments: &attachments,
            depth_stencil_attachment: depth.map(|(depth, marks)| {
                wgpu::RenderPassDepthStencilAttachment {
                    view: &depth.view,
                    depth_ops: Some(wgpu::Operations {
                        load: if marks {
                            wgpu::LoadOp::Clear(1.0)
                        } else {
                            wgpu::LoadOp::Load
                        },
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, self.frame_bind_group, &[]);
        for (index, group) in groups.iter().enumerate() {
            pass.set_bind_group(index as u32 + 1, *group, &[]);
        }
        // Unscissored, the triangle covers the target, whatever its size (the baked
        // paper grain's is not the frame's). Over marks kept from an earlier pass,
        // which lie in the region, one scissor of the region's bounds does.
        let rects = self.scissor.map(|region| match depth {
            Some((_, false)) => vec![region.bounds()],
            _ => region.rects(),
        });
        for pipeline in pipelines {
            pass.set_pipeline(pipeline);
            match &rects {
                Some(rects) => {
                    for rect in rects {
                        let (x, y, width, height) = rect.scissor();
                        pass.set_scissor_rect(x, y, width, height);
                        pass.draw(0..3, 0..1);
                    }
                }
                None => pass.draw(0..3, 0..1),
            }
        }
        drop(pass);
        *self.passes += 1;
    }
}

impl PassContext<'_> {
    /// Records the compute pass that turns `packed` into `out`; `last` says whether it
    /// closes the step's GPU timing.
    pub fn unpack(
        &mut self,
        what: Unpack,
        packed: &wgpu::TextureView,
        out: &wgpu::TextureView,
        last: bool,
    ) -> Result<(), RuntimeError> {
        let (binding, format) = what.binding();
        let device = &self.gpu.device;
        let layout = self.pipelines.extra_layout(
            device,
            match what {
                Unpack::R32 => "float_targets.r32_layout",
                Unpack::PositionFromDepth => "float_targets.position_layout",
            },
            &[
                texture_entry(0, wgpu::ShaderStages::COMPUTE),
                wgpu::BindGroupLayoutEntry {
                    binding,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format,
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                },
            ],
        );
        let frame_layout = self.frame_layout;
        let pipeline = self
            .pipelines
            .compute_pipeline("float_targets", what.entry(), |cache| {
                let module = cache.module(device, "runtime/float_targets", UNPACK_WGSL)?;
                let pipeline_layout =
                    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("float_targets.layout"),
                        bind_group_layouts: &[Some(frame_layout), Some(&layout)],
                        immediate_size: 0,
                    });
                Ok(
                    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some("float_targets.pipeline"),
                        layout: Some(&pipeline_layout),
                        module: &module,
                        entry_point: Some(what.entry()),
                        compilation_options: Default::default(),
                        cache: None,
                    }),
                )
            })?;
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("float_targets.group"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(packed),
                },
                wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(out),
                },
            ],
        });
        let (width, height) = (self.frame.size.x as u32, self.frame.size.y as u32);
        let timestamp_writes =
            self.timer
                .as_ref()
                .filter(|_| last)
                .map(|timer| wgpu::ComputePassTimestampWrites {
                    query_set: timer.queries,
                    beginning_of_pass_write_index: None,
                    end_of_pass_write_index: Some(timer.begin + 1),
                });
        let mut pass = self
            .encoder
            .begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&self.node.id),
                timestamp_writes,
            });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, self.frame_bind_group, &[]);
        pass.set_bind_group(1, &group, &[]);
        pass.dispatch_workgroups(width.div_ceil(8), height.div_ceil(8), 1);
        drop(pass);
        *self.passes += 1;
        *self.conversion_passes += 1;
        Ok(())
    }
}

/// Colour attachments over `outputs`, each loaded as its op of `loads` says (cleared to a
/// colour, or kept), and stored.
pub fn color_attachments<'a>(
    outputs: &[Option<&'a wgpu::TextureView>],
    loads: impl Iterator<Item = wgpu::LoadOp<wgpu::Color>>,
) -> Vec<Option<wgpu::RenderPassColorAttachment<'a>>> {
    outputs
        .iter()
        .zip(loads)
        .map(|(view, load)| {
            view.map(|view| wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                },
            })
        })
        .collect()
}
