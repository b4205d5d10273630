// inkgraph shared module: the full-screen triangle every image-space pass draws, and
// texel loads clamped to the frame (so 3x3 kernels need no bounds checks of their own).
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
