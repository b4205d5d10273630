// inkgraph runtime shader (no node kind): a model that moves, posed on the GPU
// (runtime/skinning.rs). `cs_skin` places each vertex: its mesh-space position and
// normal plus the morph targets' displacements at the pose's weights, carried by the
// weighted sum of its palette matrices (linear blend skinning; the palette carries the
// model's recentring), the normal by that matrix's inverse transpose and normalised.
// `cs_flat` then gives each flat-shaded triangle (a primitive without normals) its
// posed face normal. A value that cannot be computed (not finite, a singular matrix, a
// degenerate face) keeps the rest pose's, as the CPU pose (scene/motion/pose.rs) does.
//
// Everything static is one array of 32-bit words, everything the pose sets one array of
// vec4s, and the output is the vertex buffer itself, eight floats a vertex (position,
// normal, uv: the uv is left as it is): three storage buffers, within every backend's
// limit for a stage.

struct Layout {
    vertices: u32,
    flat_triangles: u32,
    // Word offsets in `bound` of the influences, the morph deltas and the flat triangles.
    influences_at: u32,
    morphs_at: u32,
    flat_at: u32,
    // Float offset in `pose` of the morph weights (after the palette's matrices).
    weights_at: u32,
    // Threads a row of the dispatch (a large model's dispatch has several rows).
    row: u32,
    _pad: u32,
    // Where a vertex bound to no palette entry goes: the recentring alone.
    recentre: vec4<f32>,
}

@group(0) @binding(0) var<uniform> skin: Layout;
// Per vertex 16 words: local position, first influence; local normal, influence count
// (bit 31: flat-shaded); rest position, first morph delta; rest normal, delta count.
// Influences: 2 words (palette index, weight). Morph deltas: 7 words (weight index,
// position delta, normal delta). Flat triangles: 3 vertex indices.
@group(0) @binding(1) var<storage, read> bound: array<u32>;
@group(0) @binding(2) var<storage, read> pose: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> vertices: array<f32>;

const VERTEX_WORDS: u32 = 16u;
const OUT_FLOATS: u32 = 8u;
const FLAT_BIT: u32 = 0x80000000u;

fn word(i: u32) -> f32 {
    return bitcast<f32>(bound[i]);
}

fn vec3_at(i: u32) -> vec3<f32> {
    return vec3<f32>(word(i), word(i + 1u), word(i + 2u));
}

fn palette(m: u32) -> mat4x4<f32> {
    let b = 4u * m;
    return mat4x4<f32>(pose[b], pose[b + 1u], pose[b + 2u], pose[b + 3u]);
}

fn weight(k: u32) -> f32 {
    let i = skin.weights_at + k;
    return pose[i / 4u][i % 4u];
}

fn finite3(v: vec3<f32>) -> bool {
    let bits = bitcast<vec3<u32>>(v) & vec3<u32>(0x7f800000u);
    return all(bits != vec3<u32>(0x7f800000u));
}

// The unit vector along `n`, or `fallback` where it has no usable length (as
// `scene::normals::is_usable_normal` decides).
fn unit_or(n: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    if !finite3(n) || dot(n, n) <= 1e-12 {
        return fallback;
    }
    return normalize(n);
}

fn thread(id: vec3<u32>) -> u32 {
    return id.y * skin.row + id.x;
}

fn write_normal(v: u32, n: vec3<f32>) {
    let o = v * OUT_FLOATS + 3u;
    vertices[o] = n.x;
    vertices[o + 1u] = n.y;
    vertices[o + 2u] = n.z;
}

@compute @workgroup_size(64)
fn cs_skin(@builtin(global_invocation_id) id: vec3<u32>) {
    let v = thread(id);
    if v >= skin.vertices {
        return;
    }
    let r = v * VERTEX_WORDS;
    var p = vec3_at(r);
    var n = vec3_at(r + 4u);
    let first_delta = bound[r + 11u];
    for (var k = 0u; k < bound[r + 15u]; k++) {
        let d = skin.morphs_at + 7u * (first_delta + k);
        let w = weight(bound[d]);
        p += vec3_at(d + 1u) * w;
        n += vec3_at(d + 4u) * w;
    }
    let packed = bound[r + 7u];
    let count = packed & ~FLAT_BIT;
    var m = mat4x4<f32>(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    if count == 0u {
        m = mat4x4<f32>(
            vec4<f32>(1.0, 0.0, 0.0, 0.0),
            vec4<f32>(0.0, 1.0, 0.0, 0.0),
            vec4<f32>(0.0, 0.0, 1.0, 0.0),
            skin.recentre,
        );
    }
    let first = skin.influences_at + 2u * bound[r + 3u];
    for (var i = 0u; i < count; i++) {
        m += palette(bound[first + 2u * i]) * word(first + 2u * i + 1u);
    }
    var position = (m * vec4<f32>(p, 1.0)).xyz;
    if !finite3(position) {
        position = vec3_at(r + 8u);
    }
    let o = v * OUT_FLOATS;
    vertices[o] = position.x;
    vertices[o + 1u] = position.y;
    vertices[o + 2u] = position.z;
    if (packed & FLAT_BIT) != 0u {
        return;
    }
    // The inverse transpose of the upper 3×3 with columns a, b, c is
    // [b×c, c×a, a×b] / det.
    let a = m[0].xyz;
    let b = m[1].xyz;
    let c = m[2].xyz;
    let det = dot(a, cross(b, c));
    let carried = (cross(b, c) * n.x + cross(c, a) * n.y + cross(a, b) * n.z) / det;
    let rest = vec3_at(r + 12u);
    if det == 0.0 {
        write_normal(v, rest);
    } else {
        write_normal(v, unit_or(carried, rest));
    }
}

fn posed(v: u32) -> vec3<f32> {
    let o = v * OUT_FLOATS;
    return vec3<f32>(vertices[o], vertices[o + 1u], vertices[o + 2u]);
}

// A face with less area than this share of its longest edge squared has no normal to
// trust: the CPU's `scene::normals::DEGENERATE_RELATIVE_AREA` is 1e-14 in f64, below
// what f32 positions resolve, so here it is f32's rounding.
const DEGENERATE_RELATIVE_AREA: f32 = 1e-7;

@compute @workgroup_size(64)
fn cs_flat(@builtin(global_invocation_id) id: vec3<u32>) {
    let t = thread(id);
    if t >= skin.flat_triangles {
        return;
    }
    let f = skin.flat_at + 3u * t;
    let i = vec3<u32>(bound[f], bound[f + 1u], bound[f + 2u]);
    let a = posed(i.x);
    let b = posed(i.y);
    let c = posed(i.z);
    let face = cross(b - a, c - a);
    let longest = max(dot(b - a, b - a), max(dot(c - b, c - b), dot(a - c, a - c)));
    let degenerate = dot(face, face) <= DEGENERATE_RELATIVE_AREA * DEGENERATE_RELATIVE_AREA
        * longest * longest;
    for (var k = 0u; k < 3u; k++) {
        let rest = vec3_at(i[k] * VERTEX_WORDS + 12u);
        if degenerate {
            write_normal(i[k], rest);
        } else {
            write_normal(i[k], unit_or(face, rest));
        }
    }
}
