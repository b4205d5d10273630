//! What a node kind implements to run, and the context a pass is encoded in.
//!
//! A node declares; the runtime allocates (STYLE §2): the context hands a pass its input
//! views, its output views, its parameter buffer and scratch textures from the pool; a
//! kind never creates textures itself and never names another node.

use std::path::Path;

use crate::graph::{Node, NodeSpec, ParamSet, SocketType};
use crate::scene::Model;

use super::float_targets::{needs_packing, Unpack, PACKED_FORMAT};
use super::formats::texture_2d;
use super::frame::FrameUniforms;
use super::gpu::Gpu;
use super::gpu_scene::{GpuScene, MeshPipeline};
use super::images::{ImageCache, ImageTexture};
use super::pipelines::{
    check_target_limits, fullscreen_render_pipeline_from, texture_entry, PipelineCache,
    PipelineKey, SamplerSpec,
};
use super::pool::{PooledTexture, TextureKey, TexturePool};
use super::region::{Rect, Region};
use super::RuntimeError;

/// A node kind's implementation: its declaration, its WGSL, its uniform bytes and how
/// it encodes its pass (by default one full-screen pass over all inputs and outputs).
pub trait NodeKind: Sync {
    /// The declaration (sockets, parameters, docs).
    fn spec(&self) -> &'static NodeSpec;

    /// The WGSL source of `shaders/<kind>.wgsl`, embedded at build time.
    fn wgsl(&self) -> &'static str;

    /// The bytes of the shader's `Params` uniform (a `#[repr(C)]` struct, a multiple of
    /// 16 bytes) for these parameter values.
    fn uniform(&self, params: &ParamSet) -> Vec<u8>;

