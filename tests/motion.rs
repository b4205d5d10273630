//! A model that moves, rendered: the pose drawn is the CPU's pose of the clip, the
//! camera frames the whole clip once, time re-runs what it changes and nothing else,
//! and the command line's clip frames are chunkable, clamped and turnable. The posing
//! maths itself is tested in closed form in `src/scene/tests/motion.rs`.

mod common;

use std::process::Command;

use inkgraph::runtime::Renderer;
use inkgraph::scene::Model;

/// The Fox's clip called `name`.
fn clip(model: &Model, name: &str) -> usize {
    model
        .motion
        .as_ref()
        .and_then(|m| m.clip_named(name))
        .unwrap_or_else(|| panic!("Fox.glb has a clip {name}"))
}

/// The Fox with clip `name` at `t` seconds baked in as its rest pose, framed as the
/// clip: the still model a correct upload must draw.
fn baked(name: &str, t: f32, fps: f32) -> Model {
    let mut fox = common::fox();
    let motion = fox.motion.take().expect("the Fox moves");
    let walk = motion.clip_named(name).expect("clip");
    fox.vertices = motion.pose(Some(walk), t).vertices;
    fox.moving_extent = Some(motion.clip_extent(Some(walk), fps));
    fox
}

fn image(renderer: &mut Renderer, graph: &inkgraph::graph::Graph) -> Vec<[f32; 4]> {
    renderer
        .render(graph, 96, 96)
        .unwrap_or_else(|e| panic!("{e}"))
        .image
        .pixels
}

#[test]
fn a_posed_frame_draws_the_clip_pose_and_the_kept_maps_follow_it() {
    // sketch.ron keeps the light's depth map, the model depth and the silhouette
    // coverage across frames: drawn at rest first, they must be redrawn for the pose.
    let graph = common::preset("sketch.ron");
    let fox = common::fox();
    let walk = clip(&fox, "Walk");
    let mut renderer = common::renderer(fox);
    renderer.set_clip(Some(walk), 24.0).expect("Walk");
    let at_start = image(&mut renderer, &graph);
    renderer.set_time(0.4);
    let posed = image(&mut renderer, &graph);
    assert_ne!(at_start, posed, "the Fox walks");
    // The GPU's pose is the CPU's to f32 rounding (src/scene/tests/motion_gpu.rs):
    // drawn, it may move an edge pixel, no more.
    let still = image(&mut common::renderer(baked("Walk", 0.4, 24.0)), &graph);
    let differ = posed
        .iter()
        .zip(&still)
        .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| (x - y).abs() > 1.5 / 255.0))
        .count();
    assert!(
        differ <= 4,
        "{differ} pixels differ from the CPU's pose drawn still"
    );
    // Back to the start: the kept maps of t = 0 are not those of t = 0.4.
    renderer.set_time(0.0);
    assert!(image(&mut renderer, &graph) == at_start);
}

#[test]
fn the_camera_frames_the_whole_clip_and_does_not_breathe() {
    // The fit framing covers every pose of the clip: the camera is the same at every
    // time, and the model never leaves the frame.
    let fox = common::fox();
    let walk = clip(&fox, "Walk");
    let mut renderer = common::renderer(fox);
    renderer.set_clip(Some(walk), 24.0).expect("Walk");
    let graph = common::preset("basic.ron");
    let scene = graph
        .nodes
        .values()
        .find(|n| n.spec.kind == "scene")
        .expect("scene");
    let camera = |renderer: &Renderer| {
        let frame = inkgraph::nodes::registry()
            .implementation("scene")
            .expect("scene kind")
            .frame_uniforms(&scene.params, renderer.model(), 96, 96)
            .expect("the scene owns the camera")
            .expect("uniforms");
        (
            frame.clip_from_view,
            frame.view_from_world,
            frame.world_from_model,
        )
    };
    let first = camera(&renderer);
    let duration = renderer.model().motion.as_ref().expect("moves").clips()[walk].duration;
    for t in [0.1, 0.3, duration] {
        renderer.set_time(t);
        assert_eq!(camera(&renderer), first, "t = {t}: the camera stays");
        assert_eq!(
            renderer.model_in_view(scene, 96, 96).expect("view"),
            Some(true),
            "t = {t}: the Fox is in view"
        );
    }
}

