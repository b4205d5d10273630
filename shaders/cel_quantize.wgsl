// inkgraph node `cel_quantize`: cel shading (paper §3.1), light intensities cut into N
// levels; the work is `apply` in shaders/pointwise/cel_quantize.wgsl, which a fused
// pass calls too.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::pointwise::cel_quantize::{Params, apply}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var terms_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply(params, p, textureLoad(terms_in, p, 0)).terms;
}
