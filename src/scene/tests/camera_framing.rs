//! The default cameras frame any model the same way, whatever its scale or offset,
//! with near/far hugging its bounding sphere.

use crate::scene::camera::{isometric_direction, FRAME_FILL};
use crate::scene::procedural::{uv_sphere, SceneBuilder};
use crate::scene::{frame, Aabb, CameraMatrices, CameraMode, CameraSetup, Model};
use glam::{DMat4, DVec3, Vec3, Vec4Swizzles};

/// NDC (x, y) extents of the bounding sphere's six axis-extreme points.
fn footprint(bounds: &Aabb, cam: &CameraMatrices) -> [f32; 4] {
    let c = bounds.center();
    let r = bounds.radius();
    let m = cam.clip_from_model();
    let mut e = [f32::MAX, f32::MIN, f32::MAX, f32::MIN];
    for axis in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
        let clip = m * (c + axis * r).extend(1.0);
        let ndc = clip.xyz() / clip.w;
        e = [
            e[0].min(ndc.x),
            e[1].max(ndc.x),
            e[2].min(ndc.y),
            e[3].max(ndc.y),
        ];
    }
    e
}

/// The bounding sphere lies between the near and far planes.
fn assert_sphere_inside_depth_range(bounds: &Aabb, cam: &CameraMatrices, what: &str) {
    assert!(
        cam.near > 0.0 && cam.far > cam.near,
        "{what}: near {} far {}",
        cam.near,
        cam.far
    );
    let c = (cam.view * cam.model * bounds.center().extend(1.0)).xyz();
    let depth = -c.z;
    let r = bounds.radius();
    assert!(
        depth - r >= cam.near * (1.0 - 1e-5),
        "{what}: sphere starts at {} before near {}",
        depth - r,
        cam.near
    );
    assert!(
        depth + r <= cam.far * (1.0 + 1e-5),
        "{what}: sphere ends at {} after far {}",
        depth + r,
        cam.far
    );
    // Tight, not a fixed 0.1 / 1000: the range is about the sphere's diameter.
    assert!(
        cam.far - cam.near < 2.2 * r,
        "{what}: depth range {} for radius {r}",
        cam.far - cam.near
    );
    // Clip depth of the sphere's nearest and farthest points is inside [0, 1].
    let m = cam.clip_from_model();
    let dir = cam.forward();
    for p in [bounds.center() - dir * r, bounds.center() + dir * r] {
        let clip = m * p.extend(1.0);
        let z = clip.z / clip.w;
        assert!((0.0..=1.0).contains(&z), "{what}: clip depth {z}");
    }
}

fn spheres() -> Vec<(String, Model)> {
    let base = uv_sphere(1.0, 32, 16);
    let mut v: Vec<(String, Model)> = [1e-3f32, 1.0, 1e4]
        .iter()
        .map(|&r| (format!("radius {r}"), uv_sphere(r, 32, 16)))
        .collect();
    let far = SceneBuilder::new("far sphere")
        .add(&base, DMat4::from_translation(DVec3::new(1e5, -1e5, 1e5)))
        .build();
    assert!(
        (far.origin - DVec3::new(1e5, -1e5, 1e5)).length() < 1e-6,
        "{}",
        far.origin
    );
    v.push(("radius 1 at 1e5".to_owned(), far));
    v
}

#[test]
fn spheres_of_any_scale_and_offset_have_the_same_screen_footprint() {
    let models = spheres();
    for mode in [
        CameraMode::Isometric,
        CameraMode::Orthographic,
        CameraMode::Perspective,
    ] {
        for aspect in [1.0, 1.6, 0.5] {
            for rotate in [Vec3::ZERO, Vec3::new(20.0, -35.0, 10.0)] {
                let setup = CameraSetup {
                    mode,
                    aspect,
                    rotate_deg: rotate,
                    fov_y_deg: 45.0,
                };
                let reference = footprint(
                    &models[1].1.bounds,
                    &frame(&models[1].1.bounds, &setup, &[]).unwrap(),
                );
                for (name, m) in &models {
                    let cam = frame(&m.bounds, &setup, &[]).unwrap();
                    let what = format!("{mode} aspect {aspect} rotate {rotate} {name}");
                    let f = footprint(&m.bounds, &cam);
                    for k in 0..4 {
                        assert!(
                            (f[k] - reference[k]).abs() < 1e-3,
                            "{what}: {f:?} vs {reference:?}"
                        );
                        assert!(f[k].abs() <= 1.0, "{what}: outside the image {f:?}");
                    }
                    assert_sphere_inside_depth_range(&m.bounds, &cam, &what);
                }
            }
        }
    }
}

