// inkgraph node `outline_tangent`: tangent-plane outline (paper §3.2). For each
// 4-neighbour q, the distance |dot(P − Q, N_q)| of this pixel's position from q's tangent
// plane, in pixel widths at P's depth; ink where the largest exceeds `threshold`, or
// where the normals of this pixel and a neighbour differ by more than the crease angle
// (the distance alone leaves shallow creases dotted: across the edge, a neighbour one
// pixel away lies less than the threshold off its plane at most positions). A pixel
// whose coverage differs from a neighbour's (model next to background) is ink. The
// `*_from_depth` entries read the scene's linear depth in place of its positions and
// rebuild each (`KindHints::rebuilds_position`): the scene then stores 16 B/px less. The
// `*_gathered` entries (composed where the adapter gathers: `GATHERS`) read the five
// depths, or the 3×3 ink, with gathers (neighbours one pixel apart: not supersampled).
#import inkgraph::frame::{frame, pixel_footprint}
#import inkgraph::rebuild::position_from_depth
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped, marked_ink}
#ifdef GATHERS
#import inkgraph::fullscreen::{gather_3x3, gather_cross}
#endif
#import inkgraph::safe::safe_div

struct Params {
    // In pixel widths.
    threshold: f32,
    // 0 both sides, 1 the model's, 2 inside: the two model pixels nearest the background.
    silhouette_side: f32,
    // 0: hard.
    softness: f32,
    // -1: off.
    cos_crease_angle: f32,
    // The least ink count in the 7×7 window of the despeckle pass, 0 off.
    despeckle: f32,
    _pad_a: f32,
    _pad_b: f32,
    _pad_c: f32,
}

@group(1) @binding(0) var<uniform> params: Params;
// View-space positions (w = coverage), or with `from_depth` the linear view depth.
@group(1) @binding(1) var position_in: texture_2d<f32>;
@group(1) @binding(2) var normal_in: texture_2d<f32>;
// The interpolated (shading) normals, or a neutral 1×1 texture where that input is open.
@group(1) @binding(3) var shading_in: texture_2d<f32>;
// The scene's material ids, or a neutral 1×1 texture where that input is open.
@group(1) @binding(4) var material_in: texture_2d<f32>;
@group(1) @binding(5) var nearest: sampler;
// The first pass's ink, read by `fs_despeckle`.
@group(2) @binding(0) var raw_in: texture_2d<f32>;

// Within this many thresholds of a neighbour's plane, a smoothly shaded neighbour is the
// same surface (a facet edge), not an occlusion.
const SAME_SURFACE: f32 = 4.0;

// The pixel and its 4-neighbours, in the order `gather_cross` returns them.
const CROSS = array<vec2<i32>, 5>(vec2<i32>(0), vec2<i32>(1, 0), vec2<i32>(-1, 0), vec2<i32>(0, 1), vec2<i32>(0, -1));

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

// The same triangle at depth 0.5: `fs_despeckle_near` tests it `Greater` against the
// marks (0 at ink, 1 elsewhere), so it runs on ink pixels only, and moves each pixel it
// decides to 0.5, off the `Equal 0` test `fs_despeckle` then runs under.
@vertex
fn vs_decided(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    var out = fullscreen_vertex(index);
    out.clip.z = 0.5;
    return out;
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(outline_at(pixel_of(in.clip), false, false), 0.0, 0.0, 1.0);
}

@fragment
fn fs_main_from_depth(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(outline_at(pixel_of(in.clip), true, false), 0.0, 0.0, 1.0);
}

#ifdef GATHERS
@fragment
fn fs_main_from_depth_gathered(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(outline_at(pixel_of(in.clip), true, true), 0.0, 0.0, 1.0);
}
#endif

// The same where there is ink; elsewhere discarded, so the pass leaves the clear (0) and
// writes no depth: the pixels it marks are the only ones `fs_despeckle` runs on.
@fragment
fn fs_marked(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return marked_ink(outline_at(pixel_of(in.clip), false, false));
}

@fragment
fn fs_marked_from_depth(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return marked_ink(outline_at(pixel_of(in.clip), true, false));
}

#ifdef GATHERS
@fragment
fn fs_marked_from_depth_gathered(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return marked_ink(outline_at(pixel_of(in.clip), true, true));
}
#endif

