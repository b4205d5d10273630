//! `dilate`: thicker lines (paper §3.2): each pass writes the darkest (most ink) of the
//! 3×3 neighbours, so a line grows by one pixel on each side, +2 px width per pass.
//! Passes ping-pong between two scratch textures; the first reads the input and the last
//! writes the output. Bypassed at 0 passes.
//!
//! With `depth` connected a pixel takes a neighbour's ink only where it is not in front of
//! it (by half a pixel width): a line along a thin part's outline grows outward and not
//! across the part. sketch.ron's 4 px lines had filled the rings, waist and feet of a
//! T-posed robot solid (3,492 pixels inside ink ≥ 5 px thick at 512²).

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType, Value};
use crate::runtime::{
    format_of, DepthTest, Fullscreen, KindHints, NodeKind, PassContext, RuntimeError, SamplerSpec,
    UniformBytes,
};

/// The `dilate` kind.
pub struct Dilate;

static SPEC: NodeSpec = NodeSpec {
    kind: "dilate",
    doc: "Line thickening (paper §3.2): each pass takes the most ink of the 3×3 neighbourhood, +2 px line width per pass.",
    inputs: &[
        SocketSpec::required("mask", SocketType::Mask, "lines to thicken (1 = ink)"),
        SocketSpec::optional(
            "depth",
            SocketType::Depth,
            "linear view depth: lines grow only onto what lies behind them, so thin parts are not inked solid (passes only); open = grow everywhere",
        ),
    ],
    outputs: &[SocketSpec::required("mask", SocketType::Mask, "the lines, 2 px wider per pass")],
    params: &[
        ParamSpec {
            name: "passes",
            ty: ParamType::Int { default: 1, min: 0, max: MAX_PASSES },
            doc: "how far lines grow on each side, in pixels: +2 px width each (0 = bypassed); with method passes, one 9-tap full-screen pass each",
        },
        ParamSpec {
            name: "method",
            ty: ParamType::Choice { default: "passes", options: &["passes", "jump_flood"] },
            doc: "passes: that many 3×3 max passes (square growth); jump_flood: a distance transform by jump flooding, 3 + ⌊log2 passes⌋ passes whatever the width (round growth, the outer edge anti-aliased from the distance)",
        },
    ],
    bypass: Some(|p| (p.i32("passes") == 0).then_some(("mask", "mask"))),
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    reach,
    marks,
    ..KindHints::NONE
};

/// Each 3×3 max pass grows the ink by a pixel (`passes` is already scaled by
/// supersampling). Jump flooding carries seeds across the whole frame: drawn
/// full-screen ([`KindHints::reach`]).
fn reach(params: &ParamSet, _factor: u32) -> Option<u32> {
    (params.choice("method") == "passes").then(|| params.i32("passes").max(1) as u32)
}

/// The 3×3 passes: the last marks the pixels it inks (`fs_marked`; [`KindHints::marks`]).
fn marks(params: &ParamSet) -> bool {
    params.choice("method") == "passes"
}

