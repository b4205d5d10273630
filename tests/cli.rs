//! The command line as a user runs it: default render, atomic output, stats, validate,
//! bad sizes. Each test runs the real binary in its own temporary directory.

mod common;

use common::{inkgraph, names_in};

use std::path::Path;
use std::process::{Command, Output};

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

fn assert_no_panic(out: &Output) {
    let err = stderr(out);
    assert!(!err.contains("panicked"), "the binary panicked:\n{err}");
}

#[test]
fn render_with_no_arguments_writes_a_shaded_512_png() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = inkgraph(dir.path(), &["render"]);
    assert!(out.status.success(), "render failed:\n{}", stderr(&out));
    let image = image::open(dir.path().join("render.png"))
        .expect("render.png is an image")
        .to_rgb8();
    assert_eq!(image.dimensions(), (512, 512));
    let mut levels = std::collections::BTreeSet::new();
    for p in image.pixels() {
        levels.insert(u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]));
    }
    assert!(
        levels.len() > 100,
        "a shaded model has many intensities, found {}",
        levels.len()
    );
    assert_eq!(
        names_in(dir.path()),
        vec!["render.png"],
        "no temporary files left behind"
    );
}

#[test]
fn a_failed_render_leaves_no_file_and_keeps_the_old_one() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("keep.png"), b"previous good file").expect("write");
    let out = inkgraph(
        dir.path(),
        &[
            "render",
            "-o",
            "keep.png",
            "--size",
            "64x64",
            "--set",
            "gamma.gamma=9",
        ],
    );
    assert!(!out.status.success());
    assert_no_panic(&out);
    assert!(
        stderr(&out).contains("gamma.gamma") && stderr(&out).contains("out of range"),
        "{}",
        stderr(&out)
    );
    assert_eq!(
        std::fs::read(dir.path().join("keep.png")).expect("read"),
        b"previous good file"
    );

    let out = inkgraph(dir.path(), &["render", "missing.ron", "-o", "new.png"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("missing.ron"), "{}", stderr(&out));
    assert_eq!(
        names_in(dir.path()),
        vec!["keep.png"],
        "no new or temporary file"
    );
}

#[test]
fn impossible_sizes_are_rejected_with_a_clear_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    for size in ["0x64", "64x", "axb", "100000x100000"] {
        let out = inkgraph(dir.path(), &["render", "--size", size]);
        assert!(!out.status.success(), "--size {size} accepted");
        assert_no_panic(&out);
        let err = stderr(&out);
        assert!(
            err.contains(size) || err.contains("impossible image size"),
            "--size {size}: {err}"
        );
    }
    assert!(names_in(dir.path()).is_empty());
}

#[test]
fn stats_json_lists_every_node_with_state_and_timing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = inkgraph(
        dir.path(),
        &["render", "--size", "64x48", "--stats-json", "stats.json"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let stats: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("stats.json")).expect("stats"))
            .expect("json");
    assert!(stats["adapter"].is_string() && stats["backend"].is_string());
    assert_eq!(stats["size"], serde_json::json!([64, 48]));
    assert!(stats["passes"].as_u64().expect("passes") >= 3);
    let peak = stats["peak_texture_bytes"].as_u64().expect("peak");
    assert!(peak > 0 && peak <= stats["naive_texture_bytes"].as_u64().expect("naive"));
    assert!(stats["frame_ms"].as_f64().expect("frame_ms") > 0.0);
    let nodes = stats["nodes"].as_array().expect("nodes");
    let default_nodes = inkgraph::defaults::graph()
        .expect("default graph")
        .nodes
        .len();
    assert_eq!(nodes.len(), default_nodes, "every node of the default look");
    let mut roots = std::collections::BTreeSet::new();
    for node in nodes {
        assert!(node["id"].is_string() && node["kind"].is_string());
        assert!(node["cpu_ms"].is_number());
        assert!(node["gpu_ms"].is_number() || node["gpu_ms"].is_null());
        let writes = !node["outputs"].as_array().expect("outputs").is_empty();
        match node["state"].as_str().expect("state") {
            "ran" => assert!(writes && node["group"].is_null(), "{node}"),
            // A fused group's pass writes only its last member's outputs.
            "fused" => {
                let group = node["group"]
                    .as_u64()
                    .expect("a fused node names its group");
                if writes {
                    assert!(roots.insert(group), "two writers in group {group}");
                }
            }
            other => panic!("{other}: {node}"),
        }
    }
    assert!(!roots.is_empty(), "the default look fuses nothing");
}

#[test]
fn validate_rejects_truncated_empty_and_binary_files_without_panicking() {
    let dir = common::root().join("tests/bad_graphs");
    for (file, position) in [
        ("truncated.ron", "truncated.ron:16:"),
        ("empty.ron", "empty.ron:1:1"),
        ("garbage.ron", "garbage.ron:1:1"),
    ] {
        let out = inkgraph(&dir, &["validate", file]);
        assert!(!out.status.success(), "{file} validated");
        assert_no_panic(&out);
        assert!(stderr(&out).contains(position), "{file}: {}", stderr(&out));
    }
}

#[test]
fn validate_accepts_every_preset_and_fails_when_any_file_fails() {
    let root = common::root();
    let mut args = vec!["validate".to_string()];
    for entry in std::fs::read_dir(root.join("graphs")).expect("graphs") {
        args.push(entry.expect("entry").path().display().to_string());
    }
    let arg_refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = inkgraph(&root, &arg_refs);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains(": ok"));

    let out = inkgraph(
        &root,
        &["validate", "graphs/basic.ron", "tests/bad_graphs/cycle.ron"],
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("basic.ron: ok"));
    assert!(stderr(&out).contains("cycle"));
}

