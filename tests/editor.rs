//! The editor, driven through its UI with egui_kittest (wgpu on whatever adapter exists,
//! lavapipe in CI, no display): open, add through the search menu, refuse a wrong-typed
//! wire, mute, parameters, undo/redo with identical previews, save, autosave recovery,
//! problems on their node, a snapshot of the whole window; the committed keys table.
#![cfg(feature = "editor")]

mod common;

use std::path::PathBuf;
use std::time::Duration;

use egui::accesskit::Role;
use egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};

use egui_kittest::wgpu::WgpuTestRenderer;
use inkgraph::editor::app::{headless_render_state, Browse, EditorApp, EditorOptions};
use inkgraph::graph::edit::Edit;
use inkgraph::graph::{Endpoint, Value};

const SKETCH: &str = include_str!("../graphs/sketch.ron");

fn end(node: &str, socket: &str) -> Endpoint {
    Endpoint {
        node: node.to_string(),
        socket: socket.to_string(),
    }
}

/// A copy of sketch.ron in a fresh directory, with the editor's user directories there
/// too (tests never touch the real home).
fn setup() -> (tempfile::TempDir, PathBuf, EditorOptions) {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("sketch.ron");
    std::fs::write(&file, SKETCH).expect("write graph");
    let options = EditorOptions {
        graph: Some(file.clone()),
        model: None,
        preview_size: 128,
        thumbnail_size: 32,
        config_dir: dir.path().join("config"),
        data_dir: dir.path().join("data"),
        // Autosave is triggered by hand in the tests.
        autosave_every: Duration::from_secs(3600),
        timings: false,
        shaders: None,
    };
    (dir, file, options)
}

/// The editor and the harness on one device, as in the window: the previews are native
/// textures of egui's renderer.
fn harness(options: EditorOptions) -> Harness<'static, EditorApp> {
    let render_state = headless_render_state().unwrap_or_else(|e| panic!("editor: {e}"));
    let app =
        EditorApp::new(options, render_state.clone()).unwrap_or_else(|e| panic!("editor: {e}"));
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1000.0, 640.0))
        .renderer(WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    settle(&mut harness);
    harness
}

/// Renders the preview and thumbnails of the current document and shows them.
fn settle(harness: &mut Harness<'static, EditorApp>) {
    harness.run_steps(2);
    harness.state_mut().settle();
    harness.run_steps(2);
}

fn preview(harness: &Harness<'static, EditorApp>) -> Vec<[f32; 4]> {
    harness
        .state()
        .preview_image()
        .expect("a preview was rendered")
        .pixels
        .clone()
}

fn differing(a: &[[f32; 4]], b: &[[f32; 4]]) -> usize {
    a.iter()
        .zip(b)
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| (x - y).abs() > 1e-3))
        .count()
}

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

