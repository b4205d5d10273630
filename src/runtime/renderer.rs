//! The renderer: the long-lived GPU state every frame is rendered with (device,
//! caches, pool, the uploaded model), its settings, and the public entry points
//! ([`Renderer::render`], [`Renderer::frame`], [`Renderer::read_back`]).

use std::collections::HashMap;
use std::time::Instant;

use crate::graph::{Endpoint, Graph, Node, SocketType};
use crate::plan::Limits;
use crate::scene::{Model, Vertex};
use crate::untrusted::Confinement;

use super::background::Backgrounds;
use super::display::{DisplayTexture, Displays};
use super::error::ErrorScopes;
use super::frame::{FrameTexture, FrameUniforms};
use super::generate::FusedPipelines;
use super::gpu::Gpu;
use super::gpu_scene::GpuScene;
use super::images::ImageCache;
use super::in_flight::{PendingFrame, RenderedFrame, SpareBuffers};
use super::kind::{shaders_of, KindCatalog};
use super::pipelines::{uniform_entry, PipelineCache};
use super::playback::{Change, Playback, PoseTarget};
use super::pool::{PooledTexture, TexturePool};
use super::profile::Timestamps;
use super::readback::{map_read, Image, Readback};
use super::region::{in_view, Region, Shape};
use super::resources::{neutral_textures, UniformBuffer};
use super::retained::Retained;
use super::shader::ShaderOverrides;
use super::stats::FrameStats;
use super::supersample::MAX_SUPERSAMPLE;
use super::RuntimeError;

/// A frame's requested sockets as GPU textures, and what the frame cost.
pub struct Frame {
    /// One texture per root, in the order asked for.
    pub outputs: Vec<FrameTexture>,
    /// Per-node states and timings.
    pub stats: FrameStats,
}

/// The default memory budget of a frame: textures plus the readback of the image.
pub const DEFAULT_MEMORY_BUDGET: u64 = 4 << 30;

/// Long-lived GPU state: device, caches, pool, the uploaded model.
///
/// Its parts live in the files of the jobs that use them: planning a frame
/// (`frame_plan.rs`), encoding it (`encode/`), what incremental mode keeps
/// (`retained.rs`), kept backgrounds (`background.rs`), timing (`profile.rs`).
pub struct Renderer {
    pub(super) gpu: Gpu,
    pub(super) kinds: &'static dyn KindCatalog,
    pub(super) memory_budget: u64,
    pub(super) pipelines: PipelineCache,
    pub(super) pool: TexturePool,
    pub(super) frame_layout: wgpu::BindGroupLayout,
    pub(super) frame_buffer: UniformBuffer,
    pub(super) frame_bind_group: wgpu::BindGroup,
    /// Display textures of sockets (the editor's previews).
    pub(super) displays: Displays,
    pub(super) params_buffers: HashMap<String, UniformBuffer>,
    pub(super) neutral: HashMap<SocketType, wgpu::TextureView>,
    pub(super) model: Model,
    /// The clip playing and the time shown (`playback.rs`).
    pub(super) playback: Playback,
    /// Bumped on every [`Renderer::set_model`] and every new pose: part of every node's
    /// cache key.
    pub(super) model_version: u64,
    pub(super) scene: GpuScene,
    pub(super) images: ImageCache,
    pub(super) incremental: bool,
    /// Node outputs kept between incremental frames.
    pub(super) retained: Retained,
    pub(super) timestamps: Option<Timestamps>,
    /// Copy buffers of frames already read, for the next readbacks.
    pub(super) spare_readbacks: SpareBuffers,
    /// Check every float output for NaN/Inf after its pass (`--check-finite`).
    pub(super) check_finite: bool,
    /// Whether chains of pointwise nodes run as one generated pass.
    pub(super) fuse: bool,
    /// Whether frames time their passes with GPU timestamp queries (where the adapter
    /// has them).
    pub(super) profile: bool,
    /// The generated passes' pipelines, by structure.
    pub(super) fused: FusedPipelines,
    /// Backgrounds of covered passes, uniform or kept by pixel.
    pub(super) backgrounds: Backgrounds,
    /// The last frame's model depth (`PassContext::model_depth`) with the frame version it was
    /// drawn for; a frame of the same camera, model and size reuses it, so a slider (or
    /// a steady frame of `bench --speed`) draws no depth pass of the model: static
    /// data, like the light's map and the kept backgrounds.
    pub(super) kept_model_depth: Option<(u64, PooledTexture)>,
    /// The model's regions (`region::model_region`), by how far each is grown, with the
    /// frame version they were found for: projecting every triangle took 7 ms a frame
    /// on a 70k-triangle model, so a slider or a steady frame reuses them.
    pub(super) model_regions: (u64, HashMap<u32, Option<Region>>),
    /// Supersampling factor: passes run at this many times the output size (1 = off).
    pub(super) supersample: u32,
    /// The most nodes and passes a frame may run.
    pub(super) limits: Limits,
    /// The filtered-down outputs of the last supersampled frame (valid until the next).
    pub(super) downsampled: Vec<PooledTexture>,
}

