//! Motion in closed form (issue #31): skinned, morphed and animated glTF files built in
//! code whose poses are known exactly, and the Fox's clips. Broken motion data is in
//! `motion_broken.rs`.

use glam::{Mat4, Quat, Vec3};
use serde_json::json;

use super::motion_fixture::{bend, one_channel, triangle_under_pivot, two_bone_bar, world, Doc};
use crate::scene::{load_model, Model, Motion};

const EPS: f32 = 1e-5;

fn motion(model: &Model) -> &Motion {
    model.motion.as_ref().expect("the model has clips")
}

/// The rest pose a [`Motion`] gives is the model's vertices, bit for bit.
fn assert_rest_is_the_model(model: &Model) {
    let rest = motion(model).pose(None, 0.0);
    assert_eq!(rest.vertices.len(), model.vertices.len());
    let differ = rest
        .vertices
        .iter()
        .zip(&model.vertices)
        .position(|(a, b)| a != b);
    if let Some(i) = differ {
        panic!(
            "{}: vertex {i} of the rest pose is {:?}, the model's {:?}",
            model.name, rest.vertices[i], model.vertices[i]
        );
    }
}

/// Where linear blend skinning puts a bar vertex: bone 0 is the identity, bone 1 turns
/// by `angle` about Z around its joint at y = 1; the weights are the bar's.
fn bent_bar(p: Vec3, angle: f32) -> Vec3 {
    let j1 = Mat4::from_translation(Vec3::Y)
        * Mat4::from_rotation_z(angle)
        * Mat4::from_translation(-Vec3::Y);
    let w1 = if p.y < 0.75 {
        0.0
    } else if p.y < 1.25 {
        0.5
    } else {
        1.0
    };
    p * (1.0 - w1) + j1.transform_point3(p) * w1
}

#[test]
fn a_two_bone_bar_bends_by_the_closed_form() {
    let (doc, root) = two_bone_bar(bend);
    let model = doc.load(root).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    assert_rest_is_the_model(&model);
    let m = motion(&model);
    assert_eq!(m.clips().len(), 1);
    assert_eq!(m.clips()[0].name, "Bend");
    assert_eq!(m.clips()[0].duration, 1.0);
    // The mesh node's translation (100 along X) is ignored: the joints place it.
    for i in 0..model.vertices.len() {
        assert!(world(&model, &model.vertices, i).x.abs() <= 0.1 + EPS);
    }
    for (t, angle) in [(0.0, 0.0), (0.25, 45f32), (0.5, 90.0), (1.0, 180.0)] {
        let posed = m.pose(Some(0), t);
        for i in 0..model.vertices.len() {
            let rest = world(&model, &model.vertices, i);
            let want = bent_bar(rest, angle.to_radians());
            let got = world(&model, &posed.vertices, i);
            assert!(
                (got - want).abs().max_element() < EPS,
                "t {t}: vertex {rest}: {got} vs {want}"
            );
            // Turning about Z keeps the bar's +Z normals.
            let n = Vec3::from_array(posed.vertices[i].normal);
            assert!((n - Vec3::Z).length() < EPS, "t {t}: normal {n}");
        }
    }
    // At 90° the tip (y = 2) lies one unit left of the joint.
    let posed = m.pose(Some(0), 0.5);
    let tip = (0..posed.vertices.len())
        .map(|i| world(&model, &posed.vertices, i))
        .fold(f32::INFINITY, |a, p| a.min(p.x));
    assert!((tip - (-1.0)).abs() < 0.1 + EPS, "{tip}");
}