#[test]
fn camera_and_rotate_flags_set_the_scene_node() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = inkgraph(
        dir.path(),
        &[
            "render",
            "--size",
            "32x32",
            "--camera",
            "perspective",
            "--rotate",
            "-10,20,5",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let out = inkgraph(
        dir.path(),
        &[
            "render", "--size", "32x32", "--camera", "fisheye", "-o", "x.png",
        ],
    );
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("fisheye") && stderr(&out).contains("perspective"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn without_any_adapter_the_error_names_the_package_to_install() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A backend this platform lacks stands in for a machine with no driver at all.
    let backend = if cfg!(target_os = "macos") {
        "dx12"
    } else {
        "metal"
    };
    let out = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(["render", "--size", "16x16"])
        .env("WGPU_BACKEND", backend)
        .current_dir(dir.path())
        .output()
        .expect("run inkgraph");
    assert!(!out.status.success());
    assert_no_panic(&out);
    let err = stderr(&out);
    assert!(
        err.contains("no GPU adapter found") && err.contains("mesa-vulkan-drivers"),
        "{err}"
    );
    assert!(names_in(dir.path()).is_empty());
}

#[test]
fn an_adapter_name_that_matches_nothing_is_an_error_listing_the_adapters() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(["render", "--size", "16x16"])
        .env("WGPU_ADAPTER_NAME", "no-such-adapter-xyz")
        .current_dir(dir.path())
        .output()
        .expect("run inkgraph");
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("WGPU_ADAPTER_NAME=no-such-adapter-xyz matches no adapter")
            && err.contains("adapters found"),
        "{err}"
    );
}

#[test]
fn messages_speak_of_graphs_folders_and_files_not_of_internals() {
    let dir = tempfile::tempdir().expect("tempdir");
    let write =
        |name: &str, text: &str| std::fs::write(dir.path().join(name), text).expect("write");
    // A RON value that is not a graph: "a graph", not the Rust type's name.
    write("number.ron", "42\n");
    write("named.ron", "Foo(version: 1)\n");
    for file in ["number.ron", "named.ron"] {
        let out = inkgraph(dir.path(), &["validate", file]);
        let err = stderr(&out);
        assert!(!out.status.success(), "{file} validated");
        assert!(
            err.contains("a graph") && !err.contains("GraphDocument"),
            "{file}: {err}"
        );
    }
    // A missing graph: the OS reason once, without its code.
    let out = inkgraph(dir.path(), &["render", "missing.ron", "-o", "x.png"]);
    let err = stderr(&out);
    assert!(!out.status.success());
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    assert!(!err.contains("os error"), "{err}");
    // A folder given as the model says it is a folder.
    let out = inkgraph(
        &common::root(),
        &[
            "render",
            "--model",
            "assets/spot",
            "-o",
            dir.path().join("x.png").to_str().expect("utf-8"),
        ],
    );
    let err = stderr(&out);
    assert!(!out.status.success());
    assert!(
        err.contains("assets/spot: ") && err.contains("is a folder"),
        "{err}"
    );
    assert!(!err.contains("unsupported model format"), "{err}");
}

#[test]
fn an_output_folder_that_cannot_be_written_fails_before_the_render_and_hides_temp_names() {
    let dir = tempfile::tempdir().expect("tempdir");
    // The folder is checked first: even a broken graph is not read before it.
    std::fs::write(dir.path().join("broken.ron"), "(").expect("write");
    for (args, names) in [
        (
            vec!["render", "broken.ron", "-o", "no/such/folder/x.png"],
            "no/such/folder",
        ),
        (
            vec!["render", "--stats-json", "nowhere/s.json", "-o", "x.png"],
            "nowhere",
        ),
    ] {
        let out = inkgraph(dir.path(), &args);
        let err = stderr(&out);
        assert!(!out.status.success(), "{args:?}");
        assert!(
            err.contains(names) && err.contains("does not exist"),
            "{args:?}: {err}"
        );
        assert!(
            !err.contains(".tmp") && !err.contains(".inkgraph-"),
            "{err}"
        );
        assert!(
            !err.contains("syntax error"),
            "the graph was read first: {err}"
        );
    }
    assert_eq!(names_in(dir.path()), vec!["broken.ron".to_string()]);
}

#[test]
fn model_warnings_are_printed_once() {
    let dir = tempfile::tempdir().expect("tempdir");
    let spider = common::assets().join("spider/spider.obj");
    let out = inkgraph(
        dir.path(),
        &[
            "render",
            "--model",
            spider.to_str().expect("utf-8"),
            "--size",
            "32x32",
        ],
    );
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert_eq!(err.matches("degenerate triangles").count(), 1, "{err}");
}

#[test]
fn validate_lists_problems_in_file_order() {
    let dir = tempfile::tempdir().expect("tempdir");
    // The checker finds the unknown kind (line 5) before the bad value (line 4).
    let text = r#"(
    version: 1,
    nodes: {
        "b": (kind: "gamma", params: {"gamma": 99.0}),
        "a": (kind: "nosuchkind"),
        "c": (kind: "lighting", params: {"bogus": 1.0}),
    },
    links: ["b.color -> c.nothing"],
    output: "c.color",
)
"#;
    std::fs::write(dir.path().join("multi.ron"), text).expect("write");
    let out = inkgraph(dir.path(), &["validate", "multi.ron"]);
    let err = stderr(&out);
    let lines: Vec<usize> = err
        .lines()
        .filter_map(|l| l.trim().strip_prefix("multi.ron:"))
        .filter_map(|rest| rest.split(':').next()?.parse().ok())
        .collect();
    assert!(lines.len() >= 4, "{err}");
    assert!(
        lines.windows(2).all(|w| w[0] <= w[1]),
        "lines {lines:?}:\n{err}"
    );
}

