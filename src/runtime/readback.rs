//! Copying a texture back to the CPU as f32 RGBA, whatever its format, so the CLI can
//! write images and tests can inspect exact values (NaN checks, level counts).

use half::slice::HalfFloatSliceExt;

use crate::graph::SocketType;

use super::formats::format_of;
use super::RuntimeError;

/// A texture read back: `width × height` RGBA pixels, row-major, top row first.
#[derive(Clone, Debug)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// What the texture held (decides how it is shown).
    pub ty: SocketType,
    /// RGBA per pixel; single-channel formats repeat the value in rgb with a = 1.
    pub pixels: Vec<[f32; 4]>,
}

impl Image {
    /// The pixel at (x, y).
    pub fn at(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Display-ready 8-bit RGB: colours clamped to [0, 1]; normals mapped from [-1, 1];
    /// depth and positions scaled by their largest finite magnitude.
    pub fn to_rgb8(&self) -> image::RgbImage {
        let scale = match self.ty {
            SocketType::Depth | SocketType::Position => {
                let m = self
                    .pixels
                    .iter()
                    .flat_map(|p| p[..3].iter())
                    .filter(|v| v.is_finite())
                    .fold(0.0f32, |a, v| a.max(v.abs()));
                if m > 0.0 {
                    1.0 / m
                } else {
                    1.0
                }
            }
            _ => 1.0,
        };
        // Each channel is v·mul + add (of |v| for positions), clamped and rounded.
        let (mul, add, abs) = match self.ty {
            SocketType::Normal => (0.5, 0.5, false),
            SocketType::Position => (scale, 0.0, true),
            _ => (scale, 0.0, false),
        };
        let encode = |v: f32| -> u8 {
            let v = if abs { v.abs() } else { v };
            ((v * mul + add).clamp(0.0, 1.0) * 255.0 + 0.5) as u8
        };
        let mut bytes = vec![0; self.pixels.len() * 3];
        for (rgb, p) in bytes.chunks_exact_mut(3).zip(&self.pixels) {
            rgb.copy_from_slice(&[encode(p[0]), encode(p[1]), encode(p[2])]);
        }
        image::RgbImage::from_raw(self.width, self.height, bytes).expect("three bytes a pixel")
    }
}

/// Rows in a copy buffer are padded to 256 bytes.
pub fn padded_row_bytes(width: u32, ty: SocketType) -> u32 {
    let texel = format_of(ty)
        .block_copy_size(None)
        .expect("uncompressed format");
    (width * texel).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// Decodes a mapped copy buffer into an [`Image`]; `None` when the pixels do not fit in
/// memory (an allocation failure must not abort the process). The format is matched
/// once a row, not once a pixel: a 2048² frame has four million pixels.
pub fn decode(bytes: &[u8], width: u32, height: u32, ty: SocketType) -> Option<Image> {
    let row = padded_row_bytes(width, ty) as usize;
    let format = format_of(ty);
    let texel = format.block_copy_size(None).expect("uncompressed format") as usize;
    let mut pixels = Vec::new();
    pixels
        .try_reserve_exact(width as usize * height as usize)
        .ok()?;
    let mut halves = Vec::new();
    let f32_at = |t: &[u8], i: usize| f32::from_le_bytes([t[i], t[i + 1], t[i + 2], t[i + 3]]);
    for y in 0..height as usize {
        let line = bytes[y * row..].chunks_exact(texel).take(width as usize);
        match format {
            wgpu::TextureFormat::Rgba16Float => {
                // A row at a time through `half`'s slice conversion (F16C where the CPU
                // has it): a value at a time, this was most of a 2048² readback.
                halves.clear();
                halves.extend(
                    bytes[y * row..y * row + width as usize * texel]
                        .chunks_exact(2)
                        .map(|b| half::f16::from_le_bytes([b[0], b[1]])),
                );
                let start = pixels.len();
                pixels.resize(start + width as usize, [0.0; 4]);
                halves.convert_to_f32_slice(bytemuck::cast_slice_mut(&mut pixels[start..]));
            }
            wgpu::TextureFormat::Rgba32Float => pixels
                .extend(line.map(|t| [f32_at(t, 0), f32_at(t, 4), f32_at(t, 8), f32_at(t, 12)])),
            wgpu::TextureFormat::R32Float => pixels.extend(line.map(|t| {
                let v = f32_at(t, 0);
                [v, v, v, 1.0]
            })),
            wgpu::TextureFormat::R8Unorm => pixels.extend(line.map(|t| {
                let v = f32::from(t[0]) / 255.0;
                [v, v, v, 1.0]
            })),
            other => unreachable!("socket textures never use {other:?}"),
        }
    }
    Some(Image {
        width,
        height,
        ty,
        pixels,
    })
}
/// A texture-to-buffer copy recorded in the frame's encoder.
pub(super) struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    ty: SocketType,
}

impl Readback {
    pub(super) fn record(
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

    /// The image, and the buffer for the next frame to reuse; waits for `submitted`
    /// (the submission holding the copy), or for all submitted work.
    pub(super) fn finish(
        self,
        device: &wgpu::Device,
        submitted: Option<wgpu::SubmissionIndex>,
    ) -> Result<(Image, wgpu::Buffer), RuntimeError> {
        let (width, height, ty) = (self.width, self.height, self.ty);
        let image = map_then(device, &self.buffer, submitted, |bytes| {
            decode(bytes, width, height, ty)
        })?
        .ok_or_else(|| {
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
    map_then(device, buffer, None, |mapped| {
        let mut bytes = Vec::new();
        bytes.try_reserve_exact(mapped.len()).map_err(|_| {
            RuntimeError::Memory(format!("out of memory reading back {} bytes", mapped.len()))
        })?;
        bytes.extend_from_slice(mapped);
        Ok(bytes)
    })?
}

/// Maps a buffer, waits for the GPU (only up to `submitted`, the submission that wrote
/// the buffer, where given: work submitted after it runs on meanwhile), and hands the
/// mapped bytes to `read`, unmapping after: a frame's image is decoded straight from
/// the mapping, not from a copy of it.
fn map_then<T>(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    submitted: Option<wgpu::SubmissionIndex>,
    read: impl FnOnce(&[u8]) -> T,
) -> Result<T, RuntimeError> {
    let slice = buffer.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = sender.send(r);
    });
    device
        .poll(wgpu::PollType::Wait {
            submission_index: submitted,
            timeout: None,
        })
        .map_err(|e| RuntimeError::Gpu(e.to_string()))?;
    receiver
        .recv()
        .map_err(|e| RuntimeError::Gpu(e.to_string()))?
        .map_err(|e| RuntimeError::Gpu(format!("reading back a texture: {e}")))?;
    let mapped = slice
        .get_mapped_range()
        .map_err(|e| RuntimeError::Gpu(e.to_string()))?;
    let result = read(&mapped);
    drop(mapped);
    buffer.unmap();
    Ok(result)
}
