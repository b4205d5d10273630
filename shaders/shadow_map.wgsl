// inkgraph node `shadow_map`: shadow mapping (paper §2). `vs_depth` draws the model from
// the light (orthographic, fitted to the bounding sphere: frame.light_clip_from_world)
// into a depth map; `fs_main` takes each G-buffer pixel to world space, then to light
// clip space, and shadows it where light depth − bias > stored depth, with the paper's
// slope bias max(bias_scale · (1 − n·l), bias_min) in light NDC depth units. PCF: the
// fraction of lit tests over (2r + 1)² neighbouring map texels.
#import inkgraph::frame::{frame, world_from_view_point}
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::safe::{safe_normalize, safe_div}

struct Params {
    // x: bias scale, y: least bias, z: PCF radius in texels (0, 1, 2), w: unused.
    settings: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var position_in: texture_2d<f32>;
@group(1) @binding(2) var normal_in: texture_2d<f32>;
@group(2) @binding(0) var light_depth: texture_depth_2d;

@vertex
fn vs_depth(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return frame.light_clip_from_world * frame.world_from_model * vec4<f32>(position, 1.0);
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let position = textureLoad(position_in, p, 0);
    if position.w < 0.5 {
        return vec4<f32>(1.0);
    }
    let l = safe_normalize(frame.light_dir_view.xyz, vec3<f32>(0.0, 0.0, 1.0));
    let n = safe_normalize(textureLoad(normal_in, p, 0).xyz, l);
    let bias = max(params.settings.x * (1.0 - clamp(dot(n, l), 0.0, 1.0)), params.settings.y);

    let clip = frame.light_clip_from_world * vec4<f32>(world_from_view_point(position.xyz), 1.0);
    let w = select(clip.w, 1.0, abs(clip.w) < 1e-30);
    let ndc = clip.xyz / w;
    // Outside the light's volume nothing can occlude the point.
    if abs(ndc.x) > 1.0 || abs(ndc.y) > 1.0 || ndc.z > 1.0 {
        return vec4<f32>(1.0);
    }
    let size = vec2<i32>(textureDimensions(light_depth));
    let texel = vec2<i32>(floor((vec2<f32>(ndc.x, -ndc.y) * 0.5 + 0.5) * vec2<f32>(size)));
    let r = i32(params.settings.z);
    var lit = 0.0;
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            let q = clamp(texel + vec2<i32>(dx, dy), vec2<i32>(0), size - 1);
            let stored = textureLoad(light_depth, q, 0);
            lit += select(1.0, 0.0, ndc.z - bias > stored);
        }
    }
    let taps = f32((2 * r + 1) * (2 * r + 1));
    return vec4<f32>(safe_div(lit, taps, 1.0), 0.0, 0.0, 1.0);
}
