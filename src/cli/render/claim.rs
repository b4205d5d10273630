//! Which frames of a shared folder this run renders: `--no-overwrite` keeps a frame
//! whose file is already a PNG, `--placeholders` claims a frame before rendering it so
//! that several workers on one folder never render the same frame twice, as Blender's
//! placeholders do.
//!
//! A claim is an empty file at the frame's path, created atomically (a locked temporary
//! file hard-linked into place, which fails when anything is there) and held under an
//! exclusive `flock` while the frame renders. The lock is what makes a placeholder
//! live: the kernel releases it when its worker dies (a kill, a lost node), so an empty
//! file nobody holds is one a stopped worker left, and the next run takes it over and
//! renders the frame. An empty file never decodes as a PNG, so `--no-overwrite` alone
//! also renders it again. A claim that is dropped before its frame is written (a failed
//! render, a signal) removes its placeholder.

use std::fs::File;
use std::path::{Path, PathBuf};

use anyhow::Context;

/// What a run does with frames whose file exists.
#[derive(Clone, Copy, Debug, Default)]
pub struct Policy {
    /// Skip a frame whose file exists and decodes as a PNG.
    pub no_overwrite: bool,
    /// Claim each frame first; skip one another live worker has claimed.
    pub placeholders: bool,
}

/// Why a frame is not rendered by this run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Skip {
    /// Its file exists and decodes as a PNG.
    Done,
    /// Another worker holds its placeholder.
    Claimed,
}

/// A placeholder this run holds until its frame is written.
pub struct Claim {
    path: PathBuf,
    /// The placeholder, locked.
    file: File,
    /// Whether it took over a placeholder that a stopped worker left.
    pub taken_over: bool,
    written: bool,
}

