//! The presets in `graphs/` are looks a user can put on any model: each validates and
//! renders on every shared model, and the runtime skips what a preset does not use.

mod common;

use inkgraph::graph::load_file;
use inkgraph::nodes::registry;
use inkgraph::scene::load_model;
use inkgraph::scene::procedural::default_scene;

#[test]
fn every_preset_renders_on_every_shared_model() {
    let Some(assets) = common::shared_assets() else {
        return;
    };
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
    for name in [
        "Fox.glb",
        "BoxTextured/BoxTextured.gltf",
        "SimpleSparseAccessor.gltf",
        "TriangleWithoutIndices.gltf",
        "spot/spot_triangulated.obj",
        "spot/spot_control_mesh.obj",
        "stanford-bunny.obj",
        "teapot.obj",
        "spider/spider.obj",
    ] {
        renderer.set_model(load_model(&assets.join(name)).unwrap_or_else(|e| panic!("{e}")));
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
    let stats = stats_for("realistic.ron", &[]);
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
    let ran = stats.nodes.iter().filter(|n| n.state == "ran").count() as u32;
    assert_eq!(
        stats.passes,
        ran + 1,
        "one pass per node, plus the shadow map's light-view depth pass"
    );
}

#[test]
fn a_look_without_shadows_runs_no_shadow_pass() {
    let stats = stats_for("basic.ron", &[]);
    assert!(stats.nodes.iter().all(|n| n.kind != "shadow_map"));
    let ran = stats.nodes.iter().filter(|n| n.state == "ran").count() as u32;
    assert_eq!(stats.passes, ran);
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
    assert_eq!(full.node("paper").expect("paper").state, "ran");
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
    // at the benchmark's 512² with the default 1024² map (README: 0.47). At this test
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
