//! The glTF extensions' edge cases, at the loader (#35): meshopt filters, quantized
//! meshes under a non-uniform node scale, KTX2 textures with and without a fallback,
//! corrupt or truncated compressed data (a clear error, never a panic), decoding held
//! to `--max-memory`, and extensions required or used that inkgraph does not know.
//! The fixtures are glTF-Transform's (`tests/data/gltf_transform/`), some rewritten here.

mod common;

use common::glb::{join_glb, split_glb};

use std::path::PathBuf;

use glam::Vec3;
use inkgraph::scene::gltf_extensions::{Support, EXTENSIONS};
use inkgraph::scene::{
    gltf_facts, load_model, load_model_from_bytes, load_model_with, LoadOptions, Model,
};
use serde_json::{json, Value};

fn data(name: &str) -> PathBuf {
    common::root().join("tests/data/gltf_transform").join(name)
}

fn bytes(name: &str) -> Vec<u8> {
    std::fs::read(data(name)).expect("fixture")
}

/// The fixture `name` with its JSON changed by `edit`, loaded from memory.
fn load_edited(name: &str, edit: impl FnOnce(&mut Value, &mut Vec<u8>)) -> Result<Model, String> {
    let (mut json, mut bin) = split_glb(&bytes(name));
    edit(&mut json, &mut bin);
    load_model_from_bytes(&join_glb(&json, &bin), name).map_err(|e| e.to_string())
}

/// World positions and normals of every vertex.
fn points(model: &Model) -> Vec<(Vec3, Vec3)> {
    let origin = model.origin.as_vec3();
    model
        .vertices
        .iter()
        .map(|v| {
            (
                Vec3::from_array(v.position) + origin,
                Vec3::from_array(v.normal),
            )
        })
        .collect()
}

/// The largest distance from a vertex of `a` to the nearest vertex of `b` (their
/// orders differ: meshopt reorders vertices), in position and, weighted by `size`,
/// in normal: each vertex of one has its twin in the other.
fn farthest_twin(a: &[(Vec3, Vec3)], b: &[(Vec3, Vec3)], size: f32) -> f32 {
    let distance =
        |p: &(Vec3, Vec3), q: &(Vec3, Vec3)| p.0.distance(q.0).max(p.1.distance(q.1) * size);
    a.iter()
        .map(|p| {
            b.iter()
                .map(|q| distance(p, q))
                .fold(f32::INFINITY, f32::min)
        })
        .fold(0.0, f32::max)
}

/// Size of a model: the diagonal of its bounds.
fn diagonal(model: &Model) -> f32 {
    let p = points(model);
    let (lo, hi) = p
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), (x, _)| {
            (lo.min(*x), hi.max(*x))
        });
    lo.distance(hi)
}

#[test]
fn meshopt_octahedral_normals_decode_to_the_box_normals() {
    // The box's normals are byte-quantized and octahedral-filtered: a wrong filter
    // would turn them by far more than the 1/127 that 8 bits allow.
    let original = load_model(&data("box_webp_lossless.glb")).unwrap();
    let meshopt = load_model(&data("box_meshopt.glb")).unwrap();
    let size = diagonal(&original);
    let far = farthest_twin(&points(&meshopt), &points(&original), size) / size;
    assert!(far < 0.02, "a vertex is {far} of the size from its twin");
}

#[test]
fn meshopt_clips_with_quaternion_and_exponential_filters_pose_like_the_fox() {
    // Rotations are quaternion-filtered shorts, translations exponential-filtered:
    // the Walk at 0.4 s must put every vertex where the float Fox puts it.
    let pose = |name: &str| {
        let mut model = load_model(&data(name)).unwrap();
        let motion = model.motion.take().expect("the Fox moves");
        let walk = motion.clip_named("Walk").expect("Walk");
        model.vertices = motion.pose(Some(walk), 0.4).vertices;
        model
    };
    let original = pose("fox.glb");
    let meshopt = pose("fox_meshopt.glb");
    let size = diagonal(&original);
    let far = farthest_twin(&points(&meshopt), &points(&original), 0.0) / size;
    // 14-bit positions, 16-bit rotations: a few 1/10000 of the size.
    assert!(
        far < 0.003,
        "a posed vertex is {far} of the size from its twin"
    );
}

