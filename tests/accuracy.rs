//! Accuracy knobs: FXAA, supersampling, and the accuracy benchmark. Images are compared
//! with a reference rendered at 4× the size and box-filtered down on the CPU (the exact
//! pixel coverage of the shapes), on the pixels where that reference is an edge.

mod common;

use common::{graph, model, renderer, sphere};
use inkgraph::graph::Graph;
use inkgraph::runtime::Image;

const GREY: [f32; 4] = [0.8, 0.8, 0.8, 1.0];

/// A sphere's albedo (flat grey on a black background: every edge is a silhouette),
/// through `fxaa` when asked.
fn albedo_graph(fxaa: bool) -> Graph {
    if fxaa {
        graph(
            r#"(version: 1, nodes: { "scene": (kind: "scene"), "aa": (kind: "fxaa") },
                links: ["scene.albedo -> aa.color"], output: "aa.color")"#,
        )
    } else {
        graph(
            r#"(version: 1, nodes: { "scene": (kind: "scene") }, links: [], output: "scene.albedo")"#,
        )
    }
}

fn sphere_model() -> inkgraph::scene::Model {
    model(vec![sphere(glam::Vec3::ZERO, 1.0, GREY)], None)
}

/// `image` box-filtered by `k` (each output pixel the mean of its k×k block).
fn box_down(image: &Image, k: u32) -> Vec<f32> {
    let (w, h) = (image.width / k, image.height / k);
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let mut sum = 0.0;
            for dy in 0..k {
                for dx in 0..k {
                    sum += image.at(x * k + dx, y * k + dy)[0];
                }
            }
            out.push(sum / (k * k) as f32);
        }
    }
    out
}

/// Mean absolute error of the red channel over the reference's edge pixels (neither
/// background nor interior), and how many there are.
fn edge_error(image: &Image, reference: &[f32]) -> (f32, usize) {
    let edges: Vec<usize> = (0..reference.len())
        .filter(|&i| reference[i] > 0.02 && reference[i] < GREY[0] - 0.02)
        .collect();
    let sum: f32 = edges
        .iter()
        .map(|&i| (image.pixels[i][0] - reference[i]).abs())
        .sum();
    (sum / edges.len() as f32, edges.len())
}

fn render(graph: &Graph, size: u32) -> Image {
    renderer(sphere_model())
        .render(graph, size, size)
        .unwrap_or_else(|e| panic!("render failed: {e}"))
        .image
}

#[test]
fn fxaa_reduces_the_edge_error_against_a_supersampled_reference() {
    let size = 64;
    let reference = box_down(&render(&albedo_graph(false), size * 4), 4);
    let (aliased, edges) = edge_error(&render(&albedo_graph(false), size), &reference);
    let (fxaa, _) = edge_error(&render(&albedo_graph(true), size), &reference);
    eprintln!("edge error over {edges} px: aliased {aliased:.4}, fxaa {fxaa:.4}");
    assert!(
        edges > 40,
        "the sphere's silhouette has edge pixels ({edges})"
    );
    assert!(
        fxaa < 0.75 * aliased,
        "FXAA's edge error {fxaa:.4} is not clearly below the aliased {aliased:.4} \
         over {edges} edge pixels"
    );
}

#[test]
fn fxaa_leaves_a_flat_region_unchanged() {
    let size = 64;
    let plain = render(&albedo_graph(false), size);
    let fxaa = render(&albedo_graph(true), size);
    let centre = (size / 2, size / 2);
    let (a, b) = (plain.at(centre.0, centre.1), fxaa.at(centre.0, centre.1));
    assert!(
        (a[0] - b[0]).abs() < 1e-3 && a[0] > 0.5,
        "the sphere's interior {a:?} became {b:?}"
    );
}

/// A graph showing the scene's albedo, rendered with supersampling `k`.
fn render_supersampled(graph: &Graph, size: u32, k: u32) -> Image {
    let mut r = renderer(sphere_model());
    r.set_supersample(k).expect("a valid factor");
    r.render(graph, size, size)
        .unwrap_or_else(|e| panic!("render at supersample {k} failed: {e}"))
        .image
}

