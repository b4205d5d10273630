//! The editor's real window (src/editor/window/: its own loop, painter and present
//! thread), opened on a display server of the test's own (Xvfb): it draws the preview,
//! then `bench --window` drives it through its pan and zoom frames, and it closes by
//! itself. Frame times are a benchmark's, not asserted here; what is asserted is that
//! the frames came, on the adapter the suite runs on (Vulkan, then GL in CI), and that
//! the window closed with the process's success. Without Xvfb the test says it was
//! skipped; CI installs it and sets INKGRAPH_REQUIRE_DISPLAY.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::skipped;

/// An Xvfb server, stopped when dropped.
struct Xvfb {
    server: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.server.kill();
        let _ = self.server.wait();
    }
}

/// Starts Xvfb on a free display (it writes the number it took once it is ready).
fn xvfb(what: &str) -> Option<Xvfb> {
    let server = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "800x600x24",
            "-nolisten",
            "tcp",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let Ok(mut server) = server else {
        skipped(
            what,
            "Xvfb, which is not installed",
            "INKGRAPH_REQUIRE_DISPLAY",
        );
        return None;
    };
    let mut line = String::new();
    let stdout = server.stdout.take().expect("Xvfb's stdout");
    BufReader::new(stdout)
        .read_line(&mut line)
        .expect("Xvfb's display number");
    let number = line.trim();
    assert!(!number.is_empty(), "Xvfb ended without opening a display");
    Some(Xvfb {
        display: format!(":{number}"),
        server,
    })
}

#[test]
fn the_window_draws_its_preview_pans_zooms_and_closes_by_itself() {
    let Some(x) = xvfb("the editor's real window") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let json = dir.path().join("window.json");
    // A file, not a pipe: a pipe nobody reads while the window runs could fill.
    let log = dir.path().join("stderr.txt");
    let mut editor = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args([
            "bench", "--window", "--size", "480x320", "--frames", "12", "--json",
        ])
        .arg(&json)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("HOME", dir.path())
        .env("XDG_RUNTIME_DIR", dir.path())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).expect("the log"))
        .spawn()
        .expect("inkgraph bench --window");
    let deadline = Instant::now() + Duration::from_secs(600);
    let status = loop {
        if let Some(status) = editor.try_wait().expect("the editor's status") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = editor.kill();
            panic!("the window was still open after 10 minutes");
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    let stderr = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(status.success(), "the window failed: {stderr}");

    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json).expect("the report")).expect("JSON");
    assert_eq!(report["window"], serde_json::json!([480, 320]));
    let gestures = report["gestures"].as_array().expect("gestures");
    let names: Vec<_> = gestures.iter().map(|g| g["gesture"].as_str()).collect();
    assert_eq!(names, [Some("pan"), Some("zoom")]);
    for g in gestures {
        assert!(
            g["frames"].as_u64().unwrap_or(0) > 0,
            "no timed frames: {g}"
        );
        let median = g["frame_median_ms"].as_f64().unwrap_or(f64::NAN);
        assert!(
            median.is_finite() && median > 0.0,
            "frame time {median}: {g}"
        );
    }
}
