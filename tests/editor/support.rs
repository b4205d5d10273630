//! What the editor tests share: a copy of sketch.ron with the editor's user directories
//! beside it, the harness on one device with the editor, and the user's gestures (clicks,
//! wire drags, fitting the view) as helpers; also the test prelude the modules import.

#![allow(unused_imports)] // the prelude: each module uses some of it

pub(crate) use std::path::PathBuf;
pub(crate) use std::time::Duration;

pub(crate) use egui::accesskit::Role;
pub(crate) use egui::{Key, Modifiers};
pub(crate) use egui_kittest::kittest::Queryable;
pub(crate) use egui_kittest::wgpu::WgpuTestRenderer;
pub(crate) use egui_kittest::{Harness, SnapshotOptions};
pub(crate) use inkgraph::editor::app::{headless_render_state, Browse, EditorApp, EditorOptions};
pub(crate) use inkgraph::graph::edit::Edit;
pub(crate) use inkgraph::graph::{Endpoint, Value};

pub(crate) use crate::common;

pub(crate) const SKETCH: &str = include_str!("../../graphs/sketch.ron");

pub(crate) fn end(node: &str, socket: &str) -> Endpoint {
    Endpoint {
        node: node.to_string(),
        socket: socket.to_string(),
    }
}

/// Removes the wire into `node.socket` through the edit the view emits.
pub(crate) fn unwire(harness: &mut Harness<'static, EditorApp>, node: &str, socket: &str) {
    let to = end(node, socket);
    assert!(harness.state_mut().apply(Edit::Disconnect { to }, false));
}

/// A copy of sketch.ron in a fresh directory, with the editor's user directories there
/// too (tests never touch the real home).
pub(crate) fn setup() -> (tempfile::TempDir, PathBuf, EditorOptions) {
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
pub(crate) fn harness(options: EditorOptions) -> Harness<'static, EditorApp> {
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
pub(crate) fn settle(harness: &mut Harness<'static, EditorApp>) {
    harness.run_steps(2);
    harness.state_mut().settle();
    harness.run_steps(2);
}

pub(crate) fn preview(harness: &Harness<'static, EditorApp>) -> Vec<[f32; 4]> {
    harness
        .state()
        .preview_image()
        .expect("a preview was rendered")
        .pixels
        .clone()
}

pub(crate) fn differing(a: &[[f32; 4]], b: &[[f32; 4]]) -> usize {
    a.iter()
        .zip(b)
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| (x - y).abs() > 1e-3))
        .count()
}

/// Clicks the middle of node `id` holding `modifiers` (shift adds it to egui-snarl's
/// selection, a plain click makes it the editor's).
pub(crate) fn click_node(
    harness: &mut Harness<'static, EditorApp>,
    id: &str,
    modifiers: Modifiers,
) {
    let rect = harness
        .state()
        .node_screen_rect(id)
        .unwrap_or_else(|| panic!("the {id} node was drawn"));
    click_at(harness, rect.center(), modifiers);
}

/// Drags with the mouse from one pin to another, as a user wires nodes.
pub(crate) fn drag_wire(
    harness: &mut Harness<'static, EditorApp>,
    from: (&str, &str),
    to: (&str, &str),
) {
    let start = harness
        .state()
        .pin_screen_pos(from.0, from.1, true)
        .unwrap_or_else(|| panic!("output pin {from:?} drawn"));
    let target = harness
        .state()
        .pin_screen_pos(to.0, to.1, false)
        .unwrap_or_else(|| panic!("input pin {to:?} drawn"));
    drag_along(harness, start, target, 5);
}

/// `setup()` with the Fox (clips Survey 3.42 s, Walk 0.71 s, Run 1.16 s).
pub(crate) fn setup_fox() -> (tempfile::TempDir, PathBuf, EditorOptions) {
    let (dir, file, mut options) = setup();
    options.model = Some(common::root().join("assets/Fox.glb"));
    (dir, file, options)
}

/// Picks `label` ("Walk (0.71 s)") in the timeline's clip box, as a user does.
pub(crate) fn pick_clip(harness: &mut Harness<'static, EditorApp>, label: &str) {
    harness.get_by_role(Role::ComboBox).click();
    harness.run_steps(2);
    harness.get_by_label(label).click();
    harness.run_steps(2);
}

/// Pixels that differ by more than the 8-bit step of a display texture.
pub(crate) fn differing_8bit(a: &[[f32; 4]], b: &[[f32; 4]]) -> usize {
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
pub(crate) fn fox_render(clip: &str, fps: f32, time: f32, size: u32) -> inkgraph::runtime::Image {
    let graph = common::graph(SKETCH);
    let model =
        inkgraph::scene::load_model(&common::root().join("assets/Fox.glb")).expect("the Fox loads");
    let index = model.motion.as_ref().and_then(|m| m.clip_named(clip));
    let mut renderer = common::renderer(model);
    renderer.set_clip(index, fps).expect("the Fox has the clip");
    renderer.set_time(time);
    renderer.render(&graph, size, size).expect("render").image
}

/// Fits every node into the view (Home), as a user does before working on the graph.
pub(crate) fn fit_view(harness: &mut Harness<'static, EditorApp>) {
    harness.hover_at(egui::pos2(300.0, 300.0));
    harness.run_steps(1);
    harness.key_press(Key::Home);
    harness.run_steps(3);
}

/// A point of the graph canvas on no node, left of the side panel.
pub(crate) fn empty_canvas(harness: &Harness<'static, EditorApp>) -> egui::Pos2 {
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
pub(crate) fn click_at(
    harness: &mut Harness<'static, EditorApp>,
    at: egui::Pos2,
    modifiers: Modifiers,
) {
    click_button_at(harness, at, egui::PointerButton::Primary, modifiers);
}

/// Presses and releases `button` at `at` holding `modifiers`.
pub(crate) fn click_button_at(
    harness: &mut Harness<'static, EditorApp>,
    at: egui::Pos2,
    button: egui::PointerButton,
    modifiers: Modifiers,
) {
    harness.hover_at(at);
    harness.run_steps(1);
    for pressed in [true, false] {
        harness.event_modifiers(
            egui::Event::PointerButton {
                pos: at,
                button,
                pressed,
                modifiers,
            },
            modifiers,
        );
        harness.run_steps(1);
    }
    harness.run_steps(1);
}

/// Drags with the primary button from `from` to `to` in `steps` moves, as a hand does.
pub(crate) fn drag_along(
    harness: &mut Harness<'static, EditorApp>,
    from: egui::Pos2,
    to: egui::Pos2,
    steps: usize,
) {
    harness.hover_at(from);
    harness.run_steps(1);
    harness.drag_at(from);
    harness.run_steps(1);
    for i in 1..=steps {
        harness.hover_at(from + (to - from) * (i as f32 / steps as f32));
        harness.run_steps(1);
    }
    harness.drop_at(to);
    harness.run_steps(2);
}

pub(crate) fn selection_of(harness: &Harness<'static, EditorApp>) -> Vec<String> {
    harness.state().selection().iter().cloned().collect()
}

/// The value the gamma node's `gamma` slider shows (the default where unset).
pub(crate) fn gamma_of(harness: &Harness<'static, EditorApp>) -> f32 {
    match harness.state().document().nodes["gamma"]
        .params
        .get("gamma")
    {
        Some(inkgraph::graph::ParamValue::Float(x)) => *x as f32,
        Some(other) => panic!("gamma.gamma is {other:?}"),
        None => 2.2,
    }
}