// The positions at pixel `p` and at its 4-neighbours `step` pixels away (+x, −x, +y,
// −y), each clamped to the frame like every load: stored, or rebuilt from the depth
// stored there, those five depths loaded or (`gathered`, step 1) gathered. The flags are
// constants at each entry point, so the compiler keeps one path.
fn cross_positions(p: vec2<i32>, step: i32, from_depth: bool, gathered: bool) -> array<vec4<f32>, 5> {
    let last = vec2<i32>(textureDimensions(position_in)) - 1;
    var positions: array<vec4<f32>, 5>;
#ifdef GATHERS
    if gathered {
        let depths = gather_cross(position_in, nearest, p);
        for (var i = 0; i < 5; i++) {
            positions[i] = position_from_depth(clamp(p + CROSS[i], vec2<i32>(0), last), depths[i]);
        }
        return positions;
    }
#endif
    for (var i = 0; i < 5; i++) {
        let q = clamp(p + CROSS[i] * step, vec2<i32>(0), last);
        let texel = textureLoad(position_in, q, 0);
        if from_depth {
            positions[i] = position_from_depth(q, texel.r);
        } else {
            positions[i] = texel;
        }
    }
    return positions;
}

// Whether the model covers pixel `q` (clamped to the frame): the position's w, or the
// depth short of the far plane's.
fn covered_at(q: vec2<i32>, from_depth: bool) -> bool {
    let texel = load_clamped(position_in, q);
    if from_depth {
        return bitcast<u32>(texel.r) != bitcast<u32>(frame.depth_range.y);
    }
    return texel.w > 0.5;
}

fn outline_at(p: vec2<i32>, from_depth: bool, gathered: bool) -> f32 {
    // Supersampled k×: neighbours one output pixel (k frame pixels) away, distances in
    // output pixel widths, so the line stays 2 output pixels wide.
    let step = i32(max(frame.supersample.x, 1.0));
    let positions = cross_positions(p, step, from_depth, gathered);
    let here = positions[0];
    let covered = here.w > 0.5;
    // Normals are used as stored: only the scene makes them, unit length (to half-float
    // precision) on the model, 0 off it, where no test reads them. Normalizing the five
    // again cost about a tenth of the pass.
    let normal_here = load_clamped(normal_in, p).xyz;
    // Neighbouring pixels on a surface seen at a grazing angle are 1/cos apart on it, so
    // the distance test is measured against that span (else curved surfaces near the
    // silhouette fire at scattered pixels); creases are the crease-angle test's.
    let slope = 1.0 / max(abs(normal_here.z), 0.25);
    let footprint = pixel_footprint(-here.z) * f32(step) * slope;
    var distance = 0.0;
    var silhouette = false;
    var creased = false;
    // With the shading normals connected, they decide what is smooth: where the model's
    // author smoothed two facets (their shading normals agree within the crease angle),
    // the facets' own angle is no crease, and a neighbour lying a few thresholds off the
    // other facet's plane is the same surface, not a line; an occlusion lies farther.
    let shaded = textureDimensions(shading_in).x > 1u;
    let shading_here = load_clamped(shading_in, p).xyz;
    // Where two materials meet on the model (ids differ by a step, 1/255), a line.
    let material_here = load_clamped(material_in, p).r;
    var border = false;
    let same_surface = SAME_SURFACE * params.threshold * footprint;
    for (var i = 1; i < 5; i++) {
        let q = p + CROSS[i] * step;
        let there = positions[i];
        if (there.w > 0.5) != covered {
            silhouette = true;
        } else if covered {
            let n = load_clamped(normal_in, q).xyz;
            let off_plane = abs(dot(here.xyz - there.xyz, n));
            var turned = dot(n, normal_here) < params.cos_crease_angle;
            var counted = off_plane;
            if shaded {
                turned = dot(load_clamped(shading_in, q).xyz, shading_here) < params.cos_crease_angle;
                counted = select(off_plane, 0.0, !turned && off_plane < same_surface);
            }
            distance = max(distance, counted);
            creased = creased || turned;
            border = border || abs(load_clamped(material_in, q).r - material_here) > 0.5 / 255.0;
        }
    }
    // `inside`: a model pixel two pixels from the background is silhouette too.
    if covered && !silhouette && params.silhouette_side > 1.5 {
        for (var i = 1; i < 5; i++) {
            silhouette = silhouette || !covered_at(p + CROSS[i] * 2 * step, from_depth);
        }
    }
    let outline = silhouette && (covered || params.silhouette_side < 0.5);
    let x = safe_div(distance, footprint, 1e-30);
    let t = params.threshold;
    let soft = params.softness;
    var crease = select(0.0, 1.0, x > t);
    if soft > 0.0 {
        crease = smoothstep(t * (1.0 - soft), t * (1.0 + soft), x);
    }
    let edge = select(0.0, 1.0, outline || creased || border);
    return max(edge, crease);
}

