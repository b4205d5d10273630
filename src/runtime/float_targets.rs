//! 32-bit float targets where the adapter cannot render to them. wgpu's GL backend (and
//! WebGL2) cannot use `R32Float` / `Rgba32Float` as colour attachments, yet linear depth,
//! the raw depth buffer and positions need full floats (outline kernels subtract
//! neighbours). There a pass writes the value's four bytes into an `Rgba8Unorm` target
//! (`inkgraph::pack`, exact) and a compute pass of `shaders/runtime/float_targets.wgsl`
//! writes the socket's real texture as a storage texture, which GL allows. Socket
//! formats, and so every reader, stay the same on every backend.

use super::node::PassContext;
use super::pipelines::texture_entry;
use super::RuntimeError;

/// The format packed float targets are rendered in.
pub const PACKED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The WGSL of the unpacking passes.
const WGSL: &str = include_str!("../../shaders/runtime/float_targets.wgsl");

/// Whether a target of `format` must be packed on this adapter.
pub fn needs_packing(float32_renderable: bool, format: wgpu::TextureFormat) -> bool {
    !float32_renderable
        && matches!(
            format,
            wgpu::TextureFormat::R32Float | wgpu::TextureFormat::Rgba32Float
        )
}

/// The clear colour whose packed bytes are the float `value` (k/255 per channel, which
/// the unorm conversion turns back into byte k exactly).
pub fn packed_clear(value: f32) -> wgpu::Color {
    let b = value.to_bits().to_le_bytes();
    let channel = |i: usize| f64::from(b[i]) / 255.0;
    wgpu::Color {
        r: channel(0),
        g: channel(1),
        b: channel(2),
        a: channel(3),
    }
}

/// What an unpacking pass writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unpack {
    /// The packed value itself, into an `R32Float` texture.
    R32,
    /// The view-space position at the packed linear depth, into an `Rgba32Float` texture.
    PositionFromDepth,
}

impl Unpack {
    fn entry(self) -> &'static str {
        match self {
            Unpack::R32 => "cs_r32",
            Unpack::PositionFromDepth => "cs_position",
        }
    }

    fn binding(self) -> (u32, wgpu::TextureFormat) {
        match self {
            Unpack::R32 => (1, wgpu::TextureFormat::R32Float),
            Unpack::PositionFromDepth => (2, wgpu::TextureFormat::Rgba32Float),
        }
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
                let module = cache.module(device, "runtime/float_targets", WGSL)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_clear_bytes_round_trip_through_unorm8() {
        for v in [0.0f32, 1.0, -1.0, 1e-30, 3.5e5, f32::MAX, 0.123_456_79] {
            let c = packed_clear(v);
            let byte = |x: f64| (x * 255.0).round() as u8;
            let bytes = [byte(c.r), byte(c.g), byte(c.b), byte(c.a)];
            assert_eq!(f32::from_le_bytes(bytes).to_bits(), v.to_bits(), "{v}");
        }
    }
}
