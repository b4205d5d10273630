//! Atomic file output: write to a temporary file beside the target, then rename, so a
//! failed run leaves no file and never clobbers an existing one.

use std::io::Write;
use std::path::Path;

use anyhow::Context;

/// Writes `bytes` to `path` atomically.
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
        temp.persist(path)
            .map_err(|e| e.error)
            .with_context(|| format!("{}: cannot replace the file", path.display()))?;
    }
    Ok(())
}

/// A temporary file beside `path` holding `bytes`, synced, with the permissions the
/// final file should have.
fn stage(path: &Path, bytes: &[u8]) -> anyhow::Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut temp = tempfile::Builder::new()
        .prefix(".inkgraph-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .with_context(|| {
            format!(
                "{}: cannot create a file in {}",
                path.display(),
                dir.display()
            )
        })?;
    temp.write_all(bytes)
        .with_context(|| format!("{}: write failed", path.display()))?;
    // Temporary files are created private (0600); the result should look like any file
    // the user writes: keep an existing file's permissions, else the usual 0644.
    let permissions = match std::fs::metadata(path) {
        Ok(meta) => meta.permissions(),
        Err(_) => default_permissions(),
    };
    temp.as_file()
        .set_permissions(permissions)
        .with_context(|| format!("{}: cannot set permissions", path.display()))?;
    temp.as_file()
        .sync_all()
        .with_context(|| format!("{}: write failed", path.display()))?;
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
