// inkgraph pointwise module of `ink` (the pass is shaders/ink.wgsl, or a fused pass): a
// mask drawn over a colour in one line colour, mix(c, line_color, mask · opacity);
// coverage becomes at least the ink's.
#define_import_path inkgraph::pointwise::ink
#import inkgraph::safe::store_color

struct Params {
    // rgb: line colour (linear), a: opacity.
    line: vec4<f32>,
}

// One field per output socket.
struct Out {
    color: vec4<f32>,
}

fn apply(params: Params, pixel: vec2<i32>, c: vec4<f32>, mask: vec4<f32>) -> Out {
    var out: Out;
    let k = clamp(mask.r, 0.0, 1.0) * params.line.a;
    out.color = store_color(vec4<f32>(mix(c.rgb, params.line.rgb, k), max(c.a, k)));
    return out;
}
