//! Render manifests: what a `render --manifest` run wrote, frame by frame, with what
//! made it (the inkgraph version, the look's and the models' SHA-256, size, fps and the
//! other settings that decide the images), so that a farm's chunks can be merged into
//! one record of the job (`inkgraph manifest merge`) and every file checked against it
//! later (`inkgraph manifest verify`).
//!
//! Paths in a manifest are relative to the manifest's folder where the file lies under
//! it, else absolute: a job folder can be moved or mounted elsewhere whole.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};

use super::output::write_atomic;

/// The manifest format this inkgraph writes and reads.
const FORMAT: u32 = 1;

/// One run's (or a merged job's) record.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    /// The format version, [`FORMAT`].
    pub format: u32,
    /// The inkgraph version that rendered it.
    pub inkgraph: String,
    /// The graph file.
    pub look: Source,
    /// The model files, in the order rendered.
    pub models: Vec<Source>,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Frames a second: frame F is at (F − 1) / fps seconds after `--time`.
    pub fps: f32,
    /// The other options that decide the images, as typed (`--turn 360`, `--set …`):
    /// chunks of one job have the same.
    pub settings: Vec<String>,
    /// The frames, by model and number.
    pub frames: Vec<FrameEntry>,
}

/// An input file and its contents' SHA-256 (none for the embedded look or scene).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    /// The path as given on the command line.
    pub path: String,
    /// Lowercase hex.
    pub sha256: Option<String>,
}

/// What happened to one frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Rendered and written by this run.
    Rendered,
    /// Its file was there already (`--no-overwrite`), a PNG: kept.
    Skipped,
    /// Another worker held its placeholder (`--placeholders`).
    Claimed,
    /// Its render or its write failed (`--keep-going`).
    Failed,
}

impl Status {
    /// The name the manifest gives it.
    fn name(self) -> &'static str {
        match self {
            Status::Rendered => "rendered",
            Status::Skipped => "skipped",
            Status::Claimed => "claimed",
            Status::Failed => "failed",
        }
    }
}

/// One frame of one model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FrameEntry {
    /// The model's path, as in [`Manifest::models`].
    pub model: String,
    /// The frame number.
    pub frame: u32,
    /// Its time in seconds (in the clip, where one plays).
    pub t: f32,
    /// Its image file.
    pub path: String,
    /// The image file's SHA-256, where it is on disk.
    pub sha256: Option<String>,
    /// The GPU frame's time in milliseconds, where this run rendered it.
    pub ms: Option<f64>,
    /// What happened.
    pub status: Status,
    /// Why it failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// Lowercase hex SHA-256 of `bytes`.
