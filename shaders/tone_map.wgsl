// inkgraph node `tone_map`: Reinhard per channel (paper §2) on diffuse + ambient only
// (`base_light`); specular and rim (`highlight_light`) are added after and may saturate.
//   paper    C(1 + W/W²)/(1 + C)   (the formula as printed)
//   extended C(1 + C/W²)/(1 + C)
// Both send C = W to 1 and increase with C. Computed as t = C/(1 + C) times the second
// factor, with C clamped to HALF_MAX and the factor clamped too, so HDR input near float
// max or a tiny W gives a large finite value, never Inf or NaN, and a smaller W never
// gives a darker image.
#import inkgraph::frame::frame
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::safe::{HALF_MAX, store_color}
#import inkgraph::shading::{base_light, highlight_light}

struct Params {
    // x: white point W (> 0), y: 1 = extended curve, zw: unused.
    curve: vec4<f32>,
    // rgb: background colour (linear).
    background: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var albedo_in: texture_2d<f32>;
@group(1) @binding(2) var terms_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

fn reinhard(hdr: f32) -> f32 {
    let c = clamp(hdr, 0.0, HALF_MAX);
    let w = params.curve.x;
    let t = c / (1.0 + c);
    // paper: 1 + W/W² = 1 + 1/W; extended: 1 + C/W² = 1 + (C/W)/W. Never W²: it
    // underflows for W < 1e-19, and a floor on it made every tiny W render alike (not
    // monotonic). W > 0 (the parameter's range is checked in f32); 1/W may overflow to
    // +Inf, which the min() against HALF_MAX absorbs (C/W is 0 when C is 0, never NaN).
    let w_pos = max(w, 1e-45);
    let factor = 1.0 + select(1.0 / w_pos, (c / w_pos) / w_pos, params.curve.y > 0.5);
    return min(t * min(factor, HALF_MAX), HALF_MAX);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let albedo = textureLoad(albedo_in, p, 0);
    if albedo.a < 0.5 {
        return vec4<f32>(params.background.rgb, 0.0);
    }
    let terms = textureLoad(terms_in, p, 0);
    let light = frame.light_color.rgb;
    let base = base_light(albedo.rgb, terms, light);
    let mapped = vec3<f32>(reinhard(base.r), reinhard(base.g), reinhard(base.b));
    return store_color(vec4<f32>(mapped + highlight_light(albedo.rgb, terms, light), 1.0));
}
