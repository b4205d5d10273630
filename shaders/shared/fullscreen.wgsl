// inkgraph shared module: the full-screen triangle every image-space pass draws, and
// texel loads clamped to the frame (so 3x3 kernels need no bounds checks of their own),
// one at a time or gathered four at a time.
#define_import_path inkgraph::fullscreen

struct FullscreenVertex {
    // Invariant: a pass may test `Equal` against the depth (0) an earlier one wrote.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

// One triangle covering the viewport: vertices (-1,-1), (3,-1), (-1,3).
fn fullscreen_vertex(index: u32) -> FullscreenVertex {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: FullscreenVertex;
    out.clip = vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
    out.uv = vec2<f32>(uv.x, 1.0 - uv.y);
    return out;
}

// Integer pixel of a fragment position.
fn pixel_of(position: vec4<f32>) -> vec2<i32> {
    return vec2<i32>(floor(position.xy));
}

// textureLoad with the coordinate clamped to the texture (edge pixels repeat).
fn load_clamped(t: texture_2d<f32>, p: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(t));
    return textureLoad(t, clamp(p, vec2<i32>(0), size - 1), 0);
}

// A mask pass's output where it inks, discarded elsewhere: drawn with a depth attachment
// written where it passes, it marks the inked pixels only (`KindHints::marks`), which a
// later draw can then test; the rest keep the clear (0).
fn marked_ink(ink: f32) -> vec4<f32> {
    if ink <= 0.0 {
        discard;
    }
    return vec4<f32>(ink, 0.0, 0.0, 1.0);
}

// Gathers read the red channel of a 2×2 quad in one instruction: on lavapipe one costs
// less than two loads. GLSL ES 3.0 has none, so kinds import these under `#ifdef
// GATHERS`, defined where the adapter gathers (`Gpu::gathers`).
// `nearest` is the runtime's nearest-texel sampler clamped to the edge
// (`SamplerSpec::NEAREST_CLAMP`), so edge texels repeat exactly as in `load_clamped`.
// The quad gathered at the texel corner `c` is columns c.x − 1, c.x and rows c.y − 1,
// c.y: x (c.x − 1, c.y), y (c.x, c.y), z (c.x, c.y − 1), w (c.x − 1, c.y − 1). The
// corner lies half-way between texel centres, so no rounding of the coordinate can move
// the quad.
fn gather_quad(t: texture_2d<f32>, nearest: sampler, c: vec2<i32>) -> vec4<f32> {
    return textureGather(0, t, nearest, vec2<f32>(c) / vec2<f32>(textureDimensions(t)));
}

// The red channel of the 3×3 texels around `p`, row by row from (−1, −1): four gathers
// instead of nine loads.
fn gather_3x3(t: texture_2d<f32>, nearest: sampler, p: vec2<i32>) -> array<f32, 9> {
    let a = gather_quad(t, nearest, p);
    let b = gather_quad(t, nearest, p + vec2<i32>(1, 0));
    let c = gather_quad(t, nearest, p + vec2<i32>(0, 1));
    let d = gather_quad(t, nearest, p + vec2<i32>(1, 1));
    return array<f32, 9>(a.w, a.z, b.z, a.x, a.y, b.y, c.x, c.y, d.y);
}

// The red channel at `p` and at its 4-neighbours (+x, −x, +y, −y): two gathers instead
// of five loads.
fn gather_cross(t: texture_2d<f32>, nearest: sampler, p: vec2<i32>) -> array<f32, 5> {
    let a = gather_quad(t, nearest, p);
    let d = gather_quad(t, nearest, p + vec2<i32>(1, 1));
    return array<f32, 5>(a.y, d.z, a.x, d.x, a.z);
}