#[test]
fn nodes_prints_aligned_columns() {
    let out = inkgraph(&common::root(), &["nodes"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    // Every socket and parameter line starts its name in one column, and every socket
    // line its type in one column.
    let mut name_columns = std::collections::BTreeSet::new();
    let mut type_columns = std::collections::BTreeSet::new();
    for line in text.lines() {
        let Some(role) = ["  in ", "  out ", "  param "]
            .iter()
            .find(|r| line.starts_with(**r))
        else {
            continue;
        };
        let name_at = role.len() + line[role.len()..].find(|c: char| c != ' ').expect("name");
        name_columns.insert(name_at);
        if !role.contains("param") {
            let after_name = name_at + line[name_at..].find(' ').expect("end of name");
            type_columns
                .insert(after_name + line[after_name..].find(|c: char| c != ' ').expect("type"));
        }
    }
    assert_eq!(name_columns.len(), 1, "name columns {name_columns:?}");
    assert_eq!(type_columns.len(), 1, "type columns {type_columns:?}");
}

#[test]
fn bench_with_zero_frames_is_an_error() {
    let out = inkgraph(&common::root(), &["bench", "--runtime", "--frames", "0"]);
    let err = stderr(&out);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("--frames") && err.contains("at least 1"),
        "{err}"
    );
}

#[test]
fn progress_bars_stay_off_a_pipe() {
    // Here stderr is a pipe, as in a script or a log: no bar, no terminal escapes.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = inkgraph(
        dir.path(),
        &["bench", "--runtime", "--frames", "1", "--size", "16x16"],
    );
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("ratio"));
}

#[test]
fn a_plain_render_prints_only_its_own_line_even_without_xdg_runtime_dir() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(["render", "--size", "32x32"])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("RUST_LOG")
        .current_dir(dir.path())
        .output()
        .expect("run inkgraph");
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "stderr holds more than inkgraph's line:\n{err}"
    );
    assert!(
        lines[0].starts_with("wrote render.png (32x32) on "),
        "{err}"
    );
}

#[test]
fn without_a_vulkan_driver_it_renders_on_gl() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(["render", "--size", "32x32"])
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env_remove("WGPU_BACKEND")
        .env_remove("RUST_LOG")
        .current_dir(dir.path())
        .output()
        .expect("run inkgraph");
    assert_no_panic(&out);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("(gl)"),
        "the wrote line names the GL backend: {err}"
    );
    assert_eq!(err.lines().count(), 1, "probing noise on stderr:\n{err}");
    assert!(dir.path().join("render.png").is_file());
}

#[test]
fn a_missing_graph_file_says_the_os_error_once() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = inkgraph(dir.path(), &["render", "missing.ron", "-o", "new.png"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("missing.ron"), "{err}");
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
}

#[cfg(unix)]
#[test]
fn the_image_replaces_the_old_file_by_rename() {
    use std::os::unix::fs::MetadataExt;
    let dir = tempfile::tempdir().expect("tempdir");
    let target = dir.path().join("out.png");
    std::fs::write(&target, b"previous good file").expect("write");
    // A hard link to the old file keeps its content when the new one is renamed over
    // it; writing in place would change both names.
    std::fs::hard_link(&target, dir.path().join("link.png")).expect("hard link");
    let inode_before = std::fs::metadata(&target).expect("meta").ino();
    let out = inkgraph(dir.path(), &["render", "--size", "16x16", "-o", "out.png"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_ne!(
        std::fs::metadata(&target).expect("meta").ino(),
        inode_before
    );
    assert_eq!(
        std::fs::read(dir.path().join("link.png")).expect("read"),
        b"previous good file"
    );
    assert!(image::open(&target).is_ok(), "the new file is a PNG");
}

#[test]
fn a_stats_write_failure_after_rendering_keeps_the_old_image() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("keep.png"), b"previous good file").expect("write");
    let out = inkgraph(
        dir.path(),
        &[
            "render",
            "--size",
            "16x16",
            "-o",
            "keep.png",
            "--stats-json",
            "no/such/folder/stats.json",
        ],
    );
    assert!(!out.status.success());
    assert_no_panic(&out);
    assert!(stderr(&out).contains("stats.json"), "{}", stderr(&out));
    assert_eq!(
        std::fs::read(dir.path().join("keep.png")).expect("read"),
        b"previous good file"
    );
    assert_eq!(
        names_in(dir.path()),
        vec!["keep.png"],
        "no temporary files left"
    );
}

#[test]
fn camera_and_rotate_flags_change_the_image() {
    let dir = tempfile::tempdir().expect("tempdir");
    let render = |name: &str, extra: &[&str]| {
        let mut args = vec!["render", "--size", "32x32", "-o", name];
        args.extend_from_slice(extra);
        let out = inkgraph(dir.path(), &args);
        assert!(out.status.success(), "{extra:?}: {}", stderr(&out));
        image::open(dir.path().join(name))
            .expect("png")
            .to_rgb8()
            .into_raw()
    };
    let plain = render("plain.png", &[]);
    let perspective = render("perspective.png", &["--camera", "perspective"]);
    let rotated = render("rotated.png", &["--rotate", "0,90,0"]);
    assert_ne!(plain, perspective, "--camera perspective changes the image");
    assert_ne!(plain, rotated, "--rotate changes the image");
    assert_ne!(perspective, rotated);
}