impl Claim {
    /// The frame's file replaced the placeholder: nothing to remove.
    pub fn written(mut self) {
        self.written = true;
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        // Only our own placeholder goes: the file at the path is still the one we lock.
        if !self.written && same_file(&self.path, &self.file) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// What the run does with frame file `path` under `policy`: `Ok(Err(skip))` to skip
/// it, `Ok(Ok(claim))` to render it (holding the claim when placeholders are on).
pub fn decide(path: &Path, policy: Policy) -> anyhow::Result<Result<Option<Claim>, Skip>> {
    if (policy.no_overwrite || policy.placeholders) && is_png(path) {
        return Ok(Err(Skip::Done));
    }
    if !policy.placeholders {
        return Ok(Ok(None));
    }
    claim(path)
}

/// Whether `path` is a regular file (or a link to one) that decodes as a PNG.
pub fn is_png(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|meta| meta.is_file())
        && image::ImageReader::open(path)
            .map(|mut reader| {
                reader.set_format(image::ImageFormat::Png);
                reader.decode().is_ok()
            })
            .unwrap_or(false)
}

/// Claims `path`: creates its placeholder, or takes over one nobody holds.
#[cfg(unix)]
fn claim(path: &Path) -> anyhow::Result<Result<Option<Claim>, Skip>> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let fail = |what: &str| format!("{}: {what}", path.display());
    let temp = inkgraph::atomic::temp_in(folder).with_context(|| fail("cannot claim the frame"))?;
    // A new file nobody else has open: its lock is free.
    if !lock(temp.as_file()).with_context(|| fail("cannot lock the placeholder"))? {
        anyhow::bail!(fail("cannot lock the placeholder"));
    }
    match std::fs::hard_link(temp.path(), path) {
        Ok(()) => {
            let (file, _temp_name_removed_on_drop) = temp.into_parts();
            Ok(Ok(Some(Claim {
                path: path.to_path_buf(),
                file,
                taken_over: false,
                written: false,
            })))
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => take_over(path),
        Err(e) => Err(e).with_context(|| fail("cannot create the placeholder")),
    }
}

/// The file at `path` is there already: a live worker's placeholder (skip), a stopped
/// worker's (take it), or a frame finished meanwhile (skip).
#[cfg(unix)]
fn take_over(path: &Path) -> anyhow::Result<Result<Option<Claim>, Skip>> {
    let file = match File::open(path) {
        Ok(file) => file,
        // Replaced or removed between the two calls: another worker is on it.
        Err(_) => return Ok(Err(Skip::Claimed)),
    };
    if !lock(&file).with_context(|| format!("{}: cannot lock the placeholder", path.display()))? {
        return Ok(Err(Skip::Claimed));
    }
    // Locked: unless its worker replaced it by the frame before we got the lock, this
    // is a placeholder (or a broken file) that nobody is rendering.
    if !same_file(path, &file) {
        return Ok(Err(match is_png(path) {
            true => Skip::Done,
            false => Skip::Claimed,
        }));
    }
    if is_png(path) {
        return Ok(Err(Skip::Done));
    }
    Ok(Ok(Some(Claim {
        path: path.to_path_buf(),
        file,
        taken_over: true,
        written: false,
    })))
}

/// Tries to take `file`'s exclusive lock without waiting: whether it was free.
#[cfg(unix)]
fn lock(file: &File) -> std::io::Result<bool> {
    use rustix::fs::{flock, FlockOperation};
    match flock(file, FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(true),
        Err(rustix::io::Errno::WOULDBLOCK) => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// Whether `path` still names the file `file` has open.
#[cfg(unix)]
fn same_file(path: &Path, file: &File) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(path), file.metadata()) {
        (Ok(here), Ok(held)) => here.dev() == held.dev() && here.ino() == held.ino(),
        _ => false,
    }
}

/// Placeholders need `flock` and hard links: refused elsewhere.
#[cfg(not(unix))]
fn claim(path: &Path) -> anyhow::Result<Result<Option<Claim>, Skip>> {
    anyhow::bail!(
        "{}: --placeholders needs a Unix system (flock); use --no-overwrite",
        path.display()
    )
}

#[cfg(not(unix))]
fn same_file(_path: &Path, _file: &File) -> bool {
    false
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    const CLAIM: Policy = Policy {
        no_overwrite: true,
        placeholders: true,
    };

    #[test]
    fn a_live_placeholder_is_skipped_and_a_dead_ones_frame_is_taken_over() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("f_0001.png");
        let first = decide(&path, CLAIM).unwrap().unwrap().expect("claimed");
        assert_eq!(
            std::fs::metadata(&path).unwrap().len(),
            0,
            "an empty placeholder"
        );
        assert_eq!(decide(&path, CLAIM).unwrap().err(), Some(Skip::Claimed));
        // A worker that dies leaves its placeholder, unlocked: drop the lock alone.
        let Claim { file, .. } = &first;
        rustix::fs::flock(file, rustix::fs::FlockOperation::Unlock).unwrap();
        let second = decide(&path, CLAIM).unwrap().unwrap().expect("taken over");
        assert!(second.taken_over);
        // A dead worker's claim never drops: its Drop would remove the placeholder that
        // is now the second claim's.
        std::mem::forget(first);
        // Dropped unwritten (a failed render), the claim removes its placeholder.
        drop(second);
        assert!(!path.exists());
        let left = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(left, 0, "no temporary file remains");
    }

    #[test]
    fn no_overwrite_keeps_a_png_and_renders_an_empty_or_broken_file_again() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("f.png");
        let no_overwrite = Policy {
            no_overwrite: true,
            placeholders: false,
        };
        std::fs::write(&path, b"").unwrap();
        assert!(decide(&path, no_overwrite).unwrap().is_ok());
        std::fs::write(&path, b"\x89PNG\r\n\x1a\n truncated").unwrap();
        assert!(decide(&path, no_overwrite).unwrap().is_ok());
        image::RgbImage::new(2, 2).save(&path).unwrap();
        assert_eq!(decide(&path, no_overwrite).unwrap().err(), Some(Skip::Done));
        assert_eq!(decide(&path, CLAIM).unwrap().err(), Some(Skip::Done));
        assert!(decide(&path, Policy::default()).unwrap().is_ok());
    }
}
