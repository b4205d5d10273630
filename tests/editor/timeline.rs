//! The timeline: a model's clips in the editor (scrub, play, keys, save, export).

use crate::support::*;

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
    assert_eq!(look, SKETCH.replace("version: 1,", "version: 4,"));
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
