// inkgraph pointwise module of `hatch` (the pass is shaders/hatch.wgsl, or a fused
// pass): pencil strokes (paper §3.4). Parallel lines where the diffuse term is below the
// shadow threshold, a lighter second set where it lies between the two thresholds.
// Against the shower-door effect the pattern is shifted by the model's view-space
// translation over the pixel footprint at the pixel's depth — the paper's
// trans / linearDepth · 0.5, made exact in pixels for either projection. Pointwise: the
// stroke pattern depends on the pixel's position, not on its neighbours.
#define_import_path inkgraph::pointwise::hatch
#import inkgraph::frame::{frame, pixel_footprint}
#import inkgraph::noise::row_noise
#import inkgraph::safe::safe_div

struct Params {
    // angle (radians), spacing (px), width (px), threshold: shadow strokes, then sketch.
    shadow: vec4<f32>,
    sketch: vec4<f32>,
    // x: sketch ink, y: wobble (px), zw: unused.
    look: vec4<f32>,
}

// One field per output socket.
struct Out {
    ink: vec4<f32>,
}

// Coverage of a set of parallel strokes at pattern point `q` (pixels, y up).
fn strokes(q: vec2<f32>, lines: vec4<f32>, wobble: f32) -> f32 {
    let along_dir = vec2<f32>(cos(lines.x), sin(lines.x));
    let across_dir = vec2<f32>(-along_dir.y, along_dir.x);
    let spacing = max(lines.y, 1e-3);
    let across = dot(q, across_dir);
    let along = dot(q, along_dir);
    // Each stroke wanders on its own (noise along the stroke, one noise row per stroke),
    // by at most `wobble` px. The wander comes first and the stroke is picked after it:
    // the nearest of the wandered centre lines that can reach this pixel. (Picking the
    // stroke from the unwandered position cut every stroke that wandered past half a
    // spacing.) Each stroke is a continuous curve, so it never breaks.
    //
    // The nearest and its two neighbours always (a constant loop, unrolled: one with the
    // reach as its bound stays a loop, which costs lavapipe about twice as much), then
    // any further ones the wobble can bring this far (none at the defaults). Without
    // wobble the neighbours are never nearer than the nearest, so nothing changes.
    let nearest = floor(across / spacing + 0.5);
    let reach = min(ceil(wobble / spacing), 16.0);
    var distance = 1e30;
    for (var i = -1; i <= 1; i++) {
        distance = min(distance, stroke_distance(nearest + f32(i), across, along, spacing, wobble));
    }
    for (var j = 2.0; j <= reach; j += 1.0) {
        distance = min(distance, stroke_distance(nearest - j, across, along, spacing, wobble));
        distance = min(distance, stroke_distance(nearest + j, across, along, spacing, wobble));
    }
    return clamp(lines.z * 0.5 + 0.5 - distance, 0.0, 1.0);
}

// Distance across the strokes from the point to stroke `k`'s wandered centre line.
fn stroke_distance(k: f32, across: f32, along: f32, spacing: f32, wobble: f32) -> f32 {
    let wander = row_noise(along / (24.0 * frame.supersample.x), k * 7.0, 20u) - 0.5;
    let centre = k * spacing - 2.0 * wobble * wander;
    return abs(across - centre);
}

fn apply(params: Params, p: vec2<i32>, terms: vec4<f32>, depth_texel: vec4<f32>, mask: vec4<f32>) -> Out {
    var out: Out;
    if mask.r < 0.5 {
        out.ink = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        return out;
    }
    let diffuse = terms.x;
    let depth = depth_texel.r;
    // The model's view-space translation in pixels at this depth; the footprint is
    // proportional to depth in perspective, so safe_div guards depth → 0.
    let footprint = pixel_footprint(depth);
    let shift = vec2<f32>(safe_div(frame.translation.x, footprint, 1e-30), safe_div(frame.translation.y, footprint, 1e-30));
    // Pattern coordinates: pixels with y up, like the view, moved back by the shift.
    let centre = vec2<f32>(p) + 0.5;
    let q = vec2<f32>(centre.x, -centre.y) - shift;
    // One set of strokes per pixel, its parameters chosen first: a branch per set would
    // cost both on lavapipe, which runs every side of a branch.
    let in_shadow = diffuse < params.shadow.w;
    let lines = select(params.sketch, params.shadow, in_shadow);
    let weight = select(select(0.0, params.look.x, diffuse <= params.sketch.w), 1.0, in_shadow);
    let ink = strokes(q, lines, params.look.y) * weight;
    out.ink = vec4<f32>(ink, 0.0, 0.0, 1.0);
    return out;
}
