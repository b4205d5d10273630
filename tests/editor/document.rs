//! The document as a file: opening (also files that are broken, unknown or newer), saving
//! canonically, autosave recovery, export, a snapshot of the whole window, the keys table.

use crate::support::*;

#[test]
fn opening_sketch_shows_every_node_a_preview_and_thumbnails() {
    let (_dir, _file, options) = setup();
    let harness = harness(options);
    let app = harness.state();
    let image = app.preview_image().expect("preview");
    assert_eq!((image.width, image.height), (128, 128));
    assert_eq!(app.thumbnail_ids().len(), 13, "{:?}", app.thumbnail_ids());
    for title in ["antialias", "gamma", "cel (cel_quantize)", "scene"] {
        harness.get_by_label(title);
    }
    assert!(!harness.state().node_problems().contains_key("gamma"));
}

#[test]
fn save_writes_the_canonical_ron_and_clears_the_unsaved_mark() {
    let (_dir, file, options) = setup();
    let mut harness = harness(options);
    assert!(!harness.state_mut().title().contains('*'));
    harness.state_mut().apply(
        Edit::SetMuted {
            node: "paper".into(),
            muted: true,
        },
        false,
    );
    harness.state_mut().apply(
        Edit::SetParam {
            node: "gamma".into(),
            param: "gamma".into(),
            value: Value::Float(1.8),
        },
        false,
    );
    harness.run_steps(1);
    assert!(harness.state_mut().title().starts_with("sketch.ron*"));
    harness.key_press_modifiers(Modifiers::COMMAND, Key::S);
    harness.run_steps(2);
    assert!(!harness.state_mut().title().contains('*'));
    let expected = SKETCH
        .replace("version: 1,", "version: 4,")
        .replace(
            "            kind: \"gamma\",\n            pos: (1760.0, 0.0),\n            params: {},",
            "            kind: \"gamma\",\n            pos: (1760.0, 0.0),\n            params: {\n                \"gamma\": 1.8,\n            },",
        )
        .replace(
            "            kind: \"paper\",\n            pos: (1540.0, 0.0),\n            params: {},",
            "            kind: \"paper\",\n            pos: (1540.0, 0.0),\n            params: {},\n            muted: true,",
        );
    assert_ne!(expected, SKETCH);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), expected);
}

#[test]
fn an_autosave_is_offered_back_after_a_crash() {
    let (_dir, file, options) = setup();
    {
        let mut harness = harness(options.clone());
        harness
            .state_mut()
            .apply(Edit::RemoveNode { id: "hatch".into() }, false);
        harness.state_mut().autosave();
        // The harness is dropped without saving: the process "crashed".
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), SKETCH);
    let mut harness = harness(options);
    assert!(harness.state().offers_recovery());
    harness.get_by_label("Restore").click();
    harness.run_steps(2);
    let app = harness.state_mut();
    assert!(!app.document().nodes.contains_key("hatch"));
    assert!(app.is_dirty());
    assert!(!app.offers_recovery());
}

#[test]
fn a_validation_problem_is_shown_on_its_node_and_the_preview_keeps_the_last_frame() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let good = preview(&harness);
    unwire(&mut harness, "gamma", "color");
    settle(&mut harness);
    let problems = harness.state().node_problems();
    let text =
        "required input \"color\" (Color) is not connected: link a Color output to \"gamma.color\"";
    assert_eq!(problems["gamma"], [text.to_string()]);
    harness.get_by_label(text);
    assert_eq!(preview(&harness), good, "the last good frame stays");
}

#[test]
fn export_writes_a_png_and_the_command_line_reproduces_the_view() {
    let (dir, file, options) = setup();
    let mut harness = harness(options);
    harness.state_mut().apply(
        Edit::SetParam {
            node: "gamma".into(),
            param: "gamma".into(),
            value: Value::Float(1.8),
        },
        false,
    );
    let out = dir.path().join("out.png");
    harness.state_mut().export(out.clone(), (48, 32), 2);
    harness.state_mut().wait_export();
    let png = image::open(&out).expect("a PNG was written");
    assert_eq!((png.width(), png.height()), (48, 32));
    let cmd = harness.state().command_line();
    assert_eq!(
        cmd,
        format!("inkgraph render {} --set gamma.gamma=1.8", file.display())
    );
}

#[test]
fn snapshot_of_the_editor_with_sketch() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    // Node sizes settle over a few frames (egui-snarl sizes a node from the last one).
    harness.run_steps(8);
    // The status bar holds timings, which vary from run to run.
    harness.mask(egui::Rect::from_min_max(
        egui::pos2(0.0, 600.0),
        egui::pos2(1000.0, 640.0),
    ));
    // Software rasterizers differ in antialiasing by a few levels on edges.
    harness.snapshot_options(
        "editor_sketch",
        &SnapshotOptions::new().threshold(2.0).max_failed_pixels(400),
    );
}

