//! `outline_depth`: outlines where depth changes suddenly (paper §3.2, figs. 7 and 9): the
//! 4-neighbour discrete Laplacian of linear depth, |4·d(p) − Σ d(q)|, above a threshold.
//!
//! The threshold is in pixels: the Laplacian (a world distance) is divided by the world
//! size of one pixel at that depth (`pixel_footprint`: the view volume's height there /
//! frame height), so a threshold of 2 means "a depth jump of two pixel widths" for any
//! model size, camera distance and projection. Both sides of a jump are marked (a 2 px
//! line); at the model's outline, `silhouette: "inside"` marks the two model pixels next
//! to the background instead (the background never), so the line's outer edge is the
//! model's own, which `antialias` smooths from the geometry. Too sensitive where the surface runs nearly parallel to the view, as the paper
//! says: there, neighbouring depths differ a lot even on a smooth surface.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{NodeKind, PassContext, RuntimeError, SamplerSpec};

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
            name: "silhouette",
            ty: ParamType::Choice { default: "both", options: &["both", "inside"] },
            doc: "the model/background boundary: both (1 px on each side, as every other depth jump) or inside (the 2 model pixels nearest the background: the outer edge is the model's, which an antialias node smooths)",
        },
    ],
    bypass: None,
};

/// 1 where the silhouette is drawn inside the model, else 0.
fn inside(p: &ParamSet) -> f32 {
    if p.choice("silhouette") == "inside" {
        1.0
    } else {
        0.0
    }
}

/// Mirrors `Params` in `shaders/outline_depth.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    /// threshold (pixels), 1 = silhouette inside the model, unused ×2.
    settings: [f32; 4],
}

impl NodeKind for OutlineDepth {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn wgsl(&self) -> &'static str {
        include_str!("../../shaders/outline_depth.wgsl")
    }

    fn uniform(&self, p: &ParamSet) -> Vec<u8> {
        bytemuck::bytes_of(&Params {
            settings: [p.f32("threshold"), inside(p), 0.0, 0.0],
        })
        .to_vec()
    }

    /// The Laplacian of a constant depth is 0: neighbours `factor` pixels away (`inside`
    /// looks for the background two away).
    fn reach(&self, params: &ParamSet, factor: u32) -> Option<u32> {
        Some(factor * if inside(params) > 0.0 { 2 } else { 1 })
    }

    fn samplers(&self) -> &'static [SamplerSpec] {
        &SAMPLERS
    }

    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        ctx.fullscreen(match ctx.gathers_neighbours() {
            true => "fs_main_gathered",
            false => "",
        })
    }
}
