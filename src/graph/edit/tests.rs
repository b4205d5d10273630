//! The edit API on the embedded sketch graph: refusals with reasons, exact inverses,
//! coalesced drags, canonical saves.

use std::collections::BTreeSet;

use super::*;
use crate::graph::{Endpoint, GraphDocument, Value};
use crate::nodes::registry;

fn sketch() -> GraphDocument {
    GraphDocument::from_ron(crate::defaults::GRAPH_RON)
        .expect("the embedded graph parses")
        .migrate()
}

fn end(node: &str, socket: &str) -> Endpoint {
    Endpoint {
        node: node.to_string(),
        socket: socket.to_string(),
    }
}

fn add(kind: &str, id: &str) -> Edit {
    Edit::AddNode {
        id: id.to_string(),
        node: NodeDocument {
            kind: kind.to_string(),
            pos: (10.0, 20.0),
            params: Default::default(),
            muted: false,
            collapsed: false,
            thumbnail_hidden: false,
        },
    }
}

/// Applying an edit and then its inverse gives back the same bytes.
fn assert_round_trip(edit: Edit) {
    let mut doc = sketch();
    let before = doc.to_ron();
    let applied = edit.apply(&mut doc, registry()).expect("edit applies");
    assert_ne!(doc.to_ron(), before, "{edit:?} changed nothing");
    applied
        .inverse
        .apply(&mut doc, registry())
        .expect("inverse applies");
    assert_eq!(doc.to_ron(), before, "the inverse of {edit:?} is not exact");
}

#[test]
fn every_edit_has_an_exact_inverse() {
    assert_round_trip(add("gamma", "gamma_2"));
    assert_round_trip(Edit::RemoveNode {
        id: "shadow".into(),
    });
    assert_round_trip(Edit::Connect {
        from: end("tone", "color"),
        to: end("paper", "color"),
    });
    assert_round_trip(Edit::Disconnect {
        to: end("gamma", "color"),
    });
    assert_round_trip(Edit::SetParam {
        node: "gamma".into(),
        param: "gamma".into(),
        value: Value::Float(1.8),
    });
    assert_round_trip(Edit::SetParam {
        node: "hatch_ink".into(),
        param: "opacity".into(),
        value: Value::Float(1.0),
    });
    assert_round_trip(Edit::SetOutput {
        output: end("lighting", "terms"),
    });
    assert_round_trip(Edit::Move {
        node: "cel".into(),
        pos: (1.0, 2.0),
    });
    assert_round_trip(Edit::SetMuted {
        node: "paper".into(),
        muted: true,
    });
    assert_round_trip(Edit::Batch(vec![
        add("gamma", "g2"),
        Edit::Connect {
            from: end("paper", "color"),
            to: end("g2", "color"),
        },
    ]));
}

#[test]
fn a_wrong_typed_wire_is_refused_with_both_types() {
    let mut doc = sketch();
    let before = doc.to_ron();
    let err = Edit::Connect {
        from: end("scene", "depth"),
        to: end("gamma", "color"),
    }
    .apply(&mut doc, registry())
    .expect_err("Depth into Color");
    assert_eq!(
        err.to_string(),
        "scene.depth is Depth but gamma.color expects Color"
    );
    assert_eq!(doc.to_ron(), before, "a refused edit changes nothing");
}

#[test]
fn a_wire_closing_a_loop_is_refused_with_the_loop() {
    let mut doc = sketch();
    let err = Edit::Connect {
        from: end("gamma", "color"),
        to: end("tone", "albedo"),
    }
    .apply(&mut doc, registry())
    .expect_err("cycle");
    let text = err.to_string();
    assert!(text.contains("would make a cycle"), "{text}");
    assert!(text.contains("tone -> hatch_ink"), "{text}");
    assert!(text.ends_with("-> gamma -> tone"), "{text}");
}

