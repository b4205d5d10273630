// inkgraph node `shadow_map`: shadow mapping (paper §2). `vs_depth` draws the model from
// the light (orthographic, fitted to the bounding sphere: frame.light_clip_from_world)
// into a depth map; `fs_main` takes each G-buffer pixel to world space, then to light
// clip space, and shadows it where light depth − bias > stored depth, with the paper's
// slope bias max(bias_scale · (1 − n·l), bias_min) in light NDC depth units. PCF: the
// fraction of lit tests over (2r + 1)² neighbouring map texels, or the sampler's own
// bilinear filtering of 2×2 tests; one fragment entry point per filter.
#import inkgraph::frame::{frame, world_from_view_point, CoverVertex, cover_vertex}
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::safe::safe_normalize

struct Params {
    // x: bias scale, y: least bias; zw: unused (the filter is the entry point).
    settings: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var position_in: texture_2d<f32>;
@group(1) @binding(2) var normal_in: texture_2d<f32>;
@group(2) @binding(0) var light_depth: texture_depth_2d;
// A comparison sampler (LessEqual: 1 where the reference is not behind the stored depth).
// Nearest: exactly the paper's test per texel; linear: the hardware's bilinear PCF. Depth
// textures are never read with textureLoad: GL cannot (naga's GLSL has no such load).
@group(2) @binding(1) var light_compare: sampler_comparison;

// The paper's slope bias: larger as the light grazes the surface, against acne.
fn slope_bias(n_dot_l: f32, scale: f32, least: f32) -> f32 {
    return max(scale * (1.0 - clamp(n_dot_l, 0.0, 1.0)), least);
}

@vertex
fn vs_depth(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return frame.light_clip_from_world * frame.world_from_model * vec4<f32>(position, 1.0);
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// The lookup runs only on the model's pixels: the model drawn again as the G-buffer
// draws it (`PassContext::cover_depth`); everywhere else the target keeps its clear, 1.
@vertex
fn vs_cover(@location(0) position: vec3<f32>) -> CoverVertex {
    return cover_vertex(position);
}

// Where the pixel at `p` falls in the light's map: its texel, its coordinates and the
// biased depth it is tested with; `inside` false where the light's volume ends (nothing
// there can occlude it).
struct LightLookup {
    inside: bool,
    texel: vec2<i32>,
    uv: vec2<f32>,
    reference: f32,
}

fn light_lookup(p: vec2<i32>) -> LightLookup {
    var out: LightLookup;
    let position = textureLoad(position_in, p, 0);
    let l = safe_normalize(frame.light_dir_view.xyz, vec3<f32>(0.0, 0.0, 1.0));
    let n = safe_normalize(textureLoad(normal_in, p, 0).xyz, l);
    let bias = slope_bias(dot(n, l), params.settings.x, params.settings.y);

    let clip = frame.light_clip_from_world * vec4<f32>(world_from_view_point(position.xyz), 1.0);
    let w = select(clip.w, 1.0, abs(clip.w) < 1e-30);
    let ndc = clip.xyz / w;
    out.inside = position.w > 0.5 && !(abs(ndc.x) > 1.0 || abs(ndc.y) > 1.0 || ndc.z > 1.0);
    let size = vec2<i32>(textureDimensions(light_depth));
    out.uv = vec2<f32>(ndc.x, -ndc.y) * 0.5 + 0.5;
    out.texel = vec2<i32>(floor(out.uv * vec2<f32>(size)));
    out.reference = ndc.z - bias;
    return out;
}

// PCF: the mean of the tests at the (2r + 1)² texels around the pixel's. `r` is a
// constant at each call (one entry point per filter), so the shader compiler unrolls the
// loop: with the radius from the uniforms it stayed a loop, at about twice the cost on
// lavapipe.
fn pcf(p: vec2<i32>, r: i32) -> vec4<f32> {
    let at = light_lookup(p);
    let size = vec2<i32>(textureDimensions(light_depth));
    var lit = 0.0;
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            // The centre of texel q: the nearest sampler compares exactly that texel
            // (clamped to the edge, like the map's border).
            let q = clamp(at.texel + vec2<i32>(dx, dy), vec2<i32>(0), size - 1);
            let uv = (vec2<f32>(q) + 0.5) / vec2<f32>(size);
            lit += textureSampleCompareLevel(light_depth, light_compare, uv, at.reference);
        }
    }
    let taps = f32((2 * r + 1) * (2 * r + 1));
    return vec4<f32>(select(1.0, lit / taps, at.inside), 0.0, 0.0, 1.0);
}

// `filter: pcf3`, the default.
@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return pcf(pixel_of(in.clip), 1);
}

@fragment
fn fs_pcf5(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return pcf(pixel_of(in.clip), 2);
}

// `filter: none`: one test.
@fragment
fn fs_hard(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return pcf(pixel_of(in.clip), 0);
}

// `filter: bilinear`: the sampler's own filtering of the 2×2 tests at the point itself.
@fragment
fn fs_bilinear(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let at = light_lookup(pixel_of(in.clip));
    let lit = textureSampleCompareLevel(light_depth, light_compare, at.uv, at.reference);
    return vec4<f32>(select(1.0, lit, at.inside), 0.0, 0.0, 1.0);
}