pub fn sha256(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `path` as a manifest in `folder` writes it: relative where it lies under the folder.
fn relative(path: &Path, folder: &Path) -> String {
    let (Ok(path), Ok(folder)) = (std::path::absolute(path), std::path::absolute(folder)) else {
        return path.display().to_string();
    };
    match path.strip_prefix(&folder) {
        Ok(inside) => inside.display().to_string(),
        Err(_) => path.display().to_string(),
    }
}

/// The folder a manifest at `path` is in.
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A manifest a render keeps on disk as it goes: rewritten atomically at most once a
/// second (a 14,400-frame job would otherwise write its growing record 14,400 times)
/// and when the run ends, however it ends. A killed run leaves the record of what it
/// had finished a second before; the frames it wrote after are on disk, and a re-run
/// with `--no-overwrite` records them as kept.
pub struct ManifestLog {
    path: PathBuf,
    /// The record, and when it was last written (`None`: a save is due).
    state: Mutex<(Manifest, Option<Instant>)>,
}

/// How often a run's manifest is rewritten at most.
const SAVE_EVERY: Duration = Duration::from_secs(1);

impl ManifestLog {
    /// A manifest with no frames yet, written at once (a bad path fails before any
    /// render).
    pub fn create(path: &Path, manifest: Manifest) -> anyhow::Result<ManifestLog> {
        let log = ManifestLog {
            path: path.to_path_buf(),
            state: Mutex::new((manifest, None)),
        };
        log.save(true)?;
        Ok(log)
    }

    /// Records a frame (its image at `image`), saving when a second has passed.
    pub fn record(&self, mut entry: FrameEntry, image: &Path) -> anyhow::Result<()> {
        entry.path = relative(image, &folder_of(&self.path));
        {
            let mut state = self.state.lock().expect("no writer panics holding it");
            state.0.frames.push(entry);
            state.1 = state.1.filter(|saved| saved.elapsed() < SAVE_EVERY);
        }
        self.save(false)
    }

    /// Writes what was recorded since the last save.
    pub fn flush(&self) -> anyhow::Result<()> {
        self.save(true)
    }

    /// Writes the record if it changed (`force`) or a second has passed; under the
    /// lock, so that two threads' saves cannot land out of order.
    fn save(&self, force: bool) -> anyhow::Result<()> {
        let mut state = self.state.lock().expect("no writer panics holding it");
        let (manifest, saved) = &mut *state;
        if saved.is_some() && !force {
            return Ok(());
        }
        manifest
            .frames
            .sort_by(|a, b| (&a.model, a.frame).cmp(&(&b.model, b.frame)));
        let json = serde_json::to_string_pretty(&*manifest).context("manifest JSON")?;
        write_atomic(&self.path, json.as_bytes())?;
        *saved = Some(Instant::now());
        Ok(())
    }
}

impl Drop for ManifestLog {
    /// A run that ends on an error still leaves its record; an error writing it then is
    /// not worth a second message over the first.
    fn drop(&mut self) {
        let _ = self.save(true);
    }
}

/// `inkgraph manifest`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  inkgraph manifest merge job/manifest_1.json job/manifest_2.json -o job/manifest.json\n  inkgraph manifest verify job/manifest.json"
)]
pub struct ManifestArgs {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Merge the manifests of a job's chunks into one: the same look, models, size and
    /// settings, each frame once (a frame one chunk rendered and another found done is
    /// one frame; two different images of one frame are an error).
    Merge {
        /// The chunks' manifests.
        #[arg(required = true)]
        manifests: Vec<PathBuf>,
        /// The merged manifest.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Check every frame's file against the manifest (present, same SHA-256) and that
    /// none failed or was left to another worker; exit status 1 when any does not hold.
    Verify {
        /// The manifest.
        manifest: PathBuf,
    },
}

/// Runs `inkgraph manifest merge` or `verify`.
pub fn run(args: ManifestArgs) -> anyhow::Result<ExitCode> {
    match args.action {
        Action::Merge { manifests, out } => merge(&manifests, &out),
        Action::Verify { manifest } => verify(&manifest),
    }
}

/// Reads a manifest, naming the file in every error.
pub fn read(path: &Path) -> anyhow::Result<Manifest> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the manifest", path.display()))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: not an inkgraph manifest (line {}, column {}: {e})",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    if manifest.format != FORMAT {
        bail!(
            "{}: manifest format {}; this inkgraph reads format {FORMAT}",
            path.display(),
            manifest.format
        );
    }
    Ok(manifest)
}

/// Whether an entry's file is on disk, known by its hash.
fn on_disk(entry: &FrameEntry) -> bool {
    matches!(entry.status, Status::Rendered | Status::Skipped) && entry.sha256.is_some()
}

/// Which of two entries for one frame the merged manifest keeps: one on disk over one
/// that is not, a render over a skip (it has its time), else the first.
fn better(kept: &FrameEntry, other: &FrameEntry) -> bool {
    let rank = |e: &FrameEntry| match (on_disk(e), e.status) {
        (true, Status::Rendered) => 3,
        (true, _) => 2,
        (false, Status::Claimed) => 1,
        _ => 0,
    };
    rank(other) > rank(kept)
}

