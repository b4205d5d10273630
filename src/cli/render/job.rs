//! One model's frames in a `render` run, as a render farm's worker runs them: each
//! frame is first decided (kept, left to another worker, or claimed: [`super::claim`]),
//! then rendered, then written atomically with one `Saved: 'PATH'` line a file on
//! stdout (Blender's form, which Flamenco reads), and recorded in the manifest.

use std::path::{Path, PathBuf};
use std::sync::mpsc::sync_channel;

use anyhow::Context;

use inkgraph::frames::ClipTime;
use inkgraph::graph::Graph;
use inkgraph::runtime::{FrameStats, PendingFrame, Renderer};

use super::claim::{self, Claim, Policy, Skip};
use super::frames::{FrameRange, Timeline};
use super::interrupt::Interrupt;
use crate::cli::manifest::{sha256, FrameEntry, ManifestLog, Status};
use crate::cli::output::{png_bytes, write_all_atomic};
use crate::cli::progress::Steps;

/// What every model's frames share in one run.
pub struct Job<'a> {
    /// The frames.
    pub frames: &'a FrameRange,
    /// Image size.
    pub size: (u32, u32),
    /// Which frames to keep or leave to other workers.
    pub policy: Policy,
    /// Go on past a frame that fails (else the first failure ends the run).
    pub keep_going: bool,
    /// The manifest, where one is kept.
    pub manifest: Option<&'a ManifestLog>,
    /// Frame times, for the manifest.
    pub clip_time: ClipTime,
    /// The progress shown.
    pub progress: &'a Steps,
    /// Signals caught.
    pub interrupt: &'a Interrupt,
    /// Print a `Saved:` line a file (off in `bench --throughput`, whose output is its
    /// table).
    pub saved_lines: bool,
}

/// One model's outputs.
pub struct ModelFiles {
    /// The model as the manifest names it.
    pub model: String,
    /// The image template, its model and look filled in.
    pub out: PathBuf,
    /// The stats template, likewise.
    pub stats: Option<PathBuf>,
}

/// What became of one model's frames.
#[derive(Default)]
pub struct Outcome {
    /// The GPU time of each frame written, in the order written.
    pub frame_ms: Vec<f64>,
    /// Frames written, in order.
    pub written: Vec<u32>,
    /// Frames whose file was there already.
    pub kept: Vec<u32>,
    /// Frames another worker holds.
    pub claimed: Vec<u32>,
    /// Frames that failed (with `--keep-going`).
    pub failed: Vec<u32>,
}

impl Job<'_> {
    /// The manifest entry of frame `number`, its path filled in when recorded.
    fn entry(&self, files: &ModelFiles, number: u32, status: Status) -> FrameEntry {
        FrameEntry {
            model: files.model.clone(),
            frame: number,
            t: self.clip_time.of(number),
            path: String::new(),
            sha256: None,
            ms: None,
            status,
            error: None,
        }
    }

    fn record(&self, entry: FrameEntry, image: &Path) -> anyhow::Result<()> {
        match self.manifest {
            Some(log) => log.record(entry, image),
            None => Ok(()),
        }
    }

    /// A frame that failed: with `--keep-going` it is told and recorded and the run
    /// goes on (`Ok`), else the error ends the run.
    fn failed(
        &self,
        files: &ModelFiles,
        number: u32,
        image: &Path,
        error: anyhow::Error,
        failed: &mut Vec<u32>,
    ) -> anyhow::Result<()> {
        if !self.keep_going {
            return Err(error);
        }
        self.progress.println(&format!("error: {error:#}"));
        failed.push(number);
        let mut entry = self.entry(files, number, Status::Failed);
        entry.error = Some(format!("{error:#}"));
        self.record(entry, image)
    }
}

