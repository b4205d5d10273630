//! Opening the files a graph, a model or the command line names: every one is
//! untrusted input (a look or a model someone else made is what inkgraph exists to
//! render, and on a render farm one bad file must not take a node down or read what it
//! should not). Two guards, used by every reader in the crate:
//!
//! - [`read_file`] / [`open_file`]: only a regular file is read (a FIFO, a device or
//!   `/dev/stdin` could block forever or never end), opened without blocking so a FIFO
//!   swapped in after a check cannot hang the open either, and its size is known and
//!   checked against a cap before a byte is read.
//! - [`Confinement`]: a path a file names (a glTF buffer or image URI, an MTL or its
//!   texture, a graph's `Path` parameter) must resolve, after `..` and symlinks, inside
//!   the folder of the file that names it (or an allowed assets root), unless the user
//!   allows files outside it.
//!
//! The readers' errors are reasons without the path ("is a FIFO (named pipe), not a
//! file to read", "has 10.0 GiB, more than the 4.0 GiB allowed"): each caller names the
//! file its own way, with the file that named it.

use std::fs::File;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

use crate::units::byte_size;

/// What kind of thing other than a regular file `kind` is, for an error message.
pub fn kind_name(kind: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    if kind.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

/// Why an untrusted file was not read; the message is a reason without the path
/// (callers name the file their own way).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    /// Nothing is there.
    #[error("was not found")]
    NotFound,
    /// A FIFO, a device, a socket or a folder.
    #[error("is {0}, not a file to read")]
    NotAFile(&'static str),
    /// Larger than the reader's cap.
    #[error("has {}, more than the {} allowed for it", byte_size(*size), byte_size(*cap))]
    TooLarge {
        /// The file's size in bytes.
        size: u64,
        /// The cap in bytes.
        cap: u64,
    },
    /// Any other failure, as the OS says it.
    #[error("{0}")]
    Io(String),
}

/// Opens `path` for reading if it is a regular file of at most `cap` bytes, and
/// returns it with its size. On Unix the open does not block (`O_NONBLOCK`, which a
/// regular file ignores), and the type and size are read from the opened handle, so
/// what is checked is what is read.
pub fn open_file(path: &Path, cap: u64) -> Result<(File, u64), ReadError> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY);
    }
    // A folder opens on Unix and fails on Windows: either way it is refused below or
    // here with what it is.
    let file = options.open(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => ReadError::NotFound,
        _ => match std::fs::metadata(path) {
            Ok(meta) if !meta.is_file() => ReadError::NotAFile(kind_name(meta.file_type())),
            _ => ReadError::Io(format!("cannot be opened: {}", io_reason(&e))),
        },
    })?;
    let meta = file.metadata().map_err(unreadable)?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile(kind_name(meta.file_type())));
    }
    let size = meta.len();
    if size > cap {
        return Err(ReadError::TooLarge { size, cap });
    }
    Ok((file, size))
}

fn unreadable(e: std::io::Error) -> ReadError {
    ReadError::Io(format!("cannot be read: {}", io_reason(&e)))
}

/// The whole of the regular file `path`, at most `cap` bytes ([`open_file`]). A file
/// that grows while it is read is refused rather than read past its checked size.
pub fn read_file(path: &Path, cap: u64) -> Result<Vec<u8>, ReadError> {
    let (file, size) = open_file(path, cap)?;
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(size + 1)
        .read_to_end(&mut bytes)
        .map_err(unreadable)?;
    if bytes.len() as u64 > size {
        return Err(ReadError::Io(format!(
            "grew while it was read (from {})",
            byte_size(size)
        )));
    }
    Ok(bytes)
}

/// The first `length` bytes of the regular file `path` (a glTF buffer reads its
/// declared `byteLength`, whatever the file's size): `Ok((bytes, file_size))`, with
/// fewer bytes than asked when the file is shorter.
pub fn read_prefix(path: &Path, length: u64) -> Result<(Vec<u8>, u64), ReadError> {
    let (file, size) = open_file(path, u64::MAX)?;
    let wanted = length.min(size);
    let mut bytes = Vec::with_capacity(wanted as usize);
    file.take(wanted)
        .read_to_end(&mut bytes)
        .map_err(unreadable)?;
    Ok((bytes, size))
}

/// An I/O error as a user reads it: "No such file or directory", not "No such file or
/// directory (os error 2)"; the code says nothing the text does not.
pub fn io_reason(error: &std::io::Error) -> String {
    let text = error.to_string();
    match text.rfind(" (os error ") {
        Some(at) if text.ends_with(')') => text[..at].to_string(),
        _ => text,
    }
}

/// Where files named by other files may be: inside the naming file's folder (the
/// default, as the glTF spec resolves relative URIs), also inside an assets root, or
/// anywhere.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Confinement {
    /// Any path is allowed (`--allow-outside-assets`).
    outside_allowed: bool,
    /// A folder whose files are allowed wherever the naming file is
    /// (`--assets-root DIR`), canonical.
    root: Option<PathBuf>,
}

impl Confinement {
    /// Files named by a file stay inside its folder.
    pub fn confined() -> Self {
        Confinement::default()
    }

    /// Any path is allowed: the user's own files (the editor's file browser), or
    /// `--allow-outside-assets`.
    pub fn anywhere() -> Self {
        Confinement {
            outside_allowed: true,
            root: None,
        }
    }

    /// Files inside `root` are allowed too; `root` must be a folder.
    pub fn with_root(root: &Path) -> Result<Self, String> {
        let canonical = root
            .canonicalize()
            .map_err(|e| format!("assets root {}: {}", root.display(), io_reason(&e)))?;
        if !canonical.is_dir() {
            return Err(format!("assets root {} is not a folder", root.display()));
        }
        Ok(Confinement {
            outside_allowed: false,
            root: Some(canonical),
        })
    }

