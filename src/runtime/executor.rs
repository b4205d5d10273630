//! The executor: runs a [`Plan`] on the GPU. One command encoder per frame, textures from
//! the pool, cached pipelines, GPU timestamps per pass where the adapter has them (CPU
//! wall time otherwise), and the output read back as an [`Image`].

use std::collections::{HashMap, HashSet};
use std::hash::{Hash, Hasher};
use std::path::Path;
use std::time::Instant;

use wgpu::util::DeviceExt;

use crate::graph::{Endpoint, Graph, Node, SocketSpec, SocketType};
use crate::plan::{Extent, Fusion, Group, Limits, NodeState, Plan, ResourceId, Step};
use crate::scene::Model;

use super::display::Displays;
use super::finite::{can_be_non_finite, FiniteChecks};
use super::float_targets::needs_packing;
use super::formats::{format_of, storage_class, texel_bytes};
use super::frame::FrameUniforms;
use super::generate::{generate, Binding, FusedPass, FusedPipelines, Generated};
use super::gpu::Gpu;
use super::gpu_scene::GpuScene;
use super::images::ImageCache;
use super::node::{
    color_attachments, Backdrop, KindCatalog, NodeKind, PassContext, Prepared, StepTimer,
    COVER_DEPTH,
};
use super::pipelines::PipelineCache;
use super::pipelines::{check_target_limits, uniform_entry};
use super::pool::{PooledTexture, TextureKey, TexturePool};
use super::readback::{decode, padded_row_bytes, Image};
use super::region::{in_view, model_region, small_triangles, step_regions, Rect, Region};
use super::shader::ShaderOverrides;
use super::stats::{FrameStats, NodeStats};
use super::supersample::{self, MAX_SUPERSAMPLE};
use super::RuntimeError;
use crate::units::byte_size;
use crate::untrusted::Confinement;

/// A socket's texture of a frame, on the GPU.
#[derive(Clone, Debug)]
pub struct FrameTexture {
    /// The socket it holds.
    pub socket: Endpoint,
    /// What it holds (decides its format and how it is shown).
    pub ty: SocketType,
    /// The texture.
    pub texture: wgpu::Texture,
    /// Its default view (for binding, e.g. as an egui native texture).
    pub view: wgpu::TextureView,
}

/// A frame's requested sockets as GPU textures, and what the frame cost.
pub struct Frame {
    /// One texture per root, in the order asked for.
    pub outputs: Vec<FrameTexture>,
    /// Per-node states and timings.
    pub stats: FrameStats,
}

/// What one frame holds while it is being encoded.
struct FrameState {
    /// One-shot mode: the pool texture behind each plan slot, while it lives.
    slots: Vec<Option<PooledTexture>>,
    /// The texture behind each plan resource: its slot, or a retained node output.
    textures: Vec<Option<(wgpu::Texture, wgpu::TextureView)>>,
    timer: Option<Timestamps>,
    encoder: wgpu::CommandEncoder,
    /// Passes encoded, and of those, float-target conversions.
    passes: (u32, u32),
    /// The camera's depth of the model, drawn by the first covered pass that needs it
    /// (`PassContext::cover_depth`) and tested by every later one.
    cover: Option<PooledTexture>,
    /// Where each step draws (`runtime::region`); `None`: the whole frame.
    regions: Vec<Option<Region>>,
    /// The outputs of uniform backgrounds ([`Generated::uniform_background`]) encoded
    /// this frame, with the value they hold off the model.
    cleared: HashMap<ResourceId, wgpu::Color>,
    /// Where the steps that mark their ink ([`NodeKind::marks`]) marked it, by output.
    marks: HashMap<ResourceId, PooledTexture>,
    /// The resources a fused group's background varies with ([`background_inputs`]):
    /// only for those does a step that can mark its ink mark it.
    backdrop_inputs: HashSet<ResourceId>,
}

/// A rendered frame: the output image and what it cost.
pub struct RenderedFrame {
    /// The graph's output socket, read back.
    pub image: Image,
    /// Per-node states and timings.
    pub stats: FrameStats,
}

/// The default memory budget of a frame: textures plus the readback of the image.
pub const DEFAULT_MEMORY_BUDGET: u64 = 4 << 30;

/// Long-lived GPU state: device, caches, pool, the uploaded model.
pub struct Renderer {
    pub(super) gpu: Gpu,
    kinds: &'static dyn KindCatalog,
    memory_budget: u64,
    pub(super) pipelines: PipelineCache,
    pool: TexturePool,
    pub(super) frame_layout: wgpu::BindGroupLayout,
    frame_buffer: UniformBuffer,
    pub(super) frame_bind_group: wgpu::BindGroup,
    /// Display textures of sockets (the editor's previews).
    pub(super) displays: Displays,
    params_buffers: HashMap<String, UniformBuffer>,
    neutral: HashMap<SocketType, wgpu::TextureView>,
    model: Model,
    /// Bumped on every [`Renderer::set_model`]: part of every node's cache key.
    model_version: u64,
    scene: GpuScene,
    images: ImageCache,
    incremental: bool,
    cache: HashMap<String, CachedNode>,
    timestamps: Option<Timestamps>,
    readback_buffer: Option<wgpu::Buffer>,
    /// Frames rendered so far (the clock of LRU eviction).
    frame_counter: u64,
    /// Bytes of retained outputs incremental mode may keep.
    cache_budget: u64,
    /// Check every float output for NaN/Inf after its pass (`--check-finite`).
    check_finite: bool,
    /// Whether chains of pointwise nodes run as one generated pass.
    fuse: bool,
    /// Whether frames time their passes with GPU timestamp queries (where the adapter
    /// has them).
    profile: bool,
    /// The generated passes' pipelines, by structure.
    fused: FusedPipelines,
    /// Uniform backgrounds of covered passes ([`Generated::uniform_background`]) by the
    /// pass's cache key and targets: the colours its targets are cleared to.
    backgrounds: HashMap<(u64, Vec<Option<wgpu::TextureFormat>>), Vec<wgpu::Color>>,
    /// The last frame's cover (`PassContext::cover_depth`) with the frame version it was
    /// drawn for; a frame of the same camera, model and size reuses it, so a slider (or
    /// a steady frame of `bench --speed`) draws no depth pass of the model: static
    /// data, like the light's map and the kept backgrounds.
    kept_cover: Option<(u64, PooledTexture)>,
    /// The model's regions (`region::model_region`), by how far each is grown, with the
    /// frame version they were found for: projecting every triangle took 7 ms a frame
    /// on a 70k-triangle model, so a slider or a steady frame reuses them.
    model_regions: (u64, HashMap<u32, Option<Region>>),
    /// Backgrounds of covered passes that vary by pixel: the part off the region where
    /// the pass's inputs vary (`KeptBackground`), the most recently used
    /// [`KEPT_BACKGROUNDS`].
    kept_backgrounds: Vec<KeptBackground>,
    /// Supersampling factor: passes run at this many times the output size (1 = off).
    supersample: u32,
    /// The most nodes and passes a frame may run.
    limits: Limits,
    /// The filtered-down outputs of the last supersampled frame (valid until the next).
    downsampled: Vec<PooledTexture>,
}

/// The default bytes of retained node outputs in incremental mode.
pub const DEFAULT_CACHE_BUDGET: u64 = 1 << 30;

/// A node's outputs kept between frames with the key they were made from.
struct CachedNode {
    key: u64,
    /// One per output socket; `None` where it was not made.
    outputs: Vec<Option<PooledTexture>>,
    /// The frame that last used it (for LRU eviction).
    last_used: u64,
}

/// What happened to one step this frame.
struct StepOutcome {
    cached: bool,
    /// It recorded a pass (a scene whose values are all drawn records none).
    drew: bool,
    cpu_ms: f64,
    /// The fused group the step ran in.
    group: Option<usize>,
}

