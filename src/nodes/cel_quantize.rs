//! `cel_quantize`: cel shading (paper §3.1). Thresholds the light *intensities* — the
//! diffuse cosine n·l (× shadow), the specular intensity (n·h)^e and the rim intensity
//! 1 − v·n — into a few levels each, never the colours, so a level depends on light only
//! and not on the texture. The rim is quantized before it is multiplied by the diffuse
//! term (that product happens later, in `inkgraph::shading`), as in the paper.
//!
//! The mapping, for N levels and an intensity x clamped to [0, 1]: the interval is cut
//! into N equal bins, bin k = min(⌊x·N⌋, N − 1), and bin k takes the value k / (N − 1),
//! so the levels are 0, 1/(N−1), …, 1: the lowest is "unlit" (ambient only, as the paper
//! sets it) and the highest is fully lit. N = 1 is the single level 0: that term is off.
//! The ambient factor passes through.
//!
//! The specular intensity has a threshold of its own: below `specular_threshold` it is 0,
//! above it the N − 1 lit levels share [threshold, 1] equally (the paper's equal bins are
//! threshold 1/N). At the paper's 0.5 with two levels, (n·h)^48 ≥ 0.5 made a white
//! disc of 2.7% of a glossy sphere's pixels, a blob where a highlight was meant; the
//! default 0.9 keeps the brightest tenth of the lobe: 0.4%.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{NodeKind, UniformBytes};

/// The `cel_quantize` kind.
pub struct CelQuantize;

static SPEC: NodeSpec = NodeSpec {
    kind: "cel_quantize",
    doc: "Cel shading (paper §3.1): the diffuse cosine, specular and rim intensities each cut into N equal bins [k/N, (k+1)/N) with values k/(N-1) (N = 1: the term is off), the specular's lit bins over [specular_threshold, 1]; colours are never quantized.",
    inputs: &[SocketSpec::required("terms", SocketType::LightTerms, "light intensities from lighting")],
    outputs: &[SocketSpec::required("terms", SocketType::LightTerms, "the same terms, quantized; ambient unchanged")],
    params: &[
        ParamSpec {
            name: "diffuse_levels",
            ty: ParamType::Int { default: 3, min: 1, max: 32 },
            doc: "levels of the diffuse cosine n·l (× shadow), unlit level included",
        },
        ParamSpec {
            name: "specular_levels",
            ty: ParamType::Int { default: 2, min: 1, max: 32 },
            doc: "levels of the specular intensity (2 = one hard highlight; 1 = no highlight)",
        },
        ParamSpec {
            name: "specular_threshold",
            ty: ParamType::float(0.9, 0.0, 1.0),
            doc: "least specular intensity that is highlight: the lit levels share [threshold, 1]; higher = a smaller highlight (the paper's equal bins: 1/levels, 0.5 for 2)",
        },
        ParamSpec {
            name: "rim_levels",
            ty: ParamType::Int { default: 2, min: 1, max: 32 },
            doc: "levels of the rim intensity 1 − v·n, before it is multiplied by the diffuse term (1 = no rim)",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/cel_quantize.wgsl`.
    struct Params {
        diffuse_levels: f32,
        specular_levels: f32,
        rim_levels: f32,
        specular_threshold: f32,
    }
}

impl NodeKind for CelQuantize {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/cel_quantize.wgsl"))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            diffuse_levels: p.f32("diffuse_levels"),
            specular_levels: p.f32("specular_levels"),
            rim_levels: p.f32("rim_levels"),
            specular_threshold: p.f32("specular_threshold"),
        })
    }
}
