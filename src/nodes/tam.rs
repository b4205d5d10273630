//! `tam`: a tonal art map (Praun et al., *Real-Time Hatching*, 2001) as a source node:
//! the generator's parameters (`nodes::tonal_art_map`: tones, levels, the strokes and
//! their seed), offered on its `map` output to `tam_hatch`'s `map` input, which inks
//! with it. Material Maker's and Blender's texture nodes are so: the texture is a node of
//! its own, the shader that uses it another.
//!
//! `map` is a parameter socket ([`NodeSpec::param_outputs`], type
//! [`SocketType::TonalArtMap`]): a map is neither frame-sized nor one of the pool's
//! textures, and it depends on nothing of the frame, so it carries this node's
//! parameters rather than a texture. The runtime runs the `tam_hatch` it feeds with
//! them beside its own (`Graph::with_params_carried`), and `tam_hatch` generates (or
//! finds) the map and binds it as its own texture, as it did when the parameters were
//! its own: the planner allocates nothing for the link, fuses nothing differently, and
//! this node has no pass (its state is `folded` while a live node reads it, `culled`
//! otherwise: unread, it costs nothing). The editor shows its output as the map's layers
//! ([`NodeKind::picture`]).
//!
//! `stroke` names a user's stroke image to draw in place of the built-in tapered line.

use std::sync::{Arc, Mutex, PoisonError};

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{hash_of, ImageLoader, NodeKind, UniformBytes};

use super::tonal_art_map::{generate, StrokeImage, TamError, TamParams, TonalArtMap};

/// The `tam` kind.
pub struct Tam;

