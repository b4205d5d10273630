//! The model on the GPU: one vertex and one index buffer, the rest pose's positions as a
//! second vertex buffer, and one bind group per material (base colour + base colour
//! texture, sRGB-decoded by the sampler's format). Uploaded once per model; frames only
//! bind it.

use wgpu::util::DeviceExt;

use super::formats::texture_2d;
use super::pipelines::uniform_entry;
use crate::scene::{Model, Vertex};

/// Per-material uniform of `scene.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct MaterialUniform {
    base_color: [f32; 4],
    /// x: the material's id as the scene's `material` output stores it.
    id: [f32; 4],
}

/// The `material` output's value for material `index`: (index mod 255 + 1) / 255, exact
/// in an 8-bit target; 0 is left for no model. Two materials 255 apart share an id.
fn material_id(index: usize) -> f32 {
    ((index % 255) + 1) as f32 / 255.0
}

/// A process-wide counter for [`GpuScene::version`].
fn next_version() -> u64 {
    static VERSIONS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    VERSIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// One draw: an index range with its material.
pub struct Draw {
    /// First index.
    pub first_index: u32,
    /// Number of indices.
    pub index_count: u32,
    /// Index into [`GpuScene::materials`].
    pub material: usize,
}

/// GPU copy of a [`Model`].
pub struct GpuScene {
    /// Which geometry the buffers hold: new for every upload and every pose written,
    /// unique in the process, so a kept texture drawn from the model (the light's map,
    /// the silhouette coverage) is keyed by it.
    pub version: u64,
    /// Interleaved [`Vertex`] data.
    pub vertices: wgpu::Buffer,
    /// The rest pose's positions, `[f32; 3]` a vertex (vertex buffer slot 1, location
    /// 3): a pose, from the CPU or the GPU's skinning pass, is written over
    /// [`GpuScene::vertices`] only, so a pass that reads these
    /// ([`MeshPipeline::build_reading_rest`]) places each point where it is at rest,
    /// on a deforming surface as on a rigid one (the scene's `rest_position`).
    pub rest: wgpu::Buffer,
    /// u32 indices.
    pub indices: wgpu::Buffer,
    /// Draw calls, one per primitive.
    pub draws: Vec<Draw>,
    /// Bind group (group 1 of the scene pass) per material.
    pub materials: Vec<wgpu::BindGroup>,
    /// Layout of those bind groups.
    pub material_layout: wgpu::BindGroupLayout,
}

impl GpuScene {
    /// Draws the whole model into `pass` (its pipeline and other groups already set),
    /// binding each primitive's material at group `material_group` when given (the
    /// G-buffer) or no material at all (depth-only passes such as the shadow map).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, material_group: Option<u32>) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        // Bound for every pipeline, read only by those built to.
        pass.set_vertex_buffer(1, self.rest.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        for draw in &self.draws {
            if let Some(group) = material_group {
                pass.set_bind_group(group, &self.materials[draw.material], &[]);
            }
            pass.draw_indexed(
                draw.first_index..draw.first_index + draw.index_count,
                0,
                0..1,
            );
        }
    }

    /// The vertex layout matching [`Vertex`] and `scene.wgsl`'s `VertexIn`.
    pub const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
        wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];

    /// The vertex buffer layout for pipelines that draw the model.
    pub fn vertex_layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &Self::VERTEX_ATTRIBUTES,
        }
    }

    /// The rest positions' layout (slot 1): location 3.
    pub const REST_ATTRIBUTES: [wgpu::VertexAttribute; 1] =
        wgpu::vertex_attr_array![3 => Float32x3];

    /// The vertex buffer layout of [`GpuScene::rest`].
    pub fn rest_layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: 12,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &Self::REST_ATTRIBUTES,
        }
    }

    /// Writes a pose's vertices (the model's count and order) over the vertex buffer.
    pub fn write_vertices(&mut self, queue: &wgpu::Queue, vertices: &[Vertex]) {
        queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(vertices));
        self.posed();
    }

    /// Records that a pose was written over the vertex buffer (here, or by the GPU's
    /// skinning pass).
    pub fn posed(&mut self) {
        self.version = next_version();
    }

    /// Uploads the model; `skinned`: its vertex buffer is also a storage buffer, which
    /// the GPU's skinning pass writes poses into (`runtime::skinning`).
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        model: &Model,
        skinned: bool,
    ) -> GpuScene {
        // Written over by each pose of a model that moves (`playback.rs`), and read
        // back to check one (`Renderer::drawn_vertices`).
        let mut usage = wgpu::BufferUsages::VERTEX
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        if skinned {
            usage |= wgpu::BufferUsages::STORAGE;
        }
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene.vertices"),
            contents: bytemuck::cast_slice(&model.vertices),
            usage,
        });
        let rest: Vec<[f32; 3]> = model.vertices.iter().map(|v| v.position).collect();
        let rest = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene.rest"),
            contents: bytemuck::cast_slice(&rest),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene.indices"),
            contents: bytemuck::cast_slice(&model.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene.material_layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("scene.sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let white = upload_texture(device, queue, "scene.white", 1, 1, &[255, 255, 255, 255]);
        let textures: Vec<wgpu::TextureView> = model
            .textures
            .iter()
            .map(|t| upload_texture(device, queue, &t.name, t.width, t.height, &t.rgba8_srgb))
            .collect();
        let materials = model
            .materials
            .iter()
            .enumerate()
            .map(|(index, m)| {
                let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("scene.material"),
                    contents: bytemuck::bytes_of(&MaterialUniform {
                        base_color: m.base_color,
                        id: [material_id(index), 0.0, 0.0, 0.0],
                    }),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                let view = m
                    .texture
                    .and_then(|t| textures.get(t as usize))
                    .unwrap_or(&white);
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("scene.material_bind_group"),
                    layout: &material_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: uniform.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::Sampler(&sampler),
                        },
                    ],
                })
            })
            .collect();
        let draws = model
            .primitives
            .iter()
            .map(|p| Draw {
                first_index: p.first_index,
                index_count: p.index_count,
                material: p.material as usize,
            })
            .collect();
        GpuScene {
            version: next_version(),
            vertices,
            rest,
            indices,
            draws,
            materials,
            material_layout,
        }
    }
}