#[test]
fn connecting_an_input_replaces_its_wire_in_place() {
    let mut doc = sketch();
    let index = doc
        .links
        .iter()
        .position(|l| l == "paper.color -> gamma.color")
        .unwrap();
    Edit::Connect {
        from: end("tone", "color"),
        to: end("gamma", "color"),
    }
    .apply(&mut doc, registry())
    .expect("connect");
    let into_gamma: Vec<&String> = doc
        .links
        .iter()
        .filter(|l| l.ends_with("-> gamma.color"))
        .collect();
    assert_eq!(into_gamma, ["tone.color -> gamma.color"]);
    assert_eq!(doc.links[index], "tone.color -> gamma.color");
}

#[test]
fn out_of_range_and_unknown_parameters_are_refused() {
    let mut doc = sketch();
    let err = Edit::SetParam {
        node: "gamma".into(),
        param: "gamma".into(),
        value: Value::Float(9.0),
    }
    .apply(&mut doc, registry())
    .expect_err("out of range");
    assert!(err.to_string().contains("out of range"), "{err}");
    let err = Edit::SetParam {
        node: "gamma".into(),
        param: "gama".into(),
        value: Value::Float(2.0),
    }
    .apply(&mut doc, registry())
    .expect_err("unknown");
    assert_eq!(err.to_string(), "kind \"gamma\" has no parameter \"gama\"");
    let err = Edit::SetParam {
        node: "gamma".into(),
        param: "mode".into(),
        value: Value::Float(2.0),
    }
    .apply(&mut doc, registry())
    .expect_err("wrong type");
    assert!(err.to_string().contains("expected one of"), "{err}");
}

#[test]
fn an_edit_reports_the_problems_it_causes() {
    let mut doc = sketch();
    let applied = Edit::Disconnect {
        to: end("gamma", "color"),
    }
    .apply(&mut doc, registry())
    .expect("disconnect");
    assert_eq!(applied.diagnostics.len(), 1, "{:?}", applied.diagnostics);
    assert_eq!(applied.diagnostics[0].node.as_deref(), Some("gamma"));
    assert!(applied.diagnostics[0]
        .message
        .contains("required input \"color\""));
    // Fixing it reports nothing new.
    let fixed = Edit::Connect {
        from: end("paper", "color"),
        to: end("gamma", "color"),
    }
    .apply(&mut doc, registry())
    .expect("connect");
    assert!(fixed.diagnostics.is_empty());
    assert!(problems(&doc, registry()).is_empty());
}

#[test]
fn muting_a_node_without_a_passthrough_says_it_still_runs() {
    let mut doc = sketch();
    let applied = Edit::SetMuted {
        node: "scene".into(),
        muted: true,
    }
    .apply(&mut doc, registry())
    .expect("mute");
    assert!(applied.diagnostics[0].message.contains("still runs"));
    let applied = Edit::SetMuted {
        node: "paper".into(),
        muted: true,
    }
    .apply(&mut doc, registry())
    .expect("mute");
    assert!(applied.diagnostics.is_empty());
    assert_eq!(
        mute_passthrough(&doc, registry(), "paper"),
        Some(("color", "color"))
    );
}

#[test]
fn a_drag_is_one_undo_step_and_redo_replays_its_end() {
    let mut doc = sketch();
    let original = doc.to_ron();
    let mut history = History::default();
    for g in [1.5, 1.6, 1.7, 1.8] {
        history
            .apply(
                Edit::SetParam {
                    node: "gamma".into(),
                    param: "gamma".into(),
                    value: Value::Float(g),
                },
                true,
                &mut doc,
                registry(),
            )
            .expect("set");
    }
    history.end_drag();
    let dragged = doc.to_ron();
    assert!(dragged.contains("\"gamma\": 1.8"), "{dragged}");
    assert!(history.undo(&mut doc, registry()));
    assert_eq!(doc.to_ron(), original, "one undo reverts the whole drag");
    assert!(!history.can_undo());
    assert!(history.redo(&mut doc, registry()));
    assert_eq!(doc.to_ron(), dragged);
    assert!(!history.redo(&mut doc, registry()));
}

