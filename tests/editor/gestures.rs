//! Titles and Blender's gestures (#32): legible titles, drag by the title, wheel zoom,
//! presets that do not overlap.

use crate::support::*;

#[test]
fn titles_show_the_id_once_and_a_graph_opens_at_a_legible_zoom() {
    let (_dir, _file, options) = setup();
    let harness = harness(options);
    harness.get_by_label("hatch_ink (ink)");
    harness.get_by_label("tone (tone_map)");
    harness.get_by_label("gamma");
    assert!(harness.query_by_label("gamma (gamma)").is_none());
    let zoom = harness.state().graph_zoom();
    assert!(
        zoom >= 0.8,
        "opened at zoom {zoom}: glyphs lose their thin strokes"
    );
    // The graph opens from its left end: the scene node is in the view.
    let scene = harness.state().node_screen_rect("scene").unwrap();
    assert!(scene.left() >= 0.0 && scene.top() >= 30.0, "{scene:?}");
}

#[test]
fn dragging_a_node_by_its_title_moves_it_in_one_undo_step() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let before = harness.state().document().nodes["lighting"].pos;
    let zoom = harness.state().graph_zoom();
    // On the title's text ("lighting"), not beside it.
    let title = harness
        .state()
        .node_screen_rect("lighting")
        .unwrap()
        .left_top()
        + egui::vec2(40.0, 14.0) * zoom;
    drag_along(&mut harness, title, title + egui::vec2(60.0, 40.0), 4);
    let after = harness.state().document().nodes["lighting"].pos;
    let moved = ((after.0 - before.0) * zoom, (after.1 - before.1) * zoom);
    assert!(
        (moved.0 - 60.0).abs() < 8.0 && (moved.1 - 40.0).abs() < 8.0,
        "moved {moved:?} on screen"
    );
    harness.state_mut().undo();
    assert_eq!(harness.state().document().nodes["lighting"].pos, before);
}

#[test]
fn the_wheel_zooms_about_the_pointer() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let zoom = harness.state().graph_zoom();
    let at = harness
        .state()
        .node_screen_rect("lighting")
        .unwrap()
        .center();
    let before = harness.state().node_screen_rect("lighting").unwrap();
    harness.hover_at(at);
    harness.run_steps(1);
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, -100.0),
        phase: egui::TouchPhase::Move,
        modifiers: Modifiers::NONE,
    });
    harness.run_steps(12);
    let after = harness.state().node_screen_rect("lighting").unwrap();
    let zoomed = harness.state().graph_zoom();
    assert!(zoomed < zoom * 0.95, "zoom {zoom} → {zoomed}");
    // The graph point under the pointer stays under it: the node's centre, here.
    assert!(
        (after.center() - at).length() < 2.0,
        "{before:?} → {after:?}"
    );
}

#[test]
fn no_preset_lays_a_node_over_another() {
    let mut overlaps = Vec::new();
    for entry in std::fs::read_dir(common::root().join("graphs")).expect("graphs/") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "ron") {
            continue;
        }
        let (_dir, _file, mut options) = setup();
        options.graph = Some(path.clone());
        let mut harness = harness(options);
        harness.run_steps(4);
        let app = harness.state();
        let rects: Vec<(String, egui::Rect)> = app
            .document()
            .nodes
            .keys()
            .filter_map(|id| Some((id.clone(), app.node_screen_rect(id)?)))
            .collect();
        assert_eq!(
            rects.len(),
            app.document().nodes.len(),
            "{path:?}: every node drawn"
        );
        for (i, (a, ra)) in rects.iter().enumerate() {
            for (b, rb) in &rects[i + 1..] {
                if ra.intersects(*rb) {
                    overlaps.push(format!("{}: {a} and {b}", path.display()));
                }
            }
        }
    }
    assert!(overlaps.is_empty(), "{overlaps:#?}");
}