#[test]
fn frames_write_a_numbered_turntable_that_matches_single_renders_of_each_pose() {
    // sketch.ron keeps the most across frames: the paper grain, the light's depth map,
    // the cover and the backgrounds kept while their keys stay; none may go stale as
    // the model turns.
    let sketch = concat!(env!("CARGO_MANIFEST_DIR"), "/graphs/sketch.ron");
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |extra: &[&str]| {
        let mut args = vec!["render", sketch, "--size", "48x40"];
        args.extend_from_slice(extra);
        let out = inkgraph(dir.path(), &args);
        assert_no_panic(&out);
        assert!(out.status.success(), "{extra:?}: {}", stderr(&out));
        stderr(&out)
    };
    let pixels = |name: &str| {
        image::open(dir.path().join(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .to_rgb8()
            .into_raw()
    };
    let said = run(&[
        "--rotate",
        "10,30,0",
        "--frames",
        "3",
        "--turn",
        "-90",
        "-o",
        "turn_##.png",
        "--stats-json",
        "stats.json",
    ]);
    assert!(
        said.contains("turn_01.png … turn_03.png (3 frames, 48x40)"),
        "the summary names the first and last file: {said}"
    );
    assert_eq!(
        names_in(dir.path()),
        [
            "stats_0001.json",
            "stats_0002.json",
            "stats_0003.json",
            "turn_01.png",
            "turn_02.png",
            "turn_03.png",
        ],
        "one image and one stats file a frame, numbered from 1, no temporary files"
    );
    // Frame k turns -90·(k−1)/3 degrees from --rotate's Y (wrapped into [0, 360)),
    // fitted by the bounding sphere.
    for (frame, y) in [(1, "30"), (2, "0"), (3, "330")] {
        let single = format!("single_{frame}.png");
        let rotate = format!("10,{y},0");
        run(&[
            "--rotate",
            &rotate,
            "--set",
            "scene.framing=sphere",
            "-o",
            &single,
        ]);
        assert!(
            pixels(&format!("turn_0{frame}.png")) == pixels(&single),
            "frame {frame} is the still of its pose, byte for byte"
        );
    }
    assert_ne!(
        pixels("turn_01.png"),
        pixels("turn_02.png"),
        "the model turns"
    );
    let stats: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("stats_0002.json")).expect("stats"),
    )
    .expect("stats JSON");
    assert_eq!(stats["size"], serde_json::json!([48, 40]));

    // The framing named by --set stays: fit refits the box each frame, so the first
    // frame is the plain still.
    run(&[
        "--frames",
        "2",
        "--set",
        "scene.framing=fit",
        "-o",
        "fit.png",
    ]);
    run(&["-o", "still.png"]);
    assert!(pixels("fit_0001.png") == pixels("still.png"));
}

#[test]
fn a_chunk_of_a_frame_range_renders_the_same_images_as_the_whole_range() {
    // A farm splits `1-6` anywhere: frames 3-4 rendered alone, with the job's turntable
    // length, are the bytes of frames 3-4 of the whole job; a stepped range and a list
    // name frames by number too.
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |extra: &[&str]| {
        let mut args = vec!["render", "--size", "32x24", "--turn", "120"];
        args.extend_from_slice(extra);
        let out = inkgraph(dir.path(), &args);
        assert_no_panic(&out);
        assert!(out.status.success(), "{extra:?}: {}", stderr(&out));
        stderr(&out)
    };
    let bytes =
        |name: &str| std::fs::read(dir.path().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    run(&["--frames", "1-6", "-o", "whole_#.png"]);
    run(&["--frames", "3-4", "--turn-frames", "6", "-o", "chunk_#.png"]);
    let said = run(&[
        "--frames",
        "1-5x2,6",
        "--turn-frames",
        "6",
        "-o",
        "list_#.png",
    ]);
    assert!(said.contains("list_1.png … list_6.png (4 frames"), "{said}");
    for frame in [3, 4] {
        assert!(
            bytes(&format!("whole_{frame}.png")) == bytes(&format!("chunk_{frame}.png")),
            "frame {frame}: the chunk's image is the whole job's"
        );
    }
    for frame in [1, 3, 5, 6] {
        assert!(bytes(&format!("whole_{frame}.png")) == bytes(&format!("list_{frame}.png")));
    }
    assert!(
        !dir.path().join("list_2.png").exists(),
        "1-5x2 skips frame 2"
    );
    assert!(
        bytes("whole_3.png") != bytes("whole_4.png"),
        "the model turns"
    );
}

#[test]
fn a_frame_that_cannot_be_written_stops_the_turntable_and_keeps_the_frames_before_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A folder where frame 2's image goes: its rename fails after it is rendered.
    std::fs::create_dir(dir.path().join("turn_2.png")).expect("mkdir");
    let out = inkgraph(
        dir.path(),
        &[
            "render",
            "--size",
            "16x16",
            "--frames",
            "4",
            "-o",
            "turn_#.png",
        ],
    );
    assert_no_panic(&out);
    assert!(!out.status.success(), "a failed write fails the run");
    assert!(stderr(&out).contains("turn_2.png"), "{}", stderr(&out));
    assert_eq!(
        names_in(dir.path()),
        ["turn_1.png", "turn_2.png"],
        "frame 1 is whole, nothing after frame 2 is written, no temporary files"
    );
    image::open(dir.path().join("turn_1.png")).expect("frame 1 is an image");
}

