//! `fxaa`: post-process anti-aliasing, FXAA 3.11 "quality" (preset 12), after T. Lottes,
//! "FXAA", NVIDIA white paper (2009/2011) and the FXAA 3.11 reference source
//! (`Fxaa3_11.h`, public domain). Per pixel: the local luma contrast of the 4-neighbours
//! decides whether the pixel is on an edge (`edge_threshold` relative to the brightest
//! neighbour, never below `edge_threshold_min`); the 3×3 second differences pick the edge
//! direction; a search along the edge with bilinear taps (1, 1.5, 2, 4, 12 texels: the
//! preset 12 steps) finds its two ends, and the pixel is re-sampled half a texel across
//! the edge in proportion to where it sits on the span, blended with a sub-pixel term for
//! details smaller than a pixel. One pass, 9 + up to 10 bilinear taps per edge pixel.
//!
//! Luma is taken from the colour as it comes in: FXAA assumes perceptual (display-encoded)
//! values, so place it after `gamma`. It needs the runtime's bilinear sampler
//! ([`NodeKind::samplers`]): the search reads between texels to average two rows at once.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{NodeKind, SamplerSpec, UniformBytes};

/// The `fxaa` kind.
pub struct Fxaa;

static SPEC: NodeSpec = NodeSpec {
    kind: "fxaa",
    doc: "FXAA 3.11 quality anti-aliasing (Lottes, NVIDIA 2011): finds luma edges, searches along them with bilinear taps and re-samples across; one pass on any colour, best after gamma.",
    inputs: &[SocketSpec::required("color", SocketType::Color, "colour to anti-alias (display-encoded for FXAA's luma test)")],
    outputs: &[SocketSpec::required("color", SocketType::Color, "the colour with its edges smoothed")],
    params: &[
        ParamSpec {
            name: "subpix",
            ty: ParamType::float(0.75, 0.0, 1.0),
            doc: "sub-pixel aliasing removal (FXAA's fxaaQualitySubpix): 0 = off, 0.75 = default, 1 = softest",
        },
        ParamSpec {
            name: "edge_threshold",
            ty: ParamType::float(0.166, 0.063, 0.333),
            doc: "least local contrast, relative to the brightest neighbour, that is an edge (0.166 = FXAA's default, 0.125 = high quality)",
        },
        ParamSpec {
            name: "edge_threshold_min",
            ty: ParamType::float(0.0833, 0.0, 0.1),
            doc: "least absolute contrast that is an edge, so dark areas are left alone (0.0833 = FXAA's default)",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/fxaa.wgsl`.
    struct Params {
        subpix: f32,
        edge_threshold: f32,
        edge_threshold_min: f32,
        _pad: f32,
    }
}

/// The search reads between texels: bilinear, clamped at the frame's border.
static SAMPLERS: [SamplerSpec; 1] = [SamplerSpec::LINEAR_CLAMP];

impl NodeKind for Fxaa {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/fxaa.wgsl"))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            subpix: p.f32("subpix"),
            edge_threshold: p.f32("edge_threshold"),
            edge_threshold_min: p.f32("edge_threshold_min"),
            _pad: 0.0,
        })
    }

    fn samplers(&self) -> &'static [SamplerSpec] {
        &SAMPLERS
    }
}