static SPEC: NodeSpec = NodeSpec {
    kind: "tam",
    doc: "A tonal art map (Praun et al. 2001) generated on the CPU from a seed: tone images from light to dark over mip levels, each stroke in every darker tone and finer level, and Webb's thresholds (2002); link its map to tam_hatch, which inks with it. The editor shows its layers.",
    inputs: &[],
    outputs: &[],
    params: &[
        ParamSpec { name: "tones", ty: ParamType::Int { default: 6, min: 1, max: 16 }, doc: "tone images; tone t has mean ink (t + 1) / (tones + 1)" },
        ParamSpec { name: "size", ty: ParamType::Int { default: 256, min: 64, max: 512 }, doc: "side of the finest level, texels (a power of two)" },
        ParamSpec { name: "levels", ty: ParamType::Int { default: 4, min: 1, max: 7 }, doc: "mip levels, each half the side of the next finer; the coarsest must be at least 8 texels and 4 stroke widths" },
        ParamSpec { name: "width", ty: ParamType::float(1.5, 0.5, 8.0), doc: "stroke width, texels, the same on every level" },
        ParamSpec { name: "length", ty: ParamType::float(0.3, 0.02, 0.5), doc: "stroke length, as a share of the map's side" },
        ParamSpec { name: "angle", ty: ParamType::float(45.0, -180.0, 180.0), doc: "stroke direction, degrees counter-clockwise from the map's x axis" },
        ParamSpec { name: "cross_angle", ty: ParamType::float(-45.0, -180.0, 180.0), doc: "direction of the cross-hatching strokes, degrees" },
        ParamSpec { name: "cross_tone", ty: ParamType::Int { default: 3, min: 0, max: 16 }, doc: "first tone whose strokes cross-hatch (every other stroke); tones or more: none" },
        ParamSpec { name: "candidates", ty: ParamType::Int { default: 12, min: 1, max: 64 }, doc: "random candidates per stroke, the best of which is drawn (tone gained less overlap)" },
        ParamSpec { name: "jitter", ty: ParamType::float(5.0, 0.0, 90.0), doc: "largest random turn of a stroke from its direction, degrees" },
        ParamSpec { name: "seed", ty: ParamType::Int { default: 1, min: 0, max: i32::MAX }, doc: "seed of the strokes: the same seed, the same map" },
        ParamSpec {
            name: "stroke",
            ty: ParamType::Path,
            doc: "stroke image (PNG/JPEG), relative to the graph file: its darkness (1 − linear luminance, × alpha) stretched along each stroke's length and across `width` texels, the stroke's start at the image's left; \"\" = the built-in tapered line",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[SocketSpec::required("map", SocketType::TonalArtMap, "the map's parameters, for tam_hatch's map input (no texture of the frame)")],
};

/// The generator's parameters of a node's (a `tam` node's, or a node that runs with
/// one's carried), with the built-in stroke: `generator_params` adds the image.
pub fn tam_params(p: &ParamSet) -> TamParams {
    TamParams {
        tones: p.i32("tones") as u32,
        size: p.i32("size") as u32,
        levels: p.i32("levels") as u32,
        width: p.f32("width"),
        length: p.f32("length"),
        angle: p.f32("angle"),
        cross_angle: p.f32("cross_angle"),
        cross_tone: p.i32("cross_tone") as u32,
        candidates: p.i32("candidates") as u32,
        jitter: p.f32("jitter"),
        seed: p.i32("seed") as u64,
        stroke: None,
    }
}

/// The generator's parameters with the stroke of `stroke`, the image `p`'s `stroke`
/// names (decoded by the caller, who has the files), and the key the map is kept by;
/// an error names `stroke` and its file.
pub fn generator_params(
    p: &ParamSet,
    stroke: Option<&Arc<image::RgbaImage>>,
) -> Result<(TamParams, u64), String> {
    let mut params = tam_params(p);
    if let Some(image) = stroke {
        let stroke = stroke_of(image)
            .map_err(|message| format!("stroke: {}: {message}", p.path("stroke")))?;
        params.stroke = Some(stroke);
    }
    let key = hash_of(&format!("{params:?}"));
    Ok((params, key))
}

/// The stroke last made from a decoded image, by that image: the image cache hands out
/// the same `Arc` until the file changes, so a frame finds its stroke here rather than
/// converting and hashing every pixel again (held, the `Arc` cannot be freed and its
/// address reused by another image).
static STROKE: Mutex<Option<(Arc<image::RgbaImage>, Arc<StrokeImage>)>> = Mutex::new(None);

/// The stroke of a user's image, from [`STROKE`] or made now: darkness 1 − linear
/// luminance, times alpha (a stroke drawn on transparency or on white paper alike).
fn stroke_of(image: &Arc<image::RgbaImage>) -> Result<Arc<StrokeImage>, String> {
    let lock = || STROKE.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((decoded, stroke)) = lock().as_ref() {
        if Arc::ptr_eq(decoded, image) {
            return Ok(stroke.clone());
        }
    }
    let darkness = crate::runtime::linear_luminance(image)
        .into_iter()
        .zip(image.pixels())
        .map(|(l, p)| (1.0 - l) * f32::from(p[3]) / 255.0)
        .collect();
    let stroke = Arc::new(StrokeImage::new(image.width(), image.height(), darkness)?);
    *lock() = Some((image.clone(), stroke.clone()));
    Ok(stroke)
}

/// The last few maps generated in this process, newest last, by their key: a renderer
/// keeps one texture a node, so going back to parameters seen a moment ago (an undo in
/// the editor, `bench --accuracy` alternating the map's size) uploads the map again
/// instead of generating it (a tenth of a second or more), and the editor's picture of
/// a `tam` node and the `tam_hatch` it feeds share one generation.
static GENERATED: Mutex<Vec<(u64, Arc<TonalArtMap>)>> = Mutex::new(Vec::new());

/// Maps [`GENERATED`] holds (a 512² map of 6 tones is about 3.5 MiB).
const GENERATED_KEPT: usize = 4;

/// The map of `params` (kept by `key`): from [`GENERATED`], or generated now.
pub(super) fn map_of(params: &TamParams, key: u64) -> Result<Arc<TonalArtMap>, TamError> {
    let lock = || GENERATED.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((_, map)) = lock().iter().find(|(k, _)| *k == key) {
        return Ok(map.clone());
    }
    let map = Arc::new(generate(params)?);
    let mut kept = lock();
    kept.push((key, map.clone()));
    let over = kept.len().saturating_sub(GENERATED_KEPT);
    kept.drain(..over);
    Ok(map)
}

impl NodeKind for Tam {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    /// No pass, so no uniform: the node that reads the map binds what it needs of it.
    fn uniform(&self, _params: &ParamSet) -> UniformBytes {
        UniformBytes::none()
    }

    fn passes(&self, _params: &ParamSet) -> u64 {
        0
    }

    /// The map's layers ([`TonalArtMap::layers_image`]): tones lightest to darkest
    /// from left to right, levels finest at the top.
    fn picture(
        &self,
        params: &ParamSet,
        images: &mut ImageLoader<'_>,
    ) -> Result<Option<image::GrayImage>, String> {
        let stroke = images("stroke")?;
        let (generator, key) = generator_params(params, stroke.as_ref())?;
        let map = map_of(&generator, key).map_err(|e| format!("tonal art map: {e}"))?;
        Ok(Some(map.layers_image()))
    }
}
