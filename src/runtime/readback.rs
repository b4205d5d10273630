//! Copying a texture back to the CPU as f32 RGBA, whatever its format, so tests can
//! inspect exact values (NaN checks, level counts), or straight to the display bytes
//! the CLI writes.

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
        let scale = match needs_whole_image(self.ty) {
            true => {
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
            false => 1.0,
        };
        let mut bytes = vec![0; self.pixels.len() * 3];
        ToByte::new(self.ty, scale).row(&self.pixels, &mut bytes);
        image::RgbImage::from_raw(self.width, self.height, bytes).expect("three bytes a pixel")
    }
}

/// Whether a type's display bytes need the whole image first: depth and positions are
/// scaled by their largest magnitude.
fn needs_whole_image(ty: SocketType) -> bool {
    matches!(ty, SocketType::Depth | SocketType::Position)
}

/// How a socket type's values become display bytes: each channel is v·mul + add (of
/// |v| for positions), clamped to [0, 1] and rounded.
struct ToByte {
    mul: f32,
    add: f32,
    abs: bool,
}

impl ToByte {
    fn new(ty: SocketType, scale: f32) -> Self {
        let (mul, add, abs) = match ty {
            SocketType::Normal => (0.5, 0.5, false),
            SocketType::Position => (scale, 0.0, true),
            _ => (scale, 0.0, false),
        };
        ToByte { mul, add, abs }
    }

