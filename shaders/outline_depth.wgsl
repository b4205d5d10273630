// inkgraph node `outline_depth`: depth-discontinuity outline (paper §3.2). Ink where the
// 4-neighbour discrete Laplacian of linear depth, |4 d(p) − Σ d(q)|, exceeds `threshold`
// pixel widths at the pixel's depth (pixel_footprint), so the threshold is scale-free:
// `fs_main` as the paper prints it. `fs_angle` (the default `method`) inks where the
// surface's slope turns by more than an angle instead.
// With `silhouette: inside` the background (the far plane's depth) is never ink and the
// model pixels up to 2 away from it always are.
#import inkgraph::frame::{frame, pixel_footprint}
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped}
#ifdef GATHERS
#import inkgraph::fullscreen::gather_cross
#endif

struct Params {
    // In pixel widths at the pixel's depth (`method: paper`).
    threshold: f32,
    // 1: the silhouette's line lies inside the model.
    inside: f32,
    // Radians (`method: angle`).
    crease_angle: f32,
    _pad: f32,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var depth_in: texture_2d<f32>;
@group(1) @binding(2) var nearest: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    // Supersampled k×: neighbours one output pixel (k frame pixels) away and the
    // threshold in output pixel widths, so lines keep their output width.
    let step = i32(max(frame.supersample.x, 1.0));
    let d = load_clamped(depth_in, p).r;
    let around = load_clamped(depth_in, p + vec2<i32>(step, 0)).r
        + load_clamped(depth_in, p - vec2<i32>(step, 0)).r
        + load_clamped(depth_in, p + vec2<i32>(0, step)).r
        + load_clamped(depth_in, p - vec2<i32>(0, step)).r;
    return ink_of(p, d, around, step);
}

// `method: angle`. The paper's test fires on a smooth surface wherever it turns fast in
// screen pixels (near the silhouette of any curved surface, where depth changes by many
// pixel widths a pixel), and dots shallow creases: a crease between two pixel centres
// splits its Laplacian between them, so along it some pixels pass the threshold and
// some do not. Here each axis's depth is read as chords between neighbouring pixels,
// each chord's slope an angle (depth change per pixel width: tan of the surface's tilt
// along that axis), and a pixel is ink where the angle turns by more than the crease
// angle: between the chords on either side of it, or between the chords beyond the
// chord on one side, so a crease anywhere between this pixel and the next is found
// whole, by both. A depth jump is a chord of nearly 90°: ink on both sides, as before.
@fragment
fn fs_angle(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let step = i32(max(frame.supersample.x, 1.0));
    let d = depth_at(p, 0, 0, step);
    let footprint = pixel_footprint(d) * f32(step);
    // The depths 1 and 2 away along each axis: the turns', and `inside`'s look for the
    // background (no second load of them).
    let x = array<f32, 4>(depth_at(p, -2, 0, step), depth_at(p, -1, 0, step), depth_at(p, 1, 0, step), depth_at(p, 2, 0, step));
    let y = array<f32, 4>(depth_at(p, 0, -2, step), depth_at(p, 0, -1, step), depth_at(p, 0, 1, step), depth_at(p, 0, 2, step));
    let turn = max(
        axis_turn(x[0], x[1], d, x[2], x[3], footprint),
        axis_turn(y[0], y[1], d, y[2], y[3], footprint),
    );
    var near = false;
    for (var i = 0; i < 4; i++) {
        near = near || is_background(x[i]) || is_background(y[i]);
    }
    let ink = select(0.0, 1.0, turn > params.crease_angle);
    return vec4<f32>(silhouette_ink(d, ink, near), 0.0, 0.0, 1.0);
}

// The largest turn (radians) of the surface along one axis at the middle of five
// depths `a b c e g`: across c, and across each chord next to it.
fn axis_turn(a: f32, b: f32, c: f32, e: f32, g: f32, footprint: f32) -> f32 {
    let s1 = atan((b - a) / footprint);
    let s2 = atan((c - b) / footprint);
    let s3 = atan((e - c) / footprint);
    let s4 = atan((g - e) / footprint);
    return max(abs(s3 - s2), max(abs(s4 - s2), abs(s3 - s1)));
}

fn depth_at(p: vec2<i32>, dx: i32, dy: i32, step: i32) -> f32 {
    return load_clamped(depth_in, p + vec2<i32>(dx, dy) * step).r;
}

#ifdef GATHERS
// The same, unsupersampled, the five depths from two gathers (`Gpu::gathers`).
@fragment
fn fs_main_gathered(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let depths = gather_cross(depth_in, nearest, pixel_of(in.clip));
    return ink_of(pixel_of(in.clip), depths[0], depths[1] + depths[2] + depths[3] + depths[4], 1);
}
#endif

// The far plane's depth, which only the background has (the camera's far plane lies a
// margin beyond the model), to within rounding of the depth's linearization.
fn is_background(d: f32) -> bool {
    return d >= frame.depth_range.y * (1.0 - 1e-5);
}

fn ink_of(p: vec2<i32>, d: f32, around: f32, step: i32) -> vec4<f32> {
    let laplacian = abs(4.0 * d - around);
    let footprint = pixel_footprint(d) * f32(step);
    let ink = select(0.0, 1.0, laplacian > params.threshold * footprint);
    var near = false;
    for (var r = 1; r <= 2; r++) {
        let s = r * step;
        near = near || is_background(load_clamped(depth_in, p + vec2<i32>(s, 0)).r)
            || is_background(load_clamped(depth_in, p - vec2<i32>(s, 0)).r)
            || is_background(load_clamped(depth_in, p + vec2<i32>(0, s)).r)
            || is_background(load_clamped(depth_in, p - vec2<i32>(0, s)).r);
    }
    return vec4<f32>(silhouette_ink(d, ink, near), 0.0, 0.0, 1.0);
}

// `ink` with `silhouette: inside` applied: none on the background, full on the model
// pixels with the background up to 2 away along an axis (`near`).
fn silhouette_ink(d: f32, ink: f32, near: bool) -> f32 {
    if params.inside < 0.5 {
        return ink;
    }
    return select(select(ink, 1.0, near), 0.0, is_background(d));
}