/// What differs between the pipelines that rasterize the model (the G-buffer and the
/// shadow map's light-view depth); the rest — the vertex layout, two-sided drawing so open
/// meshes (scans, the teapot's patches) show and cast from both sides, depth writes — is
/// the same for every pass over the mesh.
pub struct MeshPipeline<'a> {
    /// Label of the pipeline.
    pub label: &'a str,
    /// Its layout (group 0 is always the frame).
    pub layout: &'a wgpu::PipelineLayout,
    /// The composed shader module.
    pub module: &'a wgpu::ShaderModule,
    /// Vertex entry point.
    pub vertex_entry: &'a str,
    /// Fragment entry point and colour targets; `None` for a depth-only pass.
    pub fragment: Option<(&'a str, &'a [Option<wgpu::ColorTargetState>])>,
    /// Depth attachment format.
    pub depth_format: wgpu::TextureFormat,
    /// Depth test (`Less`, or `Greater` for reversed-Z); `Equal`, against a depth made
    /// before, leaves it as it is (no writes: they would store the value they matched).
    pub depth_compare: wgpu::CompareFunction,
}

impl MeshPipeline<'_> {
    /// Builds the pipeline.
    pub fn build(&self, device: &wgpu::Device) -> wgpu::RenderPipeline {
        self.build_with(device, &[Some(GpuScene::vertex_layout())])
    }

    /// Builds the pipeline with the rest positions ([`GpuScene::rest`]) at location 3.
    pub fn build_reading_rest(&self, device: &wgpu::Device) -> wgpu::RenderPipeline {
        self.build_with(
            device,
            &[
                Some(GpuScene::vertex_layout()),
                Some(GpuScene::rest_layout()),
            ],
        )
    }

    fn build_with(
        &self,
        device: &wgpu::Device,
        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
    ) -> wgpu::RenderPipeline {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(self.label),
            layout: Some(self.layout),
            vertex: wgpu::VertexState {
                module: self.module,
                entry_point: Some(self.vertex_entry),
                compilation_options: Default::default(),
                buffers,
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: self.depth_format,
                depth_write_enabled: Some(self.depth_compare != wgpu::CompareFunction::Equal),
                depth_compare: Some(self.depth_compare),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: self.fragment.map(|(entry, targets)| wgpu::FragmentState {
                module: self.module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// An sRGB RGBA8 texture with its view.
fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> wgpu::TextureView {
    let texture = device.create_texture_with_data(
        queue,
        &texture_2d(
            label,
            (width, height),
            wgpu::TextureFormat::Rgba8UnormSrgb,
            wgpu::TextureUsages::TEXTURE_BINDING,
        ),
        wgpu::util::TextureDataOrder::LayerMajor,
        rgba,
    );
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}