/// Guards `History::undo` ending an open drag (Ctrl+Z while a slider or the camera is
/// still held): without it the next drag merged into the step before the undone one,
/// here the added node's, so its undo removed the node with the drag (checked by
/// taking `self.open = None` out of `undo`: this test then fails).
#[test]
fn an_undo_during_a_drag_ends_it_and_the_next_drag_is_a_step_of_its_own() {
    let mut doc = sketch();
    let mut history = History::default();
    let set = |g| Edit::SetParam {
        node: "gamma_2".into(),
        param: "gamma".into(),
        value: Value::Float(g),
    };
    let before = doc.to_ron();
    history
        .apply(add("gamma", "gamma_2"), false, &mut doc, registry())
        .expect("add");
    let added = doc.to_ron();
    history
        .apply(set(1.5), true, &mut doc, registry())
        .expect("first drag");
    // Undone while the pointer is still down: no end_drag.
    assert!(history.undo(&mut doc, registry()));
    assert_eq!(doc.to_ron(), added);
    for g in [1.6, 1.7] {
        history
            .apply(set(g), true, &mut doc, registry())
            .expect("second drag");
    }
    history.end_drag();
    let dragged = doc.to_ron();
    assert!(history.undo(&mut doc, registry()));
    assert_eq!(
        doc.to_ron(),
        added,
        "the node is there with its original parameter"
    );
    assert!(history.undo(&mut doc, registry()));
    assert_eq!(doc.to_ron(), before, "the second undo removes the node");
    assert!(!history.can_undo());
    assert!(history.redo(&mut doc, registry()));
    assert_eq!(doc.to_ron(), added);
    assert!(history.redo(&mut doc, registry()));
    assert_eq!(doc.to_ron(), dragged);
    assert!(!history.can_redo());
}

#[test]
fn separate_clicks_are_separate_steps_and_a_new_edit_clears_redo() {
    let mut doc = sketch();
    let mut history = History::default();
    let set = |g| Edit::SetParam {
        node: "gamma".into(),
        param: "gamma".into(),
        value: Value::Float(g),
    };
    history
        .apply(set(1.5), false, &mut doc, registry())
        .unwrap();
    history
        .apply(set(1.6), false, &mut doc, registry())
        .unwrap();
    assert!(history.undo(&mut doc, registry()));
    assert!(doc.to_ron().contains("\"gamma\": 1.5"));
    history
        .apply(set(2.5), false, &mut doc, registry())
        .unwrap();
    assert!(!history.can_redo());
}

#[test]
fn canonical_save_is_the_cli_round_trip_in_the_current_version() {
    let doc = sketch();
    let text = canonical_ron(&doc, registry());
    let graph = crate::defaults::graph().expect("embedded graph");
    assert_eq!(text, graph.to_document().to_ron());
    assert!(text.contains("version: 4"), "{text}");
    // Same wire order as the file: an unchanged graph saves with a one-line diff.
    let original: Vec<&str> = crate::defaults::GRAPH_RON.lines().collect();
    let saved: Vec<&str> = text.lines().collect();
    let differing: Vec<(&&str, &&str)> = original
        .iter()
        .zip(&saved)
        .filter(|(a, b)| a != b)
        .collect();
    assert_eq!(differing, [(&"    version: 1,", &"    version: 4,")]);
}

#[test]
fn a_muted_node_saves_and_loads_and_a_v1_file_cannot_mute() {
    let mut doc = sketch();
    Edit::SetMuted {
        node: "paper".into(),
        muted: true,
    }
    .apply(&mut doc, registry())
    .unwrap();
    let text = canonical_ron(&doc, registry());
    assert!(text.contains("muted: true"), "{text}");
    let graph =
        crate::graph::load_str(&text, std::path::Path::new("t.ron"), registry()).expect("loads");
    assert!(graph.nodes["paper"].muted);
    let v1 = text.replace("version: 4", "version: 1");
    let err = crate::graph::load_str(&v1, std::path::Path::new("t.ron"), registry())
        .expect_err("muted in v1");
    assert!(
        err.to_string().contains("`muted` needs format version 2"),
        "{err}"
    );
}