#[test]
fn supersampling_keeps_a_flat_region_and_makes_silhouette_pixels_coverage() {
    let size = 48;
    let graph = albedo_graph(false);
    let plain = render_supersampled(&graph, size, 1);
    let reference = box_down(&render(&graph, size * 4), 4);
    for k in [2, 4] {
        let image = render_supersampled(&graph, size, k);
        assert_eq!(
            (image.width, image.height),
            (size, size),
            "the output size at k = {k}"
        );
        // The flat interior and the background keep their values exactly.
        for (x, y) in [(size / 2, size / 2), (1, 1)] {
            let (a, b) = (plain.at(x, y), image.at(x, y));
            assert!(
                (a[0] - b[0]).abs() < 1e-3,
                "pixel ({x}, {y}) {a:?} became {b:?} at k = {k}"
            );
        }
        // Silhouette pixels are fractions of the grey, close to the 4x reference's.
        let intermediate = image
            .pixels
            .iter()
            .filter(|p| p[0] > 0.05 && p[0] < GREY[0] - 0.05)
            .count();
        let (error, edges) = edge_error(&image, &reference);
        eprintln!(
            "k = {k}: {intermediate} intermediate pixels, edge error {error:.4} over {edges}"
        );
        assert!(
            intermediate > 40,
            "only {intermediate} blended silhouette pixels at k = {k}"
        );
        assert!(
            error < 0.1,
            "edge error {error:.4} against the coverage reference at k = {k}"
        );
    }
    let aliased = plain
        .pixels
        .iter()
        .filter(|p| p[0] > 0.05 && p[0] < GREY[0] - 0.05)
        .count();
    assert_eq!(aliased, 0, "without supersampling every pixel is in or out");
}

#[test]
fn a_supersampling_factor_out_of_range_is_an_error() {
    let mut r = renderer(sphere_model());
    let message = r
        .set_supersample(5)
        .expect_err("5 is out of range")
        .to_string();
    assert!(
        message.contains("1 to 4") && message.contains('5'),
        "{message}"
    );
}

#[test]
fn supersampling_keeps_line_widths_in_output_pixels() {
    // The outlines' own 2 px lines, and dilated once (4 px): the same ink at k = 1 and
    // k = 2, 3, not half or a third of it (outline neighbours step k frame pixels; the
    // dilation's passes are scaled with k).
    let outline = |kind: &str, passes: i32| {
        let (input, normal) = if kind == "outline_depth" {
            ("scene.depth -> outline.depth", String::new())
        } else {
            (
                "scene.position -> outline.position",
                ", \"scene.face_normal -> outline.normal\"".to_string(),
            )
        };
        graph(&format!(
            r#"(version: 1, nodes: {{ "scene": (kind: "scene"), "outline": (kind: "{kind}"),
                "thick": (kind: "dilate", params: {{ "passes": {passes} }}) }},
                links: ["{input}"{normal}, "outline.outline -> thick.mask"],
                output: "thick.mask")"#
        ))
    };
    let ink = |image: &Image| image.pixels.iter().map(|p| p[0]).sum::<f32>();
    for (kind, passes) in [
        ("outline_tangent", 0),
        ("outline_tangent", 1),
        ("outline_depth", 0),
    ] {
        let graph = outline(kind, passes);
        let plain = ink(&render_supersampled(&graph, 64, 1));
        for k in [2, 3] {
            let scaled = ink(&render_supersampled(&graph, 64, k));
            eprintln!("{kind}, {passes} dilation: ink at k = 1: {plain:.1} px, at k = {k}: {scaled:.1} px");
            assert!(
                (scaled / plain - 1.0).abs() < 0.2,
                "{kind} with {passes} dilation passes: the ink changed from {plain:.1} to \
                 {scaled:.1} px at k = {k}"
            );
        }
    }
}