/// The palette and bindings a GPU pass would use give the same pose.
#[test]
fn joint_matrices_and_bindings_reproduce_the_pose() {
    let (doc, root) = two_bone_bar(bend);
    let model = doc.load(root).unwrap();
    let m = motion(&model);
    let posed = m.pose(Some(0), 0.3);
    let palette = m.joint_matrices(Some(0), 0.3);
    let b = m.bindings();
    assert_eq!(b.len(), model.vertices.len());
    for v in 0..b.len() {
        let local = b.local_position(v);
        let p: Vec3 = b
            .influences(v)
            .iter()
            .map(|i| palette[i.matrix as usize].transform_point3(local) * i.weight)
            .sum();
        assert!((p - Vec3::from_array(posed.vertices[v].position)).length() < EPS);
        let total: f32 = b.influences(v).iter().map(|i| i.weight).sum();
        assert!((total - 1.0).abs() < 1e-6);
    }
}

/// A triangle whose node is translated along X by `animations`' clip: its first
/// corner's world position at `t`.
fn corner_at(doc: &Doc, root: serde_json::Value, times: &[f32]) -> Vec<f32> {
    let model = doc.load(root).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let m = motion(&model);
    let first = (0..model.vertices.len())
        .find(|&i| world(&model, &model.vertices, i).abs().max_element() < EPS)
        .expect("the corner at the origin");
    times
        .iter()
        .map(|&t| world(&model, &m.pose(Some(0), t).vertices, first).x)
        .collect()
}

#[test]
fn a_step_channel_holds_its_value_between_keys() {
    let (doc, root) = triangle_under_pivot(|doc| {
        let t = doc.floats(&[0.0, 1.0, 2.0], "SCALAR");
        let v = doc.floats(&[0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 10.0, 0.0, 0.0], "VEC3");
        one_channel("Step", 1, "translation", t, v, "STEP")
    });
    let got = corner_at(&doc, root, &[0.0, 0.5, 0.999, 1.0, 1.5, 1.999, 2.0, 7.0]);
    assert_eq!(got, [0.0, 0.0, 0.0, 5.0, 5.0, 5.0, 10.0, 10.0]);
}

/// glTF 2.0 Appendix C, written out independently of the loader: keys `(t, in, value,
/// out)`, tangents scaled by the interval.
fn reference_hermite(keys: &[(f32, f32, f32, f32)], t: f32) -> f32 {
    if t <= keys[0].0 {
        return keys[0].2;
    }
    if t >= keys[keys.len() - 1].0 {
        return keys[keys.len() - 1].2;
    }
    let k = keys
        .windows(2)
        .position(|w| t >= w[0].0 && t < w[1].0)
        .unwrap();
    let (a, b) = (keys[k], keys[k + 1]);
    let td = f64::from(b.0 - a.0);
    let s = (f64::from(t) - f64::from(a.0)) / td;
    let p0 = f64::from(a.2);
    let m0 = td * f64::from(a.3);
    let p1 = f64::from(b.2);
    let m1 = td * f64::from(b.1);
    let v = (2.0 * s.powi(3) - 3.0 * s.powi(2) + 1.0) * p0
        + (s.powi(3) - 2.0 * s.powi(2) + s) * m0
        + (-2.0 * s.powi(3) + 3.0 * s.powi(2)) * p1
        + (s.powi(3) - s.powi(2)) * m1;
    v as f32
}

#[test]
fn a_cubic_spline_channel_matches_a_reference_hermite() {
    // Unequal intervals (2 s, then 0.5 s), so scaling the tangents by td matters.
    let keys = [
        (0.0, 9.0, 0.0, 3.0),
        (2.0, -1.0, 4.0, 2.0),
        (2.5, 6.0, 1.0, -7.0),
    ];
    let (doc, root) = triangle_under_pivot(|doc| {
        let t = doc.floats(&keys.map(|k| k.0), "SCALAR");
        let v: Vec<f32> = keys
            .iter()
            .flat_map(|&(_, a, v, b)| [a, 0.0, 0.0, v, 0.0, 0.0, b, 0.0, 0.0])
            .collect();
        let v = doc.floats(&v, "VEC3");
        one_channel("Cubic", 1, "translation", t, v, "CUBICSPLINE")
    });
    let times = [0.0, 0.3, 1.0, 1.7, 2.0, 2.1, 2.25, 2.49, 2.5, 3.0];
    let got = corner_at(&doc, root, &times);
    for (t, x) in times.iter().zip(got) {
        let want = reference_hermite(&keys, *t);
        assert!((x - want).abs() < EPS, "t {t}: {x} vs {want}");
    }
}

