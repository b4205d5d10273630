// inkgraph runtime shader (no node kind): `render --check-finite`. Counts the texels of
// a pass's float output that are NaN or ±Inf (all exponent bits set) and keeps the
// smallest row-major index of one, so only eight bytes per checked texture are read
// back: the count and the first bad pixel.
@group(0) @binding(0) var written: texture_2d<f32>;
@group(0) @binding(1) var<storage, read_write> found: array<atomic<u32>, 2>;

fn non_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}

@compute @workgroup_size(8, 8)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(written);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let v = textureLoad(written, vec2<i32>(id.xy), 0);
    if non_finite(v.x) || non_finite(v.y) || non_finite(v.z) || non_finite(v.w) {
        atomicAdd(&found[0], 1u);
        atomicMin(&found[1], id.y * size.x + id.x);
    }
}