#[test]
fn frames_and_turn_refuse_what_they_cannot_render() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (args, expected) in [
        (&["--frames", "0"][..], "--frames"),
        (&["--frames", "6-2"][..], "runs backwards"),
        (&["--frames", "1-3,2"][..], "named twice"),
        (&["--frames", "2", "--turn", "nan"][..], "is not an angle"),
        (&["--turn", "90"][..], "--frames"),
    ] {
        let mut argv = vec!["render", "--size", "8x8"];
        argv.extend_from_slice(args);
        let out = inkgraph(dir.path(), &argv);
        assert_no_panic(&out);
        assert!(!out.status.success(), "{args:?} is refused");
        assert!(
            stderr(&out).contains(expected),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    assert!(names_in(dir.path()).is_empty(), "nothing written");
}

#[test]
fn the_scene_crease_angle_decides_how_an_obj_without_normals_is_shaded() {
    // The cube without `vn`: at the default 30° its faces stay flat (one normal per
    // face); at 180° the normals are smoothed across its 90° edges.
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(
        dir.path().join("normals.ron"),
        r#"(version: 1, nodes: { "scene": (kind: "scene") }, links: [], output: "scene.normal")"#,
    )
    .expect("write");
    let model = common::root().join("tests/data/models/cube_no_normals.obj");
    let render = |crease: &str, out: &str| {
        let run = inkgraph(
            dir.path(),
            &[
                "render",
                "normals.ron",
                "--model",
                model.to_str().expect("utf-8"),
                "--set",
                &format!("scene.crease_angle={crease}"),
                "--size",
                "64x64",
                "-o",
                out,
            ],
        );
        assert!(run.status.success(), "{}", stderr(&run));
        image::open(dir.path().join(out)).expect("png").to_rgb8()
    };
    let flat = render("30", "flat.png");
    let smooth = render("180", "smooth.png");
    // Flat faces: few distinct normal colours (one per visible face, plus background).
    let distinct = |img: &image::RgbImage| {
        img.pixels()
            .map(|p| p.0)
            .collect::<std::collections::BTreeSet<_>>()
            .len()
    };
    assert!(distinct(&flat) <= 8, "{} colours with 30°", distinct(&flat));
    assert!(
        distinct(&smooth) > 50,
        "{} colours with 180°",
        distinct(&smooth)
    );
}

#[test]
fn bench_speed_reports_each_graph_against_a_trivial_pass() {
    let dir = tempfile::tempdir().expect("tempdir");
    let json = dir.path().join("speed.json");
    let cel = common::root().join("graphs/cel.ron");
    let out = inkgraph(
        dir.path(),
        &[
            "bench",
            "--speed",
            cel.to_str().expect("utf-8 path"),
            "--frames",
            "1",
            "--size",
            "16x16",
            "--json",
            json.to_str().expect("utf-8 path"),
        ],
    );
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json).expect("json written")).expect("json");
    assert!(
        report["trivial_pass_ms"]["wall_median"]
            .as_f64()
            .expect("trivial")
            > 0.0
    );
    let rows = report["graphs"].as_array().expect("graphs");
    let modes: Vec<&str> = rows
        .iter()
        .map(|r| r["mode"].as_str().expect("mode"))
        .collect();
    assert_eq!(modes, ["no-fuse", "fused"]);
    // cel.ron's lighting, cel, tone map and gamma fuse into one pass.
    assert!(
        rows[1]["passes"].as_u64() < rows[0]["passes"].as_u64(),
        "{rows:?}"
    );
    for row in rows {
        assert_eq!(row["graph"], "cel", "{row}");
        assert!(row["passes"].as_u64().expect("passes") >= 1, "{row}");
        // cel writes at least its RGBA8 colour per pixel.
        assert!(
            row["bytes_written_per_pixel"].as_u64().expect("bytes") >= 4,
            "{row}"
        );
        for field in ["wall_ms", "cpu_ms"] {
            let (median, p90) = (row[field]["median"].as_f64(), row[field]["p90"].as_f64());
            assert!(median.expect("median") <= p90.expect("p90"), "{row}");
        }
        assert!(row["trivial_passes"]["wall"].as_f64().expect("multiple") > 0.0);
        assert!(
            row["readback_ms"]["wall_median"]
                .as_f64()
                .expect("readback")
                > 0.0
        );
    }
    // No --model: the peer cannot load the same file and the report says so.
    assert_eq!(report["peer"]["measured"], false, "{}", report["peer"]);
    assert!(report["peer"]["reason"]
        .as_str()
        .expect("reason")
        .contains("--model"));
}

#[cfg(feature = "editor")]
#[test]
fn bench_preview_times_a_late_change_below_a_full_frame_in_the_editor() {
    let dir = tempfile::tempdir().expect("tempdir");
    let json = dir.path().join("preview.json");
    let sketch = common::root().join("graphs/sketch.ron");
    let out = inkgraph(
        dir.path(),
        &[
            "bench",
            "--preview",
            sketch.to_str().expect("utf-8 path"),
            "--frames",
            "1",
            "--size",
            "32x32",
            "--json",
            json.to_str().expect("utf-8 path"),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json).expect("json written")).expect("json");
    let changes = report["changes"].as_array().expect("changes");
    let names: Vec<&str> = changes
        .iter()
        .map(|c| c["change"].as_str().expect("name"))
        .collect();
    assert_eq!(
        names,
        [
            "camera turn (full frame)",
            "gamma.gamma",
            "shadow.bias_scale"
        ]
    );
    // Not timings (they vary), but what the editor re-ran: the late change re-runs
    // one group, one pass (the model's depth it tests is kept from the frame before),
    // and the antialias's blend (its coverage kept), the early one fewer than the full
    // frame.
    let passes: Vec<u64> = changes
        .iter()
        .map(|c| c["preview_passes"].as_u64().expect("passes"))
        .collect();
    assert_eq!(passes[1], 2, "{changes:?}");
    assert!(passes[1] < passes[2] && passes[2] < passes[0], "{passes:?}");
    for change in changes {
        assert!(
            change["to_preview_ms"].as_f64().expect("ms") > 0.0,
            "{change}"
        );
        assert!(
            change["ui_frame_max_ms"].as_f64().expect("ms") > 0.0,
            "{change}"
        );
    }
}

