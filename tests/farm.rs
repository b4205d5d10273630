//! Frame jobs as a render farm runs them: output templates, `Saved:` lines, keeping
//! finished frames, placeholders shared by concurrent workers, manifests (their hashes,
//! merging chunks, verifying files), several models in one process. Each test runs the
//! real binary in its own folder, at sizes that take well under a second a frame.

mod common;

use common::{frames_with, inkgraph, read_json};

use std::path::Path;
use std::process::Command;

/// Runs `inkgraph render` with a small turntable's options and `extra`; asserts it
/// succeeded and returns its stdout.
fn render(dir: &Path, extra: &[&str]) -> String {
    let mut args = vec!["render", "--size", "24x24", "--turn-frames", "12"];
    args.extend_from_slice(extra);
    let out = inkgraph(dir, &args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.status.success(), "{extra:?}: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn sha256_hex(path: &Path) -> String {
    use sha2::Digest;
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[test]
fn hashes_pad_the_frame_number_and_each_written_file_is_one_saved_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let said = render(dir.path(), &["--frames", "7-7", "-o", "f_####.png"]);
    assert_eq!(said, "Saved: 'f_0007.png'\n");
    let said = render(
        dir.path(),
        &[
            "--frames",
            "12345-12345",
            "-o",
            "f_####.png",
            "--stats-json",
            "s_{frame}.json",
        ],
    );
    assert_eq!(said, "Saved: 'f_12345.png'\nSaved: 's_12345.json'\n");
    // A still whose name has a place for the number is frame 1.
    let out = inkgraph(
        dir.path(),
        &[
            "render",
            "--size",
            "24x24",
            "-o",
            "{look}_{model}_{frame}.png",
        ],
    );
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "Saved: 'default_default_0001.png'\n"
    );
    let out = inkgraph(dir.path(), &["render", "-o", "f_{frames}.png"]);
    let error = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "a bad command line: {error}");
    assert!(error.contains("unknown field \"{frames}\""), "{error}");
}

#[test]
fn no_overwrite_renders_only_the_frames_missing_or_broken() {
    let dir = tempfile::tempdir().expect("tempdir");
    render(dir.path(), &["--frames", "1-4", "-o", "f_##.png"]);
    let frame = |n: u32| dir.path().join(format!("f_{n:02}.png"));
    let kept = std::fs::read(frame(1)).unwrap();
    // Frame 2 was cut off mid-write by something else, frame 3 is gone.
    std::fs::write(frame(2), &kept[..kept.len() / 2]).unwrap();
    std::fs::remove_file(frame(3)).unwrap();
    let said = render(
        dir.path(),
        &[
            "--frames",
            "1-4",
            "-o",
            "f_##.png",
            "--no-overwrite",
            "--manifest",
            "m.json",
        ],
    );
    // Renders are written by a second thread: its lines and the skips interleave.
    let mut lines: Vec<&str> = said.lines().collect();
    lines.sort();
    assert_eq!(
        lines,
        [
            "Saved: 'f_02.png'",
            "Saved: 'f_03.png'",
            "Skipped: 'f_01.png' (already rendered)",
            "Skipped: 'f_04.png' (already rendered)"
        ]
    );
    let manifest = read_json(&dir.path().join("m.json"));
    assert_eq!(frames_with(&manifest, "rendered"), [2, 3]);
    assert_eq!(frames_with(&manifest, "skipped"), [1, 4]);
    assert_eq!(std::fs::read(frame(1)).unwrap(), kept, "frame 1 untouched");
}

