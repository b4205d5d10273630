//! Models as a user brings them: every test model renders framed, scale and offset do
//! not change the picture, bad files are clear errors from the command line.

mod common;

use std::process::Command;

use glam::{DMat4, DVec3, Vec3};
use inkgraph::runtime::Image;
use inkgraph::scene::load_model;
use inkgraph::scene::procedural::{default_scene, SceneBuilder};

/// Fraction of pixels covered by the model in a mask image.
fn covered_fraction(image: &Image) -> f32 {
    image.pixels.iter().filter(|p| p[0] > 0.5).count() as f32 / image.pixels.len() as f32
}

/// Bounding box of the covered pixels: (min_x, min_y, max_x, max_y).
fn covered_box(image: &Image) -> (u32, u32, u32, u32) {
    let mut b = (u32::MAX, u32::MAX, 0, 0);
    for y in 0..image.height {
        for x in 0..image.width {
            if image.at(x, y)[0] > 0.5 {
                b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
            }
        }
    }
    b
}

#[test]
fn scale_and_offset_do_not_change_the_image() {
    let base = default_scene();
    let graph = inkgraph::defaults::graph().expect("default graph");
    let size = 96;
    let reference = common::render(&graph, default_scene(), size).image;
    let variants = [
        ("scale 1e-3", DMat4::from_scale(DVec3::splat(1e-3))),
        ("scale 1e4", DMat4::from_scale(DVec3::splat(1e4))),
        (
            "offset 1e5",
            DMat4::from_translation(DVec3::new(1e5, -1e5, 1e5)),
        ),
    ];
    for (name, transform) in variants {
        let model = SceneBuilder::new(name).add(&base, transform).build();
        let image = common::render(&graph, model, size).image;
        // Tolerance: the same geometry rasterized at the same pixels; only f32 rounding of
        // the recentred positions differs, which may flip a few edge pixels. Allow a mean
        // colour difference of 1/255 and at most 1% of pixels differing by more than 8/255.
        let mut sum = 0.0;
        let mut large = 0;
        for (a, b) in reference.pixels.iter().zip(&image.pixels) {
            let d = (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f32::max);
            sum += d;
            if d > 8.0 / 255.0 {
                large += 1;
            }
        }
        let mean = sum / reference.pixels.len() as f32;
        let large_fraction = large as f32 / reference.pixels.len() as f32;
        assert!(
            mean < 1.0 / 255.0 && large_fraction < 0.01,
            "{name}: mean diff {mean}, {large_fraction} of pixels differ"
        );
    }
}

/// `model` written as OBJ text (positions, normals, triangles), moved by `offset`: the
/// coordinates are printed in full f64 precision, as a file far from the origin has them.
fn obj_text(model: &inkgraph::scene::Model, offset: DVec3) -> String {
    let mut text = String::new();
    for v in &model.vertices {
        let p = model.origin + glam::Vec3::from_array(v.position).as_dvec3() + offset;
        text.push_str(&format!("v {:?} {:?} {:?}\n", p.x, p.y, p.z));
    }
    for v in &model.vertices {
        let [x, y, z] = v.normal;
        text.push_str(&format!("vn {x:?} {y:?} {z:?}\n"));
    }
    for t in model.indices.chunks_exact(3) {
        let [a, b, c] = [t[0] + 1, t[1] + 1, t[2] + 1];
        text.push_str(&format!("f {a}//{a} {b}//{b} {c}//{c}\n"));
    }
    text
}

/// Mean colour difference and the fraction of pixels off by more than 8/255.
fn image_difference(a: &Image, b: &Image) -> (f32, f32) {
    let mut sum = 0.0;
    let mut large = 0;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        let d = (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0, f32::max);
        sum += d;
        if d > 8.0 / 255.0 {
            large += 1;
        }
    }
    let n = a.pixels.len() as f32;
    (sum / n, large as f32 / n)
}

