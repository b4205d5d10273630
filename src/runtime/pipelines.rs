//! Shader modules and pipelines, cached so a frame after the first builds nothing:
//! modules by kind, bind group layouts by kind, pipelines by a small key struct (kind,
//! variant, target formats), as Bevy's specialised pipelines do.

use std::collections::HashMap;

use crate::graph::NodeSpec;

use super::formats::sample_type;
use super::gpu::Gpu;
use super::kind_shaders::KindShaders;
use super::shader::{ShaderComposer, ShaderOverrides};
use super::RuntimeError;

/// What makes two pipelines of one kind (or of one runtime shader) differ: typed, so the
/// key says what the pipeline is built from and two callers cannot mean different
/// pipelines by one name.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    /// Node kind (or `runtime/<shader>`).
    pub kind: &'static str,
    /// Which pipeline of it.
    pub variant: Variant,
    /// Colour target formats; `None` where the output is not read this frame.
    pub targets: Vec<Option<wgpu::TextureFormat>>,
}

/// Which pipeline of a kind a [`PipelineKey`] names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// A full-screen pass of the kind's shader (`PassContext::fullscreen_pipeline`).
    Fullscreen(Fullscreen),
    /// A pipeline a kind or the runtime builds itself (a depth pass of the model, a
    /// multisampled draw, the display pass), by what sets it apart from its others.
    Own(&'static str),
}

/// A full-screen pass's entry points and how it uses a depth attachment: what its
/// pipeline is built from besides the targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Fullscreen {
    /// The vertex entry: `vs_main`, the full-screen triangle, or one at another depth
    /// (a kind's, to test marks against).
    pub vertex: &'static str,
    /// The fragment entry.
    pub fragment: &'static str,
    /// The depth attachment's test, where the pass has one.
    pub depth: Option<DepthTest>,
}

impl Fullscreen {
    /// `vs_main` and `fs_main`, no depth attachment.
    pub const MAIN: Fullscreen = Fullscreen::fragment("fs_main");

    /// `vs_main` and `fragment`, no depth attachment.
    pub const fn fragment(fragment: &'static str) -> Self {
        Fullscreen {
            vertex: "vs_main",
            fragment,
            depth: None,
        }
    }

    /// The same over a depth attachment used as `depth` says.
    pub const fn over(self, depth: DepthTest) -> Self {
        Fullscreen {
            depth: Some(depth),
            ..self
        }
    }

    /// The same with the vertex entry `vertex`.
    pub const fn from_vertex(self, vertex: &'static str) -> Self {
        Fullscreen { vertex, ..self }
    }
}

/// How a full-screen pass uses a depth attachment ([`MODEL_DEPTH_FORMAT`](super::MODEL_DEPTH_FORMAT);
/// the triangle's depth is 0): a pass that marks the pixels it did not discard writes
/// it; a pass over marked pixels only tests `Equal`
/// ([`PassContext::draw_fullscreen_over`](super::PassContext::draw_fullscreen_over)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DepthTest {
    /// Whether passing fragments write their depth.
    pub write: bool,
    /// The comparison.
    pub compare: wgpu::CompareFunction,
}

impl DepthTest {
    /// Marks every pixel it draws (writes depth 0 over the clear of 1).
    pub const MARK: DepthTest = DepthTest {
        write: true,
        compare: wgpu::CompareFunction::Always,
    };
    /// Draws only where an earlier pass marked.
    pub const MARKED: DepthTest = DepthTest {
        write: false,
        compare: wgpu::CompareFunction::Equal,
    };

    /// The pipeline's depth state.
    pub fn state(self) -> wgpu::DepthStencilState {
        depth_test(self.write, self.compare)
    }
}

/// Caches shared by all passes.
pub struct PipelineCache {
    composer: ShaderComposer,
    modules: HashMap<&'static str, wgpu::ShaderModule>,
    node_layouts: HashMap<&'static str, wgpu::BindGroupLayout>,
    extra_layouts: HashMap<&'static str, wgpu::BindGroupLayout>,
    pipelines: HashMap<PipelineKey, wgpu::RenderPipeline>,
    compute_pipelines: HashMap<(&'static str, &'static str), wgpu::ComputePipeline>,
    samplers: HashMap<SamplerSpec, wgpu::Sampler>,
    /// Pipelines built since creation (a frame that builds none is fully warm).
    pub built: usize,
    /// Bind groups by layout and resources, used this frame and the one before: pooled
    /// textures come back in the same order each frame, so a steady frame creates none.
    bind_groups: HashMap<BindGroupKey, wgpu::BindGroup>,
    previous_bind_groups: HashMap<BindGroupKey, wgpu::BindGroup>,
    /// Bind groups created through [`PipelineCache::bind_group`] since creation.
    pub bind_groups_created: usize,
}