#[test]
fn quantized_mesh_under_a_non_uniform_node_scale_matches_the_float_one() {
    // A parent node scaling (3, 1, 0.25) over the quantization's own node transform:
    // positions scale, and normals (bytes) must follow the inverse transpose.
    let under_scale = |json: &mut Value, _: &mut Vec<u8>| {
        let roots = json["scenes"][0]["nodes"].clone();
        let nodes = json["nodes"].as_array_mut().unwrap();
        nodes.push(json!({ "scale": [3.0, 1.0, 0.25], "children": roots }));
        let parent = nodes.len() - 1;
        json["scenes"][0]["nodes"] = json!([parent]);
    };
    let original = load_edited("box_webp_lossless.glb", under_scale).unwrap();
    let quantized = load_edited("box_quantize.glb", under_scale).unwrap();
    let size = diagonal(&original);
    let far = farthest_twin(&points(&quantized), &points(&original), size) / size;
    assert!(far < 0.01, "a vertex is {far} of the size from its twin");
    let tilted = points(&original)
        .iter()
        .any(|(_, n)| n.x.abs() > 0.1 && n.x.abs() < 0.99);
    assert!(!tilted, "a box's normals stay axis-aligned under a scale");
}

#[test]
fn truncated_meshopt_data_is_a_clear_error() {
    let cut = |json: &mut Value, _: &mut Vec<u8>| {
        for view in json["bufferViews"].as_array_mut().unwrap() {
            if let Some(m) = view["extensions"].get_mut("EXT_meshopt_compression") {
                let length = m["byteLength"].as_u64().unwrap();
                m["byteLength"] = json!(length / 2);
            }
        }
    };
    let e = load_edited("fox_meshopt.glb", cut).expect_err("half the data");
    assert!(
        e.contains("fox_meshopt.glb") && e.contains("bufferView"),
        "{e}"
    );
    assert!(e.contains("meshoptimizer cannot decode it"), "{e}");
}

#[test]
fn garbage_meshopt_data_is_a_clear_error() {
    let garbage = |_: &mut Value, bin: &mut Vec<u8>| bin.iter_mut().for_each(|b| *b = 0x5a);
    let e = load_edited("fox_meshopt.glb", garbage).expect_err("garbage");
    assert!(e.contains("meshoptimizer cannot decode it"), "{e}");
}

#[test]
fn meshopt_data_outside_its_buffer_is_a_clear_error() {
    let (json, _) = split_glb(&bytes("fox_meshopt.glb"));
    let first = json["bufferViews"]
        .as_array()
        .unwrap()
        .iter()
        .position(|v| v["extensions"].get("EXT_meshopt_compression").is_some())
        .expect("a compressed view");
    let outside = |json: &mut Value, _: &mut Vec<u8>| {
        let m = &mut json["bufferViews"][first]["extensions"]["EXT_meshopt_compression"];
        m["byteOffset"] = json!(u32::MAX);
    };
    let e = load_edited("fox_meshopt.glb", outside).expect_err("outside");
    let view = format!("bufferView {first}");
    assert!(
        e.contains(&view) && e.contains("lies outside the buffer"),
        "{e}"
    );
}

#[test]
fn a_truncated_compressed_file_is_a_clear_error() {
    for name in ["fox_meshopt.glb", "fox_quantize.glb", "box_webp.glb"] {
        let whole = bytes(name);
        for keep in [whole.len() / 3, whole.len() - 100] {
            let e = load_model_from_bytes(&whole[..keep], name)
                .expect_err("truncated")
                .to_string();
            assert!(
                e.contains(name) && e.contains("truncated"),
                "{name} cut to {keep}: {e}"
            );
        }
    }
}

