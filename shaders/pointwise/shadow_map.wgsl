// inkgraph pointwise module of `shadow_map` (its pass is shaders/shadow_map.wgsl, or a
// fused pass): the lookup of one G-buffer pixel in the light's depth map (paper §2). The
// pixel is taken to the light's clip space (one matrix, `frame.light_clip_from_view`)
// and shadowed where its light depth minus the slope bias max(bias_scale · (1 − n·l),
// bias_min) exceeds the stored depth. PCF: the fraction of lit tests over (2r + 1)²
// neighbouring map texels, or the sampler's own bilinear filtering of 2×2 tests; one
// `apply_*` per filter, so no filter runs another's code (`NodeKind::pointwise_entry`).
// The map is read only through the comparison sampler, never `textureLoad`, which GL
// cannot do on depth textures.
#define_import_path inkgraph::pointwise::shadow_map
#import inkgraph::frame::frame
#import inkgraph::safe::safe_normalize

// The filter is the entry point.
struct Params {
    bias_scale: f32,
    bias_min: f32,
    _pad: vec2<f32>,
}

// One field per output socket.
struct Out {
    shadow: vec4<f32>,
}

// The paper's slope bias: larger as the light grazes the surface, against acne.
fn slope_bias(n_dot_l: f32, scale: f32, least: f32) -> f32 {
    return max(scale * (1.0 - clamp(n_dot_l, 0.0, 1.0)), least);
}

// Where a view-space point falls in the light's map: its texel, its coordinates and the
// biased depth it is tested with; `inside` false off the model (coverage 0) or where the
// light's volume ends (nothing there can occlude it).
struct LightLookup {
    inside: bool,
    texel: vec2<i32>,
    uv: vec2<f32>,
    reference: f32,
}

fn light_lookup(params: Params, position: vec4<f32>, normal: vec4<f32>, light_depth: texture_depth_2d) -> LightLookup {
    var out: LightLookup;
    let l = safe_normalize(frame.light_dir_view.xyz, vec3<f32>(0.0, 0.0, 1.0));
    let n = safe_normalize(normal.xyz, l);
    let bias = slope_bias(dot(n, l), params.bias_scale, params.bias_min);

    let clip = frame.light_clip_from_view * vec4<f32>(position.xyz, 1.0);
    let w = select(clip.w, 1.0, abs(clip.w) < 1e-30);
    let ndc = clip.xyz / w;
    out.inside = position.w > 0.5 && !(abs(ndc.x) > 1.0 || abs(ndc.y) > 1.0 || ndc.z > 1.0);
    let size = vec2<i32>(textureDimensions(light_depth));
    out.uv = vec2<f32>(ndc.x, -ndc.y) * 0.5 + 0.5;
    out.texel = vec2<i32>(floor(out.uv * vec2<f32>(size)));
    out.reference = ndc.z - bias;
    return out;
}

// PCF: the mean of the tests at the (2r + 1)² texels around the point's. `r` is a
// constant at each call, so the shader compiler unrolls the loop: with the radius from
// the uniforms it stayed a loop, at about twice the cost on lavapipe.
fn pcf(at: LightLookup, r: i32, light_depth: texture_depth_2d, light_compare: sampler_comparison) -> Out {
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
    return Out(vec4<f32>(select(1.0, lit / taps, at.inside), 0.0, 0.0, 1.0));
}

// `filter: pcf3`, the default.
fn apply(params: Params, pixel: vec2<i32>, position: vec4<f32>, normal: vec4<f32>, light_depth: texture_depth_2d, light_compare: sampler_comparison) -> Out {
    return pcf(light_lookup(params, position, normal, light_depth), 1, light_depth, light_compare);
}

fn apply_pcf5(params: Params, pixel: vec2<i32>, position: vec4<f32>, normal: vec4<f32>, light_depth: texture_depth_2d, light_compare: sampler_comparison) -> Out {
    return pcf(light_lookup(params, position, normal, light_depth), 2, light_depth, light_compare);
}

// `filter: none`: one test.
fn apply_hard(params: Params, pixel: vec2<i32>, position: vec4<f32>, normal: vec4<f32>, light_depth: texture_depth_2d, light_compare: sampler_comparison) -> Out {
    return pcf(light_lookup(params, position, normal, light_depth), 0, light_depth, light_compare);
}

// `filter: bilinear`: the sampler's own filtering of the 2×2 tests at the point itself.
fn apply_bilinear(params: Params, pixel: vec2<i32>, position: vec4<f32>, normal: vec4<f32>, light_depth: texture_depth_2d, light_compare: sampler_comparison) -> Out {
    let at = light_lookup(params, position, normal, light_depth);
    let lit = textureSampleCompareLevel(light_depth, light_compare, at.uv, at.reference);
    return Out(vec4<f32>(select(1.0, lit, at.inside), 0.0, 0.0, 1.0));
}
