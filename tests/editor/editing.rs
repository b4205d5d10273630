//! Editing the graph: adding through the search, wiring and refused wires, mute,
//! parameters (sliders, resets, paths), delete and duplicate, undo and redo.

use crate::support::*;

#[test]
fn a_node_is_added_through_the_search_menu_and_wired() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    harness.hover_at(egui::pos2(300.0, 420.0));
    harness.run_steps(1);
    harness.key_press(Key::Space);
    harness.run_steps(2);
    harness.get_by_role(Role::TextInput).type_text("cel");
    harness.run_steps(2);
    harness.key_press(Key::Enter);
    harness.run_steps(2);
    let app = harness.state();
    let added = &app.document().nodes["cel_quantize"];
    assert_eq!(added.kind, "cel_quantize");
    assert!(app.selection().contains("cel_quantize"));
    // Wire it: lighting.terms → the new node (through the same edit the view emits).
    let wired = harness.state_mut().apply(
        Edit::Connect {
            from: end("lighting", "terms"),
            to: end("cel_quantize", "terms"),
        },
        false,
    );
    assert!(wired);
    harness.run_steps(2);
    assert!(harness
        .state()
        .document()
        .links
        .contains(&"lighting.terms -> cel_quantize.terms".to_string()));
}

#[test]
fn a_plain_click_on_a_node_selects_it_and_shows_its_parameters() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    click_node(&mut harness, "lighting", Modifiers::NONE);
    let selected: Vec<&String> = harness.state().selection().iter().collect();
    assert_eq!(selected, ["lighting"]);
    harness.get_by_label("specular_exponent");
}

#[test]
fn a_wrong_typed_wire_is_refused_and_the_reason_shown() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let before = harness.state().document().clone();
    let wired = harness.state_mut().apply(
        Edit::Connect {
            from: end("scene", "depth"),
            to: end("gamma", "color"),
        },
        false,
    );
    assert!(!wired);
    harness.run_steps(2);
    assert_eq!(*harness.state().document(), before);
    harness.get_by_label_contains("scene.depth is Depth but gamma.color expects Color");
}

#[test]
fn mute_changes_the_preview_and_undo_redo_restore_identical_previews() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let original = preview(&harness);
    harness.state_mut().select("paper");
    harness.run_steps(1);
    harness.key_press(Key::M);
    harness.run_steps(1);
    assert!(harness.state().document().nodes["paper"].muted);
    settle(&mut harness);
    let muted = preview(&harness);
    let changed = differing(&original, &muted);
    assert!(
        changed > 100,
        "muting the paper changed only {changed} pixels"
    );
    harness.get_by_label("muted");

    harness.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    settle(&mut harness);
    assert!(!harness.state().document().nodes["paper"].muted);
    assert_eq!(
        preview(&harness),
        original,
        "undo gives back the identical preview"
    );

    harness.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    settle(&mut harness);
    assert!(harness.state().document().nodes["paper"].muted);
    assert_eq!(
        preview(&harness),
        muted,
        "redo gives back the muted preview"
    );
}

/// Guards `toggle_mute` deciding by "all muted", not "any muted": M on a selection of
/// a muted and an unmuted node mutes both, in one undo step, and M again unmutes both
/// (checked with `.any(..)` in place of `.all(..)`: both came out unmuted).
#[test]
fn m_on_a_muted_and_an_unmuted_node_mutes_both_and_again_unmutes_both() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    assert!(harness.state_mut().apply(
        Edit::SetMuted {
            node: "cel".into(),
            muted: true,
        },
        false,
    ));
    harness.run_steps(1);
    fit_view(&mut harness);
    // A plain click selects the tone map, a shift-click adds the muted cel.
    click_node(&mut harness, "tone", Modifiers::NONE);
    click_node(&mut harness, "cel", Modifiers::SHIFT);
    let muted = |harness: &Harness<'static, EditorApp>| {
        let nodes = &harness.state().document().nodes;
        (nodes["cel"].muted, nodes["tone"].muted)
    };
    assert_eq!(muted(&harness), (true, false));
    harness.key_press(Key::M);
    harness.run_steps(1);
    assert_eq!(muted(&harness), (true, true), "M mutes both");
    harness.key_press(Key::M);
    harness.run_steps(1);
    assert_eq!(muted(&harness), (false, false), "M again unmutes both");
    // Each press was one undo step.
    harness.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    harness.run_steps(1);
    assert_eq!(muted(&harness), (true, true));
    harness.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    harness.run_steps(1);
    assert_eq!(muted(&harness), (true, false));
}