#[test]
fn a_file_with_an_unknown_kind_opens_with_the_node_marked() {
    let (dir, _file, mut options) = setup();
    let broken = dir.path().join("broken.ron");
    std::fs::write(
        &broken,
        SKETCH.replace("kind: \"hatch\"", "kind: \"hatchh\""),
    )
    .unwrap();
    options.graph = Some(broken);
    let harness = harness(options);
    let problems = &harness.state().node_problems()["hatch"];
    assert!(
        problems[0].contains("unknown node kind \"hatchh\" (did you mean \"hatch\"?)"),
        "{problems:?}"
    );
    harness.get_by_label("hatch (missing kind \"hatchh\")");
    assert!(
        harness.state().preview_image().is_none(),
        "the output is cut off by the broken node: no image"
    );
    // The nodes upstream of it keep their thumbnails; it and those it feeds have none.
    let thumbnails = harness.state().thumbnail_ids();
    for upstream in ["scene", "lighting", "shadow", "cel", "tone"] {
        assert!(thumbnails.contains(&upstream.to_string()), "{thumbnails:?}");
    }
    for cut in ["hatch", "hatch_ink", "gamma", "antialias"] {
        assert!(!thumbnails.contains(&cut.to_string()), "{thumbnails:?}");
    }
}

#[test]
fn a_file_of_a_newer_format_version_is_never_saved_over() {
    // Saving a version-5 file as version 4 would drop whatever version 5 holds: the
    // title says it is read-only, Ctrl+S writes nothing and asks for another file, and
    // Save As writes a version-4 copy elsewhere, which is then saved as usual.
    let (dir, file, options) = setup();
    let newer = SKETCH.replace("version: 1,", "version: 5,");
    std::fs::write(&file, &newer).expect("write");
    let mut harness = harness(options);
    assert!(
        harness
            .state_mut()
            .title()
            .contains("(read-only: format version 5)"),
        "{}",
        harness.state_mut().title()
    );
    harness.key_press_modifiers(Modifiers::COMMAND, Key::S);
    harness.run_steps(2);
    assert_eq!(
        std::fs::read_to_string(&file).expect("read"),
        newer,
        "not saved over"
    );
    assert!(!harness.state_mut().save(), "save refuses");
    assert!(
        !harness.state_mut().save_as(&file),
        "save as over it refuses too"
    );
    assert_eq!(std::fs::read_to_string(&file).expect("read"), newer);
    let copy = dir.path().join("copy.ron");
    assert!(harness.state_mut().save_as(&copy));
    assert!(std::fs::read_to_string(&copy)
        .expect("copy")
        .contains("version: 4,"));
    assert!(!harness.state_mut().title().contains("read-only"));
    assert!(harness.state_mut().save(), "the copy saves as usual");
}

#[test]
fn a_file_with_a_missing_field_opens_the_editor_with_the_reason_and_is_not_saved_over() {
    let (dir, _file, mut options) = setup();
    let broken = dir.path().join("no_kind.ron");
    let text = SKETCH.replacen("kind: \"gamma\",", "", 1);
    std::fs::write(&broken, &text).expect("write");
    options.graph = Some(broken.clone());
    let mut harness = harness(options);
    let (message, error) = harness.state().message().expect("the reason is shown");
    assert!(error);
    assert!(message.contains("no_kind.ron:"), "{message}");
    assert!(message.contains("missing field named `kind`"), "{message}");
    harness.get_by_label_contains("missing field named `kind`");
    assert_eq!(
        harness.state().file(),
        None,
        "untitled: Save asks for a name"
    );
    assert!(harness.state().document().nodes.contains_key("scene"));
    harness.state_mut().save();
    harness.run_steps(1);
    assert_eq!(std::fs::read_to_string(&broken).unwrap(), text);
}

/// `docs/keys.md` and the README's keys table are the editor's keys table (the F1
/// window's), generated.
#[test]
fn committed_keys_reference_is_current() {
    let regenerate =
        "run `INKGRAPH_UPDATE_DOCS=1 cargo test --test editor committed_keys_reference_is_current`";
    common::assert_generated_doc_current(
        "docs/keys.md",
        &inkgraph::docs::keys_markdown(),
        regenerate,
    );
    // The README's editor section shows the same table between its two marker lines.
    let readme = std::fs::read_to_string(common::root().join("README.md")).expect("README.md");
    let (begin, end) = (
        "<!-- keys: generated from src/editor/keys.rs by INKGRAPH_UPDATE_DOCS=1 -->\n",
        "<!-- end of keys -->",
    );
    let (before, rest) = readme.split_once(begin).expect("the README's keys marker");
    let (_, after) = rest
        .split_once(end)
        .expect("the README's end-of-keys marker");
    let expected = format!(
        "{before}{begin}{}{end}{after}",
        inkgraph::docs::keys_table()
    );
    common::assert_generated_doc_current("README.md", &expected, regenerate);
}
