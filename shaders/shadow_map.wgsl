// inkgraph node `shadow_map`: shadow mapping (paper §2). `vs_depth` draws the model from
// the light (orthographic, fitted to the bounding sphere: frame.light_clip_from_world)
// into a depth map; the lookup of each G-buffer pixel in it is `apply_*` in
// shaders/pointwise/shadow_map.wgsl (one per filter), which a fused pass calls too.
#import inkgraph::frame::frame
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::pointwise::shadow_map::{Params, Out, apply, apply_pcf5, apply_hard, apply_bilinear}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var position_in: texture_2d<f32>;
@group(1) @binding(2) var normal_in: texture_2d<f32>;
@group(2) @binding(0) var light_depth: texture_depth_2d;
// A comparison sampler (LessEqual: 1 where the reference is not behind the stored depth).
// Nearest: exactly the paper's test per texel; linear: the hardware's bilinear PCF.
@group(2) @binding(1) var light_compare: sampler_comparison;

@vertex
fn vs_depth(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return frame.light_clip_from_world * frame.world_from_model * vec4<f32>(position, 1.0);
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

fn position_at(p: vec2<i32>) -> vec4<f32> {
    return textureLoad(position_in, p, 0);
}

fn normal_at(p: vec2<i32>) -> vec4<f32> {
    return textureLoad(normal_in, p, 0);
}

// `filter: pcf3`, the default.
@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply(params, p, position_at(p), normal_at(p), light_depth, light_compare).shadow;
}

@fragment
fn fs_pcf5(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_pcf5(params, p, position_at(p), normal_at(p), light_depth, light_compare).shadow;
}

// `filter: none`: one test.
@fragment
fn fs_hard(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_hard(params, p, position_at(p), normal_at(p), light_depth, light_compare).shadow;
}

// `filter: bilinear`.
@fragment
fn fs_bilinear(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply_bilinear(params, p, position_at(p), normal_at(p), light_depth, light_compare).shadow;
}