/// A bind group of buffers at bindings `0..buffers.len()` and texture views after them.
#[derive(PartialEq, Eq, Hash)]
struct BindGroupKey {
    layout: wgpu::BindGroupLayout,
    buffers: Vec<wgpu::Buffer>,
    views: Vec<wgpu::TextureView>,
    samplers: Vec<wgpu::Sampler>,
}

impl PipelineCache {
    /// An empty cache with the shared shader modules registered, for an adapter that
    /// gathers or not ([`ShaderComposer::set_gathers`]).
    pub fn new(gathers: bool) -> Result<Self, RuntimeError> {
        PipelineCache::with_shaders(ShaderOverrides::default(), gathers)
    }

    /// An empty cache whose shaders are read from `overrides` where it has them.
    pub fn with_shaders(overrides: ShaderOverrides, gathers: bool) -> Result<Self, RuntimeError> {
        let mut composer = ShaderComposer::with_overrides(overrides)?;
        composer.set_gathers(gathers);
        Ok(PipelineCache {
            composer,
            modules: HashMap::new(),
            node_layouts: HashMap::new(),
            extra_layouts: HashMap::new(),
            pipelines: HashMap::new(),
            compute_pipelines: HashMap::new(),
            samplers: HashMap::new(),
            built: 0,
            bind_groups: HashMap::new(),
            previous_bind_groups: HashMap::new(),
            bind_groups_created: 0,
        })
    }

