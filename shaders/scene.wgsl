// inkgraph node `scene`: rasterizes the model once into the G-buffer (DESIGN: Scene /
// G-buffer). Outputs, each only when a live node reads it: albedo (linear base colour ×
// texture, alpha = coverage), view-space normal (interpolated vertex normals, turned to the
// viewer's side of the face), linear view depth, view-space position, a coverage mask and
// the raw depth-buffer value (the fragment's position.z, for `linear_depth`), the
// geometric (face) normal, flat per triangle (the tangent-plane outline's plane), and the
// material's id (for lines where materials meet), as
// `inkgraph::surface` computes them. `fs_packed` is the same for adapters without 32-bit
// float targets.
#import inkgraph::surface::{SurfaceVertex, Surface, SurfaceParams, surface, surface_vertex}
#import inkgraph::pack::pack_f32

struct Material {
    base_color: vec4<f32>,
    // x: the id the `material` output stores.
    id: vec4<f32>,
}

@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_texture: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

@group(2) @binding(0) var<uniform> params: SurfaceParams;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

@vertex
fn vs_main(v: VertexIn) -> SurfaceVertex {
    return surface_vertex(v.position, v.normal, v.uv);
}

struct GBuffer {
    @location(0) albedo: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) depth: vec4<f32>,
    @location(3) position: vec4<f32>,
    @location(4) mask: vec4<f32>,
    @location(5) zbuffer: vec4<f32>,
    @location(6) face_normal: vec4<f32>,
    @location(7) material: vec4<f32>,
}

// The G-buffer values of one fragment (`inkgraph::surface`), `texel` the colour
// texture's there.
fn gbuffer(in: SurfaceVertex, texel: vec4<f32>) -> GBuffer {
    let s = surface(in, material.base_color, material.id.x, texel, params);
    return GBuffer(s.albedo, s.normal, s.depth, s.position, s.mask, s.zbuffer, s.face_normal, s.material);
}

@fragment
fn fs_main(in: SurfaceVertex) -> GBuffer {
    return gbuffer(in, textureSample(base_texture, base_sampler, in.uv));
}

// The same where no target takes the albedo: the colour texture is not sampled. (Its
// sample is not left out by itself: on lavapipe it was a quarter of the Fox's pass.)
@fragment
fn fs_geometry(in: SurfaceVertex) -> GBuffer {
    return gbuffer(in, vec4<f32>(1.0));
}

// For adapters that cannot render to 32-bit floats (GL): linear depth and the raw depth
// go out as their bytes (`inkgraph::pack`); the runtime unpacks them, and rebuilds the
// position from the depth, so location 3 has no target here.
fn packed(values: GBuffer) -> GBuffer {
    var out = values;
    out.depth = pack_f32(out.depth.x);
    out.zbuffer = pack_f32(out.zbuffer.x);
    return out;
}

@fragment
fn fs_packed(in: SurfaceVertex) -> GBuffer {
    return packed(gbuffer(in, textureSample(base_texture, base_sampler, in.uv)));
}

@fragment
fn fs_packed_geometry(in: SurfaceVertex) -> GBuffer {
    return packed(gbuffer(in, vec4<f32>(1.0)));
}

// The `rest_position` output, a pass of its own (the eight above fill every colour target
// an adapter must give): the model-space position of the rest pose (vertex buffer slot 1,
// which no pose writes) at the front surface, found by the same vertex transform and
// depth test as the G-buffer's; w = coverage. `fs_rest_bits` writes its bits, for adapters
// that render no 32-bit float (the runtime unpacks them).
struct RestVertex {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) rest: vec3<f32>,
}

@vertex
fn vs_rest(@location(0) position: vec3<f32>, @location(3) rest: vec3<f32>) -> RestVertex {
    let s = surface_vertex(position, vec3<f32>(0.0), vec2<f32>(0.0));
    return RestVertex(s.clip, rest);
}

@fragment
fn fs_rest(in: RestVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(in.rest, 1.0);
}

@fragment
fn fs_rest_bits(in: RestVertex) -> @location(0) vec4<u32> {
    return vec4<u32>(bitcast<vec3<u32>>(in.rest), 1u);
}
