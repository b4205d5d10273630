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