    /// A pointwise kind (its output pixel depends only on the same pixel of its inputs)
    /// returns the WGSL of `shaders/pointwise/<kind>.wgsl`: its `Params`, an `Out` struct
    /// with one `vec4<f32>` field per output socket, and
    /// `fn apply(params: Params, pixel: vec2<i32>, <one vec4<f32> per input>) -> Out`.
    /// Its own pass calls `apply`; the runtime may also put a whole chain of such kinds
    /// into one generated pass (`plan::fuse`, `runtime::generate`). Its `encode` must be
    /// the default: one full-screen pass, after [`NodeKind::prepare`] where it has
    /// resources of its own.
    fn pointwise(&self) -> Option<&'static str> {
        None
    }

    /// Which function of the pointwise module a fused pass calls for these parameters,
    /// and which fragment entry its own pass draws: `apply` and `fs_main` unless a
    /// choice selects others (`shadow_map`'s filter: one function per filter, so none
    /// runs another's branch, which a software adapter pays for).
    fn pointwise_entry(&self, _params: &ParamSet) -> PointwiseEntry {
        PointwiseEntry::default()
    }

    /// Whether a pointwise kind's result is a continuous function of input `index` (no
    /// threshold, floor or branch on it), so a small change of it (the half float's
    /// rounding) moves the result about as little: a fused pass then passes the value
    /// to it unrounded, unless the result goes on to an input that is not
    /// (`runtime::generate`). Default: not continuous, the safe answer.
    fn continuous_in(&self, _index: usize) -> bool {
        false
    }

    /// Whether a pointwise kind's `apply` reads its `pixel` argument (stroke patterns,
    /// tiled paper): then its value off the model differs from pixel to pixel even where
    /// its inputs are constant there. `tests/fusion.rs` checks it against the module.
    fn uses_pixel(&self) -> bool {
        false
    }

    /// Textures and samplers of its own that a pointwise kind's `apply` takes after its
    /// inputs, in this order (textures first): the light's depth map and its comparison
    /// sampler, the paper image. [`NodeKind::prepare`] makes them each frame; its own
    /// pass binds them as group 2, a fused pass in its group 1.
    fn own_resources(&self) -> &'static [OwnResource] {
        &[]
    }

    /// Makes this frame's [`NodeKind::own_resources`], encoding whatever passes they
    /// need first (the depth pass from the light, a one-time bake); the first such pass
    /// opens the step's timing (`ctx.timestamps(true, false)`), the pass that reads them
    /// closes it. `ctx.inputs` may be neutral textures here (a fused pass reads the real
    /// ones): only the resources may depend on the parameters and the frame.
    fn prepare(&self, _ctx: &mut PassContext<'_>) -> Result<Prepared, RuntimeError> {
        Ok(Prepared::default())
    }

    /// The value of output `socket` on every pixel the model does not cover, where it
    /// is one constant there (the G-buffer's cleared targets; a lookup that shades only
    /// the model's pixels over a clear), so a fused pass can draw those pixels with it
    /// as a constant, which the shader compiler folds, and shade the model's alone
    /// (`Generated::cover`). Default: none.
    fn off_model(&self, _socket: &str) -> Option<[f32; 4]> {
        None
    }

    /// Whether its outputs, with these parameters, are the model's front surface as
    /// `shaders/shared/surface.wgsl` computes it, where the frame's depth of the model
    /// ([`PassContext::cover_depth`]) finds it: then a generated pass that draws the
    /// model over that depth computes the ones it reads itself ([`Plan::drawn`](crate::plan::Plan::drawn)), and
    /// the node writes only those other passes load. Default: no (the scene says yes).
    fn surface(&self, _params: &ParamSet) -> bool {
        false
    }

    /// For an output of view-space positions: the output of the same node with their
    /// linear view depth (the far plane's off the model), from which
    /// `frame::position_from_depth` rebuilds the position at each pixel. Default: none
    /// (the scene says `depth`).
    fn depth_of_position(&self, _socket: &str) -> Option<&'static str> {
        None
    }

    /// Whether input `index`, a position, may be read as its producer's
    /// [`NodeKind::depth_of_position`] instead, the shader rebuilding each position it
    /// loads ([`PassContext::input_types`] says which it got): the producer then stores
    /// 4 bytes a pixel it often writes anyway, not 16
    /// ([`Plan::positions_from_depth`](crate::plan::Plan::positions_from_depth)).
    /// Default: no.
    fn rebuilds_position(&self, _index: usize) -> bool {
        false
    }

    /// Whether a pointwise kind's outputs, with these parameters, do not depend on input
    /// `index` at all where its other inputs have the values `known` (`Some` where one
    /// is a known constant: its value off the model, [`NodeKind::off_model`]): paper at
    /// opacity 1 over no coverage shows the paper alone. A fused pass's background (its
    /// pixels off the model) then does not vary with that input where it reaches the
    /// root only through such inputs: its kept background is not drawn again where the
    /// input varies, and the input's producer marks nothing for it
    /// (`Renderer::kept_background`). Default: it depends (the safe answer).
    fn ignores_input(
        &self,
        _params: &ParamSet,
        _index: usize,
        _known: &[Option<[f32; 4]>],
    ) -> bool {
        false
    }

    /// Whether every output is one value on all the pixels the model does not cover (the
    /// G-buffer: zeros, or the far plane's depth), whatever the parameters.
    fn constant_off_model(&self) -> bool {
        false
    }

    /// For a neighbourhood kind whose outputs are 0 wherever its inputs are constant
    /// over its whole kernel: how far (frame pixels, at supersampling `factor`) the
    /// kernel reaches. The runtime then draws its passes only over the pixels where
    /// the inputs can vary, grown by that (`runtime::region`), and leaves the rest to
    /// the clear, 0. `None` (the default): drawn full-screen.
    fn reach(&self, _params: &ParamSet, _factor: u32) -> Option<u32> {
        None
    }

    /// Whether, with these parameters and [`PassContext::marks`] given, its last pass
    /// also marks there (depth 0 over the clear of 1) every pixel where its one output
    /// can be other than 0. A covered pass whose kept background varies only with that
    /// output then draws it again on those pixels alone, not on the whole region
    /// (`Backdrop::OverMarks`). Default: no.
    fn marks(&self, _params: &ParamSet) -> bool {
        false
    }

    /// Encodes the node's passes.
    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        let fragment = self.pointwise_entry(&ctx.node.params).fragment;
        if self.own_resources().is_empty() {
            ctx.fullscreen(fragment)
        } else {
            ctx.fullscreen_with_own_resources(fragment)
        }
    }

    /// Samplers the kind's shader binds in group 1 after its input textures (binding
    /// `inputs + 1`, then on), in this order; the runtime creates, caches and binds them.
    /// Declaring any makes the kind's filterable inputs bind as filterable textures, so
    /// the shader may `textureSample` them (and gather any input with
    /// [`SamplerSpec::NEAREST_CLAMP`]). Default: none (inputs are `textureLoad`ed).
    fn samplers(&self) -> &'static [SamplerSpec] {
        &[]
    }

    /// Its parameters for a frame rendered at `factor`× the output size in each direction
    /// (supersampling), so the look stays the same in output pixels: lengths in pixels
    /// (widths, spacings, dilation passes) multiplied by `factor`. `None` (the default):
    /// nothing of the kind is measured in pixels.
    fn supersampled(&self, _params: &ParamSet, _factor: u32) -> Option<ParamSet> {
        None
    }

    /// How many passes its [`NodeKind::encode`] runs with these parameters at most,
    /// for the limit a frame's plan is checked against ([`crate::plan::Limits`]).
    /// Default: one.
    fn passes(&self, _params: &ParamSet) -> u64 {
        1
    }

    /// Bytes of the scratch textures its passes borrow at `width`×`height` (depth
    /// attachments, ping-pong targets), for the memory estimate made before a frame.
    fn scratch_bytes(&self, _params: &ParamSet, _width: u32, _height: u32) -> u64 {
        0
    }

    /// For the node that owns the camera and light (the scene): this frame's uniforms.
    fn frame_uniforms(
        &self,
        _params: &ParamSet,
        _model: &Model,
        _width: u32,
        _height: u32,
    ) -> Option<Result<FrameUniforms, RuntimeError>> {
        None
    }
}

