// inkgraph node `paper`: paper texture (paper §3.3). Model pixels mix(c, c·paper,
// opacity), background mix(c, paper, opacity), blended by coverage. The paper (group 2,
// tiled at `scale` pixels per texel) is a luminance image or, without one, a procedural
// grain: curvy value-noise fibres (level sets of noise) over fine tooth and soft
// blotches, tileable with a period of 512 texels, deterministic. `fs_grain` renders one
// period of it once; every frame after reads it like an image. The mix is `apply` in
// shaders/pointwise/paper.wgsl, which a fused pass calls too.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::noise::{value_noise, wrap}
#import inkgraph::pointwise::paper::{Params, apply}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var color_in: texture_2d<f32>;
@group(1) @binding(2) var mask_in: texture_2d<f32>;
@group(2) @binding(0) var paper_texture: texture_2d<f32>;

// The procedural paper repeats every PERIOD texels; every noise lattice divides it.
const PERIOD: f32 = 512.0;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// Curvy fibres: thin lines along the level set n = ½ of value noise with `cell`-texel
// lattice, shown only in patches where a coarser noise is high. `uv` in texels, `seed`
// shifts the lattice (in cells) so each fibre layer differs. Period: PERIOD texels.
fn fibres(uv: vec2<f32>, cell: f32, seed: vec2<f32>) -> f32 {
    let n = value_noise(uv / cell + seed, vec2<i32>(i32(PERIOD / cell)));
    let line = 1.0 - smoothstep(0.0, 0.035, abs(n - 0.5));
    let patches = smoothstep(0.45, 0.8, value_noise(uv / 64.0 + seed.yx, vec2<i32>(i32(PERIOD / 64.0))));
    return line * patches;
}

// Linear grey level of the procedural paper at texel `t` (period PERIOD on both axes):
// a light base, soft blotches, fine tooth and two layers of fibres.
fn grain(t: vec2<i32>) -> f32 {
    let period = i32(PERIOD);
    let uv = vec2<f32>(wrap(t, vec2<i32>(period)));
    let tooth = value_noise(uv / 2.0, vec2<i32>(period / 2)) - 0.5;
    let speckle = value_noise(uv, vec2<i32>(period)) - 0.5;
    let blotch = value_noise(uv / 32.0, vec2<i32>(period / 32)) + value_noise(uv / 64.0 + 0.5, vec2<i32>(period / 64)) - 1.0;
    let fibre = max(fibres(uv, 16.0, vec2<f32>(0.0)), 0.7 * fibres(uv, 8.0, vec2<f32>(3.7, 1.3)));
    return clamp(0.8 + 0.1 * tooth + 0.06 * speckle + 0.08 * blotch - 0.12 * fibre, 0.0, 1.0);
}

// One period of the grain, texel by texel (rendered once into a 512² target).
@fragment
fn fs_grain(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(grain(pixel_of(in.clip)), 0.0, 0.0, 1.0);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    return apply(params, p, textureLoad(color_in, p, 0), textureLoad(mask_in, p, 0), paper_texture).color;
}
