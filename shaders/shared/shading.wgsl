// inkgraph shared module: how light terms and albedo combine into a colour (paper §2).
// Lighting writes the terms; cel quantize changes them; tone map and lighting itself
// combine them here, so the combination rule lives in one place.
#define_import_path inkgraph::shading

#import inkgraph::safe::{safe_normalize, safe_pow}

// terms: x = diffuse intensity (n·l × shadow), y = specular intensity ((n·h)^e × shadow ×
// strength), z = rim intensity ((1 − v·n) × strength), w = ambient factor.
// Diffuse + ambient in colour; kept apart so tone mapping can act on it alone.
fn base_light(albedo: vec3<f32>, terms: vec4<f32>, light: vec3<f32>) -> vec3<f32> {
    return albedo * (terms.w + terms.x * light);
}

// Specular (white) plus rim, which the paper multiplies by the diffuse term so shadowed
// areas get no rim.
fn highlight_light(albedo: vec3<f32>, terms: vec4<f32>, light: vec3<f32>) -> vec3<f32> {
    let diffuse = albedo * terms.x * light;
    return terms.y * light + terms.z * diffuse;
}

// Blinn-Phong specular intensity (paper §2): (n·h)^exponent with h the half vector of the
// unit light and view directions; 0 where the light is behind the surface. n, l, v unit.
fn blinn_phong(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, exponent: f32) -> f32 {
    let h = safe_normalize(l + v, n);
    let lit = select(0.0, 1.0, dot(n, l) > 0.0);
    return safe_pow(max(dot(n, h), 0.0), exponent) * lit;
}
