// inkgraph pointwise module of `lighting` (the pass is shaders/lighting.wgsl, or a fused
// pass): the paper's §2 light model on the G-buffer: diffuse albedo·max(n·l, 0),
// Blinn-Phong specular (n·h)^exponent in white, ambient 0.3·albedo, fresnel rim
// (1 − v·n) multiplied by the diffuse term, shadow from an optional ShadowMap. Writes
// the composed colour and, separately, the light terms for cel shading / tone map.
#define_import_path inkgraph::pointwise::lighting
#import inkgraph::frame::frame
#import inkgraph::safe::{safe_normalize, store_color}
#import inkgraph::shading::{base_light, blinn_phong, highlight_light}

struct Params {
    // x: ambient factor, y: specular exponent, z: specular strength, w: rim strength.
    light: vec4<f32>,
    // rgb: background colour (linear).
    background: vec4<f32>,
}

// One field per output socket.
struct Out {
    color: vec4<f32>,
    terms: vec4<f32>,
}

// `shadow` is loaded clamped: an open shadow input is a 1×1 "lit" texture.
fn apply(params: Params, pixel: vec2<i32>, albedo: vec4<f32>, normal: vec4<f32>, position_texel: vec4<f32>, shadow_texel: vec4<f32>) -> Out {
    var out: Out;
    if normal.w < 0.5 {
        out.color = vec4<f32>(params.background.rgb, 0.0);
        out.terms = vec4<f32>(0.0);
        return out;
    }
    let position = position_texel.xyz;
    let shadow = shadow_texel.r;
    let n = safe_normalize(normal.xyz, vec3<f32>(0.0, 0.0, 1.0));
    let l = safe_normalize(frame.light_dir_view.xyz, vec3<f32>(0.0, 0.0, 1.0));
    // Orthographic: the view direction is the same everywhere; perspective: toward the eye.
    let v = select(safe_normalize(-position, vec3<f32>(0.0, 0.0, 1.0)), vec3<f32>(0.0, 0.0, 1.0), frame.depth_range.z > 0.5);
    let n_dot_l = max(dot(n, l), 0.0);
    let specular = blinn_phong(n, l, v, params.light.y) * params.light.z * shadow;
    let rim = (1.0 - clamp(dot(v, n), 0.0, 1.0)) * params.light.w;
    let terms = vec4<f32>(n_dot_l * shadow, specular, rim, params.light.x);
    let light = frame.light_color.rgb;
    let color = base_light(albedo.rgb, terms, light) + highlight_light(albedo.rgb, terms, light);
    out.color = store_color(vec4<f32>(color, 1.0));
    out.terms = store_color(terms);
    return out;
}