// `fs_despeckle` decided from the 3×3 neighbourhood where that is enough, with 9 loads
// instead of 49: a pixel with at least `despeckle.x` inked neighbours lies in a piece
// larger than that (the search's first step reaches them all), one with none in a piece
// of one; either way the search's answer. The rest (1 to `despeckle.x` − 1 neighbours,
// a few dozen pixels of a frame's thousands) are discarded, for the search. Pixels of
// ink 0.5 or less are never searched and pass unchanged, as there.
@fragment
fn fs_despeckle_near(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let step = i32(max(frame.supersample.x, 1.0));
    var texels: array<f32, 9>;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            texels[(dy + 1) * 3 + dx + 1] = load_clamped(raw_in, p + vec2<i32>(dx, dy) * step).r;
        }
    }
    return decided_near(texels);
}

#ifdef GATHERS
@fragment
fn fs_despeckle_near_gathered(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return decided_near(gather_3x3(raw_in, nearest, pixel_of(in.clip)));
}
#endif

// The decision from the 3×3 ink around the pixel (row by row, the pixel at 4).
fn decided_near(texels: array<f32, 9>) -> vec4<f32> {
    let here = texels[4];
    let n = i32(params.despeckle);
    var inked = 0;
    for (var i = 0; i < 9; i++) {
        inked += select(0, 1, i != 4 && texels[i] > 0.5);
    }
    if here > 0.5 && inked > 0 && inked < n {
        discard;
    }
    let kept = here <= 0.5 || inked >= n;
    return vec4<f32>(select(0.0, here, kept), 0.0, 0.0, 1.0);
}

// Specks out: an ink pixel stays unless its 8-connected piece of ink has at most
// `despeckle.x` (≤ 3) pixels. A breadth-first search from the pixel, N steps over the
// (2N + 1)² window as row bitmasks, reaches more than N pixels exactly when the piece has
// more than N: a crease that fires at a few scattered pixels leaves such pieces, a line
// never does. Supersampled k×, the window is sampled every k pixels (output pixels). Run
// on the pixels `fs_marked` inked only: the rest keep the clear (no ink).
@fragment
fn fs_despeckle(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let here = load_clamped(raw_in, p).r;
    let n = i32(params.despeckle);
    if here <= 0.5 || n <= 0 {
        return vec4<f32>(here, 0.0, 0.0, 1.0);
    }
    let step = i32(max(frame.supersample.x, 1.0));
    // Row r, bit c: ink at (c − 3, r − 3) from p.
    var ink: array<u32, 7>;
    for (var r = 0; r < 7; r++) {
        var row = 0u;
        for (var c = 0; c < 7; c++) {
            let q = p + vec2<i32>(c - 3, r - 3) * step;
            row |= select(0u, 1u << u32(c), load_clamped(raw_in, q).r > 0.5);
        }
        ink[r] = row;
    }
    var reach: array<u32, 7>;
    reach[3] = 1u << 3u;
    for (var s = 0; s < n; s++) {
        var grown: array<u32, 7>;
        for (var r = 0; r < 7; r++) {
            var m = reach[r];
            if r > 0 {
                m |= reach[r - 1];
            }
            if r < 6 {
                m |= reach[r + 1];
            }
            grown[r] = (m | (m << 1u) | (m >> 1u)) & ink[r];
        }
        reach = grown;
    }
    var count = 0u;
    for (var r = 0; r < 7; r++) {
        count += countOneBits(reach[r]);
    }
    return vec4<f32>(select(0.0, here, count > u32(n)), 0.0, 0.0, 1.0);
}
