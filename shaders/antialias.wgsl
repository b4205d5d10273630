// inkgraph node `antialias`: silhouette anti-aliasing from geometric coverage.
// `vs_coverage`/`fs_coverage` draw the model into a 4× multisampled target the hardware
// resolves to each pixel's covered fraction; `fs_mark` marks (depth 0 over a clear of 1)
// the pixels where it is neither 0 nor 1; `fs_main`, drawn at depth 0.5 under a `Greater`
// test, runs on those alone and mixes each with its neighbour across the silhouette by
// that fraction.
#import inkgraph::frame::{ModelVertex, model_vertex}
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped}

struct Params {
    // Nothing to set: the mode bypasses the node.
    _pad: vec4<f32>,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var color_in: texture_2d<f32>;
// The resolved coverage: the mean of the 4 samples.
@group(2) @binding(0) var coverage: texture_2d<f32>;
// The model drawn at one sample a pixel: the G-buffer's own, at the pixel's centre.
@group(2) @binding(1) var centre: texture_2d<f32>;

@vertex
fn vs_coverage(@location(0) position: vec3<f32>) -> ModelVertex {
    return model_vertex(position);
}

@fragment
fn fs_coverage() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0);
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// The full-screen triangle at depth 0.5: `Greater` than the marks (0) only where marked.
@vertex
fn vs_marked(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    var out = fullscreen_vertex(index);
    out.clip.z = 0.5;
    return out;
}

// The model's share of the pixel at 5 samples: the 4 of the coverage draw and the centre.
fn covered_at(p: vec2<i32>) -> f32 {
    return (4.0 * textureLoad(coverage, p, 0).r + textureLoad(centre, p, 0).r) / 5.0;
}

// Writes the triangle's depth (0) where the model covers part of the pixel; discards
// elsewhere, leaving the clear (1).
@fragment
fn fs_mark(in: FullscreenVertex) {
    let c = covered_at(pixel_of(in.clip));
    if c <= 0.0 || c >= 1.0 {
        discard;
    }
}

fn inside_at(p: vec2<i32>) -> bool {
    return load_clamped(centre, p).r > 0.5;
}

// The 8 neighbours, the 4 sharing a side first.
const NEIGHBOURS = array<vec2<i32>, 8>(
    vec2<i32>(1, 0), vec2<i32>(-1, 0), vec2<i32>(0, 1), vec2<i32>(0, -1),
    vec2<i32>(1, 1), vec2<i32>(-1, 1), vec2<i32>(1, -1), vec2<i32>(-1, -1),
);

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let own = textureLoad(color_in, p, 0);
    let inside = inside_at(p);
    let covered = covered_at(p);
    // The neighbour across the silhouette that lies most on its own side (least covered
    // for a background one, most for a model one); one sharing a side before a corner.
    var best = -1;
    var best_score = -1.0;
    for (var i = 0; i < 8; i++) {
        let q = p + NEIGHBOURS[i];
        if inside_at(q) == inside {
            continue;
        }
        let c = load_clamped(coverage, q).r;
        let score = select(c, 1.0 - c, inside) + select(0.0, 2.0, i < 4);
        if score > best_score {
            best_score = score;
            best = i;
        }
    }
    if best < 0 {
        return own;
    }
    let other = load_clamped(color_in, p + NEIGHBOURS[best]);
    if inside {
        return mix(other, own, covered);
    }
    return mix(own, other, covered);
}
