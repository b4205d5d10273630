//! Colour-space helpers and image decoding into [`Texture`] (sRGB RGBA8).
//!
//! Both loaders end here: glTF images arrive decoded (PNG, JPEG or WebP, by
//! `gltf_files` with the `image` crate) in one of the `gltf` crate's
//! [`gltf::image::Format`]s and are expanded to RGBA8; OBJ `map_Kd` files are decoded
//! with the `image` crate (PNG and JPEG). Colour images are treated as
//! sRGB-encoded (glTF requires it for base colour; it is the norm for OBJ), so
//! 8-bit values are kept as they are and the GPU linearizes them on sampling.

use std::path::Path;

use super::model::Texture;

/// The exact sRGB decoding curve (IEC 61966-2-1), sRGB-encoded value → linear.
///
/// Used for MTL `Kd` colours: the same curve the GPU applies to `Rgba8UnormSrgb`
/// texels, so a `Kd` colour and a texture of the same 8-bit value render alike.
/// (The paper's `pow(c, 2.2)` differs from it by under 0.01 on [0, 1].)
pub fn srgb_to_linear(c: f32) -> f32 {
    if !c.is_finite() {
        return 0.0;
    }
    let c = c.clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The exact sRGB encoding curve, linear → sRGB-encoded value, clamped to [0, 1].
pub fn linear_to_srgb(c: f32) -> f32 {
    if !c.is_finite() {
        return 0.0;
    }
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Expands a glTF image (any [`gltf::image::Format`]) to sRGB RGBA8.
///
/// Grey (R8, R16) becomes grey RGB; R8G8 / R16G16 are read as grey + alpha (that
/// is what the decoder produces them from: luma-alpha PNGs); 16-bit channels are
/// rounded to 8 bits; 32-bit float images are linear data and are sRGB-encoded.
/// Errors when the pixel buffer is shorter than the size says.
pub(crate) fn from_gltf_image(data: &gltf::image::Data, name: String) -> Result<Texture, String> {
    use gltf::image::Format;
    let (w, h) = (data.width, data.height);
    let texels = (w as usize).saturating_mul(h as usize);
    if w == 0 || h == 0 || texels == usize::MAX {
        return Err(format!("image '{name}' has an invalid size {w}x{h}"));
    }
    let (channels, bytes_per_channel) = match data.format {
        Format::R8 => (1, 1),
        Format::R8G8 => (2, 1),
        Format::R8G8B8 => (3, 1),
        Format::R8G8B8A8 => (4, 1),
        Format::R16 => (1, 2),
        Format::R16G16 => (2, 2),
        Format::R16G16B16 => (3, 2),
        Format::R16G16B16A16 => (4, 2),
        Format::R32G32B32FLOAT => (3, 4),
        Format::R32G32B32A32FLOAT => (4, 4),
    };
    let texel_bytes = channels * bytes_per_channel;
    let needed = texels.saturating_mul(texel_bytes);
    if data.pixels.len() < needed {
        return Err(format!(
            "image '{name}' has {} bytes of pixels, {needed} expected for {w}x{h} {:?}",
            data.pixels.len(),
            data.format
        ));
    }
    // Read channel `i` of a texel as a value in [0, 255] (sRGB-encoded).
    let read = |texel: &[u8], i: usize| -> u8 {
        let o = i * bytes_per_channel;
        match bytes_per_channel {
            1 => texel[o],
            2 => {
                // The decoder stores 16-bit samples in native byte order.
                let v = u16::from_ne_bytes([texel[o], texel[o + 1]]);
                ((v as u32 * 255 + 32767) / 65535) as u8
            }
            _ => {
                let v = f32::from_ne_bytes([texel[o], texel[o + 1], texel[o + 2], texel[o + 3]]);
                let encoded = if i == 3 {
                    if v.is_finite() {
                        v.clamp(0.0, 1.0)
                    } else {
                        1.0
                    }
                } else {
                    linear_to_srgb(v)
                };
                (encoded * 255.0 + 0.5) as u8
            }
        }
    };
    let mut out = Vec::with_capacity(texels * 4);
    for texel in data.pixels[..needed].chunks_exact(texel_bytes) {
        let rgba = match channels {
            1 => {
                let g = read(texel, 0);
                [g, g, g, 255]
            }
            2 => {
                let g = read(texel, 0);
                [g, g, g, read(texel, 1)]
            }
            3 => [read(texel, 0), read(texel, 1), read(texel, 2), 255],
            _ => [
                read(texel, 0),
                read(texel, 1),
                read(texel, 2),
                read(texel, 3),
            ],
        };
        out.extend_from_slice(&rgba);
    }
    Ok(Texture {
        name,
        width: w,
        height: h,
        rgba8_srgb: out,
    })
}

/// Decodes an image file (PNG or JPEG, recognized by content; a regular file of at
/// most [`MAX_IMAGE_FILE_BYTES`](super::load::MAX_IMAGE_FILE_BYTES)) into sRGB RGBA8.
/// The error says why (missing file, not a file, too large, unknown format, corrupt
/// data).
pub(crate) fn load_image_file(path: &Path) -> Result<Texture, String> {
    let bytes = crate::untrusted::read_file(path, super::load::MAX_IMAGE_FILE_BYTES)
        .map_err(|e| format!("texture {} {e}", path.display()))?;
    let img = image::load_from_memory(&bytes)
        .map_err(|e| format!("cannot decode texture {}: {e}", path.display()))?;
    let rgba = img.to_rgba8();
    let (width, height) = rgba.dimensions();
    if width == 0 || height == 0 {
        return Err(format!(
            "texture {} is empty ({width}x{height})",
            path.display()
        ));
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    Ok(Texture {
        name,
        width,
        height,
        rgba8_srgb: rgba.into_raw(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_curves_are_inverse_and_hit_known_values() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(0.5) - 0.214_041).abs() < 1e-5);
        for i in 0..=255 {
            let c = i as f32 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5);
        }
        assert_eq!(srgb_to_linear(f32::NAN), 0.0);
    }

    #[test]
    fn every_gltf_format_expands_to_rgba8() {
        use gltf::image::{Data, Format};
        let cases: Vec<(Format, Vec<u8>, [u8; 4])> = vec![
            (Format::R8, vec![10], [10, 10, 10, 255]),
            (Format::R8G8, vec![10, 20], [10, 10, 10, 20]),
            (Format::R8G8B8, vec![1, 2, 3], [1, 2, 3, 255]),
            (Format::R8G8B8A8, vec![1, 2, 3, 4], [1, 2, 3, 4]),
            (
                Format::R16,
                65535u16.to_ne_bytes().to_vec(),
                [255, 255, 255, 255],
            ),
            (
                Format::R16G16B16A16,
                [0u16, 257, 65535, 32896]
                    .iter()
                    .flat_map(|v| v.to_ne_bytes())
                    .collect(),
                [0, 1, 255, 128],
            ),
            (
                Format::R32G32B32FLOAT,
                [0.0f32, 1.0, srgb_to_linear(128.0 / 255.0)]
                    .iter()
                    .flat_map(|v| v.to_ne_bytes())
                    .collect(),
                [0, 255, 128, 255],
            ),
        ];
        for (format, pixels, want) in cases {
            let d = Data {
                pixels,
                format,
                width: 1,
                height: 1,
            };
            let t = from_gltf_image(&d, "x".into()).unwrap();
            assert_eq!(t.rgba8_srgb, want.to_vec(), "{format:?}");
        }
        let short = Data {
            pixels: vec![0; 3],
            format: Format::R8G8B8A8,
            width: 1,
            height: 1,
        };
        assert!(from_gltf_image(&short, "x".into()).is_err());
    }
}