/// The depth test and clear of [`PassContext::cover_depth`] for a frame: the G-buffer's
/// (`Greater` and 0 for reversed-Z).
fn cover_compare(frame: &FrameUniforms) -> (wgpu::CompareFunction, f32) {
    if frame.depth_range.w > 0.5 {
        (wgpu::CompareFunction::Greater, 0.0)
    } else {
        (wgpu::CompareFunction::Less, 1.0)
    }
}

/// The runtime's depth-only pass of the model ([`PassContext::cover_depth`]).
const COVER_WGSL: &str = include_str!("../../shaders/runtime/cover.wgsl");

/// The format of [`PassContext::cover_depth`].
pub const COVER_DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A texture or sampler of a pointwise kind's own ([`NodeKind::own_resources`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OwnResource {
    /// A depth texture (`texture_depth_2d`), read only through a comparison sampler.
    DepthTexture,
    /// A float texture read with `textureLoad` (`texture_2d<f32>`, unfilterable).
    Texture,
    /// A comparison sampler (`sampler_comparison`).
    ComparisonSampler,
}

impl OwnResource {
    /// Its WGSL type, as a binding and as an `apply` argument.
    pub fn wgsl_type(self) -> &'static str {
        match self {
            OwnResource::DepthTexture => "texture_depth_2d",
            OwnResource::Texture => "texture_2d<f32>",
            OwnResource::ComparisonSampler => "sampler_comparison",
        }
    }

    /// Whether it binds as a sampler (after every texture of its group).
    pub fn is_sampler(self) -> bool {
        matches!(self, OwnResource::ComparisonSampler)
    }

    /// Its bind group layout entry at `binding`, for the fragment stage.
    pub fn layout_entry(self, binding: u32) -> wgpu::BindGroupLayoutEntry {
        let ty = match self {
            OwnResource::DepthTexture => wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Depth,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            OwnResource::Texture => return texture_entry(binding, wgpu::ShaderStages::FRAGMENT),
            OwnResource::ComparisonSampler => {
                wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison)
            }
        };
        wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty,
            count: None,
        }
    }
}

