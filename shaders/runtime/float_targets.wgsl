// inkgraph runtime shader (no node kind): turns 32-bit floats that a pass wrote packed
// into an Rgba8Unorm target (`inkgraph::pack`) into the socket's real texture, on
// adapters that cannot render to R32Float / Rgba32Float (GL). Storage writes of those
// formats work there, so a compute pass writes them.
//   cs_r32:      packed value → R32Float (linear depth, the raw depth buffer)
//   cs_position: packed linear view depth → Rgba32Float view-space position
//                (`rebuild::position_from_depth` in shaders/shared/rebuild.wgsl: the point at that depth on the pixel
//                centre's view ray; background, depth = far, → 0, coverage 0).
//   cs_bits:     three floats' bits (an Rgba32Uint target; w: coverage) → Rgba32Float
#import inkgraph::rebuild::position_from_depth
#import inkgraph::pack::unpack_f32

@group(1) @binding(0) var packed: texture_2d<f32>;
@group(1) @binding(1) var out_r32: texture_storage_2d<r32float, write>;
@group(1) @binding(2) var out_position: texture_storage_2d<rgba32float, write>;
@group(1) @binding(3) var packed_bits: texture_2d<u32>;

@compute @workgroup_size(8, 8)
fn cs_r32(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(packed);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let v = unpack_f32(textureLoad(packed, vec2<i32>(id.xy), 0));
    textureStore(out_r32, vec2<i32>(id.xy), vec4<f32>(v, 0.0, 0.0, 1.0));
}

@compute @workgroup_size(8, 8)
fn cs_position(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(packed);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let p = vec2<i32>(id.xy);
    let depth = unpack_f32(textureLoad(packed, p, 0));
    textureStore(out_position, p, position_from_depth(p, depth));
}

@compute @workgroup_size(8, 8)
fn cs_bits(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(packed_bits);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let bits = textureLoad(packed_bits, vec2<i32>(id.xy), 0);
    textureStore(out_position, vec2<i32>(id.xy), vec4<f32>(bitcast<vec3<f32>>(bits.xyz), f32(bits.w)));
}
