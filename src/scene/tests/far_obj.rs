//! OBJ coordinates far from the origin keep their shape: they are read in f64 and only
//! become f32 after recentring.

use glam::{DVec3, Vec3};

use crate::scene::load_model_from_bytes;

/// A unit cube (with normals) at `offset`, as OBJ text with full-precision numbers.
fn cube_at(offset: DVec3) -> String {
    let mut text = String::new();
    for i in 0..8 {
        let p = DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64) * 0.37
            + offset;
        text.push_str(&format!("v {:?} {:?} {:?}\n", p.x, p.y, p.z));
    }
    text.push_str("f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
    text
}

#[test]
fn obj_coordinates_are_read_in_f64_up_to_1e7() {
    let near = load_model_from_bytes(cube_at(DVec3::ZERO).as_bytes(), "near.obj").expect("near");
    for o in [1e5, 1e6, 1e7, 1e8] {
        let offset = DVec3::new(o, -o, o);
        let far = load_model_from_bytes(cube_at(offset).as_bytes(), "far.obj").expect("far");
        assert_eq!(far.vertices.len(), near.vertices.len());
        assert!(
            (far.origin - (near.origin + offset)).length() < 1e-6 * o,
            "origin {} at {o:e}",
            far.origin
        );
        for (a, b) in near.vertices.iter().zip(&far.vertices) {
            let d = Vec3::from_array(a.position) - Vec3::from_array(b.position);
            // 0.37 is not a multiple of any f32 spacing at 1e6 and above (0.0625 at
            // 1e6, 1 at 1e7): an f32 read would move corners by up to half of it.
            assert!(d.length() < 1e-6, "corner moved by {d} at {o:e}");
        }
    }
}
