// inkgraph runtime shader (no node kind): a socket's texture as an image a person sees,
// into an Rgba8Unorm texture the editor shows as it is (an egui native texture, no CPU
// copy). The values match `Image::to_rgb8` (what `render` writes to PNG): colours and
// masks as stored (already display-encoded after `gamma`), clamped; normals mapped from
// [-1, 1]; depth and positions divided by the far plane (the PNG divides by the largest
// value instead: a preview has no reduction pass). egui samples native textures as
// display-encoded bytes (Rgba8Unorm, not sRGB), so the value is written as it is.
#import inkgraph::frame::frame
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}

struct Params {
    // x: 0 colour or mask, 1 normal, 2 depth or position; yzw: unused.
    mode: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var shown: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(shown));
    let p = clamp(pixel_of(in.clip), vec2<i32>(0), size - 1);
    let v = textureLoad(shown, p, 0);
    var c = v.rgb;
    // Single-channel textures read as (r, 0, 0, 1): show them grey.
    if params.mode.y > 0.5 {
        c = vec3<f32>(v.r);
    }
    if params.mode.x > 1.5 {
        c = abs(c) / max(frame.depth_range.y, 1e-30);
    } else if params.mode.x > 0.5 {
        c = c * 0.5 + 0.5;
    }
    // NaN-safe clamp: max/min with a NaN operand may return either.
    c = select(vec3<f32>(0.0), clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)), c == c);
    return vec4<f32>(c, 1.0);
}
