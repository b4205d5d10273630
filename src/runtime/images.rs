//! Image files that nodes read by path (a paper texture): decoded once, turned into linear
//! luminance, uploaded as an `R16Float` texture and cached by path and modification time,
//! so a frame after the first reads no file and an edited image is picked up.
//!
//! Paths are resolved against the graph file's directory (`Graph::base_dir`). Errors are
//! plain strings naming the file; the caller wraps them with the node's id.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use wgpu::util::DeviceExt;

use super::formats::texture_2d;
use super::gpu::Gpu;

/// A luminance texture on the GPU.
#[derive(Clone, Debug)]
pub struct ImageTexture {
    /// Its view (`R16Float`, linear luminance, read with `textureLoad`).
    pub view: wgpu::TextureView,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
}

/// Loaded images by resolved path, and the textures kinds bake once.
#[derive(Default)]
pub struct ImageCache {
    entries: HashMap<PathBuf, (Option<SystemTime>, ImageTexture)>,
    /// Textures a kind renders once from its own shader code (a procedural pattern),
    /// by name: they depend on nothing else, so they live as long as the renderer
    /// (until a shader reload).
    baked: HashMap<&'static str, ImageTexture>,
    /// Textures a node keeps across frames while what they depend on stays the same
    /// (the light's depth map: the model, the light and the map's size), by node id,
    /// with the key of what they were made from.
    kept: HashMap<String, (u64, wgpu::TextureView)>,
}

impl ImageCache {
    /// The baked texture `name`, if it was rendered.
    pub fn baked(&self, name: &str) -> Option<ImageTexture> {
        self.baked.get(name).cloned()
    }

    /// Keeps a baked texture.
    pub fn insert_baked(&mut self, name: &'static str, texture: ImageTexture) {
        self.baked.insert(name, texture);
    }

    /// The texture node `node` kept under `key`, if that is the key it was made from.
    pub fn kept(&self, node: &str, key: u64) -> Option<wgpu::TextureView> {
        self.kept
            .get(node)
            .filter(|(k, _)| *k == key)
            .map(|(_, view)| view.clone())
    }

    /// Keeps `view` for node `node` under `key`, in place of what it kept before.
    pub fn keep(&mut self, node: &str, key: u64, view: wgpu::TextureView) {
        self.kept.insert(node.to_string(), (key, view));
    }

    /// Drops the baked and kept textures (the shaders that made them changed).
    pub fn forget_baked(&mut self) {
        self.baked.clear();
        self.kept.clear();
    }

    /// The luminance texture of the image at `path`, loaded on first use (or when the file
    /// changed since).
    pub fn luminance(&mut self, gpu: &Gpu, path: &Path) -> Result<ImageTexture, String> {
        let modified = std::fs::metadata(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?
            .modified()
            .ok();
        if let Some((stamp, texture)) = self.entries.get(path) {
            if *stamp == modified {
                return Ok(texture.clone());
            }
        }
        let decoded = image::open(path)
            .map_err(|e| format!("cannot decode {} as an image: {e}", path.display()))?
            .to_rgba8();
        let (width, height) = decoded.dimensions();
        let texels: Vec<u8> = linear_luminance(&decoded)
            .into_iter()
            .flat_map(|l| half::f16::from_f32(l).to_le_bytes())
            .collect();
        let texture = gpu.device.create_texture_with_data(
            &gpu.queue,
            &texture_2d(
                "images.luminance",
                (width, height),
                wgpu::TextureFormat::R16Float,
                wgpu::TextureUsages::TEXTURE_BINDING,
            ),
            wgpu::util::TextureDataOrder::LayerMajor,
            &texels,
        );
        let entry = ImageTexture {
            view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            width,
            height,
        };
        self.entries
            .insert(path.to_path_buf(), (modified, entry.clone()));
        Ok(entry)
    }
}

/// `path` as written in a graph, resolved against the graph's directory (or the working
/// directory when the graph has none). Absolute paths stay as they are.
pub fn resolve(base_dir: Option<&Path>, path: &str) -> PathBuf {
    let path = Path::new(path);
    match base_dir {
        Some(base) if path.is_relative() => base.join(path),
        _ => path.to_path_buf(),
    }
}

/// Linear luminance of 8-bit sRGB pixels, row-major: each channel decoded with the exact
/// sRGB curve, then Rec. 709 weights (0.2126, 0.7152, 0.0722). Alpha is ignored (a paper
/// is opaque).
pub fn linear_luminance(rgba: &image::RgbaImage) -> Vec<f32> {
    let table: Vec<f32> = (0..=255u8).map(srgb_to_linear).collect();
    rgba.pixels()
        .map(|p| {
            0.2126 * table[usize::from(p[0])]
                + 0.7152 * table[usize::from(p[1])]
                + 0.0722 * table[usize::from(p[2])]
        })
        .collect()
}

/// The exact sRGB decoding of one 8-bit channel.
fn srgb_to_linear(v: u8) -> f32 {
    let c = f32::from(v) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn luminance_decodes_srgb_and_weights_channels() {
        let img = image::RgbaImage::from_fn(4, 1, |x, _| match x {
            0 => image::Rgba([0, 0, 0, 255]),
            1 => image::Rgba([255, 255, 255, 0]),
            2 => image::Rgba([188, 188, 188, 255]),
            _ => image::Rgba([0, 255, 0, 255]),
        });
        let l = linear_luminance(&img);
        assert_eq!(l[0], 0.0);
        assert!((l[1] - 1.0).abs() < 1e-6, "white: {}", l[1]);
        // sRGB 188 is linear 0.5029 (the usual "middle grey" code).
        assert!((l[2] - 0.5029).abs() < 1e-3, "grey: {}", l[2]);
        assert!((l[3] - 0.7152).abs() < 1e-6, "green: {}", l[3]);
    }

    #[test]
    fn relative_paths_resolve_against_the_graph_directory() {
        let base = Path::new("/graphs");
        assert_eq!(
            resolve(Some(base), "paper.png"),
            Path::new("/graphs/paper.png")
        );
        assert_eq!(resolve(Some(base), "/abs/p.png"), Path::new("/abs/p.png"));
        assert_eq!(resolve(None, "p.png"), Path::new("p.png"));
    }
}
