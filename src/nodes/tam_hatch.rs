//! `tam_hatch`: hatching from a tonal art map (Praun et al., *Real-Time Hatching*, 2001),
//! the paper's future work (§5). The map is the `tam` node's linked to `map`. The ink
//! at a pixel comes from its darkness, `darkest` × (1 − the diffuse term): the default 0.6 stops a side turned from the light at a cross-hatched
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
//! It writes the channel `hatch` writes, an ink mask, so a preset swaps one node.
//!
//! The map comes from a `tam` node linked to `map`, a parameter socket: the runtime runs
//! this node with the `tam` node's parameters beside its own (`nodes::tam` says why),
//! so `uniform` reads the map's layout (`tones`, `size`, `levels`) and `prepare`
//! generates the map, uploads it once as an atlas and keeps it while those parameters
//! stay the same: a kind's own texture (`OwnResource`) is how the runtime lets a kind
//! keep one.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{
    KindHints, NodeKind, OwnResource, PassContext, PointwiseEntry, Prepared, RuntimeError,
    UniformBytes,
};

use super::tam::{generator_params, map_of};
use super::tonal_art_map::{atlas_columns, Atlas};

/// The `tam_hatch` kind.
pub struct TamHatch;

static SPEC: NodeSpec = NodeSpec {
    kind: "tam_hatch",
    doc: "Hatching from a tonal art map (Praun et al. 2001), a tam node's linked to map: Praun's blend of two tones or Webb's thresholds (2002); in screen space shifted with the model, triplanar on the model's surface, or on the rest pose's surface at a constant screen scale (object).",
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
    ],
    bypass: None,
    param_inputs: &[SocketSpec::required("map", SocketType::TonalArtMap, "the tonal art map: a tam node's map (its parameters; the map is generated here and kept)")],
    param_outputs: &[],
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
        darkest: f32,
        _pad: f32,
    }
}

impl NodeKind for TamHatch {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/tam_hatch.wgsl"))
    }

    /// One entry a projection and mode: the mode is a constant of each, so its shader
    /// holds one mode's code (a software rasterizer runs both sides of a branch on a
    /// uniform: with the two modes computed and one selected, its own pass cost 7 trivial
    /// passes, with one mode's code 3.5–4, `bench --speed` on lavapipe).
    fn pointwise_entry(&self, p: &ParamSet) -> PointwiseEntry {
        match (p.choice("projection"), p.choice("mode")) {
            ("triplanar", "blend") => crate::pointwise_entry!("triplanar_blend"),
            ("triplanar", _) => crate::pointwise_entry!("triplanar"),
            ("object", "blend") => crate::pointwise_entry!("object_blend"),
            ("object", _) => crate::pointwise_entry!("object"),
            (_, "blend") => crate::pointwise_entry!("screen_blend"),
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
            darkest: p.f32("darkest"),
            _pad: 0.0,
        })
    }

    fn own_resources(&self) -> &'static [OwnResource] {
        &[OwnResource::Texture]
    }

    /// The map's atlas, generated from the linked `tam` node's parameters (or taken
    /// from the last few generated, `tam::map_of`) and uploaded the first frame, and
    /// kept while they stay the same.
    fn prepare(&self, ctx: &mut PassContext<'_>) -> Result<Prepared, RuntimeError> {
        let node = ctx.node().id.clone();
        let failed = |message: String| RuntimeError::Texture {
            node: node.clone(),
            message,
        };
        let stroke = ctx.decoded_image("stroke")?;
        let (params, key) =
            generator_params(&ctx.node().params, stroke.as_ref()).map_err(failed)?;
        let view = match ctx.kept_texture(&node, key) {
            Some(view) => view,
            None => {
                let map =
                    map_of(&params, key).map_err(|e| failed(format!("tonal art map: {e}")))?;
                let view = upload(ctx, &map.atlas())?;
                ctx.keep_texture(&node, key, view.clone());
                view
            }
        };
        Ok(Prepared {
            views: vec![view],
            ..Prepared::default()
        })
    }
}

/// The map's atlas as an `R8Unorm` texture.
fn upload(ctx: &PassContext<'_>, atlas: &Atlas) -> Result<wgpu::TextureView, RuntimeError> {
    let failed = |message: String| RuntimeError::Texture {
        node: ctx.node().id.clone(),
        message,
    };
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
