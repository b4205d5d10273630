//! `outline_tangent`: outlines from tangent-plane distances (paper §3.2, figs. 8 and 10).
//! For each 4-neighbour q, the distance of this pixel's position P from q's tangent plane,
//! |dot(P − Q, N_q)|; ink where the largest exceeds the threshold. On any smooth surface,
//! however grazing, neighbours lie (nearly) in each other's tangent planes, so the method
//! finds creases and occlusions without the depth method's false edges.
//!
//! Which normal spans the planes is the graph's choice. The paper uses the interpolated
//! shading normal; on a smooth-shaded low-poly model that normal tilts up to ~35° off the
//! facet, so neighbours on one flat face lie far from each other's "tangent" planes and
//! whole faces are inked. The presets wire `scene.face_normal`, the triangle's own plane:
//! a flat face is then never an edge, and creases and occlusions still are.
//!
//! The threshold is in pixels, as for `outline_depth`: distances are divided by the world
//! size of a pixel at P's depth. The silhouette: a model pixel next to a background pixel
//! (and that background pixel) is ink, so the outline closes around the model (2 px);
//! `silhouette: "model"` inks the model pixel only (1 px, the line inside the shape, as a
//! pen would trace it), and `"inside"` the two model pixels next to the background (2 px,
//! all inside): the line's outer edge is then the model's own outline, which `antialias`
//! smooths from the geometry (ink on the background side has no such edge to blend). `softness` turns the hard test into a ramp of ink across the
//! threshold (a smoothstep over threshold·(1 ± softness)): where a crease's distance
//! grows gradually from pixel to pixel, the line gets partial-coverage edges without
//! supersampling.
//!
//! Facets are not creases where the model's author smoothed them: with `shading_normal`
//! connected (the interpolated normals, continuous across a smoothed edge and split
//! across a hard one), the crease-angle test compares those, and a neighbour a few
//! thresholds off a facet's plane whose shading is continuous is the same surface. With
//! face normals alone, a 12-sided ring's 30° facets and the smoothed facets of a duck's
//! back were inked as creases.
//!
//! With `material` connected, where two materials meet on the model is a line too,
//! however smooth the surface there (Blender Line Art's material borders: a beak on a
//! head, a ring on an arm).
//!
//! Two additions make creases lines rather than dots: `crease_angle` inks where the
//! normals of neighbouring pixels differ by more than it, and the distance is measured
//! against the surface's span at grazing angles (1/cos). What a fading crease still
//! leaves as specks, `despeckle` drops in a second pass (8-connected pieces of ink of at
//! most that many pixels).

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{
    format_of, texture_entry, DepthTest, Fullscreen, KindHints, NodeKind, PassContext,
    RuntimeError, SamplerSpec, UniformBytes, MODEL_DEPTH_FORMAT,
};

/// The `outline_tangent` kind.
pub struct OutlineTangent;