#[test]
fn time_reruns_the_geometry_and_what_depends_on_it_and_keeps_the_rest() {
    let graph = common::preset("sketch.ron");
    let fox = common::fox();
    let walk = clip(&fox, "Walk");
    let mut renderer = common::renderer(fox);
    renderer.set_incremental(true);
    renderer.set_clip(Some(walk), 24.0).expect("Walk");
    renderer.render(&graph, 64, 64).expect("first frame");
    let built = renderer.pipelines_built();
    // The same time twice is no change: nothing runs.
    renderer.set_time(0.0);
    let same = renderer.render(&graph, 64, 64).expect("same time");
    assert_eq!(
        same.stats.passes, 0,
        "a frame at the same time runs no pass"
    );
    renderer.set_time(0.25);
    let moved = renderer.render(&graph, 64, 64).expect("moved");
    let state = |id: &str| {
        moved
            .stats
            .node(id)
            .unwrap_or_else(|| panic!("{id}"))
            .state
            .name()
    };
    assert!(
        ["ran", "fused"].contains(&state("scene")),
        "the geometry redraws"
    );
    assert!(
        ["ran", "fused"].contains(&state("shadow")),
        "the light's map redraws"
    );
    assert_eq!(
        renderer.pipelines_built(),
        built,
        "no pipeline is built again"
    );
}

#[test]
fn a_clip_past_the_model_and_a_model_without_motion_are_refused_by_name() {
    let fox = common::fox();
    let mut renderer = common::renderer(fox);
    let error = renderer.set_clip(Some(7), 24.0).unwrap_err().to_string();
    assert!(
        error.contains("no clip 7") && error.contains("\"Walk\""),
        "{error}"
    );
    let mut still = common::renderer(inkgraph::scene::procedural::default_scene());
    let error = still.set_clip(Some(0), 24.0).unwrap_err().to_string();
    assert!(error.contains("has no animation clips"), "{error}");
    // No clip, no motion: setting a time changes nothing.
    still.set_time(3.0);
    assert_eq!(still.playback().clip, None);
}

fn inkgraph(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run inkgraph")
}

#[test]
fn clip_frames_chunk_clamp_and_turn_on_the_command_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let fox = common::assets().join("Fox.glb");
    let fox = fox.to_str().expect("path");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "render",
            "--model",
            fox,
            "--size",
            "48x40",
            "--animation",
            "Walk",
        ];
        args.extend_from_slice(extra);
        let out = inkgraph(dir.path(), &args);
        let said = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{extra:?}: {said}");
        said
    };
    let bytes =
        |name: &str| std::fs::read(dir.path().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    // Frames 3-4 of 1-6 and of 3-4 are the same images: time is the frame's number's.
    run(&["--frames", "1-6", "-o", "whole_#.png"]);
    run(&["--frames", "3-4", "-o", "chunk_#.png"]);
    for frame in [3, 4] {
        assert!(bytes(&format!("whole_{frame}.png")) == bytes(&format!("chunk_{frame}.png")));
    }
    assert!(
        bytes("whole_1.png") != bytes("whole_2.png"),
        "the Fox walks"
    );
    // Frame F is at --time + (F - 1) / fps: frame 3 at 24 fps is the still at 1/12 s.
    run(&["--time", "0.0833333333", "-o", "still_3.png"]);
    assert!(bytes("still_3.png") == bytes("whole_3.png"));
    // Past the end the clip holds its last pose (Walk lasts about 0.71 s).
    run(&["--time", "0.7083333", "-o", "end.png"]);
    run(&["--time", "30", "-o", "past.png"]);
    assert!(
        bytes("end.png") == bytes("past.png"),
        "a time past the end clamps"
    );
    // Without --turn a clip's frames do not turn; with it they do, and each frame is
    // the still of its angle and time (the turntable frames by the bounding sphere).
    run(&[
        "--frames",
        "2",
        "--turn",
        "90",
        "--turn-frames",
        "4",
        "-o",
        "turn_#.png",
    ]);
    run(&[
        "--time",
        "0.0416666667",
        "--rotate",
        "0,22.5,0",
        "--set",
        "scene.framing=sphere",
        "-o",
        "turned_still.png",
    ]);
    assert!(bytes("turn_2.png") == bytes("turned_still.png"));
    assert!(
        bytes("turn_2.png") != bytes("whole_2.png"),
        "--turn turns the walk"
    );
}

#[test]
fn the_command_line_names_the_clips_when_one_is_not_there() {
    let dir = tempfile::tempdir().expect("tempdir");
    let fox = common::assets().join("Fox.glb");
    for (args, says) in [
        (vec!["--animation", "Fly"], "its clips are 0: \"Survey\""),
        (vec!["--animation", "9"], "no clip \"9\""),
        (vec!["--time", "1"], "--animation"),
        (vec!["--animation", "Walk", "--fps", "0"], "frame rate"),
        (
            vec!["--animation", "Walk", "--time", "nan"],
            "time in seconds",
        ),
    ] {
        let mut argv = vec![
            "render",
            "--model",
            fox.to_str().expect("path"),
            "--size",
            "8x8",
        ];
        argv.extend(args.iter().copied());
        let out = inkgraph(dir.path(), &argv);
        let said = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} is refused");
        assert!(said.contains(says), "{args:?}: {said}");
        assert!(!said.contains("panicked"), "{said}");
    }
    assert!(common::names_in(dir.path()).is_empty(), "nothing written");
}
