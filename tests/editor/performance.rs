//! The editor's frame times on a large graph (#32): a 200-node chain renders, and panning
//! and zooming it keep the UI above 30 frames per second. The times are printed (run with
//! `--nocapture`); the test fails only far below that rate, as CI machines are shared.

use std::time::Instant;

use crate::support::*;

/// A scene and a chain of 200 gamma nodes, 20 to a row, the last the output (the graph
/// `bench --window` is documented with).
const CHAIN: &str = include_str!("../data/chain200.ron");

/// Milliseconds per frame of `frames` frames, each after `gesture` queued its input:
/// the UI's frame (egui's layout of every node), then the tessellation of what it drew
/// into triangles, then (with `paint`) its rendering, as the window would paint it.
fn frame_times(
    harness: &mut Harness<'static, EditorApp>,
    frames: usize,
    paint: bool,
    gesture: impl Fn(&mut Harness<'static, EditorApp>, usize),
) -> [Vec<f64>; 3] {
    let mut times: [Vec<f64>; 3] = Default::default();
    for i in 0..frames {
        gesture(harness, i);
        let start = Instant::now();
        harness.step();
        let ui = start.elapsed();
        let shapes = harness.output().shapes.clone();
        let tessellate = Instant::now();
        let _ = harness
            .ctx
            .tessellate(shapes, harness.ctx.pixels_per_point());
        let tessellated = tessellate.elapsed();
        let painting = Instant::now();
        if paint {
            harness.render().expect("the frame renders");
        }
        let painted = painting.elapsed();
        for (all, took) in times.iter_mut().zip([ui, tessellated, painted]) {
            all.push(took.as_secs_f64() * 1000.0);
        }
    }
    times
}

fn median(mut ms: Vec<f64>) -> f64 {
    ms.sort_by(f64::total_cmp);
    ms[ms.len() / 2]
}

/// A wheel turn at the pointer: sideways with Shift (a pan), else a zoom; back and forth
/// every ten frames.
fn wheel(h: &Harness<'static, EditorApp>, i: usize, modifiers: Modifiers) {
    let step = if i % 20 < 10 { 40.0 } else { -40.0 };
    let delta = match modifiers.shift {
        true => egui::vec2(step, 0.0),
        false => egui::vec2(0.0, step),
    };
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta,
        phase: egui::TouchPhase::Move,
        modifiers,
    })
}

/// The median frame times of panning and zooming the graph `text` with every node in
/// view: [(gesture, [ui, tessellation, rendering])].
fn pan_and_zoom(text: &str, nodes: usize) -> Vec<(&'static str, [f64; 3])> {
    let (dir, _file, mut options) = setup();
    let file = dir.path().join("graph.ron");
    std::fs::write(&file, text).expect("write graph");
    options.graph = Some(file);
    let mut harness = harness(options);
    let app = harness.state();
    assert!(app.node_problems().is_empty(), "{:?}", app.node_problems());
    assert!(app.preview_image().is_some(), "the graph renders");
    assert_eq!(app.thumbnail_ids().len(), nodes, "with every thumbnail");
    fit_view(&mut harness);
    harness.hover_at(egui::pos2(400.0, 320.0));
    harness.run_steps(2);
    [("pan", Modifiers::SHIFT), ("zoom", Modifiers::NONE)]
        .into_iter()
        .map(|(gesture, modifiers)| {
            let times = frame_times(&mut harness, 40, true, |h, i| wheel(h, i, modifiers));
            (gesture, times.map(median))
        })
        .collect()
}

#[test]
fn a_200_node_graph_pans_and_zooms_above_30_frames_per_second() {
    let chain = pan_and_zoom(CHAIN, 201);
    let sketch = pan_and_zoom(SKETCH, 13);
    for (graph, times) in [
        ("200-node chain", &chain),
        ("sketch.ron, 13 nodes", &sketch),
    ] {
        for (gesture, [ui, tessellate, paint]) in times {
            eprintln!(
                "{graph}, {gesture}: median ui {ui:.1} ms, tessellation {tessellate:.1} ms, \
                 rendering (lavapipe, read back) {paint:.1} ms"
            );
        }
    }
    for (gesture, [ui, tessellate, _]) in chain {
        assert!(
            ui + tessellate < 100.0,
            "{gesture}: {:.1} ms a frame",
            ui + tessellate
        );
    }
}
