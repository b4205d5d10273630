//! `--check-finite`: after each pass, a compute pass counts the NaN/Inf texels of every
//! float output it wrote (`shaders/runtime/finite.wgsl`) into eight bytes per texture
//! (count, first bad pixel); only those bytes are read back, after the frame. A frame
//! with any is an error naming the node, the socket and the pixel.

use crate::graph::{Endpoint, SocketType};

use super::formats::format_of;
use super::pipelines::{texture_entry, PipelineCache};
use super::RuntimeError;

const WGSL: &str = include_str!("../../shaders/runtime/finite.wgsl");

/// Bytes between two checks' results: the storage-buffer offset alignment.
const STRIDE: u64 = 256;

/// The checks recorded in one frame.
#[derive(Default)]
pub struct FiniteChecks {
    checked: Vec<(Endpoint, u32)>,
    buffer: Option<wgpu::Buffer>,
}

/// Whether a socket's textures can hold a non-finite value (unorm ones cannot).
pub fn can_be_non_finite(ty: SocketType) -> bool {
    !matches!(
        format_of(ty),
        wgpu::TextureFormat::R8Unorm | wgpu::TextureFormat::Rgba8Unorm
    )
}

impl FiniteChecks {
    /// A frame checking at most `capacity` textures.
    pub fn new(device: &wgpu::Device, capacity: usize) -> Self {
        let size = STRIDE * capacity.max(1) as u64;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("finite.results"),
            size,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        FiniteChecks {
            checked: Vec::new(),
            buffer: Some(buffer),
        }
    }

    /// Records the check of `view` (the socket `socket`, `width` texels wide).
    pub fn record(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        pipelines: &mut PipelineCache,
        encoder: &mut wgpu::CommandEncoder,
        (socket, view, (width, height)): (Endpoint, &wgpu::TextureView, (u32, u32)),
    ) -> Result<(), RuntimeError> {
        let buffer = self.buffer.as_ref().expect("created with a buffer");
        let offset = STRIDE * self.checked.len() as u64;
        // Count 0, first index u32::MAX (atomicMin keeps the smallest).
        queue.write_buffer(buffer, offset, bytemuck::cast_slice(&[0u32, u32::MAX]));
        let layout = pipelines.extra_layout(
            device,
            "finite.layout",
            &[
                texture_entry(0, wgpu::ShaderStages::COMPUTE),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: false },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        );
        let pipeline = pipelines.compute_pipeline("finite", "cs_main", |cache| {
            let module = cache.module(device, "runtime/finite", WGSL)?;
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("finite.pipeline_layout"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            Ok(
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("finite.pipeline"),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some("cs_main"),
                    compilation_options: Default::default(),
                    cache: None,
                }),
            )
        })?;
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("finite.group"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer,
                        offset,
                        size: wgpu::BufferSize::new(8),
                    }),
                },
            ],
        });
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("finite.check"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(width.div_ceil(8), height.div_ceil(8), 1);
        drop(pass);
        self.checked.push((socket, width));
        Ok(())
    }

    /// Reads the results (after the frame's submission) and fails on the first socket,
    /// in execution order, that holds a non-finite value.
    pub fn verify(self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(), RuntimeError> {
        let (Some(buffer), false) = (self.buffer, self.checked.is_empty()) else {
            return Ok(());
        };
        let size = STRIDE * self.checked.len() as u64;
        let read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("finite.read"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("finite.copy"),
        });
        encoder.copy_buffer_to_buffer(&buffer, 0, &read, 0, size);
        queue.submit([encoder.finish()]);
        let bytes = super::readback::map_read(device, &read)?;
        for (i, (socket, width)) in self.checked.into_iter().enumerate() {
            let at = i * STRIDE as usize;
            let word = |k: usize| {
                u32::from_le_bytes(
                    bytes[at + 4 * k..at + 4 * k + 4]
                        .try_into()
                        .expect("4 bytes"),
                )
            };
            let (count, first) = (word(0), word(1));
            if count > 0 {
                return Err(RuntimeError::NonFinite {
                    node: socket.node,
                    socket: socket.socket,
                    x: first % width,
                    y: first / width,
                    count,
                });
            }
        }
        Ok(())
    }
}
