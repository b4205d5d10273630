//! Files someone else made, through the real binary (issue: untrusted input on a shared
//! farm): a FIFO or a device named as a texture must not hang `render` nor pass
//! `validate`, and paths that leave the graph's or the model's folder are refused
//! unless `--allow-outside-assets` or `--assets-root` allows them. Every run has a
//! deadline: a hang fails the test instead of hanging the suite.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs the binary in `dir`, killing it (and failing) after two minutes.
fn inkgraph(dir: &Path, args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run inkgraph");
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > Duration::from_secs(120) {
            child.kill().expect("kill");
            panic!("inkgraph {args:?} did not finish in two minutes (a hang)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `graphs/paper.ron` copied into `dir/graph/`, with `paper.texture` set to `texture`.
fn paper_graph(dir: &Path, texture: &str) -> PathBuf {
    let folder = dir.join("graph");
    std::fs::create_dir_all(&folder).expect("graph folder");
    let text = std::fs::read_to_string(common::root().join("graphs/paper.ron")).expect("preset");
    let node = text.find("kind: \"paper\",").expect("the paper node");
    let params = "params: {},";
    let at = node + text[node..].find(params).expect("the paper node's params");
    let texture = format!("params: {{ \"texture\": {texture:?} }},");
    let text = format!("{}{texture}{}", &text[..at], &text[at + params.len()..]);
    let path = folder.join("paper.ron");
    std::fs::write(&path, text).expect("write graph");
    path
}

/// A small grey PNG at `path`.
fn write_png(path: &Path) {
    image::GrayImage::from_fn(8, 8, |x, y| image::Luma([100 + (x * 9 + y * 5) as u8]))
        .save(path)
        .expect("png");
}

#[cfg(unix)]
fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).expect("path");
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo");
}

/// `paper.texture` naming a FIFO (or a symlink to one) blocked `render` forever and
/// `validate` called the graph ok. Both now refuse it at once, saying what it is.
#[cfg(unix)]
#[test]
fn a_fifo_as_a_texture_is_refused_by_render_and_validate_without_hanging() {
    let dir = tempfile::tempdir().expect("tempdir");
    let graph = paper_graph(dir.path(), "f");
    mkfifo(&graph.with_file_name("f"));
    std::os::unix::fs::symlink("f", graph.with_file_name("link")).expect("symlink");
    for texture in ["f", "link"] {
        let graph = paper_graph(dir.path(), texture);
        let graph = graph.to_str().expect("utf-8");
        let out = inkgraph(
            dir.path(),
            &["render", graph, "--size", "32x32", "-o", "out.png"],
        );
        assert!(!out.status.success(), "{texture}: render succeeded");
        let e = stderr(&out);
        assert!(
            e.contains("paper") && e.contains("FIFO"),
            "{texture}: render: {e}"
        );
        assert!(!dir.path().join("out.png").exists(), "no image written");
        let out = inkgraph(dir.path(), &["validate", graph]);
        assert!(!out.status.success(), "{texture}: validate passed");
        let e = stderr(&out);
        assert!(
            e.contains("\"paper\"") && e.contains("texture") && e.contains("FIFO"),
            "{texture}: validate: {e}"
        );
    }
    // A graph file that is a FIFO is refused the same way, not waited on.
    mkfifo(&dir.path().join("graph.ron"));
    let out = inkgraph(dir.path(), &["validate", "graph.ron"]);
    assert!(stderr(&out).contains("FIFO"), "{}", stderr(&out));
}

/// `/dev/stdin` (or any device) is not read as a texture, even where outside paths
/// are allowed.
#[cfg(unix)]
#[test]
fn a_device_as_a_texture_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let graph = paper_graph(dir.path(), "/dev/stdin");
    let graph = graph.to_str().expect("utf-8");
    let out = inkgraph(dir.path(), &["validate", graph]);
    assert!(
        stderr(&out).contains("outside the graph's folder"),
        "absolute paths are confined: {}",
        stderr(&out)
    );
    let out = inkgraph(dir.path(), &["validate", graph, "--allow-outside-assets"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("not a file to read"),
        "{}",
        stderr(&out)
    );
}

/// A texture path that climbs out of the graph's folder is refused by `render` and
/// `validate`, naming the flags; `--assets-root` or `--allow-outside-assets` allow it,
/// and the texture then shows in the image.
#[test]
fn texture_paths_outside_the_graphs_folder_need_a_flag() {
    let dir = tempfile::tempdir().expect("tempdir");
    write_png(&dir.path().join("grain.png"));
    let graph = paper_graph(dir.path(), "../grain.png");
    let graph = graph.to_str().expect("utf-8");
    let render = |extra: &[&str]| {
        let mut args = vec!["render", graph, "--size", "32x32", "-o", "out.png"];
        args.extend(extra);
        inkgraph(dir.path(), &args)
    };
    let out = render(&[]);
    assert!(
        !out.status.success(),
        "render read outside the graph's folder"
    );
    let e = stderr(&out);
    assert!(
        e.contains("../grain.png")
            && e.contains("outside the graph's folder")
            && e.contains("--allow-outside-assets")
            && e.contains("--assets-root"),
        "{e}"
    );
    let out = inkgraph(dir.path(), &["validate", graph]);
    assert!(!out.status.success(), "validate passed");
    assert!(stderr(&out).contains("outside the graph's folder"));

    let root = dir.path().to_str().expect("utf-8");
    for flags in [vec!["--allow-outside-assets"], vec!["--assets-root", root]] {
        let out = render(&flags);
        assert!(out.status.success(), "{flags:?}: {}", stderr(&out));
        let out = inkgraph(dir.path(), &[&["validate", graph][..], &flags].concat());
        assert!(out.status.success(), "{flags:?}: {}", stderr(&out));
    }
}

/// The model's files follow the same rule through the CLI, and its byte budget is
/// `--max-memory`.
#[test]
fn a_models_files_are_confined_and_budgeted_from_the_command_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let model_dir = dir.path().join("model");
    std::fs::create_dir(&model_dir).expect("model folder");
    let fox = std::fs::read(common::root().join("assets/Fox.glb")).expect("Fox.glb");
    let (gltf, bin) = common::glb::split_glb(&fox);
    std::fs::write(dir.path().join("fox.bin"), bin).expect("bin");
    let gltf =
        gltf.to_string()
            .replacen("\"buffers\":[{", "\"buffers\":[{\"uri\":\"../fox.bin\",", 1);
    std::fs::write(model_dir.join("fox.gltf"), gltf).expect("gltf");
    let render = |extra: &[&str]| {
        let mut args = vec![
            "render",
            "--model",
            "model/fox.gltf",
            "--size",
            "32x32",
            "-o",
            "out.png",
        ];
        args.extend(extra);
        inkgraph(dir.path(), &args)
    };
    let out = render(&[]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("outside the model's folder"),
        "{}",
        stderr(&out)
    );
    let out = render(&["--allow-outside-assets"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = render(&["--allow-outside-assets", "--max-memory", "64K"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("--max-memory") && e.contains("64.00 KiB"), "{e}");
}

/// What a compressed or quantized model decodes to counts against `--max-memory` too:
/// the 81 KB quantized Fox widens to more than 100 KiB.
#[test]
fn decoding_a_quantized_model_is_held_to_max_memory_from_the_command_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let fox = common::root().join("tests/data/gltf_transform/fox_quantize.glb");
    std::fs::copy(&fox, dir.path().join("fox.glb")).expect("copy");
    let render = |memory: &str| {
        let args = [
            "render",
            "--model",
            "fox.glb",
            "--size",
            "32x32",
            "-o",
            "out.png",
            "--max-memory",
            memory,
        ];
        inkgraph(dir.path(), &args)
    };
    let out = render("100K");
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(
        e.contains("fox.glb") && e.contains("KHR_mesh_quantization") && e.contains("--max-memory"),
        "{e}"
    );
    let out = render("64M");
    assert!(out.status.success(), "{}", stderr(&out));
}
