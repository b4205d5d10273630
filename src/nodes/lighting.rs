//! `lighting`: the paper's light model (§2) on the G-buffer: diffuse, Blinn-Phong
//! specular, ambient (0.3 × albedo by default), fresnel rim multiplied by the diffuse
//! term, and shadow from an optional ShadowMap input. Outputs the composed colour and
//! the light terms apart from albedo, so cel shading and tone mapping act on the right
//! parts.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{NodeKind, UniformBytes};

/// The `lighting` kind.
pub struct Lighting;

static SPEC: NodeSpec = NodeSpec {
    kind: "lighting",
    doc: "Diffuse, Blinn-Phong specular, ambient and fresnel rim light (paper §2), shadowed by an optional shadow input.",
    inputs: &[
        SocketSpec::required("albedo", SocketType::Color, "linear surface colour"),
        SocketSpec::required("normal", SocketType::Normal, "view-space normal"),
        SocketSpec::required("position", SocketType::Position, "view-space position"),
        SocketSpec::optional("shadow", SocketType::ShadowMap, "light visibility; unconnected = fully lit"),
    ],
    outputs: &[
        SocketSpec::required("color", SocketType::Color, "ambient + diffuse + specular + rim, linear HDR"),
        SocketSpec::required("terms", SocketType::LightTerms, "diffuse, specular, rim intensities and ambient factor"),
    ],
    params: &[
        ParamSpec { name: "ambient", ty: ParamType::float(0.3, 0.0, 1.0), doc: "ambient = this × albedo (the paper: 0.3)" },
        ParamSpec {
            name: "specular_exponent",
            ty: ParamType::float(32.0, 0.0, 10000.0),
            doc: "Blinn-Phong exponent: larger = smaller, sharper highlights",
        },
        ParamSpec { name: "specular_strength", ty: ParamType::float(1.0, 0.0, 10.0), doc: "specular intensity (white light)" },
        ParamSpec { name: "rim_strength", ty: ParamType::float(1.0, 0.0, 10.0), doc: "fresnel rim (1 - v·n) intensity" },
        ParamSpec {
            name: "background",
            ty: ParamType::Vec3 { default: [0.55, 0.6, 0.66], min: 0.0, max: 1000.0 },
            doc: "linear colour where no model covers the pixel",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/lighting.wgsl`.
    struct Params {
        ambient: f32,
        specular_exponent: f32,
        specular_strength: f32,
        rim_strength: f32,
        /// Linear RGB.
        background: [f32; 3],
        _pad: f32,
    }
}

impl NodeKind for Lighting {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/lighting.wgsl"))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            ambient: p.f32("ambient"),
            specular_exponent: p.f32("specular_exponent"),
            specular_strength: p.f32("specular_strength"),
            rim_strength: p.f32("rim_strength"),
            background: p.vec3("background"),
            _pad: 0.0,
        })
    }
}
