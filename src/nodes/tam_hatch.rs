//! `tam_hatch`: hatching from a tonal art map (Praun et al., *Real-Time Hatching*, 2001),
//! the paper's future work (§5). The map is generated on the CPU from the node's
//! parameters (`nodes::tonal_art_map`), uploaded once as an atlas and kept while they
//! stay the same. The ink at a pixel comes from its darkness, `darkest` × (1 − the
//! diffuse term): the default 0.6 stops a side turned from the light at a cross-hatched
//! mid tone (with 1, the map's whole range, `tam.ron` inked the Fox's shaded side
//! nearly solid, a black blob beside `hatch`'s strokes):
//! - `blend`: Praun's blend of the two tone images whose tones bracket the darkness
//!   (paper below the lightest, full ink above the darkest), so strokes are only added
//!   as it darkens;
//! - `threshold`: Webb et al. 2002: a smoothstep of `softness` around each texel's
//!   threshold, continuous tone with full-contrast strokes.
//!
//! `projection` places the map: `screen_shift`, in screen pixels shifted by the model's
//! translation over depth like `hatch`; `triplanar`, on the model's own surface (its
//! model-space position, three planar projections weighed by the normal), so strokes
//! stay on the model as it turns; `object`, the same planes over the rest pose's
//! position (the scene's `rest_position`, linked to `rest`), at a constant screen scale
//! (two power-of-two tile sizes cross-faded), so strokes stay on a deforming surface
//! too. The mip level follows the texels a pixel covers, so strokes keep their width in
//! pixels (the map's width is constant in texels).
//!
//! `stroke` names a user's stroke image to draw in place of the built-in tapered line.
//!
//! It writes the channel `hatch` writes, an ink mask, so a preset swaps one node.
//!
//! The map's parameters are this node's rather than a separate `tam` source node's: a
//! socket carries a frame-sized image through the planner and the pool, and a map is
//! neither; a kind's own texture (`OwnResource`) is how the runtime lets a kind keep one.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{
    hash_of, KindHints, NodeKind, OwnResource, PassContext, PointwiseEntry, Prepared, RuntimeError,
    UniformBytes,
};

use super::tonal_art_map::{atlas_columns, generate, Atlas, StrokeImage, TamError, TamParams};

/// The `tam_hatch` kind.
pub struct TamHatch;

