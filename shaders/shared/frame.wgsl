// inkgraph shared module: the per-frame uniforms every pass sees at group 0.
// Mirrored by `runtime::frame::FrameUniforms` (#[repr(C)], bytemuck); keep them in step.
#define_import_path inkgraph::frame

struct Frame {
    view_from_world: mat4x4<f32>,
    clip_from_view: mat4x4<f32>,
    view_from_clip: mat4x4<f32>,
    world_from_model: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>,
    // xyz: unit vector from the surface toward the light, in view space.
    light_dir_view: vec4<f32>,
    // rgb: linear light colour (intensity folded in).
    light_color: vec4<f32>,
    // width, height, 1 / width, 1 / height of the frame in pixels.
    size: vec4<f32>,
    // near, far, orthographic (0 or 1), reversed_z (0 or 1).
    depth_range: vec4<f32>,
    // xy: the model's translation in view space, for shifting screen-space patterns.
    translation: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
