// inkgraph pointwise module of `tone_map` (the pass is shaders/tone_map.wgsl, or a fused
// pass): Reinhard per channel (paper §2) on diffuse + ambient only (`base_light`);
// specular and rim (`highlight_light`) are added after and may saturate.
//   paper    C(1 + W/W²)/(1 + C)   (the formula as printed)
//   extended C(1 + C/W²)/(1 + C)
// Both send C = W to 1 and increase with C. Where base + highlights pass 1, `saturate`
// decides: `hue` moves the colour toward its luminance (a grey of the same brightness,
// white at most) until its brightest channel is 1, which keeps the hue exactly (a mix with
// grey adds the same to every channel) and whitens the highlight; `channel` leaves each
// channel to clip on its own, as the seed does (yellow under a rim turns lemon). Computed as t = C/(1 + C) times the second
// factor, with C clamped to HALF_MAX and the factor clamped too, so HDR input near float
// max or a tiny W gives a large finite value, never Inf or NaN, and a smaller W never
// gives a darker image.
#define_import_path inkgraph::pointwise::tone_map
#import inkgraph::frame::frame
#import inkgraph::safe::{HALF_MAX, store_color}
#import inkgraph::shading::{base_light, highlight_light}

struct Params {
    // x: white point W (> 0), y: 1 = extended curve, z: 1 = saturate keeping the hue,
    // w: unused.
    curve: vec4<f32>,
    // rgb: background colour (linear).
    background: vec4<f32>,
}

// One field per output socket.
struct Out {
    color: vec4<f32>,
}

fn reinhard(params: Params, hdr: f32) -> f32 {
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

// `c` brought under 1 keeping its hue: mixed with the grey of its luminance (Rec. 709,
// at most HIGHLIGHT_GREY) just enough that the brightest channel is 1. Colours within 1
// are kept. The grey stays below white so a coloured highlight keeps a tint of its hue
// and a second channel short of 1 (a grey colour still reaches white: all its channels
// are the brightest).
const HIGHLIGHT_GREY: f32 = 0.9;

fn keep_hue(c: vec3<f32>) -> vec3<f32> {
    let brightest = max(c.r, max(c.g, c.b));
    let grey = min(dot(c, vec3<f32>(0.2126, 0.7152, 0.0722)), HIGHLIGHT_GREY);
    // Where brightest > 1 > grey the share is in [0, 1) and finite; elsewhere unused.
    let share = (1.0 - grey) / max(brightest - grey, 1e-6);
    return select(c, vec3<f32>(grey) + share * (c - vec3<f32>(grey)), brightest > 1.0);
}

fn apply(params: Params, pixel: vec2<i32>, albedo: vec4<f32>, terms: vec4<f32>) -> Out {
    var out: Out;
    if albedo.a < 0.5 {
        out.color = vec4<f32>(params.background.rgb, 0.0);
        return out;
    }
    let light = frame.light_color.rgb;
    let base = base_light(albedo.rgb, terms, light);
    let mapped = vec3<f32>(reinhard(params, base.r), reinhard(params, base.g), reinhard(params, base.b));
    var lit = mapped + highlight_light(albedo.rgb, terms, light);
    if params.curve.z > 0.5 {
        lit = keep_hue(lit);
    }
    out.color = store_color(vec4<f32>(lit, 1.0));
    return out;
}