#[test]
fn bench_accuracy_quick_writes_one_finite_row_per_knob_value() {
    let out = tempfile::tempdir().expect("temp dir");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args([
            "bench",
            "--accuracy",
            "--quick",
            "--size",
            "32x32",
            "--budget-flip",
            "0.5",
        ])
        .arg("--out")
        .arg(out.path())
        .output()
        .expect("run inkgraph");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "bench --accuracy failed: {stderr}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("cheapest settings with mean FLIP <= 0.5"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.path().join("accuracy.csv")).expect("accuracy.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    for column in [
        "knob",
        "value",
        "frame_ms",
        "knob_ms",
        "flip_mean",
        "flip_p99",
        "psnr_db",
        "adapter",
        "size",
        "frames",
    ] {
        assert!(header.contains(&column), "no column {column} in {header:?}");
    }
    let col = |name: &str| header.iter().position(|c| *c == name).expect("column");
    // The default look has shadows and a scene: every knob, two quick values each.
    let rows: Vec<Vec<String>> = lines.map(split_csv).collect();
    let knob_values: Vec<(String, String)> = rows
        .iter()
        .map(|r| (r[col("knob")].clone(), r[col("value")].clone()))
        .collect();
    let expected: Vec<(String, String)> = [
        ("supersample", "1"),
        ("supersample", "2"),
        ("fxaa", "off"),
        ("fxaa", "on"),
        ("antialias", "off"),
        ("antialias", "coverage"),
        ("shadow_resolution", "256"),
        ("shadow_resolution", "1024"),
        ("shadow_filter", "none"),
        ("shadow_filter", "pcf3"),
        ("outline_softness", "0.0"),
        ("outline_softness", "0.5"),
        ("outline_despeckle", "0"),
        ("outline_despeckle", "3"),
        ("reversed_z", "false"),
        ("reversed_z", "true"),
        ("depth_buffer", "fixed24"),
        ("depth_buffer", "float32"),
        ("gbuffer_precision", "half"),
        ("gbuffer_precision", "full"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    assert_eq!(knob_values, expected, "one row per knob value");
    for row in &rows {
        for name in ["frame_ms", "knob_ms", "flip_mean", "flip_p99", "psnr_db"] {
            let v: f64 = row[col(name)].parse().unwrap_or(f64::NAN);
            assert!(
                v.is_finite() && v >= 0.0,
                "{name} = {} in {row:?}",
                row[col(name)]
            );
        }
        let flip: f64 = row[col("flip_mean")].parse().expect("a number");
        assert!(flip <= 1.0, "FLIP is at most 1: {flip}");
        assert_eq!(row[col("size")], "32x32");
        assert_eq!(row[col("frames")], "3");
    }
    // Supersampling 2x is closer to the 4x reference than no supersampling.
    let flip_of = |i: usize| rows[i][col("flip_mean")].parse::<f64>().expect("a number");
    assert!(
        flip_of(1) < flip_of(0),
        "supersample 2 {} vs 1 {}",
        flip_of(1),
        flip_of(0)
    );
    assert!(out.path().join("accuracy.md").exists() && out.path().join("accuracy.png").exists());
}

/// One CSV line's fields (quoted fields may hold commas).
fn split_csv(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(String::new()),
            c => fields.last_mut().expect("a field").push(c),
        }
    }
    fields
}

/// The tangent outline of `model` with extra `params`, and the scene's coverage.
fn tangent_outline(model: inkgraph::scene::Model, params: &str) -> (Image, Image) {
    let g = graph(&format!(
        r#"(version: 1, nodes: {{ "scene": (kind: "scene"),
            "outline": (kind: "outline_tangent", params: {{ {params} }}) }},
            links: ["scene.position -> outline.position", "scene.face_normal -> outline.normal"],
            output: "outline.outline")"#
    ));
    let mut r = renderer(model);
    let outline = r.render(&g, 64, 64).expect("outline render").image;
    let mask = r
        .render(&common::scene_only("mask", ""), 64, 64)
        .expect("mask render")
        .image;
    (outline, mask)
}

#[test]
fn model_side_silhouettes_ink_only_model_pixels_and_half_as_many() {
    let (both, mask) = tangent_outline(sphere_model(), "");
    let (inside, _) = tangent_outline(sphere_model(), r#""silhouette": "model""#);
    let ink = |i: &Image| i.pixels.iter().filter(|p| p[0] > 0.5).count();
    let outside = inside
        .pixels
        .iter()
        .zip(&mask.pixels)
        .filter(|(o, m)| o[0] > 0.5 && m[0] < 0.5)
        .count();
    assert_eq!(outside, 0, "model-side silhouettes ink no background pixel");
    let (b, i) = (ink(&both), ink(&inside));
    assert!(
        i > 0 && (i as f32) < 0.65 * b as f32,
        "model side only: {i} ink pixels against {b} on both sides"
    );
}

#[test]
fn soft_outlines_have_partial_ink_where_hard_ones_have_none() {
    let cube = || model(vec![common::cube(glam::Vec3::ZERO, 1.0, GREY)], None);
    let partial = |i: &Image| {
        i.pixels
            .iter()
            .filter(|p| p[0] > 0.05 && p[0] < 0.95)
            .count()
    };
    // Softness ramps the distance test; the crease-angle test (which would ink the
    // cube's 90° edges fully) is off here to see it.
    let (hard, _) = tangent_outline(cube(), r#""threshold": 0.5, "crease_angle": 180.0"#);
    let (soft, _) = tangent_outline(
        cube(),
        r#""threshold": 0.5, "softness": 0.9, "crease_angle": 180.0"#,
    );
    assert_eq!(partial(&hard), 0, "hard lines are 0 or 1");
    assert!(partial(&soft) > 0, "soft lines have partial ink");
}

/// The shadow of a cube on a floor, lit from the camera's right so the shadow falls to
/// the left on screen (as in tests/techniques.rs), with the shadow map's `filter`.
fn cube_shadow(filter: &str) -> Image {
    let m = model(
        vec![
            common::floor(0.0, 1.5, GREY),
            common::cube(glam::Vec3::new(0.4, 0.5, -0.4), 0.5, GREY),
        ],
        None,
    );
    let g = graph(&format!(
        r#"(version: 1, nodes: {{ "scene": (kind: "scene", params: {{ "light": "custom",
                "light_direction": [0.6, 0.7, -0.6] }}),
            "shadow": (kind: "shadow_map", params: {{ "filter": "{filter}", "resolution": 512 }}) }},
            links: ["scene.position -> shadow.position", "scene.normal -> shadow.normal"],
            output: "shadow.shadow")"#
    ));
    renderer(m).render(&g, 96, 96).expect("shadow render").image
}

