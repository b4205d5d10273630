// inkgraph node `dilate`: one pass of line thickening (paper §3.2): the most ink of the
// (2r + 1)² neighbourhood, r = 1 (+2 px line width per pass; r = 0 copies).
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped}

struct Params {
    // x: neighbourhood radius in pixels (1, or 0 = copy), yzw: unused.
    settings: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var mask_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let r = i32(params.settings.x);
    var ink = 0.0;
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            ink = max(ink, load_clamped(mask_in, p + vec2<i32>(dx, dy)).r);
        }
    }
    return vec4<f32>(ink, 0.0, 0.0, 1.0);
}
