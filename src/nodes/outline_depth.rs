//! `outline_depth`: outlines where depth changes suddenly (paper §3.2, figs. 7 and 9): the
//! 4-neighbour discrete Laplacian of linear depth, |4·d(p) − Σ d(q)|, above a threshold.
//!
//! The threshold is in pixels: the Laplacian (a world distance) is divided by the world
//! size of one pixel at that depth (`pixel_footprint`: the view volume's height there /
//! frame height), so a threshold of 2 means "a depth jump of two pixel widths" for any
//! model size, camera distance and projection. Both sides of a jump are marked (a 2 px
//! line); at the model's outline, `silhouette: "inside"` marks the two model pixels next
//! to the background instead (the background never), so the line's outer edge is the
//! model's own, which `antialias` smooths from the geometry.
//!
//! As printed (`method: "paper"`) the test is too sensitive where the surface runs
//! nearly parallel to the view, as the paper says, and it dots shallow creases: a
//! crease between two pixel centres splits its Laplacian between them, so along it some
//! pixels pass the threshold and some do not (the Fox: 282 ink pieces of at most 3 px
//! at 512²). `angle`, the default, reads the depth as the surface's slope angle along
//! each axis and inks where it turns by more than `crease_angle`, at the pixel or
//! between it and a neighbour (`shaders/outline_depth.wgsl`).

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{KindHints, NodeKind, PassContext, RuntimeError, SamplerSpec, UniformBytes};

/// The `outline_depth` kind.
pub struct OutlineDepth;

/// The gathers' sampler (`shaders/shared/fullscreen.wgsl`).
static SAMPLERS: [SamplerSpec; 1] = [SamplerSpec::NEAREST_CLAMP];

static SPEC: NodeSpec = NodeSpec {
    kind: "outline_depth",
    doc: "Depth-discontinuity outline (paper §3.2): 4-neighbour Laplacian of linear depth, in pixel widths at that depth, above a threshold.",
    inputs: &[SocketSpec::required("depth", SocketType::Depth, "linear view depth")],
    outputs: &[SocketSpec::required("outline", SocketType::Mask, "1 = ink")],
    params: &[
        ParamSpec {
            name: "threshold",
            ty: ParamType::Float { default: 2.0, min: 0.0, max: 1000.0, min_exclusive: true },
            doc: "least |Laplacian| that is an edge, in pixel widths at the pixel's depth (scale-free): lower = more lines, more false ones at grazing angles",
        },
        ParamSpec {
            name: "method",
            ty: ParamType::Choice { default: "angle", options: &["angle", "paper"] },
            doc: "angle: ink where the depth's slope turns by more than crease_angle at the pixel or between it and a neighbour (creases whole, no false lines where a smooth surface turns away; 9 depth loads); paper: |Laplacian| above threshold at each pixel alone, as printed (5 loads)",
        },
        ParamSpec {
            name: "crease_angle",
            ty: ParamType::float(35.0, 1.0, 89.0),
            doc: "method angle: degrees the surface must turn (a depth jump turns it by nearly 90°); lower = more creases",
        },
        ParamSpec {
            name: "silhouette",
            ty: ParamType::Choice { default: "both", options: &["both", "inside"] },
            doc: "the model/background boundary: both (1 px on each side, as every other depth jump) or inside (the 2 model pixels nearest the background: the outer edge is the model's, which an antialias node smooths)",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    reach,
    ..KindHints::NONE
};

/// The Laplacian of a constant depth is 0: neighbours `factor` pixels away (`inside`
/// looks for the background two away, `angle` at depths two away;
/// [`KindHints::reach`]).
fn reach(params: &ParamSet, factor: u32) -> Option<u32> {
    let wide = inside(params) > 0.0 || params.choice("method") == "angle";
    Some(factor * if wide { 2 } else { 1 })
}

/// 1 where the silhouette is drawn inside the model, else 0.
fn inside(p: &ParamSet) -> f32 {
    if p.choice("silhouette") == "inside" {
        1.0
    } else {
        0.0
    }
}

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/outline_depth.wgsl`.
    struct Params {
        /// In pixel widths at the pixel's depth (`method: paper`).
        threshold: f32,
        /// 1: the silhouette's line lies inside the model.
        inside: f32,
        /// Radians (`method: angle`).
        crease_angle: f32,
        _pad: f32,
    }
}

impl NodeKind for OutlineDepth {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/outline_depth.wgsl"))
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            threshold: p.f32("threshold"),
            inside: inside(p),
            crease_angle: p.f32("crease_angle").to_radians(),
            _pad: 0.0,
        })
    }

    fn samplers(&self) -> &'static [SamplerSpec] {
        &SAMPLERS
    }

    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        ctx.fullscreen(
            match (ctx.node().params.choice("method"), ctx.gathers_neighbours()) {
                ("angle", _) => "fs_angle",
                (_, true) => "fs_main_gathered",
                (_, false) => "fs_main",
            },
        )
    }
}
