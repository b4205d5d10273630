//! A frame job on a real Slurm cluster: `inkgraph farm slurm` submits 48 turntable
//! frames as 4 array tasks; the images are byte-identical to one process's and the
//! tasks' manifests merge into one that verifies. Then a task killed mid-way (SIGKILL,
//! as a lost node or a preemption kills it) is requeued and completes the job without
//! rendering again the frames it had finished and without leaving a partial file.
//!
//! Runs where `sbatch` is on PATH and INKGRAPH_SLURM=1 says a cluster is up (`.ci/run`
//! starts one with `contrib/slurm/local-cluster.sh`); elsewhere it says on stderr that
//! it was not checked.

mod common;

use common::{frames_with, read_json};

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const SIZE: &str = "64x64";
const FRAMES: u32 = 48;

/// Whether a cluster is there to run on; says so on the real stderr when not.
fn cluster() -> bool {
    let sbatch = Command::new("sbatch").arg("--version").output();
    let up = std::env::var_os("INKGRAPH_SLURM").is_some_and(|v| v == "1")
        && sbatch.is_ok_and(|out| out.status.success());
    if !up {
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED (not checked): the Slurm job test needs sbatch on PATH and INKGRAPH_SLURM=1 (contrib/slurm/local-cluster.sh starts a cluster)"
        );
    }
    up
}

fn inkgraph_ok(dir: &Path, args: &[&str]) -> Output {
    let out = common::inkgraph(dir, args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Submits the job in `dir` (chunks of `chunk` frames to job/f_####.png): the array's
/// and the merge's job ids.
fn submit(dir: &Path, chunk: u32) -> (String, String) {
    let chunk = chunk.to_string();
    let frames = FRAMES.to_string();
    let out = inkgraph_ok(
        dir,
        &[
            "farm",
            "slurm",
            "--frames",
            &frames,
            "--chunk",
            &chunk,
            "--job-dir",
            "job",
            "-o",
            "job/f_####.png",
            "--",
            "--size",
            SIZE,
        ],
    );
    let said = String::from_utf8_lossy(&out.stdout);
    let ids: Vec<&str> = said.split_whitespace().collect();
    assert_eq!(ids.len(), 2, "two job ids: {said}");
    (ids[0].to_string(), ids[1].to_string())
}

/// Waits until Slurm no longer lists job `id` (every task of an array ended).
fn wait_for(id: &str, limit: Duration) {
    let start = Instant::now();
    loop {
        let out = Command::new("squeue")
            .args(["-h", "-j", id, "-o", "%i %T"])
            .output()
            .expect("squeue");
        let listed = String::from_utf8_lossy(&out.stdout);
        if listed.trim().is_empty() {
            return;
        }
        assert!(start.elapsed() < limit, "job {id} still queued: {listed}");
        std::thread::sleep(Duration::from_millis(250));
    }
}

/// The plain job id of array task `task` (`12_1` → its own id), which `scontrol
/// listpids` wants.
fn job_id_of(task: &str) -> String {
    let out = Command::new("squeue")
        .args(["-h", "-j", task, "-o", "%A"])
        .output()
        .expect("squeue");
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

#[test]
fn a_job_array_renders_what_one_process_renders_and_a_killed_task_resumes() {
    if !cluster() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let frames = FRAMES.to_string();
    inkgraph_ok(
        dir.path(),
        &[
            "render",
            "--size",
            SIZE,
            "--frames",
            &frames,
            "-o",
            "whole_####.png",
        ],
    );

    let (array, merge) = submit(dir.path(), 12);
    wait_for(&array, Duration::from_secs(300));
    wait_for(&merge, Duration::from_secs(60));
    let job = dir.path().join("job");
    for frame in 1..=FRAMES {
        let name = format!("f_{frame:04}.png");
        let ours = std::fs::read(job.join(&name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let whole = std::fs::read(dir.path().join(format!("whole_{frame:04}.png"))).unwrap();
        assert!(
            ours == whole,
            "frame {frame}: the task's image is the single run's"
        );
    }
    let merged = read_json(&job.join("manifest.json"));
    assert_eq!(
        frames_with(&merged, "rendered"),
        (1..=48).collect::<Vec<_>>()
    );
    inkgraph_ok(dir.path(), &["manifest", "verify", "job/manifest.json"]);

    // One task for the whole job, killed once it has written some frames.
    std::fs::remove_dir_all(&job).unwrap();
    let (array, merge) = submit(dir.path(), FRAMES);
    let task = format!("{array}_1");
    let start = Instant::now();
    let written = || {
        std::fs::read_dir(&job).map_or(0, |entries| {
            entries
                .flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with("f_"))
                .count()
        })
    };
    // Eight frames on disk and some in the task's record (saved once a second).
    let recorded = || {
        std::fs::read_to_string(job.join("manifest_1.json"))
            .is_ok_and(|text| text.contains("\"rendered\""))
    };
    while written() < 8 || !recorded() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no frames written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // SIGKILL, as a lost node or the OOM killer ends it: no chance to finish a write.
    let pids = Command::new("scontrol")
        .args(["listpids", &job_id_of(&task)])
        .output()
        .expect("scontrol listpids");
    let listed = String::from_utf8_lossy(&pids.stdout);
    let killed = listed
        .lines()
        .filter_map(|line| line.split_whitespace().next()?.parse::<u32>().ok())
        .filter(|&pid| {
            Command::new("kill")
                .args(["-KILL", &pid.to_string()])
                .status()
                .is_ok_and(|s| s.success())
        })
        .count();
    assert!(killed > 0, "no process of {task} to kill: {listed}");
    wait_for(&array, Duration::from_secs(60));
    wait_for(&merge, Duration::from_secs(60));
    let before = read_json(&job.join("manifest_1.json"));
    let done_before = frames_with(&before, "rendered");
    assert!(
        !done_before.is_empty() && done_before.len() < FRAMES as usize,
        "killed mid-way: {done_before:?}"
    );
    // Requeued, as Slurm requeues a preempted task: the same script, the same folder.
    let status = Command::new("scontrol")
        .args(["requeue", &task])
        .status()
        .expect("scontrol");
    assert!(status.success());
    // Slurm holds a requeued job back for two minutes; a test need not wait.
    let status = Command::new("scontrol")
        .args(["update", &format!("jobid={task}"), "StartTime=now"])
        .status()
        .expect("scontrol");
    assert!(status.success());
    wait_for(&array, Duration::from_secs(300));
    let after = read_json(&job.join("manifest_1.json"));
    let kept = frames_with(&after, "skipped");
    for frame in &done_before {
        assert!(
            kept.contains(frame),
            "frame {frame} rendered again: {after}"
        );
    }
    let mut all = kept.clone();
    all.extend(frames_with(&after, "rendered"));
    all.sort();
    assert_eq!(all, (1..=48).collect::<Vec<_>>());
    for frame in 1..=FRAMES {
        let name = format!("f_{frame:04}.png");
        let ours = std::fs::read(job.join(&name)).unwrap();
        let whole = std::fs::read(dir.path().join(format!("whole_{frame:04}.png"))).unwrap();
        assert!(ours == whole, "frame {frame} after the requeue");
    }
    // Only the frames, the script, the logs and manifests: no partial or temporary file.
    for name in common::names_in(&job) {
        let expected = (name.starts_with("f_") && name.ends_with(".png"))
            || name.ends_with(".json")
            || name.ends_with(".log")
            || name == "inkgraph-array.sh";
        assert!(expected, "{name} left in the job folder");
    }
}
