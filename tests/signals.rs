//! Stopping a render as a farm stops it: SIGKILL gives no chance to clean up, so the
//! next run over the folder removes the temporary files that killed runs left
//! (issue 28). Unix only: signals and pids.
#![cfg(unix)]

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

/// The names in `dir`, sorted, hidden ones (temporary files) included.
fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read the folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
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
