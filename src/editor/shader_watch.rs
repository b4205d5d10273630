//! Shader hot reload: the watched shaders folder, polled a few times a second, and the
//! last reload's error. Separate from the app because it is a small state machine of
//! its own (look, compare, read, wait for the worker's verdict) that the rest of the
//! editor only asks two things of: "anything to send?" and "what to say about it?".

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use crate::runtime::ShaderOverrides;

/// How often the watched shaders folder is looked at.
pub(super) const SHADER_POLL: Duration = Duration::from_millis(400);

/// What a shaders folder's files looked like at one look (path, length, modification
/// time).
type Stamp = Vec<(PathBuf, u64, Option<SystemTime>)>;

/// A shaders folder and what its files looked like at the last look, polled a few times
/// a second: a change reloads every shader.
struct Watched {
    dir: PathBuf,
    stamp: Stamp,
    last_look: Instant,
    /// Reloads sent to the worker (the first, at start, is not announced).
    sent: u32,
}

/// Hot reload: the watched folder (when it is on) and the last reload's error.
pub(super) struct ShaderWatch {
    /// The watched shaders folder, when hot reload is on.
    watched: Option<Watched>,
    /// The last shader reload's error (file:line and message), shown until fixed.
    pub(super) error: Option<String>,
}

impl ShaderWatch {
    /// Watches `dir`, or nothing (the embedded shaders only) when it is `None`.
    pub(super) fn new(dir: Option<PathBuf>) -> ShaderWatch {
        ShaderWatch {
            watched: dir.map(|dir| Watched {
                dir,
                stamp: Vec::new(),
                last_look: Instant::now(),
                sent: 0,
            }),
            error: None,
        }
    }

    /// Looks at the folder now; when any file changed since the last look, reads all
    /// its WGSL for the worker (a folder that cannot be read sets the error instead).
    pub(super) fn look(&mut self) -> Option<ShaderOverrides> {
        let watch = self.watched.as_mut()?;
        watch.last_look = Instant::now();
        let stamp = stamp(&watch.dir);
        if stamp == watch.stamp {
            return None;
        }
        watch.stamp = stamp;
        match ShaderOverrides::read_dir(&watch.dir) {
            Ok(overrides) => {
                watch.sent += 1;
                Some(overrides)
            }
            Err(e) => {
                self.error = Some(format!("{}: {e}", watch.dir.display()));
                None
            }
        }
    }

    /// Once a frame: looks at the folder when [`SHADER_POLL`] has passed since the last
    /// look, and asks `ctx` for the frame that looks next.
    pub(super) fn poll(&mut self, ctx: &egui::Context) -> Option<ShaderOverrides> {
        let due = self.watched.as_ref()?.last_look.elapsed() >= SHADER_POLL;
        let overrides = if due { self.look() } else { None };
        ctx.request_repaint_after(SHADER_POLL);
        overrides
    }

    /// The worker's verdict on the shaders sent: `Ok(changed)` when the folder's shaders
    /// are the running ones now (swapped in, or already running after a refused edit was
    /// undone), else the error. Returns whether to announce the reload.
    pub(super) fn verdict(&mut self, outcome: Result<bool, String>) -> bool {
        match outcome {
            Ok(changed) => {
                let was_broken = self.error.take().is_some();
                let first = self.watched.as_ref().is_some_and(|w| w.sent == 1);
                was_broken || (changed && !first)
            }
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }
}

/// Every file below `dir` with its length and modification time, sorted.
fn stamp(dir: &Path) -> Stamp {
    let mut stamp = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).into_iter().flatten().flatten() {
            let path = entry.path();
            match entry.metadata() {
                Ok(m) if m.is_dir() => folders.push(path),
                Ok(m) => stamp.push((path, m.len(), m.modified().ok())),
                Err(_) => {}
            }
        }
    }
    stamp.sort();
    stamp
}
