// inkgraph node `tam_hatch`: hatching from a tonal art map (Praun et al. 2001; Webb et
// al. 2002). The map's atlas (group 2) is generated on the CPU and uploaded once. One
// fragment entry per projection and mode, each calling its `apply…` function of
// shaders/pointwise/tam_hatch.wgsl, which a fused pass calls too: fs_main (`apply`:
// threshold, screen_shift), fs_screen_blend, fs_triplanar, fs_triplanar_blend, fs_object
// and fs_object_blend.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::pointwise::tam_hatch::{Params, apply, apply_object, apply_object_blend, apply_screen_blend, apply_triplanar, apply_triplanar_blend}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var terms_in: texture_2d<f32>;
@group(1) @binding(2) var depth_in: texture_2d<f32>;
@group(1) @binding(3) var normal_in: texture_2d<f32>;
@group(1) @binding(4) var mask_in: texture_2d<f32>;
// Open: a 1×1 texture of zeros, so it is loaded clamped.
@group(1) @binding(5) var rest_in: texture_2d<f32>;
@group(2) @binding(0) var tam_map: texture_2d<f32>;

fn rest_at(p: vec2<i32>) -> vec4<f32> {
    return textureLoad(rest_in, min(p, vec2<i32>(textureDimensions(rest_in)) - 1), 0);
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply(params, p, textureLoad(terms_in, p, 0), textureLoad(depth_in, p, 0), textureLoad(normal_in, p, 0), textureLoad(mask_in, p, 0), rest_at(p), tam_map).ink;
}

@fragment
fn fs_screen_blend(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_screen_blend(params, p, textureLoad(terms_in, p, 0), textureLoad(depth_in, p, 0), textureLoad(normal_in, p, 0), textureLoad(mask_in, p, 0), rest_at(p), tam_map).ink;
}

@fragment
fn fs_triplanar(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_triplanar(params, p, textureLoad(terms_in, p, 0), textureLoad(depth_in, p, 0), textureLoad(normal_in, p, 0), textureLoad(mask_in, p, 0), rest_at(p), tam_map).ink;
}

@fragment
fn fs_triplanar_blend(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_triplanar_blend(params, p, textureLoad(terms_in, p, 0), textureLoad(depth_in, p, 0), textureLoad(normal_in, p, 0), textureLoad(mask_in, p, 0), rest_at(p), tam_map).ink;
}

@fragment
fn fs_object(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_object(params, p, textureLoad(terms_in, p, 0), textureLoad(depth_in, p, 0), textureLoad(normal_in, p, 0), textureLoad(mask_in, p, 0), rest_at(p), tam_map).ink;
}

@fragment
fn fs_object_blend(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_object_blend(params, p, textureLoad(terms_in, p, 0), textureLoad(depth_in, p, 0), textureLoad(normal_in, p, 0), textureLoad(mask_in, p, 0), rest_at(p), tam_map).ink;
}
