// inkgraph shared module: a 32-bit float carried exactly through an Rgba8Unorm target as
// its four bytes (least significant in r). Adapters that cannot render to R32Float or
// Rgba32Float (wgpu's GL backend, WebGL2) get the G-buffer's depth this way; the runtime
// unpacks it with `shaders/runtime/float_targets.wgsl`. k/255 survives the unorm
// conversion exactly, so no bit is lost.
#define_import_path inkgraph::pack

fn pack_f32(v: f32) -> vec4<f32> {
    let bits = bitcast<u32>(v);
    let bytes = vec4<u32>(bits & 0xffu, (bits >> 8u) & 0xffu, (bits >> 16u) & 0xffu, bits >> 24u);
    return vec4<f32>(bytes) / 255.0;
}

fn unpack_bits(texel: vec4<f32>) -> u32 {
    let b = vec4<u32>(round(clamp(texel, vec4<f32>(0.0), vec4<f32>(1.0)) * 255.0));
    return b.x | (b.y << 8u) | (b.z << 16u) | (b.w << 24u);
}

fn unpack_f32(texel: vec4<f32>) -> f32 {
    return bitcast<f32>(unpack_bits(texel));
}