/// A node's cache key: its kind, parameter values and uniform bytes, the frame (camera,
/// light, size) and model versions, and the keys of the nodes that produced its inputs.
/// Which of its outputs are read is not part of it: a retained entry serves any frame
/// whose reads it holds. Equal keys mean equal outputs. The parameter values count,
/// not only the uniform: some shape the passes without reaching the shader (dilation
/// passes, shadow-map resolution, a paper texture's path and the graph's directory).
fn node_key(
    node: &Node,
    base_dir: Option<&Path>,
    uniform: &[u8],
    frame_version: u64,
    step: &Step,
    plan: &Plan,
    keys: &HashMap<&str, u64>,
) -> u64 {
    let inputs: Vec<Option<(u64, &str)>> = step
        .inputs
        .iter()
        .map(|rid| {
            rid.map(|rid| {
                let producer = &plan.resources[rid].producer;
                (keys[producer.node.as_str()], producer.socket.as_str())
            })
        })
        .collect();
    // f32 Debug output is exact (shortest round-trip), so equal text means equal values.
    let params = format!("{:?}", node.params);
    hash_of(&(
        node.spec.kind,
        params,
        base_dir,
        uniform,
        frame_version,
        inputs,
    ))
}

/// The hash the runtime keys what it caches by (within one run: `DefaultHasher`).
pub(crate) fn hash_of(value: &impl Hash) -> u64 {
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    value.hash(&mut hasher);
    hasher.finish()
}

fn texture_key(ty: SocketType, extent: Extent) -> TextureKey {
    TextureKey {
        format: format_of(ty),
        width: extent.width,
        height: extent.height,
    }
}

/// A covered pass being encoded: its code and group, and the graph, plan and kinds it
/// is of.
type CoveredPass<'a> = (
    (&'a Generated, &'a Group),
    &'a Graph,
    &'a Plan,
    &'a HashMap<&'a str, &'static dyn NodeKind>,
);

/// How a covered pass's targets get the pixels off the model
/// ([`Renderer::kept_background`]).
enum Background {
    /// Cleared to one value each (a uniform background).
    Clear(Vec<wgpu::Color>),
    /// `fs_background` drawn on every pixel.
    Draw,
    /// Copied from the last [`KeptBackground`] (drawn into it first where `fresh`), with
    /// `fs_background` drawn again over `region`, where the `varying` inputs can be
    /// other than 0 this frame; only on the pixels a step marked (`FrameState::marks`)
    /// where one input varies and its producer marked it.
    Kept {
        region: Option<Region>,
        fresh: bool,
        varying: Vec<ResourceId>,
    },
}

/// A covered pass's background with the inputs that vary by region at 0, their value
/// off it, and the key it was drawn for ([`Renderer::background_key`]); `textures` (one
/// per written output) once that key was seen twice.
struct KeptBackground {
    key: u64,
    textures: Option<Vec<Option<PooledTexture>>>,
}

impl KeptBackground {
    /// Gives its textures back to `pool`.
    fn release(self, pool: &mut TexturePool) {
        for texture in self.textures.into_iter().flatten().flatten() {
            pool.release(texture);
        }
    }
}

/// The value of resource `rid` off the model, where its kind declares one constant there
/// ([`NodeKind::off_model`]) and the frame runs one node of that kind (so its model is
/// the one a cover draws).
fn off_model(
    graph: &Graph,
    plan: &Plan,
    kinds: &HashMap<&str, &'static dyn NodeKind>,
    rid: ResourceId,
) -> Option<[f32; 4]> {
    let producer = &plan.resources[rid].producer;
    kinds[producer.node.as_str()]
        .off_model(&producer.socket)
        .filter(|_| runs_alone(graph, plan, &producer.node))
}

/// Whether the frame runs no other node of `node`'s kind (a culled copy elsewhere in
/// the graph draws nothing): then a value it has off the model is that of the model
/// the frame's cover draws.
fn runs_alone(graph: &Graph, plan: &Plan, node: &str) -> bool {
    let kind = graph.nodes[node].spec.kind;
    plan.steps
        .iter()
        .filter(|s| graph.nodes[&s.node].spec.kind == kind)
        .count()
        == 1
}

