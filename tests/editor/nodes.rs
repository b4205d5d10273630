//! A node's own switches (#32): collapsing it (its wires kept, saved in the file) and
//! turning its thumbnail off; and the status bar, whose problem clears when it is fixed.

use crate::support::*;

fn height(harness: &Harness<'static, EditorApp>, id: &str) -> f32 {
    harness.state().node_screen_rect(id).unwrap().height()
}

/// Picks `label` from node `id`'s menu.
fn node_menu(harness: &mut Harness<'static, EditorApp>, id: &str, label: &str) {
    let centre = harness.state().node_screen_rect(id).unwrap().center();
    click_button_at(
        harness,
        centre,
        egui::PointerButton::Secondary,
        Modifiers::NONE,
    );
    harness.get_by_label(label).click();
    harness.run_steps(3);
}

#[test]
fn h_collapses_the_selection_keeping_its_wires_and_the_file_keeps_it() {
    let (_dir, file, options) = setup();
    let mut harness = harness(options.clone());
    let open = height(&harness, "hatch");
    let links = harness.state().document().links.clone();
    click_node(&mut harness, "hatch", Modifiers::NONE);
    harness.key_press(Key::H);
    harness.run_steps(4);
    assert!(harness.state().document().nodes["hatch"].collapsed);
    let zoom = harness.state().graph_zoom();
    assert!(
        height(&harness, "hatch") < 40.0 * zoom,
        "{open} → {}: its title alone",
        height(&harness, "hatch")
    );
    assert_eq!(harness.state().document().links, links, "its wires kept");
    assert!(harness.state_mut().save());
    let saved = std::fs::read_to_string(&file).expect("saved");
    assert!(
        saved.contains("version: 4,") && saved.contains("collapsed: true"),
        "{saved}"
    );
    // Opened again, it is drawn collapsed; H again opens it, Ctrl+Z collapses it back.
    let mut again = super::support::harness(options);
    assert!(height(&again, "hatch") < 40.0 * zoom);
    assert!(!again.state_mut().is_dirty());
    click_node(&mut again, "hatch", Modifiers::NONE);
    again.key_press(Key::H);
    again.run_steps(4);
    assert!(!again.state().document().nodes["hatch"].collapsed);
    assert!((height(&again, "hatch") - open).abs() < 2.0);
    again.state_mut().undo();
    assert!(again.state().document().nodes["hatch"].collapsed);
    // The menu does it too.
    again.run_steps(2);
    node_menu(&mut again, "hatch", "Expand (H)");
    assert!(!again.state().document().nodes["hatch"].collapsed);
}

#[test]
fn a_nodes_thumbnail_is_turned_off_and_on_from_its_menu_and_the_file_keeps_it() {
    let (_dir, file, options) = setup();
    let mut harness = harness(options.clone());
    let (hatch, lighting) = (height(&harness, "hatch"), height(&harness, "lighting"));
    node_menu(&mut harness, "hatch", "Hide thumbnail");
    let zoom = harness.state().graph_zoom();
    assert!(
        hatch - height(&harness, "hatch") >= 60.0 * zoom,
        "{hatch} → {}",
        height(&harness, "hatch")
    );
    assert!(
        (height(&harness, "lighting") - lighting).abs() < 1.0,
        "the others keep theirs"
    );
    // Not rendered: left out of the thumbnail frame's roots, its texture freed.
    settle(&mut harness);
    let ids = harness.state().thumbnail_ids();
    assert!(
        !ids.iter().any(|id| id == "hatch") && ids.len() == 12,
        "{ids:?}"
    );
    let graph = inkgraph::graph::load_str(
        &harness.state().document().to_ron(),
        &file,
        inkgraph::nodes::registry(),
    )
    .expect("checks");
    let roots = inkgraph::editor::preview::thumbnail_sockets(&graph);
    assert_eq!(roots.len(), 12, "{roots:?}");
    assert!(roots.iter().all(|r| r.node != "hatch"), "{roots:?}");
    // Saved with the file (version 3, only where set); opened again, still hidden.
    assert!(harness.state_mut().save());
    let saved = std::fs::read_to_string(&file).expect("saved");
    assert!(
        saved.contains("version: 4,") && saved.matches("thumbnail_hidden: true").count() == 1,
        "{saved}"
    );
    assert_eq!(saved.matches("thumbnail_hidden").count(), 1, "{saved}");
    let mut again = super::support::harness(options);
    assert!(!again.state_mut().is_dirty());
    assert!((height(&again, "hatch") - height(&harness, "hatch")).abs() < 1.0);
    assert!(!again.state().thumbnail_ids().iter().any(|id| id == "hatch"));
    // Shown again: rendered again; undo hides it, one step.
    node_menu(&mut again, "hatch", "Show thumbnail");
    settle(&mut again);
    again.run_steps(2);
    assert!((height(&again, "hatch") - hatch).abs() < 1.0);
    assert!(again.state().thumbnail_ids().iter().any(|id| id == "hatch"));
    again.state_mut().undo();
    assert!(again.state().document().nodes["hatch"].thumbnail_hidden);
}

#[test]
fn a_problem_in_the_status_bar_clears_when_it_is_fixed() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    unwire(&mut harness, "gamma", "color");
    harness.run_steps(2);
    let (shown, _) = harness.state().message().expect("the problem is shown");
    assert!(shown.contains("gamma"), "{shown}");
    harness.get_by_label(shown);
    // Fixed by undo: the message goes with its cause.
    harness.state_mut().undo();
    harness.run_steps(2);
    assert_eq!(harness.state().message(), None);
    // Fixed by wiring it again: likewise.
    unwire(&mut harness, "gamma", "color");
    assert!(harness.state().message().is_some());
    assert!(harness.state_mut().apply(
        Edit::Connect {
            from: end("paper", "color"),
            to: end("gamma", "color")
        },
        false
    ));
    assert_eq!(harness.state().message(), None);
}
