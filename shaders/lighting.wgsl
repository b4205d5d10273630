// inkgraph node `lighting`: the paper's §2 light model on the G-buffer: diffuse
// albedo·max(n·l, 0), Blinn-Phong specular (n·h)^exponent in white, ambient 0.3·albedo,
// fresnel rim (1 − v·n) multiplied by the diffuse term, shadow from an optional ShadowMap.
// Writes the composed colour and, separately, the light terms for cel shading / tone map.
#import inkgraph::frame::frame
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped}
#import inkgraph::safe::{safe_normalize, store_color}
#import inkgraph::shading::{base_light, blinn_phong, highlight_light}

struct Params {
    // x: ambient factor, y: specular exponent, z: specular strength, w: rim strength.
    light: vec4<f32>,
    // rgb: background colour (linear).
    background: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var albedo_in: texture_2d<f32>;
@group(1) @binding(2) var normal_in: texture_2d<f32>;
@group(1) @binding(3) var position_in: texture_2d<f32>;
@group(1) @binding(4) var shadow_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

struct Out {
    @location(0) color: vec4<f32>,
    @location(1) terms: vec4<f32>,
}

@fragment
fn fs_main(in: FullscreenVertex) -> Out {
    let p = pixel_of(in.clip);
    let albedo = textureLoad(albedo_in, p, 0);
    let normal = textureLoad(normal_in, p, 0);
    var out: Out;
    if normal.w < 0.5 {
        out.color = vec4<f32>(params.background.rgb, 0.0);
        out.terms = vec4<f32>(0.0);
        return out;
    }
    let position = textureLoad(position_in, p, 0).xyz;
    // Missing shadow input: the runtime binds a 1×1 "lit" texture, hence the clamped load.
    let shadow = load_clamped(shadow_in, p).r;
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
