//! Stopping a render as a farm stops it: SIGINT and SIGTERM sent to the real binary
//! mid-turntable end it between frames with the frames written named and no temporary
//! file left; SIGKILL gives no such chance, so the next run over the folder removes the
//! temporary files that killed runs left (issue 28). Unix only: signals and pids.
#![cfg(unix)]

mod common;

use common::names_in;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

use rustix::process::{kill_process, Pid, Signal};

/// Frames in a turntable that a signal interrupts: far more than are written before the
/// signal arrives, on any machine, so that the run is always cut short.
const FRAMES: &str = "2000";

fn inkgraph(dir: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_inkgraph"));
    command
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    command
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A 32² turntable of [`FRAMES`] frames with stats, writing `fox_####.png` and
/// `fox_####.json` in `dir`.
fn start_turntable(dir: &Path) -> Child {
    inkgraph(dir)
        .args(["render", "--size", "32x32", "--frames", FRAMES])
        .args(["-o", "fox_####.png", "--stats-json", "fox_####.json"])
        .spawn()
        .expect("start inkgraph")
}

/// Waits for `file` to appear (files appear whole, by rename), failing if `child`
/// ends first.
fn wait_for(child: &mut Child, file: &Path) {
    while !file.exists() {
        if let Some(status) = child.try_wait().expect("wait") {
            panic!(
                "inkgraph ended ({status}) before writing {}",
                file.display()
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

fn send(child: &Child, signal: Signal) {
    let pid = Pid::from_raw(child.id() as i32).expect("a child's pid");
    kill_process(pid, signal).expect("send the signal");
}

/// Sends `signal` to a turntable once its first frame is written and checks what a user
/// would: the exit code, that the line on stderr names the frames written, that those
/// are frames 1…k with both files whole, and that nothing else (no temporary file) is
/// in the folder.
fn interrupt_a_turntable(signal: Signal, name: &str, code: i32) {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut child = start_turntable(dir.path());
    wait_for(&mut child, &dir.path().join("fox_0001.png"));
    send(&child, signal);
    let out = child.wait_with_output().expect("wait");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(code), "{}\n{err}", out.status);
    let names = names_in(dir.path());
    let written = names.len() / 2;
    let expected: Vec<String> = (1..=written)
        .flat_map(|n| [format!("fox_{n:04}.json"), format!("fox_{n:04}.png")])
        .collect();
    assert_eq!(names, expected, "frames 1…k, both files each, nothing else");
    for n in 1..=written {
        image::open(dir.path().join(format!("fox_{n:04}.png"))).expect("a whole PNG");
        let json = std::fs::read(dir.path().join(format!("fox_{n:04}.json"))).expect("read");
        serde_json::from_slice::<serde_json::Value>(&json).expect("whole JSON");
    }
    let line = match written {
        1 => format!("interrupted ({name}): wrote frame 1 of {FRAMES} (fox_0001.png)"),
        k => format!(
            "interrupted ({name}): wrote frames 1-{k} of {FRAMES} (fox_0001.png … fox_{k:04}.png)"
        ),
    };
    assert!(
        err.lines().any(|l| l == line),
        "expected `{line}` in:\n{err}"
    );
}

/// Guards the SIGINT handler: without it the process dies by the signal (no exit code,
/// no line), leaving the frame in flight's temporary file 3 times in 11.
#[test]
fn sigint_stops_a_turntable_between_frames_and_names_the_frames_written() {
    interrupt_a_turntable(Signal::INT, "SIGINT", 130);
}

/// Guards the SIGTERM handler (what a farm's scheduler sends), as for SIGINT.
#[test]
fn sigterm_stops_a_turntable_between_frames_and_names_the_frames_written() {
    interrupt_a_turntable(Signal::TERM, "SIGTERM", 143);
}

/// Whether `pid` has a handler for SIGINT yet (Linux: SigCgt in /proc/PID/status).
#[cfg(target_os = "linux")]
fn catches_sigint(pid: u32) -> bool {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("SigCgt:"))
        .and_then(|mask| u64::from_str_radix(mask.trim(), 16).ok())
        .is_some_and(|mask| mask & (1 << (Signal::INT.as_raw() - 1)) != 0)
}

/// Guards a still's interruption: once inkgraph catches SIGINT (it does so before it
/// creates any file), the signal leaves either no file and the line saying so (the
/// render was dropped) or, had it come after the write, the whole image; never a
/// temporary file, never a death by the signal.
#[cfg(target_os = "linux")]
#[test]
fn sigint_during_a_still_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut child = inkgraph(dir.path())
        .args(["render", "--size", "96x96", "-o", "still.png"])
        .spawn()
        .expect("start inkgraph");
    while !catches_sigint(child.id()) {
        if let Some(status) = child.try_wait().expect("wait") {
            panic!("inkgraph ended ({status}) before catching SIGINT");
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    send(&child, Signal::INT);
    let out = child.wait_with_output().expect("wait");
    let err = stderr(&out);
    match out.status.code() {
        Some(130) => {
            assert!(
                err.contains("interrupted (SIGINT): did not write still.png"),
                "{err}"
            );
            assert_eq!(names_in(dir.path()), Vec::<String>::new());
        }
        Some(0) => {
            assert_eq!(names_in(dir.path()), ["still.png"]);
            image::open(dir.path().join("still.png")).expect("a whole PNG");
        }
        _ => panic!("{}\n{err}", out.status),
    }
}

/// A temporary file's name as a run with process `pid` on `host` names it.
fn temp_name(host: &str, pid: u32, random: &str) -> String {
    format!(".inkgraph-{host}-{pid}-{random}.tmp")
}

/// This machine's name, as temporary file names carry it.
fn this_host() -> String {
    let host = rustix::system::uname()
        .nodename()
        .to_string_lossy()
        .into_owned();
    assert!(
        host.chars()
            .all(|c| c.is_ascii_alphanumeric() || ".-_".contains(c)),
        "this test expects a plain host name, not {host:?}"
    );
    host
}

/// A pid that no process has: a finished child's.
fn dead_pid() -> u32 {
    let mut child = Command::new("true").spawn().expect("run true");
    child.wait().expect("wait");
    child.id()
}

/// Guards the removal of a SIGKILLed run's temporary files (the issue saw 2 in 13
/// kills leave one): a turntable is killed mid-run, a stale temporary file of a dead
/// process is planted beside its output and in the stats folder, and the next run over
/// them removes those but leaves the files of a live process (this test's) and of a
/// process on another machine (a shared folder), whose pids mean nothing here.
#[test]
fn the_next_run_removes_the_temporary_files_of_killed_runs_and_only_those() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut killed = start_turntable(dir.path());
    wait_for(&mut killed, &dir.path().join("fox_0001.png"));
    send(&killed, Signal::KILL);
    killed.wait().expect("wait");

    let host = this_host();
    let dead = dead_pid();
    let stats = dir.path().join("stats");
    std::fs::create_dir(&stats).expect("mkdir");
    let stale = [
        dir.path().join(temp_name(&host, dead, "Stale1")),
        stats.join(temp_name(&host, dead, "Stale2")),
    ];
    let kept = [
        dir.path()
            .join(temp_name(&host, std::process::id(), "Alive1")),
        dir.path()
            .join(temp_name("another-machine", dead, "Other1")),
    ];
    for file in stale.iter().chain(&kept) {
        std::fs::write(file, "half a frame").expect("write");
    }

    let out = inkgraph(dir.path())
        .args(["render", "--size", "16x16", "-o", "fox_0001.png"])
        .args(["--stats-json", "stats/fox.json"])
        .output()
        .expect("run inkgraph");
    assert!(out.status.success(), "{}", stderr(&out));
    for file in &stale {
        assert!(!file.exists(), "{} was not removed", file.display());
    }
    let mut expected: Vec<PathBuf> = kept.to_vec();
    expected.sort();
    let temps: Vec<PathBuf> = names_in(dir.path())
        .into_iter()
        .filter(|n| n.ends_with(".tmp"))
        .map(|n| dir.path().join(n))
        .collect();
    assert_eq!(
        temps, expected,
        "the killed run's own, if any, are gone too"
    );
    assert_eq!(names_in(&stats), ["fox.json"]);
}
