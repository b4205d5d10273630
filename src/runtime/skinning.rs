//! A model that moves, posed on the GPU: a compute pass of `shaders/runtime/skin.wgsl`
//! writes each pose's positions and normals straight into the vertex buffer every draw
//! reads, so a pose costs the CPU one evaluation of the node tree (the palette and the
//! morph weights, a few kilobytes) and no pass over the vertices.
//!
//! What the GPU binds: the vertices' bindings (mesh-space position and normal, the rest
//! pose as the fallback, influences, morph deltas, flat triangles) as one storage
//! buffer of words written once; the pose (palette matrices, then morph weights) as a
//! second, written each pose; the vertex buffer as the third. Storage buffers, not a
//! uniform: a palette has no fixed size, and GL (ES 3.1 / GL 4.3, which llvmpipe and
//! every desktop driver give) binds storage buffers in compute shaders as Vulkan does.
//! Where compute cannot run ([`Gpu::computes`]) or the bindings exceed the adapter's
//! largest storage binding, the pose is written from the CPU instead
//! (`playback.rs`), which is the same formula in `f64`.
//!
//! The CPU never sees a GPU pose, so the frame's culling (the model's screen region,
//! whether it is in view) uses boxes that hold it, one a body part, found from the
//! palette alone ([`Reach`]).

use glam::Mat4;
use wgpu::util::DeviceExt;

use super::gpu_scene::GpuScene;
use super::pipelines::{uniform_entry, PipelineCache};
use super::{Gpu, RuntimeError};
use crate::scene::{Aabb, Model, Motion, Reach};

/// The WGSL of the skinning passes.
const WGSL: &str = include_str!("../../shaders/runtime/skin.wgsl");

/// Threads a workgroup of `skin.wgsl` runs.
const WORKGROUP: u32 = 64;

/// `skin.wgsl`'s `Layout`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Layout {
    vertices: u32,
    flat_triangles: u32,
    influences_at: u32,
    morphs_at: u32,
    flat_at: u32,
    weights_at: u32,
    row: u32,
    _pad: u32,
    recentre: [f32; 4],
}

/// The GPU side of a model's motion: its bindings uploaded, the two passes, and the
/// last pose written.
pub(super) struct GpuSkin {
    group: wgpu::BindGroup,
    pose_buffer: wgpu::Buffer,
    skin: wgpu::ComputePipeline,
    flat: wgpu::ComputePipeline,
    vertices: u32,
    flat_triangles: u32,
    reach: Reach,
    recentre: Mat4,
    /// The palette and weights last written (the same pose twice is no change).
    last: Option<(Vec<Mat4>, Vec<f32>)>,
    /// Boxes whose union holds the last pose written.
    boxes: Vec<Aabb>,
}

impl GpuSkin {
    /// Uploads `model`'s bindings for posing into `scene`'s vertex buffer (uploaded
    /// with `skinned`). `Err` says why this adapter cannot, and the CPU poses instead.
    pub(super) fn new(
        gpu: &Gpu,
        pipelines: &mut PipelineCache,
        scene: &GpuScene,
        model: &Model,
        motion: &Motion,
    ) -> Result<Result<GpuSkin, String>, RuntimeError> {
        if !gpu.computes {
            return Ok(Err(format!(
                "{} ({:?}) runs no compute passes",
                gpu.info.name, gpu.info.backend
            )));
        }
        let device = &gpu.device;
        let largest = device.limits().max_storage_buffer_binding_size;
        let (palette, weights) = motion.palette_and_weights(None, 0.0);
        let (words, layout) = bound_words(model, motion, palette.len());
        let bytes = 4 * words.len() as u64;
        if bytes > largest {
            return Ok(Err(format!(
                "its bindings take {bytes} bytes, over the adapter's largest storage binding ({largest})"
            )));
        }
        let pose_len = pose_floats(palette.len(), weights.len());
        if 4 * pose_len as u64 > largest {
            return Ok(Err(format!(
                "its palette of {} matrices is over the adapter's largest storage binding",
                palette.len()
            )));
        }
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("skin.layout"),
            contents: bytemuck::bytes_of(&layout),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bound = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("skin.bound"),
            contents: bytemuck::cast_slice(&words),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let pose_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("skin.pose"),
            size: 4 * pose_len as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let storage = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let group_layout = pipelines.extra_layout(
            device,
            "skin.layout",
            &[
                uniform_entry(0, wgpu::ShaderStages::COMPUTE),
                storage(1, true),
                storage(2, true),
                storage(3, false),
            ],
        );
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("skin.group"),
            layout: &group_layout,
            entries: &[&uniform, &bound, &pose_buffer, &scene.vertices]
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect::<Vec<_>>(),
        });
        let mut pipeline = |entry: &'static str| {
            pipelines.compute_pipeline("runtime/skin", entry, |cache| {
                let module = cache.module(device, "runtime/skin", WGSL)?;
                let pipeline_layout =
                    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("skin.pipeline_layout"),
                        bind_group_layouts: &[Some(&group_layout)],
                        immediate_size: 0,
                    });
                Ok(
                    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some(entry),
                        layout: Some(&pipeline_layout),
                        module: &module,
                        entry_point: Some(entry),
                        compilation_options: Default::default(),
                        cache: None,
                    }),
                )
            })
        };
        let (skin, flat) = (pipeline("cs_skin")?, pipeline("cs_flat")?);
        Ok(Ok(GpuSkin {
            group,
            pose_buffer,
            skin,
            flat,
            vertices: layout.vertices,
            flat_triangles: layout.flat_triangles,
            reach: motion.reach(&model.indices),
            recentre: motion.recentre(),
            last: None,
            boxes: Vec::new(),
        }))
    }

    /// Poses the vertex buffer at time `t` of `clip` (`None`: the rest pose): one
    /// submission of the two passes. Returns whether the pose changed.
    pub(super) fn pose(&mut self, gpu: &Gpu, motion: &Motion, clip: Option<usize>, t: f32) -> bool {
        let pose = motion.palette_and_weights(clip, t);
        if self.last.as_ref() == Some(&pose) {
            return false;
        }
        let (palette, weights) = &pose;
        self.boxes = self.reach.boxes(palette, weights, self.recentre);
        let mut floats: Vec<f32> = palette.iter().flat_map(|m| m.to_cols_array()).collect();
        floats.extend_from_slice(weights);
        floats.resize(pose_floats(palette.len(), weights.len()), 0.0);
        gpu.queue
            .write_buffer(&self.pose_buffer, 0, bytemuck::cast_slice(&floats));
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("skin.encoder"),
            });
        // Two passes: every position is written before a flat face reads its corners.
        for (pipeline, threads) in [
            (&self.skin, self.vertices),
            (&self.flat, self.flat_triangles),
        ] {
            if threads == 0 {
                continue;
            }
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("skin.pass"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.group, &[]);
            let (x, y) = dispatch(threads);
            pass.dispatch_workgroups(x, y, 1);
        }
        gpu.queue.submit([encoder.finish()]);
        self.last = Some(pose);
        true
    }

    /// Boxes whose union holds the pose last written, for culling (none before the
    /// first).
    pub(super) fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }
}

