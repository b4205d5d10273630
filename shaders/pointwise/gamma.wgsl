// inkgraph pointwise module of `gamma` (the pass is shaders/gamma.wgsl, or a fused pass
// the runtime generates): display encoding pow(c, 1/γ) (paper §2), or the sRGB curve,
// one function each (`NodeKind::pointwise_entry`), so neither runs the other's powers.
#define_import_path inkgraph::pointwise::gamma
#import inkgraph::safe::{safe_pow, store_color}

struct Params {
    // x: gamma exponent (power mode); yzw: unused.
    settings: vec4<f32>,
}

// One field per output socket.
struct Out {
    color: vec4<f32>,
}

fn srgb_encode(c: f32) -> f32 {
    let x = clamp(c, 0.0, 1.0);
    return select(1.055 * safe_pow(x, 1.0 / 2.4) - 0.055, 12.92 * x, x <= 0.0031308);
}

// `mode: power`, the default.
fn apply(params: Params, pixel: vec2<i32>, c: vec4<f32>) -> Out {
    let inv = 1.0 / params.settings.x;
    return Out(store_color(vec4<f32>(safe_pow(c.r, inv), safe_pow(c.g, inv), safe_pow(c.b, inv), c.a)));
}

// `mode: srgb`.
fn apply_srgb(params: Params, pixel: vec2<i32>, c: vec4<f32>) -> Out {
    return Out(store_color(vec4<f32>(srgb_encode(c.r), srgb_encode(c.g), srgb_encode(c.b), c.a)));
}
