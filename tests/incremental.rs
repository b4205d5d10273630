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
    assert_eq!(state_of(&frame.stats, "gamma"), "ran");
    assert_eq!(frame.stats.passes, 1);

    graph.set_param("lighting", "ambient", "0.5").expect("set");
    let frame = renderer
        .render(&graph, 48, 48)
        .expect("after lighting change");
    assert_eq!(state_of(&frame.stats, "scene"), "cached");
    assert_eq!(state_of(&frame.stats, "lighting"), "ran");
    assert_eq!(
        state_of(&frame.stats, "gamma"),
        "ran",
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
        frame
            .stats
            .nodes
            .iter()
            .all(|n| n.state == "ran" || n.state == "fused"),
        "{:?}",
        states(&frame.stats)
    );
    let fresh = common::render(&graph, default_scene(), 48);
    assert_eq!(
        frame.image.pixels, fresh.image.pixels,
        "incremental and one-shot renders agree"
    );
    let resized = renderer.render(&graph, 40, 48).expect("resized");
    assert!(resized
        .stats
        .nodes
        .iter()
        .all(|n| n.state == "ran" || n.state == "fused"));
}
