//! Atomic file output: write to a temporary file beside the target, then rename, so a
//! failed run leaves no file and never clobbers an existing one.
//!
//! What inkgraph writes is a regular file, with the permissions a new file gets (0666
//! less the umask), or, replacing a file, that file's permissions less any a new file
//! would not get: never more open than the umask allows. A symbolic link to a regular
//! file is followed: the file it points at is replaced (its folder holds the temporary
//! file) and the link stays. Anything else at the path (a folder, a device such as
//! `/dev/full`, a FIFO, a socket, a link to one of them or to nothing) is refused before
//! anything is written. A dangling link is refused as GNU `cp` refuses it: in a shared
//! folder it is how someone else would choose where our file is created.
//!
//! Temporary files are named `.inkgraph-<host>-<pid>-<random>.tmp`, so the run that
//! finds one of them left by a killed run (SIGKILL gives no chance to remove it) knows
//! whether its process is gone: see [`remove_stale_temps`].

use std::collections::BTreeSet;
use std::fs::Metadata;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use inkgraph::atomic::{host, narrowed, temp_in, TEMP_PREFIX, TEMP_SUFFIX};
use inkgraph::untrusted::kind_name;

/// The folder `path` goes into ("." for a bare file name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// An I/O error as a user reads it: the reason only, without the temporary file's name
/// (`at path ".../.inkgraph-Q6e7kz.tmp"`, an internal detail) or the "(os error N)" code.
fn reason(error: &std::io::Error) -> String {
    let mut text = error.to_string();
    if let Some(at) = text.find(" at path ") {
        text.truncate(at);
    }
    if let Some(at) = text.rfind(" (os error ") {
        text.truncate(at);
    }
    text
}

/// The file a write to `path` replaces or creates, and its metadata when it exists:
/// `path` itself, or the regular file a symbolic link at `path` points to. Errors name
/// `path` and say what is there instead of a regular file.
fn destination(path: &Path) -> anyhow::Result<(PathBuf, Option<Metadata>)> {
    let refuse = |what: String| -> anyhow::Result<(PathBuf, Option<Metadata>)> {
        bail!(
            "{}: {what}; inkgraph writes only regular files (or through a link to one)",
            path.display()
        )
    };
    let here = match std::fs::symlink_metadata(path) {
        Ok(meta) => meta,
        // Nothing there, or no folder to hold it: the folder check says which.
        Err(e)
            if matches!(
                e.kind(),
                std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
            ) =>
        {
            return Ok((path.into(), None))
        }
        Err(e) => bail!("{}: cannot write there: {}", path.display(), reason(&e)),
    };
    if here.is_file() {
        return Ok((path.into(), Some(here)));
    }
    if here.is_dir() {
        bail!(
            "{}: is a folder; give a file name such as {}",
            path.display(),
            path.join("render.png").display()
        );
    }
    if !here.file_type().is_symlink() {
        return refuse(format!("is {}", kind_name(here.file_type())));
    }
    let link = std::fs::read_link(path)
        .map(|l| l.display().to_string())
        .unwrap_or_default();
    let target = match std::fs::canonicalize(path) {
        Ok(target) => target,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return refuse(format!(
                "is a symbolic link to {link}, which does not exist"
            ))
        }
        Err(e) => return refuse(format!("is a symbolic link to {link}: {}", reason(&e))),
    };
    match std::fs::metadata(&target) {
        Ok(meta) if meta.is_file() => Ok((target, Some(meta))),
        Ok(meta) => refuse(format!(
            "is a symbolic link to {link}, {}",
            kind_name(meta.file_type())
        )),
        Err(e) => refuse(format!("is a symbolic link to {link}: {}", reason(&e))),
    }
}

/// Checks that a file can be created beside `path` (its folder exists, is a folder and
/// is writable) and that what is at `path` is a regular file or nothing, so a bad `-o`
/// fails before a long render rather than after it.
pub fn check_writable(path: &Path) -> anyhow::Result<()> {
    writable_folders(&[path]).map(drop)
}

/// [`check_writable`] for each of `paths`, and then [`remove_stale_temps`] in the
/// folders they go into: what a render does before it starts.
pub fn prepare_outputs(paths: &[&Path]) -> anyhow::Result<()> {
    for folder in writable_folders(paths)? {
        remove_stale_temps(&folder);
    }
    Ok(())
}

/// [`check_writable`] for each of `paths`, trying each folder once; the folders the
/// files go into (where links point, for links).
fn writable_folders(paths: &[&Path]) -> anyhow::Result<BTreeSet<PathBuf>> {
    let mut folders = BTreeSet::new();
    for path in paths {
        let (target, _) = destination(path)?;
        let dir = folder_of(&target);
        if folders.contains(dir) {
            continue;
        }
        match std::fs::metadata(dir) {
            Ok(meta) if meta.is_dir() => {}
            Ok(_) => bail!(
                "{}: cannot write there: {} is not a folder",
                path.display(),
                dir.display()
            ),
            Err(_) => bail!(
                "{}: cannot write there: the folder {} does not exist",
                path.display(),
                dir.display()
            ),
        }
        temp_in(dir).map_err(|e| {
            anyhow::anyhow!(
                "{}: cannot create a file in {}: {}",
                path.display(),
                dir.display(),
                reason(&e)
            )
        })?;
        folders.insert(dir.to_path_buf());
    }
    Ok(folders)
}

