// inkgraph shared module: numerically safe helpers. Every node uses these instead of the
// raw builtins where an input can be zero, huge or non-finite, so no pass writes NaN/Inf.
#define_import_path inkgraph::safe

// Largest finite value of the f16 targets (Rgba16Float): larger values would store Inf.
const HALF_MAX: f32 = 65504.0;

// True when `x` is neither NaN nor ±Inf (bit test: comparisons on NaN may be folded away).
fn is_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn finite_or(x: f32, fallback: f32) -> f32 {
    return select(fallback, x, is_finite(x));
}

// A colour safe to store in a half-float target: non-finite channels become 0, the rest
// are clamped to ±HALF_MAX.
fn store_color(c: vec4<f32>) -> vec4<f32> {
    return clamp(
        vec4<f32>(finite_or(c.x, 0.0), finite_or(c.y, 0.0), finite_or(c.z, 0.0), finite_or(c.w, 0.0)),
        vec4<f32>(-HALF_MAX),
        vec4<f32>(HALF_MAX),
    );
}

// normalize() that returns `fallback` for zero-length, tiny, huge or non-finite vectors.
// The vector is scaled by its largest component first so dot(v, v) cannot overflow.
fn safe_normalize(v: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    // Each component is tested: max() with a NaN operand may return the other one, so
    // a finite maximum does not prove a finite vector.
    let m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    if !(is_finite(v.x) && is_finite(v.y) && is_finite(v.z)) || m < 1e-30 {
        return fallback;
    }
    let s = v / m;
    return s * inverseSqrt(dot(s, s));
}

// pow(base, exponent) for base >= 0, defined everywhere: x^0 = 1 (also 0^0), 0^e = 0 for
// e > 0, negative bases clamp to 0, and the result is clamped to HALF_MAX.
fn safe_pow(base: f32, exponent: f32) -> f32 {
    if exponent <= 0.0 {
        return 1.0;
    }
    if !(base > 0.0) {
        return 0.0;
    }
    return min(exp2(min(exponent * log2(base), 15.9)), HALF_MAX);
}

// a / b with |b| kept at least `min_abs` (sign kept; b = 0 counts as positive).
fn safe_div(a: f32, b: f32, min_abs: f32) -> f32 {
    let s = select(1.0, -1.0, b < 0.0);
    return a / (s * max(abs(b), min_abs));
}
