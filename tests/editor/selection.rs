//! The one selection (#32): visible, owned by the editor, never stale.

use crate::support::*;

#[test]
fn delete_acts_only_on_the_visible_selection_after_a_background_click() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    fit_view(&mut harness);
    click_node(&mut harness, "tone", Modifiers::SHIFT);
    click_node(&mut harness, "hatch_ink", Modifiers::SHIFT);
    assert_eq!(selection_of(&harness), ["hatch_ink", "tone"]);
    let empty = empty_canvas(&harness);
    click_at(&mut harness, empty, Modifiers::NONE);
    assert!(selection_of(&harness).is_empty());
    click_node(&mut harness, "shadow", Modifiers::NONE);
    assert_eq!(selection_of(&harness), ["shadow"]);
    harness.key_press(Key::Delete);
    harness.run_steps(2);
    let doc = harness.state().document();
    assert!(!doc.nodes.contains_key("shadow"));
    for kept in ["tone", "hatch_ink", "outline", "antialias"] {
        assert!(doc.nodes.contains_key(kept), "{kept} was deleted");
    }
    // Nothing is selected now, so a second Delete and Ctrl+D do nothing.
    let count = doc.nodes.len();
    assert!(selection_of(&harness).is_empty());
    harness.key_press(Key::Delete);
    harness.key_press_modifiers(Modifiers::COMMAND, Key::D);
    harness.run_steps(2);
    assert_eq!(harness.state().document().nodes.len(), count);
}

#[test]
fn shift_click_toggles_esc_clears_and_a_paste_selects_only_what_it_pasted() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    fit_view(&mut harness);
    click_node(&mut harness, "tone", Modifiers::SHIFT);
    click_node(&mut harness, "cel", Modifiers::SHIFT);
    click_node(&mut harness, "tone", Modifiers::SHIFT);
    assert_eq!(selection_of(&harness), ["cel"]);
    harness.key_press(Key::Escape);
    harness.run_steps(1);
    assert!(selection_of(&harness).is_empty());

    // Paste two nodes: they are the selection, and Ctrl+D copies exactly them.
    click_node(&mut harness, "gamma", Modifiers::SHIFT);
    let fragment = {
        let doc = harness.state().document();
        let ids = ["gamma", "paper"].map(String::from).into_iter().collect();
        inkgraph::graph::edit::fragment(doc, &ids).to_ron()
    };
    let empty = empty_canvas(&harness);
    harness.hover_at(empty);
    harness.run_steps(1);
    harness.event(egui::Event::Paste(fragment));
    harness.run_steps(2);
    assert_eq!(selection_of(&harness), ["gamma_2", "paper_2"]);
    harness.key_press_modifiers(Modifiers::COMMAND, Key::D);
    harness.run_steps(2);
    assert_eq!(selection_of(&harness), ["gamma_3", "paper_3"]);
    let doc = harness.state().document();
    assert!(!doc.nodes.contains_key("gamma_4") && !doc.nodes.contains_key("cel_2"));
}

#[test]
fn ctrl_click_toggles_a_node_as_shift_click_does() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    click_node(&mut harness, "lighting", Modifiers::NONE);
    click_node(&mut harness, "cel", Modifiers::COMMAND);
    assert_eq!(selection_of(&harness), ["cel", "lighting"]);
    click_node(&mut harness, "lighting", Modifiers::COMMAND);
    assert_eq!(selection_of(&harness), ["cel"]);
    let empty = empty_canvas(&harness);
    click_at(&mut harness, empty, Modifiers::COMMAND);
    assert_eq!(
        selection_of(&harness),
        ["cel"],
        "a Ctrl+click on the canvas keeps it"
    );
}

#[test]
fn a_shift_drag_on_the_canvas_selects_the_nodes_in_its_box_and_they_move_together() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    fit_view(&mut harness);
    let rect = |h: &Harness<'static, EditorApp>, id: &str| h.state().node_screen_rect(id).unwrap();
    let (tone, ink) = (rect(&harness, "tone"), rect(&harness, "hatch_ink"));
    let from = egui::pos2(tone.left() - 6.0, tone.top() - 6.0);
    let to = egui::pos2(ink.right() - 4.0, ink.top() + 4.0);
    harness.hover_at(from);
    harness.run_steps(1);
    let shift = Modifiers::SHIFT;
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: shift,
    };
    harness.event_modifiers(button(from, true), shift);
    harness.run_steps(1);
    for i in 1..=4 {
        harness.event_modifiers(
            egui::Event::PointerMoved(from + (to - from) * (i as f32 / 4.0)),
            shift,
        );
        harness.run_steps(1);
    }
    harness.event_modifiers(button(to, false), shift);
    harness.run_steps(2);
    let picked = selection_of(&harness);
    assert!(
        picked.contains(&"tone".to_string()) && picked.contains(&"hatch_ink".to_string()),
        "{picked:?}"
    );
    assert_eq!(
        harness.state().document().nodes["scene"].pos,
        (0.0, 0.0),
        "the canvas under the box did not move a node"
    );

    // Dragging one of them by its title moves every selected node by the same amount.
    let before: Vec<(f32, f32)> = picked
        .iter()
        .map(|id| harness.state().document().nodes[id].pos)
        .collect();
    let title = rect(&harness, "tone").left_top() + egui::vec2(30.0, 10.0);
    harness.hover_at(title);
    harness.run_steps(1);
    harness.drag_at(title);
    harness.run_steps(1);
    for i in 1..=4 {
        harness.hover_at(title + egui::vec2(10.0 * i as f32, 8.0 * i as f32));
        harness.run_steps(1);
    }
    harness.drop_at(title + egui::vec2(40.0, 32.0));
    harness.run_steps(2);
    let doc = harness.state().document();
    let deltas: Vec<(f32, f32)> = picked
        .iter()
        .zip(&before)
        .map(|(id, b)| (doc.nodes[id].pos.0 - b.0, doc.nodes[id].pos.1 - b.1))
        .collect();
    assert!(deltas[0].0 > 1.0 && deltas[0].1 > 1.0, "{deltas:?}");
    assert!(
        deltas.iter().all(|d| (d.0 - deltas[0].0).abs() < 0.01),
        "{deltas:?}"
    );
    harness.state_mut().undo();
    let doc = harness.state().document();
    let after: Vec<(f32, f32)> = picked.iter().map(|id| doc.nodes[id].pos).collect();
    assert_eq!(after, before, "the drag is one undo step");
}