static SPEC: NodeSpec = NodeSpec {
    kind: "outline_tangent",
    doc: "Tangent-plane outline (paper §3.2): ink where a pixel's position lies farther than a threshold (in pixel widths) from a 4-neighbour's tangent plane; model/background boundaries are ink.",
    inputs: &[
        SocketSpec::required("position", SocketType::Position, "view-space position; w = coverage"),
        SocketSpec::required(
            "normal",
            SocketType::Normal,
            "view-space normal of the tangent planes: scene.face_normal (the triangles' own planes; smooth-shaded low-poly models get lines, not inked faces) or scene.normal (the paper's interpolated normals)",
        ),
        SocketSpec::optional(
            "shading_normal",
            SocketType::Normal,
            "scene.normal: where it is continuous (the model's author smoothed the edge) facets are not creases; open = every facet edge past crease_angle is one",
        ),
        SocketSpec::optional(
            "material",
            SocketType::Material,
            "scene.material: ink where two materials meet on the model, however smooth the surface (Line Art's material borders); open = none",
        ),
    ],
    outputs: &[SocketSpec::required("outline", SocketType::Mask, "1 = ink")],
    params: &[
        ParamSpec {
            name: "threshold",
            ty: ParamType::Float { default: 0.5, min: 0.0, max: 1000.0, min_exclusive: true },
            doc: "least distance from a neighbour's tangent plane that is an edge, in pixel widths at the pixel's depth (scale-free)",
        },
        ParamSpec {
            name: "silhouette",
            ty: ParamType::Choice { default: "both", options: &["both", "model", "inside"] },
            doc: "which side of a model/background boundary is ink: both (2 px, closes around the model), model (1 px, inside the shape only) or inside (2 px, inside the shape: the outer edge is the model's, which an antialias node smooths)",
        },
        ParamSpec {
            name: "softness",
            ty: ParamType::float(0.0, 0.0, 1.0),
            doc: "0 = hard lines; above, the distance test's ink ramps from threshold·(1 − softness) to threshold·(1 + softness): anti-aliased edges without supersampling (the crease-angle test stays hard)",
        },
        ParamSpec {
            name: "despeckle",
            ty: ParamType::Int { default: 3, min: 0, max: 3 },
            doc: "pieces of ink (8-connected) of at most this many pixels are dropped: the specks a fading crease leaves where it fires at a few pixels only; lines stay whole; 0 = off (one pass less)",
        },
        ParamSpec {
            name: "crease_angle",
            ty: ParamType::float(30.0, 1.0, 180.0),
            doc: "degrees: ink where the normals of neighbouring pixels differ by more (creases as unbroken lines; the distance test alone dots creases whose faces meet at shallow angles, since a neighbour one pixel across the edge lies less than threshold off its plane); 180 = off",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

/// The gathers' sampler (`shaders/shared/fullscreen.wgsl`).
static SAMPLERS: [SamplerSpec; 1] = [SamplerSpec::NEAREST_CLAMP];

/// The outline pass, then (unless `despeckle` is 0) a pass that drops isolated
/// specks from it. The first marks its ink pixels in a depth attachment and the
/// second tests it, so the 7×7 search runs on ink pixels only, not on the whole frame
/// (on lavapipe a shader costs its every instruction on every pixel it runs on, an
/// early return included: the search was half the node's time). Where the marks are
/// its own, a first draw of that pass decides most ink pixels from their 3×3
/// neighbourhood and lifts them off the marks, so the search runs on a few dozen
/// pixels a frame (the outline 20% cheaper on sketch.ron).
static HINTS: KindHints = KindHints {
    reach,
    // Its shader rebuilds the positions it loads from the depth (`*_from_depth`).
    rebuilds_position: &[0],
    // The first pass marks its ink, and the despeckled ink is part of it.
    marks: |_| true,
    ..KindHints::NONE
};

/// Both passes read neighbours `factor` pixels away (the despeckle search runs only on
/// the first pass's ink; [`KindHints::reach`]).
fn reach(params: &ParamSet, factor: u32) -> Option<u32> {
    // `inside` looks for the background two pixels away.
    Some(factor * if silhouette_side(params) == 2.0 { 2 } else { 1 })
}

/// The uniform's silhouette side: 0 both, 1 model, 2 inside (two model pixels).
fn silhouette_side(p: &ParamSet) -> f32 {
    match p.choice("silhouette") {
        "model" => 1.0,
        "inside" => 2.0,
        _ => 0.0,
    }
}

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/outline_tangent.wgsl`.
    struct Params {
        /// In pixel widths.
        threshold: f32,
        /// 0 both sides, 1 the model's, 2 inside (`silhouette_side`).
        silhouette_side: f32,
        softness: f32,
        /// cos(crease angle), -1 off.
        cos_crease_angle: f32,
        /// The least ink count of the despeckle pass, 0 off.
        despeckle: f32,
        _pad: [f32; 3],
    }
}

impl NodeKind for OutlineTangent {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/outline_tangent.wgsl"))
    }

    fn samplers(&self) -> &'static [SamplerSpec] {
        &SAMPLERS
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            threshold: p.f32("threshold"),
            silhouette_side: silhouette_side(p),
            softness: p.f32("softness"),
            cos_crease_angle: p.f32("crease_angle").to_radians().cos(),
            despeckle: p.i32("despeckle") as f32,
            _pad: [0.0; 3],
        })
    }

    /// The outline, then the despeckle pass over its ink.
    fn passes(&self, p: &ParamSet) -> u64 {
        if p.i32("despeckle") != 0 {
            2
        } else {
            1
        }
    }

    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        let from_depth = ctx.input_type(0) == SocketType::Depth;
        let despeckles = ctx.node().params.i32("despeckle") != 0;
        let gathered = ctx.gathers_neighbours();
        let (main, marked) = match (from_depth, gathered) {
            (true, true) => (
                "fs_main_from_depth_gathered",
                "fs_marked_from_depth_gathered",
            ),
            (true, false) => ("fs_main_from_depth", "fs_marked_from_depth"),
            (false, _) => ("fs_main", "fs_marked"),
        };
        if !despeckles && ctx.marks().is_none() {
            return ctx.fullscreen(main);
        }
        let format = format_of(SocketType::Mask);
        let (width, height) = ctx.size();
        // The ink is marked where a later pass can use the marks, else in a scratch.
        let handed = ctx.marks();
        let scratch = handed
            .is_none()
            .then(|| ctx.scratch(MODEL_DEPTH_FORMAT, width, height));
        let marks = handed.or(scratch.as_ref()).expect("one of them");
        let outline = ctx.fullscreen_pipeline(
            Fullscreen::fragment(marked).over(DepthTest::MARK),
            vec![Some(format)],
            None,
        )?;
        let inputs = ctx.inputs().to_vec();
        let node_group = ctx.node_bind_group(&inputs);
        if !despeckles {
            let outputs = ctx.outputs().to_vec();
            ctx.draw_fullscreen_over(
                &[&outline],
                &[&node_group],
                &outputs,
                Some((marks, true)),
                (true, true),
            );
            return Ok(());
        }
        let raw = ctx.scratch(format, width, height);
        ctx.draw_fullscreen_over(
            &[&outline],
            &[&node_group],
            &[Some(&raw.view)],
            Some((marks, true)),
            (true, false),
        );
        let device = &ctx.gpu().device;
        let layout = ctx.pipelines().extra_layout(
            device,
            "outline_tangent.raw_layout",
            &[texture_entry(0, wgpu::ShaderStages::FRAGMENT)],
        );
        let raw_group = ctx.own_bind_group(&layout, &[], &[&raw.view], &[]);
        let despeckle = ctx.fullscreen_pipeline(
            Fullscreen::fragment("fs_despeckle").over(DepthTest::MARKED),
            vec![Some(format)],
            Some(&layout),
        )?;
        // Where the marks stay this node's, most ink pixels are decided from their 3×3
        // neighbourhood first and lifted off the marks (to 0.5), leaving the search to
        // the few it cannot decide; marks handed on must stay 0 on every ink pixel.
        let near = match handed {
            Some(_) => None,
            None => Some(
                ctx.fullscreen_pipeline(
                    Fullscreen::fragment(if gathered {
                        "fs_despeckle_near_gathered"
                    } else {
                        "fs_despeckle_near"
                    })
                    .from_vertex("vs_decided")
                    .over(DepthTest {
                        write: true,
                        compare: wgpu::CompareFunction::Greater,
                    }),
                    vec![Some(format)],
                    Some(&layout),
                )?,
            ),
        };
        let pipelines: Vec<&wgpu::RenderPipeline> = near.iter().chain([&despeckle]).collect();
        let outputs = ctx.outputs().to_vec();
        ctx.draw_fullscreen_over(
            &pipelines,
            &[&node_group, &raw_group],
            &outputs,
            Some((marks, false)),
            (false, true),
        );
        ctx.release(raw);
        if let Some(scratch) = scratch {
            ctx.release(scratch);
        }
        Ok(())
    }
}