#[test]
fn decoding_is_held_to_the_memory_budget_before_it_allocates() {
    // A compressed view claiming 2^31 vertices of 64 bytes: refused from the count,
    // not by running out of memory.
    let huge = |json: &mut Value, _: &mut Vec<u8>| {
        for view in json["bufferViews"].as_array_mut().unwrap() {
            if let Some(m) = view["extensions"].get_mut("EXT_meshopt_compression") {
                m["count"] = json!(1u64 << 31);
                m["byteStride"] = json!(64);
                m["mode"] = json!("ATTRIBUTES");
                m["filter"] = json!("NONE");
            }
        }
    };
    let e = load_edited("fox_meshopt.glb", huge).expect_err("over budget");
    assert!(
        e.contains("--max-memory") && e.contains("bufferView"),
        "{e}"
    );
    // The real file fits the default budget but not one just over its own size.
    let path = data("fox_quantize.glb");
    let tight = LoadOptions {
        max_bytes: std::fs::metadata(&path).unwrap().len() + 1024,
        ..LoadOptions::default()
    };
    let e = load_model_with(&path, &tight)
        .expect_err("tight")
        .to_string();
    assert!(
        e.contains("KHR_mesh_quantization") && e.contains("--max-memory"),
        "{e}"
    );
}

#[test]
fn meshopt_that_is_only_used_falls_back_to_the_uncompressed_buffer() {
    // A float box whose position view claims (broken) meshopt data, the extension
    // used but not required: the view's own bytes are drawn, with a warning.
    let optional = |json: &mut Value, _: &mut Vec<u8>| {
        json["extensionsUsed"] = json!(["EXT_meshopt_compression"]);
        let position = json["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
            .as_u64()
            .unwrap();
        let view = json["accessors"][position as usize]["bufferView"]
            .as_u64()
            .unwrap();
        json["bufferViews"][view as usize]["extensions"] = json!({"EXT_meshopt_compression": {
            "buffer": 0, "byteOffset": 0, "byteLength": 16, "byteStride": 12,
            "count": 24, "mode": "ATTRIBUTES"
        }});
    };
    let model = load_edited("box_webp_lossless.glb", optional).unwrap();
    let original = load_model(&data("box_webp_lossless.glb")).unwrap();
    assert_eq!(points(&model), points(&original));
    assert!(
        model
            .warnings
            .iter()
            .any(|w| w.contains("uncompressed copy in buffer 0 is used")),
        "{:?}",
        model.warnings
    );
}

/// BoxTextured (its PNG texture; quantized) with a KTX2 image added as its texture's `KHR_texture_basisu` source;
/// `fallback`: the texture keeps its PNG as `source`.
fn basisu_box(fallback: bool) -> Model {
    let edit = |json: &mut Value, _: &mut Vec<u8>| {
        json["images"]
            .as_array_mut()
            .unwrap()
            .push(json!({"uri": "logo.ktx2", "mimeType": "image/ktx2"}));
        let texture = &mut json["textures"][0];
        texture["extensions"] = json!({"KHR_texture_basisu": {"source": 1}});
        if !fallback {
            texture.as_object_mut().unwrap().remove("source");
            json["extensionsRequired"] = json!(["KHR_texture_basisu"]);
        }
        json["extensionsUsed"] = json!(["KHR_texture_basisu"]);
    };
    load_edited("box_quantize.glb", edit).unwrap()
}

#[test]
fn basisu_texture_draws_its_fallback_image() {
    let model = basisu_box(true);
    assert!(model.materials[0].texture.is_some(), "{:?}", model.warnings);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
}

#[test]
fn basisu_texture_without_fallback_is_drawn_untextured_with_a_warning_naming_it() {
    let model = basisu_box(false);
    assert!(model.materials[0].texture.is_none());
    let named: Vec<_> = model
        .warnings
        .iter()
        .filter(|w| w.contains("KHR_texture_basisu"))
        .collect();
    assert_eq!(named.len(), 1, "{:?}", model.warnings);
    assert!(named[0].contains("untextured"), "{}", named[0]);
}

#[test]
fn an_unknown_required_extension_is_refused_in_plain_words() {
    let e = load_edited("box_webp_lossless.glb", |json, _| {
        json["extensionsUsed"] = json!(["EXT_from_the_future"]);
        json["extensionsRequired"] = json!(["EXT_from_the_future"]);
    })
    .expect_err("unknown and required");
    assert!(
        e.contains("requires the glTF extension EXT_from_the_future"),
        "{e}"
    );
    assert!(e.contains("cannot be drawn without it"), "{e}");
    assert!(
        !e.contains("Unsupported extension"),
        "not the validator's words: {e}"
    );
}

#[test]
fn each_extension_used_and_ignored_is_warned_once_by_name() {
    let model = load_edited("box_webp_lossless.glb", |json, _| {
        json["extensionsUsed"] = json!([
            "EXT_texture_webp",
            "EXT_from_the_future",
            "KHR_materials_ior"
        ]);
    })
    .unwrap();
    for name in ["EXT_from_the_future", "KHR_materials_ior"] {
        let n = model.warnings.iter().filter(|w| w.contains(name)).count();
        assert_eq!(n, 1, "{name}: {:?}", model.warnings);
    }
    assert!(
        !model
            .warnings
            .iter()
            .any(|w| w.contains("EXT_texture_webp")),
        "{:?}",
        model.warnings
    );
}

#[test]
fn info_lists_what_a_compressed_file_uses_and_what_is_ignored() {
    let facts = gltf_facts(&bytes("fox_meshopt.glb")).unwrap();
    assert_eq!(
        facts.extensions_required,
        ["EXT_meshopt_compression", "KHR_mesh_quantization"]
    );
    assert!(
        facts.extensions_ignored.is_empty(),
        "{:?}",
        facts.extensions_ignored
    );
    let facts = gltf_facts(&bytes("box_weld_unlit.glb")).unwrap();
    assert_eq!(facts.extensions_ignored, ["KHR_materials_unlit"]);
}

#[test]
fn the_models_doc_lists_every_known_extension_with_what_inkgraph_does() {
    let doc = std::fs::read_to_string(common::root().join("docs/models.md")).unwrap();
    for e in EXTENSIONS {
        let word = match e.support {
            Support::Read => "supported",
            Support::Fallback => "fallback",
            Support::Ignored => "ignored",
            Support::Refused => "refused",
        };
        let row = doc
            .lines()
            .find(|l| l.starts_with("| ") && l.contains(&format!("`{}`", e.name)))
            .unwrap_or_else(|| {
                panic!("docs/models.md's extension table has no row for {}", e.name)
            });
        assert!(row.contains(&format!(" | {word} | ")), "{}: {row}", e.name);
    }
}

#[test]
fn draco_that_is_only_used_draws_the_uncompressed_copy_with_a_warning() {
    let optional = |json: &mut Value, _: &mut Vec<u8>| {
        json["extensionsUsed"] = json!(["KHR_draco_mesh_compression", "EXT_texture_webp"]);
        json["meshes"][0]["primitives"][0]["extensions"] = json!({"KHR_draco_mesh_compression": {
            "bufferView": 0, "attributes": {"POSITION": 0}
        }});
    };
    let model = load_edited("box_webp_lossless.glb", optional).unwrap();
    let original = load_model(&data("box_webp_lossless.glb")).unwrap();
    assert_eq!(points(&model), points(&original));
    let named: Vec<_> = model
        .warnings
        .iter()
        .filter(|w| w.contains("KHR_draco_mesh_compression"))
        .collect();
    assert_eq!(named.len(), 1, "{:?}", model.warnings);
    assert!(
        named[0].contains("uncompressed copy is drawn"),
        "{}",
        named[0]
    );
}
