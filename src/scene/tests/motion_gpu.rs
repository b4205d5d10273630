//! The pose the GPU draws is the CPU's (issue #31: skins on the GPU): the vertex
//! buffer the runtime's skinning pass writes, read back, against [`Motion::pose`] in
//! `f64` (whose closed forms `motion.rs` checks), on a bent bar, a morphed triangle
//! under a moving pivot and the Fox's three clips (flat-shaded: its face normals are
//! computed on the GPU too). And the boxes the frame's culling projects for a GPU pose
//! hold every triangle of it.

use super::motion_fixture::{bend, one_channel, triangle_under_pivot, two_bone_bar};
use crate::nodes::registry;
use crate::runtime::{Gpu, PosedOn, Renderer};
use crate::scene::{load_model, Aabb, Model, Motion, Vertex};
use glam::Vec3;
use std::f32::consts::FRAC_1_SQRT_2;

fn motion(model: &Model) -> &Motion {
    model.motion.as_ref().expect("the model has clips")
}

/// The largest distance between the positions (and between the normals) of `a` and
/// `b`, and whether their uvs are the same.
fn differences(a: &[Vertex], b: &[Vertex]) -> (f32, f32, bool) {
    let d = |x: [f32; 3], y: [f32; 3]| (Vec3::from_array(x) - Vec3::from_array(y)).length();
    a.iter()
        .zip(b)
        .fold((0.0, 0.0, a.len() == b.len()), |(p, n, uv), (a, b)| {
            (
                p.max(d(a.position, b.position)),
                n.max(d(a.normal, b.normal)),
                uv && a.uv == b.uv,
            )
        })
}

/// Plays clip 0 (or `clip`) of `model` and checks the drawn pose at `times` against
/// the CPU's: positions within 1e-5 of the model's size, normals unit and within 1e-4.
fn drawn_is_the_cpu_pose(model: Model, clip: usize, times: &[f32]) {
    let size = model.bounds.size().max_element().max(1.0);
    let cpu = model.motion.clone().expect("moves");
    let gpu = Gpu::headless().unwrap_or_else(|e| panic!("no GPU adapter: {e}"));
    let computes = gpu.computes;
    let mut renderer = Renderer::new(gpu, model, registry()).expect("renderer");
    renderer.set_clip(Some(clip), 24.0).expect("clip");
    match renderer.playback().posed_on() {
        PosedOn::Gpu => assert!(computes),
        other => panic!("posed on {other:?}, though this adapter computes: {computes}"),
    }
    for &t in times {
        renderer.set_time(t);
        let drawn = renderer.drawn_vertices().expect("read back");
        let want = cpu.pose(Some(clip), t).vertices;
        let (position, normal, uv) = differences(&drawn, &want);
        let name = &renderer.model().name;
        assert!(
            position <= 1e-5 * size,
            "{name} t {t}: positions off by {position}"
        );
        assert!(normal <= 1e-4, "{name} t {t}: normals off by {normal}");
        assert!(uv, "{name} t {t}: the uvs are the rest pose's");
        for v in &drawn {
            let length = Vec3::from_array(v.normal).length();
            assert!(
                (length - 1.0).abs() < 1e-5,
                "{name} t {t}: a normal of length {length}"
            );
        }
    }
}

fn fox() -> Model {
    load_model(&super::assets_dir().join("Fox.glb")).expect("assets/Fox.glb")
}

#[test]
fn a_bent_bar_and_a_morphed_triangle_are_posed_on_the_gpu_as_on_the_cpu() {
    let (doc, root) = two_bone_bar(bend);
    let bar = doc.load(root).unwrap_or_else(|e| panic!("{e}"));
    drawn_is_the_cpu_pose(bar, 0, &[0.0, 0.25, 0.5, 1.0]);
    let (doc, root) = triangle_under_pivot(|doc| {
        let t = doc.floats(&[0.0, 1.0], "SCALAR");
        let w = doc.floats(&[0.0, 1.0], "SCALAR");
        let r = doc.floats(
            &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2],
            "VEC4",
        );
        let mut turn = one_channel("Turn", 0, "rotation", t, r, "LINEAR");
        let morph = one_channel("Morph", 1, "weights", t, w, "LINEAR");
        turn[0]["samplers"]
            .as_array_mut()
            .expect("samplers")
            .push(morph[0]["samplers"][0].clone());
        let mut channel = morph[0]["channels"][0].clone();
        channel["sampler"] = 1.into();
        turn[0]["channels"]
            .as_array_mut()
            .expect("channels")
            .push(channel);
        turn
    });
    let triangle = doc.load(root).unwrap_or_else(|e| panic!("{e}"));
    drawn_is_the_cpu_pose(triangle, 0, &[0.0, 0.25, 0.6, 1.0]);
}

#[test]
fn the_fox_walks_runs_and_surveys_on_the_gpu_as_on_the_cpu() {
    let fox = fox();
    for clip in 0..motion(&fox).clips().len() {
        drawn_is_the_cpu_pose(fox.clone(), clip, &[0.0, 0.4, 0.73, 100.0]);
    }
}

/// Whether each triangle of `posed` lies whole in one of `boxes` (its three corners
/// in the same box: boxes are convex).
fn held(model: &Model, posed: &[Vertex], boxes: &[Aabb]) -> usize {
    let inside = |b: &Aabb, v: u32| {
        let p = Vec3::from_array(posed[v as usize].position);
        p.cmpge(b.min).all() && p.cmple(b.max).all()
    };
    model
        .indices
        .chunks_exact(3)
        .filter(|t| !boxes.iter().any(|b| t.iter().all(|&v| inside(b, v))))
        .count()
}

#[test]
fn the_boxes_culling_projects_hold_every_triangle_of_the_pose() {
    let fox = fox();
    let m = motion(&fox);
    let reach = m.reach(&fox.indices);
    let boxes = |clip: Option<usize>, t: f32| {
        reach.boxes(
            &m.joint_matrices(clip, t),
            &m.morph_weights(clip, t),
            m.recentre(),
        )
    };
    for clip in 0..m.clips().len() {
        for step in 0..=20 {
            let t = m.clips()[clip].duration * step as f32 / 20.0;
            let b = boxes(Some(clip), t);
            let outside = held(&fox, &m.pose(Some(clip), t).vertices, &b);
            assert_eq!(
                outside, 0,
                "clip {clip} t {t}: {outside} triangles outside the boxes"
            );
            // A box a body part, not one round everything: each smaller than the pose.
            let pose = m.pose(Some(clip), t).bounds.size();
            let largest = b.iter().map(|b| b.size().length()).fold(0.0, f32::max);
            assert!(
                largest < pose.length(),
                "clip {clip} t {t}: a box of {largest}"
            );
        }
    }
    // A morph target's displacement is reached too.
    let (doc, root) = triangle_under_pivot(|doc| {
        let t = doc.floats(&[0.0, 1.0], "SCALAR");
        let w = doc.floats(&[0.0, 1.0], "SCALAR");
        one_channel("Morph", 1, "weights", t, w, "LINEAR")
    });
    let triangle = doc.load(root).unwrap_or_else(|e| panic!("{e}"));
    let m = motion(&triangle);
    let b = m.reach(&triangle.indices).boxes(
        &m.joint_matrices(Some(0), 1.0),
        &m.morph_weights(Some(0), 1.0),
        m.recentre(),
    );
    assert_eq!(held(&triangle, &m.pose(Some(0), 1.0).vertices, &b), 0);
}