#[test]
fn an_obj_far_from_the_origin_renders_like_one_at_the_origin() {
    // OBJ coordinates are read in f64: at 1e7 an f32 keeps only whole units, which
    // would crush the default scene (radius ~1.5) into a few lattice points.
    let graph = inkgraph::defaults::graph().expect("default graph");
    let size = 96;
    let base = default_scene();
    let load = |offset: DVec3| {
        inkgraph::scene::load_model_from_bytes(obj_text(&base, offset).as_bytes(), "far.obj")
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let reference = common::render(&graph, load(DVec3::ZERO), size).image;
    for offset in [1e6, 1e7] {
        let model = load(DVec3::new(offset, -offset, offset));
        let image = common::render(&graph, model, size).image;
        // Same tolerance as scale_and_offset_do_not_change_the_image: only rounding of
        // the recentred positions differs, which may flip a few edge pixels.
        let (mean, large) = image_difference(&reference, &image);
        assert!(
            mean < 1.0 / 255.0 && large < 0.01,
            "OBJ at {offset:e}: mean diff {mean}, {large} of pixels differ"
        );
    }
}

#[test]
fn every_model_renders_framed() {
    let graph = common::scene_only("mask", "");
    let size = 64;
    for path in common::all_models("every_model_renders_framed") {
        let name = path.display();
        let model = load_model(&path).unwrap_or_else(|e| panic!("{e}"));
        let image = common::render(&graph, model, size).image;
        let fraction = covered_fraction(&image);
        let (x0, y0, x1, y1) = covered_box(&image);
        // Framed: the model is on screen, not a speck and not cut off at the edges, and its
        // box reaches at least 40% of the image in one direction (flat models seen at an
        // angle cover little area but still span the frame).
        assert!(fraction > 0.02, "{name}: covers only {fraction}");
        assert!(
            x0 > 0 && y0 > 0 && x1 < size - 1 && y1 < size - 1,
            "{name}: touches the border {:?}",
            (x0, y0, x1, y1)
        );
        let span = (x1 - x0).max(y1 - y0) as f32 / size as f32;
        assert!(span > 0.4, "{name}: spans only {span} of the image");
    }
}

#[test]
fn a_multi_material_model_keeps_its_materials_in_the_render() {
    let model = load_model(&common::assets().join("spider/spider.obj")).expect("spider");
    assert_eq!(model.materials.len(), 4);
    assert_eq!(model.textures.len(), 4);
    let image = common::render(&common::scene_only("albedo", ""), model, 96).image;
    // Distinct albedo colours on screen: several textured materials, not one flat grey.
    let mut colours = std::collections::BTreeSet::new();
    for p in image.pixels.iter().filter(|p| p[3] > 0.5) {
        colours.insert([
            (p[0] * 15.0) as u8,
            (p[1] * 15.0) as u8,
            (p[2] * 15.0) as u8,
        ]);
    }
    assert!(colours.len() > 8, "only {} albedo colours", colours.len());
}

#[test]
fn bad_model_files_are_clear_errors_and_write_nothing() {
    let data = common::root().join("tests/data/bad_models");
    let dir = tempfile::tempdir().expect("tempdir");
    let cases = [
        ("truncated.glb", "truncated.glb"),
        ("not_json.gltf", "not_json.gltf"),
        ("index_out_of_range.obj", "index_out_of_range.obj"),
        ("nan_vertex.obj", "nan_vertex.obj"),
        ("no_faces.obj", "no_faces.obj"),
        ("model.stl", ".obj"),
        ("does_not_exist.obj", "does_not_exist.obj"),
    ];
    for (file, expected) in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
            .args(["render", "--size", "16x16", "--model"])
            .arg(data.join(file))
            .current_dir(dir.path())
            .output()
            .expect("run inkgraph");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{file} rendered");
        assert!(!err.contains("panicked"), "{file}: panic\n{err}");
        assert!(err.contains(expected), "{file}: {err}");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).expect("dir").count(),
        0,
        "no output file"
    );
}

