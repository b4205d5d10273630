//! Broken motion data is never a panic: a channel that cannot be played is dropped
//! with a warning naming the animation, the channel, its node and property, and what
//! is wrong (the rest of its clip still plays); a skin that cannot be used leaves its
//! mesh drawn unskinned, with a warning; only motion data beyond its budget is an
//! error.

use serde_json::{json, Value};

use super::motion_fixture::{bend, one_channel, triangle_under_pivot, two_bone_bar, Doc};
use crate::scene::{LoadOptions, Model};

/// Loads the file, which must load, and returns it with its warnings printed.
fn loads(doc: &Doc, root: Value) -> Model {
    let model = doc.load(root).unwrap_or_else(|e| panic!("{e}"));
    for w in &model.warnings {
        println!("warning: {w}");
    }
    model
}

fn assert_warned(model: &Model, needles: &[&str]) {
    assert!(
        model
            .warnings
            .iter()
            .any(|w| needles.iter().all(|n| w.contains(n))),
        "no warning with {needles:?}: {:?}",
        model.warnings
    );
}

/// The bar with bone 1's rotation keyed by `times` and `values` (`interpolation`).
fn bar_keyed(times: &[f32], values: &[f32], interpolation: &'static str) -> (Doc, Value) {
    two_bone_bar(|doc| {
        let t = doc.floats(times, "SCALAR");
        let v = doc.floats(values, "VEC4");
        one_channel("Bend", 1, "rotation", t, v, interpolation)
    })
}

const TWO_TURNS: [f32; 12] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];

#[test]
fn input_times_not_increasing_drop_the_channel_and_its_empty_clip() {
    let (doc, root) = bar_keyed(&[0.0, 1.0, 0.5], &TWO_TURNS, "LINEAR");
    let model = loads(&doc, root);
    assert_warned(
        &model,
        &[
            "animation \"Bend\" channel 0 (node \"bone1\", rotation): sampler input times not increasing at key 2",
            "the channel is ignored",
        ],
    );
    assert_warned(
        &model,
        &["animation \"Bend\" has no channel that can be played"],
    );
    assert!(model.motion.is_none());
}

#[test]
fn a_bad_channel_leaves_the_rest_of_its_clip_playing() {
    let (doc, mut root) = two_bone_bar(|doc| {
        let mut anim = bend(doc);
        let bad_t = doc.floats(&[0.0, f32::NAN], "SCALAR");
        let v = doc.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0], "VEC3");
        anim[0]["samplers"]
            .as_array_mut()
            .unwrap()
            .push(json!({"input": bad_t, "output": v}));
        anim[0]["channels"]
            .as_array_mut()
            .unwrap()
            .push(json!({"sampler": 1, "target": {"node": 0, "path": "translation"}}));
        anim
    });
    root["nodes"][0]["name"] = json!("bone0");
    let model = loads(&doc, root);
    assert_warned(
        &model,
        &["animation \"Bend\" channel 1 (node \"bone0\", translation): sampler input time at key 1 is not finite"],
    );
    let m = model
        .motion
        .as_ref()
        .expect("the clip plays with its good channel");
    assert_ne!(m.pose(Some(0), 1.0).vertices, model.vertices);
}

#[test]
fn output_counts_that_do_not_match_the_keys_drop_the_channel() {
    // Three keys, two rotations.
    let (doc, root) = bar_keyed(&[0.0, 0.5, 1.0], &TWO_TURNS[..8], "LINEAR");
    assert_warned(
        &loads(&doc, root),
        &[
            "channel 0 (node \"bone1\", rotation): the sampler output has 2 elements for 3 keys",
            "needs 3 (1 per key)",
        ],
    );
    // A cubic spline needs in-tangent, value and out-tangent per key.
    let (doc, root) = bar_keyed(&[0.0, 1.0], &TWO_TURNS[..8], "CUBICSPLINE");
    assert_warned(
        &loads(&doc, root),
        &["the sampler output has 2 elements for 2 keys; CUBICSPLINE interpolation needs 6 (3 per key)"],
    );
}

#[test]
fn non_finite_and_zero_length_keys_drop_the_channel() {
    let mut nan = TWO_TURNS;
    nan[5] = f32::NAN;
    let (doc, root) = bar_keyed(&[0.0, 1.0, 2.0], &nan, "LINEAR");
    assert_warned(
        &loads(&doc, root),
        &["rotation): the sampler output value at key 1 is not finite"],
    );
    let mut zero = TWO_TURNS;
    zero[4..8].fill(0.0);
    let (doc, root) = bar_keyed(&[0.0, 1.0, 2.0], &zero, "STEP");
    assert_warned(
        &loads(&doc, root),
        &["the rotation at key 1 has zero length"],
    );
}

#[test]
fn a_channel_naming_a_missing_node_sampler_or_path_is_dropped() {
    for (case, edit, needle) in [
        (
            "node",
            json!({"sampler": 0, "target": {"node": 99, "path": "rotation"}}),
            "its target node 99 does not exist (the file has 3 nodes)",
        ),
        (
            "sampler",
            json!({"sampler": 5, "target": {"node": 1, "path": "rotation"}}),
            "its sampler 5 does not exist",
        ),
        (
            "path",
            json!({"sampler": 0, "target": {"node": 1, "path": "pointer"}}),
            "its target path is not one glTF 2.0 animates",
        ),
    ] {
        let (doc, mut root) = two_bone_bar(bend);
        root["animations"][0]["channels"]
            .as_array_mut()
            .unwrap()
            .push(edit);
        let model = loads(&doc, root);
        assert_warned(
            &model,
            &[
                "animation \"Bend\" channel 1: ",
                needle,
                "the channel is ignored",
            ],
        );
        assert!(
            model.motion.is_some(),
            "{case}: the good channel still plays"
        );
    }
    // A sampler naming an accessor that does not exist: its channel goes, the file loads.
    let (doc, mut root) = two_bone_bar(bend);
    root["animations"][0]["samplers"][0]["output"] = json!(999);
    let model = loads(&doc, root);
    assert_warned(
        &model,
        &[
            "animation \"Bend\" channel 0: its sampler 0 is invalid",
            "output",
        ],
    );
    assert!(model.motion.is_none());
}