/// A frame's [`NodeKind::own_resources`], made by [`NodeKind::prepare`].
#[derive(Default)]
pub struct Prepared {
    /// The textures, in declaration order.
    pub views: Vec<wgpu::TextureView>,
    /// The samplers, in declaration order.
    pub samplers: Vec<wgpu::Sampler>,
    /// Scratch textures behind `views`, given back to the pool once the pass that reads
    /// them is recorded.
    pub scratch: Vec<PooledTexture>,
}

/// A pointwise kind's entry points for some parameter values
/// ([`NodeKind::pointwise_entry`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PointwiseEntry {
    /// The function of its pointwise module a fused pass calls.
    pub apply: &'static str,
    /// The fragment entry of its own pass (`""`: `fs_main`).
    pub fragment: &'static str,
}

impl Default for PointwiseEntry {
    fn default() -> Self {
        PointwiseEntry {
            apply: "apply",
            fragment: "",
        }
    }
}

/// Where the renderer finds the implementation of a kind: the node registry, or a test's
/// own set. Passed in, so the runtime depends on no particular list of kinds.
pub trait KindCatalog: Sync {
    /// The implementation of `kind`, if this catalog has it.
    fn implementation(&self, kind: &str) -> Option<&'static dyn NodeKind>;
}

/// Timestamp slots of the current step, when the adapter can time passes.
pub struct StepTimer<'a> {
    /// The frame's query set.
    pub queries: &'a wgpu::QuerySet,
    /// Index of this step's "begin" query; "end" is the next one.
    pub begin: u32,
}

