//! `gamma`: display encoding, the last step of the paper's pipeline (§2): `pow(c, 1/γ)`
//! with γ = 2.2, or the exact sRGB curve. Bypassed when it would be the identity
//! (power mode with γ = 1).

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{Inputs, KindHints, NodeKind, PointwiseEntry, UniformBytes};

/// The `gamma` kind.
pub struct Gamma;

static SPEC: NodeSpec = NodeSpec {
    kind: "gamma",
    doc: "Encodes linear colour for the display: pow(c, 1/gamma) as in the paper (§2), or the exact sRGB curve.",
    inputs: &[SocketSpec::required("color", SocketType::Color, "linear colour")],
    outputs: &[SocketSpec::required("color", SocketType::Color, "display-encoded colour")],
    params: &[
        ParamSpec {
            name: "mode",
            ty: ParamType::Choice { default: "power", options: &["power", "srgb"] },
            doc: "power: pow(c, 1/gamma) (the paper); srgb: the exact piecewise sRGB curve",
        },
        ParamSpec { name: "gamma", ty: ParamType::float(2.2, 1.0, 3.0), doc: "display gamma of the power mode" },
    ],
    bypass: Some(|p| (p.choice("mode") == "power" && p.f32("gamma") == 1.0).then_some(("color", "color"))),
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    // A power (or the sRGB curve, whose two pieces meet) of the clamped colour.
    continuous_inputs: Inputs::All,
    ..KindHints::NONE
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/gamma.wgsl`.
    struct Params {
        /// The power mode's exponent (the sRGB mode reads none).
        gamma: f32,
        _pad: [f32; 3],
    }
}

impl NodeKind for Gamma {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/gamma.wgsl"))
    }

    /// One function per mode, so neither runs the other's three powers (a software
    /// adapter runs both sides of a branch).
    fn pointwise_entry(&self, p: &ParamSet) -> PointwiseEntry {
        match p.choice("mode") {
            "srgb" => crate::pointwise_entry!("srgb"),
            _ => PointwiseEntry::default(),
        }
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            gamma: p.f32("gamma"),
            _pad: [0.0; 3],
        })
    }
}
