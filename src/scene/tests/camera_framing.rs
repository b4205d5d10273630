//! The default cameras frame any model the same way, whatever its scale or offset,
//! with near/far hugging it: `sphere` framing fits the bounding sphere, `fit` the box
//! as projected in the view, and near/far follow a model moved along the view axis.

use crate::scene::camera::{isometric_direction, FRAME_FILL};
use crate::scene::procedural::{uv_sphere, SceneBuilder};
use crate::scene::{frame, Aabb, CameraMatrices, CameraMode, CameraSetup, Framing, Model};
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
    for (swept, label) in swept_setups() {
        let setup = CameraSetup {
            fov_y_deg: 45.0,
            framing: Framing::Sphere,
            ..swept
        };
        let reference = footprint(
            &models[1].1.bounds,
            &frame(&models[1].1.bounds, &setup, &[]).unwrap(),
        );
        for (name, m) in &models {
            let cam = frame(&m.bounds, &setup, &[]).unwrap();
            let what = format!("{label} {name}");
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

#[test]
fn orthographic_silhouette_fills_the_frame_fraction_on_the_short_axis() {
    let m = uv_sphere(3.0, 32, 16);
    for (aspect, vertical) in [(1.0, true), (2.0, true), (0.5, false)] {
        let setup = CameraSetup {
            aspect,
            framing: Framing::Sphere,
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
        framing: Framing::Sphere,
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

/// NDC (x, y) extents and clip-depth range of the turned, moved box's eight corners.
fn box_footprint(bounds: &Aabb, cam: &CameraMatrices) -> ([f32; 4], [f32; 2]) {
    let m = cam.clip_from_model();
    let (lo, hi) = (bounds.min, bounds.max);
    let mut e = [f32::MAX, f32::MIN, f32::MAX, f32::MIN];
    let mut z = [f32::MAX, f32::MIN];
    for i in 0..8 {
        let corner = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let clip = m * corner.extend(1.0);
        let ndc = clip.xyz() / clip.w;
        e = [
            e[0].min(ndc.x),
            e[1].max(ndc.x),
            e[2].min(ndc.y),
            e[3].max(ndc.y),
        ];
        z = [z[0].min(ndc.z), z[1].max(ndc.z)];
    }
    (e, z)
}

/// Every default camera mode at three aspects, straight and turned, each with a label:
/// the setups the framing tests sweep.
fn swept_setups() -> Vec<(CameraSetup, String)> {
    let mut setups = Vec::new();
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
                    ..Default::default()
                };
                setups.push((setup, format!("{mode} aspect {aspect} rotate {rotate}")));
            }
        }
    }
    setups
}

/// A box `w` × `h` × `d` centred at `at`, as a model.
fn box_model(size: Vec3, at: DVec3) -> Model {
    let unit = crate::scene::procedural::cube(1.0);
    SceneBuilder::new("box")
        .add(
            &unit,
            DMat4::from_translation(at) * DMat4::from_scale(size.as_dvec3() * 0.5),
        )
        .build()
}

#[test]
fn fit_framing_spans_the_frame_fraction_on_the_limiting_axis_at_any_scale() {
    // A tall model (a 1 × 6 × 1 post), a flat one and a cube, at three scales and far
    // from the origin: the projected box reaches FRAME_FILL on one axis, stays inside
    // on the other, and the numbers do not depend on the scale or the offset.
    for shape in [
        Vec3::new(1.0, 6.0, 1.0),
        Vec3::new(8.0, 0.5, 3.0),
        Vec3::ONE,
    ] {
        for (setup, label) in swept_setups() {
            let what = format!("{shape} {label}");
            let unit = box_model(shape, DVec3::ZERO);
            let (reference, _) =
                box_footprint(&unit.bounds, &frame(&unit.bounds, &setup, &[]).unwrap());
            let reach = reference.iter().fold(0.0f32, |m, v| m.max(v.abs()));
            assert!((reach - FRAME_FILL).abs() < 1e-3, "{what}: {reference:?}");
            for (scale, at) in [(1e-3, DVec3::ZERO), (1e4, DVec3::splat(-3e4))] {
                let m = box_model(shape * scale, at);
                let cam = frame(&m.bounds, &setup, &[]).unwrap();
                let (f, z) = box_footprint(&m.bounds, &cam);
                for k in 0..4 {
                    assert!((f[k] - reference[k]).abs() < 2e-3, "{what} ×{scale}: {f:?}");
                }
                assert!(z[0] >= 0.0 && z[1] <= 1.0, "{what} ×{scale}: depth {z:?}");
            }
        }
    }
}

#[test]
fn fit_framing_shows_a_tall_model_bigger_than_sphere_framing() {
    // Seen from the isometric direction the post's box is shorter on screen than its
    // bounding sphere (half-diagonal 3.08 vs 2.86 projected): sphere framing leaves
    // a margin, fit makes the height span exactly FRAME_FILL of the image.
    let post = box_model(Vec3::new(1.0, 6.0, 1.0), DVec3::ZERO);
    let setup = CameraSetup::default();
    let (fit, _) = box_footprint(&post.bounds, &frame(&post.bounds, &setup, &[]).unwrap());
    let sphere = CameraSetup {
        framing: Framing::Sphere,
        ..setup
    };
    let (loose, _) = box_footprint(&post.bounds, &frame(&post.bounds, &sphere, &[]).unwrap());
    let area = |e: [f32; 4]| (e[1] - e[0]) * (e[3] - e[2]);
    assert!(
        area(fit) > 1.15 * area(loose),
        "fit {fit:?} sphere {loose:?}"
    );
    assert!((fit[3] - FRAME_FILL).abs() < 1e-3, "{fit:?}");
    assert!(loose[3] < FRAME_FILL - 0.05, "{loose:?}");
}

#[test]
fn near_and_far_follow_a_model_moved_along_the_view_axis() {
    let m = box_model(Vec3::new(2.0, 1.0, 3.0), DVec3::ZERO);
    for mode in [
        CameraMode::Isometric,
        CameraMode::Orthographic,
        CameraMode::Perspective,
    ] {
        for framing in Framing::ALL {
            let still = CameraSetup {
                mode,
                framing,
                ..Default::default()
            };
            let (base, _) = box_footprint(&m.bounds, &frame(&m.bounds, &still, &[]).unwrap());
            for tz in [-10.0, -3.0, -0.5, 0.5, 1.0] {
                let setup = CameraSetup {
                    translate: Vec3::new(0.0, 0.0, tz),
                    ..still
                };
                let what = format!("{mode} {framing} translate z {tz}");
                let cam = frame(&m.bounds, &setup, &[]).unwrap();
                let (f, z) = box_footprint(&m.bounds, &cam);
                assert!(z[0] >= 0.0 && z[1] <= 1.0, "{what}: clip depth {z:?}");
                assert!(cam.near > 0.0 && cam.far > cam.near, "{what}");
                if cam.orthographic {
                    // Orthographic: moving along the view axis changes nothing on screen.
                    for k in 0..4 {
                        assert!((f[k] - base[k]).abs() < 1e-4, "{what}: {f:?} vs {base:?}");
                    }
                } else {
                    // Perspective: nearer is bigger, farther is smaller.
                    let (w, w0) = (f[1] - f[0], base[1] - base[0]);
                    assert!(
                        if tz > 0.0 { w > w0 } else { w < w0 },
                        "{what}: {w} vs {w0}"
                    );
                }
            }
        }
    }
}

/// A figure in T-pose from boxes: a torso, arms out to the sides, legs, a head; 1.8
/// tall and 1.8 across, thin everywhere (its box is mostly empty).
fn t_pose() -> Model {
    let unit = crate::scene::procedural::cube(1.0);
    let part = |size: DVec3, at: DVec3| DMat4::from_translation(at) * DMat4::from_scale(size * 0.5);
    SceneBuilder::new("T-pose")
        .add(
            &unit,
            part(DVec3::new(0.35, 0.7, 0.2), DVec3::new(0.0, 1.15, 0.0)),
        )
        .add(
            &unit,
            part(DVec3::new(1.8, 0.12, 0.12), DVec3::new(0.0, 1.4, 0.0)),
        )
        .add(
            &unit,
            part(DVec3::new(0.12, 0.8, 0.12), DVec3::new(-0.1, 0.4, 0.0)),
        )
        .add(
            &unit,
            part(DVec3::new(0.12, 0.8, 0.12), DVec3::new(0.1, 0.4, 0.0)),
        )
        .add(&unit, part(DVec3::splat(0.2), DVec3::new(0.0, 1.7, 0.0)))
        .build()
}

/// NDC (x, y) extents of every vertex of `model`.
fn vertex_footprint(model: &Model, cam: &CameraMatrices) -> [f32; 4] {
    let m = cam.clip_from_model();
    model
        .vertices
        .iter()
        .fold([f32::MAX, f32::MIN, f32::MAX, f32::MIN], |e, v| {
            let clip = m * Vec3::from_array(v.position).extend(1.0);
            let ndc = clip.xyz() / clip.w;
            [
                e[0].min(ndc.x),
                e[1].max(ndc.x),
                e[2].min(ndc.y),
                e[3].max(ndc.y),
            ]
        })
}

/// A T-posed robot covered 0.49× the frame three.js gives it: the fit used its box's
/// projected corners, and seen from the isometric direction the box of a figure with
/// its arms out is far larger than the figure. The fit now takes the model's own
/// vertices (the convex hull's bound): they span FRAME_FILL of the image on the
/// limiting axis, orthographic views are centred on them, and the figure is larger
/// than with the box fit.
#[test]
fn fit_framing_fits_the_models_own_vertices_not_its_box() {
    use crate::scene::frame_model;
    let figure = t_pose();
    let area = |e: [f32; 4]| (e[1] - e[0]) * (e[3] - e[2]);
    for (setup, what) in swept_setups() {
        let fitted = vertex_footprint(&figure, &frame_model(&figure, &setup).unwrap());
        let reach = fitted.iter().fold(0.0f32, |m, v| m.max(v.abs()));
        assert!((reach - FRAME_FILL).abs() < 1e-3, "{what}: {fitted:?}");
        if setup.mode != CameraMode::Perspective {
            assert!(
                (fitted[0] + fitted[1]).abs() < 1e-3 && (fitted[2] + fitted[3]).abs() < 1e-3,
                "{what}: not centred {fitted:?}"
            );
        }
        let boxed = vertex_footprint(&figure, &frame(&figure.bounds, &setup, &[]).unwrap());
        let gain = area(fitted) / area(boxed);
        println!("{what}: the vertex fit shows the figure {gain:.2}x the box fit's area");
        assert!(gain >= 1.0 - 1e-3, "{what}: {gain}");
        if setup == CameraSetup::default() {
            assert!(gain > 1.4, "the default still: {gain:.2}x");
        }
    }
}