impl Renderer {
    /// A renderer on `gpu` showing `model`, running the kinds of `kinds` (usually
    /// `inkgraph::nodes::registry()`).
    pub fn new(
        gpu: Gpu,
        model: Model,
        kinds: &'static dyn KindCatalog,
    ) -> Result<Renderer, RuntimeError> {
        let device = &gpu.device;
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame.layout"),
            // Compute too: the float-target unpacking passes read the camera.
            entries: &[uniform_entry(
                0,
                wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE,
            )],
        });
        let frame_buffer = UniformBuffer::new(
            device,
            "frame.uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
        );
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame.bind_group"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.buffer.as_entire_binding(),
            }],
        });
        let neutral = neutral_textures(&gpu);
        let scene = GpuScene::upload(device, &gpu.queue, &model, skinned(&gpu, &model));
        Ok(Renderer {
            pipelines: PipelineCache::new(gpu.gathers)?,
            pool: TexturePool::new(gpu.allowed_usages.clone()),
            frame_layout,
            frame_buffer,
            frame_bind_group,
            params_buffers: HashMap::new(),
            neutral,
            model,
            playback: Playback::default(),
            model_version: 0,
            scene,
            images: ImageCache::default(),
            incremental: false,
            retained: Retained::new(),
            timestamps: None,
            spare_readbacks: SpareBuffers::default(),
            kinds,
            memory_budget: DEFAULT_MEMORY_BUDGET,
            check_finite: false,
            displays: Displays::default(),
            fuse: true,
            profile: true,
            fused: FusedPipelines::default(),
            backgrounds: Backgrounds::default(),
            kept_model_depth: None,
            model_regions: (0, HashMap::new()),
            supersample: 1,
            limits: Limits::default(),
            downsampled: Vec::new(),
            gpu,
        })
    }

    /// The device in use.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// The model being shown.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Replaces the model (uploads it once).
    pub fn set_model(&mut self, model: Model) {
        let skinned = skinned(&self.gpu, &model);
        self.scene = GpuScene::upload(&self.gpu.device, &self.gpu.queue, &model, skinned);
        self.model = model;
        self.playback = Playback::default();
        self.model_version += 1;
    }

    /// Plays `clip` of the model's motion (`None`: the rest pose) from time 0. The camera
    /// then frames every pose of the clip sampled at `fps`, computed once here, so a
    /// moving character does not make the camera breathe. A model without motion, or a
    /// clip past its clips, is an error naming the clips there are; the clip and rate
    /// already playing keep their time.
    pub fn set_clip(&mut self, clip: Option<usize>, fps: f32) -> Result<(), RuntimeError> {
        let target = PoseTarget {
            gpu: &self.gpu,
            pipelines: &mut self.pipelines,
            scene: &mut self.scene,
        };
        match self.playback.play(target, &mut self.model, clip, fps)? {
            Change::None => {}
            // The framing changed even where the first pose is the one shown.
            Change::Framing | Change::Pose => self.model_version += 1,
        }
        Ok(())
    }

    /// Shows the time `seconds` of the clip playing (clamped to the clip, as the glTF
    /// spec holds a channel's first and last values); nothing without a clip. The same
    /// time twice is no change. A new pose moves the model's version on, so what
    /// depends on the geometry redraws (`playback.rs`).
    pub fn set_time(&mut self, seconds: f32) {
        let target = PoseTarget {
            gpu: &self.gpu,
            pipelines: &mut self.pipelines,
            scene: &mut self.scene,
        };
        if self.playback.seek(target, &mut self.model, seconds) {
            self.model_version += 1;
        }
    }

    /// What the frame's culling projects: the model's triangles, or boxes holding the
    /// pose the GPU drew.
    pub(super) fn culled_shape(&self) -> Shape<'_> {
        match self.playback.pose_boxes() {
            Some(boxes) => Shape::Boxes(boxes),
            None => Shape::Mesh(&self.model),
        }
    }

    /// The clip playing and the time shown.
    pub fn playback(&self) -> &Playback {
        &self.playback
    }

    /// The vertices the model is drawn with, read back from the GPU: the pose shown
    /// (which, skinned on the GPU, the CPU never holds). For checking a pose.
    pub fn drawn_vertices(&self) -> Result<Vec<Vertex>, RuntimeError> {
        let bytes = self.scene.vertices.size();
        let copy = self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene.vertices.read"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        encoder.copy_buffer_to_buffer(&self.scene.vertices, 0, &copy, 0, bytes);
        self.gpu.queue.submit([encoder.finish()]);
        let bytes = map_read(&self.gpu.device, &copy)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// Reads shaders from `overrides` where it has them (the editor's hot reload). Every
    /// overridden shader is composed and validated first: on an error nothing changes
    /// (the pipelines built so far keep running) and the error names the file and line.
    /// On success every pipeline is rebuilt on first use and every node re-runs.
    /// Returns whether anything changed.
    pub fn set_shaders(&mut self, overrides: ShaderOverrides) -> Result<bool, RuntimeError> {
        if self.pipelines.shaders() == &overrides {
            return Ok(false);
        }
        let mut fresh = PipelineCache::with_shaders(overrides, self.gpu.gathers)?;
        let kinds = self.kinds;
        fresh.check_shaders(&|name| kinds.implementation(name).map(shaders_of))?;
        fresh.built = self.pipelines.built;
        self.pipelines = fresh;
        self.fused = FusedPipelines::default();
        self.images.forget_baked();
        self.drop_cache(|_| true);
        // Backgrounds were drawn by the old shaders.
        self.backgrounds.forget(&mut self.pool);
        Ok(true)
    }

    /// Chooses how textures live between frames. Incremental: every node keeps its
    /// outputs with the key they were made from, and a frame re-runs only the nodes whose
    /// key changed (the editor's mode). Not incremental (the default, for one-shot
    /// renders): outputs are aliased in the pool and nothing is kept.
    pub fn set_incremental(&mut self, incremental: bool) {
        self.incremental = incremental;
        if !incremental {
            self.drop_cache(|_| true);
        }
    }

    /// Chooses whether chains of pointwise nodes run as one generated pass each, passes
    /// reading the G-buffer shade the model's pixels only and neighbourhood passes
    /// only its rectangle (the default), or every node is one full-screen pass
    /// (`--no-fuse`: to measure and compare).
    pub fn set_fuse(&mut self, fuse: bool) {
        self.fuse = fuse;
    }

    /// Chooses whether frames time each pass on the GPU (timestamp queries, resolved and
    /// read back with the frame: the stats' `gpu_ms`; the default), or leave the queries
    /// out, as a frame timed from outside is (`bench --speed`'s timed frames).
    pub fn set_profile(&mut self, profile: bool) {
        self.profile = profile;
    }

    /// Render and compute pipelines built since the renderer was made (a frame that
    /// builds none was fully warm).
    pub fn pipelines_built(&self) -> usize {
        self.pipelines.built
    }

    /// Bind groups created since the renderer was made (a steady frame creates none).
    pub fn bind_groups_created(&self) -> usize {
        self.pipelines.bind_groups_created
    }

    /// Sets where the image files a graph names (`paper.texture`) may be: inside the
    /// graph's folder by default ([`Confinement::confined`]).
    pub fn set_confinement(&mut self, confinement: Confinement) {
        self.images.set_confinement(confinement);
    }

    /// Sets the most memory a frame may need (textures and the image's readback): a
    /// larger frame is refused before anything is allocated, with the estimate.
    pub fn set_memory_budget(&mut self, bytes: u64) {
        self.memory_budget = bytes;
    }

    /// Sets the supersampling factor k (1 to [`MAX_SUPERSAMPLE`]): every pass of a frame
    /// runs at k× the output size in each direction and the requested sockets are
    /// box-filtered down to it (`supersample.rs`); pixel-unit parameters are scaled by k,
    /// so a look changes only at its edges. 1 (the default) renders at the output size.
    pub fn set_supersample(&mut self, factor: u32) -> Result<(), RuntimeError> {
        if !(1..=MAX_SUPERSAMPLE).contains(&factor) {
            return Err(RuntimeError::Setting(format!(
                "supersample must be 1 to {MAX_SUPERSAMPLE} (samples per pixel: its square), \
                 not {factor}"
            )));
        }
        self.supersample = factor;
        Ok(())
    }

    /// Whether the model can show in a frame `scene`'s camera makes at `width`×`height`
    /// (`region::in_view`): a model moved out of the frame by in-range values renders
    /// the background alone. `None` where the node's kind sets up no camera.
    pub fn model_in_view(
        &self,
        scene: &Node,
        width: u32,
        height: u32,
    ) -> Result<Option<bool>, RuntimeError> {
        let Some(kind) = self.kinds.implementation(scene.spec.kind) else {
            return Ok(None);
        };
        match kind.frame_uniforms(&scene.params, &self.model, width, height) {
            Some(frame) => Ok(Some(in_view(self.culled_shape(), &frame?))),
            None => Ok(None),
        }
    }

    /// Sets the most nodes and passes a frame may run: a longer graph is refused with
    /// its counts before anything is allocated ([`Plan::check_limits`]).
    pub fn set_limits(&mut self, limits: Limits) {
        self.limits = limits;
    }

    /// The supersampling factor in use.
    pub fn supersample(&self) -> u32 {
        self.supersample
    }

    /// Forgets every retained output: the next incremental frame runs every node.
    pub fn clear_cache(&mut self) {
        self.drop_cache(|_| true);
    }

    /// Plans and renders one frame of `graph` at `width`×`height` and reads its output
    /// socket back (the CLI's and the tests' path: [`Renderer::frame`] then
    /// [`Renderer::read_back`]).
    pub fn render(
        &mut self,
        graph: &Graph,
        width: u32,
        height: u32,
    ) -> Result<RenderedFrame, RuntimeError> {
        self.submit(graph, width, height)?.finish()
    }

    /// Renders one frame and submits the copy of its image without waiting for either:
    /// the frame is read by [`PendingFrame::finish`], on this thread or another, while
    /// this renderer goes on to the next frame (`render --frames` overlaps a frame's
    /// readback and PNG encoding with the next one's GPU work so).
    pub fn submit(
        &mut self,
        graph: &Graph,
        width: u32,
        height: u32,
    ) -> Result<PendingFrame, RuntimeError> {
        let frame = self.frame(graph, width, height, std::slice::from_ref(&graph.output))?;
        let (readback, submitted) = self.record_readback(&frame.outputs[0])?;
        Ok(PendingFrame::new(
            readback,
            submitted,
            self.gpu.device.clone(),
            self.spare_readbacks.clone(),
            frame.stats,
        ))
    }

    /// Plans and renders one frame producing every socket of `roots` (the editor asks for
    /// its preview and each thumbnail at once), and returns them as GPU textures; nothing
    /// is read back. The textures stay valid until the next frame (one-shot mode) or
    /// until their node re-runs or is evicted (incremental mode).
    pub fn frame(
        &mut self,
        graph: &Graph,
        width: u32,
        height: u32,
        roots: &[Endpoint],
    ) -> Result<Frame, RuntimeError> {
        let started = Instant::now();
        self.downsampled
            .drain(..)
            .for_each(|t| self.pool.release(t));
        // Parameter links applied first (`graph::carried`): the consumer runs with its
        // producers' parameters, supersampled like its own.
        let carried = graph.with_params_carried();
        let graph = carried.as_ref().unwrap_or(graph);
        let scaled = self.supersampled_graph(graph, roots, (width, height))?;
        let graph = scaled.as_ref().unwrap_or(graph);
        let factor = self.supersample;
        let planned = self.plan_frame(graph, roots, (width * factor, height * factor))?;
        self.encode_frame(graph, roots, planned, (width, height), started)
    }

    /// Reads a frame's texture back to the CPU: the one blocking wait of a frame's
    /// life, made by the CLI, tests and export only (the editor shows textures as they
    /// are).
    pub fn read_back(&mut self, texture: &FrameTexture) -> Result<Image, RuntimeError> {
        let (readback, _) = self.record_readback(texture)?;
        let (image, buffer) = readback.finish(&self.gpu.device, None)?;
        self.spare_readbacks.give(buffer);
        Ok(image)
    }

    /// Submits the copy of `texture` into a mappable buffer; returns it with the
    /// submission to wait for.
    fn record_readback(
        &mut self,
        texture: &FrameTexture,
    ) -> Result<(Readback, wgpu::SubmissionIndex), RuntimeError> {
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback.encoder"),
            });
        let scope = ErrorScopes::push(&self.gpu.device);
        let readback = Readback::record(
            &self.gpu.device,
            &mut encoder,
            &texture.texture,
            texture.ty,
            self.spare_readbacks.take(),
        );
        let submitted = self.gpu.queue.submit([encoder.finish()]);
        if let Some(message) = scope.pop() {
            return Err(RuntimeError::Gpu(format!(
                "reading back {}: {message}",
                texture.socket
            )));
        }
        Ok((readback, submitted))
    }

    /// Checks every float texture a pass writes for NaN and Inf (a compute pass each,
    /// eight bytes read back per texture); a frame with any fails naming the node, the
    /// socket and the first bad pixel.
    pub fn set_check_finite(&mut self, check: bool) {
        self.check_finite = check;
    }

    /// Sets how many bytes of node outputs incremental mode keeps between frames; the
    /// least recently used are released first (never those of the last frame).
    pub fn set_cache_budget(&mut self, bytes: u64) {
        self.retained.budget = bytes;
    }

    /// The display form of a frame's texture (`display.rs`), rendered now; the texture
    /// is this renderer's for that socket: the next display of the socket draws into
    /// it again (same size) or replaces it.
    pub fn display(&mut self, shown: &FrameTexture) -> Result<DisplayTexture, RuntimeError> {
        self.displays.draw(
            (&self.gpu, &mut self.pipelines),
            (&self.frame_layout, &self.frame_bind_group),
            shown,
        )
    }

    /// Bytes of node outputs retained for incremental frames.
    pub fn cached_bytes(&self) -> u64 {
        self.retained.bytes()
    }

    /// Releases the retained outputs of the nodes `which` selects.
    pub(super) fn drop_cache(&mut self, which: impl Fn(&str) -> bool) {
        self.retained.drop_where(&mut self.pool, which);
    }
}

/// Whether `model`'s vertex buffer should take poses from the GPU's skinning pass.
fn skinned(gpu: &Gpu, model: &Model) -> bool {
    gpu.computes && model.motion.is_some()
}
