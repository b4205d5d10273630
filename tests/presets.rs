//! The presets in `graphs/` are looks a user can put on any model: each validates and
//! renders on every test model, and the runtime skips what a preset does not use.

mod common;

use inkgraph::graph::load_file;
use inkgraph::nodes::registry;
use inkgraph::scene::load_model;
use inkgraph::scene::procedural::default_scene;

#[test]
fn every_preset_renders_on_every_model() {
    let graphs: Vec<_> = common::preset_files()
        .iter()
        .map(|p| {
            (
                p.clone(),
                load_file(p, registry()).unwrap_or_else(|e| panic!("{e}")),
            )
        })
        .collect();
    assert!(graphs.len() >= 8, "the seven figure presets and basic.ron");
    let mut renderer = common::renderer(default_scene());
    for path in common::all_models("every_preset_renders_on_every_model") {
        let name = path.display();
        renderer.set_model(load_model(&path).unwrap_or_else(|e| panic!("{e}")));
        for (path, graph) in &graphs {
            let frame = renderer
                .render(graph, 48, 48)
                .unwrap_or_else(|e| panic!("{} on {name}: {e}", path.display()));
            let pixels = &frame.image.pixels;
            assert!(
                pixels.iter().all(|p| p.iter().all(|v| v.is_finite())),
                "{} on {name}: NaN/Inf",
                path.display()
            );
            let first = pixels[0];
            assert!(
                pixels.iter().any(|p| p != &first),
                "{} on {name}: a flat image",
                path.display()
            );
        }
    }
}

/// Every preset's antialias node bypassed, for tests of the passes before it.
const ANTIALIAS_OFF: (&str, &str, &str) = ("antialias", "mode", "off");

fn stats_for(preset: &str, sets: &[(&str, &str, &str)]) -> inkgraph::runtime::FrameStats {
    stats_at(preset, sets, 64)
}

fn stats_at(preset: &str, sets: &[(&str, &str, &str)], size: u32) -> inkgraph::runtime::FrameStats {
    let mut graph =
        load_file(&common::root().join("graphs").join(preset), registry()).expect("preset");
    for (node, param, value) in sets {
        graph.set_param(node, param, value).expect("set");
    }
    common::render(&graph, default_scene(), size).stats
}

#[test]
fn a_look_without_outlines_renders_no_depth_targets_and_no_outline_pass() {
    // The antialias off: its passes are counted in tests/look.rs.
    let stats = stats_for("realistic.ron", &[ANTIALIAS_OFF]);
    assert!(stats
        .nodes
        .iter()
        .all(|n| !n.kind.starts_with("outline") && n.kind != "dilate"));
    let scene = stats.node("scene").expect("scene");
    for unused in ["depth", "zbuffer", "mask"] {
        assert!(
            !scene.outputs.iter().any(|o| o == unused),
            "realistic.ron renders scene.{unused}: {:?}",
            scene.outputs
        );
    }
    // The default scene's 14 500 triangles are small at 64²: the scene writes the
    // values the fused group (the shadow lookup to gamma) reads, and its depth is the
    // one the group tests to shade the model's pixels only. Passes: the light's depth,
    // the scene, the group.
    let scene = stats.node("scene").expect("scene");
    assert_eq!(scene.outputs, ["albedo", "normal", "position"]);
    assert_eq!(stats.passes - stats.conversion_passes, 3);
    // On a coarse model the scene writes nothing: the group draws the G-buffer values
    // it reads from the mesh. Passes: the light's depth, the model's depth, the group.
    let mut graph =
        load_file(&common::root().join("graphs/realistic.ron"), registry()).expect("preset");
    let (node, param, value) = ANTIALIAS_OFF;
    graph.set_param(node, param, value).expect("antialias off");
    let stats = common::render(&graph, common::coarse_model(), 64).stats;
    let scene = stats.node("scene").expect("scene");
    assert!(scene.outputs.is_empty(), "{:?}", scene.outputs);
    assert_eq!(scene.gpu_ms, None);
    assert_eq!(stats.passes - stats.conversion_passes, 3);
}

