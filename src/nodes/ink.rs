//! `ink`: draws a mask (outlines, hatching) over a colour in one line colour:
//! `mix(c, line_color, mask · opacity)` per pixel. The compositing step of the paper's
//! outline (§3.2) and pencil (§3.4) looks. Bypassed at opacity 0.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{Inputs, KindHints, NodeKind, UniformBytes};

/// The `ink` kind.
pub struct Ink;

static SPEC: NodeSpec = NodeSpec {
    kind: "ink",
    doc: "Inks a mask over a colour: mix(c, line_color, mask × opacity); composites outlines and pencil strokes.",
    inputs: &[
        SocketSpec::required("color", SocketType::Color, "linear colour underneath"),
        SocketSpec::required("mask", SocketType::Mask, "ink amount (1 = full line)"),
    ],
    outputs: &[SocketSpec::required("color", SocketType::Color, "the colour with the lines drawn")],
    params: &[
        ParamSpec {
            name: "line_color",
            ty: ParamType::Vec3 { default: [0.02, 0.02, 0.03], min: 0.0, max: 1000.0 },
            doc: "linear colour of the ink",
        },
        ParamSpec { name: "opacity", ty: ParamType::float(1.0, 0.0, 1.0), doc: "ink opacity (0 = no lines, bypassed)" },
    ],
    bypass: Some(|p| (p.f32("opacity") == 0.0).then_some(("color", "color"))),
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    // A mix of the colour toward the line's by the clamped mask.
    continuous_inputs: Inputs::All,
    ..KindHints::NONE
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/ink.wgsl`.
    struct Params {
        /// Linear RGB.
        line_color: [f32; 3],
        opacity: f32,
    }
}

impl NodeKind for Ink {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/ink.wgsl"))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            line_color: p.vec3("line_color"),
            opacity: p.f32("opacity"),
        })
    }
}