#[test]
fn the_comparison_samplers_shadow_matches_the_manual_test_where_both_are_hard() {
    let manual = cube_shadow("none");
    let hardware = cube_shadow("bilinear");
    let hard = |v: f32| !(0.01..=0.99).contains(&v);
    let (mut both_hard, mut differ) = (0, 0);
    for (a, b) in manual.pixels.iter().zip(&hardware.pixels) {
        if hard(a[0]) && hard(b[0]) {
            both_hard += 1;
            differ += usize::from((a[0] > 0.5) != (b[0] > 0.5));
        }
    }
    let shadowed = manual.pixels.iter().filter(|p| p[0] < 0.5).count();
    assert!(shadowed > 50, "the cube casts a shadow ({shadowed} px)");
    assert!(
        differ * 200 <= both_hard,
        "{differ} of {both_hard} hard pixels disagree between the manual and hardware tests"
    );
    let soft = hardware.pixels.iter().filter(|p| !hard(p[0])).count();
    assert!(
        soft > 0,
        "the bilinear comparison softens the shadow's edge"
    );
}

/// The scene's position output on the sphere, with the G-buffer precision `precision`.
fn positions(precision: &str) -> Image {
    let g = graph(&format!(
        r#"(version: 1, nodes: {{ "scene": (kind: "scene", params: {{ "gbuffer_precision": "{precision}" }}) }},
            links: [], output: "scene.position")"#
    ));
    render(&g, 48)
}

#[test]
fn a_half_float_gbuffer_stores_positions_rounded_to_half_floats() {
    let as_half = |v: f32| half::f16::from_f32(v).to_f32();
    let half_precision = positions("half");
    let full = positions("full");
    let covered: Vec<usize> = (0..full.pixels.len())
        .filter(|&i| full.pixels[i][3] > 0.5)
        .collect();
    assert!(covered.len() > 300, "the sphere covers pixels");
    // Where 32-bit targets are packed (GL), positions are rebuilt from the depth: only
    // their depth (z) is a stored value there.
    let stored = if renderer(sphere_model()).gpu().targets.float32 {
        0..3
    } else {
        2..3
    };
    let mut rounded_off = 0;
    for &i in &covered {
        for c in stored.clone() {
            let (h, f) = (half_precision.pixels[i][c], full.pixels[i][c]);
            assert_eq!(h, as_half(h), "pixel {i}: {h} is a half float");
            assert!(
                (h - f).abs() <= (f.abs() * 1e-3).max(1e-4),
                "{h} rounds {f}"
            );
            rounded_off += usize::from(f != as_half(f));
        }
    }
    // Full precision keeps what a half float would round away.
    assert!(
        rounded_off > covered.len() / 2,
        "{rounded_off} components differ"
    );
}

#[test]
fn a_24_bit_depth_buffer_renders_the_default_look_alike() {
    let look = |depth: &str| {
        let mut g = inkgraph::defaults::graph().expect("default graph");
        g.set_param("scene", "depth_buffer", &format!("\"{depth}\""))
            .expect("depth_buffer");
        render(&g, 64)
    };
    let (fixed, float) = (look("fixed24"), look("float32"));
    let differing = fixed
        .pixels
        .iter()
        .zip(&float.pixels)
        .filter(|(a, b)| {
            a.iter()
                .zip(b.iter())
                .any(|(x, y)| (x - y).abs() > 1.0 / 255.0)
        })
        .count();
    // With near and far fitted to the model, 24 bits decide the same surfaces.
    assert!(differing <= 2, "{differing} pixels differ");
}
