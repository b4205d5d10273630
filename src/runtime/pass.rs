//! The context a node kind's passes are encoded in: [`PassContext`] hands a pass its
//! input and output views, its parameter buffer, scratch textures from the pool and the
//! frame's shared state, and draws the model for it. Its full-screen passes are in
//! `fullscreen.rs` (with GL's unpacking of float targets), its covered passes (the
//! model's pixels only) in `covered.rs`.

use std::path::Path;

use crate::graph::{Node, SocketType};

use super::formats::texture_2d;
use super::frame::FrameUniforms;
use super::gpu::Gpu;
use super::gpu_scene::GpuScene;
use super::images::{ImageCache, ImageTexture};
use super::kind_shaders::KindShaders;
use super::pipelines::{Fullscreen, OwnResource, PipelineCache, SamplerSpec};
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
        self.image_of(param, |images, base_dir, written, gpu| {
            images.luminance(gpu, base_dir, written)
        })
    }

    /// The pixels of the image file the `Path` parameter `param` names, decoded on the
    /// CPU (`ImageCache::decoded`); `None` where it is empty.
    pub fn decoded_image(
        &mut self,
        param: &str,
    ) -> Result<Option<std::sync::Arc<image::RgbaImage>>, RuntimeError> {
        self.image_of(param, |images, base_dir, written, _| {
            images.decoded(base_dir, written)
        })
    }

    /// What `read` makes of the image `param` names, its error named by the node and
    /// the parameter; `None` where the path is empty.
    fn image_of<T>(
        &mut self,
        param: &str,
        read: impl FnOnce(&mut ImageCache, Option<&Path>, &str, &Gpu) -> Result<T, String>,
    ) -> Result<Option<T>, RuntimeError> {
        let written = self.node.params.path(param);
        if written.is_empty() {
            return Ok(None);
        }
        read(&mut *self.images, self.base_dir, written, self.gpu)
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
