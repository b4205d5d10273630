// The editor window's UI: egui's meshes (points, texture coordinates, premultiplied
// sRGB colours) drawn straight to a non-sRGB surface, so colours stay in gamma space
// as egui blends them. Two fragment entries, chosen per mesh on the CPU: `fs_flat` for
// the meshes that sample only the font atlas's white texel (fills, strokes, frames:
// most of a frame's pixels) and `fs_textured` for text and images. A software
// rasterizer (lavapipe) runs every side of a branch, so the choice is not made here.

struct Screen {
    // The window's size in points.
    size: vec2<f32>,
};

@group(0) @binding(0) var<uniform> screen: Screen;
@group(1) @binding(0) var ui_texture: texture_2d<f32>;
@group(1) @binding(1) var ui_sampler: sampler;

struct Varyings {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(
    @location(0) position: vec2<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) color: u32,
) -> Varyings {
    var out: Varyings;
    out.position = vec4<f32>(
        2.0 * position.x / screen.size.x - 1.0,
        1.0 - 2.0 * position.y / screen.size.y,
        0.0,
        1.0,
    );
    out.uv = uv;
    out.color = unpack4x8unorm(color);
    return out;
}

@fragment
fn fs_flat(in: Varyings) -> @location(0) vec4<f32> {
    return in.color;
}

@fragment
fn fs_textured(in: Varyings) -> @location(0) vec4<f32> {
    return in.color * textureSample(ui_texture, ui_sampler, in.uv);
}