    /// The composed shader module of `kind`.
    pub fn module(
        &mut self,
        device: &wgpu::Device,
        kind: &'static str,
        source: &str,
    ) -> Result<wgpu::ShaderModule, RuntimeError> {
        if let Some(m) = self.modules.get(kind) {
            return Ok(m.clone());
        }
        let file = format!("shaders/{kind}.wgsl");
        let naga = self.composer.compose(&file, source)?;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(kind),
            source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(naga)),
        });
        self.modules.insert(kind, module.clone());
        Ok(module)
    }

    /// A shader module composed from generated WGSL (`file` names it in errors); the
    /// caller caches it (`runtime::generate` does, by the text).
    pub fn compose_uncached(
        &mut self,
        device: &wgpu::Device,
        file: &str,
        source: &str,
    ) -> Result<wgpu::ShaderModule, RuntimeError> {
        let naga = self.composer.compose(file, source)?;
        Ok(device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(file),
            source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(naga)),
        }))
    }

    /// The bind group of `layout` with `buffers` at bindings `0..`, `views` after them and
    /// `samplers` after those, reused while the same resources are bound frame after frame.
    pub fn bind_group(
        &mut self,
        device: &wgpu::Device,
        label: &str,
        layout: &wgpu::BindGroupLayout,
        (buffers, views, samplers): (&[&wgpu::Buffer], &[&wgpu::TextureView], &[wgpu::Sampler]),
    ) -> wgpu::BindGroup {
        let key = BindGroupKey {
            layout: layout.clone(),
            buffers: buffers.iter().map(|b| (*b).clone()).collect(),
            views: views.iter().map(|v| (*v).clone()).collect(),
            samplers: samplers.to_vec(),
        };
        if let Some(group) = self.bind_groups.get(&key) {
            return group.clone();
        }
        let group =
            match self.previous_bind_groups.remove(&key) {
                Some(group) => group,
                None => {
                    let mut entries: Vec<wgpu::BindGroupEntry> = buffers
                        .iter()
                        .enumerate()
                        .map(|(i, buffer)| wgpu::BindGroupEntry {
                            binding: i as u32,
                            resource: buffer.as_entire_binding(),
                        })
                        .collect();
                    entries.extend(views.iter().enumerate().map(|(i, view)| {
                        wgpu::BindGroupEntry {
                            binding: (buffers.len() + i) as u32,
                            resource: wgpu::BindingResource::TextureView(view),
                        }
                    }));
                    let first = buffers.len() + views.len();
                    entries.extend(samplers.iter().enumerate().map(|(i, sampler)| {
                        wgpu::BindGroupEntry {
                            binding: (first + i) as u32,
                            resource: wgpu::BindingResource::Sampler(sampler),
                        }
                    }));
                    self.bind_groups_created += 1;
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some(label),
                        layout,
                        entries: &entries,
                    })
                }
            };
        self.bind_groups.insert(key, group.clone());
        group
    }

    /// Ends a frame for the bind group cache: groups the next frame does not use are
    /// dropped after it, so textures the pool let go of are not kept alive.
    pub fn end_frame(&mut self) {
        self.previous_bind_groups = std::mem::take(&mut self.bind_groups);
    }

    /// The shader overrides this cache composes with.
    pub fn shaders(&self) -> &ShaderOverrides {
        self.composer.overrides()
    }

    /// Composes and validates every overridden shader (see
    /// [`ShaderComposer::check_overrides`]).
    pub fn check_shaders(
        &mut self,
        kinds: &dyn Fn(&str) -> Option<KindShaders>,
    ) -> Result<(), RuntimeError> {
        self.composer.check_overrides(kinds)
    }

    /// Registers a pointwise kind's `apply` module with the composer (once).
    pub fn add_pointwise(&mut self, kind: &str, source: &str) -> Result<(), RuntimeError> {
        self.composer.add_pointwise(kind, source)
    }

    /// Group 1 of an image-space pass: binding 0 the node's params uniform, then one
    /// texture per input socket in declaration order, then the kind's `samplers` (see
    /// [`NodeKind::samplers`](super::NodeKind::samplers)). A kind with samplers binds its
    /// filterable inputs (colour, masks) as filterable textures, so it may sample them.
    pub fn node_layout(
        &mut self,
        device: &wgpu::Device,
        spec: &'static NodeSpec,
        samplers: &[SamplerSpec],
    ) -> wgpu::BindGroupLayout {
        self.node_layouts
            .entry(spec.kind)
            .or_insert_with(|| {
                let mut entries = vec![uniform_entry(0, wgpu::ShaderStages::FRAGMENT)];
                entries.extend(spec.inputs.iter().enumerate().map(|(i, socket)| {
                    wgpu::BindGroupLayoutEntry {
                        binding: i as u32 + 1,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Texture {
                            sample_type: if samplers.is_empty() {
                                sample_type(socket.ty)
                            } else {
                                filterable_sample_type(socket.ty)
                            },
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        },
                        count: None,
                    }
                }));
                let first = spec.inputs.len() as u32 + 1;
                entries.extend(samplers.iter().enumerate().map(|(i, sampler)| {
                    wgpu::BindGroupLayoutEntry {
                        binding: first + i as u32,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Sampler(sampler.binding_type()),
                        count: None,
                    }
                }));
                device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(spec.kind),
                    entries: &entries,
                })
            })
            .clone()
    }

    /// The sampler for `spec`, created once and shared by every kind that asks for it.
    pub fn sampler(&mut self, device: &wgpu::Device, spec: SamplerSpec) -> wgpu::Sampler {
        self.samplers
            .entry(spec)
            .or_insert_with(|| {
                device.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some("runtime.sampler"),
                    address_mode_u: spec.address,
                    address_mode_v: spec.address,
                    address_mode_w: spec.address,
                    mag_filter: spec.filter,
                    min_filter: spec.filter,
                    mipmap_filter: wgpu::MipmapFilterMode::Nearest,
                    compare: spec.compare,
                    ..Default::default()
                })
            })
            .clone()
    }

    /// A kind's own bind group layout beyond group 1 (a shadow depth map, a paper
    /// texture), built from `entries` the first time `label` is asked for.
    pub fn extra_layout(
        &mut self,
        device: &wgpu::Device,
        label: &'static str,
        entries: &[wgpu::BindGroupLayoutEntry],
    ) -> wgpu::BindGroupLayout {
        self.extra_layouts
            .entry(label)
            .or_insert_with(|| {
                device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(label),
                    entries,
                })
            })
            .clone()
    }

    /// The cached pipeline for `key`, built by `build` the first time.
    pub fn pipeline(
        &mut self,
        key: PipelineKey,
        build: impl FnOnce(&mut Self) -> Result<wgpu::RenderPipeline, RuntimeError>,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        if let Some(p) = self.pipelines.get(&key) {
            return Ok(p.clone());
        }
        let pipeline = build(self)?;
        self.built += 1;
        self.pipelines.insert(key, pipeline.clone());
        Ok(pipeline)
    }
}

