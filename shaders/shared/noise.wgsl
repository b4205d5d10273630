// inkgraph shared module: deterministic hash and tileable value noise, for procedural
// textures (paper grain, pencil wobble). Integer hashing only: the same pixel gives the
// same value on every device and every frame.
#define_import_path inkgraph::noise

// A 2D lattice point → [0, 1) (PCG-style integer mix).
fn hash2(p: vec2<i32>) -> f32 {
    var v = bitcast<u32>(p.x) * 1664525u + bitcast<u32>(p.y) * 2654435769u + 1013904223u;
    v = v ^ (v >> 16u);
    v = v * 2246822519u;
    v = v ^ (v >> 13u);
    v = v * 3266489917u;
    v = v ^ (v >> 16u);
    return f32(v >> 8u) / 16777216.0;
}

// i modulo `period` (period > 0), always in [0, period).
fn wrap(i: vec2<i32>, period: vec2<i32>) -> vec2<i32> {
    return ((i % period) + period) % period;
}

// `wrap` of whole numbers held as floats (|t| + period ≤ 2^24, period ≥ 1), exactly:
// lavapipe divides a vector of integers lane by lane, floats in one instruction. Every
// product and difference here is a whole number within 2^24, so exact, and the
// quotient's floor, where rounding took it one off, is corrected by one step: up for a
// correctly rounded division, either way for one within WGSL's 2.5 ulp.
fn wrap_whole(t: vec2<f32>, period: vec2<f32>) -> vec2<f32> {
    var wrapped = t - period * floor(t / period);
    wrapped = select(wrapped, wrapped - period, wrapped >= period);
    return select(wrapped, wrapped + period, wrapped < vec2<f32>(0.0));
}

// Smooth value noise in [0, 1] at `x` (lattice units), periodic with `period` cells on
// each axis, so a texture built from it tiles when its size is a multiple of the period.
fn value_noise(x: vec2<f32>, period: vec2<i32>) -> f32 {
    let cell = vec2<i32>(floor(x));
    let f = fract(x);
    let u = f * f * (3.0 - 2.0 * f);
    // One wrap, and its neighbour by a compare: an integer remainder has no vector
    // instruction on a CPU adapter (lavapipe runs it lane by lane), and four wraps took
    // sixteen a call.
    let c0 = wrap(cell, period);
    let c1 = select(c0 + 1, vec2<i32>(0), c0 + 1 >= period);
    let a = hash2(c0);
    let b = hash2(vec2<i32>(c1.x, c0.y));
    let c = hash2(vec2<i32>(c0.x, c1.y));
    let d = hash2(c1);
    return mix(mix(a, b, u.x), mix(c, d, u.x), u.y);
}

// `value_noise(vec2<f32>(x, row), vec2<i32>(1 << period_log2))` where `row` is a whole
// number (one noise row per pencil stroke): the same value, bit for bit (at a whole y the
// vertical blend takes the lower row exactly), from two hashes instead of four, wrapped
// by a mask instead of two remainders per axis.
fn row_noise(x: f32, row: f32, period_log2: u32) -> f32 {
    let mask = vec2<i32>((1 << period_log2) - 1);
    let cell = vec2<i32>(floor(vec2<f32>(x, row))) & mask;
    let f = fract(x);
    let u = f * f * (3.0 - 2.0 * f);
    let a = hash2(cell);
    let b = hash2(vec2<i32>((cell.x + 1) & mask.x, cell.y));
    return mix(a, b, u);
}
