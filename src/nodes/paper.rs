//! `paper`: a paper texture under the image (paper §3.3). Model pixels are multiplied by
//! the paper's grey level with an opacity, `mix(c, c·paper, opacity)`; background pixels
//! show the paper, `mix(c, paper, opacity)`, so at opacity 1 the background *is* the paper
//! and at opacity 0 the node is the identity (bypassed). Pixels between (a fractional
//! mask) blend the two rules by coverage.
//!
//! The paper is an image file (`texture`, resolved against the graph file's directory,
//! converted to linear luminance, tiled at `scale` screen pixels per texel) or, when
//! `texture` is empty, a procedural grain built in the shader: curvy value-noise fibres
//! over fine tooth and soft blotches, tileable with a 512-texel period, deterministic
//! (integer hashing), so the default look needs no image file at all.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{
    Inputs, KindHints, NodeKind, OwnResource, PassContext, Prepared, RuntimeError, UniformBytes,
};

/// The `paper` kind.
pub struct Paper;

static SPEC: NodeSpec = NodeSpec {
    kind: "paper",
    doc: "Paper texture (paper §3.3): model pixels mix(c, c·paper, opacity), background mix(c, paper, opacity); an image file as luminance or a built-in procedural grain.",
    inputs: &[
        SocketSpec::required("color", SocketType::Color, "linear colour"),
        SocketSpec::required("mask", SocketType::Mask, "model coverage (1 = model)"),
    ],
    outputs: &[SocketSpec::required("color", SocketType::Color, "the colour on paper")],
    params: &[
        ParamSpec {
            name: "texture",
            ty: ParamType::Path,
            doc: "paper image (PNG/JPEG, any colour type; used as linear luminance), relative to the graph file; \"\" = procedural grain",
        },
        ParamSpec {
            name: "opacity",
            ty: ParamType::float(1.0, 0.0, 1.0),
            doc: "paper transparency: 0 = no paper (bypassed), 1 = full multiply on the model and paper as background",
        },
        ParamSpec {
            name: "scale",
            ty: ParamType::float(1.0, 0.25, 16.0),
            doc: "screen pixels per paper texel (2 = grain twice as coarse)",
        },
    ],
    bypass: Some(|p| (p.f32("opacity") == 0.0).then_some(("color", "color"))),
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    // The paper is tiled over the screen, on the background too.
    uses_pixel: true,
    // Mixes by opacity and the clamped coverage.
    continuous_inputs: Inputs::All,
    ignores_input,
    ..KindHints::NONE
};

/// At opacity 1, where the coverage is 0 (off the model), the colour is the paper's
/// alone: `mix(c, paper, 1)`, alpha `max(c.a, 1)` with c.a clamped to [0, 1]
/// ([`KindHints::ignores_input`]).
fn ignores_input(p: &ParamSet, index: usize, known: &[Option<[f32; 4]>]) -> bool {
    index == 0 && p.f32("opacity") == 1.0 && known[1].is_some_and(|mask| mask[0] <= 0.0)
}

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/paper.wgsl`.
    struct Params {
        opacity: f32,
        /// Screen pixels per paper texel.
        scale: f32,
        _pad: [f32; 2],
    }
}

/// The procedural grain: one period (512² texels, `fs_grain`), baked once per renderer.
const GRAIN: &str = "paper.grain";
const GRAIN_PERIOD: u32 = 512;

impl NodeKind for Paper {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/paper.wgsl"))
    }

    /// `scale` is screen pixels per paper texel: ×k at k× the size, so the grain stays
    /// the same in output pixels.
    fn supersampled(&self, p: &ParamSet, factor: u32) -> Option<ParamSet> {
        Some(p.with_floats_scaled(&["scale"], factor))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            opacity: p.f32("opacity"),
            scale: p.f32("scale"),
            _pad: [0.0; 2],
        })
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/paper.wgsl"))
    }

    fn own_resources(&self) -> &'static [OwnResource] {
        &[OwnResource::Texture]
    }

    /// The paper as a texture: the image file's, or the procedural grain, rendered once
    /// (the first frame, one pass more) and kept across frames.
    fn prepare(&self, ctx: &mut PassContext<'_>) -> Result<Prepared, RuntimeError> {
        if let Some(image) = ctx.image_texture("texture")? {
            return Ok(Prepared {
                views: vec![image.view],
                ..Prepared::default()
            });
        }
        let layout = ctx.own_resources_layout();
        let inputs = ctx.inputs().to_vec();
        let node_group = ctx.node_bind_group(&inputs);
        // The grain pass reads no texture, but its layout has the group.
        let placeholder = ctx.scratch(wgpu::TextureFormat::R16Float, 1, 1);
        let placeholder_group = ctx.own_bind_group(&layout, &[], &[&placeholder.view], &[]);
        let baked = ctx.baked_texture(
            GRAIN,
            "fs_grain",
            (GRAIN_PERIOD, GRAIN_PERIOD),
            Some(&layout),
            &[&node_group, &placeholder_group],
        );
        ctx.release(placeholder);
        Ok(Prepared {
            views: vec![baked?.view],
            ..Prepared::default()
        })
    }
}
