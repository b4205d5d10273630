// inkgraph runtime shader (no node kind): filters a frame rendered at k× the output size
// down to it with a k×k box, each output pixel the mean of the k² samples it covers
// (exact area coverage: a flat region keeps its value, an edge pixel gets the fraction
// of its samples on either side).
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}

struct Params {
    // x: the factor k.
    factor: vec4<u32>,
}

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var<uniform> params: Params;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let k = i32(params.factor.x);
    let base = pixel_of(in.clip) * k;
    var sum = vec4<f32>(0.0);
    for (var y = 0; y < k; y++) {
        for (var x = 0; x < k; x++) {
            sum += textureLoad(source, base + vec2<i32>(x, y), 0);
        }
    }
    return sum / f32(k * k);
}