/// Scene → lighting with the light terms as the output (x = n·l).
fn light_terms_graph(scene_params: &str) -> inkgraph::graph::Graph {
    common::graph(&format!(
        r#"(version: 1, nodes: {{
            "scene": (kind: "scene", params: {{ {scene_params} }}),
            "lighting": (kind: "lighting"),
        }}, links: ["scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position"],
        output: "lighting.terms")"#
    ))
}

#[test]
fn the_files_camera_is_used_with_camera_file() {
    let path = common::root().join("tests/data/models/quad_camera_light.gltf");
    let size = 128;
    let image = common::render(
        &common::scene_only("mask", "\"camera\": \"file\""),
        load_model(&path).expect("quad"),
        size,
    )
    .image;
    // The camera sits at (0.4, 0, 4) looking down -Z with yfov 0.6 rad: the quad's right
    // edge (x = 1) projects to NDC 0.6 / (4 tan 0.3) = 0.485, pixel 95.0; its top edge to
    // NDC 1 / (4 tan 0.3) = 0.808, pixel 12.3 from the top; its left edge is off screen.
    let (x0, y0, x1, y1) = covered_box(&image);
    assert_eq!(x0, 0, "the left edge is outside the file camera's view");
    assert!((94..=96).contains(&x1), "right edge at {x1}");
    assert!(
        (11..=13).contains(&y0) && (114..=116).contains(&y1),
        "top {y0}, bottom {y1}"
    );

    let iso = common::render(
        &common::scene_only("mask", "\"camera\": \"iso\""),
        load_model(&path).expect("quad"),
        size,
    )
    .image;
    assert_ne!(
        covered_box(&iso),
        (x0, y0, x1, y1),
        "iso frames the quad differently"
    );
}

#[test]
fn the_files_directional_light_is_the_default_light() {
    let models = common::root().join("tests/data/models");
    let centre = |name: &str| {
        let model = load_model(&models.join(name)).expect("quad");
        let image = common::render(&light_terms_graph("\"camera\": \"ortho\""), model, 32).image;
        image.at(16, 16)[0]
    };
    // The file's light shines straight onto the quad: n·l = 1. Without one, the key light
    // from (-0.2, 0.6, 1) in view space (the front camera's view is the world's axes)
    // gives n·l = 1/|(-0.2, 0.6, 1)| = 0.845 on a +Z face.
    let with_file_light = centre("quad_camera_light.gltf");
    let with_key_light = centre("quad_plain.gltf");
    assert!(
        (with_file_light - 1.0).abs() < 0.01,
        "file light: n·l = {with_file_light}"
    );
    assert!(
        (with_key_light - 1.0 / Vec3::new(-0.2, 0.6, 1.0).length()).abs() < 0.01,
        "key light: n·l = {with_key_light}"
    );
}

#[test]
fn fit_framing_gives_a_long_model_the_frame_other_viewers_give_it() {
    // The Fox is long and low: its bounding sphere is loose. Other viewers show it on
    // 15.8% of the frame where sphere framing gave 9.1% (0.58×); fit brings the ratio
    // between the two framings to at least 1.4 and keeps the model inside the frame.
    let size = 96;
    let covered = |framing: &str| {
        let model = load_model(&common::assets().join("Fox.glb")).expect("Fox");
        let params = format!("\"framing\": \"{framing}\"");
        let image = common::render(&common::scene_only("mask", &params), model, size).image;
        let (x0, y0, x1, y1) = covered_box(&image);
        assert!(
            x0 > 0 && y0 > 0 && x1 < size - 1 && y1 < size - 1,
            "{framing}: touches the border"
        );
        covered_fraction(&image)
    };
    let (fit, sphere) = (covered("fit"), covered("sphere"));
    assert!(fit > 1.4 * sphere, "fit covers {fit}, sphere {sphere}");
}