#[test]
fn a_cubic_spline_rotation_comes_out_normalised() {
    let (doc, root) = two_bone_bar(|doc| {
        let t = doc.floats(&[0.0, 1.0], "SCALAR");
        let q = Quat::from_rotation_z(1.0).to_array();
        let mut v = vec![0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.3, 0.0];
        v.extend([0.0, 0.0, 0.3, 0.0]);
        v.extend(q);
        v.extend([0.0, 0.0, 0.3, 0.0]);
        let v = doc.floats(&v, "VEC4");
        one_channel("Spline", 1, "rotation", t, v, "CUBICSPLINE")
    });
    let model = doc.load(root).unwrap();
    for t in [0.2, 0.5, 0.8] {
        let posed = motion(&model).pose(Some(0), t);
        // A unit rotation keeps the tip row 0.2 wide.
        let tips: Vec<Vec3> = (0..posed.vertices.len())
            .filter(|&i| (world(&model, &model.vertices, i).y - 2.0).abs() < EPS)
            .map(|i| world(&model, &posed.vertices, i))
            .collect();
        assert_eq!(tips.len(), 2);
        assert!(((tips[0] - tips[1]).length() - 0.2).abs() < EPS, "t {t}");
    }
}

#[test]
fn an_animated_morph_weight_moves_by_the_weighted_delta() {
    let (doc, mut root) = triangle_under_pivot(|doc| {
        let t = doc.floats(&[0.0, 1.0], "SCALAR");
        let w = doc.floats(&[0.0, 1.0], "SCALAR");
        one_channel("Morph", 1, "weights", t, w, "LINEAR")
    });
    // The node's weights override the mesh's (0): at rest the corner is at 0.75.
    root["nodes"][1]["weights"] = json!([0.75]);
    let model = doc.load(root).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    assert_rest_is_the_model(&model);
    let corner = |vertices: &[crate::scene::Vertex]| {
        (0..vertices.len())
            .map(|i| world(&model, vertices, i))
            .find(|p| p.x.abs() < EPS && p.y.abs() < EPS)
            .expect("the morphed corner")
    };
    assert!((corner(&model.vertices).z - 0.75).abs() < EPS);
    let m = motion(&model);
    for (t, w) in [(0.25, 0.25), (0.5, 0.5), (2.0, 1.0)] {
        let z = corner(&m.pose(Some(0), t).vertices).z;
        assert!((z - w).abs() < EPS, "t {t}: {z}");
        assert!((m.morph_weights(Some(0), t)[0] - w).abs() < EPS);
    }
}

