// inkgraph pointwise module of `paper` (its pass is shaders/paper.wgsl, or a fused pass):
// the mix of paper §3.3. Model pixels mix(c, c·paper, opacity), background
// mix(c, paper, opacity), blended by coverage; the paper is a luminance texture (an
// image, or the procedural grain baked once) tiled at `scale` screen pixels per texel.
#define_import_path inkgraph::pointwise::paper
#import inkgraph::noise::wrap_whole
#import inkgraph::safe::store_color

struct Params {
    opacity: f32,
    // Screen pixels per paper texel.
    scale: f32,
    _pad: vec2<f32>,
}

// One field per output socket.
struct Out {
    color: vec4<f32>,
}

fn paper_at(params: Params, p: vec2<i32>, paper_texture: texture_2d<f32>) -> f32 {
    // The texel wrapped in floats (an i32 remainder cost the fused pass about a tenth of
    // a millisecond more): at most 16384 / 0.25 texels, far inside `wrap_whole`'s range.
    let t = floor(vec2<f32>(p) / params.scale);
    let size = vec2<f32>(textureDimensions(paper_texture));
    return textureLoad(paper_texture, vec2<i32>(wrap_whole(t, size)), 0).r;
}

fn apply(params: Params, pixel: vec2<i32>, c: vec4<f32>, mask: vec4<f32>, paper_texture: texture_2d<f32>) -> Out {
    let coverage = clamp(mask.r, 0.0, 1.0);
    let paper = paper_at(params, pixel, paper_texture);
    let opacity = params.opacity;
    let on_model = mix(c.rgb, c.rgb * paper, opacity);
    // At opacity 1 the paper itself: mix may be lowered to c + t·(paper − c), which is
    // not exactly the paper, and the background would depend on `c` in its last bit.
    let on_background = select(mix(c.rgb, vec3<f32>(paper), opacity), vec3<f32>(paper), opacity >= 1.0);
    // Alpha is coverage, in [0, 1]; clamped so that at opacity 1 it is 1 whatever `c`
    // (`KindHints::ignores_input`).
    return Out(store_color(vec4<f32>(mix(on_background, on_model, coverage), max(clamp(c.a, 0.0, 1.0), opacity))));
}
