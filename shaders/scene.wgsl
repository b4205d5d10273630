// inkgraph node `scene`: rasterizes the model once into the G-buffer (DESIGN: Scene /
// G-buffer). Outputs, each only when a live node reads it: albedo (linear base colour ×
// texture, alpha = coverage), view-space normal (interpolated vertex normals, turned to the
// viewer's side of the face), linear view depth, view-space position, a coverage mask and
// the raw depth-buffer value (the fragment's position.z, for `linear_depth`) and the
// geometric (face) normal, flat per triangle (the tangent-plane outline's plane). `fs_packed`
// is the same for adapters without 32-bit float targets.
#import inkgraph::frame::{frame, view_from_model_point}
#import inkgraph::safe::{safe_normalize, store_color}
#import inkgraph::pack::pack_f32

struct Material {
    base_color: vec4<f32>,
}

@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_texture: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

struct Params {
    // x: 1 = sample the colour texture, 0 = base colour only; y: 1 = depth and positions
    // rounded to half floats; zw: unused.
    settings: vec4<f32>,
}

// A float rounded to a half float's 11 significant bits (ties to even), clamped to its
// largest finite value (half subnormals, below 6.1e-5, are not emulated). Bit arithmetic:
// `pack2x16float` needs a capability not every adapter has.
fn round_half(x: f32) -> f32 {
    let bits = bitcast<u32>(clamp(x, -65504.0, 65504.0));
    return bitcast<f32>((bits + 0xfffu + ((bits >> 13u) & 1u)) & 0xffffe000u);
}

// `gbuffer_precision: half`: a value as a 16-bit float target would store it.
fn stored(v: vec3<f32>) -> vec3<f32> {
    if params.settings.y < 0.5 {
        return v;
    }
    return vec3<f32>(round_half(v.x), round_half(v.y), round_half(v.z));
}

@group(2) @binding(0) var<uniform> params: Params;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_position: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let view_from_model = frame.view_from_world * frame.world_from_model;
    let view = view_from_model_point(v.position);
    var out: VertexOut;
    out.clip = frame.clip_from_view * view;
    out.view_position = view.xyz;
    // The model matrix is a rotation plus translation, so it transforms normals directly.
    out.view_normal = (view_from_model * vec4<f32>(v.normal, 0.0)).xyz;
    out.uv = v.uv;
    return out;
}

struct GBuffer {
    @location(0) albedo: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) depth: vec4<f32>,
    @location(3) position: vec4<f32>,
    @location(4) mask: vec4<f32>,
    @location(5) zbuffer: vec4<f32>,
    @location(6) face_normal: vec4<f32>,
}

// The G-buffer values of one fragment.
fn gbuffer(in: VertexOut) -> GBuffer {
    // The face's geometric normal from screen derivatives, turned toward the viewer. The
    // shading normal is flipped when it points to the other side, so back faces and
    // files with inconsistent winding shade like front faces (no reliance on winding).
    let toward_viewer = select(safe_normalize(-in.view_position, vec3<f32>(0.0, 0.0, 1.0)), vec3<f32>(0.0, 0.0, 1.0), frame.depth_range.z > 0.5);
    var face = safe_normalize(cross(dpdx(in.view_position), dpdy(in.view_position)), toward_viewer);
    face = select(face, -face, dot(face, toward_viewer) < 0.0);
    var n = safe_normalize(in.view_normal, face);
    n = select(n, -n, dot(n, face) < 0.0);
    // Sampled either way: textureSample needs uniform control flow.
    let texel = textureSample(base_texture, base_sampler, in.uv);
    let albedo = material.base_color * select(vec4<f32>(1.0), texel, params.settings.x > 0.5);
    var out: GBuffer;
    out.albedo = store_color(vec4<f32>(albedo.rgb, 1.0));
    out.normal = vec4<f32>(n, 1.0);
    let position = stored(in.view_position);
    out.depth = vec4<f32>(-position.z, 0.0, 0.0, 1.0);
    out.position = vec4<f32>(position, 1.0);
    out.mask = vec4<f32>(1.0);
    out.zbuffer = vec4<f32>(in.clip.z, 0.0, 0.0, 1.0);
    out.face_normal = vec4<f32>(face, 1.0);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> GBuffer {
    return gbuffer(in);
}

// For adapters that cannot render to 32-bit floats (GL): linear depth and the raw depth
// go out as their bytes (`inkgraph::pack`); the runtime unpacks them, and rebuilds the
// position from the depth, so location 3 has no target here.
@fragment
fn fs_packed(in: VertexOut) -> GBuffer {
    var out = gbuffer(in);
    out.depth = pack_f32(out.depth.x);
    out.zbuffer = pack_f32(out.zbuffer.x);
    return out;
}
