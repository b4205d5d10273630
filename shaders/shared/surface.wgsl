// inkgraph shared module: the model's front surface at a fragment, the values the
// G-buffer stores (`scene`). The scene pass writes them to its targets; a pass that
// draws the model over the frame's depth of it (`PassContext::model_depth`, an `Equal`
// test) computes the ones it reads itself, from the same vertex stage and the same
// function, instead of loading textures nobody else needs (`plan::fuse`, drawn values).
#define_import_path inkgraph::surface

#import inkgraph::frame::{frame, view_from_model_point}
#import inkgraph::safe::{safe_normalize, store_color}

struct SurfaceVertex {
    // Invariant: a covered pass tests `Equal` against the model depth at this position.
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) view_position: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

fn surface_vertex(position: vec3<f32>, normal: vec3<f32>, uv: vec2<f32>) -> SurfaceVertex {
    let view_from_model = frame.view_from_world * frame.world_from_model;
    let view = view_from_model_point(position);
    var out: SurfaceVertex;
    out.clip = frame.clip_from_view * view;
    out.view_position = view.xyz;
    // The model matrix is a rotation plus translation, so it transforms normals directly.
    out.view_normal = (view_from_model * vec4<f32>(normal, 0.0)).xyz;
    out.uv = uv;
    return out;
}

// One value per G-buffer output, in the scene's socket order.
struct Surface {
    albedo: vec4<f32>,
    normal: vec4<f32>,
    depth: vec4<f32>,
    position: vec4<f32>,
    mask: vec4<f32>,
    zbuffer: vec4<f32>,
    face_normal: vec4<f32>,
    material: vec4<f32>,
}

// A float rounded to a half float's 11 significant bits (ties to even), clamped to its
// largest finite value (half subnormals, below 6.1e-5, are not emulated). Bit arithmetic:
// `pack2x16float` needs a capability not every adapter has.
fn round_half(x: f32) -> f32 {
    let bits = bitcast<u32>(clamp(x, -65504.0, 65504.0));
    return bitcast<f32>((bits + 0xfffu + ((bits >> 13u) & 1u)) & 0xffffe000u);
}

// `gbuffer_precision: half` (`half` > 0.5): a value as a 16-bit float target would
// store it. A select, not an early return: lavapipe's shader compiler (Mesa 22.3,
// LLVM 15) crashed on the returning form inlined into a large fused pass (sketch.ron with
// the outline reading depth), and a branch costs both sides there anyway.
fn stored(v: vec3<f32>, half: f32) -> vec3<f32> {
    return select(v, vec3<f32>(round_half(v.x), round_half(v.y), round_half(v.z)), half >= 0.5);
}

// The scene's parameters (`Params` in src/nodes/scene.rs): the scene pass's `params`,
// and a fused pass's that computes the values itself.
struct SurfaceParams {
    // 1: sample the colour texture, 0: the base colour only.
    textured: f32,
    // 1: depth and positions rounded to half floats.
    half_precision: f32,
    _pad: vec2<f32>,
}

// The surface values of one fragment: `base_color` and `material_id` the material's,
// `texel` its colour texture there (sampled by the caller: textureSample needs uniform
// control flow), `settings` the scene's.
fn surface(in: SurfaceVertex, base_color: vec4<f32>, material_id: f32, texel: vec4<f32>, settings: SurfaceParams) -> Surface {
    // The face's geometric normal from screen derivatives, turned toward the viewer. The
    // shading normal is flipped when it points to the other side, so back faces and
    // files with inconsistent winding shade like front faces (no reliance on winding).
    let toward_viewer = select(safe_normalize(-in.view_position, vec3<f32>(0.0, 0.0, 1.0)), vec3<f32>(0.0, 0.0, 1.0), frame.depth_range.z > 0.5);
    var face = safe_normalize(cross(dpdx(in.view_position), dpdy(in.view_position)), toward_viewer);
    face = select(face, -face, dot(face, toward_viewer) < 0.0);
    var n = safe_normalize(in.view_normal, face);
    n = select(n, -n, dot(n, face) < 0.0);
    let albedo = base_color * select(vec4<f32>(1.0), texel, settings.textured > 0.5);
    var out: Surface;
    out.albedo = store_color(vec4<f32>(albedo.rgb, 1.0));
    out.normal = vec4<f32>(n, 1.0);
    let position = stored(in.view_position, settings.half_precision);
    out.depth = vec4<f32>(-position.z, 0.0, 0.0, 1.0);
    out.position = vec4<f32>(position, 1.0);
    out.mask = vec4<f32>(1.0);
    out.zbuffer = vec4<f32>(in.clip.z, 0.0, 0.0, 1.0);
    out.face_normal = vec4<f32>(face, 1.0);
    out.material = vec4<f32>(material_id, 0.0, 0.0, 1.0);
    return out;
}