/// Eight influences over JOINTS_0/WEIGHTS_0 (unsigned bytes, normalised) and
/// JOINTS_1/WEIGHTS_1 (unsigned shorts, normalised): joint j moves by j along X, so
/// a vertex moves by its weighted mean joint index.
#[test]
fn eight_influences_from_two_weight_sets_blend() {
    let mut doc = Doc::default();
    let positions = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let pos = doc.floats(&positions, "VEC3");
    let joints0 = doc.bytes(&[0, 1, 2, 3].repeat(3), "VEC4", false);
    let joints1 = doc.bytes(&[4, 5, 6, 7].repeat(3), "VEC4", false);
    let w0: Vec<u8> = (0..3).flat_map(|v| [10 + v, 20, 30, 40]).collect();
    let w1: Vec<u16> = (0..3u16)
        .flat_map(|v| [257 * (50 + v), 257 * 10, 257 * 3, 257 * 5])
        .collect();
    let weights0 = doc.bytes(&w0, "VEC4", true);
    let weights1 = doc.shorts(&w1, "VEC4", true);
    let t = doc.floats(&[0.0, 1.0], "SCALAR");
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    for j in 0..8 {
        let v = doc.floats(&[0.0, 0.0, 0.0, j as f32, 0.0, 0.0], "VEC3");
        samplers.push(json!({"input": t, "output": v}));
        channels.push(json!({"sampler": j, "target": {"node": j, "path": "translation"}}));
    }
    let mut nodes: Vec<serde_json::Value> =
        (0..8).map(|j| json!({"name": format!("j{j}")})).collect();
    nodes.push(json!({"mesh": 0, "skin": 0}));
    let root = json!({
        "scene": 0, "scenes": [{"nodes": (0..9).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {
            "POSITION": pos, "JOINTS_0": joints0, "WEIGHTS_0": weights0,
            "JOINTS_1": joints1, "WEIGHTS_1": weights1
        }}]}],
        "skins": [{"joints": (0..8).collect::<Vec<_>>()}],
        "animations": [{"name": "Spread", "samplers": samplers, "channels": channels}]
    });
    let model = doc.load(root).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    assert_rest_is_the_model(&model);
    let m = motion(&model);
    let posed = m.pose(Some(0), 1.0);
    for i in 0..model.vertices.len() {
        assert_eq!(m.bindings().influences(i).len(), 8);
        let rest = world(&model, &model.vertices, i);
        let v = (0..3)
            .find(|&v| (Vec3::from_slice(&positions[3 * v..]) - rest).length() < EPS)
            .unwrap();
        let w: Vec<f32> = w0[4 * v..4 * v + 4]
            .iter()
            .map(|&c| f32::from(c) / 255.0)
            .chain(w1[4 * v..4 * v + 4].iter().map(|&c| f32::from(c) / 65535.0))
            .collect();
        let sum: f32 = w.iter().sum();
        let shift: f32 = w.iter().enumerate().map(|(j, w)| j as f32 * w / sum).sum();
        let got = world(&model, &posed.vertices, i);
        assert!(
            (got - (rest + Vec3::X * shift)).length() < EPS,
            "vertex {v}: {got} vs {rest} + {shift}"
        );
    }
}

#[test]
fn time_past_a_clips_end_holds_its_last_pose() {
    let (doc, root) = two_bone_bar(bend);
    let model = doc.load(root).unwrap();
    let m = motion(&model);
    let end = m.clips()[0].duration;
    assert_eq!(
        m.pose(Some(0), end + 5.0).vertices,
        m.pose(Some(0), end).vertices
    );
    assert_eq!(
        m.pose(Some(0), -3.0).vertices,
        m.pose(Some(0), 0.0).vertices
    );
    let fox = fox();
    let m = motion(&fox);
    for c in 0..m.clips().len() {
        let end = m.clips()[c].duration;
        assert_eq!(
            m.pose(Some(c), end + 5.0).vertices,
            m.pose(Some(c), end).vertices
        );
    }
}

#[test]
fn an_animated_node_without_a_mesh_moves_its_child_mesh() {
    let (doc, root) = triangle_under_pivot(|doc| {
        let t = doc.floats(&[0.0, 2.0], "SCALAR");
        let q = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2).to_array();
        let r = doc.floats(&[[0.0, 0.0, 0.0, 1.0], q].concat(), "VEC4");
        one_channel("Turn", 0, "rotation", t, r, "LINEAR")
    });
    let model = doc.load(root).unwrap();
    assert_rest_is_the_model(&model);
    let posed = motion(&model).pose(Some(0), 2.0);
    let turn = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    for i in 0..model.vertices.len() {
        let want = turn * world(&model, &model.vertices, i);
        let got = world(&model, &posed.vertices, i);
        assert!((got - want).length() < EPS, "{got} vs {want}");
        let n = Vec3::from_array(posed.vertices[i].normal);
        assert!((n - turn * Vec3::Z).length() < EPS, "normal {n}");
    }
}

