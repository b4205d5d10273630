// inkgraph shared module: how light terms and albedo combine into a colour (paper §2).
// Lighting writes the terms; cel quantize changes them; tone map and lighting itself
// combine them here, so the combination rule lives in one place.
#define_import_path inkgraph::shading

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