/// The pid in the name of a temporary file that a run on this host made, or `None`
/// for any other name.
fn temp_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(TEMP_PREFIX)?.strip_suffix(TEMP_SUFFIX)?;
    let (host_and_pid, _random) = rest.rsplit_once('-')?;
    let (host_name, pid) = host_and_pid.rsplit_once('-')?;
    if host_name != host() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Whether process `pid` exists on this host (also when it is another user's, which
/// `kill(pid, 0)` answers with EPERM). Where that cannot be asked, every process is
/// taken to be alive, so nothing is removed.
fn is_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Some(pid) = i32::try_from(pid)
            .ok()
            .and_then(rustix::process::Pid::from_raw)
        else {
            return true;
        };
        rustix::process::test_kill_process(pid) != Err(rustix::io::Errno::SRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// Whether this process's user owns the file: another user's temporary files are
/// theirs to clean up, even where the folder would let us remove them.
fn is_ours(meta: &Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        meta.uid() == rustix::process::geteuid().as_raw()
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        false
    }
}

/// Removes from `folder` the temporary files that runs on this host left when they
/// were killed (SIGKILL, a power cut): regular files named for this host, owned by this
/// user, whose process no longer exists. Live runs' files, other hosts' and other
/// users' are left alone, and so is whatever cannot be read or removed: this is a
/// courtesy, not a condition of the render.
fn remove_stale_temps(folder: &Path) {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temp_pid) else {
            continue;
        };
        let stale = std::fs::symlink_metadata(entry.path())
            .is_ok_and(|meta| meta.is_file() && is_ours(&meta) && !is_alive(pid));
        if stale {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Writes `bytes` to `path` atomically. Errors name `path` and its folder, never the
/// temporary file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_all_atomic(&[(path, bytes)])
}

/// Writes several files as one unit: every file goes to a temporary file beside its
/// target first, and only when all of them are written and synced are they renamed into
/// place. So a failure on any one (a missing folder for `--stats-json`, a full disk)
/// leaves every target as it was. Renames themselves happen in the given order; a
/// rename failing after another succeeded is the only case that leaves a mix.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> anyhow::Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        staged.push((*path, stage(path, bytes)?));
    }
    for (path, (target, temp)) in staged {
        temp.persist(&target).map_err(|e| {
            anyhow::anyhow!(
                "{}: cannot replace the file: {}",
                path.display(),
                reason(&e.error)
            )
        })?;
    }
    Ok(())
}

/// A temporary file holding `bytes`, synced, with the permissions the final file
/// should have, in the folder of the file it will replace (`path`, or the file a link
/// at `path` points to), which is returned with it.
fn stage(path: &Path, bytes: &[u8]) -> anyhow::Result<(PathBuf, tempfile::NamedTempFile)> {
    let (target, existing) = destination(path)?;
    let dir = folder_of(&target);
    let fail = |what: &str, e: &std::io::Error| {
        anyhow::anyhow!("{}: {what}: {}", path.display(), reason(e))
    };
    let mut temp = temp_in(dir)
        .map_err(|e| fail(&format!("cannot create a file in {}", dir.display()), &e))?;
    temp.write_all(bytes)
        .map_err(|e| fail("write failed", &e))?;
    // The temporary file already has a new file's permissions; a file it replaces keeps
    // its own, as far as a new file would have them.
    if let Some(existing) = existing {
        let new = temp
            .as_file()
            .metadata()
            .map_err(|e| fail("cannot read permissions", &e))?
            .permissions();
        temp.as_file()
            .set_permissions(narrowed(existing.permissions(), new))
            .map_err(|e| fail("cannot set permissions", &e))?;
    }
    temp.as_file()
        .sync_all()
        .map_err(|e| fail("write failed", &e))?;
    Ok((target, temp))
}

/// Encodes an image as PNG in memory.
pub fn png_bytes(image: &image::RgbImage) -> anyhow::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .context("PNG encoding failed")?;
    Ok(bytes)
}

/// The integration tests' folder helpers, included by path so the two cannot drift.
#[cfg(test)]
#[path = "../../tests/common/files.rs"]
#[allow(dead_code)]
mod test_files;

#[cfg(test)]
mod tests {

    use super::write_all_atomic;

    use super::test_files::names_in;

    /// Guards the two phases of `write_all_atomic` (issue 36): renaming each file as
    /// soon as it is staged passes every test that fails before the first file is staged;
    /// here the second file cannot be staged, so with that mutant `a.png` reads "new".
    #[test]
    fn a_file_that_cannot_be_staged_leaves_the_files_before_it_as_they_were() {
        let dir = tempfile::tempdir().expect("tempdir");
        let a = dir.path().join("a.png");
        std::fs::write(&a, "old").expect("write");
        let b = dir.path().join("missing/b.json");
        let error = write_all_atomic(&[(&a, b"new"), (&b, b"{}")])
            .expect_err("b.json's folder does not exist");
        assert!(error.to_string().contains("b.json"), "{error}");
        assert_eq!(std::fs::read_to_string(&a).expect("read"), "old");
        assert_eq!(names_in(dir.path()), ["a.png"], "no temporary file remains");
    }
}
