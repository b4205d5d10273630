//! One texture format per socket type, chosen for what the socket must hold.

use crate::graph::SocketType;

/// The format a socket type's textures use.
pub fn format_of(ty: SocketType) -> wgpu::TextureFormat {
    match ty {
        // HDR colour and unit vectors: half floats are enough (10-bit mantissa).
        SocketType::Color | SocketType::Normal | SocketType::LightTerms => {
            wgpu::TextureFormat::Rgba16Float
        }
        // Depth and positions feed outline kernels that subtract neighbours: full floats,
        // or the differences drown in rounding (the paper's precision concern).
        SocketType::Depth | SocketType::RawDepth => wgpu::TextureFormat::R32Float,
        SocketType::Position => wgpu::TextureFormat::Rgba32Float,
        // Coverage, ink and visibility are fractions in [0, 1]; material ids 255 steps.
        SocketType::Mask | SocketType::ShadowMap | SocketType::Material => {
            wgpu::TextureFormat::R8Unorm
        }
        // A parameter socket's type: the planner gives it no texture (it carries its
        // node's parameters). The map's atlas, which its reader keeps, is 8-bit.
        SocketType::TonalArtMap => wgpu::TextureFormat::R8Unorm,
    }
}

/// Bytes per texel of a socket type's format (for memory statistics).
pub fn texel_bytes(ty: SocketType) -> u64 {
    u64::from(
        format_of(ty)
            .block_copy_size(None)
            .expect("uncompressed colour format"),
    )
}

/// How a pass binds a texture of this format: every socket texture is read with
/// `textureLoad`, so none needs to be filterable.
pub fn sample_type(_ty: SocketType) -> wgpu::TextureSampleType {
    wgpu::TextureSampleType::Float { filterable: false }
}

/// Socket types with equal formats can share a pooled texture: the class of a type is the
/// index of the first type in [`SocketType::ALL`] with the same format.
pub fn storage_class(ty: SocketType) -> u32 {
    let format = format_of(ty);
    SocketType::ALL
        .iter()
        .position(|t| format_of(*t) == format)
        .expect("ty is in SocketType::ALL") as u32
}

/// The descriptor of a plain 2D texture (one mip, one sample, no view formats): every
/// texture the runtime creates is one.
pub fn texture_2d(
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::TextureDescriptor<'_> {
    wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    }
}

/// The format of [`PassContext::model_depth`](super::PassContext::model_depth).
pub const MODEL_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