/// In-range values that move the model out of the frame (a translation of 10 radii, a
/// perspective camera moved 5 radii toward the viewer) render the background alone:
/// the render still succeeds, but warns, naming the parameter; a model still in view
/// (half a radius over) gets no warning. Both blank images are checked to be one colour.
#[test]
fn a_model_moved_out_of_the_frame_is_a_warning_naming_the_parameter() {
    let dir = tempfile::tempdir().expect("tempdir");
    // The albedo alone: its background is one value (the default look's paper is not).
    std::fs::write(
        dir.path().join("albedo.ron"),
        r#"(version: 1, nodes: { "scene": (kind: "scene") }, links: [], output: "scene.albedo")"#,
    )
    .expect("write");
    let render = |sets: &[&str], out: &str| {
        let mut args = vec!["render", "albedo.ron", "--size", "24x24", "-o", out];
        for set in sets {
            args.extend(["--set", set]);
        }
        let run = inkgraph(dir.path(), &args);
        assert!(run.status.success(), "{}", stderr(&run));
        let image = image::open(dir.path().join(out)).expect("png").to_rgb8();
        let colours = image
            .pixels()
            .map(|p| p.0)
            .collect::<std::collections::BTreeSet<_>>()
            .len();
        (stderr(&run), colours)
    };
    for (sets, value) in [
        (&["scene.translate=10,0,0"][..], "[10.0, 0.0, 0.0]"),
        (
            &["scene.camera=perspective", "scene.translate=0,0,5"][..],
            "[0.0, 0.0, 5.0]",
        ),
    ] {
        let (err, colours) = render(sets, "blank.png");
        assert_eq!(colours, 1, "{sets:?}: the frame is the background only");
        assert!(
            err.contains("warning: the model covers no pixel of the frame")
                && err.contains(&format!("scene.translate = {value} moves it out of view")),
            "{sets:?}: {err}"
        );
    }
    let (err, colours) = render(&["scene.translate=0.5,0,0"], "shown.png");
    assert!(colours > 1, "half a radius over, the model shows");
    assert!(!err.contains("warning"), "{err}");
}

/// The memory refusal speaks in the unit that fits (a budget of 1 byte once read
/// "0.00 GiB … budget of 0.00 GiB"), names the budget before the adapter's readback
/// limit when both are passed (it is the user's own limit), and says when the frame is
/// supersampled (a 4096² frame at 4× was reported as a 16384² image).
#[test]
fn memory_refusals_name_the_budget_in_a_fitting_unit_and_the_supersampling() {
    let dir = tempfile::tempdir().expect("tempdir");
    let refused = |args: &[&str]| {
        let mut all = vec!["render"];
        all.extend(args);
        let run = inkgraph(dir.path(), &all);
        assert!(!run.status.success(), "{args:?} rendered");
        assert_no_panic(&run);
        stderr(&run)
    };
    let err = refused(&["--size", "48x48", "--max-memory", "1"]);
    assert!(err.contains("over the memory budget of 1 byte"), "{err}");
    assert!(err.contains(" MiB") && !err.contains("0.00 GiB"), "{err}");

    let err = refused(&["--size", "16384x16384", "--max-memory", "100000000"]);
    assert!(err.contains("over the memory budget of 95.37 MiB"), "{err}");
    assert!(!err.contains("readback buffer"), "{err}");

    let err = refused(&["--size", "4096x4096", "--supersample", "4"]);
    assert!(
        err.contains("a 4096x4096 frame of this graph supersampled 4× (rendered at 16384x16384)"),
        "{err}"
    );
    assert!(err.contains("--supersample"), "{err}");
}

/// A chain of `count` dilate nodes of `passes` passes each after a depth outline.
fn dilate_chain(count: usize, passes: u32) -> String {
    let mut nodes = String::from(
        r#""scene": (kind: "scene"), "depth": (kind: "linear_depth"), "outline": (kind: "outline_depth"),"#,
    );
    let mut links = vec![
        "\"scene.zbuffer -> depth.zbuffer\"".to_string(),
        "\"depth.depth -> outline.depth\"".to_string(),
    ];
    let mut from = "outline.outline".to_string();
    for i in 0..count {
        nodes.push_str(&format!(
            "\"d{i}\": (kind: \"dilate\", params: {{\"passes\": {passes}}}),"
        ));
        links.push(format!("\"{from} -> d{i}.mask\""));
        from = format!("d{i}.mask");
    }
    format!(
        "(version: 1, nodes: {{ {nodes} }}, links: [{}], output: \"{from}\")",
        links.join(", ")
    )
}