/// What a covered pass ([`PassContext::draw_cover`]) puts under the model.
pub enum Backdrop<'p> {
    /// The targets cleared to one value each: a uniform background.
    Clear(&'p [wgpu::Color]),
    /// The targets cleared, then `fs_background` (this pipeline) drawn on every pixel.
    Draw(&'p wgpu::RenderPipeline),
    /// The targets as they are (a kept background copied in), with `fs_background`
    /// (this pipeline) drawn again over the region where inputs vary this frame.
    Over(&'p wgpu::RenderPipeline, Option<Region>),
    /// The same, drawn (this pipeline: `fs_background` under an `Equal` test) only on
    /// the pixels of the region marked in this depth ([`NodeKind::marks`]): elsewhere
    /// the one input that varies there is 0, as off the region.
    OverMarks(&'p wgpu::RenderPipeline, Region, &'p wgpu::TextureView),
}

/// Everything a node's `encode` may use.
pub struct PassContext<'a> {
    /// Device and queue.
    pub gpu: &'a Gpu,
    /// The frame's one command encoder.
    pub encoder: &'a mut wgpu::CommandEncoder,
    /// The node being encoded (id, spec, checked parameters).
    pub node: &'a Node,
    /// One view per input socket (a neutral 1×1 texture where an optional input is open).
    pub inputs: Vec<&'a wgpu::TextureView>,
    /// What each input's texture holds: its socket's type, or `Depth` for a position
    /// read as its depth ([`NodeKind::rebuilds_position`]).
    pub input_types: Vec<SocketType>,
    /// Whether each input is its producer's texture: false where an optional input is
    /// open (or in the `prepare` of a fused pass's member, whose inputs are all neutral).
    pub connected: Vec<bool>,
    /// One view per output socket, `None` when nothing reads that output.
    pub outputs: Vec<Option<&'a wgpu::TextureView>>,
    /// The node's parameter uniform buffer.
    pub params: &'a wgpu::Buffer,
    /// Group 0: the frame uniforms.
    pub frame_bind_group: &'a wgpu::BindGroup,
    /// Layout of group 0.
    pub frame_layout: &'a wgpu::BindGroupLayout,
    /// This frame's uniform values (CPU copy, for kinds that derive matrices).
    pub frame: &'a FrameUniforms,
    /// The model on the GPU.
    pub scene: &'a GpuScene,
    /// Shader, layout and pipeline caches.
    pub pipelines: &'a mut PipelineCache,
    /// Scratch textures.
    pub pool: &'a mut TexturePool,
    /// GPU timing of this step, if available.
    pub timer: Option<StepTimer<'a>>,
    /// Passes encoded so far this frame.
    pub passes: &'a mut u32,
    /// Of those, float-target conversions (unpacking, separate clears).
    pub conversion_passes: &'a mut u32,
    /// The frame's [`PassContext::cover_depth`], once a step has drawn it.
    pub cover: &'a mut Option<PooledTexture>,
    /// Where a kind that [`NodeKind::marks`] marks its output's ink, when a covered
    /// pass reading it can use that: cleared and written by its last pass.
    pub marks: Option<&'a PooledTexture>,
    /// Where this step's outputs can be other than 0 ([`NodeKind::reach`]): its
    /// full-screen draws are cut to it; `None`: the whole frame.
    pub scissor: Option<Region>,
    /// The implementation of this node's kind.
    pub kind: &'a dyn NodeKind,
    /// Image files loaded by path (paper textures).
    pub images: &'a mut ImageCache,
    /// Where relative `Path` parameters resolve (the graph file's directory).
    pub base_dir: Option<&'a Path>,
}

impl<'a> PassContext<'a> {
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
        let pipeline = self.fullscreen_pipeline_with(entry, vec![Some(format)], extra)?;
        self.draw_fullscreen_with(&pipeline, groups, &[Some(&baked.view)], (true, false));
        self.images.insert_baked(name, baked.clone());
        Ok(baked)
    }

    /// The node's group-1 bind group over the given input views and the kind's samplers
    /// after them (cached while the same resources are bound).
    pub fn node_bind_group(&mut self, inputs: &[&wgpu::TextureView]) -> wgpu::BindGroup {
        let samplers = self.kind.samplers();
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

    /// The full-screen pipeline of this kind for the given target formats.
    pub fn fullscreen_pipeline(
        &mut self,
        variant: &'static str,
        targets: Vec<Option<wgpu::TextureFormat>>,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        self.fullscreen_pipeline_with(variant, targets, None)
    }

    /// The full-screen pipeline of this kind with a group 2 of the kind's own (`extra`,
    /// from [`PipelineCache::extra_layout`]) after the frame and node groups.
    pub fn fullscreen_pipeline_with(
        &mut self,
        variant: &'static str,
        targets: Vec<Option<wgpu::TextureFormat>>,
        extra: Option<&wgpu::BindGroupLayout>,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        self.fullscreen_pipeline_over(variant, targets, extra, None)
    }

    /// [`PassContext::fullscreen_pipeline_with`] in a pass with a depth attachment used
    /// as `depth` says ([`depth_test`](crate::runtime::depth_test); drawn by [`PassContext::draw_fullscreen_over`]).
    /// Pipelines are cached by variant: a kind builds each variant with one `depth`.
    pub fn fullscreen_pipeline_over(
        &mut self,
        variant: &'static str,
        targets: Vec<Option<wgpu::TextureFormat>>,
        extra: Option<&wgpu::BindGroupLayout>,
        depth: Option<wgpu::DepthStencilState>,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        self.fullscreen_pipeline_at("vs_main", variant, targets, extra, depth)
    }

    /// [`PassContext::fullscreen_pipeline_over`] with the kind's vertex entry `vertex`
    /// (a full-screen triangle at another depth, to test marks against), which the
    /// variant then always has.
    pub fn fullscreen_pipeline_at(
        &mut self,
        vertex: &'static str,
        variant: &'static str,
        targets: Vec<Option<wgpu::TextureFormat>>,
        extra: Option<&wgpu::BindGroupLayout>,
        depth: Option<wgpu::DepthStencilState>,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        let spec = self.node.spec;
        let device = &self.gpu.device;
        let frame_layout = self.frame_layout;
        let wgsl = self.kind.wgsl();
        let samplers = self.kind.samplers();
        let key = PipelineKey {
            kind: spec.kind,
            variant,
            targets: targets.clone(),
        };
        let pointwise = self.kind.pointwise();
        self.pipelines.pipeline(key, |cache| {
            if let Some(source) = pointwise {
                cache.add_pointwise(spec.kind, source)?;
            }
            let module = cache.module(device, spec.kind, wgsl)?;
            let node_layout = cache.node_layout(device, spec, samplers);
            let mut groups = vec![Some(frame_layout), Some(&node_layout)];
            groups.extend(extra.map(Some));
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(spec.kind),
                bind_group_layouts: &groups,
                immediate_size: 0,
            });
            let fragment = if variant.is_empty() {
                "fs_main"
            } else {
                variant
            };
            Ok(fullscreen_render_pipeline_from(
                device,
                spec.kind,
                Some(&layout),
                (&module, vertex, fragment),
                &targets,
                depth,
            ))
        })
    }

    /// One full-screen pass: all inputs bound, all read outputs written. `variant`
    /// selects a fragment entry point other than `fs_main` when not empty. Where the
    /// adapter cannot render an output's 32-bit float format, the kind's `fs_packed`
    /// entry writes it as bytes and a compute pass unpacks it (`float_targets`).
    pub fn fullscreen(&mut self, variant: &'static str) -> Result<(), RuntimeError> {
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
            let pipeline = self.fullscreen_pipeline(variant, targets)?;
            self.draw_fullscreen(&pipeline, &bind_group, &outputs, (true, true));
            return Ok(());
        }
        let single_channel = targets
            .iter()
            .zip(&packed)
            .all(|(f, p)| !p || *f == Some(wgpu::TextureFormat::R32Float));
        if !variant.is_empty() || !single_channel {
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
        let pipeline = self.fullscreen_pipeline("fs_packed", packed_targets)?;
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

    /// A pointwise kind's own pass with resources of its own: [`NodeKind::prepare`],
    /// then one full-screen pass of fragment entry `variant` (`""`: `fs_main`) with them
    /// bound as group 2.
    pub fn fullscreen_with_own_resources(
        &mut self,
        variant: &'static str,
    ) -> Result<(), RuntimeError> {
        let kind = self.kind;
        let passes_before = *self.passes;
        let prepared = kind.prepare(self)?;
        let layout = self.own_resources_layout();
        let views: Vec<&wgpu::TextureView> = prepared.views.iter().collect();
        let own_group = self.own_bind_group(&layout, &[], &views, &prepared.samplers);
        let targets = self.output_formats();
        check_target_limits(&self.node.id, &targets, self.gpu)?;
        let pipeline = self.fullscreen_pipeline_with(variant, targets, Some(&layout))?;
        let inputs = self.inputs.clone();
        let node_group = self.node_bind_group(&inputs);
        let outputs = self.outputs.clone();
        let first = *self.passes == passes_before;
        self.draw_fullscreen_with(
            &pipeline,
            &[&node_group, &own_group],
            &outputs,
            (first, true),
        );
        prepared.scratch.into_iter().for_each(|t| self.release(t));
        Ok(())
    }

    /// The group-2 layout of the kind's [`NodeKind::own_resources`] (cached by kind).
    pub fn own_resources_layout(&mut self) -> wgpu::BindGroupLayout {
        let entries: Vec<wgpu::BindGroupLayoutEntry> = self
            .kind
            .own_resources()
            .iter()
            .enumerate()
            .map(|(binding, r)| r.layout_entry(binding as u32))
            .collect();
        self.pipelines
            .extra_layout(&self.gpu.device, self.kind.spec().kind, &entries)
    }

    /// The camera's depth of the model (the runtime's `shaders/runtime/cover.wgsl`, the
    /// G-buffer's transform) in one depth-only pass. A pass that then draws the model
    /// again under an `Equal` test against it ([`PassContext::draw_cover`]) shades each pixel the G-buffer covers once, and no
    /// other: on a software adapter, where a shader costs its every instruction on every
    /// pixel of a full-screen pass, branches included, that leaves the background to the
    /// clear. One per frame: the first step that asks draws it (each draw cost about
    /// 0.65 ms on lavapipe at 512²), the later ones reuse it. `first`: this step's timing
    /// is still to be opened; returned with whether it still is (nothing drawn).
    pub fn cover_depth(&mut self, first: bool) -> Result<(wgpu::TextureView, bool), RuntimeError> {
        if let Some(cover) = &self.cover {
            return Ok((cover.view.clone(), first));
        }
        let (compare, clear) = cover_compare(self.frame);
        let key = PipelineKey {
            kind: "runtime/cover",
            // The depth test is part of the pipeline: one variant per direction.
            variant: if compare == wgpu::CompareFunction::Greater {
                "reversed"
            } else {
                ""
            },
            targets: Vec::new(),
        };
        let device = &self.gpu.device;
        let frame_layout = self.frame_layout;
        let pipeline = self.pipelines.pipeline(key, |cache| {
            let module = cache.module(device, "runtime/cover", COVER_WGSL)?;
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("cover"),
                bind_group_layouts: &[Some(frame_layout)],
                immediate_size: 0,
            });
            Ok(MeshPipeline {
                label: "cover",
                layout: &layout,
                module: &module,
                vertex_entry: "vs_cover",
                fragment: None,
                depth_format: COVER_DEPTH,
                depth_compare: compare,
            }
            .build(device))
        })?;
        let (width, height) = (self.frame.size.x as u32, self.frame.size.y as u32);
        let depth = self.scratch(COVER_DEPTH, width, height);
        self.draw_model_depth(&pipeline, &depth.view, clear, first);
        let view = depth.view.clone();
        *self.cover = Some(depth);
        Ok((view, false))
    }

    /// Records the model drawn with `pipeline` (depth only, the frame as group 0) into
    /// `depth`, cleared to `clear` first and kept; `first` opens the step's timing. The
    /// cover, the light's depth map.
    pub fn draw_model_depth(
        &mut self,
        pipeline: &wgpu::RenderPipeline,
        depth: &wgpu::TextureView,
        clear: f32,
        first: bool,
    ) {
        let timestamp_writes = self.timestamps(first, false);
        let mut pass = self.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(&self.node.id),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, self.frame_bind_group, &[]);
        self.scene.draw(&mut pass, None);
        drop(pass);
        *self.passes += 1;
    }

    /// Records a generated pass's `fs_main` on the model's pixels (`pipeline`,
    /// `generate::FusedPass::main`) into `outputs` over what `backdrop` puts under it
    /// (the pixels off the model), over `depth` (from [`PassContext::cover_depth`]);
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

    /// Clears one colour target in a pass of its own (no draw), counted as a
    /// conversion: GL's separate G-buffer clears, a kept background's zeros.
    pub fn clear_target(&mut self, view: &wgpu::TextureView, clear: wgpu::Color) {
        self.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("clear"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        *self.passes += 1;
        *self.conversion_passes += 1;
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
    /// [`PassContext::fullscreen_pipeline_over`]): `depth` is the texture ([`COVER_DEPTH`])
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
