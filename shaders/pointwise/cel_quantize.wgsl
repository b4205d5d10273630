// inkgraph pointwise module of `cel_quantize` (its pass and fused passes are generated
// by the runtime): cel shading (paper §3.1). Each light intensity (diffuse cosine,
// specular, rim; clamped to [0, 1]) is cut into N equal bins, bin
// k = min(floor(x·N), N − 1) taking the value k / (N − 1); N = 1 gives 0 (term off).
// Intensities, not colours, are quantized, so levels do not depend on the texture. The
// specular is 0 below a threshold t and shares [t, 1] among its n − 1 lit levels.
#define_import_path inkgraph::pointwise::cel_quantize
#import inkgraph::safe::store_color

struct Params {
    // Each >= 1.
    diffuse_levels: f32,
    specular_levels: f32,
    rim_levels: f32,
    // In [0, 1].
    specular_threshold: f32,
}

// One field per output socket.
struct Out {
    terms: vec4<f32>,
}

// x in [0, 1] → one of n levels 0, 1/(n−1), …, 1 (n = 1 → 0).
fn quantize(x: f32, n: f32) -> f32 {
    if n < 1.5 {
        return 0.0;
    }
    let k = min(floor(clamp(x, 0.0, 1.0) * n), n - 1.0);
    return k / (n - 1.0);
}

// x in [0, 1] → 0 below t, else one of the n − 1 levels 1/(n−1), …, 1 over [t, 1]
// (n = 1 → 0). t = 1 lights x = 1 alone. Without branches: with an early return, the
// fused cel pass crashed lavapipe (Mesa 22.3) as it drew.
fn quantize_above(x: f32, n: f32, t: f32) -> f32 {
    let c = clamp(x, 0.0, 1.0);
    let lit = max(n - 1.0, 1.0);
    let k = 1.0 + min(floor((c - t) / max(1.0 - t, 1e-6) * lit), lit - 1.0);
    return select(k / lit, 0.0, n < 1.5 || c < t);
}

fn apply(params: Params, pixel: vec2<i32>, t: vec4<f32>) -> Out {
    var out: Out;
    out.terms = store_color(vec4<f32>(
        quantize(t.x, params.diffuse_levels),
        quantize_above(t.y, params.specular_levels, params.specular_threshold),
        quantize(t.z, params.rim_levels),
        t.w,
    ));
    return out;
}