/// A graph file is untrusted input: 2,000 dilate nodes of 16 passes (24-48 s and 600 MB
/// at 48×48) are refused with the count and the limit before anything is rendered, and
/// so are 300 such nodes, under the node limit but over the pass limit; the flags set
/// the limits, and a chain within them renders.
#[test]
fn graphs_over_the_node_or_pass_limit_are_refused_with_their_counts() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |count: usize, flags: &[&str]| {
        std::fs::write(dir.path().join("chain.ron"), dilate_chain(count, 16)).expect("write");
        let mut args = vec!["render", "chain.ron", "--size", "48x48"];
        args.extend(flags);
        let out = inkgraph(dir.path(), &args);
        assert_no_panic(&out);
        (out.status.success(), stderr(&out))
    };
    let (ok, err) = run(2000, &[]);
    assert!(!ok, "2,000 dilate nodes rendered");
    assert!(
        err.contains("the graph runs 2003 nodes, over the limit of 1000")
            && err.contains("--max-nodes"),
        "{err}"
    );
    let (ok, err) = run(300, &[]);
    assert!(!ok, "4,800 passes rendered");
    assert!(
        err.contains("runs 4803 passes in its 303 nodes, over the limit of 4000")
            && err.contains("--max-passes"),
        "{err}"
    );
    let (ok, err) = run(2, &["--max-nodes", "4"]);
    assert!(
        !ok && err.contains("runs 5 nodes, over the limit of 4"),
        "{err}"
    );
    let (ok, err) = run(2, &["--max-passes", "34"]);
    assert!(
        !ok && err.contains("runs 35 passes in its 5 nodes, over the limit of 34"),
        "{err}"
    );
    let (ok, err) = run(2, &["--max-nodes", "5", "--max-passes", "35"]);
    assert!(ok, "a chain within both limits renders: {err}");
    assert!(dir.path().join("render.png").is_file());
}

/// Runs inkgraph in `dir` under `umask` (through `sh`, as a farm's job script would).
#[cfg(unix)]
fn inkgraph_under_umask(dir: &Path, umask: &str, args: &[&str]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("umask {umask} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_inkgraph"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run inkgraph")
}

#[cfg(unix)]
fn mode_of(path: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path)
        .expect("metadata")
        .permissions()
        .mode()
        & 0o7777
}

/// Guards the permissions of what inkgraph writes (issue 28): new files, the image and
/// the stats alike, get 0666 less the umask (they were 0644 whatever the umask), and a
/// file replaced keeps its permissions only as far as the umask allows (a 0666 one
/// stayed 0666), a narrower one keeping its own.
#[cfg(unix)]
#[test]
fn files_written_are_never_more_open_than_the_umask_allows() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().expect("tempdir");
    let set_mode = |name: &str, mode: u32| {
        let path = dir.path().join(name);
        std::fs::write(&path, "old").expect("write");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).expect("chmod");
    };
    set_mode("open.json", 0o666);
    set_mode("private.png", 0o600);
    for args in [
        ["-o", "new.png", "--stats-json", "open.json"],
        ["-o", "private.png", "--stats-json", "new.json"],
    ] {
        let mut all = vec!["render", "--size", "16x16"];
        all.extend(args);
        // 007: a new file is 0660, which neither a fixed 0644 nor the 0666 kept from a
        // replaced file would give.
        let out = inkgraph_under_umask(dir.path(), "007", &all);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    }
    // In octal, as `ls -l` and chmod speak of them.
    let modes: Vec<String> = names_in(dir.path())
        .into_iter()
        .map(|name| format!("{name} {:o}", mode_of(&dir.path().join(&name))))
        .collect();
    assert_eq!(
        modes,
        [
            "new.json 660",
            "new.png 660",
            "open.json 660",
            "private.png 600"
        ]
    );
}

/// Guards the refusal of outputs that are not regular files (issue 28: `-o full.png`
/// with `full.png -> /dev/full` replaced the link with a world-writable PNG): a link to
/// a device, a FIFO and a dangling link are refused naming the path and what it is,
/// before the graph is read, and are left as they were; so is a path through a file.
#[cfg(unix)]
#[test]
fn an_output_that_is_a_device_a_fifo_or_a_dangling_link_is_refused_before_rendering() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("broken.ron"), "(").expect("write");
    std::os::unix::fs::symlink("/dev/full", dir.path().join("full.png")).expect("symlink");
    std::os::unix::fs::symlink("nothing.png", dir.path().join("dangling.png")).expect("symlink");
    let fifo = Command::new("mkfifo")
        .arg(dir.path().join("fifo.png"))
        .status()
        .expect("mkfifo");
    assert!(fifo.success());
    for (args, says) in [
        (
            vec!["-o", "full.png"],
            "full.png: is a symbolic link to /dev/full, a character device",
        ),
        (
            vec!["-o", "x.png", "--stats-json", "full.png"],
            "full.png: is a symbolic link to /dev/full, a character device",
        ),
        (
            vec!["-o", "dangling.png"],
            "dangling.png: is a symbolic link to nothing.png, which does not exist",
        ),
        (vec!["-o", "fifo.png"], "fifo.png: is a FIFO"),
        // A file where the folder should be is named as such, not as an OS error.
        (
            vec!["-o", "broken.ron/x.png"],
            "broken.ron/x.png: cannot write there: broken.ron is not a folder",
        ),
    ] {
        let mut all = vec!["render", "broken.ron"];
        all.extend(&args);
        let out = inkgraph(dir.path(), &all);
        let err = stderr(&out);
        assert!(!out.status.success(), "{args:?}");
        assert_no_panic(&out);
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(
            !err.contains("syntax error"),
            "the graph was read first: {err}"
        );
    }
    assert_eq!(
        names_in(dir.path()),
        ["broken.ron", "dangling.png", "fifo.png", "full.png"]
    );
    assert_eq!(
        std::fs::read_link(dir.path().join("full.png")).expect("still a link"),
        Path::new("/dev/full")
    );
}