impl PipelineCache {
    /// The cached compute pipeline `entry` of the runtime shader `module`, built by
    /// `build` the first time.
    pub fn compute_pipeline(
        &mut self,
        module: &'static str,
        entry: &'static str,
        build: impl FnOnce(&mut Self) -> Result<wgpu::ComputePipeline, RuntimeError>,
    ) -> Result<wgpu::ComputePipeline, RuntimeError> {
        if let Some(p) = self.compute_pipelines.get(&(module, entry)) {
            return Ok(p.clone());
        }
        let pipeline = build(self)?;
        self.built += 1;
        self.compute_pipelines
            .insert((module, entry), pipeline.clone());
        Ok(pipeline)
    }
}

/// A sampler a node kind binds after its input textures: how it filters between texels
/// and what it reads outside the texture. Samplers are cached by this value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerSpec {
    /// Linear: bilinear interpolation of the 2×2 nearest texels (what FXAA's edge search
    /// relies on); nearest: the closest texel.
    pub filter: wgpu::FilterMode,
    /// Outside [0, 1]: usually clamp to the edge, so a kernel at the border repeats it.
    pub address: wgpu::AddressMode,
    /// A comparison sampler (depth maps: `textureSampleCompare*`) with this test.
    pub compare: Option<wgpu::CompareFunction>,
}

impl SamplerSpec {
    /// Bilinear filtering, clamped to the edge.
    pub const LINEAR_CLAMP: SamplerSpec = SamplerSpec {
        filter: wgpu::FilterMode::Linear,
        address: wgpu::AddressMode::ClampToEdge,
        compare: None,
    };

    /// The nearest texel, clamped to the edge: what the gathers of
    /// `shaders/shared/fullscreen.wgsl` take, so they read exactly the texels clamped
    /// loads would.
    pub const NEAREST_CLAMP: SamplerSpec = SamplerSpec {
        filter: wgpu::FilterMode::Nearest,
        address: wgpu::AddressMode::ClampToEdge,
        compare: None,
    };

    fn binding_type(self) -> wgpu::SamplerBindingType {
        if self.compare.is_some() {
            return wgpu::SamplerBindingType::Comparison;
        }
        match self.filter {
            wgpu::FilterMode::Linear => wgpu::SamplerBindingType::Filtering,
            wgpu::FilterMode::Nearest => wgpu::SamplerBindingType::NonFiltering,
        }
    }
}

/// The sample type of a socket's texture in a layout that has filtering samplers: the
/// format's own (filterable for half floats and unorm bytes, not for 32-bit floats).
fn filterable_sample_type(ty: crate::graph::SocketType) -> wgpu::TextureSampleType {
    super::formats::format_of(ty)
        .sample_type(None, None)
        .unwrap_or_else(|| sample_type(ty))
}

/// A uniform-buffer binding: every params block and the frame uniforms.
pub fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A 2D texture read with `textureLoad` (unfilterable float): socket inputs of the
/// runtime's own passes and a kind's extra textures.
pub fn texture_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// Checks that one pass of `node` writing `targets` fits the adapter: the number of
/// colour attachments and their bytes per sample (WebGPU's rule: each target's byte
/// cost, aligned to its component size). WebGL2 allows 4 targets and 32 bytes.
pub fn check_target_limits(
    node: &str,
    targets: &[Option<wgpu::TextureFormat>],
    gpu: &Gpu,
) -> Result<(), RuntimeError> {
    let attachments = targets
        .iter()
        .rposition(Option::is_some)
        .map_or(0, |i| i + 1) as u32;
    let mut bytes = 0u32;
    for format in targets.iter().flatten() {
        let align = format.target_component_alignment().unwrap_or(1);
        bytes = bytes.div_ceil(align) * align + format.target_pixel_byte_cost().unwrap_or(0);
    }
    let caps = gpu.targets;
    if attachments > caps.max_attachments || bytes > caps.max_bytes_per_sample {
        let formats: Vec<String> = targets.iter().flatten().map(|f| format!("{f:?}")).collect();
        return Err(RuntimeError::Limits {
            node: node.to_string(),
            message: format!(
                "one pass would write {attachments} colour targets ({}) taking {bytes} bytes per \
                 sample; {} allows {} targets and {} bytes per sample. Read fewer of this \
                 node's outputs.",
                formats.join(", "),
                gpu.describe(),
                caps.max_attachments,
                caps.max_bytes_per_sample
            ),
        });
    }
    Ok(())
}

