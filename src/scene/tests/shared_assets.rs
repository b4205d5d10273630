//! Every test model loads with valid data and plausible counts: the shipped ones in
//! `assets/`, and the Stanford bunny from `../shared/assets` (not shipped: its terms are
//! non-commercial), which says it was skipped when that folder is absent.

use std::path::{Path, PathBuf};

use crate::scene::{load_model, Model};
use glam::Vec3;

fn assets() -> Option<PathBuf> {
    Some(super::assets_dir())
}

/// The invariants documented on `Model`, checked exhaustively.
fn check_invariants(m: &Model) {
    assert!(m.triangle_count() > 0);
    assert_eq!(m.indices.len() % 3, 0);
    assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
    assert!(!m.materials.is_empty());
    let mut next = 0u32;
    for p in &m.primitives {
        assert_eq!(
            p.first_index, next,
            "primitives must cover indices contiguously"
        );
        assert_eq!(p.index_count % 3, 0);
        assert!((p.material as usize) < m.materials.len());
        next += p.index_count;
    }
    assert_eq!(next as usize, m.indices.len());
    for mat in &m.materials {
        assert!(mat.base_color.iter().all(|c| c.is_finite()));
        if let Some(t) = mat.texture {
            assert!((t as usize) < m.textures.len());
        }
    }
    for t in &m.textures {
        assert!(t.width > 0 && t.height > 0);
        assert_eq!(t.rgba8_srgb.len(), (t.width * t.height * 4) as usize);
    }
    for v in &m.vertices {
        let p = Vec3::from_array(v.position);
        let n = Vec3::from_array(v.normal);
        assert!(p.is_finite(), "position {p}");
        assert!(
            n.is_finite() && (n.length() - 1.0).abs() < 1e-4,
            "normal {n}"
        );
        assert!(v.uv[0].is_finite() && v.uv[1].is_finite());
    }
    // Recentred: the bounds' centre is ~0 relative to their size.
    assert!(m.bounds.center().length() <= 1e-4 * m.bounds.radius().max(1e-12));
    assert!(m.origin.is_finite());
}

fn load(rel: &str) -> Option<Model> {
    load_from(assets()?, rel)
}