#[test]
fn a_parameter_slider_changes_the_preview_and_undo_restores_it() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let original = preview(&harness);
    harness.state_mut().select("gamma");
    harness.run_steps(2);
    // The gamma node's parameters: `mode` (combo box), then the `gamma` slider.
    let slider = harness.get_by_role(Role::Slider);
    slider.focus();
    harness.run_steps(1);
    for _ in 0..5 {
        harness.key_press(Key::ArrowRight);
        harness.run_steps(1);
    }
    let gamma = harness.state().document().nodes["gamma"]
        .params
        .get("gamma")
        .cloned();
    assert!(gamma.is_some(), "the slider set gamma.gamma");
    settle(&mut harness);
    let changed = preview(&harness);
    assert!(differing(&original, &changed) > 100);
    // Five key presses are five steps; undo them all.
    for _ in 0..5 {
        harness.state_mut().undo();
    }
    settle(&mut harness);
    assert!(!harness.state().document().nodes["gamma"]
        .params
        .contains_key("gamma"));
    assert_eq!(preview(&harness), original);
}

#[test]
fn delete_removes_the_selection_but_not_while_a_text_field_has_focus() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    harness.state_mut().select("paper");
    harness.run_steps(2);
    // The paper's `texture` path field.
    harness.get_by_role(Role::TextInput).focus();
    harness.run_steps(1);
    harness.key_press(Key::Delete);
    harness.run_steps(1);
    assert!(harness.state().document().nodes.contains_key("paper"));
    harness.key_press(Key::Escape);
    harness.run_steps(1);
    harness.state_mut().select("paper");
    harness.run_steps(1);
    harness.key_press(Key::Delete);
    harness.run_steps(1);
    let doc = harness.state().document();
    assert!(!doc.nodes.contains_key("paper"));
    assert!(
        doc.links.iter().all(|l| !l.contains("paper.")),
        "{:?}",
        doc.links
    );
}

#[test]
fn ctrl_d_duplicates_the_selection_with_its_parameters() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    harness.state_mut().select("hatch_ink");
    harness.run_steps(1);
    harness.key_press_modifiers(Modifiers::COMMAND, Key::D);
    harness.run_steps(1);
    let app = harness.state();
    let copy = &app.document().nodes["hatch_ink_2"];
    let original = &app.document().nodes["hatch_ink"];
    assert_eq!(copy.kind, "ink");
    assert_eq!(copy.params, original.params);
    assert_eq!(copy.pos, (original.pos.0 + 40.0, original.pos.1 + 40.0));
    assert!(app.selection().contains("hatch_ink_2"));
}

#[test]
fn a_path_parameter_is_picked_with_the_file_browser_and_stored_relative_to_the_graph() {
    let (dir, _file, options) = setup();
    let images = dir.path().join("img");
    std::fs::create_dir_all(&images).expect("img/");
    let paper = images.join("paper.png");
    std::fs::copy(
        common::root().join("assets/textures/HR_SketchPaper.png"),
        &paper,
    )
    .expect("copy the paper texture");
    let mut harness = harness(options);
    let before = preview(&harness);
    harness.state_mut().select("paper");
    harness.run_steps(2);
    harness.get_by_label("…").click();
    harness.run_steps(2);
    let purpose = harness
        .state()
        .browsing()
        .expect("the file browser is open");
    assert_eq!(
        purpose,
        Browse::Param {
            node: "paper".into(),
            param: "texture"
        }
    );
    // What the browser hands back when the user picks the file.
    harness.state_mut().picked(purpose, paper);
    settle(&mut harness);
    assert_eq!(
        harness.state().document().nodes["paper"].params["texture"],
        inkgraph::graph::ParamValue::Text("img/paper.png".into())
    );
    assert!(
        differing(&preview(&harness), &before) > 100,
        "the image paper shows"
    );
}

