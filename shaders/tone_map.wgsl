// inkgraph node `tone_map`: Reinhard tone mapping (paper §2) of diffuse + ambient; the
// work is `apply` in shaders/pointwise/tone_map.wgsl, which a fused pass calls too.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::pointwise::tone_map::{Params, apply}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var albedo_in: texture_2d<f32>;
@group(1) @binding(2) var terms_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply(params, p, textureLoad(albedo_in, p, 0), textureLoad(terms_in, p, 0)).color;
}