/// A full-screen pipeline: `vs_main` draws the full-screen triangle (no vertex buffers),
/// `fragment` writes `targets`; `layout` `None` lets wgpu derive it. Every image-space
/// pass (node kinds, fused groups, display, supersampling, the bench's trivial pass) is
/// one of these.
pub fn fullscreen_render_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: Option<&wgpu::PipelineLayout>,
    (module, fragment): (&wgpu::ShaderModule, &str),
    targets: &[Option<wgpu::TextureFormat>],
) -> wgpu::RenderPipeline {
    fullscreen_render_pipeline_over(device, label, layout, (module, fragment), targets, None)
}

/// How a full-screen pass uses a depth attachment (the triangle's depth is 0): a
/// background drawn under the model depth neither tests nor writes it (`PassContext::draw_cover`);
/// a pass that marks the pixels it did not discard writes it; a pass over marked pixels
/// only tests `Equal` ([`PassContext::draw_fullscreen_over`](super::PassContext::draw_fullscreen_over)).
pub fn depth_test(write: bool, compare: wgpu::CompareFunction) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: super::formats::MODEL_DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

/// The same, in a pass with a depth attachment used as `depth` says ([`depth_test`]).
pub fn fullscreen_render_pipeline_over(
    device: &wgpu::Device,
    label: &str,
    layout: Option<&wgpu::PipelineLayout>,
    (module, fragment): (&wgpu::ShaderModule, &str),
    targets: &[Option<wgpu::TextureFormat>],
    depth: Option<wgpu::DepthStencilState>,
) -> wgpu::RenderPipeline {
    fullscreen_render_pipeline_from(
        device,
        label,
        layout,
        (module, "vs_main", fragment),
        targets,
        depth,
    )
}

/// The same with the vertex entry `vertex` in place of `vs_main`: a full-screen
/// triangle at another depth, tested against marks (`fs_despeckle_near`).
pub fn fullscreen_render_pipeline_from(
    device: &wgpu::Device,
    label: &str,
    layout: Option<&wgpu::PipelineLayout>,
    (module, vertex, fragment): (&wgpu::ShaderModule, &str, &str),
    targets: &[Option<wgpu::TextureFormat>],
    depth: Option<wgpu::DepthStencilState>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout,
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vertex),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: depth,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment),
            compilation_options: Default::default(),
            targets: &color_targets(targets),
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Colour target states for the given formats (no blending: passes overwrite).
pub fn color_targets(
    formats: &[Option<wgpu::TextureFormat>],
) -> Vec<Option<wgpu::ColorTargetState>> {
    formats
        .iter()
        .map(|f| {
            f.map(|format| wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        })
        .collect()
}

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

/// Begins a pass with one colour target, cleared to `clear` and stored, and no depth:
/// the runtime's one-target passes start here.
pub fn one_target_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    (target, clear): (&wgpu::TextureView, wgpu::Color),
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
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
    })
}

/// Records one pass that clears `target` to `clear` and draws `pipeline`'s full-screen
/// triangle over it with `groups` bound from group 0: the runtime's one-target passes
/// (supersampling's filter, the display pass) and the benchmark's trivial pass.
pub fn draw_fullscreen_triangle(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    target: (&wgpu::TextureView, wgpu::Color),
    pipeline: &wgpu::RenderPipeline,
    groups: &[&wgpu::BindGroup],
) {
    let mut pass = one_target_pass(encoder, label, target);
    pass.set_pipeline(pipeline);
    for (index, group) in groups.iter().enumerate() {
        pass.set_bind_group(index as u32, *group, &[]);
    }
    pass.draw(0..3, 0..1);
}
