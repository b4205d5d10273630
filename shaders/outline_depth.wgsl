// inkgraph node `outline_depth`: depth-discontinuity outline (paper §3.2). Ink where the
// 4-neighbour discrete Laplacian of linear depth, |4 d(p) − Σ d(q)|, exceeds `threshold`
// pixel widths at the pixel's depth (pixel_footprint), so the threshold is scale-free.
// With `silhouette: inside` the background (the far plane's depth) is never ink and the
// model pixels up to 2 away from it always are.
#import inkgraph::frame::{frame, pixel_footprint}
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped}
#ifdef GATHERS
#import inkgraph::fullscreen::gather_cross
#endif

struct Params {
    // x: threshold in pixel widths, y: 1 = silhouette inside the model, zw: unused.
    settings: vec4<f32>,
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
    var ink = select(0.0, 1.0, laplacian > params.settings.x * footprint);
    if params.settings.y > 0.5 {
        if is_background(d) {
            ink = 0.0;
        } else {
            for (var r = 1; r <= 2; r++) {
                let s = r * step;
                let near = is_background(load_clamped(depth_in, p + vec2<i32>(s, 0)).r)
                    || is_background(load_clamped(depth_in, p - vec2<i32>(s, 0)).r)
                    || is_background(load_clamped(depth_in, p + vec2<i32>(0, s)).r)
                    || is_background(load_clamped(depth_in, p - vec2<i32>(0, s)).r);
                ink = select(ink, 1.0, near);
            }
        }
    }
    return vec4<f32>(ink, 0.0, 0.0, 1.0);
}
