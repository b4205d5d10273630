// inkgraph node `paper`: paper texture (paper §3.3). Model pixels mix(c, c·paper,
// opacity), background mix(c, paper, opacity), blended by coverage. The paper is a
// luminance image (group 2, tiled at `scale` pixels per texel) or, without one, a
// procedural grain: tileable value-noise fibres (horizontal, vertical and both diagonals)
// over fine grain and soft blotches, period 256 texels, deterministic.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::noise::{value_noise, wrap}
#import inkgraph::safe::store_color

struct Params {
    // x: opacity, y: screen pixels per texel, z: 1 = image texture bound, w: unused.
    settings: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var color_in: texture_2d<f32>;
@group(1) @binding(2) var mask_in: texture_2d<f32>;
@group(2) @binding(0) var paper_texture: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// Fibres along one direction: thin streaks where stretched noise peaks. `uv` is in
// texels, `along`/`across` the streak's length and width in texels; both divide 256.
fn fibres(uv: vec2<f32>, along: f32, across: f32) -> f32 {
    let n = value_noise(uv / vec2<f32>(along, across), vec2<i32>(i32(256.0 / along), i32(256.0 / across)));
    return smoothstep(0.72, 0.95, n);
}

// Linear grey level of the procedural paper at texel `t` (period 256 on both axes).
fn grain(t: vec2<i32>) -> f32 {
    let uv = vec2<f32>(wrap(t, vec2<i32>(256)));
    // Diagonal coordinates stay periodic: a step of 256 in x or y moves both by ±256.
    let diagonal = vec2<f32>(wrap(vec2<i32>(t.x + t.y, t.x - t.y), vec2<i32>(256)));
    let fine = value_noise(uv / 2.0, vec2<i32>(128)) - 0.5;
    let blotch = value_noise(uv / 32.0, vec2<i32>(8)) - 0.5;
    let streaks = max(max(fibres(uv, 32.0, 2.0), fibres(uv.yx, 32.0, 2.0)), max(fibres(diagonal, 32.0, 2.0), fibres(diagonal.yx, 32.0, 2.0)));
    return clamp(0.88 + 0.06 * fine + 0.05 * blotch - 0.07 * streaks, 0.0, 1.0);
}

fn paper_at(p: vec2<i32>) -> f32 {
    let t = vec2<i32>(floor(vec2<f32>(p) / params.settings.y));
    if params.settings.z > 0.5 {
        let size = vec2<i32>(textureDimensions(paper_texture));
        return textureLoad(paper_texture, wrap(t, size), 0).r;
    }
    return grain(t);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let c = textureLoad(color_in, p, 0);
    let coverage = clamp(textureLoad(mask_in, p, 0).r, 0.0, 1.0);
    let paper = paper_at(p);
    let opacity = params.settings.x;
    let on_model = mix(c.rgb, c.rgb * paper, opacity);
    let on_background = mix(c.rgb, vec3<f32>(paper), opacity);
    return store_color(vec4<f32>(mix(on_background, on_model, coverage), max(c.a, opacity)));
}