#[test]
fn orthographic_silhouette_fills_the_frame_fraction_on_the_short_axis() {
    let m = uv_sphere(3.0, 32, 16);
    for (aspect, vertical) in [(1.0, true), (2.0, true), (0.5, false)] {
        let setup = CameraSetup {
            aspect,
            ..Default::default()
        };
        let cam = frame(&m.bounds, &setup, &[]).unwrap();
        let inv = cam.view.inverse();
        let axis = if vertical {
            inv.y_axis.xyz()
        } else {
            inv.x_axis.xyz()
        };
        let clip =
            cam.clip_from_model() * (m.bounds.center() + axis * m.bounds.radius()).extend(1.0);
        let ndc = if vertical { clip.y } else { clip.x } / clip.w;
        assert!((ndc - FRAME_FILL).abs() < 1e-4, "aspect {aspect}: {ndc}");
    }
}

#[test]
fn perspective_silhouette_fills_the_frame_fraction() {
    let m = uv_sphere(2.0, 32, 16);
    let setup = CameraSetup {
        mode: CameraMode::Perspective,
        fov_y_deg: 50.0,
        ..Default::default()
    };
    let cam = frame(&m.bounds, &setup, &[]).unwrap();
    // The tangent ray to the sphere, in the camera's vertical plane.
    let c = m.bounds.center();
    let r = m.bounds.radius();
    let d = (cam.eye - c).length();
    let up = cam.view.inverse().y_axis.xyz();
    let to_c = (c - cam.eye).normalize();
    let alpha = (r / d).asin();
    let tangent_dir = (to_c * alpha.cos() + up * alpha.sin()).normalize();
    let clip = cam.view_proj() * (cam.eye + tangent_dir * d).extend(1.0);
    assert!(
        (clip.y / clip.w - FRAME_FILL).abs() < 1e-3,
        "{}",
        clip.y / clip.w
    );
    assert!(!cam.orthographic);
}

#[test]
fn iso_looks_along_minus_one_one_one_and_ortho_along_minus_z() {
    let m = uv_sphere(1.0, 16, 8);
    let iso = frame(&m.bounds, &CameraSetup::default(), &[]).unwrap();
    assert!(
        iso.forward().abs_diff_eq(-Vec3::ONE.normalize(), 1e-6),
        "{}",
        iso.forward()
    );
    assert!(iso.orthographic);
    assert_eq!(isometric_direction(), Vec3::ONE.normalize());
    // 35.264° elevation: asin(1/√3).
    let elevation = (-iso.forward().y).asin().to_degrees();
    assert!((elevation - 35.264).abs() < 1e-3, "{elevation}");
    let persp = frame(
        &m.bounds,
        &CameraSetup {
            mode: CameraMode::Perspective,
            ..Default::default()
        },
        &[],
    )
    .unwrap();
    assert!(persp.forward().abs_diff_eq(-Vec3::ONE.normalize(), 1e-6));
    let ortho = frame(
        &m.bounds,
        &CameraSetup {
            mode: CameraMode::Orthographic,
            ..Default::default()
        },
        &[],
    )
    .unwrap();
    assert!(ortho.forward().abs_diff_eq(Vec3::NEG_Z, 1e-6));
    // Up stays up on screen.
    let up = iso.view.transform_vector3(Vec3::Y);
    assert!(up.y > 0.0 && up.x.abs() < 1e-6);
}