    /// `pixels` as RGB bytes into `out`, three a pixel.
    fn row(&self, pixels: &[[f32; 4]], out: &mut [u8]) {
        let byte = |v: f32| -> u8 {
            let v = if self.abs { v.abs() } else { v };
            ((v * self.mul + self.add).clamp(0.0, 1.0) * 255.0 + 0.5) as u8
        };
        for (rgb, p) in out.chunks_exact_mut(3).zip(pixels) {
            rgb.copy_from_slice(&[byte(p[0]), byte(p[1]), byte(p[2])]);
        }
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
/// memory (an allocation failure must not abort the process).
pub fn decode(bytes: &[u8], width: u32, height: u32, ty: SocketType) -> Option<Image> {
    let mut rows = RowDecoder::new(width, ty);
    let mut pixels = Vec::new();
    pixels
        .try_reserve_exact(width as usize * height as usize)
        .ok()?;
    pixels.resize(width as usize * height as usize, [0.0; 4]);
    for (y, row) in pixels.chunks_exact_mut(width as usize).enumerate() {
        rows.decode(bytes, y, row);
    }
    Some(Image {
        width,
        height,
        ty,
        pixels,
    })
}

/// Decodes a mapped copy buffer straight to display bytes ([`Image::to_rgb8`]'s, the
/// same bytes), a row at a time, without the f32 image (16 bytes a pixel: 64 MiB
/// written and read again at 2048²) where the type allows; `None` when it does not fit
/// in memory.
pub fn decode_rgb8(
    bytes: &[u8],
    width: u32,
    height: u32,
    ty: SocketType,
) -> Option<image::RgbImage> {
    if needs_whole_image(ty) {
        return decode(bytes, width, height, ty).map(|image| image.to_rgb8());
    }
    let mut rows = RowDecoder::new(width, ty);
    let to_byte = ToByte::new(ty, 1.0);
    let mut out = Vec::new();
    out.try_reserve_exact(width as usize * height as usize * 3)
        .ok()?;
    out.resize(width as usize * height as usize * 3, 0);
    let mut row = vec![[0.0; 4]; width as usize];
    for (y, out_row) in out.chunks_exact_mut(width as usize * 3).enumerate() {
        rows.decode(bytes, y, &mut row);
        to_byte.row(&row, out_row);
    }
    image::RgbImage::from_raw(width, height, out)
}

/// Decodes the rows of a mapped copy buffer (rows padded to 256 bytes) into f32 RGBA,
/// matching the format once a row, not once a pixel.
struct RowDecoder {
    format: wgpu::TextureFormat,
    texel: usize,
    row_bytes: usize,
    /// One row's half floats, for `half`'s slice conversion.
    halves: Vec<half::f16>,
}

impl RowDecoder {
    fn new(width: u32, ty: SocketType) -> Self {
        let format = format_of(ty);
        RowDecoder {
            format,
            texel: format.block_copy_size(None).expect("uncompressed format") as usize,
            row_bytes: padded_row_bytes(width, ty) as usize,
            halves: Vec::new(),
        }
    }

    /// Row `y` of `bytes` into `out`, a pixel each.
    fn decode(&mut self, bytes: &[u8], y: usize, out: &mut [[f32; 4]]) {
        let start = y * self.row_bytes;
        let line = &bytes[start..start + out.len() * self.texel];
        let f32_at = |t: &[u8], i: usize| f32::from_le_bytes([t[i], t[i + 1], t[i + 2], t[i + 3]]);
        let texels = line.chunks_exact(self.texel);
        match self.format {
            wgpu::TextureFormat::Rgba16Float => {
                // Through `half`'s slice conversion (F16C where the CPU has it): a value
                // at a time, this was most of a 2048² readback.
                self.halves.clear();
                self.halves.extend(
                    line.chunks_exact(2)
                        .map(|b| half::f16::from_le_bytes([b[0], b[1]])),
                );
                self.halves
                    .convert_to_f32_slice(bytemuck::cast_slice_mut(out));
            }
            wgpu::TextureFormat::Rgba32Float => {
                for (o, t) in out.iter_mut().zip(texels) {
                    *o = [f32_at(t, 0), f32_at(t, 4), f32_at(t, 8), f32_at(t, 12)];
                }
            }
            wgpu::TextureFormat::R32Float => {
                for (o, t) in out.iter_mut().zip(texels) {
                    let v = f32_at(t, 0);
                    *o = [v, v, v, 1.0];
                }
            }
            wgpu::TextureFormat::R8Unorm => {
                for (o, t) in out.iter_mut().zip(texels) {
                    let v = f32::from(t[0]) / 255.0;
                    *o = [v, v, v, 1.0];
                }
            }
            other => unreachable!("socket textures never use {other:?}"),
        }
    }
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

    /// The image as display bytes ([`decode_rgb8`]), and the buffer; waits as
    /// [`Readback::finish`] does.
    pub(super) fn finish_rgb8(
        self,
        device: &wgpu::Device,
        submitted: Option<wgpu::SubmissionIndex>,
    ) -> Result<(image::RgbImage, wgpu::Buffer), RuntimeError> {
        self.finish_with(device, submitted, decode_rgb8)
    }

    /// The image, and the buffer for the next frame to reuse; waits for `submitted`
    /// (the submission holding the copy), or for all submitted work.
    pub(super) fn finish(
        self,
        device: &wgpu::Device,
        submitted: Option<wgpu::SubmissionIndex>,
    ) -> Result<(Image, wgpu::Buffer), RuntimeError> {
        self.finish_with(device, submitted, decode)
    }

    /// The mapped copy made into a `T` by `decode` (`None`: out of memory), and the
    /// buffer.
    fn finish_with<T>(
        self,
        device: &wgpu::Device,
        submitted: Option<wgpu::SubmissionIndex>,
        decode: fn(&[u8], u32, u32, SocketType) -> Option<T>,
    ) -> Result<(T, wgpu::Buffer), RuntimeError> {
        let (width, height, ty) = (self.width, self.height, self.ty);
        let image = map_then(device, &self.buffer, submitted, |bytes| {
            decode(bytes, width, height, ty)
        })?
        .ok_or_else(|| out_of_memory(width, height))?;
        Ok((image, self.buffer))
    }
}

fn out_of_memory(width: u32, height: u32) -> RuntimeError {
    RuntimeError::Memory(format!("out of memory decoding the {width}x{height} image"))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A copy buffer of `width × height` texels of `ty`'s format, rows padded with
    /// garbage as a GPU copy may leave them, values spread over [-2, 3] with NaN and
    /// infinities among them.
    fn copy_buffer(width: u32, height: u32, ty: SocketType) -> Vec<u8> {
        let row = padded_row_bytes(width, ty) as usize;
        let texel = format_of(ty).block_copy_size(None).expect("texel") as usize;
        let mut state = 0x2545_f491_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        let mut bytes = vec![0u8; row * height as usize];
        for (i, byte) in bytes.iter_mut().enumerate() {
            if i % row >= width as usize * texel {
                *byte = next() as u8;
            }
        }
        let value = |n: u32| match n % 50 {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => f32::NEG_INFINITY,
            k => -2.0 + 5.0 * (k as f32 / 50.0) + (n >> 8) as f32 * 1e-7,
        };
        for y in 0..height as usize {
            for x in 0..width as usize * texel {
                let at = y * row + x;
                match format_of(ty) {
                    wgpu::TextureFormat::Rgba16Float if x % 2 == 0 => bytes[at..at + 2]
                        .copy_from_slice(&half::f16::from_f32(value(next())).to_le_bytes()),
                    wgpu::TextureFormat::Rgba32Float | wgpu::TextureFormat::R32Float
                        if x % 4 == 0 =>
                    {
                        bytes[at..at + 4].copy_from_slice(&value(next()).to_le_bytes())
                    }
                    wgpu::TextureFormat::R8Unorm => bytes[at] = next() as u8,
                    _ => {}
                }
            }
        }
        bytes
    }

    /// The CLI writes frames through `decode_rgb8`, the tests and the editor's export
    /// through `decode` and `to_rgb8`: the same bytes for every socket type.
    #[test]
    fn display_bytes_decoded_straight_equal_those_of_the_f32_image() {
        for ty in [
            SocketType::Color,
            SocketType::Normal,
            SocketType::LightTerms,
            SocketType::Depth,
            SocketType::RawDepth,
            SocketType::Position,
            SocketType::Mask,
            SocketType::ShadowMap,
            SocketType::Material,
        ] {
            let (width, height) = (70, 3);
            let bytes = copy_buffer(width, height, ty);
            let image = decode(&bytes, width, height, ty).expect("decode");
            let straight = decode_rgb8(&bytes, width, height, ty).expect("decode_rgb8");
            assert!(straight == image.to_rgb8(), "{ty:?}: the bytes differ");
            let distinct: std::collections::HashSet<u8> =
                straight.as_raw().iter().copied().collect();
            assert!(
                distinct.len() > 20,
                "{ty:?}: {} distinct bytes",
                distinct.len()
            );
        }
        // Known values: a colour of 0.5 is byte 128, a normal of 0 is 128, -1 is 0.
        let mut bytes = vec![0u8; padded_row_bytes(1, SocketType::Color) as usize];
        for (i, v) in [0.5f32, 0.0, -1.0, 1.0].iter().enumerate() {
            bytes[i * 2..i * 2 + 2].copy_from_slice(&half::f16::from_f32(*v).to_le_bytes());
        }
        let colour = decode_rgb8(&bytes, 1, 1, SocketType::Color).expect("colour");
        assert_eq!(colour.as_raw(), &[128, 0, 0]);
        let normal = decode_rgb8(&bytes, 1, 1, SocketType::Normal).expect("normal");
        assert_eq!(normal.as_raw(), &[191, 128, 0]);
    }
}
