//! The previews: a broken node does not blank them, thumbnails (and turning them off),
//! orbiting the camera on the preview, shader hot reload, a preview error that clears,
//! a `tam` node's thumbnail and preview (its map's layers).

use crate::support::*;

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

#[test]
fn a_preview_error_shows_in_the_status_bar_and_clears_when_a_preview_renders_again() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let texture = |path: &str| Edit::SetParam {
        node: "paper".into(),
        param: "texture".into(),
        value: Value::Path(path.into()),
    };
    // The graph checks, but its render fails: the paper's image is not there.
    let break_it = |harness: &mut Harness<'static, EditorApp>| {
        assert!(harness.state_mut().apply(texture("missing.png"), false));
        settle(harness);
        harness.run_steps(2);
        let (shown, error) = harness.state().message().expect("the preview error");
        assert!(
            error && shown.contains("paper") && shown.contains("missing.png"),
            "{shown}"
        );
        let shown = shown.to_string();
        harness.get_by_label(&shown);
        assert!(
            harness.state().preview_image().is_some(),
            "the last good frame stays"
        );
    };
    break_it(&mut harness);
    // Fixed by undo: the next preview renders and the error goes.
    harness.state_mut().undo();
    settle(&mut harness);
    harness.run_steps(2);
    assert_eq!(harness.state().message(), None);
    // Fixed by another edit (the built-in grain): likewise.
    break_it(&mut harness);
    assert!(harness.state_mut().apply(texture(""), false));
    settle(&mut harness);
    harness.run_steps(2);
    assert_eq!(harness.state().message(), None);
}

#[test]
fn a_tam_nodes_thumbnail_and_preview_are_its_layers_and_follow_its_parameters() {
    let (_dir, _file, options) = setup();
    let mut harness = harness(options);
    let node = inkgraph::graph::NodeDocument {
        kind: "tam".into(),
        pos: (0.0, 900.0),
        params: Default::default(),
        muted: false,
        collapsed: false,
        thumbnail_hidden: false,
    };
    let add = Edit::AddNode {
        id: "map".into(),
        node,
    };
    assert!(harness.state_mut().apply(add, false));
    settle(&mut harness);
    let layers = |tones: u32| {
        let params = inkgraph::nodes::tonal_art_map::TamParams {
            tones,
            ..Default::default()
        };
        let map = inkgraph::nodes::tonal_art_map::generate(&params).expect("map");
        map.layers_image()
    };
    let shown = |image: &inkgraph::runtime::Image| -> Vec<u8> {
        image.to_rgb8().pixels().map(|p| p[0]).collect()
    };
    // Its thumbnail is the map's layers (tones left to right, the finest level on top).
    let six = harness
        .state()
        .thumbnail("map")
        .expect("the map's thumbnail");
    let expected = layers(6);
    assert_eq!((six.width, six.height), expected.dimensions());
    assert!(
        shown(&six) == expected.into_raw(),
        "the default map's layers"
    );
    // Fewer tones: fewer layers, drawn anew.
    let tones = Edit::SetParam {
        node: "map".into(),
        param: "tones".into(),
        value: Value::Int(3),
    };
    assert!(harness.state_mut().apply(tones, false));
    settle(&mut harness);
    let three = harness
        .state()
        .thumbnail("map")
        .expect("the map's thumbnail");
    let expected = layers(3);
    assert_eq!((three.width, three.height), expected.dimensions());
    assert!(
        shown(&three) == expected.into_raw(),
        "the 3-tone map's layers"
    );
    // Previewed, its output shows the layers too.
    harness.state_mut().set_previewed(end("map", "map"));
    settle(&mut harness);
    harness.run_steps(2);
    let preview = harness.state().preview_image().expect("the map's preview");
    assert_eq!((preview.width, preview.height), (three.width, three.height));
    assert_eq!(harness.state().message(), None);
    // A stroke file that is not there: the preview says so, naming the node and file.
    let stroke = Edit::SetParam {
        node: "map".into(),
        param: "stroke".into(),
        value: Value::Path("missing.png".into()),
    };
    assert!(harness.state_mut().apply(stroke, false));
    settle(&mut harness);
    harness.run_steps(2);
    let (message, error) = harness.state().message().expect("the preview error");
    assert!(
        error && message.contains("map") && message.contains("missing.png"),
        "{message}"
    );
}
