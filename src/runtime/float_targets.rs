//! 32-bit float targets where the adapter cannot render to them. wgpu's GL backend (and
//! WebGL2) cannot use `R32Float` / `Rgba32Float` as colour attachments, yet linear depth,
//! the raw depth buffer and positions need full floats (outline kernels subtract
//! neighbours). There a pass writes the value's four bytes into an `Rgba8Unorm` target
//! (`inkgraph::pack`, exact) and a compute pass of `shaders/runtime/float_targets.wgsl`
//! writes the socket's real texture as a storage texture, which GL allows. Socket
//! formats, and so every reader, stay the same on every backend.

/// The format packed float targets are rendered in.
pub const PACKED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The WGSL of the unpacking passes ([`PassContext::unpack`](super::PassContext::unpack)).
pub const UNPACK_WGSL: &str = include_str!("../../shaders/runtime/float_targets.wgsl");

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
    /// Three floats' bits from an `Rgba32Uint` target (the scene's `rest_position`, which
    /// nothing rebuilds), into an `Rgba32Float` texture: exact, and an integer target
    /// GL renders where it renders no 32-bit float.
    Bits,
}

impl Unpack {
    pub(super) fn entry(self) -> &'static str {
        match self {
            Unpack::R32 => "cs_r32",
            Unpack::PositionFromDepth => "cs_position",
            Unpack::Bits => "cs_bits",
        }
    }

    /// The binding and sample type of the packed texture the pass reads.
    pub(super) fn source(self) -> (u32, wgpu::TextureSampleType) {
        match self {
            Unpack::Bits => (3, wgpu::TextureSampleType::Uint),
            _ => (0, wgpu::TextureSampleType::Float { filterable: false }),
        }
    }

    pub(super) fn binding(self) -> (u32, wgpu::TextureFormat) {
        match self {
            Unpack::R32 => (1, wgpu::TextureFormat::R32Float),
            Unpack::PositionFromDepth | Unpack::Bits => (2, wgpu::TextureFormat::Rgba32Float),
        }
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