/// Clicks the middle of node `id` holding `modifiers` (shift adds it to egui-snarl's
/// selection, a plain click makes it the editor's).
fn click_node(harness: &mut Harness<'static, EditorApp>, id: &str, modifiers: Modifiers) {
    let rect = harness
        .state()
        .node_screen_rect(id)
        .unwrap_or_else(|| panic!("the {id} node was drawn"));
    click_at(harness, rect.center(), modifiers);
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
        .replace("version: 1,", "version: 2,")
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
    harness.state_mut().apply(
        Edit::Disconnect {
            to: end("gamma", "color"),
        },
        false,
    );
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
fn a_broken_node_that_does_not_reach_the_output_does_not_hold_up_the_preview() {
    let (dir, _file, mut options) = setup();
    let stray = dir.path().join("stray.ron");
    let text = SKETCH.replacen(
        "nodes: {",
        "nodes: {\n        \"stray\": (kind: \"no_such_kind\", pos: (0.0, 700.0)),",
        1,
    );
    std::fs::write(&stray, text).unwrap();
    options.graph = Some(stray);
    let harness = harness(options);
    let app = harness.state();
    assert!(app.node_problems().contains_key("stray"));
    assert!(
        app.preview_image().is_some(),
        "the preview renders without them"
    );
    let thumbnails = app.thumbnail_ids();
    assert_eq!(thumbnails.len(), 13, "{thumbnails:?}");
}

#[test]
fn a_thumbnail_is_the_render_of_its_nodes_first_output() {
    let (_dir, _file, options) = setup();
    let harness = harness(options);
    let thumb = harness
        .state()
        .thumbnail("outline")
        .expect("outline thumbnail");
    assert_eq!((thumb.width, thumb.height), (32, 32));
    let mut graph = inkgraph::graph::load_str(
        SKETCH,
        std::path::Path::new("sketch.ron"),
        inkgraph::nodes::registry(),
    )
    .unwrap();
    graph.output = end("outline", "outline");
    let gpu = inkgraph::runtime::Gpu::headless().expect("adapter");
    let mut renderer = inkgraph::runtime::Renderer::new(
        gpu,
        inkgraph::defaults::model(),
        inkgraph::nodes::registry(),
    )
    .expect("renderer");
    let reference = renderer.render(&graph, 32, 32).expect("render").image;
    // The same runtime, the same device kind: the same pixels (a raw mask, 0 or 1).
    assert_eq!(differing(&thumb.pixels, &reference.pixels), 0);
    let lit = thumb.pixels.iter().filter(|p| p[0] > 0.5).count();
    assert!(lit > 10, "the outline thumbnail shows lines ({lit} px)");
}

#[test]
fn snapshot_of_a_thumbnail() {
    let (_dir, _file, options) = setup();
    let harness = harness(options);
    // The colour node's thumbnail (the lit, toned model) as egui shows it, against
    // tests/snapshots/thumbnail_tone.png (UPDATE_SNAPSHOTS=1 re-makes it; a mismatch
    // writes .new.png and .diff.png beside it).
    let thumb = harness.state().thumbnail("tone").expect("tone thumbnail");
    let rgb = thumb.to_rgb8();
    let rgba = image::DynamicImage::ImageRgb8(rgb).to_rgba8();
    egui_kittest::image_snapshot_options(
        &rgba,
        "thumbnail_tone",
        &SnapshotOptions::new().threshold(2.0).max_failed_pixels(8),
    );
}

#[test]
fn dragging_on_the_preview_orbits_the_camera_in_one_undo_step_and_iso_resets_it() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let original = preview(&harness);
    let rect = harness.state().preview_rect();
    assert!(rect.width() > 100.0, "{rect:?}");
    harness.drag_at(rect.center());
    harness.run_steps(1);
    for i in 1..=4 {
        harness.hover_at(rect.center() + egui::vec2(10.0 * i as f32, 0.0));
        harness.run_steps(1);
    }
    harness.drop_at(rect.center() + egui::vec2(40.0, 0.0));
    harness.run_steps(1);
    let rotate = harness.state().document().nodes["scene"]
        .params
        .get("rotate")
        .cloned();
    let Some(inkgraph::graph::ParamValue::List(r)) = rotate else {
        panic!("dragging did not set scene.rotate: {rotate:?}");
    };
    assert!(r[1] > 5.0, "a horizontal drag turns about Y: {r:?}");
    settle(&mut harness);
    assert!(differing(&original, &preview(&harness)) > 100);
    harness.state_mut().undo();
    assert!(
        !harness.state().document().nodes["scene"]
            .params
            .contains_key("rotate"),
        "the whole drag is one undo step"
    );
    harness.state_mut().redo();
    harness.run_steps(1);
    harness.get_by_label("iso view").click();
    harness.run_steps(2);
    assert!(!harness.state().document().nodes["scene"]
        .params
        .contains_key("rotate"));
    settle(&mut harness);
    assert_eq!(preview(&harness), original);
}