static SPEC: NodeSpec = NodeSpec {
    kind: "tam_hatch",
    doc: "Hatching from a tonal art map (Praun et al. 2001), generated from a seed: Praun's blend of two tones or Webb's thresholds (2002); in screen space shifted with the model, triplanar on the model's surface, or on the rest pose's surface at a constant screen scale (object).",
    inputs: &[
        SocketSpec::required("terms", SocketType::LightTerms, "light intensities: x = diffuse n·l × shadow; darkness = darkest × (1 − x)"),
        SocketSpec::required("depth", SocketType::Depth, "linear view depth: the shift, the rebuilt position and the mip level"),
        SocketSpec::required("normal", SocketType::Normal, "view-space normal, for the triplanar weights"),
        SocketSpec::required("mask", SocketType::Mask, "model coverage: strokes only on the model"),
        SocketSpec::optional("rest", SocketType::Position, "object projection: the rest pose's model-space position (scene.rest_position); unconnected = the point rebuilt from depth (right for a model that does not deform)"),
    ],
    outputs: &[SocketSpec::required("ink", SocketType::Mask, "stroke ink (1 = full pencil)")],
    params: &[
        ParamSpec {
            name: "mode",
            ty: ParamType::Choice { default: "threshold", options: &["blend", "threshold"] },
            doc: "blend: Praun's mix of the two neighbouring tone images; threshold: Webb's smoothstep around each texel's threshold (full-contrast strokes)",
        },
        ParamSpec {
            name: "projection",
            ty: ParamType::Choice { default: "screen_shift", options: &["screen_shift", "triplanar", "object"] },
            doc: "screen_shift: screen pixels, shifted with the model's translation (like hatch); triplanar: on the model's surface, in model space; object: on the rest pose's surface (link scene.rest_position to rest), at a constant screen scale",
        },
        ParamSpec { name: "scale", ty: ParamType::float(1.0, 0.25, 16.0), doc: "screen pixels per texel of the finest level (triplanar: at the depth of the model's origin; object: at every depth, two power-of-two tile sizes mixed)" },
        ParamSpec { name: "darkest", ty: ParamType::float(0.6, 0.05, 1.0), doc: "the tone curve: darkness (the mean ink) where the diffuse term is 0; darkness = darkest × (1 − n·l), 1 = the map's whole range (solid ink in shadow)" },
        ParamSpec { name: "softness", ty: ParamType::float(0.04, 0.001, 0.5), doc: "threshold mode: half-width of the smoothstep around a texel's threshold, in darkness" },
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
};

static HINTS: KindHints = KindHints {
    // The map is placed by the pixel's position (screen_shift) or the rebuilt surface
    // point (triplanar, object without a rest position).
    uses_pixel: true,
    ..KindHints::NONE
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/tam_hatch.wgsl`: what the shader needs of
    /// the map's layout ([`Atlas`]) and the look.
    struct Params {
        tones: f32,
        size: f32,
        levels: f32,
        columns: f32,
        scale: f32,
        softness: f32,
        /// 1 in threshold mode, 0 in blend mode.
        threshold: f32,
        darkest: f32,
    }
}

/// The generator's parameters of a node's, with the built-in stroke (the `stroke` image
/// is read by [`TamHatch::prepare`], which has the files).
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

/// The stroke of a user's image: darkness 1 − linear luminance, times alpha (a stroke
/// drawn on transparency or on white paper alike).
fn stroke_image(image: &image::RgbaImage) -> Result<StrokeImage, String> {
    let darkness = crate::runtime::linear_luminance(image)
        .into_iter()
        .zip(image.pixels())
        .map(|(l, p)| (1.0 - l) * f32::from(p[3]) / 255.0)
        .collect();
    StrokeImage::new(image.width(), image.height(), darkness)
}

impl NodeKind for TamHatch {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/tam_hatch.wgsl"))
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/tam_hatch.wgsl"))
    }

    fn pointwise_entry(&self, p: &ParamSet) -> PointwiseEntry {
        match p.choice("projection") {
            "triplanar" => crate::pointwise_entry!("triplanar"),
            "object" => crate::pointwise_entry!("object"),
            _ => PointwiseEntry::default(),
        }
    }

    /// `scale` is screen pixels per texel: ×k at k× the size.
    fn supersampled(&self, p: &ParamSet, factor: u32) -> Option<ParamSet> {
        Some(p.with_floats_scaled(&["scale"], factor))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            tones: p.i32("tones") as f32,
            size: p.i32("size") as f32,
            levels: p.i32("levels") as f32,
            columns: atlas_columns(p.i32("tones") as u32) as f32,
            scale: p.f32("scale"),
            softness: p.f32("softness"),
            threshold: if p.choice("mode") == "threshold" {
                1.0
            } else {
                0.0
            },
            darkest: p.f32("darkest"),
        })
    }

    fn own_resources(&self) -> &'static [OwnResource] {
        &[OwnResource::Texture]
    }

    /// The map's atlas, generated (or taken from the last few generated, [`GENERATED`])
    /// and uploaded the first frame, and kept while the generator's parameters stay the
    /// same.
    fn prepare(&self, ctx: &mut PassContext<'_>) -> Result<Prepared, RuntimeError> {
        let mut params = tam_params(&ctx.node().params);
        if let Some(image) = ctx.decoded_image("stroke")? {
            let stroke = stroke_image(&image).map_err(|message| RuntimeError::Texture {
                node: ctx.node().id.clone(),
                message: format!("stroke: {}: {message}", ctx.node().params.path("stroke")),
            })?;
            params.stroke = Some(std::sync::Arc::new(stroke));
        }
        let key = hash_of(&format!("{params:?}"));
        let view = match ctx.kept_texture(&ctx.node().id, key) {
            Some(view) => view,
            None => {
                let view = upload(ctx, &params, key)?;
                ctx.keep_texture(&ctx.node().id, key, view.clone());
                view
            }
        };
        Ok(Prepared {
            views: vec![view],
            ..Prepared::default()
        })
    }
}

/// The last few maps generated in this process, newest last, by their parameters: a
/// renderer keeps one texture a node, so going back to parameters seen a moment ago (an
/// undo in the editor, `bench --accuracy` alternating the map's size) uploads the map
/// again instead of generating it (a tenth of a second or more).
static GENERATED: std::sync::Mutex<Vec<(u64, std::sync::Arc<Atlas>)>> =
    std::sync::Mutex::new(Vec::new());

/// Maps [`GENERATED`] holds (a 512² map of 6 tones is about 3.5 MiB).
const GENERATED_KEPT: usize = 4;

/// The atlas of the map of `params` (hashed as `key`): kept, or generated.
fn atlas_of(params: &TamParams, key: u64) -> Result<std::sync::Arc<Atlas>, TamError> {
    let lock = || {
        GENERATED
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    };
    if let Some((_, atlas)) = lock().iter().find(|(k, _)| *k == key) {
        return Ok(atlas.clone());
    }
    let atlas = std::sync::Arc::new(generate(params)?.atlas());
    let mut kept = lock();
    kept.push((key, atlas.clone()));
    let over = kept.len().saturating_sub(GENERATED_KEPT);
    kept.drain(..over);
    Ok(atlas)
}

/// The map's atlas as an `R8Unorm` texture.
fn upload(
    ctx: &PassContext<'_>,
    params: &TamParams,
    key: u64,
) -> Result<wgpu::TextureView, RuntimeError> {
    let failed = |message: String| RuntimeError::Texture {
        node: ctx.node().id.clone(),
        message,
    };
    let atlas = atlas_of(params, key).map_err(|e| failed(format!("tonal art map: {e}")))?;
    let Atlas {
        width,
        height,
        ref bytes,
        ..
    } = *atlas;
    let gpu = ctx.gpu();
    if width.max(height) > gpu.max_texture_side {
        return Err(failed(format!(
            "the tonal art map's atlas is {width}×{height} texels, over this device's largest side {}: fewer tones or a smaller size",
            gpu.max_texture_side
        )));
    }
    let size = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("tam_hatch.map"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    gpu.queue.write_texture(
        texture.as_image_copy(),
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(width),
            rows_per_image: Some(height),
        },
        size,
    );
    Ok(texture.create_view(&wgpu::TextureViewDescriptor::default()))
}