#[test]
fn a_wire_dragged_between_pins_connects_them_and_a_wrong_typed_drop_is_refused() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    unwire(&mut harness, "gamma", "color");
    // Fit every node into the view (gamma starts under the side panel).
    harness.hover_at(egui::pos2(300.0, 300.0));
    harness.key_press(Key::Home);
    harness.run_steps(3);
    let has_wire = |harness: &Harness<'static, EditorApp>, link: &str| {
        harness.state().document().links.iter().any(|l| l == link)
    };
    assert!(!has_wire(&harness, "paper.color -> gamma.color"));

    drag_wire(&mut harness, ("paper", "color"), ("gamma", "color"));
    assert!(
        has_wire(&harness, "paper.color -> gamma.color"),
        "{:?}",
        harness.state().document().links
    );

    // Depth into a colour input: refused, the reason shown, the wire kept.
    let before = harness.state().document().clone();
    drag_wire(&mut harness, ("scene", "depth"), ("gamma", "color"));
    assert_eq!(*harness.state().document(), before);
    harness.get_by_label_contains("scene.depth is Depth but gamma.color expects Color");
}

#[test]
fn right_click_or_backspace_on_a_slider_resets_it_and_a_typed_value_is_one_undo_step() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let set = |harness: &mut Harness<'static, EditorApp>, x: f32| {
        harness.state_mut().apply(
            Edit::SetParam {
                node: "gamma".into(),
                param: "gamma".into(),
                value: Value::Float(x),
            },
            false,
        );
    };
    set(&mut harness, 2.9);
    harness.state_mut().select("gamma");
    harness.run_steps(2);
    // Near the slider's left end, where a left click would set about 1.1.
    let rect = harness.get_by_role(Role::Slider).rect();
    let at = egui::pos2(rect.left() + 0.05 * rect.width(), rect.center().y);
    click_button_at(
        &mut harness,
        at,
        egui::PointerButton::Secondary,
        Modifiers::NONE,
    );
    assert!(
        (gamma_of(&harness) - 2.2).abs() < 1e-6,
        "{}",
        gamma_of(&harness)
    );
    harness.state_mut().undo();
    harness.run_steps(1);
    assert!(
        (gamma_of(&harness) - 2.9).abs() < 1e-6,
        "the reset is one step"
    );

    // Backspace with the pointer over the slider: reset, and the node stays.
    harness.hover_at(at);
    harness.run_steps(1);
    harness.key_press(Key::Backspace);
    harness.run_steps(2);
    assert!(
        (gamma_of(&harness) - 2.2).abs() < 1e-6,
        "{}",
        gamma_of(&harness)
    );
    assert!(harness.state().document().nodes.contains_key("gamma"));

    // Typing 1.75 into the slider's field: one step.
    set(&mut harness, 2.9);
    harness.run_steps(1);
    harness.get_by_role(Role::SpinButton).click();
    harness.run_steps(2);
    harness.key_press_modifiers(Modifiers::COMMAND, Key::A);
    harness.get_by_role(Role::SpinButton).type_text("1.75");
    harness.run_steps(1);
    harness.key_press(Key::Enter);
    harness.run_steps(2);
    assert!(
        (gamma_of(&harness) - 1.75).abs() < 1e-6,
        "{}",
        gamma_of(&harness)
    );
    harness.state_mut().undo();
    assert!(
        (gamma_of(&harness) - 2.9).abs() < 1e-6,
        "{}",
        gamma_of(&harness)
    );
}
