//! `posterize`: a colour cut into a few flat tones, N levels per channel, as GIMP's and
//! Blender's Posterize. Each channel, clamped to [0, 1], goes to the nearest of
//! 0, 1/(N−1), …, 1. Placed after `gamma` it steps evenly in display values; before
//! it, in linear light (more steps in the highlights). Pointwise: it fuses with its
//! neighbours, and its own pass is the runtime's generated one.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{NodeKind, UniformBytes};

/// The `posterize` kind.
pub struct Posterize;

static SPEC: NodeSpec = NodeSpec {
    kind: "posterize",
    doc: "Cuts a colour into N flat levels per channel: each channel, clamped to [0, 1], goes to the nearest of 0, 1/(N-1), ..., 1 (black and white stay); alpha passes through.",
    inputs: &[SocketSpec::required("color", SocketType::Color, "colour to posterize")],
    outputs: &[SocketSpec::required("color", SocketType::Color, "the colour in N levels per channel")],
    params: &[ParamSpec {
        name: "levels",
        ty: ParamType::Int { default: 4, min: 2, max: 256 },
        doc: "levels per channel, black and white included (2: each channel on or off)",
    }],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/posterize.wgsl`.
    struct Params {
        /// Levels per channel (N >= 2), as a float.
        levels: f32,
        _pad: [f32; 3],
    }
}

impl NodeKind for Posterize {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/posterize.wgsl"))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            levels: p.i32("levels") as f32,
            _pad: [0.0; 3],
        })
    }
}