#[test]
fn a_look_without_shadows_runs_no_shadow_pass() {
    let stats = stats_for("basic.ron", &[ANTIALIAS_OFF]);
    assert!(stats.nodes.iter().all(|n| n.kind != "shadow_map"));
    // The fused group with its depth pass of the model (the scene writes nothing: the
    // group draws the values it reads).
    assert_eq!(passes_of_nodes(&stats), 2);
    assert_eq!(stats.passes - stats.conversion_passes, 2);
}

/// Nodes that ran alone plus fused groups (each takes one pass or more).
fn passes_of_nodes(stats: &inkgraph::runtime::FrameStats) -> u32 {
    let ran = stats.nodes.iter().filter(|n| n.state == "ran").count();
    let groups: std::collections::BTreeSet<usize> =
        stats.nodes.iter().filter_map(|n| n.group).collect();
    (ran + groups.len()) as u32
}

#[test]
fn paper_at_opacity_zero_and_dilate_at_zero_passes_are_bypassed() {
    let stats = stats_for(
        "sketch.ron",
        &[("paper", "opacity", "0"), ("thicken", "passes", "0")],
    );
    assert_eq!(stats.node("paper").expect("paper").state, "bypassed");
    assert_eq!(stats.node("thicken").expect("thicken").state, "bypassed");
    let full = stats_for("sketch.ron", &[]);
    // paper renders in the fused group that ends at gamma.
    assert_eq!(full.node("paper").expect("paper").state, "fused");
    assert!(
        stats.passes < full.passes,
        "bypassed nodes run no pass: {} vs {}",
        stats.passes,
        full.passes
    );
}

#[test]
fn the_pool_holds_at_most_half_of_a_texture_per_use_on_the_sketch_look() {
    // A 256² frame with a 256² shadow map: the frame-sized textures dominate, as they do
    // at the benchmark's 512² with the default 1024² map (docs/performance.md, table (d)). At this test
    // size the default 1024² map alone would be 4 MiB of a ~10 MiB total.
    let stats = stats_at("sketch.ron", &[("shadow", "resolution", "256")], 256);
    let ratio = stats.peak_texture_bytes as f64 / stats.naive_texture_bytes as f64;
    assert!(
        ratio <= 0.5,
        "pool peak {} vs {} bytes without reuse: {ratio}",
        stats.peak_texture_bytes,
        stats.naive_texture_bytes
    );
}

/// Hue in degrees of an RGB colour, or `None` when it is too grey to have one.
fn hue(c: [f32; 3]) -> Option<f32> {
    let max = c[0].max(c[1]).max(c[2]);
    let chroma = max - c[0].min(c[1]).min(c[2]);
    (max > 0.05 && chroma / max >= 0.25).then(|| common::hue(c.map(f64::from)) as f32)
}

