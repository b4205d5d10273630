// inkgraph shared module: the per-frame uniforms every pass sees at group 0.
// Mirrored by `runtime::frame::FrameUniforms` (#[repr(C)], bytemuck); keep them in step.
#define_import_path inkgraph::frame

#import inkgraph::safe::safe_div
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex}

struct Frame {
    view_from_world: mat4x4<f32>,
    clip_from_view: mat4x4<f32>,
    view_from_clip: mat4x4<f32>,
    world_from_model: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>,
    // View → light clip space (light_clip_from_world · world_from_view, composed on the CPU).
    light_clip_from_view: mat4x4<f32>,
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
    // x: frame pixels per output pixel (the supersampling factor; 1 without).
    supersample: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;

// A model-space point in view space: the G-buffer's vertex transform. Passes that draw
// the model again to cover exactly the G-buffer's pixels (`vs_model_depth`) use the same
// function, so they rasterize the same pixels.
fn view_from_model_point(p: vec3<f32>) -> vec4<f32> {
    let view_from_model = frame.view_from_world * frame.world_from_model;
    return view_from_model * vec4<f32>(p, 1.0);
}

// The vertex stage of a pass that draws the model to shade only its pixels
// (`PassContext::model_depth`): the layout of `fullscreen::FullscreenVertex`, with an
// invariant position, since its depth pass and its `Equal`-tested draw must agree.
struct ModelVertex {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

fn model_vertex(p: vec3<f32>) -> ModelVertex {
    var out: ModelVertex;
    out.clip = frame.clip_from_view * view_from_model_point(p);
    return out;
}

// The full-screen triangle at the depth the model's depth is cleared to (1, or 0 with
// reversed z): tested `NotEqual` against that depth it reaches exactly the pixels the
// model covers, without drawing the mesh again (a covered pass that reads every
// G-buffer value from textures, `PassContext::draw_cover`).
fn model_pixels_vertex(index: u32) -> FullscreenVertex {
    var out = fullscreen_vertex(index);
    out.clip.z = select(1.0, 0.0, frame.depth_range.w > 0.5);
    return out;
}

// World-space size of one pixel at linear view depth `depth`: the height of the view
// volume there divided by the frame height (orthographic: the same at every depth;
// perspective: proportional to depth). Dividing a world distance by it gives pixels, so
// thresholds written in pixels hold for any model scale and camera distance.
fn pixel_footprint(depth: f32) -> f32 {
    let focal = abs(frame.clip_from_view[1][1]);
    let extent = select(2.0 * max(depth, 0.0), 2.0, frame.depth_range.z > 0.5);
    return safe_div(extent, focal * frame.size.y, 1e-30);
}

// Where pixel `p` at linear view depth `depth` is in a screen-space pattern that follows
// the model: the pixel's centre in pixels with y up (like the view), moved back by the
// model's view-space translation in pixels at that depth, the paper's trans / depth
// made exact for either projection (`hatch`, `tam_hatch`'s screen_shift). The footprint
// is proportional to depth in perspective, so safe_div guards depth → 0.
fn shifted_pattern_point(p: vec2<i32>, depth: f32) -> vec2<f32> {
    let footprint = pixel_footprint(depth);
    let shift = vec2<f32>(safe_div(frame.translation.x, footprint, 1e-30), safe_div(frame.translation.y, footprint, 1e-30));
    let centre = vec2<f32>(p) + 0.5;
    return vec2<f32>(centre.x, -centre.y) - shift;
}
