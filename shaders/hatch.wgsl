// inkgraph node `hatch`: pencil strokes (paper §3.4). Parallel lines where the diffuse
// term is below the shadow threshold, a lighter second set where it lies between the two
// thresholds. Against the shower-door effect the pattern is shifted by the model's
// view-space translation over the pixel footprint at the pixel's depth — the paper's
// trans / linearDepth · 0.5, made exact in pixels for either projection.
#import inkgraph::frame::{frame, pixel_footprint}
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
#import inkgraph::noise::value_noise
#import inkgraph::safe::safe_div

struct Params {
    // angle (radians), spacing (px), width (px), threshold: shadow strokes, then sketch.
    shadow: vec4<f32>,
    sketch: vec4<f32>,
    // x: sketch ink, y: wobble (px), zw: unused.
    look: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var terms_in: texture_2d<f32>;
@group(1) @binding(2) var depth_in: texture_2d<f32>;
@group(1) @binding(3) var mask_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// Coverage of a set of parallel strokes at pattern point `q` (pixels, y up).
fn strokes(q: vec2<f32>, lines: vec4<f32>) -> f32 {
    let along_dir = vec2<f32>(cos(lines.x), sin(lines.x));
    let across_dir = vec2<f32>(-along_dir.y, along_dir.x);
    let spacing = max(lines.y, 1e-3);
    var across = dot(q, across_dir);
    let along = dot(q, along_dir);
    // Each stroke wanders on its own: noise along the stroke, one noise row per stroke.
    let stroke = floor(across / spacing + 0.5);
    let wander = value_noise(vec2<f32>(along / (24.0 * frame.supersample.x), stroke * 7.0), vec2<i32>(1 << 20)) - 0.5;
    across += 2.0 * params.look.y * wander;
    let distance = abs(fract(across / spacing + 0.5) - 0.5) * spacing;
    return clamp(lines.z * 0.5 + 0.5 - distance, 0.0, 1.0);
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    if textureLoad(mask_in, p, 0).r < 0.5 {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let diffuse = textureLoad(terms_in, p, 0).x;
    let depth = textureLoad(depth_in, p, 0).r;
    // The model's view-space translation in pixels at this depth; the footprint is
    // proportional to depth in perspective, so safe_div guards depth → 0.
    let footprint = pixel_footprint(depth);
    let shift = vec2<f32>(safe_div(frame.translation.x, footprint, 1e-30), safe_div(frame.translation.y, footprint, 1e-30));
    // Pattern coordinates: pixels with y up, like the view, moved back by the shift.
    let centre = vec2<f32>(p) + 0.5;
    let q = vec2<f32>(centre.x, -centre.y) - shift;
    var ink = 0.0;
    if diffuse < params.shadow.w {
        ink = strokes(q, params.shadow);
    } else if diffuse <= params.sketch.w {
        ink = strokes(q, params.sketch) * params.look.x;
    }
    return vec4<f32>(ink, 0.0, 0.0, 1.0);
}