/// What a user sees of `preset` (with `sets`) on the textured Fox: the share of covered
/// pixels with a channel clipped at 1, the mean hue shift (degrees) from the
/// texture's colour (the albedo, gamma-encoded like the output), and the share of
/// covered pixels the key light does not reach.
fn first_look(preset: &str, sets: &[(&str, &str, &str)]) -> (f32, f32, f32) {
    let model = load_model(&common::assets().join("Fox.glb")).expect("Fox");
    let mut renderer = common::renderer(model);
    let mut graph =
        load_file(&common::root().join("graphs").join(preset), registry()).expect("preset");
    for (node, param, value) in sets {
        graph.set_param(node, param, value).expect("set");
    }
    let size = 128;
    let out = renderer.render(&graph, size, size).expect("render").image;
    let albedo = renderer
        .render(&common::scene_only("albedo", ""), size, size)
        .expect("albedo")
        .image;
    let terms = common::graph(
        r#"(version: 1, nodes: { "scene": (kind: "scene"), "lighting": (kind: "lighting") },
            links: ["scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal",
                    "scene.position -> lighting.position"], output: "lighting.terms")"#,
    );
    let terms = renderer.render(&terms, size, size).expect("terms").image;
    let encode = |v: f32| {
        if v <= 0.0031308 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        }
    };
    let (mut covered, mut clipped, mut unlit) = (0usize, 0usize, 0usize);
    let (mut shift, mut hued) = (0.0f32, 0usize);
    for i in 0..out.pixels.len() {
        if albedo.pixels[i][3] < 0.5 {
            continue;
        }
        covered += 1;
        let o = out.pixels[i];
        if o[..3].iter().any(|v| *v >= 0.999) {
            clipped += 1;
        }
        if terms.pixels[i][0] <= 0.0 {
            unlit += 1;
        }
        let a = albedo.pixels[i];
        if let (Some(h0), Some(h1)) = (
            hue([encode(a[0]), encode(a[1]), encode(a[2])]),
            hue([o[0], o[1], o[2]]),
        ) {
            let d = (h1 - h0).abs();
            shift += d.min(360.0 - d);
            hued += 1;
        }
    }
    assert!(
        covered > 500 && hued > 100,
        "{covered} covered, {hued} with a hue"
    );
    (
        clipped as f32 / covered as f32,
        shift / hued as f32,
        unlit as f32 / covered as f32,
    )
}

#[test]
fn the_first_look_keeps_a_textured_models_colour_and_lights_what_the_camera_sees() {
    // Blender and three.js show the Fox with no clipped pixels, its orange unchanged,
    // and almost every visible pixel in direct light; basic and realistic should too.
    // The lighting is the same in both, so one light measurement serves.
    for preset in ["basic.ron", "realistic.ron"] {
        let (clipped, shift, unlit) = first_look(preset, &[]);
        eprintln!("{preset}: clipped {clipped:.3}, hue shift {shift:.2}°, unlit {unlit:.3}");
        // Specular highlights may saturate (the paper wants them to): a few pixels.
        assert!(clipped < 0.02, "{preset}: {clipped} of the pixels clip");
        // Measured 0.3°: only the white highlights and f16 rounding move it.
        assert!(shift < 1.0, "{preset}: hue moves by {shift}° on average");
        assert!(
            unlit < 0.15,
            "{preset}: {unlit} of the pixels get no direct light"
        );
    }
    // The paper's printed curve at W = 1 (2C/(1 + C)) is still there for its figures,
    // and it is what overexposed the first look.
    let (clipped, shift, _) = first_look(
        "realistic.ron",
        &[("tone", "mode", "paper"), ("tone", "white", "1")],
    );
    eprintln!("printed form: clipped {clipped:.3}, hue shift {shift:.2}°");
    // Measured 25% clipped and 2.4° (the issue saw 29-43% and 8° on the yellow Duck).
    assert!(clipped > 0.1, "the printed form clips {clipped}");
    assert!(shift > 1.5, "the printed form moves the hue by {shift}°");
}

#[test]
fn every_preset_renders_with_each_ink_and_paper_at_opacity_zero() {
    // The documented "bypassed" value must render, not only validate: the mask the
    // bypassed node no longer reads is culled with its producers.
    for file in common::preset_files() {
        let base = load_file(&file, registry()).expect("preset");
        let targets: Vec<String> = base
            .nodes
            .values()
            .filter(|n| n.spec.kind == "ink" || n.spec.kind == "paper")
            .map(|n| n.id.clone())
            .collect();
        for id in targets {
            let mut graph = base.clone();
            graph.set_param(&id, "opacity", "0").expect("set");
            let frame = common::renderer(default_scene())
                .render(&graph, 32, 32)
                .unwrap_or_else(|e| panic!("{} with {id}.opacity=0: {e}", file.display()));
            assert_eq!(frame.stats.node(&id).expect("node").state, "bypassed");
        }
    }
}