/// Workgroups of the dispatch for `threads` threads: rows of at most the 65 535 any
/// adapter allows in one dimension.
fn dispatch(threads: u32) -> (u32, u32) {
    let groups = threads.div_ceil(WORKGROUP);
    let x = groups.min(ROW_GROUPS);
    (x, groups.div_ceil(x.max(1)))
}

/// Workgroups a dispatch row holds.
const ROW_GROUPS: u32 = 65_535;

/// Floats the pose buffer holds: 16 a matrix, then the weights, rounded up to whole
/// vec4s (at least one).
fn pose_floats(matrices: usize, weights: usize) -> usize {
    (16 * matrices + weights).div_ceil(4).max(1) * 4
}

/// `skin.wgsl`'s `bound` array and layout for `model`'s vertices as `motion` binds them,
/// over a palette of `palette_len` matrices.
fn bound_words(model: &Model, motion: &Motion, palette_len: usize) -> (Vec<u32>, Layout) {
    let bindings = motion.bindings();
    let n = bindings.len();
    let bits = |v: glam::Vec3| v.to_array().map(f32::to_bits);
    let mut words = Vec::with_capacity(16 * n);
    let mut influences = Vec::new();
    let mut morphs = Vec::new();
    for (v, rest) in (0..n).zip(&model.vertices) {
        let list = bindings.influences(v);
        let deltas = bindings.morph_deltas(v);
        let flat = if bindings.local_normal(v).is_none() {
            0x8000_0000
        } else {
            0
        };
        words.extend(bits(bindings.local_position(v)));
        words.push((influences.len() / 2) as u32);
        words.extend(bits(bindings.local_normal(v).unwrap_or_default()));
        words.push(list.len() as u32 | flat);
        words.extend(rest.position.map(f32::to_bits));
        words.push((morphs.len() / 7) as u32);
        words.extend(rest.normal.map(f32::to_bits));
        words.push(deltas.len() as u32);
        influences.extend(list.iter().flat_map(|i| [i.matrix, i.weight.to_bits()]));
        morphs.extend(deltas.iter().flat_map(|d| {
            std::iter::once(d.weight)
                .chain(bits(d.position))
                .chain(bits(d.normal))
        }));
    }
    let influences_at = words.len() as u32;
    words.extend(influences);
    let morphs_at = words.len() as u32;
    words.extend(morphs);
    let flat_at = words.len() as u32;
    words.extend(motion.flat_triangles().iter().flatten());
    // A storage binding is never empty.
    if words.is_empty() {
        words.push(0);
    }
    let recentre = motion.recentre().w_axis.to_array();
    let layout = Layout {
        vertices: n as u32,
        flat_triangles: motion.flat_triangles().len() as u32,
        influences_at,
        morphs_at,
        flat_at,
        weights_at: 16 * palette_len as u32,
        row: ROW_GROUPS * WORKGROUP,
        _pad: 0,
        recentre,
    };
    (words, layout)
}
