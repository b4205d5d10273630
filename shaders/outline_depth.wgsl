// inkgraph node `outline_depth`: depth-discontinuity outline (paper §3.2). Ink where the
// 4-neighbour discrete Laplacian of linear depth, |4 d(p) − Σ d(q)|, exceeds `threshold`
// pixel widths at the pixel's depth (pixel_footprint), so the threshold is scale-free.
#import inkgraph::frame::{frame, pixel_footprint}
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped}
#ifdef GATHERS
#import inkgraph::fullscreen::gather_cross
#endif

struct Params {
    // x: threshold in pixel widths, yzw: unused.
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
    return ink_of(d, around, step);
}

#ifdef GATHERS
// The same, unsupersampled, the five depths from two gathers (`Gpu::gathers`).
@fragment
fn fs_main_gathered(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let depths = gather_cross(depth_in, nearest, pixel_of(in.clip));
    return ink_of(depths[0], depths[1] + depths[2] + depths[3] + depths[4], 1);
}
#endif

fn ink_of(d: f32, around: f32, step: i32) -> vec4<f32> {
    let laplacian = abs(4.0 * d - around);
    let footprint = pixel_footprint(d) * f32(step);
    let ink = select(0.0, 1.0, laplacian > params.settings.x * footprint);
    return vec4<f32>(ink, 0.0, 0.0, 1.0);
}