#[test]
fn cameras_and_lights_a_clip_would_move_stay_at_rest_with_a_warning() {
    let (doc, mut root) = triangle_under_pivot(|doc| {
        let t = doc.floats(&[0.0, 1.0], "SCALAR");
        let v = doc.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0], "VEC3");
        one_channel("Slide", 0, "translation", t, v, "LINEAR")
    });
    root["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.1}}]);
    root["nodes"][0]["children"] = json!([1, 2]);
    root["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "eye", "camera": 0}));
    let model = doc.load(root).unwrap();
    assert_eq!(
        model.warnings,
        ["animation \"Slide\" moves 1 cameras or lights; they stay where they are at rest (only the model's geometry is posed)"]
    );
    assert_eq!(model.cameras.len(), 1);
}

fn fox() -> Model {
    load_model(&super::assets_dir().join("Fox.glb")).expect("assets/Fox.glb")
}

#[test]
fn the_fox_has_its_three_clips_and_its_rest_pose_is_the_model() {
    let fox = fox();
    assert!(fox.warnings.is_empty(), "{:?}", fox.warnings);
    let m = motion(&fox);
    let names: Vec<&str> = m.clips().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["Survey", "Walk", "Run"]);
    for c in m.clips() {
        assert!(c.duration > 0.5 && c.duration < 5.0, "{c:?}");
    }
    assert_rest_is_the_model(&fox);
}

#[test]
fn the_foxs_normals_stay_unit_length_in_every_clip() {
    let fox = fox();
    let m = motion(&fox);
    for c in 0..m.clips().len() {
        let d = m.clips()[c].duration;
        for k in 0..=8 {
            let t = d * k as f32 / 8.0;
            let posed = m.pose(Some(c), t);
            assert_eq!(posed.vertices.len(), fox.vertices.len());
            for (i, v) in posed.vertices.iter().enumerate() {
                let n = Vec3::from_array(v.normal);
                assert!(
                    (n.length() - 1.0).abs() < EPS,
                    "clip {c} t {t} vertex {i}: {n}"
                );
                assert!(Vec3::from_array(v.position).is_finite());
                assert_eq!(v.uv, fox.vertices[i].uv);
            }
            // The Fox has no NORMAL: every corner keeps its posed face's normal.
            for tri in fox.indices.chunks_exact(3) {
                let [a, b, c] =
                    [0, 1, 2].map(|k| Vec3::from_array(posed.vertices[tri[k] as usize].position));
                let face = (b - a).cross(c - a).normalize();
                for &i in tri {
                    assert!(Vec3::from_array(posed.vertices[i as usize].normal).dot(face) > 0.999);
                }
            }
        }
    }
    // Walking moves the legs: a mid-clip pose is not the rest pose.
    let walk = m.clip_named("Walk").unwrap();
    assert_ne!(m.pose(Some(walk), 0.3).vertices, fox.vertices);
}

#[test]
fn the_foxs_walk_bounds_hold_every_sampled_pose() {
    let fox = fox();
    let m = motion(&fox);
    let walk = m.clip_named("Walk").unwrap();
    let fps = 30.0;
    let bounds = m.clip_bounds(Some(walk), fps);
    let d = m.clips()[walk].duration;
    let frames = (d * fps).ceil() as usize;
    for f in 0..=frames {
        let t = (f as f32 / fps).min(d);
        for v in m.pose(Some(walk), t).vertices {
            let p = Vec3::from_array(v.position);
            assert!(
                p.cmpge(bounds.min).all() && p.cmple(bounds.max).all(),
                "t {t}: {p} outside {bounds:?}"
            );
        }
    }
    // No clip: the rest bounds.
    assert_eq!(m.clip_bounds(None, fps), fox.bounds);
}
