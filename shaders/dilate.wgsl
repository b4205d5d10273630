// inkgraph node `dilate`: line thickening (paper §3.2). `fs_main`: one pass, the most ink
// of the (2r + 1)² neighbourhood, r = 1 (+2 px line width per pass; r = 0 copies); the
// `*_gathered` entries (composed where the adapter gathers: `GATHERS`) the same at r = 1
// from four gathers; the `*_over_depth` entries grow only onto pixels not in front of the
// ink they grow from (the `depth` input connected). The `fs_jfa_*` entries: the same
// growth by jump flooding, in log2 passes.
#import inkgraph::frame::pixel_footprint
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped, marked_ink}
#ifdef GATHERS
#import inkgraph::fullscreen::gather_3x3
#endif

struct Params {
    // The neighbourhood's radius in pixels: 1, or 0, which copies.
    radius: f32,
    // Jump flooding's first step, and its growth in pixels.
    first_step: f32,
    grow: f32,
    _pad: f32,
}

@group(1) @binding(0) var<uniform> params: Params;
// The mask; in jump flooding's step and ink passes, the previous pass's offsets.
@group(1) @binding(1) var mask_in: texture_2d<f32>;
// Linear view depth (a neutral 1×1 texture when the input is open).
@group(1) @binding(2) var depth_in: texture_2d<f32>;
@group(1) @binding(3) var nearest: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// The 3×3 loop has constant bounds so the shader compiler unrolls it: with the radius as
// its bound it stays a loop, and lavapipe ran the pass at twice the cost.
@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(grown(pixel_of(in.clip)), 0.0, 0.0, 1.0);
}

// The same, discarded where there is no ink: the pass's depth attachment then marks the
// inked pixels only (`KindHints::marks`), and the rest keep the clear (0).
@fragment
fn fs_marked(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return marked_ink(grown(pixel_of(in.clip)));
}

// Radius 0 or 1 scales the offsets, not a branch: lavapipe runs both sides of a branch,
// so the copy's load came on top of the nine.
fn grown(p: vec2<i32>) -> f32 {
    let r = i32(params.radius);
    var ink = 0.0;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            ink = max(ink, load_clamped(mask_in, p + vec2<i32>(dx, dy) * r).r);
        }
    }
    return ink;
}

// Growth that respects the shape: a pixel takes a neighbour's ink only if it is not in
// front of that neighbour by more than half a pixel width. A line drawn along a thin
// part's outline (a ring, a limb, whose middle is nearer than its edges) then grows
// outward, onto what lies behind it, and not across the part until it is solid; on a
// face tilted from the view a crease grows onto its farther side only; across faces
// seen head-on and onto the background it grows as before.
fn grown_over_depth(p: vec2<i32>) -> f32 {
    let r = i32(params.radius);
    let here = load_clamped(depth_in, p).r;
    let tolerance = 0.5 * pixel_footprint(here) * f32(max(r, 1));
    var ink = load_clamped(mask_in, p).r;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let q = p + vec2<i32>(dx, dy) * r;
            let behind = here >= load_clamped(depth_in, q).r - tolerance;
            ink = max(ink, select(0.0, load_clamped(mask_in, q).r, behind));
        }
    }
    return ink;
}

@fragment
fn fs_main_over_depth(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(grown_over_depth(pixel_of(in.clip)), 0.0, 0.0, 1.0);
}

@fragment
fn fs_marked_over_depth(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return marked_ink(grown_over_depth(pixel_of(in.clip)));
}

#ifdef GATHERS
@fragment
fn fs_main_gathered(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(grown_gathered(pixel_of(in.clip)), 0.0, 0.0, 1.0);
}

@fragment
fn fs_marked_gathered(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return marked_ink(grown_gathered(pixel_of(in.clip)));
}

// `grown` at r = 1, the nine texels from four gathers.
fn grown_gathered(p: vec2<i32>) -> f32 {
    let texels = gather_3x3(mask_in, nearest, p);
    var ink = 0.0;
    for (var i = 0; i < 9; i++) {
        ink = max(ink, texels[i]);
    }
    return ink;
}
#endif

// Jump flooding. Texel: RG the offset from this pixel to the nearest ink pixel found so
// far, B 1 once one is found, A the step of the next pass (the same in every pixel).
@fragment
fn fs_jfa_seed(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let ink = load_clamped(mask_in, pixel_of(in.clip)).r > 0.5;
    return vec4<f32>(0.0, 0.0, select(0.0, 1.0, ink), params.first_step);
}

@fragment
fn fs_jfa_step(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let size = vec2<i32>(textureDimensions(mask_in));
    let here = textureLoad(mask_in, p, 0);
    let step = i32(here.a);
    var best = here.rg;
    var found = here.b > 0.5;
    var best_d2 = select(1e30, dot(best, best), found);
    for (var j = -1; j <= 1; j++) {
        for (var i = -1; i <= 1; i++) {
            let q = p + vec2<i32>(i, j) * step;
            if any(q < vec2<i32>(0)) || any(q >= size) {
                continue;
            }
            let there = textureLoad(mask_in, q, 0);
            if there.b < 0.5 {
                continue;
            }
            // From p: to q, then from q to its nearest ink.
            let offset = there.rg + vec2<f32>(vec2<i32>(i, j) * step);
            let d2 = dot(offset, offset);
            if d2 < best_d2 {
                best = offset;
                best_d2 = d2;
                found = true;
            }
        }
    }
    return vec4<f32>(best, select(0.0, 1.0, found), f32(step / 2));
}

// Ink by the distance d to the nearest ink pixel: full within the growth, ramping to
// none one pixel beyond it (round caps and corners, their edge anti-aliased).
@fragment
fn fs_jfa_ink(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let here = textureLoad(mask_in, pixel_of(in.clip), 0);
    let d = select(1e30, length(here.rg), here.b > 0.5);
    return vec4<f32>(clamp(params.grow + 1.0 - d, 0.0, 1.0), 0.0, 0.0, 1.0);
}