/// Renders the frames of the model `renderer` shows and writes each one's files
/// atomically as it is done, in three stages on three threads, each handing a frame to
/// the next while it takes up the following one: this thread poses and submits
/// frames; a reader waits for each frame's GPU work, reads it back and converts it to
/// 8 bits; a writer encodes the PNG and writes it. So the readback and the PNG overlap
/// the next frame's GPU work and each other, on two cores: at 2048² each stage costs
/// tens of milliseconds of CPU. Frames finished before an error (a render's or a
/// write's) keep their files; the error names the frame. After a signal, the frame
/// being written is finished and the rest are dropped, those being rendered and read
/// too, and their claims with them.
pub fn render_frames(
    renderer: &mut Renderer,
    graph: &mut Graph,
    timeline: &Timeline,
    job: &Job,
    files: &ModelFiles,
) -> anyhow::Result<Outcome> {
    let (width, height) = job.size;
    std::thread::scope(|scope| {
        // One frame in each stage: two copy buffers and two images in memory at most.
        let (send, submitted) = sync_channel::<(u32, PendingFrame, Option<Claim>)>(0);
        let (send_read, read) = sync_channel::<(u32, anyhow::Result<ReadFrame>, Option<Claim>)>(0);
        let reader = scope.spawn(move || {
            for (number, pending, claim) in submitted {
                if job.interrupt.signal().is_some() {
                    break;
                }
                let out = job.frames.path(&files.out, number);
                let frame = pending
                    .finish_rgb8()
                    .map_err(anyhow::Error::from)
                    .with_context(|| render_failed(job, &out, number))
                    .map(|(rgb, stats)| ReadFrame { rgb, stats });
                if job.frames.is_single() {
                    job.progress.next();
                }
                // A closed channel: the writer failed or stopped for a signal.
                if send_read.send((number, frame, claim)).is_err() {
                    break;
                }
            }
        });
        let writer = scope.spawn(move || -> anyhow::Result<Outcome> {
            let mut outcome = Outcome::default();
            for (number, frame, claim) in read {
                if job.interrupt.signal().is_some() {
                    break;
                }
                let out = job.frames.path(&files.out, number);
                let written = frame.and_then(|frame| {
                    write_frame(job, files, number, &frame, &out).map(|()| frame.stats.frame_ms)
                });
                match written {
                    Ok(frame_ms) => {
                        if let Some(claim) = claim {
                            claim.written();
                        }
                        job.progress.next();
                        outcome.frame_ms.push(frame_ms);
                        outcome.written.push(number);
                    }
                    Err(error) => job.failed(files, number, &out, error, &mut outcome.failed)?,
                }
            }
            Ok(outcome)
        });
        let mut outcome = Outcome::default();
        let mut rendered = Ok(());
        for &number in job.frames.numbers() {
            if job.interrupt.signal().is_some() {
                break;
            }
            let out = job.frames.path(&files.out, number);
            let claim = match decide(job, files, number, &out, &mut outcome) {
                Ok(Some(claim)) => claim,
                Ok(None) => continue,
                Err(error) => {
                    rendered = Err(error);
                    break;
                }
            };
            let posed = timeline.pose(graph, renderer, number);
            let frame = posed.and_then(|()| {
                renderer
                    .submit(graph, width, height)
                    .with_context(|| render_failed(job, &out, number))
            });
            match frame {
                // A frame that finished rendering after a signal is dropped.
                Ok(_) if job.interrupt.signal().is_some() => break,
                Ok(frame) => {
                    // A closed channel means the writer failed (its error is the one
                    // told) or stopped for a signal.
                    if send.send((number, frame, claim)).is_err() {
                        break;
                    }
                }
                Err(error) => {
                    if let Err(error) = job.failed(files, number, &out, error, &mut outcome.failed)
                    {
                        rendered = Err(error);
                        break;
                    }
                }
            }
        }
        drop(send);
        reader
            .join()
            .map_err(|_| anyhow::anyhow!("the thread reading the frames back panicked"))?;
        let written = writer
            .join()
            .map_err(|_| anyhow::anyhow!("the thread writing the frames panicked"))?;
        rendered?;
        let written = written?;
        outcome.frame_ms = written.frame_ms;
        outcome.written = written.written;
        outcome.failed.extend(written.failed);
        Ok(outcome)
    })
}

/// What a frame's render error says: the file and, in a run of several, the frame.
fn render_failed(job: &Job, out: &Path, number: u32) -> String {
    match job.frames.is_single() {
        true => format!("{}: render failed", out.display()),
        false => format!("{}: frame {number}: render failed", out.display()),
    }
}

/// Whether frame `number` is rendered (`Some`, with its claim where placeholders are
/// on), or kept or left to another worker (`None`: told, recorded and counted).
fn decide(
    job: &Job,
    files: &ModelFiles,
    number: u32,
    out: &Path,
    outcome: &mut Outcome,
) -> anyhow::Result<Option<Option<Claim>>> {
    let skip = match claim::decide(out, job.policy)? {
        Ok(claim) => {
            if claim.as_ref().is_some_and(|c| c.taken_over) {
                job.progress.println(&format!(
                    "{}: a placeholder that a stopped run left; rendering the frame",
                    out.display()
                ));
            }
            return Ok(Some(claim));
        }
        Err(skip) => skip,
    };
    let mut entry = job.entry(files, number, Status::Claimed);
    let why = match skip {
        Skip::Done => {
            entry.status = Status::Skipped;
            // Hashed for the manifest only: a kept 2048² frame is megabytes to read.
            if job.manifest.is_some() {
                let bytes = std::fs::read(out).with_context(|| format!("{}", out.display()))?;
                entry.sha256 = Some(sha256(&bytes));
            }
            outcome.kept.push(number);
            "already rendered"
        }
        Skip::Claimed => {
            outcome.claimed.push(number);
            "claimed by another worker"
        }
    };
    println!("Skipped: '{}' ({why})", out.display());
    job.progress.next();
    job.record(entry, out)?;
    Ok(None)
}

/// A frame read back and converted, for the writer to encode.
struct ReadFrame {
    rgb: image::RgbImage,
    stats: FrameStats,
}

/// Encodes frame `number` and writes its image (and stats) as one unit, then says so
/// and records it.
fn write_frame(
    job: &Job,
    files: &ModelFiles,
    number: u32,
    frame: &ReadFrame,
    out: &Path,
) -> anyhow::Result<()> {
    let png = png_bytes(&frame.rgb)?;
    if job.frames.is_single() {
        job.progress.next();
    }
    let stats = match &files.stats {
        Some(path) => Some((
            job.frames.path(path, number),
            serde_json::to_string_pretty(&frame.stats.to_json()).context("stats JSON")?,
        )),
        None => None,
    };
    // A frame's image and stats are one result: both are written, or neither.
    let mut written: Vec<(&Path, &[u8])> = vec![(out, &png)];
    if let Some((path, json)) = &stats {
        written.push((path, json.as_bytes()));
    }
    write_all_atomic(&written)?;
    if job.saved_lines {
        for (path, _) in &written {
            println!("Saved: '{}'", path.display());
        }
    }
    let mut entry = job.entry(files, number, Status::Rendered);
    entry.sha256 = job.manifest.map(|_| sha256(&png));
    entry.ms = Some(frame.stats.frame_ms);
    job.record(entry, out)
}
