//! Image files that nodes read by path (a paper texture): decoded once, turned into linear
//! luminance, uploaded as an `R16Float` texture and cached by path and modification time,
//! so a frame after the first reads no file and an edited image is picked up. A kind that
//! builds its own data from an image (`tam_hatch`'s stroke) gets the decoded pixels,
//! cached the same way.
//!
//! Paths are resolved against the graph file's directory (`Graph::base_dir`) and must
//! stay inside it, unless the cache's [`Confinement`] allows more (`--assets-root`,
//! `--allow-outside-assets`, the editor's file browser); only a regular file of at
//! most [`MAX_IMAGE_FILE_BYTES`] is read. Errors are plain strings naming the file; the
//! caller wraps them with the node's id.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use wgpu::util::DeviceExt;

use super::formats::texture_2d;
use super::gpu::Gpu;
use crate::graph::{Graph, ParamSet, ParamType};
use crate::scene::MAX_IMAGE_FILE_BYTES;
use crate::untrusted::{open_file, read_file, Confinement};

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
    /// Decoded images, for kinds that read the pixels on the CPU.
    decoded: HashMap<PathBuf, (Option<SystemTime>, std::sync::Arc<image::RgbaImage>)>,
    /// Textures a kind renders once from its own shader code (a procedural pattern),
    /// by name: they depend on nothing else, so they live as long as the renderer
    /// (until a shader reload).
    baked: HashMap<&'static str, ImageTexture>,
    /// Textures a node keeps across frames while what they depend on stays the same
    /// (the light's depth map: the model, the light and the map's size), by node id,
    /// with the key of what they were made from.
    kept: HashMap<String, (u64, wgpu::TextureView)>,
    /// Where image files may be.
    confinement: Confinement,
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

    /// Sets where image files may be (inside the graph's folder by default).
    pub fn set_confinement(&mut self, confinement: Confinement) {
        self.confinement = confinement;
    }

    /// The luminance texture of the image a graph names as `written` (relative to
    /// `base_dir`), loaded on first use (or when the file changed since).
    pub fn luminance(
        &mut self,
        gpu: &Gpu,
        base_dir: Option<&Path>,
        written: &str,
    ) -> Result<ImageTexture, String> {
        let (path, modified) = self.stamped(base_dir, written)?;
        if let Some((stamp, texture)) = self.entries.get(&path) {
            if *stamp == modified {
                return Ok(texture.clone());
            }
        }
        let decoded = decode(&path)?;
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
        self.entries.insert(path, (modified, entry.clone()));
        Ok(entry)
    }

    /// The pixels of the image a graph names as `written` (relative to `base_dir`),
    /// decoded on first use (or when the file changed since).
    pub fn decoded(
        &mut self,
        base_dir: Option<&Path>,
        written: &str,
    ) -> Result<std::sync::Arc<image::RgbaImage>, String> {
        let (path, modified) = self.stamped(base_dir, written)?;
        if let Some((stamp, image)) = self.decoded.get(&path) {
            if *stamp == modified {
                return Ok(image.clone());
            }
        }
        let image = std::sync::Arc::new(decode(&path)?);
        self.decoded.insert(path, (modified, image.clone()));
        Ok(image)
    }

    /// [`ImageCache::decoded`] of the image the `Path` parameter `param` of `params`
    /// names, `None` where it is empty (the kind's built-in); an error starts with
    /// `param`.
    pub fn decoded_param(
        &mut self,
        base_dir: Option<&Path>,
        params: &ParamSet,
        param: &str,
    ) -> Result<Option<std::sync::Arc<image::RgbaImage>>, String> {
        match params.path(param) {
            "" => Ok(None),
            written => self
                .decoded(base_dir, written)
                .map(Some)
                .map_err(|e| format!("{param}: {e}")),
        }
    }

    /// The file `written` names (resolved and confined), opened to check it may be
    /// read, and its modification time: what a cached image is kept by.
    fn stamped(
        &self,
        base_dir: Option<&Path>,
        written: &str,
    ) -> Result<(PathBuf, Option<SystemTime>), String> {
        let path = resolve(base_dir, written, &self.confinement)?;
        let (file, _) = open_file(&path, MAX_IMAGE_FILE_BYTES)
            .map_err(|e| format!("{} {e}", path.display()))?;
        let modified = file.metadata().and_then(|m| m.modified()).ok();
        Ok((path, modified))
    }
}

/// The image file at `path`, read and decoded to 8-bit RGBA.
fn decode(path: &Path) -> Result<image::RgbaImage, String> {
    let bytes =
        read_file(path, MAX_IMAGE_FILE_BYTES).map_err(|e| format!("{} {e}", path.display()))?;
    Ok(image::load_from_memory(&bytes)
        .map_err(|e| format!("cannot decode {} as an image: {e}", path.display()))?
        .to_rgba8())
}

/// `written` as a graph names it, resolved against the graph's directory (or the
/// working directory when the graph has none), refused when it leaves that folder and
/// `confinement` does not allow it (absolute paths included).
pub fn resolve(
    base_dir: Option<&Path>,
    written: &str,
    confinement: &Confinement,
) -> Result<PathBuf, String> {
    let folder = base_dir.unwrap_or(Path::new("."));
    confinement.resolve(folder, Path::new(written), "the graph's folder")
}

/// Problems with the image files `graph`'s `Path` parameters name, found without a
/// GPU (for `validate`): each non-empty path must resolve inside the graph's folder (as
/// `confinement` allows) to a regular file of at most [`MAX_IMAGE_FILE_BYTES`]. Each
/// problem names the node and the parameter.
pub fn check_paths(graph: &Graph, confinement: &Confinement) -> Vec<String> {
    let mut problems = Vec::new();
    for node in graph.nodes.values() {
        for param in node.spec.params {
            if !matches!(param.ty, ParamType::Path) {
                continue;
            }
            let written = node.params.path(param.name);
            if written.is_empty() {
                continue;
            }
            let checked =
                resolve(graph.base_dir.as_deref(), written, confinement).and_then(|path| {
                    open_file(&path, MAX_IMAGE_FILE_BYTES)
                        .map(drop)
                        .map_err(|e| format!("{} {e}", path.display()))
                });
            if let Err(e) = checked {
                problems.push(format!("node \"{}\", {}: {e}", node.id, param.name));
            }
        }
    }
    problems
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
        let anywhere = Confinement::anywhere();
        assert_eq!(
            resolve(Some(base), "paper.png", &anywhere),
            Ok(PathBuf::from("/graphs/paper.png"))
        );
        assert_eq!(
            resolve(Some(base), "/abs/p.png", &anywhere),
            Ok(PathBuf::from("/abs/p.png"))
        );
        assert_eq!(
            resolve(None, "p.png", &anywhere),
            Ok(PathBuf::from("./p.png"))
        );
        let refused = resolve(Some(base), "/abs/p.png", &Confinement::confined())
            .expect_err("an absolute path outside the graph's folder");
        assert!(refused.contains("outside the graph's folder"), "{refused}");
    }
}
