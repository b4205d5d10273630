// inkgraph node `cel_quantize`: cel shading (paper §3.1). Each light intensity (diffuse
// cosine, specular, rim; clamped to [0, 1]) is cut into N equal bins, bin
// k = min(floor(x·N), N − 1) taking the value k / (N − 1); N = 1 gives 0 (term off).
// Intensities, not colours, are quantized, so levels do not depend on the texture.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::safe::store_color

struct Params {
    // x: diffuse levels, y: specular levels, z: rim levels (each >= 1), w: unused.
    levels: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var terms_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// x in [0, 1] → one of n levels 0, 1/(n−1), …, 1 (n = 1 → 0).
fn quantize(x: f32, n: f32) -> f32 {
    if n < 1.5 {
        return 0.0;
    }
    let k = min(floor(clamp(x, 0.0, 1.0) * n), n - 1.0);
    return k / (n - 1.0);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let t = textureLoad(terms_in, pixel_of(in.clip), 0);
    return store_color(vec4<f32>(
        quantize(t.x, params.levels.x),
        quantize(t.y, params.levels.y),
        quantize(t.z, params.levels.z),
        t.w,
    ));
}
