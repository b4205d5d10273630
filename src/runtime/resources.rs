//! The renderer's small GPU resources: uniform buffers that write only what changed, and
//! the neutral 1×1 textures bound where an optional input is open.

use std::collections::HashMap;

use wgpu::util::DeviceExt;

use crate::graph::SocketType;

use super::formats::format_of;
use super::gpu::Gpu;

/// The node's uniform buffer, (re)created when its size changes, with `bytes` written.
pub(super) fn params_buffer(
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
pub(super) struct UniformBuffer {
    pub(super) buffer: wgpu::Buffer,
    bytes: Vec<u8>,
}

impl UniformBuffer {
    pub(super) fn new(device: &wgpu::Device, label: &str, size: u64) -> Self {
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

    pub(super) fn write(&mut self, queue: &wgpu::Queue, bytes: &[u8]) {
        if !bytes.is_empty() && bytes != self.bytes.as_slice() {
            queue.write_buffer(&self.buffer, 0, bytes);
            self.bytes = bytes.to_vec();
        }
    }
}

/// 1×1 textures bound where an optional input is left open: "lit" for a shadow input,
/// zero for everything else.
pub(super) fn neutral_textures(gpu: &Gpu) -> HashMap<SocketType, wgpu::TextureView> {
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
