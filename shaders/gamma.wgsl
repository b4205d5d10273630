// inkgraph node `gamma`: encodes linear colour for display (paper §2: pow(c, 1/2.2));
// `srgb` mode uses the exact sRGB transfer curve instead (`fs_srgb`). The work is `apply`
// (`apply_srgb`) in shaders/pointwise/gamma.wgsl, which a fused pass calls too.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::pointwise::gamma::{Params, apply, apply_srgb}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var color_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply(params, p, textureLoad(color_in, p, 0)).color;
}

@fragment
fn fs_srgb(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_srgb(params, p, textureLoad(color_in, p, 0)).color;
}
