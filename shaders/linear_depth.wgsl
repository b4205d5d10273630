// inkgraph node `linear_depth`: linear view depth from the raw depth buffer (paper §3.2).
// The paper inverts OpenGL's [-1, 1] depth with 2nf / (f + n − d(f − n)); wgpu's depth is
// [0, 1], orthographic or perspective, optionally reversed-Z, so each convention has its
// own inverse (derived in src/nodes/linear_depth.rs, mirrored there by `linearize`):
//   perspective            z = n / ((1 − d) + d·n/f)
//   perspective, reversed  z = n / (d + (1 − d)·n/f)
//   orthographic           z = n + d(f − n)
//   orthographic, reversed z = n + (1 − d)(f − n)
#import inkgraph::frame::frame
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::safe::safe_div
#import inkgraph::pack::pack_f32

@group(1) @binding(1) var zbuffer_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// Linear view depth of the depth-buffer value `raw` under the frame's camera.
fn linearize(raw: f32) -> f32 {
    let d = clamp(raw, 0.0, 1.0);
    let n = frame.depth_range.x;
    let f = frame.depth_range.y;
    // Weights of the near and far plane: (1 − d, d), swapped when reversed; each is used
    // as stored where it is small, and 1 − d is exact for d ≥ ½, so the planes map back
    // exactly.
    let reversed = frame.depth_range.w > 0.5;
    let near_weight = select(1.0 - d, d, reversed);
    let far_weight = select(d, 1.0 - d, reversed);
    if frame.depth_range.z > 0.5 {
        return n + far_weight * (f - n);
    }
    let ratio = safe_div(n, f, 1e-30);
    let denominator = near_weight + far_weight * ratio;
    // ≥ n/f in exact arithmetic; rounding must not push z past the far plane.
    return safe_div(n, max(denominator, ratio), 1e-30);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let raw = textureLoad(zbuffer_in, pixel_of(in.clip), 0).r;
    return vec4<f32>(linearize(raw), 0.0, 0.0, 1.0);
}

// The same, as the value's bytes, for adapters that cannot render to R32Float (GL): the
// runtime unpacks it into the depth texture.
@fragment
fn fs_packed(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let raw = textureLoad(zbuffer_in, pixel_of(in.clip), 0).r;
    return pack_f32(linearize(raw));
}