    /// Whether any path is allowed.
    pub fn allows_anywhere(&self) -> bool {
        self.outside_allowed
    }

    /// `written` (as a file names it: relative to `folder`, or absolute) as the path to
    /// open, refused when it leaves `folder` (and the assets root) once `..` and
    /// symlinks are resolved. `what` names the naming file's role for the message
    /// ("the model's folder", "the graph's folder"). A path that does not exist is
    /// returned as joined, for the opener to report as not found.
    pub fn resolve(&self, folder: &Path, written: &Path, what: &str) -> Result<PathBuf, String> {
        self.admit(folder, &folder.join(written), written, what)
    }

    /// [`Confinement::resolve`] for a path already joined to where it was looked up
    /// (an OBJ texture found beside its MTL, which must still lie in the model's
    /// folder); `written` is the path as the file names it, for the message.
    pub fn admit(
        &self,
        folder: &Path,
        joined: &Path,
        written: &Path,
        what: &str,
    ) -> Result<PathBuf, String> {
        let joined = joined.to_path_buf();
        if self.outside_allowed {
            return Ok(joined);
        }
        let hint = "pass --allow-outside-assets, or --assets-root DIR for a folder of shared files";
        let canonical = match joined.canonicalize() {
            Ok(c) => c,
            // Nothing there to read: only a path that climbs out is refused now.
            Err(_) => {
                let climbs = written
                    .components()
                    .any(|c| matches!(c, Component::ParentDir));
                if written.is_absolute() || climbs {
                    return Err(format!(
                        "'{}' is outside {what} {} ({hint})",
                        written.display(),
                        folder.display()
                    ));
                }
                return Ok(joined);
            }
        };
        let inside = |dir: &Path| {
            dir.canonicalize()
                .is_ok_and(|dir| canonical.starts_with(dir))
        };
        if inside(folder) || self.root.as_deref().is_some_and(inside) {
            return Ok(canonical);
        }
        Err(format!(
            "'{}' resolves to {}, outside {what} {} ({hint})",
            written.display(),
            canonical.display(),
            folder.display()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_within_the_cap_are_read() {
        let dir = tempfile::tempdir().expect("tempdir");
        let file = dir.path().join("a.bin");
        std::fs::write(&file, [7u8; 100]).expect("write");
        assert_eq!(read_file(&file, 100).expect("read"), vec![7u8; 100]);
        let big = read_file(&file, 99).expect_err("over the cap").to_string();
        assert!(
            big.contains("100 bytes") && big.contains("99 bytes"),
            "{big}"
        );
        let folder = read_file(dir.path(), 1 << 20).expect_err("a folder");
        assert_eq!(folder, ReadError::NotAFile("a folder"));
        let missing = read_file(&dir.path().join("none"), 1).expect_err("missing");
        assert_eq!(missing, ReadError::NotFound);
        let (prefix, size) = read_prefix(&file, 10).expect("prefix");
        assert_eq!((prefix.len(), size), (10, 100));
    }

    /// A FIFO is refused at once instead of blocking the open or the read (before the
    /// guard, `paper.texture` naming one hung `render` forever).
    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let dir = tempfile::tempdir().expect("tempdir");
        let fifo = dir.path().join("f");
        let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).expect("path");
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo");
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&fifo, &link).expect("symlink");
        for path in [&fifo, &link] {
            let e = read_file(path, 1 << 20).expect_err("a FIFO");
            assert_eq!(e, ReadError::NotAFile("a FIFO (named pipe)"));
        }
    }

    #[test]
    fn paths_that_leave_the_folder_are_refused_unless_allowed() {
        let dir = tempfile::tempdir().expect("tempdir");
        let model = dir.path().join("model");
        let shared = dir.path().join("shared");
        std::fs::create_dir_all(model.join("tex")).expect("dirs");
        std::fs::create_dir_all(&shared).expect("dirs");
        std::fs::write(model.join("tex/a.png"), b"a").expect("write");
        std::fs::write(shared.join("b.png"), b"b").expect("write");
        let confined = Confinement::confined();
        let what = "the model's folder";
        assert!(confined
            .resolve(&model, Path::new("tex/a.png"), what)
            .is_ok());
        assert!(confined
            .resolve(&model, Path::new("tex/../tex/a.png"), what)
            .is_ok());
        for outside in [
            "../shared/b.png",
            "../../../../etc/passwd",
            "../nothing.png",
        ] {
            let e = confined
                .resolve(&model, Path::new(outside), what)
                .expect_err(outside);
            assert!(e.contains("outside the model's folder"), "{e}");
            assert!(e.contains("--allow-outside-assets"), "{e}");
        }
        let absolute = shared.join("b.png");
        assert!(confined.resolve(&model, &absolute, what).is_err());
        #[cfg(unix)]
        {
            // A symlink inside the folder that points out of it is outside too.
            std::os::unix::fs::symlink(&absolute, model.join("link.png")).expect("link");
            assert!(confined
                .resolve(&model, Path::new("link.png"), what)
                .is_err());
        }
        let rooted = Confinement::with_root(&shared).expect("root");
        assert!(rooted
            .resolve(&model, Path::new("../shared/b.png"), what)
            .is_ok());
        assert!(rooted.resolve(&model, &absolute, what).is_ok());
        assert!(Confinement::anywhere()
            .resolve(&model, Path::new("../../../../etc/passwd"), what)
            .is_ok());
    }
}
