// inkgraph node `ink`: a mask drawn over a colour in one line colour,
// mix(c, line_color, mask · opacity); coverage becomes at least the ink's.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::safe::store_color

struct Params {
    // rgb: line colour (linear), a: opacity.
    line: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var color_in: texture_2d<f32>;
@group(1) @binding(2) var mask_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let c = textureLoad(color_in, p, 0);
    let k = clamp(textureLoad(mask_in, p, 0).r, 0.0, 1.0) * params.line.a;
    return store_color(vec4<f32>(mix(c.rgb, params.line.rgb, k), max(c.a, k)));
}
