//! Atomic file output: write to a temporary file beside the target, then rename, so a
//! failed run leaves no file and never clobbers an existing one.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context};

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

/// Checks that a file can be created beside `path` (its folder exists, is a folder and
/// is writable), so a bad `-o` fails before a long render rather than after it.
pub fn check_writable(path: &Path) -> anyhow::Result<()> {
    let dir = folder_of(path);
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
    if path.is_dir() {
        bail!(
            "{}: is a folder; give a file name such as {}",
            path.display(),
            path.join("render.png").display()
        );
    }
    tempfile::Builder::new()
        .prefix(".inkgraph-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| {
            anyhow::anyhow!(
                "{}: cannot create a file in {}: {}",
                path.display(),
                dir.display(),
                reason(&e)
            )
        })?;
    Ok(())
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
    for (path, temp) in staged {
        temp.persist(path).map_err(|e| {
            anyhow::anyhow!(
                "{}: cannot replace the file: {}",
                path.display(),
                reason(&e.error)
            )
        })?;
    }
    Ok(())
}

/// A temporary file beside `path` holding `bytes`, synced, with the permissions the
/// final file should have.
fn stage(path: &Path, bytes: &[u8]) -> anyhow::Result<tempfile::NamedTempFile> {
    let dir = folder_of(path);
    let fail = |what: &str, e: &std::io::Error| {
        anyhow::anyhow!("{}: {what}: {}", path.display(), reason(e))
    };
    let mut temp = tempfile::Builder::new()
        .prefix(".inkgraph-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| fail(&format!("cannot create a file in {}", dir.display()), &e))?;
    temp.write_all(bytes)
        .map_err(|e| fail("write failed", &e))?;
    // Temporary files are created private (0600); the result should look like any file
    // the user writes: keep an existing file's permissions, else the usual 0644.
    let permissions = match std::fs::metadata(path) {
        Ok(meta) => meta.permissions(),
        Err(_) => default_permissions(),
    };
    temp.as_file()
        .set_permissions(permissions)
        .map_err(|e| fail("cannot set permissions", &e))?;
    temp.as_file()
        .sync_all()
        .map_err(|e| fail("write failed", &e))?;
    Ok(temp)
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

#[cfg(unix)]
fn default_permissions() -> std::fs::Permissions {
    use std::os::unix::fs::PermissionsExt;
    std::fs::Permissions::from_mode(0o644)
}

#[cfg(not(unix))]
fn default_permissions() -> std::fs::Permissions {
    tempfile::tempfile()
        .and_then(|f| f.metadata())
        .map(|m| m.permissions())
        .expect("a temporary file has permissions")
}