/// The resources what `group`'s pass writes off the model (its background) depends on:
/// those a member reads, itself or through a value made from it, through an input it
/// does not ignore there ([`NodeKind::ignores_input`], given the inputs constant off the
/// model), on a path to the root's outputs. Paper at opacity 1 hides the lines below it
/// off the model, so sketch.ron's background does not vary with them.
fn background_inputs(
    graph: &Graph,
    plan: &Plan,
    kinds: &HashMap<&str, &'static dyn NodeKind>,
    group: &Group,
) -> HashSet<ResourceId> {
    // For each value made in the pass, the resources read from outside it depends on.
    let mut sources: HashMap<ResourceId, HashSet<ResourceId>> = HashMap::new();
    for step in &plan.steps[group.members.clone()] {
        let kind = kinds[step.node.as_str()];
        let params = &graph.nodes[&step.node].params;
        let known: Vec<Option<[f32; 4]>> = step
            .inputs
            .iter()
            .map(|input| input.and_then(|r| off_model(graph, plan, kinds, r)))
            .collect();
        let mut depends = HashSet::new();
        for (index, input) in step.inputs.iter().enumerate() {
            let Some(rid) = input else { continue };
            if kind.ignores_input(params, index, &known) {
                continue;
            }
            match sources.get(rid) {
                Some(made_from) => depends.extend(made_from.iter().copied()),
                None => {
                    depends.insert(*rid);
                }
            }
        }
        for rid in step.outputs.iter().flatten() {
            sources.insert(*rid, depends.clone());
        }
    }
    let root = &plan.steps[group.members.end - 1];
    root.outputs
        .iter()
        .flatten()
        .filter_map(|rid| sources.get(rid))
        .flatten()
        .copied()
        .collect()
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
        let scene = GpuScene::upload(device, &gpu.queue, &model);
        Ok(Renderer {
            pipelines: PipelineCache::new(gpu.gathers)?,
            pool: TexturePool::new(gpu.allowed_usages.clone()),
            frame_layout,
            frame_buffer,
            frame_bind_group,
            params_buffers: HashMap::new(),
            neutral,
            model,
            model_version: 0,
            scene,
            images: ImageCache::default(),
            incremental: false,
            cache: HashMap::new(),
            timestamps: None,
            readback_buffer: None,
            kinds,
            memory_budget: DEFAULT_MEMORY_BUDGET,
            frame_counter: 0,
            cache_budget: DEFAULT_CACHE_BUDGET,
            check_finite: false,
            displays: Displays::default(),
            fuse: true,
            profile: true,
            fused: FusedPipelines::default(),
            backgrounds: HashMap::new(),
            kept_cover: None,
            model_regions: (0, HashMap::new()),
            kept_backgrounds: Vec::new(),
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
        self.scene = GpuScene::upload(&self.gpu.device, &self.gpu.queue, &model);
        self.model = model;
        self.model_version += 1;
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
        fresh.check_shaders(self.kinds)?;
        fresh.built = self.pipelines.built;
        self.pipelines = fresh;
        self.fused = FusedPipelines::default();
        self.images.forget_baked();
        self.drop_cache(|_| true);
        // Backgrounds were drawn by the old shaders.
        self.backgrounds.clear();
        for kept in self.kept_backgrounds.drain(..) {
            kept.release(&mut self.pool);
        }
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
                "supersample must be 1 to {MAX_SUPERSAMPLE} (samples per pixel: its square),                  not {factor}"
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
            Some(frame) => Ok(Some(in_view(&self.model, &frame?))),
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
        let frame = self.frame(graph, width, height, std::slice::from_ref(&graph.output))?;
        let image = self.read_back(&frame.outputs[0])?;
        Ok(RenderedFrame {
            image,
            stats: frame.stats,
        })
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
        let (out_width, out_height) = (width, height);
        let factor = self.supersample;
        self.downsampled
            .drain(..)
            .for_each(|t| self.pool.release(t));
        let scaled;
        let graph = if factor > 1 {
            let formats = roots.iter().filter_map(|r| {
                let node = graph.nodes.get(&r.node)?;
                let socket = node.spec.outputs.iter().find(|s| s.name == r.socket)?;
                Some(format_of(socket.ty))
            });
            supersample::check(&self.gpu, width, height, factor, formats)?;
            scaled = supersample::scaled_graph(graph, &resolve_kinds(graph, self.kinds)?, factor);
            &scaled
        } else {
            graph
        };
        let (width, height) = (width * factor, height * factor);
        let plan = Plan::build_for(
            graph,
            roots,
            width,
            height,
            self.gpu.max_texture_side,
            &storage_class,
        )?;
        let kinds = resolve_kinds(graph, self.kinds)?;
        plan.check_limits(self.limits, &|step| {
            kinds[step.node.as_str()].passes(&graph.nodes[&step.node].params)
        })?;
        let plan = plan.positions_from_depth(
            graph,
            &|node, input| kinds[node].rebuilds_position(input),
            &|position| {
                let socket = kinds[position.node.as_str()].depth_of_position(&position.socket)?;
                Some(Endpoint {
                    node: position.node.clone(),
                    socket: socket.to_string(),
                })
            },
            &storage_class,
        );
        let float32 = self.gpu.targets.float32;
        // Outputs that need packing (GL's 32-bit floats) keep their own pass.
        let fusable = |id: &str| {
            kinds[id].pointwise().is_some()
                && graph.nodes[id]
                    .spec
                    .outputs
                    .iter()
                    .all(|o| !needs_packing(float32, format_of(o.ty)))
        };
        // The scene's frame uniforms: fusion and drawn values move or empty steps, never
        // add or remove one.
        let mut frame = self.frame_uniforms(graph, &plan, &kinds, width, height)?;
        frame.supersample.x = factor as f32;
        let frame_version = hash_of(&(bytemuck::bytes_of(&frame), self.model_version));
        // With fusion, where neighbourhood passes can ink (the model's region, grown by
        // kernels), which also says whether its triangles are small enough to load the
        // G-buffer rather than draw it; without, every pass is full-screen, the plain
        // path fused frames are tested against.
        let plan = if self.fuse {
            // Incremental frames re-run a group whole: in-trees keep a late slider short.
            let fusion = if self.incremental {
                Fusion::InTrees
            } else {
                Fusion::Shared
            };
            let plan = plan.fused(&fusable, fusion, &storage_class);
            if self.model_regions.0 != frame_version {
                self.model_regions = (frame_version, HashMap::new());
            }
            let model = self.model_region(&frame, 0);
            let surface: Vec<bool> = (0..plan.resources.len())
                .map(|rid| {
                    let producer = &graph.nodes[&plan.resources[rid].producer.node];
                    kinds[producer.id.as_str()].surface(&producer.params)
                        && off_model(graph, &plan, &kinds, rid).is_some()
                })
                .collect();
            let drawn = plan
                .clone()
                .drawn(&|rid| surface[rid], &fusable, &storage_class);
            // Drawing every value a producer writes skips its pass (cel.ron's scene).
            let skips_a_pass = plan.steps.iter().zip(&drawn.steps).any(|(before, after)| {
                before.outputs.iter().any(Option::is_some)
                    && after.outputs.iter().all(Option::is_none)
            });
            if small_triangles(&self.model, model, &frame, skips_a_pass) {
                plan
            } else {
                drawn
            }
        } else {
            plan
        };
        self.check_memory(graph, &plan, &kinds)?;
        self.frame_buffer
            .write(&self.gpu.queue, bytemuck::bytes_of(&frame));
        if let Some(reason) = self.gpu.errors.lost() {
            return Err(RuntimeError::DeviceLost(reason));
        }
        self.frame_counter += 1;

        // Errors of the frame as a whole (recording, submission) are caught here; those
        // of a node's pipelines and passes by the node's own scopes (`encode_step`).
        let frame_scope = ErrorScopes::push(&self.gpu.device);
        self.pool.reset_peak();
        let mut state = FrameState {
            slots: plan.slots.iter().map(|_| None).collect(),
            textures: vec![None; plan.resources.len()],
            timer: self.take_timer(plan.steps.len() as u32),
            encoder: self
                .gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("frame.encoder"),
                }),
            passes: (0, 0),
            cover: match self.kept_cover.take() {
                Some((version, cover)) if version == frame_version => Some(cover),
                Some((_, stale)) => {
                    self.pool.release(stale);
                    None
                }
                None => None,
            },
            regions: Vec::new(),
            cleared: HashMap::new(),
            marks: HashMap::new(),
            backdrop_inputs: plan
                .groups
                .iter()
                .flat_map(|group| background_inputs(graph, &plan, &kinds, group))
                .collect(),
        };
        let mut finite = self.check_finite.then(|| {
            let checks = plan
                .resources
                .iter()
                .filter(|r| can_be_non_finite(r.ty))
                .count();
            FiniteChecks::new(&self.gpu.device, checks)
        });
        state.regions = if self.fuse {
            step_regions(
                graph,
                &plan,
                &kinds,
                &mut |grow| self.model_region(&frame, grow),
                &frame,
            )
        } else {
            vec![None; plan.steps.len()]
        };
        let mut outcomes = Vec::with_capacity(plan.steps.len());
        let mut keys: HashMap<&str, u64> = HashMap::new();
        for (index, step) in plan.steps.iter().enumerate() {
            let step_started = Instant::now();
            let node = &graph.nodes[&step.node];
            let kind = kinds[step.node.as_str()];
            let uniform = kind.uniform(&node.params);
            let key = node_key(
                node,
                graph.base_dir.as_deref(),
                &uniform,
                frame_version,
                step,
                &plan,
                &keys,
            );
            keys.insert(step.node.as_str(), key);
            let group = plan.group_of(index);
            // A fused group runs at its root, under the hash of its members' keys.
            let key = match group.map(|g| &plan.groups[g]) {
                Some(g) if index != g.root() => {
                    self.drop_cache(|id| id == step.node);
                    outcomes.push(StepOutcome {
                        cached: false,
                        drew: false,
                        cpu_ms: step_started.elapsed().as_secs_f64() * 1e3,
                        group,
                    });
                    continue;
                }
                Some(g) => hash_of(
                    &g.members
                        .clone()
                        .map(|i| keys[plan.steps[i].node.as_str()])
                        .collect::<Vec<u64>>(),
                ),
                None => key,
            };
            let cached = self.incremental && self.reuse_cached(step, key, &mut state.textures);
            let passes_before = state.passes.0;
            if let Some(g) = group {
                for outcome in &mut outcomes[plan.groups[g].members.start..] {
                    outcome.cached = cached;
                }
            }
            if !cached {
                let written = if self.incremental {
                    self.claim_retained((step, node), &plan, key, &mut state.textures)
                } else {
                    self.claim_slots(index, step, &plan, &mut state)
                };
                // A pointwise node alone that reads values constant off the model runs
                // as a generated pass too, to shade the model's pixels only.
                let alone = Group {
                    members: index..index + 1,
                };
                let covered = self.fuse
                    && fusable(&step.node)
                    && step
                        .inputs
                        .iter()
                        .flatten()
                        .any(|rid| off_model(graph, &plan, &kinds, *rid).is_some());
                let encoded = match group {
                    Some(g) => self.encode_group(
                        (index, &plan.groups[g], key),
                        (graph, &plan, &kinds),
                        &frame,
                        &written,
                        &mut state,
                    ),
                    None if covered => self.encode_group(
                        (index, &alone, key),
                        (graph, &plan, &kinds),
                        &frame,
                        &written,
                        &mut state,
                    ),
                    None => self.encode_step(
                        (&plan, index, state.regions[index]),
                        (node, kind),
                        &uniform,
                        &frame,
                        graph.base_dir.as_deref(),
                        &written,
                        &mut state,
                    ),
                };
                let checked = match (&mut finite, &encoded) {
                    (Some(checks), Ok(())) => self.check_outputs(checks, step, &plan, &mut state),
                    _ => Ok(()),
                };
                if let Err(e) = encoded.and(checked) {
                    // Nothing of this frame is submitted: forget what was claimed for it.
                    let _ = frame_scope.pop();
                    self.abandon(state);
                    return Err(e);
                }
                self.release_slots_after(index, &plan, &mut state.slots);
            }
            outcomes.push(StepOutcome {
                cached,
                drew: state.passes.0 > passes_before,
                cpu_ms: step_started.elapsed().as_secs_f64() * 1e3,
                group,
            });
        }

        let mut outputs: Vec<FrameTexture> = plan
            .outputs
            .iter()
            .zip(roots)
            .map(|(rid, root)| {
                let (texture, view) = state.textures[*rid].clone().expect("roots are produced");
                FrameTexture {
                    socket: root.clone(),
                    ty: plan.resources[*rid].ty,
                    texture,
                    view,
                }
            })
            .collect();
        if factor > 1 {
            if let Err(e) = self.filter_down(&mut outputs, (out_width, out_height), &mut state) {
                let _ = frame_scope.pop();
                self.abandon(state);
                return Err(e);
            }
        }
        if let Some(t) = &state.timer {
            t.resolve(&mut state.encoder);
        }
        self.gpu.queue.submit([state.encoder.finish()]);
        self.pipelines.end_frame();
        self.kept_cover = state.cover.map(|cover| (frame_version, cover));
        state
            .slots
            .into_iter()
            .flatten()
            .chain(state.marks.into_values())
            .for_each(|t| self.pool.release(t));
        if let Some(message) = frame_scope.pop() {
            self.drop_cache(|_| true);
            return Err(blame(message, &plan));
        }
        // A profiled frame waits for the GPU here: its time is to completion, as a peer's
        // gl.finish(); one without queries returns once submitted.
        let gpu_ms = match &state.timer {
            Some(t) => t.read(&self.gpu),
            None => Ok(vec![None; plan.steps.len()]),
        };
        self.check_device(&plan)?;
        let gpu_ms = gpu_ms?;
        if let Some(checks) = finite {
            checks.verify(&self.gpu.device, &self.gpu.queue)?;
        }
        // An unprofiled frame took none: the query set stays for the next profiled one.
        if let Some(timer) = state.timer {
            self.timestamps = Some(timer);
        }
        self.evict_cache();

        let peak = self.pool.peak_bytes();
        let mut stats = self.stats(
            graph,
            &plan,
            &gpu_ms,
            &outcomes,
            state.passes,
            peak,
            started,
        );
        stats.size = [out_width, out_height];
        Ok(Frame { outputs, stats })
    }

    /// Reads a frame's texture back to the CPU: the one blocking wait of a frame's
    /// life, made by the CLI, tests and export only (the editor shows textures as they
    /// are).
    pub fn read_back(&mut self, texture: &FrameTexture) -> Result<Image, RuntimeError> {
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
            self.readback_buffer.take(),
        );
        self.gpu.queue.submit([encoder.finish()]);
        if let Some(message) = scope.pop() {
            return Err(RuntimeError::Gpu(format!(
                "reading back {}: {message}",
                texture.socket
            )));
        }
        let (image, buffer) = readback.finish(&self.gpu.device)?;
        self.readback_buffer = Some(buffer);
        Ok(image)
    }

    /// Checks every float texture a pass writes for NaN and Inf (a compute pass each,
    /// eight bytes read back per texture); a frame with any fails naming the node, the
    /// socket and the first bad pixel.
    pub fn set_check_finite(&mut self, check: bool) {
        self.check_finite = check;
    }

    /// Supersampling: replaces each k×-sized output by its box-filtered copy at the
    /// output size, kept until the next frame.
    fn filter_down(
        &mut self,
        outputs: &mut [FrameTexture],
        (width, height): (u32, u32),
        state: &mut FrameState,
    ) -> Result<(), RuntimeError> {
        for output in outputs {
            let format = format_of(output.ty);
            let small = self.pool.acquire(
                &self.gpu.device,
                TextureKey {
                    format,
                    width,
                    height,
                },
            );
            supersample::downsample(
                &self.gpu,
                &mut self.pipelines,
                &mut state.encoder,
                (&output.view, &small.view),
                format,
                self.supersample,
            )?;
            state.passes.0 += 1;
            output.texture = small.texture.clone();
            output.view = small.view.clone();
            self.downsampled.push(small);
        }
        Ok(())
    }

    /// Sets how many bytes of node outputs incremental mode keeps between frames; the
    /// least recently used are released first (never those of the last frame).
    pub fn set_cache_budget(&mut self, bytes: u64) {
        self.cache_budget = bytes;
    }

    /// Bytes of node outputs retained for incremental frames.
    pub fn cached_bytes(&self) -> u64 {
        self.cache
            .values()
            .flat_map(|c| c.outputs.iter().flatten())
            .map(|t| t.key.bytes())
            .sum()
    }

    /// The model's region in `frame` grown by `grow` pixels, found once a frame version.
    fn model_region(&mut self, frame: &FrameUniforms, grow: u32) -> Option<Region> {
        *self
            .model_regions
            .1
            .entry(grow)
            .or_insert_with(|| model_region(&self.model, frame, grow))
    }

    /// Query sets are kept between frames of the same shape.
    fn take_timer(&mut self, steps: u32) -> Option<Timestamps> {
        (self.gpu.timestamps && self.profile).then(|| match self.timestamps.take() {
            Some(t) if t.count == Timestamps::count_for(steps) => t,
            _ => Timestamps::new(&self.gpu.device, steps),
        })
    }

    /// Incremental mode: the step's outputs from its retained entry, when the entry's
    /// key matches and it holds every output this frame reads.
    fn reuse_cached(
        &mut self,
        step: &Step,
        key: u64,
        textures: &mut [Option<(wgpu::Texture, wgpu::TextureView)>],
    ) -> bool {
        let frame = self.frame_counter;
        let Some(cached) = self.cache.get_mut(&step.node).filter(|c| {
            c.key == key
                && step
                    .outputs
                    .iter()
                    .zip(&c.outputs)
                    .all(|(wanted, held)| wanted.is_none() || held.is_some())
        }) else {
            return false;
        };
        cached.last_used = frame;
        for (rid, texture) in step.outputs.iter().zip(&cached.outputs) {
            if let (Some(rid), Some(t)) = (rid, texture) {
                textures[*rid] = Some((t.texture.clone(), t.view.clone()));
            }
        }
        true
    }

    /// Incremental mode: fresh textures for the step's outputs, retained under `key`.
    /// Outputs the old entry held under the same key are made again too, so switching
    /// the preview between two sockets of one node re-runs it at most once. Returns the
    /// views the pass writes, per output socket.
    fn claim_retained(
        &mut self,
        (step, node): (&Step, &Node),
        plan: &Plan,
        key: u64,
        textures: &mut [Option<(wgpu::Texture, wgpu::TextureView)>],
    ) -> Vec<Option<wgpu::TextureView>> {
        let held: Vec<bool> = match self.cache.get(&step.node) {
            Some(c) if c.key == key => c.outputs.iter().map(Option::is_some).collect(),
            _ => vec![false; step.outputs.len()],
        };
        self.drop_cache(|id| id == step.node);
        let extent = plan.resources[plan.output].extent;
        let outputs: Vec<Option<PooledTexture>> = step
            .outputs
            .iter()
            .zip(&held)
            .zip(node.spec.outputs)
            .map(|((rid, held), socket)| {
                (rid.is_some() || *held).then(|| {
                    self.pool
                        .acquire(&self.gpu.device, texture_key(socket.ty, extent))
                })
            })
            .collect();
        for (rid, texture) in step.outputs.iter().zip(&outputs) {
            if let (Some(rid), Some(t)) = (rid, texture) {
                textures[*rid] = Some((t.texture.clone(), t.view.clone()));
            }
        }
        let views = outputs
            .iter()
            .map(|t| t.as_ref().map(|t| t.view.clone()))
            .collect();
        self.cache.insert(
            step.node.clone(),
            CachedNode {
                key,
                outputs,
                last_used: self.frame_counter,
            },
        );
        views
    }

    /// One-shot mode: pool slots taken at their first write; returns the views the pass
    /// writes, per output socket.
    fn claim_slots(
        &mut self,
        index: usize,
        step: &Step,
        plan: &Plan,
        state: &mut FrameState,
    ) -> Vec<Option<wgpu::TextureView>> {
        for (slot, texture) in plan
            .slots
            .iter()
            .zip(state.slots.iter_mut())
            .filter(|(s, _)| s.first_use == index)
        {
            *texture = Some(
                self.pool
                    .acquire(&self.gpu.device, texture_key(slot.ty, slot.extent)),
            );
        }
        step.outputs
            .iter()
            .map(|rid| {
                rid.map(|rid| {
                    let t = state.slots[plan.resources[rid].slot]
                        .as_ref()
                        .expect("slot acquired at its first use");
                    state.textures[rid] = Some((t.texture.clone(), t.view.clone()));
                    t.view.clone()
                })
            })
            .collect()
    }

    /// One-shot mode: slots whose last reader was step `index` go back to the pool.
    fn release_slots_after(
        &mut self,
        index: usize,
        plan: &Plan,
        slots: &mut [Option<PooledTexture>],
    ) {
        for (slot, texture) in plan.slots.iter().zip(slots.iter_mut()) {
            if slot.last_use == index {
                if let Some(t) = texture.take() {
                    self.pool.release(t);
                }
            }
        }
    }

    /// Encodes one node's passes inside its own error scopes, so a wgpu error names it.
    #[allow(clippy::too_many_arguments)]
    fn encode_step(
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
            kind,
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
    fn check_outputs(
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

    /// Encodes a fused group's one generated pass (at its root step `index`) inside its
    /// own error scopes; an error names the root node.
    fn encode_group(
        &mut self,
        (index, group, key): (usize, &Group, u64),
        (graph, plan, kinds): (&Graph, &Plan, &HashMap<&str, &'static dyn NodeKind>),
        frame: &FrameUniforms,
        written: &[Option<wgpu::TextureView>],
        state: &mut FrameState,
    ) -> Result<(), RuntimeError> {
        let root = &plan.steps[index];
        let node_scope = ErrorScopes::push(&self.gpu.device);
        let encoded = self.encode_group_pass(
            (index, group, key),
            (graph, plan, kinds),
            frame,
            written,
            state,
        );
        match node_scope.pop() {
            Some(message) if encoded.is_ok() => Err(RuntimeError::NodeGpu {
                node: root.node.clone(),
                message,
            }),
            _ => encoded,
        }
    }

    fn encode_group_pass(
        &mut self,
        (index, group, key): (usize, &Group, u64),
        (graph, plan, kinds): (&Graph, &Plan, &HashMap<&str, &'static dyn NodeKind>),
        frame: &FrameUniforms,
        written: &[Option<wgpu::TextureView>],
        state: &mut FrameState,
    ) -> Result<(), RuntimeError> {
        let generated = generate(graph, plan, group, &|id| kinds[id], &|rid| {
            off_model(graph, plan, kinds, rid)
        });
        let members: Vec<&'static dyn NodeKind> = generated
            .members
            .iter()
            .map(|id| kinds[id.as_str()])
            .collect();
        let buffers: Vec<wgpu::Buffer> = generated
            .members
            .iter()
            .zip(&members)
            .map(|(id, kind)| {
                let uniform = kind.uniform(&graph.nodes[id].params);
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
        let node = &graph.nodes[&root.node];
        let targets: Vec<Option<wgpu::TextureFormat>> = node
            .spec
            .outputs
            .iter()
            .zip(written)
            .map(|(socket, view)| view.as_ref().map(|_| format_of(socket.ty)))
            .collect();
        check_target_limits(&root.node, &targets, &self.gpu)?;
        let background_key = (key, targets.clone());
        let pass = self.fused.pipeline(
            &mut self.pipelines,
            &self.gpu.device,
            (&self.frame_layout, &self.scene.material_layout),
            &generated,
            &members,
            &texture_types,
            targets,
        )?;
        // Members' own resources first (their passes open the group's timing).
        let (passes, conversion_passes) = &mut state.passes;
        let passes_before = *passes;
        let mut prepared = Vec::with_capacity(generated.preparing.len());
        for id in &generated.preparing {
            let member = generated.members.iter().position(|m| m == id);
            let node = &graph.nodes[id];
            let begun = *passes > passes_before;
            let mut ctx = PassContext {
                gpu: &self.gpu,
                encoder: &mut state.encoder,
                node,
                inputs: node
                    .spec
                    .inputs
                    .iter()
                    .map(|s| &self.neutral[&s.ty])
                    .collect(),
                input_types: node.spec.inputs.iter().map(|s| s.ty).collect(),
                connected: vec![false; node.spec.inputs.len()],
                outputs: vec![None; node.spec.outputs.len()],
                params: &buffers[member.expect("a member")],
                frame_bind_group: &self.frame_bind_group,
                frame_layout: &self.frame_layout,
                frame,
                scene: &self.scene,
                pipelines: &mut self.pipelines,
                pool: &mut self.pool,
                timer: state.timer.as_ref().filter(|_| !begun).map(|t| StepTimer {
                    queries: &t.queries,
                    begin: index as u32 * 2,
                }),
                passes,
                conversion_passes,
                cover: &mut state.cover,
                marks: None,
                scissor: None,
                kind: kinds[id.as_str()],
                images: &mut self.images,
                base_dir: graph.base_dir.as_deref(),
            };
            prepared.push(kinds[id.as_str()].prepare(&mut ctx)?);
        }
        let first = *passes == passes_before;
        let mut views: Vec<&wgpu::TextureView> = generated
            .textures
            .iter()
            .map(|binding| match binding {
                Binding::Resource(rid) => {
                    &state.textures[*rid]
                        .as_ref()
                        .expect("inputs are produced by earlier steps")
                        .1
                }
                Binding::Open(ty) => &self.neutral[ty],
            })
            .collect();
        views.extend(prepared.iter().flat_map(|p| &p.views));
        let samplers: Vec<wgpu::Sampler> = prepared
            .iter()
            .flat_map(|p| p.samplers.iter().cloned())
            .collect();
        // The drawn values' producer's params follow the members' (`Generated::surface`).
        let surface_params = generated.surface.as_ref().map(|id| {
            let uniform = kinds[id.as_str()].uniform(&graph.nodes[id].params);
            params_buffer(&mut self.params_buffers, &self.gpu, id, &uniform)
        });
        let buffer_refs: Vec<&wgpu::Buffer> = buffers.iter().chain(&surface_params).collect();
        let bind_group = self.pipelines.bind_group(
            &self.gpu.device,
            &root.node,
            &pass.layout,
            (&buffer_refs, &views, &samplers),
        );
        let views: Vec<wgpu::TextureView> = views.into_iter().cloned().collect();
        let outputs: Vec<Option<&wgpu::TextureView>> = written.iter().map(Option::as_ref).collect();
        // A background of one value: the targets are cleared to it, found once by
        // drawing it into one pixel, instead of drawing it on every pixel each frame.
        let background = match &pass.cover {
            Some(_) if generated.uniform_background => {
                let clears = match self.backgrounds.get(&background_key) {
                    Some(clears) => clears.clone(),
                    None => {
                        let clears = self.background_values(
                            &pass,
                            &bind_group,
                            (node.spec.outputs, &background_key.1),
                            state,
                        )?;
                        if self.backgrounds.len() >= BACKGROUNDS_KEPT {
                            self.backgrounds.clear();
                        }
                        self.backgrounds.insert(background_key, clears.clone());
                        clears
                    }
                };
                for (rid, clear) in root.outputs.iter().zip(&clears) {
                    if let Some(rid) = rid {
                        state.cleared.insert(*rid, *clear);
                    }
                }
                Some(Background::Clear(clears))
            }
            Some(_) => Some(self.kept_background(
                ((&generated, group), graph, plan, kinds),
                frame,
                written,
                state,
            )),
            None => None,
        };
        // A kept background is drawn whole, with the inputs that vary by region bound to
        // zeros, their value off it: then a frame's own values need drawing again only
        // where those inputs are not 0 (`Backdrop::OverMarks`), or over the region.
        let zeros = match &background {
            Some(Background::Kept {
                fresh: true,
                varying,
                ..
            }) => Some(self.zeros(varying, plan, frame)),
            _ => None,
        };
        let zero_group = zeros.as_ref().map(|zeros| {
            let views: Vec<&wgpu::TextureView> = generated
                .textures
                .iter()
                .zip(&views)
                .map(|(binding, view)| match binding {
                    Binding::Resource(rid) => zeros.get(rid).map_or(view, |z| &z.view),
                    Binding::Open(_) => view,
                })
                .chain(&views[generated.textures.len()..])
                .collect();
            self.pipelines.bind_group(
                &self.gpu.device,
                &root.node,
                &pass.layout,
                (&buffer_refs, &views, &samplers),
            )
        });
        let state_marks = &state.marks;
        let (passes, conversion_passes) = &mut state.passes;
        let mut ctx = PassContext {
            gpu: &self.gpu,
            encoder: &mut state.encoder,
            node,
            inputs: Vec::new(),
            input_types: Vec::new(),
            connected: Vec::new(),
            outputs: outputs.clone(),
            params: buffers.last().expect("a group has members"),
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
            marks: None,
            scissor: None,
            kind: kinds[root.node.as_str()],
            images: &mut self.images,
            base_dir: graph.base_dir.as_deref(),
        };
        let groups = (&[&bind_group][..], generated.surface.is_some());
        let Some(background) = background else {
            ctx.draw_fullscreen_with(&pass.main, &[&bind_group], &outputs, (first, true));
            self.release_prepared(prepared);
            return Ok(());
        };
        let (cover, mut first) = ctx.cover_depth(first)?;
        let fs_background = pass.cover.as_ref().expect("a covered pass");
        let backdrop = match &background {
            Background::Clear(clears) => Backdrop::Clear(clears),
            Background::Draw => Backdrop::Draw(fs_background),
            Background::Kept {
                region,
                fresh,
                varying,
            } => {
                let kept = self.kept_backgrounds.last().expect("just kept");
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
                        &cover,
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
                    [rid] => state_marks.get(&rid),
                    _ => None,
                };
                // One varying input, so a region: the marks lie in it.
                match (marks, *region) {
                    (Some(marks), Some(region)) => Backdrop::OverMarks(
                        pass.cover_marked.as_ref().expect("a covered pass"),
                        region,
                        &marks.view,
                    ),
                    _ => Backdrop::Over(fs_background, *region),
                }
            }
        };
        ctx.draw_cover(
            (&pass.main, backdrop),
            groups,
            &outputs,
            &cover,
            (first, true),
        );
        for zero in zeros.into_iter().flat_map(HashMap::into_values) {
            self.pool.release(zero);
        }
        self.release_prepared(prepared);
        Ok(())
    }

    /// A frame-sized texture for each of `rids`, of its format, to be cleared to 0: what
    /// a region-drawn step's output holds off its region.
    fn zeros(
        &mut self,
        rids: &[ResourceId],
        plan: &Plan,
        frame: &FrameUniforms,
    ) -> HashMap<ResourceId, PooledTexture> {
        rids.iter()
            .map(|rid| {
                let key = TextureKey {
                    format: format_of(plan.resources[*rid].ty),
                    width: frame.size.x as u32,
                    height: frame.size.y as u32,
                };
                (*rid, self.pool.acquire(&self.gpu.device, key))
            })
            .collect()
    }

    /// Returns the scratch textures of members' `prepare` to the pool.
    fn release_prepared(&mut self, prepared: Vec<Prepared>) {
        for texture in prepared.into_iter().flat_map(|p| p.scratch) {
            self.pool.release(texture);
        }
    }

    /// How a covered pass whose background varies by pixel gets it: drawn on every
    /// pixel (`Background::Draw`), or, where it is known to stay, kept. Off the region
    /// where its inputs can vary this frame (`runtime::region`: outlines, thickened
    /// lines), the background depends only on what [`background_key`] hashes: the
    /// pass's code, its members' parameters, the frame's uniforms and the model, which
    /// inputs vary by region (bound to zeros: not the regions themselves, so a thicker
    /// line or an outline slider keeps it), and the values its other inputs have off
    /// the model. Kept the second time a frame has
    /// the same key (so a turntable, whose camera moves every frame, draws no more than
    /// before): that frame draws it whole into textures of its own, with the varying
    /// inputs bound to zeros, and every frame of that key copies them in and draws
    /// again only the region, or the pixels of it a step marked.
    fn kept_background(
        &mut self,
        ((generated, group), graph, plan, kinds): CoveredPass<'_>,
        frame: &FrameUniforms,
        written: &[Option<wgpu::TextureView>],
        state: &FrameState,
    ) -> Background {
        let copyable = written
            .iter()
            .flatten()
            .all(|v| v.texture().usage().contains(wgpu::TextureUsages::COPY_DST));
        let Some((key, region, varying)) = copyable
            .then(|| {
                self.background_key(
                    ((generated, group), graph, plan, kinds),
                    frame,
                    written,
                    state,
                )
            })
            .flatten()
        else {
            return Background::Draw;
        };
        // Most recently used last.
        let seen = self.kept_backgrounds.iter().position(|k| k.key == key);
        let mut kept = match seen {
            Some(at) => self.kept_backgrounds.remove(at),
            None => KeptBackground {
                key,
                textures: None,
            },
        };
        let background = match (seen, &kept.textures) {
            (Some(_), Some(_)) => Background::Kept {
                region,
                fresh: false,
                varying,
            },
            (Some(_), None) => {
                kept.textures = Some(
                    written
                        .iter()
                        .map(|view| {
                            view.as_ref().map(|v| {
                                let t = v.texture();
                                self.pool.acquire(
                                    &self.gpu.device,
                                    TextureKey {
                                        format: t.format(),
                                        width: t.width(),
                                        height: t.height(),
                                    },
                                )
                            })
                        })
                        .collect(),
                );
                Background::Kept {
                    region,
                    fresh: true,
                    varying,
                }
            }
            (None, _) => Background::Draw,
        };
        self.kept_backgrounds.push(kept);
        if self.kept_backgrounds.len() > KEPT_BACKGROUNDS {
            self.kept_backgrounds.remove(0).release(&mut self.pool);
        }
        background
    }

    /// The key of a covered pass's background drawn with the inputs that vary by region
    /// bound to zeros (which inputs they are is part of it, not their region), with
    /// that region (the union of the regions of the steps that made them,
    /// `runtime::region`: 0 outside it; `None`, no input varies by region) and those
    /// inputs. Inputs the background does not depend on ([`background_inputs`]) count
    /// for nothing. `None` unless every other input it loads is known off the model: a constant
    /// ([`NodeKind::off_model`], in the code), one value of a producer that has one off
    /// the model ([`NodeKind::constant_off_model`], from its parameters and the frame),
    /// or a uniform background encoded this frame (its value).
    fn background_key(
        &self,
        ((generated, group), graph, plan, kinds): CoveredPass<'_>,
        frame: &FrameUniforms,
        written: &[Option<wgpu::TextureView>],
        state: &FrameState,
    ) -> Option<(u64, Option<Region>, Vec<ResourceId>)> {
        let reads = background_inputs(graph, plan, kinds, group);
        let mut region: Option<Region> = None;
        let mut varying = Vec::new();
        let mut inputs = Vec::new();
        let mut constants = Vec::new();
        for binding in &generated.textures {
            let Binding::Resource(rid) = binding else {
                continue;
            };
            // Constant off the model (folded into the code), or not read there.
            if off_model(graph, plan, kinds, *rid).is_some() || !reads.contains(rid) {
                continue;
            }
            let producer = &plan.resources[*rid].producer.node;
            let kind = kinds[producer.as_str()];
            let params = &graph.nodes[producer].params;
            let step = plan.steps.iter().position(|s| &s.node == producer)?;
            if let Some(drawn) = state.regions[step] {
                region = Some(region.map_or(drawn, |r| r.union(drawn)));
                varying.push(*rid);
            } else if let Some(c) = state.cleared.get(rid) {
                inputs.push([c.r, c.g, c.b, c.a].map(f64::to_bits));
            } else if runs_alone(graph, plan, producer) && kind.constant_off_model() {
                constants.push((format!("{params:?}"), kind.uniform(params)));
            } else {
                return None;
            }
        }
        let params: Vec<(String, Vec<u8>)> = generated
            .members
            .iter()
            .chain(&generated.surface)
            .map(|id| {
                let node = &graph.nodes[id];
                (
                    format!("{:?}", node.params),
                    kinds[id.as_str()].uniform(&node.params),
                )
            })
            .collect();
        let sizes: Vec<Option<(wgpu::TextureFormat, u32, u32)>> = written
            .iter()
            .map(|v| {
                v.as_ref().map(|v| {
                    (
                        v.texture().format(),
                        v.texture().width(),
                        v.texture().height(),
                    )
                })
            })
            .collect();
        let key = hash_of(&(
            &generated.wgsl,
            params,
            graph.base_dir.as_deref(),
            bytemuck::bytes_of(frame),
            self.model_version,
            inputs,
            constants,
            &varying,
            sizes,
        ));
        Some((key, region, varying))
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
                format: COVER_DEPTH,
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
        render.set_pipeline(pass.cover.as_ref().expect("a covered pass"));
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

    /// Gives back what a frame that failed had claimed.
    fn abandon(&mut self, state: FrameState) {
        self.drop_cache(|_| true);
        state
            .slots
            .into_iter()
            .flatten()
            .chain(state.cover)
            .chain(state.marks.into_values())
            .for_each(|t| self.pool.release(t));
    }

    /// Errors wgpu reported outside the scopes (e.g. while waiting) and device loss.
    fn check_device(&mut self, plan: &Plan) -> Result<(), RuntimeError> {
        if let Some(message) = self.gpu.errors.take().into_iter().next() {
            self.drop_cache(|_| true);
            return Err(blame(message, plan));
        }
        if let Some(reason) = self.gpu.errors.lost() {
            self.drop_cache(|_| true);
            return Err(RuntimeError::DeviceLost(reason));
        }
        Ok(())
    }

    /// Releases least recently used retained outputs beyond the cache budget; entries of
    /// the last frame stay.
    fn evict_cache(&mut self) {
        while self.cached_bytes() > self.cache_budget {
            let oldest = self
                .cache
                .iter()
                .filter(|(_, c)| c.last_used < self.frame_counter)
                .min_by_key(|(_, c)| c.last_used)
                .map(|(id, _)| id.clone());
            match oldest {
                Some(id) => self.drop_cache(|other| other == id),
                None => break,
            }
        }
    }

    /// Refuses a frame whose textures and readback would exceed the memory budget or
    /// the adapter's largest buffer, before anything is allocated: at 16384² a look
    /// needs gigabytes, and running out mid-frame aborts the process.
    fn check_memory(
        &self,
        graph: &Graph,
        plan: &Plan,
        kinds: &HashMap<&str, &'static dyn NodeKind>,
    ) -> Result<(), RuntimeError> {
        let output = &plan.resources[plan.output];
        let (width, height) = (output.extent.width, output.extent.height);
        let textures = if self.incremental {
            plan.naive_bytes(texel_bytes)
        } else {
            plan.pooled_bytes(texel_bytes)
        };
        let scratch: u64 = plan
            .steps
            .iter()
            .map(|s| {
                kinds[s.node.as_str()].scratch_bytes(&graph.nodes[&s.node].params, width, height)
            })
            .max()
            .unwrap_or(0);
        // What is read back is the image at the output size: a supersampled frame's
        // output is filtered down first.
        let factor = self.supersample;
        let (out_width, out_height) = (width / factor, height / factor);
        let pixels = u64::from(out_width) * u64::from(out_height);
        let buffer = u64::from(padded_row_bytes(out_width, output.ty)) * u64::from(out_height);
        // The mapped buffer, its copy, and the decoded f32 RGBA image.
        let readback = 2 * buffer + pixels * 16;
        let total = textures + scratch + readback;
        let image = match factor {
            1 => format!("a {width}x{height} frame of this graph"),
            k => format!(
                "a {out_width}x{out_height} frame of this graph supersampled {k}× (rendered \
                 at {width}x{height})"
            ),
        };
        // The budget first: it is the user's own limit, and the one to raise.
        if total > self.memory_budget {
            return Err(RuntimeError::Memory(format!(
                "{image} needs about {} ({} of textures, {} of scratch \
                 targets, {} to read the image back), over the memory budget of {}. Render \
                 a smaller --size{} or raise --max-memory.",
                byte_size(total),
                byte_size(textures),
                byte_size(scratch),
                byte_size(readback),
                byte_size(self.memory_budget),
                if factor > 1 {
                    ", a lower --supersample"
                } else {
                    ""
                },
            )));
        }
        if buffer > self.gpu.max_buffer_size {
            // Sizes that round alike (2147483648 bytes against at most 2147483647 read
            // "2.00 GiB … at most 2.00 GiB") are given in bytes.
            let (needed, allowed) = match (byte_size(buffer), byte_size(self.gpu.max_buffer_size)) {
                (a, b) if a == b => (
                    format!("{buffer} bytes"),
                    format!("{} bytes", self.gpu.max_buffer_size),
                ),
                sizes => sizes,
            };
            return Err(RuntimeError::Memory(format!(
                "a {out_width}x{out_height} image needs a {needed} readback buffer; {} allows \
                 at most {allowed} in one buffer. Render a smaller --size.",
                self.gpu.describe(),
            )));
        }
        Ok(())
    }

    /// Releases the retained outputs of the nodes `which` selects.
    fn drop_cache(&mut self, which: impl Fn(&str) -> bool) {
        let ids: Vec<String> = self.cache.keys().filter(|id| which(id)).cloned().collect();
        for id in ids {
            if let Some(entry) = self.cache.remove(&id) {
                entry
                    .outputs
                    .into_iter()
                    .flatten()
                    .for_each(|t| self.pool.release(t));
            }
        }
    }

    /// The frame uniforms from the live scene node (exactly one may feed the output).
    fn frame_uniforms(
        &self,
        graph: &Graph,
        plan: &Plan,
        kinds: &HashMap<&str, &'static dyn NodeKind>,
        width: u32,
        height: u32,
    ) -> Result<FrameUniforms, RuntimeError> {
        let mut found = Vec::new();
        for step in &plan.steps {
            let node = &graph.nodes[&step.node];
            if let Some(frame) =
                kinds[step.node.as_str()].frame_uniforms(&node.params, &self.model, width, height)
            {
                found.push((step.node.clone(), frame?));
            }
        }
        match found.len() {
            0 => Ok(FrameUniforms::empty(width, height)),
            1 => Ok(found.remove(0).1),
            _ => Err(RuntimeError::Graph(format!(
                "the output depends on {} scene nodes ({}); a graph renders one scene",
                found.len(),
                found
                    .iter()
                    .map(|(id, _)| id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn stats(
        &self,
        graph: &Graph,
        plan: &Plan,
        gpu_ms: &[Option<f64>],
        outcomes: &[StepOutcome],
        (passes, conversion_passes): (u32, u32),
        peak: u64,
        started: Instant,
    ) -> FrameStats {
        let mut nodes: Vec<NodeStats> = plan
            .steps
            .iter()
            .enumerate()
            .map(|(i, step)| {
                let group = outcomes[i].group;
                // A group's time is measured at its root; its other members write nothing.
                let (timed, outputs) = match group.map(|g| &plan.groups[g]) {
                    Some(g) if i != g.root() => (g.root(), Vec::new()),
                    _ => (i, written_outputs(graph, step)),
                };
                NodeStats {
                    id: step.node.clone(),
                    kind: graph.nodes[&step.node].spec.kind.to_string(),
                    state: if outcomes[i].cached {
                        "cached"
                    } else if group.is_some() {
                        "fused"
                    } else {
                        NodeState::Run.name()
                    },
                    group,
                    gpu_ms: if outcomes[i].cached || !outcomes[timed].drew {
                        None
                    } else {
                        gpu_ms[timed]
                    },
                    outputs,
                    cpu_ms: outcomes[i].cpu_ms,
                }
            })
            .collect();
        nodes.extend(
            plan.states
                .iter()
                .filter(|(_, s)| **s != NodeState::Run)
                .map(|(id, state)| NodeStats {
                    id: id.clone(),
                    kind: graph.nodes[id].spec.kind.to_string(),
                    state: state.name(),
                    group: None,
                    gpu_ms: None,
                    cpu_ms: 0.0,
                    outputs: Vec::new(),
                }),
        );
        FrameStats {
            adapter: self.gpu.info.name.clone(),
            backend: self.gpu.info.backend.to_string(),
            size: [
                plan.resources[plan.output].extent.width,
                plan.resources[plan.output].extent.height,
            ],
            nodes,
            passes,
            conversion_passes,
            peak_texture_bytes: peak,
            naive_texture_bytes: plan.naive_bytes(texel_bytes) + self.pool.scratch_bytes(),
            frame_ms: started.elapsed().as_secs_f64() * 1e3,
        }
    }
}

/// How many uniform backgrounds [`Renderer`] keeps before it forgets them all (a
/// turntable makes a new one each frame).
const BACKGROUNDS_KEPT: usize = 64;

/// How many backgrounds that vary by pixel [`Renderer`] keeps (seen once, or drawn):
/// a few graphs or previews side by side; each drawn one holds a frame-sized texture
/// per output.
const KEPT_BACKGROUNDS: usize = 8;

/// Error scopes for validation, out-of-memory and internal errors, popped together.
struct ErrorScopes {
    scopes: Vec<wgpu::ErrorScopeGuard>,
}

impl ErrorScopes {
    fn push(device: &wgpu::Device) -> Self {
        ErrorScopes {
            scopes: [
                wgpu::ErrorFilter::Validation,
                wgpu::ErrorFilter::OutOfMemory,
                wgpu::ErrorFilter::Internal,
            ]
            .into_iter()
            .map(|filter| device.push_error_scope(filter))
            .collect(),
        }
    }

    /// The first error caught, as text. Native wgpu resolves the futures at once.
    fn pop(mut self) -> Option<String> {
        let mut first = None;
        while let Some(scope) = self.scopes.pop() {
            if let Some(error) = pollster::block_on(scope.pop()) {
                first.get_or_insert(error.to_string());
            }
        }
        first
    }
}

impl Drop for ErrorScopes {
    /// Scopes must be popped in the reverse order of their pushes.
    fn drop(&mut self) {
        while let Some(scope) = self.scopes.pop() {
            drop(scope);
        }
    }
}

/// A frame-level wgpu error, attributed to the node whose pass it names (passes are
/// labelled with node ids) when it names one.
fn blame(message: String, plan: &Plan) -> RuntimeError {
    match plan
        .steps
        .iter()
        .find(|s| message.contains(&format!("'{}'", s.node)))
    {
        Some(step) => RuntimeError::NodeGpu {
            node: step.node.clone(),
            message,
        },
        None => RuntimeError::Gpu(message),
    }
}

/// Names of the output sockets a step writes (those somebody reads).
fn written_outputs(graph: &Graph, step: &Step) -> Vec<String> {
    let spec = graph.nodes[&step.node].spec;
    spec.outputs
        .iter()
        .zip(&step.outputs)
        .filter(|(_, rid)| rid.is_some())
        .map(|(s, _)| s.name.to_string())
        .collect()
}

/// The implementation of every node kind in the graph.
fn resolve_kinds<'g>(
    graph: &'g Graph,
    catalog: &dyn KindCatalog,
) -> Result<HashMap<&'g str, &'static dyn NodeKind>, RuntimeError> {
    graph
        .nodes
        .values()
        .map(|n| {
            catalog
                .implementation(n.spec.kind)
                .map(|k| (n.id.as_str(), k))
                .ok_or_else(|| RuntimeError::UnknownKind {
                    node: n.id.clone(),
                    kind: n.spec.kind.to_string(),
                })
        })
        .collect()
}

/// The node's uniform buffer, (re)created when its size changes, with `bytes` written.
fn params_buffer(
    buffers: &mut HashMap<String, UniformBuffer>,
    gpu: &Gpu,
    node: &str,
    bytes: &[u8],
) -> wgpu::Buffer {
    let size = bytes.len().max(16) as u64;
    let uniform = buffers
        .entry(node.to_string())
        .or_insert_with(|| UniformBuffer::new(&gpu.device, node, size));
    if uniform.buffer.size() != size {
        *uniform = UniformBuffer::new(&gpu.device, node, size);
    }
    uniform.write(&gpu.queue, bytes);
    uniform.buffer.clone()
}

/// A uniform buffer with the bytes last written to it: a frame whose values did not
/// change writes nothing (each write is a staging copy the next submit carries).
struct UniformBuffer {
    buffer: wgpu::Buffer,
    bytes: Vec<u8>,
}

impl UniformBuffer {
    fn new(device: &wgpu::Device, label: &str, size: u64) -> Self {
        UniformBuffer {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            bytes: Vec::new(),
        }
    }

    fn write(&mut self, queue: &wgpu::Queue, bytes: &[u8]) {
        if !bytes.is_empty() && bytes != self.bytes.as_slice() {
            queue.write_buffer(&self.buffer, 0, bytes);
            self.bytes = bytes.to_vec();
        }
    }
}

/// 1×1 textures bound where an optional input is left open: "lit" for a shadow input,
/// zero for everything else.
fn neutral_textures(gpu: &Gpu) -> HashMap<SocketType, wgpu::TextureView> {
    use SocketType::*;
    SocketType::ALL
        .into_iter()
        .map(|ty| {
            let texel = format_of(ty).block_copy_size(None).expect("uncompressed") as usize;
            let fill = if ty == ShadowMap { 255u8 } else { 0 };
            let texture = gpu.device.create_texture_with_data(
                &gpu.queue,
                &wgpu::TextureDescriptor {
                    label: Some("runtime.neutral"),
                    size: wgpu::Extent3d {
                        width: 1,
                        height: 1,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: format_of(ty),
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                &vec![fill; texel],
            );
            (
                ty,
                texture.create_view(&wgpu::TextureViewDescriptor::default()),
            )
        })
        .collect()
}

/// Begin/end timestamps for every step of a frame.
struct Timestamps {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    count: u32,
}

impl Timestamps {
    /// Queries needed for `steps` steps (a begin and an end each).
    fn count_for(steps: u32) -> u32 {
        (steps * 2).max(2)
    }

    fn new(device: &wgpu::Device, steps: u32) -> Self {
        let count = Self::count_for(steps);
        let bytes = u64::from(count) * 8;
        Timestamps {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("frame.timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame.timestamps.resolve"),
                size: bytes,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            read: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame.timestamps.read"),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            count,
        }
    }

    fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..self.count, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, u64::from(self.count) * 8);
    }

    /// Milliseconds per step (begin to end query).
    fn read(&self, gpu: &Gpu) -> Result<Vec<Option<f64>>, RuntimeError> {
        let bytes = map_read(&gpu.device, &self.read)?;
        let ticks: Vec<u64> = bytes
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        let period = f64::from(gpu.queue.get_timestamp_period());
        Ok(ticks
            .chunks_exact(2)
            .map(|pair| (pair[1] > pair[0]).then(|| (pair[1] - pair[0]) as f64 * period / 1e6))
            .collect())
    }
}

/// A texture-to-buffer copy recorded in the frame's encoder.
struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    ty: SocketType,
}

impl Readback {
    fn record(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        ty: SocketType,
        reuse: Option<wgpu::Buffer>,
    ) -> Self {
        let texel = format_of(ty)
            .block_copy_size(None)
            .expect("uncompressed format");
        let (buffer, _) = record_copy(device, encoder, texture, texel, reuse);
        Readback {
            buffer,
            width: texture.width(),
            height: texture.height(),
            ty,
        }
    }

    /// The image, and the buffer for the next frame to reuse.
    fn finish(self, device: &wgpu::Device) -> Result<(Image, wgpu::Buffer), RuntimeError> {
        let bytes = map_read(device, &self.buffer)?;
        let image = decode(&bytes, self.width, self.height, self.ty).ok_or_else(|| {
            RuntimeError::Memory(format!(
                "out of memory decoding the {}x{} image",
                self.width, self.height
            ))
        })?;
        Ok((image, self.buffer))
    }
}

/// Records a copy of all of `texture` (`texel` bytes per pixel) into a mappable buffer,
/// `reuse`d when it has the right size; returns it and its padded row length.
pub(crate) fn record_copy(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    texel: u32,
    reuse: Option<wgpu::Buffer>,
) -> (wgpu::Buffer, u32) {
    let extent = texture.size();
    let row = (extent.width * texel).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let size = u64::from(row) * u64::from(extent.height);
    let buffer = reuse.filter(|b| b.size() == size).unwrap_or_else(|| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame.readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(extent.height),
            },
        },
        extent,
    );
    (buffer, row)
}

/// Maps a buffer, waits for the GPU and copies its bytes out.
pub(crate) fn map_read(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
) -> Result<Vec<u8>, RuntimeError> {
    let slice = buffer.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = sender.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RuntimeError::Gpu(e.to_string()))?;
    receiver
        .recv()
        .map_err(|e| RuntimeError::Gpu(e.to_string()))?
        .map_err(|e| RuntimeError::Gpu(format!("reading back a texture: {e}")))?;
    let mapped = slice
        .get_mapped_range()
        .map_err(|e| RuntimeError::Gpu(e.to_string()))?;
    let mut bytes = Vec::new();
    bytes.try_reserve_exact(mapped.len()).map_err(|_| {
        RuntimeError::Memory(format!("out of memory reading back {} bytes", mapped.len()))
    })?;
    bytes.extend_from_slice(&mapped);
    drop(mapped);
    buffer.unmap();
    Ok(bytes)
}
