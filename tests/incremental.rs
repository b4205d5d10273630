//! Incremental frames: a node re-runs only when its parameters, its inputs, the scene or
//! the camera changed; everything else is served from the outputs kept from last frame.

mod common;

use inkgraph::runtime::FrameStats;
use inkgraph::scene::procedural::default_scene;

fn states(stats: &FrameStats) -> Vec<(String, &'static str)> {
    stats
        .nodes
        .iter()
        .map(|n| (n.id.clone(), n.state))
        .collect()
}

fn state_of(stats: &FrameStats, id: &str) -> &'static str {
    stats
        .node(id)
        .unwrap_or_else(|| panic!("{id} listed"))
        .state
}

#[test]
fn a_second_identical_frame_runs_no_pass_and_gives_the_same_image() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    renderer.set_incremental(true);
    let first = renderer.render(&graph, 48, 48).expect("first frame");
    assert!(first.stats.passes >= 3);
    let second = renderer.render(&graph, 48, 48).expect("second frame");
    assert_eq!(second.stats.passes, 0, "{:?}", states(&second.stats));
    assert!(
        second.stats.nodes.iter().all(|n| n.state == "cached"),
        "{:?}",
        states(&second.stats)
    );
    assert_eq!(first.image.pixels, second.image.pixels);
}

/// Whether a node's state says it was rendered this frame: its own pass, or in a fused
/// group's.
fn reran(state: &str) -> bool {
    state == "ran" || state == "fused"
}

#[test]
fn changing_a_late_parameter_reruns_only_that_node_and_its_downstream() {
    let mut graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    renderer.set_incremental(true);
    renderer.render(&graph, 48, 48).expect("first frame");
    graph.set_param("gamma", "mode", "srgb").expect("set");
    let frame = renderer.render(&graph, 48, 48).expect("after gamma change");
    assert_eq!(state_of(&frame.stats, "scene"), "cached");
    assert_eq!(state_of(&frame.stats, "lighting"), "cached");
    // gamma re-runs in its fused group (cel to gamma): one pass, over the depth of the
    // model the frame before drew (same camera), which lets it shade the model's
    // pixels only.
    assert!(reran(state_of(&frame.stats, "gamma")));
    assert_eq!(frame.stats.passes, 1);
    let fresh = common::render(&graph, default_scene(), 48);
    assert_eq!(
        frame.image.pixels, fresh.image.pixels,
        "over the kept depth"
    );

    graph.set_param("lighting", "ambient", "0.5").expect("set");
    let frame = renderer
        .render(&graph, 48, 48)
        .expect("after lighting change");
    assert_eq!(state_of(&frame.stats, "scene"), "cached");
    assert!(reran(state_of(&frame.stats, "lighting")));
    assert!(
        reran(state_of(&frame.stats, "gamma")),
        "downstream of a changed node re-runs"
    );
}

#[test]
fn a_camera_or_size_change_reruns_everything_and_matches_a_fresh_render() {
    let mut graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    renderer.set_incremental(true);
    renderer.render(&graph, 48, 48).expect("first frame");
    graph.set_param("scene", "rotate", "0,30,0").expect("set");
    let frame = renderer.render(&graph, 48, 48).expect("rotated");
    assert!(
        frame.stats.nodes.iter().all(|n| reran(n.state)),
        "{:?}",
        states(&frame.stats)
    );
    let fresh = common::render(&graph, default_scene(), 48);
    assert_eq!(
        frame.image.pixels, fresh.image.pixels,
        "incremental and one-shot renders agree"
    );
    let resized = renderer.render(&graph, 40, 48).expect("resized");
    assert!(resized.stats.nodes.iter().all(|n| reran(n.state)));
}

/// Renders `graph` incrementally, changes one parameter, renders again: the node must
/// re-run (its cache key holds the parameter even where it never reaches a uniform),
/// and the image must equal a one-shot render of the changed graph.
fn a_change_reruns(mut graph: inkgraph::graph::Graph, node: &str, param: &str, value: &str) {
    let mut renderer = common::renderer(default_scene());
    renderer.set_incremental(true);
    let before = renderer.render(&graph, 48, 48).expect("first frame");
    graph.set_param(node, param, value).expect("set");
    let after = renderer.render(&graph, 48, 48).expect("second frame");
    assert!(
        reran(state_of(&after.stats, node)),
        "{node}.{param}={value}: {:?}",
        states(&after.stats)
    );
    let fresh = common::render(&graph, default_scene(), 48);
    assert_eq!(
        after.image.pixels, fresh.image.pixels,
        "{node}.{param}={value}: incremental and one-shot renders agree"
    );
    assert_ne!(
        before.image.pixels, after.image.pixels,
        "{node}.{param}={value} changes the image"
    );
}

#[test]
fn dilate_passes_shadow_resolution_and_the_paper_texture_are_in_the_cache_key() {
    let sketch = inkgraph::defaults::graph().expect("default graph");
    a_change_reruns(sketch.clone(), "thicken", "passes", "4");
    a_change_reruns(sketch.clone(), "shadow", "resolution", "256");

    // Two paper images that differ: switching the path must re-run the paper node.
    let dir = tempfile::tempdir().expect("tempdir");
    let write = |name: &str, level: u8| {
        image::GrayImage::from_fn(16, 16, |x, y| {
            image::Luma([level.wrapping_add((x * 7 + y * 3) as u8)])
        })
        .save(dir.path().join(name))
        .expect("png");
    };
    write("light.png", 230);
    write("dark.png", 60);
    // The paths are relative to the graph's folder, where image files must be.
    let mut graph = sketch;
    graph.base_dir = Some(dir.path().to_path_buf());
    graph
        .set_param("paper", "texture", "light.png")
        .expect("set");
    a_change_reruns(graph, "paper", "texture", "dark.png");
}