#[test]
fn two_workers_with_placeholders_on_one_folder_render_each_frame_once() {
    let dir = tempfile::tempdir().expect("tempdir");
    let worker = |manifest: &str| {
        Command::new(env!("CARGO_BIN_EXE_inkgraph"))
            .args(["render", "--size", "24x24", "--frames", "1-12"])
            .args(["-o", "f_####.png", "--placeholders", "--manifest", manifest])
            .current_dir(dir.path())
            .stdout(std::process::Stdio::null())
            .spawn()
            .expect("start inkgraph")
    };
    let workers = [worker("a.json"), worker("b.json")];
    for mut worker in workers {
        assert!(worker.wait().expect("wait").success());
    }
    let a = read_json(&dir.path().join("a.json"));
    let b = read_json(&dir.path().join("b.json"));
    let mut rendered = frames_with(&a, "rendered");
    rendered.extend(frames_with(&b, "rendered"));
    rendered.sort();
    assert_eq!(
        rendered,
        (1..=12).collect::<Vec<_>>(),
        "each frame rendered once: {a} {b}"
    );
    // Every frame is a whole PNG, and only the frames are left.
    let out = inkgraph(
        dir.path(),
        &["manifest", "merge", "a.json", "b.json", "-o", "job.json"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = inkgraph(dir.path(), &["manifest", "verify", "job.json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        common::names_in(dir.path()).len(),
        12 + 3,
        "frames and three manifests"
    );
}

#[test]
fn a_manifest_records_the_job_and_every_files_hash_and_verify_finds_a_change() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::create_dir(dir.path().join("job")).unwrap();
    let graph = common::root().join("graphs/sketch.ron");
    let graph = graph.to_str().unwrap();
    // Two chunks of one 12-frame turntable; the first writes its manifest elsewhere.
    for (frames, manifest) in [("1-6", "a.json"), ("7-12", "job/b.json")] {
        render(
            dir.path(),
            &[
                graph,
                "--frames",
                frames,
                "-o",
                "job/f_####.png",
                "--manifest",
                manifest,
            ],
        );
    }
    let a = read_json(&dir.path().join("a.json"));
    assert_eq!(a["inkgraph"], env!("CARGO_PKG_VERSION"));
    assert_eq!(a["look"]["sha256"], sha256_hex(Path::new(graph)));
    assert_eq!(
        (a["width"].as_u64(), a["height"].as_u64()),
        (Some(24), Some(24))
    );
    assert_eq!(a["fps"], 24.0);
    let first = &a["frames"][0];
    assert_eq!(
        first["path"], "job/f_0001.png",
        "relative to the manifest's folder"
    );
    for key in ["frame", "t", "path", "sha256", "ms", "status"] {
        assert!(!first[key].is_null(), "{key} in {first}");
    }
    let out = inkgraph(
        dir.path(),
        &[
            "manifest",
            "merge",
            "a.json",
            "job/b.json",
            "-o",
            "job/all.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let all = read_json(&dir.path().join("job/all.json"));
    assert_eq!(frames_with(&all, "rendered"), (1..=12).collect::<Vec<_>>());
    for frame in all["frames"].as_array().unwrap() {
        let file = dir.path().join("job").join(frame["path"].as_str().unwrap());
        assert_eq!(frame["sha256"], sha256_hex(&file), "{}", file.display());
    }
    let verify = || inkgraph(dir.path(), &["manifest", "verify", "job/all.json"]);
    assert!(verify().status.success());
    // A frame rendered again differently (here: another frame's image) is found.
    std::fs::copy(
        dir.path().join("job/f_0001.png"),
        dir.path().join("job/f_0005.png"),
    )
    .unwrap();
    let out = verify();
    let said = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        said.contains("f_0005.png: frame 5 of <default scene>: changed"),
        "{said}"
    );
    assert!(said.contains("1 of 12 frames do not match"), "{said}");
    // A chunk of another job (another turn) does not merge.
    render(
        dir.path(),
        &[
            graph,
            "--frames",
            "1-2",
            "--turn",
            "90",
            "-o",
            "other_#.png",
            "--manifest",
            "c.json",
        ],
    );
    let out = inkgraph(
        dir.path(),
        &["manifest", "merge", "a.json", "c.json", "-o", "bad.json"],
    );
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        said.contains("not chunks of one job: their settings differ"),
        "{said}"
    );
    assert!(!dir.path().join("bad.json").exists());
}

#[test]
fn keep_going_writes_the_other_frames_and_still_fails() {
    let dir = tempfile::tempdir().expect("tempdir");
    // Frame 2's file cannot be written: a folder is in its place.
    std::fs::create_dir(dir.path().join("f_2.png")).unwrap();
    let args = [
        "render",
        "--size",
        "24x24",
        "--frames",
        "1-3",
        "-o",
        "f_#.png",
        "--manifest",
        "m.json",
    ];
    let out = inkgraph(dir.path(), &[&args[..], &["--keep-going"]].concat());
    let said = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{said}");
    assert!(said.contains("f_2.png: is a folder"), "{said}");
    assert!(
        said.contains("1 frames failed: <default scene> frame 2"),
        "{said}"
    );
    assert!(
        dir.path().join("f_3.png").is_file(),
        "frame 3 written after the failure"
    );
    let manifest = read_json(&dir.path().join("m.json"));
    assert_eq!(frames_with(&manifest, "failed"), [2]);
    assert_eq!(frames_with(&manifest, "rendered"), [1, 3]);
    // Without it, the run stops at frame 2.
    std::fs::remove_file(dir.path().join("f_3.png")).unwrap();
    let out = inkgraph(dir.path(), &args);
    assert_eq!(out.status.code(), Some(1));
    assert!(!dir.path().join("f_3.png").exists());
}

#[test]
fn several_models_in_one_process_write_what_separate_runs_write() {
    let dir = tempfile::tempdir().expect("tempdir");
    let assets = common::root().join("assets");
    let teapot = assets.join("teapot.obj");
    let spot = assets.join("spot/spot_triangulated.obj");
    let list = dir.path().join("models.txt");
    std::fs::write(&list, format!("{}\n{}\n", teapot.display(), spot.display())).unwrap();
    let at = format!("@{}", list.display());
    let said = render(
        dir.path(),
        &["--frames", "1-2", "--model", &at, "-o", "{model}_#.png"],
    );
    assert_eq!(said.lines().count(), 4, "{said}");
    for model in [&teapot, &spot] {
        let name = model.file_stem().unwrap().to_str().unwrap();
        let alone = format!("alone_{name}_#.png");
        render(
            dir.path(),
            &[
                "--frames",
                "1-2",
                "--model",
                model.to_str().unwrap(),
                "-o",
                &alone,
            ],
        );
        for frame in [1, 2] {
            let together = std::fs::read(dir.path().join(format!("{name}_{frame}.png"))).unwrap();
            let apart =
                std::fs::read(dir.path().join(format!("alone_{name}_{frame}.png"))).unwrap();
            assert!(
                together == apart,
                "{name} frame {frame}: one process = separate runs"
            );
        }
    }
}

/// `bench --throughput` runs the frame job itself and reports, per size, frames a
/// second of the job and of its GPU frames alone; the job cannot outrun its own GPU
/// frames by much (both render the same 48 poses), and the share outside is a share.
#[test]
fn the_throughput_bench_reports_the_jobs_frames_a_second_against_its_gpu_frames() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = inkgraph(
        dir.path(),
        &[
            "bench",
            "--throughput",
            "--size",
            "32x24",
            "--frames",
            "1",
            "--json",
            "throughput.json",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("32x24"), "{stdout}");
    let report = read_json(&dir.path().join("throughput.json"));
    assert_eq!(report["frames"], 48);
    let size = &report["sizes"][0];
    assert_eq!(size["size"], serde_json::json!([32, 24]));
    let (job, gpu) = (
        size["job_fps"].as_f64().expect("job_fps"),
        size["gpu_fps"].as_f64().expect("gpu_fps"),
    );
    assert!(job > 0.0 && gpu > 0.0, "{size}");
    let outside = size["outside_share"].as_f64().expect("outside_share");
    assert!((0.0..1.0).contains(&outside), "{size}");
    // The job waited for 48 frames too: it is not several times faster than them.
    assert!(job < gpu * 2.0, "{size}");
    // The frames went to a folder of the bench's own, not here.
    assert_eq!(common::names_in(dir.path()), ["throughput.json"]);
}
