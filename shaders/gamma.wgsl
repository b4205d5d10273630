// inkgraph node `gamma`: encodes linear colour for display (paper §2: pow(c, 1/2.2));
// `srgb` mode uses the exact sRGB transfer curve instead.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::safe::{safe_pow, store_color}

struct Params {
    // x: gamma exponent, y: 1 = exact sRGB curve.
    settings: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var color_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

fn srgb_encode(c: f32) -> f32 {
    let x = clamp(c, 0.0, 1.0);
    return select(1.055 * safe_pow(x, 1.0 / 2.4) - 0.055, 12.92 * x, x <= 0.0031308);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let c = textureLoad(color_in, pixel_of(in.clip), 0);
    if params.settings.y > 0.5 {
        return store_color(vec4<f32>(srgb_encode(c.r), srgb_encode(c.g), srgb_encode(c.b), c.a));
    }
    let inv = 1.0 / params.settings.x;
    return store_color(vec4<f32>(safe_pow(c.r, inv), safe_pow(c.g, inv), safe_pow(c.b, inv), c.a));
}