/// Guards following a link to a regular file: the file it points to is replaced (by
/// rename, in its own folder, leaving no temporary file there) and the link stays a
/// link; before, the link itself was replaced by a file.
#[cfg(unix)]
#[test]
fn an_output_that_links_to_a_file_replaces_that_file_and_keeps_the_link() {
    let dir = tempfile::tempdir().expect("tempdir");
    let shots = dir.path().join("shots");
    std::fs::create_dir(&shots).expect("mkdir");
    std::fs::write(shots.join("real.png"), "old").expect("write");
    std::os::unix::fs::symlink("shots/real.png", dir.path().join("link.png")).expect("symlink");
    let out = inkgraph(dir.path(), &["render", "--size", "16x16", "-o", "link.png"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        std::fs::read_link(dir.path().join("link.png")).expect("still a link"),
        Path::new("shots/real.png")
    );
    image::open(shots.join("real.png")).expect("the linked file is the new PNG");
    assert_eq!(names_in(dir.path()), ["link.png", "shots"]);
    assert_eq!(names_in(&shots), ["real.png"], "no temporary file left");
}

#[test]
fn info_lists_what_a_model_holds_and_which_extensions_are_ignored() {
    let dir = tempfile::tempdir().expect("tempdir");
    let fox = common::assets().join("Fox.glb");
    let out = inkgraph(dir.path(), &["info", fox.to_str().expect("path")]);
    assert_no_panic(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    let said = String::from_utf8_lossy(&out.stdout).into_owned();
    for fact in [
        "576 drawn, 1728 vertices",
        "with 24 joints",
        "3: 0: \"Survey\" 3.42 s, 1: \"Walk\" 0.71 s, 2: \"Run\" 1.16 s",
        "ignored     none",
    ] {
        assert!(said.contains(fact), "{fact}: {said}");
    }
    // A used extension the loader does not read is named as ignored.
    let triangle = std::fs::read_to_string(common::assets().join("TriangleWithoutIndices.gltf"))
        .expect("triangle");
    let with_extension = triangle.replacen(
        "\"scene\" : 0,",
        "\"scene\" : 0, \"extensionsUsed\": [\"KHR_materials_clearcoat\", \"KHR_texture_transform\"],",
        1,
    );
    std::fs::write(dir.path().join("clearcoat.gltf"), with_extension).expect("write");
    let out = inkgraph(dir.path(), &["info", "clearcoat.gltf"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let said = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        said.contains("ignored     KHR_materials_clearcoat\n"),
        "{said}"
    );
    assert!(said.contains("clips       none"), "{said}");
    // A missing file is an error naming it.
    let out = inkgraph(dir.path(), &["info", "missing.glb"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("missing.glb"), "{}", stderr(&out));
}

/// A chain of `count` pointwise nodes (gamma and tone_map by turns) on the scene's albedo.
fn pointwise_chain(count: usize) -> String {
    let mut nodes = String::from(r#""scene": (kind: "scene"),"#);
    let mut links = Vec::new();
    let mut from = "scene.albedo".to_string();
    for i in 0..count {
        nodes.push_str(&format!(
            "\"g{i}\": (kind: \"gamma\", params: {{\"gamma\": 1.01}}),"
        ));
        links.push(format!("\"{from} -> g{i}.color\""));
        from = format!("g{i}.color");
    }
    format!(
        "(version: 1, nodes: {{ {nodes} }}, links: [{}], output: \"{from}\")",
        links.join(", ")
    )
}

/// A fused pass binds one uniform per member: a long chain of pointwise nodes is split
/// into groups the adapter can bind (it failed with "Too many bindings of type
/// UniformBuffers"), so what `validate` accepts `render` renders, at 200 nodes and, with
/// the node limit raised, at 2,000; and the fused image is the unfused one but for the
/// rounding of the unfused chain's 16-bit float intermediates (one per node, where a
/// group keeps its members' values in 32-bit registers: 7/255 after 200 nodes).
#[test]
fn a_long_pointwise_chain_renders_in_groups_the_adapter_can_bind() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (count, flags) in [(200, vec![]), (2000, vec!["--max-nodes", "2001"])] {
        std::fs::write(dir.path().join("chain.ron"), pointwise_chain(count)).expect("write");
        let out = inkgraph(dir.path(), &["validate", "chain.ron"]);
        assert!(out.status.success(), "{count}: validate: {}", stderr(&out));
        for (name, extra) in [("fused.png", &[][..]), ("unfused.png", &["--no-fuse"][..])] {
            let mut args = vec!["render", "chain.ron", "--size", "16x16", "-o", name];
            args.extend(&flags);
            args.extend(extra);
            let out = inkgraph(dir.path(), &args);
            assert_no_panic(&out);
            assert!(out.status.success(), "{count} {name}: {}", stderr(&out));
        }
        let pixels = |name: &str| image::open(dir.path().join(name)).expect("png").to_rgb8();
        let (fused, unfused) = (pixels("fused.png"), pixels("unfused.png"));
        let worst = fused
            .pixels()
            .zip(unfused.pixels())
            .flat_map(|(a, b)| (0..3).map(move |c| a[c].abs_diff(b[c])))
            .max()
            .unwrap_or(0);
        assert!(
            worst <= 12,
            "{count}: fused and unfused differ by {worst}/255"
        );
    }
}