/// The most passes a node runs (the parameter's maximum; a supersampled frame's scaled
/// count is clamped to it too).
const MAX_PASSES: i32 = 16;

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/dilate.wgsl`.
    struct Params {
        /// The neighbourhood's radius in pixels: 1, or 0, which copies.
        radius: f32,
        /// Jump flooding's first step.
        first_step: f32,
        /// Jump flooding's growth in pixels.
        grow: f32,
        _pad: f32,
    }
}

/// The gathers' sampler (`shaders/shared/fullscreen.wgsl`).
static SAMPLERS: [SamplerSpec; 1] = [SamplerSpec::NEAREST_CLAMP];

/// Jump flooding's nearest-ink offsets (RG), found flag (B) and next step (A).
const OFFSETS: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

impl NodeKind for Dilate {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/dilate.wgsl"))
    }

    fn samplers(&self) -> &'static [SamplerSpec] {
        &SAMPLERS
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        // Radius 0 makes the one pass a copy, should the planner ever run 0 passes.
        let radius = if p.i32("passes") > 0 { 1.0 } else { 0.0 };
        let grow = p.i32("passes").max(1) as u32;
        UniformBytes::of(&Params {
            radius,
            first_step: first_step(grow) as f32,
            grow: grow as f32,
            _pad: 0.0,
        })
    }

    /// At k× the size each pass must add 2k frame pixels: k·p passes (the outline kinds
    /// keep their own 2 px line 2 output pixels wide themselves).
    fn supersampled(&self, p: &ParamSet, factor: u32) -> Option<ParamSet> {
        let passes = factor as i32 * p.i32("passes");
        let mut scaled = p.clone();
        scaled.set("passes", Value::Int(passes.min(MAX_PASSES)));
        Some(scaled)
    }

    /// `passes` 3×3 passes, or jump flooding's seed, 1 + ⌊log2 passes⌋ steps and ink.
    fn passes(&self, p: &ParamSet) -> u64 {
        let grow = p.i32("passes").max(1) as u32;
        match p.choice("method") {
            "jump_flood" => 3 + u64::from(first_step(grow).trailing_zeros()),
            _ => u64::from(grow),
        }
    }

    fn scratch_bytes(&self, p: &ParamSet, _written: &[bool], width: u32, height: u32) -> u64 {
        let pixels = u64::from(width) * u64::from(height);
        if p.choice("method") == "jump_flood" {
            // Two ping-pong offset textures of 8 bytes per pixel.
            return 16 * pixels;
        }
        // Up to two ping-pong masks of one byte per pixel.
        let textures = (p.i32("passes").max(1) as u64 - 1).min(2);
        textures * pixels
    }

    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        if ctx.node().params.choice("method") == "jump_flood" {
            return jump_flood(ctx);
        }
        let passes = ctx.node().params.i32("passes").max(1) as usize;
        let format = format_of(SocketType::Mask);
        // Four gathers read the 3×3 texels where the adapter has them (the radius is 1
        // whenever a pass runs: 0 passes bypass the node).
        let gathered = ctx.gpu().gathers && ctx.node().params.i32("passes") > 0;
        let over_depth = ctx.is_connected(1);
        let (entry, marked_entry) = match (over_depth, gathered) {
            (true, _) => ("fs_main_over_depth", "fs_marked_over_depth"),
            (false, true) => ("fs_main_gathered", "fs_marked_gathered"),
            (false, false) => ("fs_main", "fs_marked"),
        };
        let pipeline =
            ctx.fullscreen_pipeline(Fullscreen::fragment(entry), vec![Some(format)], None)?;
        let marked = match ctx.marks() {
            Some(_) => Some(ctx.fullscreen_pipeline(
                Fullscreen::fragment(marked_entry).over(DepthTest::MARK),
                vec![Some(format)],
                None,
            )?),
            None => None,
        };
        let (width, height) = ctx.size();
        let scratch: Vec<_> = (0..(passes - 1).min(2))
            .map(|_| ctx.scratch(format, width, height))
            .collect();
        let input = ctx.inputs()[0].clone();
        let depth = ctx.inputs()[1].clone();
        let output = ctx.outputs()[0].cloned();
        let mut source = input;
        for pass in 0..passes {
            let last = pass + 1 == passes;
            let target = if last {
                output.clone()
            } else {
                Some(scratch[pass % 2].view.clone())
            };
            let group = ctx.node_bind_group(&[&source, &depth]);
            match (&marked, ctx.marks()) {
                (Some(marked), Some(marks)) if last => ctx.draw_fullscreen_over(
                    &[marked],
                    &[&group],
                    &[target.as_ref()],
                    Some((marks, true)),
                    (pass == 0, true),
                ),
                _ => ctx.draw_fullscreen(&pipeline, &group, &[target.as_ref()], (pass == 0, last)),
            }
            match target {
                Some(view) => source = view,
                None => break,
            }
        }
        for texture in scratch {
            ctx.release(texture);
        }
        Ok(())
    }
}

/// The largest power of two not above `grow` (jump flooding's first step).
fn first_step(grow: u32) -> u32 {
    1 << (31 - grow.max(1).leading_zeros())
}

/// Jump flooding (Rong and Tan, 2006): a seed pass writes each ink pixel's offset to
/// itself, then passes at steps 2^k … 1 take, of the 3×3 pixels `step` apart, the
/// nearest ink any of them knows of; a last pass inks by that distance. Each pass reads
/// the step from the texture itself (alpha), so one params buffer serves them all.
fn jump_flood(ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
    let grow = ctx.node().params.i32("passes").max(1) as u32;
    let (width, height) = ctx.size();
    let offsets = [
        ctx.scratch(OFFSETS, width, height),
        ctx.scratch(OFFSETS, width, height),
    ];
    let views = [offsets[0].view.clone(), offsets[1].view.clone()];
    let seed = ctx.fullscreen_pipeline(
        Fullscreen::fragment("fs_jfa_seed"),
        vec![Some(OFFSETS)],
        None,
    )?;
    let step = ctx.fullscreen_pipeline(
        Fullscreen::fragment("fs_jfa_step"),
        vec![Some(OFFSETS)],
        None,
    )?;
    let ink = ctx.fullscreen_pipeline(
        Fullscreen::fragment("fs_jfa_ink"),
        vec![Some(format_of(SocketType::Mask))],
        None,
    )?;
    let input = ctx.inputs()[0].clone();
    let depth = ctx.inputs()[1].clone();
    let group = ctx.node_bind_group(&[&input, &depth]);
    ctx.draw_fullscreen(&seed, &group, &[Some(&views[0])], (true, false));
    let mut current = 0;
    let mut size = first_step(grow);
    while size >= 1 {
        let group = ctx.node_bind_group(&[&views[current], &depth]);
        ctx.draw_fullscreen(&step, &group, &[Some(&views[1 - current])], (false, false));
        current = 1 - current;
        size /= 2;
    }
    let group = ctx.node_bind_group(&[&views[current], &depth]);
    let outputs = ctx.outputs().to_vec();
    ctx.draw_fullscreen(&ink, &group, &outputs, (false, true));
    for texture in offsets {
        ctx.release(texture);
    }
    Ok(())
}