fn load_from(dir: PathBuf, rel: &str) -> Option<Model> {
    let m = load_model(&dir.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    check_invariants(&m);
    println!(
        "{rel}: {} triangles, {} vertices, {} materials, {} textures, radius {:.4}, origin {:.4}, {} lights, {} cameras, warnings {:?}",
        m.triangle_count(),
        m.vertices.len(),
        m.materials.len(),
        m.textures.len(),
        m.bounds.radius(),
        m.origin,
        m.lights.len(),
        m.cameras.len(),
        m.warnings
    );
    Some(m)
}

#[test]
fn fox_glb_loads_with_flat_normals_and_its_texture() {
    let Some(m) = load("Fox.glb") else { return };
    // 576 non-indexed triangles in the Khronos sample.
    assert!(
        (500..=1000).contains(&m.triangle_count()),
        "{}",
        m.triangle_count()
    );
    assert_eq!(m.textures.len(), 1);
    assert!(m.materials.iter().any(|mat| mat.texture.is_some()));
    // About 170 units long.
    let size = m.bounds.size().max_element();
    assert!((100.0..300.0).contains(&size), "{size}");
    // The Fox has no NORMAL: glTF requires flat normals, so every corner's normal is
    // its triangle's face normal (the low-poly facets show, as in other viewers).
    for tri in m.indices.chunks_exact(3) {
        let [a, b, c] =
            [0, 1, 2].map(|k| glam::Vec3::from_array(m.vertices[tri[k] as usize].position));
        let face = (b - a).cross(c - a).normalize();
        for &i in tri {
            let n = glam::Vec3::from_array(m.vertices[i as usize].normal);
            assert!(n.dot(face) > 0.999, "corner normal {n} vs face {face}");
        }
    }
}

#[test]
fn box_textured_gltf_has_its_texture_and_uvs() {
    let Some(m) = load("BoxTextured/BoxTextured.gltf") else {
        return;
    };
    assert_eq!(m.triangle_count(), 12);
    assert_eq!(m.textures.len(), 1);
    assert_eq!(
        m.materials[m.primitives[0].material as usize].texture,
        Some(0)
    );
    let t = &m.textures[0];
    assert!(t.width > 0 && t.height > 0);
    assert!(m.vertices.iter().any(|v| v.uv != [0.0, 0.0]));
    // The node's rotation (a -90° turn about X) is applied: the unit box stays a unit box.
    assert!((m.bounds.size() - Vec3::ONE).abs().max_element() < 1e-5);
}

#[test]
fn simple_sparse_accessor_has_the_substituted_vertices() {
    let Some(m) = load("SimpleSparseAccessor.gltf") else {
        return;
    };
    assert_eq!(m.triangle_count(), 12);
    let world: Vec<Vec3> = m
        .vertices
        .iter()
        .map(|v| (m.origin + Vec3::from_array(v.position).as_dvec3()).as_vec3())
        .collect();
    // Sparse substitutions: base vertices 8, 10, 12, (1,1,0), (3,1,0), (5,1,0),
    // become (1,2,0), (3,3,0), (5,4,0). (Vertices are renumbered, so compare sets.)
    let has = |p: Vec3| world.iter().any(|w| w.abs_diff_eq(p, 1e-5));
    for p in [
        Vec3::new(1.0, 2.0, 0.0),
        Vec3::new(3.0, 3.0, 0.0),
        Vec3::new(5.0, 4.0, 0.0),
    ] {
        assert!(has(p), "substituted vertex {p} missing: {world:?}");
    }
    for p in [
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(3.0, 1.0, 0.0),
        Vec3::new(5.0, 1.0, 0.0),
    ] {
        assert!(!has(p), "base vertex {p} should have been replaced");
    }
    assert!(has(Vec3::new(2.0, 1.0, 0.0)));
    assert_eq!(world.len(), 14);
    // Flat in z = 0: computed normals are ±Z.
    assert!(m.vertices.iter().all(|v| v.normal[2].abs() > 0.999));
    assert!((m.bounds.max.y + m.origin.y as f32 - 4.0).abs() < 1e-5);
}

#[test]
fn triangle_without_indices_gets_generated_indices_and_default_material() {
    let Some(m) = load("TriangleWithoutIndices.gltf") else {
        return;
    };
    assert_eq!(m.triangle_count(), 1);
    assert_eq!(m.indices, vec![0, 1, 2]);
    assert_eq!(m.materials.len(), 1);
    assert_eq!(m.materials[0].name, "default");
    assert!(m.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
}

#[test]
fn spot_variants_load_with_triangulated_quads_and_pentagons() {
    let Some(tri) = load("spot/spot_triangulated.obj") else {
        return;
    };
    let Some(quad) = load("spot/spot_quadrangulated.obj") else {
        return;
    };
    let Some(control) = load("spot/spot_control_mesh.obj") else {
        return;
    };
    assert!(
        (5000..=6000).contains(&tri.triangle_count()),
        "{}",
        tri.triangle_count()
    );
    // Each quad becomes 2 triangles.
    assert!(
        (5000..=6000).contains(&quad.triangle_count()),
        "{}",
        quad.triangle_count()
    );
    assert!(
        control.triangle_count() > 300,
        "{}",
        control.triangle_count()
    );
    for m in [&tri, &quad, &control] {
        assert_eq!(m.materials.len(), 1, "no mtllib → default material");
        assert!(m.textures.is_empty());
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        assert!(m.vertices.iter().any(|v| v.uv != [0.0, 0.0]), "vt present");
    }
    // Same cow: same bounds.
    assert!((tri.bounds.size() - quad.bounds.size()).abs().max_element() < 0.05);
}

/// Count faces by corner count straight from the text, to check triangulation.
fn fan_triangle_count(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("f "))
        .map(|l| l.split_whitespace().count() - 1 - 2)
        .sum()
}

#[test]
fn spot_control_mesh_triangle_count_matches_its_fans() {
    let Some(dir) = assets() else { return };
    let path = dir.join("spot/spot_control_mesh.obj");
    let m = load_model(&path).unwrap();
    assert_eq!(m.triangle_count(), fan_triangle_count(&path));
    let q = dir.join("spot/spot_quadrangulated.obj");
    assert_eq!(
        load_model(&q).unwrap().triangle_count(),
        fan_triangle_count(&q)
    );
}

#[test]
fn stanford_bunny_loads_at_its_small_scale() {
    let Some(dir) = super::shared_dir("stanford_bunny_loads_at_its_small_scale") else {
        return;
    };
    let Some(m) = load_from(dir, "stanford-bunny.obj") else {
        return;
    };
    assert!(
        (69000..=69451).contains(&m.triangle_count()),
        "{}",
        m.triangle_count()
    );
    let size = m.bounds.size().max_element();
    assert!((0.1..0.3).contains(&size), "{size}");
}

#[test]
fn teapot_loads_with_all_its_triangles() {
    let Some(m) = load("teapot.obj") else { return };
    assert!(
        (6000..=6320).contains(&m.triangle_count()),
        "{}",
        m.triangle_count()
    );
}

#[test]
fn spider_keeps_its_four_used_materials_colours_and_textures() {
    let Some(m) = load("spider/spider.obj") else {
        return;
    };
    assert!(m.triangle_count() > 1000, "{}", m.triangle_count());
    // The MTL defines 5 materials; the OBJ uses 4 (Brusttex is unused).
    let mut names: Vec<&str> = m.materials.iter().map(|x| x.name.as_str()).collect();
    names.sort();
    assert_eq!(names, ["Augentex", "BeinTex", "HLeibTex", "Skin"]);
    assert_eq!(m.primitives.len(), 4);
    let lin = crate::scene::texture::srgb_to_linear;
    let want = |name: &str, kd: [f32; 3]| {
        let mat = m.materials.iter().find(|x| x.name == name).unwrap();
        for (got, kd) in mat.base_color.iter().zip(kd) {
            assert!((got - lin(kd)).abs() < 1e-5, "{name}: {:?}", mat.base_color);
        }
        let tex = &m.textures[mat.texture.expect("textured") as usize];
        tex.name.clone()
    };
    assert_eq!(
        want("Skin", [0.827451, 0.792157, 0.772549]),
        "wal67ar_small.jpg"
    );
    assert_eq!(
        want("HLeibTex", [0.690196, 0.639216, 0.615686]),
        "SpiderTex.jpg"
    );
    assert_eq!(want("BeinTex", [0.8, 0.8, 0.8]), "drkwood2.jpg");
    assert_eq!(want("Augentex", [0.8, 0.8, 0.8]), "engineflare1.jpg");
    assert_eq!(m.textures.len(), 4);
    // The file has 56 faces with coincident corners (its one zero-length `vn` is
    // only used by those); nothing else (no MTL or texture problem) is reported.
    assert_eq!(m.warnings, ["dropped 56 degenerate triangles"]);
    let size = m.bounds.size().max_element();
    assert!((100.0..400.0).contains(&size), "{size}");
}