fn merge(inputs: &[PathBuf], out: &Path) -> anyhow::Result<ExitCode> {
    let out_folder = folder_of(out);
    let mut merged: Option<(Manifest, &Path)> = None;
    let mut frames: std::collections::BTreeMap<(String, u32), (FrameEntry, &Path)> =
        Default::default();
    for input in inputs {
        let manifest = read(input)?;
        let folder = folder_of(input);
        match &mut merged {
            None => merged = Some((manifest.clone(), input)),
            Some((first, first_path)) => {
                same_job(first, first_path, &manifest, input)?;
                for model in &manifest.models {
                    if !first.models.iter().any(|m| m.path == model.path) {
                        first.models.push(model.clone());
                    }
                }
            }
        }
        for mut entry in manifest.frames {
            entry.path = relative(&folder.join(&entry.path), &out_folder);
            let key = (entry.model.clone(), entry.frame);
            match frames.get(&key) {
                Some((kept, from)) => {
                    if on_disk(kept) && on_disk(&entry) && kept.sha256 != entry.sha256 {
                        bail!(
                            "frame {} of {}: {} and {} hold different images of it ({} and {})",
                            entry.frame,
                            entry.model,
                            from.display(),
                            input.display(),
                            kept.path,
                            entry.path
                        );
                    }
                    if better(kept, &entry) {
                        frames.insert(key, (entry, input));
                    }
                }
                None => {
                    frames.insert(key, (entry, input));
                }
            }
        }
    }
    let (mut manifest, _) = merged.expect("clap requires one manifest at least");
    manifest.frames = frames.into_values().map(|(entry, _)| entry).collect();
    let missing: Vec<String> = manifest
        .frames
        .iter()
        .filter(|e| !on_disk(e))
        .map(|e| format!("{} ({})", e.frame, e.status.name()))
        .collect();
    let json = serde_json::to_string_pretty(&manifest).context("manifest JSON")?;
    write_atomic(out, json.as_bytes())?;
    println!(
        "{}: {} frames from {} manifests, {} on disk{}",
        out.display(),
        manifest.frames.len(),
        inputs.len(),
        manifest.frames.len() - missing.len(),
        match missing.is_empty() {
            true => String::new(),
            false => format!("; not rendered: {}", missing.join(", ")),
        }
    );
    Ok(ExitCode::SUCCESS)
}

/// Fails unless `other` records the job `first` does: the same look, size, fps and
/// settings, and any model both name with the same hash.
fn same_job(first: &Manifest, at: &Path, other: &Manifest, other_at: &Path) -> anyhow::Result<()> {
    let differ = |what: &str, a: String, b: String| {
        anyhow::anyhow!(
            "{} and {} are not chunks of one job: their {what} differ ({a} and {b})",
            at.display(),
            other_at.display()
        )
    };
    if first.look.sha256 != other.look.sha256 {
        return Err(differ(
            "looks",
            first.look.path.clone(),
            other.look.path.clone(),
        ));
    }
    if (first.width, first.height) != (other.width, other.height) {
        return Err(differ(
            "sizes",
            format!("{}x{}", first.width, first.height),
            format!("{}x{}", other.width, other.height),
        ));
    }
    if first.fps != other.fps || first.settings != other.settings {
        return Err(differ(
            "settings",
            format!("{} fps {}", first.fps, first.settings.join(" ")),
            format!("{} fps {}", other.fps, other.settings.join(" ")),
        ));
    }
    for model in &other.models {
        if let Some(mine) = first.models.iter().find(|m| m.path == model.path) {
            if mine.sha256 != model.sha256 {
                return Err(differ(
                    &format!("models at {}", model.path),
                    mine.sha256.clone().unwrap_or_default(),
                    model.sha256.clone().unwrap_or_default(),
                ));
            }
        }
    }
    Ok(())
}

fn verify(path: &Path) -> anyhow::Result<ExitCode> {
    let manifest = read(path)?;
    let folder = folder_of(path);
    let mut problems = Vec::new();
    for entry in &manifest.frames {
        let file = folder.join(&entry.path);
        let problem = match (entry.status, &entry.sha256) {
            (Status::Failed | Status::Claimed, _) | (_, None) => Some(format!(
                "not rendered ({}{})",
                entry.status.name(),
                entry
                    .error
                    .as_deref()
                    .map(|e| format!(": {e}"))
                    .unwrap_or_default()
            )),
            (_, Some(expected)) => match std::fs::read(&file) {
                Ok(bytes) if sha256(&bytes) == *expected => None,
                Ok(_) => Some("changed since: its SHA-256 is not the manifest's".to_string()),
                Err(e) => Some(format!("cannot be read: {e}")),
            },
        };
        if let Some(problem) = problem {
            problems.push(format!(
                "{}: frame {} of {}: {}",
                file.display(),
                entry.frame,
                entry.model,
                problem
            ));
        }
    }
    if problems.is_empty() {
        println!(
            "ok: {} frames match {}",
            manifest.frames.len(),
            path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    for problem in &problems {
        eprintln!("{problem}");
    }
    eprintln!(
        "{} of {} frames do not match {}",
        problems.len(),
        manifest.frames.len(),
        path.display()
    );
    Ok(ExitCode::FAILURE)
}
