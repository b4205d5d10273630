//! `tone_map`: HDR tone mapping (paper §2). Reinhard per channel, applied only to the
//! diffuse + ambient light (`base_light` in `inkgraph::shading`) so it never exceeds 1;
//! specular and rim (`highlight_light`) are added afterwards and may pass 1, as the paper
//! wants its highlights to (what then happens is `saturate`, below). Two curves, both sending the white point W to exactly 1 and both
//! increasing, so the order of intensities is kept:
//! - `paper`: the formula as the paper prints it, C(1 + W/W²)/(1 + C) = C(1 + 1/W)/(1 + C)
//!   (tends to 1 + 1/W for huge C);
//! - `extended`: the usual extended Reinhard, C(1 + C/W²)/(1 + C) (reaches 1 at W and
//!   keeps rising above it).
//!
//! The default is `extended` with W = 1.3 = 1 + the lighting's default ambient 0.3, so a
//! fully lit surface (diffuse 1 + ambient 0.3) maps to its albedo's brightness and
//! nothing clips. The printed form with W = 1 is 2C/(1 + C), above 1 for every C > 1:
//! 29-43% of a yellow model's pixels clipped two channels and its hue moved by 8°. It
//! stays selectable (`mode: "paper", white: 1.0`) to reproduce the paper's figures.
//!
//! Where base light and highlights together pass 1, `saturate: hue` (the default) mixes
//! the colour with the grey of its own luminance just enough that its brightest channel
//! is 1: a mix with grey adds the same to each channel, so the hue is exactly kept, and
//! the highlight whitens as a film's shoulder would. Per-channel clipping (`channel`, the
//! seed's) turned a saturated yellow's rim lemon: on a (255, 220, 0) duck 9.5% of its
//! pixels had two channels at 255.
//!
//! The background (no coverage in the albedo's alpha) gets the `background` colour.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{Inputs, KindHints, NodeKind, UniformBytes};

/// The `tone_map` kind.
pub struct ToneMap;

static SPEC: NodeSpec = NodeSpec {
    kind: "tone_map",
    doc: "Reinhard tone mapping per channel (paper §2) of diffuse + ambient only; specular and rim added after. paper: C(1 + W/W²)/(1 + C) as printed; extended: C(1 + C/W²)/(1 + C). Both map W to 1. What passes 1 is desaturated toward its luminance (hue kept) or clipped per channel.",
    inputs: &[
        SocketSpec::required("albedo", SocketType::Color, "linear surface colour; alpha = coverage"),
        SocketSpec::required("terms", SocketType::LightTerms, "light intensities (lighting or cel_quantize)"),
    ],
    outputs: &[SocketSpec::required("color", SocketType::Color, "tone-mapped base light + highlights, linear")],
    params: &[
        ParamSpec {
            name: "mode",
            ty: ParamType::Choice { default: "extended", options: &["extended", "paper"] },
            doc: "extended: C(1 + C/W²)/(1 + C), never above 1 below W; paper: C(1 + W/W²)/(1 + C) as printed in the paper (its figures use W = 1)",
        },
        ParamSpec {
            name: "white",
            ty: ParamType::Float { default: 1.3, min: 0.0, max: 1000.0, min_exclusive: true },
            doc: "white point W: the base-light intensity mapped to 1.0 (W > 0); 1.3 = full diffuse + the default ambient 0.3",
        },
        ParamSpec {
            name: "saturate",
            ty: ParamType::Choice { default: "hue", options: &["hue", "channel"] },
            doc: "where base + highlights pass 1: hue mixes the colour toward the grey of its luminance until its brightest channel is 1 (hue kept, highlights whiten); channel lets each channel clip on its own, as the seed does (hues shift: yellow turns lemon)",
        },
        ParamSpec {
            name: "background",
            ty: ParamType::Vec3 { default: [0.55, 0.6, 0.66], min: 0.0, max: 1000.0 },
            doc: "linear colour where no model covers the pixel (not tone-mapped)",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    // Reinhard's curve is smooth in the terms; the albedo's alpha (coverage) is a test.
    continuous_inputs: Inputs::These(&[1]),
    ..KindHints::NONE
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/tone_map.wgsl`.
    struct Params {
        /// The white point W.
        white: f32,
        /// 1: the extended curve.
        extended: f32,
        /// 1: saturate keeping the hue.
        keep_hue: f32,
        _pad_a: f32,
        /// Linear RGB.
        background: [f32; 3],
        _pad_b: f32,
    }
}

impl NodeKind for ToneMap {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/tone_map.wgsl"))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        let extended = if p.choice("mode") == "extended" {
            1.0
        } else {
            0.0
        };
        let keep_hue = if p.choice("saturate") == "hue" {
            1.0
        } else {
            0.0
        };
        UniformBytes::of(&Params {
            white: p.f32("white"),
            extended,
            keep_hue,
            _pad_a: 0.0,
            background: p.vec3("background"),
            _pad_b: 0.0,
        })
    }
}