#[test]
fn an_edited_shader_reloads_into_the_preview_and_a_broken_one_shows_its_line() {
    let (_dir, _file, mut options) = setup();
    let (_shaders_guard, shaders) = common::shaders_copy();
    options.shaders = Some(shaders.clone());
    let mut harness = harness(options);
    let before = preview(&harness);
    let red = |pixels: &[[f32; 4]]| {
        pixels
            .iter()
            .filter(|p| p[0] > 0.99 && p[1] < 0.01 && p[2] < 0.01)
            .count()
    };
    assert!(red(&before) < before.len() / 100);

    // sketch.ron ends in gamma: a gamma that paints red turns the whole preview red.
    common::edit_file(
        &shaders.join("pointwise/gamma.wgsl"),
        "    let inv = 1.0 / params.gamma;",
        "    return Out(vec4<f32>(1.0, 0.0, 0.0, 1.0));\n    let inv = 1.0 / params.gamma;",
    );
    harness.state_mut().check_shaders();
    settle(&mut harness);
    let edited = preview(&harness);
    assert_eq!(
        red(&edited),
        edited.len(),
        "the reloaded gamma runs: {:?}",
        harness.state().shader_error()
    );
    assert!(harness.state().shader_error().is_none());

    // A typo: the error names the file and line, the preview stays as it was.
    common::edit_file(
        &shaders.join("pointwise/cel_quantize.wgsl"),
        "fn apply(params",
        "oops fn apply(params",
    );
    harness.state_mut().check_shaders();
    settle(&mut harness);
    let error = harness
        .state()
        .shader_error()
        .expect("the error is shown")
        .to_string();
    assert!(
        error.contains("shaders/pointwise/cel_quantize.wgsl:"),
        "{error}"
    );
    harness.get_by_label("shader error: the last good shaders keep running");
    assert_eq!(differing(&preview(&harness), &edited), 0);

    // Fixed: the error goes away.
    common::edit_file(
        &shaders.join("pointwise/cel_quantize.wgsl"),
        "oops fn apply(params",
        "fn apply(params",
    );
    harness.state_mut().check_shaders();
    settle(&mut harness);
    assert!(harness.state().shader_error().is_none());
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

/// Drags with the mouse from one pin to another, as a user wires nodes.
fn drag_wire(harness: &mut Harness<'static, EditorApp>, from: (&str, &str), to: (&str, &str)) {
    let start = harness
        .state()
        .pin_screen_pos(from.0, from.1, true)
        .unwrap_or_else(|| panic!("output pin {from:?} drawn"));
    let target = harness
        .state()
        .pin_screen_pos(to.0, to.1, false)
        .unwrap_or_else(|| panic!("input pin {to:?} drawn"));
    harness.hover_at(start);
    harness.run_steps(1);
    harness.drag_at(start);
    harness.run_steps(1);
    for i in 1..=5 {
        harness.hover_at(start + (target - start) * (i as f32 / 5.0));
        harness.run_steps(1);
    }
    harness.drop_at(target);
    harness.run_steps(2);
}

#[test]
fn a_wire_dragged_between_pins_connects_them_and_a_wrong_typed_drop_is_refused() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    assert!(harness.state_mut().apply(
        Edit::Disconnect {
            to: end("gamma", "color")
        },
        false
    ));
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

/// `docs/keys.md` is the editor's keys table (the F1 window's), generated.
#[test]
fn committed_keys_reference_is_current() {
    common::assert_generated_doc_current(
        "docs/keys.md",
        &inkgraph::docs::keys_markdown(),
        "run `INKGRAPH_UPDATE_DOCS=1 cargo test --test editor committed_keys_reference_is_current`",
    );
}

// The timeline: a model's clips in the editor.

/// `setup()` with the Fox (clips Survey 3.42 s, Walk 0.71 s, Run 1.16 s).
fn setup_fox() -> (tempfile::TempDir, PathBuf, EditorOptions) {
    let (dir, file, mut options) = setup();
    options.model = Some(common::root().join("assets/Fox.glb"));
    (dir, file, options)
}

/// Picks `label` ("Walk (0.71 s)") in the timeline's clip box, as a user does.
fn pick_clip(harness: &mut Harness<'static, EditorApp>, label: &str) {
    harness.get_by_role(Role::ComboBox).click();
    harness.run_steps(2);
    harness.get_by_label(label).click();
    harness.run_steps(2);
}

/// Pixels that differ by more than the 8-bit step of a display texture.
fn differing_8bit(a: &[[f32; 4]], b: &[[f32; 4]]) -> usize {
    a.iter()
        .zip(b)
        .filter(|(p, q)| {
            p.iter()
                .zip(q.iter())
                .any(|(x, y)| (x - y).abs() > 1.5 / 255.0)
        })
        .count()
}

/// What the runtime renders of sketch.ron on the Fox at `size`² with clip `clip`
/// framed at `fps` and posed at `time` seconds (the CLI's `--animation --time --fps`).
fn fox_render(clip: &str, fps: f32, time: f32, size: u32) -> inkgraph::runtime::Image {
    let graph = common::graph(SKETCH);
    let model =
        inkgraph::scene::load_model(&common::root().join("assets/Fox.glb")).expect("the Fox loads");
    let index = model.motion.as_ref().and_then(|m| m.clip_named(clip));
    let mut renderer = common::renderer(model);
    renderer.set_clip(index, fps).expect("the Fox has the clip");
    renderer.set_time(time);
    renderer.render(&graph, size, size).expect("render").image
}

#[test]
fn the_timeline_shows_for_a_model_with_clips_and_not_for_the_default_scene() {
    let (_dir, _file, options) = setup();
    let plain = harness(options);
    assert_eq!(plain.state().timeline(), None);
    assert!(plain.query_by_role(Role::ComboBox).is_none());
    assert!(plain.query_by_role(Role::Slider).is_none());
    drop(plain);

    let (_dir, _file, options) = setup_fox();
    let mut harness = harness(options);
    let timeline = harness.state().timeline().expect("a timeline for the Fox");
    assert_eq!(
        (timeline.clip, timeline.frame),
        (None, 1),
        "the rest pose first"
    );
    harness.get_by_value("rest pose");
    harness.get_by_label("rest pose: choose a clip to play it");
    harness.get_by_role(Role::ComboBox).click();
    harness.run_steps(2);
    for clip in ["Survey (3.42 s)", "Walk (0.71 s)", "Run (1.16 s)"] {
        harness.get_by_label(clip);
    }
}

#[test]
fn scrubbing_walk_shows_the_pose_of_the_frame_under_the_cursor() {
    let (_dir, _file, options) = setup_fox();
    let mut harness = harness(options);
    pick_clip(&mut harness, "Walk (0.71 s)");
    let timeline = harness.state().timeline().unwrap();
    assert_eq!(
        (timeline.clip.as_deref(), timeline.frame, timeline.frames),
        (Some("Walk"), 1, 18)
    );
    harness.get_by_label("frame 1 / 18 · 0.000 s");
    settle(&mut harness);
    let first = preview(&harness);

    // Drag the slider's handle from the left end to 60 % of its length.
    let rect = harness.get_by_role(Role::Slider).rect();
    let at = |t: f32| egui::pos2(rect.left() + t * rect.width(), rect.center().y);
    harness.hover_at(at(0.0));
    harness.run_steps(1);
    harness.drag_at(at(0.0));
    harness.run_steps(1);
    for t in [0.2, 0.4, 0.6] {
        harness.hover_at(at(t));
        harness.run_steps(1);
    }
    harness.drop_at(at(0.6));
    harness.run_steps(2);
    let timeline = harness.state().timeline().unwrap();
    let k = timeline.frame;
    assert!((10..=12).contains(&k), "60 % of 18 frames: frame {k}");
    assert_eq!(timeline.time, (k - 1) as f32 / 24.0);
    harness.get_by_label(&format!("frame {k} / 18 · {:.3} s", timeline.time));
    settle(&mut harness);
    let scrubbed = preview(&harness);
    let moved = differing(&first, &scrubbed);
    assert!(moved > 20, "frame {k} shows another pose ({moved} pixels)");
    let cmd = harness.state().command_line();
    let tail = format!("--animation Walk --time {}", timeline.time);
    assert!(cmd.ends_with(&tail), "{cmd}");
    // The pose of frame k is the runtime's at (k − 1) / fps.
    let reference = fox_render("Walk", 24.0, (k - 1) as f32 / 24.0, 128);
    assert_eq!(differing_8bit(&scrubbed, &reference.pixels), 0);
}

#[test]
fn play_advances_the_time_and_stops_at_the_end_without_loop() {
    let (_dir, _file, options) = setup_fox();
    let mut harness = harness(options);
    pick_clip(&mut harness, "Walk (0.71 s)");
    harness.get_by_label("loop").click();
    harness.run_steps(1);
    settle(&mut harness);
    assert!(!harness.state().timeline().unwrap().looping);
    harness.get_by_label("▶").click();
    let started = std::time::Instant::now();
    let mut seen = vec![];
    loop {
        harness.run_steps(1);
        let timeline = harness.state().timeline().unwrap();
        if seen.last() != Some(&timeline.frame) {
            seen.push(timeline.frame);
        }
        if !timeline.playing {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "still playing after 30 s: {seen:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // Walk at 24 fps plays for 0.75 s: frames forward only (some dropped on a slow
    // machine), ending on the last.
    assert!(started.elapsed() >= Duration::from_millis(700), "{seen:?}");
    assert_eq!(seen.last(), Some(&18), "{seen:?}");
    assert!(seen.windows(2).all(|w| w[0] < w[1]), "{seen:?}");
    assert!(seen.len() >= 3, "{seen:?}");
    assert_eq!(
        harness.state().queued_while_playing(),
        0,
        "a frame is asked only once the last one came back"
    );
    // The achieved rate, measured from the previews that came back.
    let rate = harness.state().timeline().unwrap().achieved_fps;
    assert!(rate.is_some_and(|r| r > 0.0 && r < 1000.0), "{rate:?}");
    settle(&mut harness);
    harness.get_by_label("▶");
    let reference = fox_render("Walk", 24.0, 17.0 / 24.0, 128);
    assert_eq!(differing_8bit(&preview(&harness), &reference.pixels), 0);
}

#[test]
fn the_timeline_keys_act_off_the_graph_and_space_on_the_graph_still_searches() {
    let (_dir, _file, options) = setup_fox();
    let mut harness = harness(options);
    assert!(harness.state_mut().choose_clip(Some("Walk")));
    harness.run_steps(1);
    let frame = |harness: &Harness<'static, EditorApp>| harness.state().timeline().unwrap();
    harness.hover_at(harness.state().preview_rect().center());
    harness.run_steps(1);
    for _ in 0..3 {
        harness.key_press(Key::ArrowRight);
        harness.run_steps(1);
    }
    assert_eq!(frame(&harness).frame, 4);
    harness.key_press(Key::ArrowLeft);
    harness.run_steps(1);
    assert_eq!(frame(&harness).frame, 3);
    harness.key_press_modifiers(Modifiers::SHIFT, Key::ArrowRight);
    harness.run_steps(1);
    assert_eq!(frame(&harness).frame, 18);
    harness.key_press_modifiers(Modifiers::SHIFT, Key::ArrowLeft);
    harness.run_steps(1);
    assert_eq!(frame(&harness).frame, 1);
    harness.key_press(Key::Space);
    harness.run_steps(1);
    assert!(frame(&harness).playing, "Space off the graph plays");
    harness.key_press(Key::Space);
    harness.run_steps(1);
    assert!(!frame(&harness).playing, "and pauses");
    // On the graph, Space opens the node search and leaves the clip alone.
    harness.hover_at(egui::pos2(300.0, 420.0));
    harness.run_steps(1);
    harness.key_press(Key::Space);
    harness.run_steps(2);
    assert!(!frame(&harness).playing);
    harness.get_by_role(Role::TextInput);
}

#[test]
fn the_clip_and_time_are_saved_beside_the_look_not_in_it() {
    let (dir, file, options) = setup_fox();
    let (shown, posed) = {
        let mut harness = harness(options.clone());
        pick_clip(&mut harness, "Walk (0.71 s)");
        harness.get_by_label("loop").click();
        harness.state_mut().set_fps(30.0);
        harness.state_mut().seek(7);
        harness.run_steps(1);
        assert!(
            !harness.state_mut().title().contains('*'),
            "the timeline is not the look"
        );
        let shown = harness.state().timeline().unwrap();
        assert_eq!(
            (shown.clip.as_deref(), shown.frame, shown.fps, shown.looping),
            (Some("Walk"), 7, 30.0, false)
        );
        settle(&mut harness);
        let posed = preview(&harness);
        harness.key_press_modifiers(Modifiers::COMMAND, Key::S);
        harness.run_steps(2);
        (shown, posed)
    };

    let look = std::fs::read_to_string(&file).unwrap();
    assert_eq!(look, SKETCH.replace("version: 1,", "version: 2,"));
    assert!(!look.contains("Walk"));
    let state = std::fs::read_to_string(dir.path().join(".sketch.ron.editor"))
        .expect("the editor's state beside the look");
    assert!(state.contains("\"Walk\""), "{state}");

    let harness = harness(options);
    assert_eq!(harness.state().timeline(), Some(shown));
    assert_eq!(preview(&harness), posed, "the same pose comes back");
    harness.get_by_label("frame 7 / 22 · 0.200 s");
}

#[test]
fn export_writes_the_clips_frames_numbered_and_can_be_cancelled() {
    let (dir, _file, options) = setup_fox();
    let mut harness = harness(options);
    pick_clip(&mut harness, "Walk (0.71 s)");
    // The export dialog offers the clip's frames and says which files it writes.
    harness.state_mut().open_export_dialog();
    harness.run_steps(2);
    harness
        .get_by_label("every frame of Walk: 1–18 at 24 fps")
        .click();
    harness.run_steps(2);
    harness.get_by_label("writes render_0001.png … render_0018.png");
    harness.get_by_label("Cancel").click();
    harness.run_steps(2);

    let out = dir.path().join("fox_##.png");
    harness.state_mut().export_frames(out.clone(), (32, 32), 1);
    harness.state_mut().wait_export();
    let (message, error) = harness.state().message().unwrap();
    assert!(!error && message.ends_with("(18 frames)"), "{message}");
    let names = common::names_in(dir.path());
    let frames: Vec<&String> = names.iter().filter(|n| n.starts_with("fox_")).collect();
    let expected: Vec<String> = (1..=18).map(|f| format!("fox_{f:02}.png")).collect();
    assert_eq!(frames, expected.iter().collect::<Vec<_>>());
    let png = |f: u32| image::open(dir.path().join(format!("fox_{f:02}.png"))).unwrap();
    assert_eq!((png(1).width(), png(1).height()), (32, 32));
    assert_ne!(png(1).to_rgb8(), png(9).to_rgb8(), "the fox walks");
    // Frame F is the clip at (F − 1) / fps, as `render --frames` renders it.
    let reference = fox_render("Walk", 24.0, 8.0 / 24.0, 32);
    assert_eq!(png(9).to_rgb8(), reference.to_rgb8());

    let cancelled = dir.path().join("cancelled");
    std::fs::create_dir(&cancelled).unwrap();
    harness
        .state_mut()
        .export_frames(cancelled.join("f.png"), (32, 32), 1);
    harness.state_mut().cancel_export();
    harness.state_mut().wait_export();
    let (message, _) = harness.state().message().unwrap();
    assert!(message.starts_with("export cancelled: wrote "), "{message}");
    assert!(common::names_in(&cancelled).len() < 18);
}

#[test]
fn snapshot_of_the_timeline_under_the_preview() {
    let (_dir, _file, mut options) = setup_fox();
    options.preview_size = 256;
    let mut harness = harness(options);
    pick_clip(&mut harness, "Walk (0.71 s)");
    harness.state_mut().seek(12);
    // The pointer away from the panel: no hover highlight.
    harness.hover_at(egui::pos2(4.0, 630.0));
    settle(&mut harness);
    let image = harness.render().expect("the window renders");
    if let Some(path) = std::env::var_os("INKGRAPH_SCREENSHOT") {
        image.save(&path).expect("write the screenshot");
    }
    // The side panel from the preview's header to under the timeline, away from the
    // graph (whose snapshots move with egui-snarl's layout).
    let rect = harness.state().preview_rect();
    let (x, y) = ((rect.left() - 8.0) as u32, (rect.top() - 28.0) as u32);
    let (w, h) = ((rect.width() + 16.0) as u32, (rect.height() + 92.0) as u32);
    let panel = image::imageops::crop_imm(&image, x, y, w, h).to_image();
    egui_kittest::image_snapshot_options(
        &panel,
        "editor_timeline",
        &SnapshotOptions::new().threshold(2.0).max_failed_pixels(200),
    );
}

#[test]
fn a_file_of_a_newer_format_version_is_never_saved_over() {
    // Saving a version-3 file as version 2 would drop whatever version 3 holds: the
    // title says it is read-only, Ctrl+S writes nothing and asks for another file, and
    // Save As writes a version-2 copy elsewhere, which is then saved as usual.
    let (dir, file, options) = setup();
    let newer = SKETCH.replace("version: 1,", "version: 3,");
    std::fs::write(&file, &newer).expect("write");
    let mut harness = harness(options);
    assert!(
        harness
            .state_mut()
            .title()
            .contains("(read-only: format version 3)"),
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
        .contains("version: 2,"));
    assert!(!harness.state_mut().title().contains("read-only"));
    assert!(harness.state_mut().save(), "the copy saves as usual");
}

// The one selection (#32): visible, owned by the editor, never stale.

/// Fits every node into the view (Home), as a user does before working on the graph.
fn fit_view(harness: &mut Harness<'static, EditorApp>) {
    harness.hover_at(egui::pos2(300.0, 300.0));
    harness.run_steps(1);
    harness.key_press(Key::Home);
    harness.run_steps(3);
}

/// A point of the graph canvas on no node, left of the side panel.
fn empty_canvas(harness: &Harness<'static, EditorApp>) -> egui::Pos2 {
    let app = harness.state();
    let rects: Vec<egui::Rect> = app
        .document()
        .nodes
        .keys()
        .filter_map(|id| app.node_screen_rect(id))
        .map(|r| r.expand(12.0))
        .collect();
    (0..40)
        .flat_map(|y| {
            (0..30).map(move |x| egui::pos2(30.0 + x as f32 * 20.0, 60.0 + y as f32 * 12.0))
        })
        .find(|p| rects.iter().all(|r| !r.contains(*p)))
        .expect("some empty canvas")
}

/// Presses and releases the primary button at `at` holding `modifiers`.
fn click_at(harness: &mut Harness<'static, EditorApp>, at: egui::Pos2, modifiers: Modifiers) {
    harness.hover_at(at);
    harness.run_steps(1);
    for pressed in [true, false] {
        harness.event_modifiers(
            egui::Event::PointerButton {
                pos: at,
                button: egui::PointerButton::Primary,
                pressed,
                modifiers,
            },
            modifiers,
        );
        harness.run_steps(1);
    }
    harness.run_steps(1);
}

fn selection_of(harness: &Harness<'static, EditorApp>) -> Vec<String> {
    harness.state().selection().iter().cloned().collect()
}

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

/// The value the gamma node's `gamma` slider shows (the default where unset).
fn gamma_of(harness: &Harness<'static, EditorApp>) -> f32 {
    match harness.state().document().nodes["gamma"]
        .params
        .get("gamma")
    {
        Some(inkgraph::graph::ParamValue::Float(x)) => *x as f32,
        Some(other) => panic!("gamma.gamma is {other:?}"),
        None => 2.2,
    }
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
    harness.hover_at(at);
    harness.run_steps(1);
    for pressed in [true, false] {
        harness.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Secondary,
            pressed,
            modifiers: Modifiers::NONE,
        });
        harness.run_steps(1);
    }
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

// Titles and Blender's gestures (#32).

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
    harness.hover_at(title);
    harness.run_steps(1);
    harness.drag_at(title);
    harness.run_steps(1);
    for i in 1..=4 {
        harness.hover_at(title + egui::vec2(15.0, 10.0) * i as f32);
        harness.run_steps(1);
    }
    harness.drop_at(title + egui::vec2(60.0, 40.0));
    harness.run_steps(2);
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

#[test]
fn thumbnails_can_be_turned_off_and_on_again() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let height =
        |h: &Harness<'static, EditorApp>| h.state().node_screen_rect("lighting").unwrap().height();
    let with = height(&harness);
    harness.state_mut().set_thumbnails(false);
    settle(&mut harness);
    harness.run_steps(4);
    let without = height(&harness);
    let zoom = harness.state().graph_zoom();
    assert!(
        with - without >= 60.0 * zoom,
        "{with} → {without}: the 64-point thumbnail went"
    );
    harness.state_mut().set_thumbnails(true);
    settle(&mut harness);
    harness.run_steps(4);
    assert!((height(&harness) - with).abs() < 1.0);
    assert_eq!(harness.state().thumbnail_ids().len(), 13);
}