#[test]
fn a_second_channel_for_the_same_property_and_weights_without_targets_are_ignored() {
    let (doc, mut root) = two_bone_bar(bend);
    let channels = root["animations"][0]["channels"].as_array_mut().unwrap();
    channels.push(json!({"sampler": 0, "target": {"node": 1, "path": "rotation"}}));
    channels.push(json!({"sampler": 0, "target": {"node": 0, "path": "weights"}}));
    let model = loads(&doc, root);
    assert_warned(
        &model,
        &["channel 1 (node \"bone1\", rotation): the animation already has a channel"],
    );
    assert_warned(
        &model,
        &["channel 2 (node \"bone0\", weights): the node has no mesh with morph targets"],
    );
    assert!(model.motion.is_some());
}

#[test]
fn joint_indices_past_the_skin_are_left_out_with_a_warning() {
    let (doc, mut root) = two_bone_bar(bend);
    // Two joints only: the skin now lists one, so every influence of joint 1 is past it.
    root["skins"][0]["joints"] = json!([0]);
    let model = loads(&doc, root);
    assert_warned(
        &model,
        &[
            "mesh 'bar' primitive 0: ",
            "joint influences name a joint past the skin's 1 joints",
        ],
    );
    // The rows that followed bone 1 alone have no weight left: they follow the mesh node.
    assert_warned(
        &model,
        &["vertices have no usable joint weight and follow their node unskinned"],
    );
    for w in &model.warnings {
        assert!(!w.contains("panic"));
    }
}

#[test]
fn a_skin_with_too_few_inverse_bind_matrices_is_drawn_unskinned() {
    let (mut doc, mut root) = two_bone_bar(bend);
    let one = doc.floats(&super::motion_fixture::mat(glam::Mat4::IDENTITY), "MAT4");
    root["skins"][0]["inverseBindMatrices"] = json!(one);
    let model = loads(&doc, root);
    assert_warned(
        &model,
        &["node \"bar\": its skin 0 cannot be used (it has 1 inverse bind matrices for 2 joints); its mesh is drawn unskinned, placed by the node"],
    );
    // Placed by the node: 100 along X.
    let x = model.origin.x;
    assert!((x - 100.0).abs() < 1e-6, "{x}");
}

#[test]
fn morph_weight_counts_that_do_not_match_the_targets_are_warnings() {
    let (doc, mut root) = triangle_under_pivot(|doc| {
        let t = doc.floats(&[0.0, 1.0], "SCALAR");
        let w = doc.floats(&[0.0, 1.0, 0.5, 0.5], "SCALAR");
        one_channel("Morph", 1, "weights", t, w, "LINEAR")
    });
    root["meshes"][0]["weights"] = json!([0.5, 0.5]);
    let model = loads(&doc, root);
    assert_warned(
        &model,
        &["node \"triangle\": the mesh's 2 morph weights are for 1 morph targets"],
    );
    assert_warned(
        &model,
        &["animation \"Morph\" channel 0 (node \"triangle\", weights): the sampler output has 4 elements for 2 keys", "needs 2 (1 per key)"],
    );
}

/// A key count of a billion declared by a sparse accessor without data: a few bytes
/// of file that would have the loader read 4 GB of times. The motion budget refuses
/// it before a key is read (an error naming the animation and the flag), fast.
#[test]
fn a_billion_keys_are_refused_by_the_budget_not_allocated() {
    let (mut doc, mut root) = two_bone_bar(bend);
    let huge = doc.sparse_scalars(1_000_000_000);
    root["animations"][0]["samplers"][0]["input"] = json!(huge);
    let start = std::time::Instant::now();
    let e = doc.load(root).unwrap_err().to_string();
    assert!(start.elapsed().as_secs() < 5, "{:?}", start.elapsed());
    assert!(
        e.starts_with("rig.gltf: ")
            && e.contains("animation \"Bend\"")
            && e.contains("motion data")
            && e.contains("--max-memory"),
        "{e}"
    );
}

/// A thousand morph targets sharing one accessor: each is read (and kept) for every
/// vertex, so the budget, here the model's own (`--max-memory`, twice the file),
/// refuses the file rather than letting a shared accessor multiply without bound.
#[test]
fn morph_targets_sharing_an_accessor_count_against_the_budget() {
    let (doc, mut root) = triangle_under_pivot(|_| json!([]));
    let delta = root["meshes"][0]["primitives"][0]["targets"][0].clone();
    root["meshes"][0]["primitives"][0]["targets"] = json!(vec![delta; 1000]);
    root["meshes"][0]["weights"] = json!(vec![0.0; 1000]);
    assert!(doc.load(root.clone()).is_ok(), "within the default budget");
    let tight = LoadOptions {
        max_bytes: 2 * doc.gltf(root.clone()).len() as u64,
        ..LoadOptions::default()
    };
    let e = doc.load_with(root, &tight).unwrap_err().to_string();
    assert!(
        e.starts_with("rig.gltf: ") && e.contains("morph target") && e.contains("motion data"),
        "{e}"
    );
}
