// inkgraph runtime shader (no node kind): turns 32-bit floats that a pass wrote packed
// into an Rgba8Unorm target (`inkgraph::pack`) into the socket's real texture, on
// adapters that cannot render to R32Float / Rgba32Float (GL). Storage writes of those
// formats work there, so a compute pass writes them.
//   cs_r32:      packed value → R32Float (linear depth, the raw depth buffer)
//   cs_position: packed linear view depth → Rgba32Float view-space position, the point
//                at that depth on the pixel centre's view ray (what the G-buffer's
//                interpolated position is, up to rounding); background (depth = far)
//                → 0, coverage 0, as the scene pass clears it.
#import inkgraph::frame::frame
#import inkgraph::pack::{unpack_bits, unpack_f32}

@group(1) @binding(0) var packed: texture_2d<f32>;
@group(1) @binding(1) var out_r32: texture_storage_2d<r32float, write>;
@group(1) @binding(2) var out_position: texture_storage_2d<rgba32float, write>;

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
    let bits = unpack_bits(textureLoad(packed, p, 0));
    if bits == bitcast<u32>(frame.depth_range.y) {
        textureStore(out_position, p, vec4<f32>(0.0));
        return;
    }
    let depth = bitcast<f32>(bits);
    let ndc = vec2<f32>(
        (f32(id.x) + 0.5) * frame.size.z * 2.0 - 1.0,
        1.0 - (f32(id.y) + 0.5) * frame.size.w * 2.0,
    );
    // Two points of the pixel's view ray (clip depth 0 and 1: the near and far planes,
    // in either order), then the one at view z = -depth.
    let a4 = frame.view_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let b4 = frame.view_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let a = a4.xyz / a4.w;
    let b = b4.xyz / b4.w;
    let t = (-depth - a.z) / (b.z - a.z);
    textureStore(out_position, p, vec4<f32>((a + (b - a) * t).xy, -depth, 1.0));
}
