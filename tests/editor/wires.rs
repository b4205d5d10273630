//! Gestures on sockets and wires (#32): Ctrl+right-drag cuts, a node dropped on a wire
//! is inserted (the wire it would go into lit while it is dragged), a click on an
//! output's dot previews it, and a dragged wire lights the
//! sockets it fits before it is dropped.

use crate::support::*;

/// A scene wired into gamma, with an antialias node and a shadow map beside, unwired:
/// the antialias node takes and gives colour, the shadow map neither.
const LOOSE: &str = r#"(
    version: 3,
    nodes: {
        "scene": (kind: "scene", pos: (0.0, 0.0)),
        "gamma": (kind: "gamma", pos: (620.0, 0.0)),
        "fxaa": (kind: "antialias", pos: (300.0, 330.0)),
        "shadow": (kind: "shadow_map", pos: (620.0, 330.0)),
    },
    links: ["scene.albedo -> gamma.color"],
    output: "gamma.color",
)"#;

/// The screen point halfway between an output's pin and an input's: on the wire
/// between them (egui-snarl's curve is symmetric about it).
fn wire_middle(
    harness: &Harness<'static, EditorApp>,
    from: (&str, &str),
    to: (&str, &str),
) -> egui::Pos2 {
    let app = harness.state();
    let a = app
        .pin_screen_pos(from.0, from.1, true)
        .expect("output pin drawn");
    let b = app
        .pin_screen_pos(to.0, to.1, false)
        .expect("input pin drawn");
    a + (b - a) * 0.5
}

/// Drags a node by its title until the pointer is at `to`.
fn drag_node_to(harness: &mut Harness<'static, EditorApp>, id: &str, to: egui::Pos2) {
    let zoom = harness.state().graph_zoom();
    let grip =
        harness.state().node_screen_rect(id).unwrap().left_top() + egui::vec2(30.0, 12.0) * zoom;
    drag_along(harness, grip, to, 6);
    harness.run_steps(1);
}

/// A right-button stroke from `from` to `to`, Ctrl held when `ctrl`.
fn right_drag(
    harness: &mut Harness<'static, EditorApp>,
    from: egui::Pos2,
    to: egui::Pos2,
    ctrl: bool,
) {
    let modifiers = if ctrl {
        Modifiers::COMMAND
    } else {
        Modifiers::NONE
    };
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Secondary,
        pressed,
        modifiers,
    };
    harness.hover_at(from);
    harness.run_steps(1);
    harness.event(egui::Event::ModifiersChanged(modifiers));
    harness.event(button(from, true));
    harness.run_steps(1);
    for i in 1..=6 {
        harness.hover_at(from + (to - from) * (i as f32 / 6.0));
        harness.run_steps(1);
    }
    harness.event(button(to, false));
    harness.event(egui::Event::ModifiersChanged(Modifiers::NONE));
    harness.run_steps(2);
    harness.key_press(Key::Escape);
    harness.run_steps(1);
}

fn links(harness: &Harness<'static, EditorApp>) -> Vec<String> {
    harness.state().document().links.clone()
}

#[test]
fn ctrl_right_drag_cuts_the_wires_it_crosses_in_one_undo_step() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let before = links(&harness);
    let middle = wire_middle(&harness, ("lighting", "terms"), ("hatch", "terms"));
    let (top, bottom) = (
        middle - egui::vec2(0.0, 14.0),
        middle + egui::vec2(0.0, 14.0),
    );
    // Without Ctrl a right-drag cuts nothing (it pans).
    right_drag(&mut harness, top, bottom, false);
    assert_eq!(links(&harness), before);
    let middle = wire_middle(&harness, ("lighting", "terms"), ("hatch", "terms"));
    let (top, bottom) = (
        middle - egui::vec2(0.0, 14.0),
        middle + egui::vec2(0.0, 14.0),
    );
    right_drag(&mut harness, top, bottom, true);
    let after = links(&harness);
    assert!(
        !after.contains(&"lighting.terms -> hatch.terms".to_string()),
        "{after:?}"
    );
    assert!(
        after.contains(&"lighting.terms -> cel.terms".to_string()),
        "only what it crossed: {after:?}"
    );
    assert!(before.len() - after.len() <= 2, "{after:?}");
    harness.state_mut().undo();
    assert_eq!(
        links(&harness),
        before,
        "one undo step gives every wire back"
    );
}

