//! `hatch`: pencil strokes (paper §3.4): parallel lines in shadowed areas (where the
//! diffuse term n·l × shadow is below `shadow_threshold`) and a second, lighter set of
//! parallel lines on the rest of the surface (up to `sketch_threshold`), for a sketch look
//! in the manner of Valkyria Chronicles. Output: an ink mask (anti-aliased lines; the
//! sketch set at `sketch_ink`).
//!
//! Against the shower-door effect the pattern moves with the model's translation. The
//! paper shifts it by `trans / linearDepth · 0.5`: the screen displacement of a point at
//! that depth under a unit focal length, in [0, 1] texture units. Here the same idea is
//! made exact for the camera in use: the view-space translation divided by the world size
//! of one pixel at the pixel's depth (`pixel_footprint`) is the displacement in pixels
//! (perspective: t · P₁₁ · H / (2d), the paper's formula scaled by the focal length P₁₁
//! and the frame height H; orthographic: independent of depth, so the strokes move rigidly
//! with the model). Rotations are not compensated, as in the paper.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{KindHints, NodeKind, UniformBytes};

/// The `hatch` kind.
pub struct Hatch;

static SPEC: NodeSpec = NodeSpec {
    kind: "hatch",
    doc: "Pencil hatching (paper §3.4): parallel lines where the diffuse term is below a threshold, a lighter set elsewhere; the pattern follows the model's translation (trans / depth, in pixels) against the shower-door effect.",
    inputs: &[
        SocketSpec::required("terms", SocketType::LightTerms, "light intensities: x = diffuse n·l × shadow"),
        SocketSpec::required("depth", SocketType::Depth, "linear view depth, for the translation shift"),
        SocketSpec::required("mask", SocketType::Mask, "model coverage: strokes only on the model"),
    ],
    outputs: &[SocketSpec::required("ink", SocketType::Mask, "stroke ink (1 = full pencil)")],
    params: &[
        ParamSpec {
            name: "shadow_threshold",
            ty: ParamType::float(0.25, 0.0, 1.0),
            doc: "shadow strokes where the diffuse term (n·l × shadow) is below this",
        },
        ParamSpec {
            name: "shadow_angle",
            ty: ParamType::float(45.0, -180.0, 180.0),
            doc: "direction of the shadow strokes, degrees counter-clockwise from the screen's x axis",
        },
        ParamSpec { name: "shadow_spacing", ty: ParamType::float(5.0, 1.0, 256.0), doc: "distance between shadow strokes, pixels" },
        ParamSpec { name: "shadow_width", ty: ParamType::float(1.5, 0.1, 64.0), doc: "shadow stroke width, pixels" },
        ParamSpec {
            name: "sketch_threshold",
            ty: ParamType::float(0.8, 0.0, 1.0),
            doc: "sketch strokes where the diffuse term is at least shadow_threshold and at most this (1 = all lit parts)",
        },
        ParamSpec {
            name: "sketch_angle",
            ty: ParamType::float(-30.0, -180.0, 180.0),
            doc: "direction of the sketch strokes, degrees counter-clockwise from the screen's x axis",
        },
        ParamSpec { name: "sketch_spacing", ty: ParamType::float(9.0, 1.0, 256.0), doc: "distance between sketch strokes, pixels" },
        ParamSpec { name: "sketch_width", ty: ParamType::float(1.0, 0.1, 64.0), doc: "sketch stroke width, pixels" },
        ParamSpec { name: "sketch_ink", ty: ParamType::float(0.45, 0.0, 1.0), doc: "ink of the sketch strokes (shadow strokes are 1)" },
        ParamSpec {
            name: "wobble",
            ty: ParamType::float(0.6, 0.0, 16.0),
            doc: "hand-drawn waviness: strokes wander this many pixels across their direction (value noise); 0 = ruled lines",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    // The strokes are a pattern in screen space.
    uses_pixel: true,
    ..KindHints::NONE
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/hatch.wgsl`: the parameters, angles in
    /// radians.
    struct Params {
        shadow_angle: f32,
        shadow_spacing: f32,
        shadow_width: f32,
        shadow_threshold: f32,
        sketch_angle: f32,
        sketch_spacing: f32,
        sketch_width: f32,
        sketch_threshold: f32,
        sketch_ink: f32,
        wobble: f32,
        _pad: [f32; 2],
    }
}

impl NodeKind for Hatch {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/hatch.wgsl"))
    }

    /// Spacings, widths and the wobble's amplitude are pixels: ×k at k× the size (the
    /// wobble's wavelength follows `frame.supersample` in the shader).
    fn supersampled(&self, p: &ParamSet, factor: u32) -> Option<ParamSet> {
        Some(p.with_floats_scaled(
            &[
                "shadow_spacing",
                "shadow_width",
                "sketch_spacing",
                "sketch_width",
                "wobble",
            ],
            factor,
        ))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            shadow_angle: p.f32("shadow_angle").to_radians(),
            shadow_spacing: p.f32("shadow_spacing"),
            shadow_width: p.f32("shadow_width"),
            shadow_threshold: p.f32("shadow_threshold"),
            sketch_angle: p.f32("sketch_angle").to_radians(),
            sketch_spacing: p.f32("sketch_spacing"),
            sketch_width: p.f32("sketch_width"),
            sketch_threshold: p.f32("sketch_threshold"),
            sketch_ink: p.f32("sketch_ink"),
            wobble: p.f32("wobble"),
            _pad: [0.0; 2],
        })
    }
}
