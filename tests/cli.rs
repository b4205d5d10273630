//! The command line as a user runs it: default render, atomic output, stats, validate,
//! bad sizes. Each test runs the real binary in its own temporary directory.

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn inkgraph(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run inkgraph")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

fn assert_no_panic(out: &Output) {
    let err = stderr(out);
    assert!(!err.contains("panicked"), "the binary panicked:\n{err}");
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    names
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
        files_in(dir.path()),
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
        files_in(dir.path()),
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
    assert!(files_in(dir.path()).is_empty());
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
    for node in nodes {
        assert_eq!(node["state"], "ran");
        assert!(node["id"].is_string() && node["kind"].is_string());
        assert!(node["cpu_ms"].is_number());
        assert!(node["gpu_ms"].is_number() || node["gpu_ms"].is_null());
        assert!(!node["outputs"].as_array().expect("outputs").is_empty());
    }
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
    assert!(files_in(dir.path()).is_empty());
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
fn a_missing_graph_file_says_the_os_error_once() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = inkgraph(dir.path(), &["render", "missing.ron", "-o", "new.png"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("missing.ron"), "{err}");
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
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
        files_in(dir.path()),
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