#[test]
fn dropping_a_node_on_a_wire_inserts_it_where_its_types_fit_and_undo_takes_it_out() {
    let (dir, _file, mut options) = setup();
    let file = dir.path().join("loose.ron");
    std::fs::write(&file, LOOSE).expect("write graph");
    options.graph = Some(file);
    let mut harness = harness(options);
    let before = links(&harness);
    // The shadow map takes no colour: dropped on the wire, nothing changes but its place.
    let middle = wire_middle(&harness, ("scene", "albedo"), ("gamma", "color"));
    drag_node_to(&mut harness, "shadow", middle);
    assert_eq!(links(&harness), before);
    harness.state_mut().undo();
    harness.run_steps(2);
    // The antialias node takes and gives colour: it is wired in.
    let middle = wire_middle(&harness, ("scene", "albedo"), ("gamma", "color"));
    let placed = harness.state().document().nodes["fxaa"].pos;
    drag_node_to(&mut harness, "fxaa", middle);
    let after = links(&harness);
    // The wire into gamma keeps its place in the list (a one-line diff), the new one
    // follows.
    assert_eq!(
        after,
        ["fxaa.color -> gamma.color", "scene.albedo -> fxaa.color"]
    );
    harness.state_mut().undo();
    assert_eq!(links(&harness), before, "undo takes it out");
    assert_ne!(
        harness.state().document().nodes["fxaa"].pos,
        placed,
        "and leaves it where it was dropped"
    );
}

#[test]
fn a_node_dragged_over_a_wire_lights_the_wire_it_would_go_into_before_the_drop() {
    let (dir, _file, mut options) = setup();
    let file = dir.path().join("loose.ron");
    std::fs::write(&file, LOOSE).expect("write graph");
    options.graph = Some(file);
    let mut harness = harness(options);
    // Held over the wire, not dropped: the antialias node fits it, the shadow map not.
    let held_over = |harness: &mut Harness<'static, EditorApp>, id: &str| {
        let middle = wire_middle(harness, ("scene", "albedo"), ("gamma", "color"));
        let zoom = harness.state().graph_zoom();
        let grip = harness.state().node_screen_rect(id).unwrap().left_top()
            + egui::vec2(30.0, 12.0) * zoom;
        harness.hover_at(grip);
        harness.run_steps(1);
        harness.drag_at(grip);
        harness.run_steps(1);
        for i in 1..=6 {
            harness.hover_at(grip + (middle - grip) * (i as f32 / 6.0));
            harness.run_steps(1);
        }
        // Held still a moment, as a user does before letting go.
        harness.run_steps(2);
        let hint = harness.state().insertion_hint();
        harness.drop_at(middle);
        harness.run_steps(2);
        hint
    };
    assert_eq!(
        held_over(&mut harness, "shadow"),
        None,
        "no wire takes a shadow map"
    );
    harness.state_mut().undo();
    harness.run_steps(2);
    assert_eq!(
        held_over(&mut harness, "fxaa"),
        Some(("scene.albedo".to_string(), "gamma.color".to_string())),
        "the wire it goes into is lit"
    );
    assert_eq!(
        harness.state().insertion_hint(),
        None,
        "and unlit once dropped"
    );
    assert_eq!(
        links(&harness),
        ["fxaa.color -> gamma.color", "scene.albedo -> fxaa.color"],
        "into the wire that was lit"
    );
}

#[test]
fn clicking_an_output_sockets_dot_shows_it_in_the_preview() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    assert_eq!(*harness.state().previewed(), end("antialias", "color"));
    let dot = harness
        .state()
        .pin_screen_pos("scene", "albedo", true)
        .unwrap();
    let before = links(&harness);
    click_at(&mut harness, dot, Modifiers::NONE);
    assert_eq!(*harness.state().previewed(), end("scene", "albedo"));
    assert_eq!(links(&harness), before, "a click wires nothing");
}

#[test]
fn a_dragged_wire_lights_the_inputs_it_fits_and_dims_the_others_before_release() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let start = harness
        .state()
        .pin_screen_pos("scene", "albedo", true)
        .unwrap();
    harness.hover_at(start);
    harness.run_steps(1);
    harness.drag_at(start);
    harness.run_steps(1);
    for i in 1..=5 {
        harness.hover_at(start + egui::vec2(12.0, 30.0) * i as f32);
        harness.run_steps(1);
    }
    let app = harness.state();
    assert_eq!(
        app.wire_hint("lighting", "albedo"),
        Some(true),
        "a colour input"
    );
    assert_eq!(app.wire_hint("tone", "albedo"), Some(true));
    assert_eq!(
        app.wire_hint("lighting", "normal"),
        Some(false),
        "a normal input"
    );
    assert_eq!(app.wire_hint("shadow", "position"), Some(false));
    assert_eq!(
        app.wire_hint("scene", "normal"),
        None,
        "outputs are not a wire's end"
    );
    harness.drop_at(start);
    harness.run_steps(2);
    harness.key_press(Key::Escape);
    harness.run_steps(2);
    assert_eq!(
        harness.state().wire_hint("lighting", "albedo"),
        None,
        "released: no hints"
    );
}
