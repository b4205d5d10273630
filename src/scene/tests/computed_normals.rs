//! Normals computed for meshes without any point outward and are unit length.

use crate::scene::builder::{MeshPart, ModelBuilder};
use crate::scene::procedural::{torus_knot, uv_sphere};
use crate::scene::Model;
use glam::{DVec3, Vec3};

/// Rebuilds `m` without its normals (positions in world space, f64).
fn strip_normals(m: &Model, non_indexed: bool) -> Model {
    let world: Vec<DVec3> = m
        .vertices
        .iter()
        .map(|v| m.origin + Vec3::from_array(v.position).as_dvec3())
        .collect();
    let mut b = ModelBuilder::new("stripped", "stripped");
    if non_indexed {
        let soup: Vec<DVec3> = m.indices.iter().map(|&i| world[i as usize]).collect();
        b.add_mesh(MeshPart {
            label: "soup",
            material: 0,
            positions: &soup,
            normals: None,
            uvs: None,
            indices: None,
            flip_winding: false,
        })
        .unwrap();
    } else {
        b.add_mesh(MeshPart {
            label: "indexed",
            material: 0,
            positions: &world,
            normals: None,
            uvs: None,
            indices: Some(&m.indices),
            flip_winding: false,
        })
        .unwrap();
    }
    b.build().unwrap()
}

#[test]
fn computed_sphere_normals_point_outward_and_are_unit_length() {
    let sphere = uv_sphere(2.5, 24, 12);
    for non_indexed in [false, true] {
        let m = strip_normals(&sphere, non_indexed);
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        let centre = m.bounds.center();
        for v in &m.vertices {
            let n = Vec3::from_array(v.normal);
            let p = Vec3::from_array(v.position) - centre;
            assert!((n.length() - 1.0).abs() < 1e-5, "not unit: {n}");
            assert!(n.dot(p) > 0.0, "inward normal {n} at {p}");
            // Smooth (welded), close to the analytic normal even at the seam and poles.
            assert!(
                n.dot(p.normalize()) > 0.98,
                "non-indexed={non_indexed}: {n} vs {}",
                p.normalize()
            );
        }
    }
}

#[test]
fn computed_knot_normals_match_the_analytic_ones() {
    let knot = torus_knot(2, 3, 1.0, 0.2, 128, 16);
    let m = strip_normals(&knot, true);
    // Vertex order differs for the soup, so compare per position: each soup
    // vertex's computed normal vs the analytic normal of the original vertex there.
    let mut analytic = std::collections::HashMap::new();
    for v in &knot.vertices {
        let world = knot.origin + Vec3::from_array(v.position).as_dvec3();
        analytic.insert(
            (world - m.origin).as_vec3().to_array().map(f32::to_bits),
            Vec3::from_array(v.normal),
        );
    }
    let mut matched = 0;
    for v in &m.vertices {
        if let Some(n) = analytic.get(&v.position.map(f32::to_bits)) {
            assert!(Vec3::from_array(v.normal).dot(*n) > 0.95);
            matched += 1;
        }
    }
    assert!(
        matched > m.vertices.len() / 2,
        "{matched} of {}",
        m.vertices.len()
    );
}

/// `tests/data/models/<name>` (in the crate, so these run without `../shared`).
fn data_model(name: &str) -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/models")
        .join(name);
    crate::scene::load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Each (position, normal) pair of the model, rounded, sorted: comparable across
/// vertex orders.
fn corners(m: &Model) -> Vec<[i64; 6]> {
    let mut out: Vec<[i64; 6]> = m
        .vertices
        .iter()
        .map(|v| {
            let q = |x: f32| (x * 1e4).round() as i64;
            let [px, py, pz] = v.position.map(q);
            let [nx, ny, nz] = v.normal.map(q);
            [px, py, pz, nx, ny, nz]
        })
        .collect();
    out.sort();
    out.dedup();
    out
}

#[test]
fn obj_cube_without_normals_gets_unit_outward_face_normals() {
    let m = data_model("cube_no_normals.obj");
    assert_eq!(m.triangle_count(), 12);
    for tri in m.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| Vec3::from_array(m.vertices[tri[k] as usize].position));
        let face = (b - a).cross(c - a).normalize();
        let centre = (a + b + c) / 3.0 - m.bounds.center();
        assert!(face.dot(centre) > 0.0, "the file's winding faces outwards");
        for &i in tri {
            let n = Vec3::from_array(m.vertices[i as usize].normal);
            assert!((n.length() - 1.0).abs() < 1e-5, "not unit: {n}");
            assert!(
                n.dot(face) > 0.9999,
                "corner normal {n} is not the face normal {face}"
            );
        }
    }
}

#[test]
fn obj_cube_without_normals_matches_the_cube_with_them() {
    let computed = data_model("cube_no_normals.obj");
    let written = data_model("cube_normals.obj");
    assert_eq!(corners(&computed), corners(&written));
    assert_eq!(
        computed.vertices.len(),
        24,
        "4 corners per face, split at the edges"
    );
}

#[test]
fn the_crease_angle_is_a_load_option() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/models/cube_no_normals.obj");
    let options = crate::scene::LoadOptions {
        crease_angle_degrees: 120.0,
        ..Default::default()
    };
    let smooth = crate::scene::load_model_with(&path, &options).expect("cube");
    // Above 90° the cube's edges are smoothed: one normal per corner.
    assert_eq!(smooth.vertices.len(), 8);
    for v in &smooth.vertices {
        let n = Vec3::from_array(v.normal);
        let p = Vec3::from_array(v.position) - smooth.bounds.center();
        assert!(n.dot(p.normalize()) > 0.9, "{n} at {p}");
    }
}

#[test]
fn gltf_without_normal_gets_flat_normals() {
    // A folded quad without NORMAL: two triangles sharing an edge at 90°. Flat
    // normals per the glTF spec: each corner takes its own triangle's normal.
    let positions: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let indices: [u16; 6] = [0, 1, 2, 0, 3, 1];
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    bin.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let data = super::bad_models::base64_encode(&bin);
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
        "buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{data}"}}],
        "bufferViews":[{{"buffer":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":12}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}},
                     {{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}}]}}"#,
        len = bin.len()
    );
    let m = crate::scene::load_model_from_bytes(json.as_bytes(), "fold.gltf").expect("fold");
    assert_eq!(m.vertices.len(), 6, "unwelded: 3 corners per face");
    for tri in m.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| Vec3::from_array(m.vertices[tri[k] as usize].position));
        let face = (b - a).cross(c - a).normalize();
        for &i in tri {
            let n = Vec3::from_array(m.vertices[i as usize].normal);
            assert!(n.abs_diff_eq(face, 1e-6), "{n} vs {face}");
        }
    }
}