#[test]
fn view_flags_save_canonically_undo_and_a_v2_file_cannot_hold_them() {
    for (flag, name) in [
        (ViewFlag::Collapsed, "collapsed"),
        (ViewFlag::ThumbnailHidden, "thumbnail_hidden"),
    ] {
        let mut doc = sketch();
        let set = Edit::SetViewFlag {
            node: "paper".into(),
            flag,
            on: true,
        };
        let applied = set.apply(&mut doc, registry()).unwrap();
        let text = canonical_ron(&doc, registry());
        assert!(text.contains(&format!("{name}: true")), "{text}");
        assert_eq!(text.matches(name).count(), 1, "only where set: {text}");
        let reloaded = GraphDocument::from_ron(&text).expect("parses");
        assert_eq!(
            canonical_ron(&reloaded, registry()),
            text,
            "save → load → save"
        );
        assert_eq!(reloaded.links, doc.links, "its wires kept");
        let v2 = text.replace("version: 4", "version: 2");
        let err = crate::graph::load_str(&v2, std::path::Path::new("t.ron"), registry())
            .expect_err("a version 3 flag in v2");
        assert!(
            err.to_string()
                .contains(&format!("`{name}` needs format version 3")),
            "{err}"
        );
        applied.inverse.apply(&mut doc, registry()).unwrap();
        assert_eq!(
            canonical_ron(&doc, registry()),
            canonical_ron(&sketch(), registry())
        );
    }
}

#[test]
fn copy_and_paste_round_trips_through_ron_text_with_fresh_ids() {
    let mut doc = sketch();
    let ids: BTreeSet<String> = ["outline", "thicken"].map(String::from).into();
    let text = fragment(&doc, &ids).to_ron();
    let parsed = GraphDocument::from_ron(&text).expect("clipboard text parses");
    let (edit, new_ids) = paste(&doc, &parsed, (0.0, 900.0));
    assert_eq!(new_ids, ["outline_2", "thicken_2"]);
    edit.apply(&mut doc, registry()).expect("paste");
    assert!(doc
        .links
        .contains(&"outline_2.outline -> thicken_2.mask".to_string()));
    // Pasted with their layout: thicken stands 440 right of the outline in sketch.ron.
    assert_eq!(doc.nodes["outline_2"].pos, (0.0, 900.0));
    assert_eq!(doc.nodes["thicken_2"].pos, (440.0, 900.0));
}

#[test]
fn fresh_ids_never_collide() {
    let doc = sketch();
    assert_eq!(fresh_id(&doc, "lighting"), "lighting_2");
    assert_eq!(fresh_id(&doc, "linear_depth"), "linear_depth");
}

#[test]
fn the_planner_bypasses_a_muted_node_passing_its_first_matching_input() {
    use crate::plan::{NodeState, Plan};
    let mut doc = sketch();
    Edit::SetMuted {
        node: "paper".into(),
        muted: true,
    }
    .apply(&mut doc, registry())
    .unwrap();
    let graph = check(&doc, registry(), None).expect("checks");
    let plan = Plan::build(&graph, 8, 8, 4096, &|_| 0).expect("plan");
    assert_eq!(plan.states["paper"], NodeState::Bypassed);
    let gamma = plan.steps.iter().find(|s| s.node == "gamma").unwrap();
    let source = gamma.inputs[0].expect("gamma reads a texture");
    assert_eq!(plan.resources[source].producer.node, "outline_ink");
    // A muted node with nothing to pass (the scene) still runs.
    Edit::SetMuted {
        node: "scene".into(),
        muted: true,
    }
    .apply(&mut doc, registry())
    .unwrap();
    let graph = check(&doc, registry(), None).expect("checks");
    let plan = Plan::build(&graph, 8, 8, 4096, &|_| 0).expect("plan");
    assert_eq!(plan.states["scene"], NodeState::Run);
}
