//! Files: atomic saves, the autosave beside the file, recent files and the presets a new
//! graph starts from. No egui here.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Why a file operation failed; every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// Reading failed.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Writing failed; the previous file (if any) is untouched.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename,
/// so a failed save never destroys the previous good file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let write_err = |source| FileError::Write {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // Named and permitted as the command line's outputs are: a new file gets the
    // umask's permissions, a replaced one keeps its own as far as a new file has them.
    let mut temp = crate::atomic::temp_in(dir).map_err(write_err)?;
    temp.write_all(bytes).map_err(write_err)?;
    if let Ok(meta) = std::fs::metadata(path) {
        let new = temp.as_file().metadata().map_err(write_err)?.permissions();
        temp.as_file()
            .set_permissions(crate::atomic::narrowed(meta.permissions(), new))
            .map_err(write_err)?;
    }
    temp.as_file().sync_all().map_err(write_err)?;
    temp.persist(path).map_err(|e| write_err(e.error))?;
    Ok(())
}

/// Where the autosave of `file` lives: beside it, hidden, `.<name>.autosave`; for an
/// untitled graph, `untitled.ron.autosave` in the editor's data directory.
pub fn autosave_path(file: Option<&Path>, data_dir: &Path) -> PathBuf {
    beside(file, data_dir, "autosave")
}

/// Where the editor's state for `file` lives (what is not the look's: the model's clip
/// and time): beside it, hidden, `.<name>.editor`; for an untitled graph,
/// `untitled.ron.editor` in the editor's data directory.
pub fn state_path(file: Option<&Path>, data_dir: &Path) -> PathBuf {
    beside(file, data_dir, "editor")
}

/// `.<name>.<suffix>` beside `file`, or `untitled.ron.<suffix>` in `data_dir`.
fn beside(file: Option<&Path>, data_dir: &Path, suffix: &str) -> PathBuf {
    match file {
        Some(file) => {
            let name = file
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "graph.ron".to_string());
            file.with_file_name(format!(".{name}.{suffix}"))
        }
        None => data_dir.join(format!("untitled.ron.{suffix}")),
    }
}

/// An autosave worth offering back: it exists, is newer than the file (or the file is
/// gone), and says something the file does not.
pub fn recoverable_autosave(file: Option<&Path>, data_dir: &Path) -> Option<(PathBuf, String)> {
    let autosave = autosave_path(file, data_dir);
    let text = std::fs::read_to_string(&autosave).ok()?;
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if let Some(file) = file {
        if let Ok(saved) = std::fs::read_to_string(file) {
            let newer = modified(&autosave).unwrap_or(SystemTime::UNIX_EPOCH)
                >= modified(file).unwrap_or(SystemTime::UNIX_EPOCH);
            if saved == text || !newer {
                return None;
            }
        }
    }
    Some((autosave, text))
}

/// Removes the autosave (after a save, or when the user declines it). A missing file is
/// not an error.
pub fn remove_autosave(file: Option<&Path>, data_dir: &Path) {
    let _ = std::fs::remove_file(autosave_path(file, data_dir));
}

/// The recent-files list: newest first, at most ten, one path per line in
/// `<config_dir>/recent.txt`.
#[derive(Debug, Default)]
pub struct RecentFiles {
    /// The paths, newest first.
    pub paths: Vec<PathBuf>,
}

impl RecentFiles {
    const MAX: usize = 10;

    /// Reads the list (an absent or unreadable list is empty).
    pub fn load(config_dir: &Path) -> RecentFiles {
        let paths = std::fs::read_to_string(config_dir.join("recent.txt"))
            .map(|t| {
                t.lines()
                    .filter(|l| !l.trim().is_empty())
                    .map(PathBuf::from)
                    .collect()
            })
            .unwrap_or_default();
        RecentFiles { paths }
    }

    /// Puts `path` first and writes the list.
    pub fn push(&mut self, path: &Path, config_dir: &Path) -> Result<(), FileError> {
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        self.paths.retain(|p| *p != path);
        self.paths.insert(0, path);
        self.paths.truncate(Self::MAX);
        std::fs::create_dir_all(config_dir).map_err(|source| FileError::Write {
            path: config_dir.to_path_buf(),
            source,
        })?;
        let text: String = self
            .paths
            .iter()
            .map(|p| format!("{}\n", p.display()))
            .collect();
        write_atomic(&config_dir.join("recent.txt"), text.as_bytes())
    }
}

/// The preset graphs a new file can start from: `graphs/*.ron` of the checkout the
/// binary was built in, or of the working directory, sorted by name.
pub fn presets() -> Vec<PathBuf> {
    let dirs = [
        PathBuf::from("graphs"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs"),
    ];
    for dir in dirs {
        if let Ok(entries) = std::fs::read_dir(&dir) {
            let mut files: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "ron"))
                .collect();
            files.sort();
            if !files.is_empty() {
                return files;
            }
        }
    }
    Vec::new()
}

/// The editor's per-user directories: recent files (config) and untitled autosaves
/// (data), from `XDG_CONFIG_HOME` / `XDG_DATA_HOME` or `~/.config` / `~/.local/share`.
pub fn user_dirs() -> (PathBuf, PathBuf) {
    let home = std::env::var_os("HOME").map(PathBuf::from);
    let pick = |var: &str, fallback: &str| {
        std::env::var_os(var)
            .map(PathBuf::from)
            .or_else(|| home.as_ref().map(|h| h.join(fallback)))
            .unwrap_or_else(std::env::temp_dir)
            .join("inkgraph")
    };
    (
        pick("XDG_CONFIG_HOME", ".config"),
        pick("XDG_DATA_HOME", ".local/share"),
    )
}

/// `path` as a `Path` parameter stores it: relative to the graph's folder (with `..`
/// where needed), so a graph and its images move together; absolute when the graph is
/// untitled or the two share no folder below the root.
pub fn relative_to_graph(path: &Path, graph: Option<&Path>) -> String {
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let target = absolute(path);
    let folder = graph.and_then(|g| absolute(g).parent().map(Path::to_path_buf));
    let Some(folder) = folder else {
        return target.display().to_string();
    };
    let to: Vec<_> = target.components().collect();
    let from: Vec<_> = folder.components().collect();
    let common = to.iter().zip(&from).take_while(|(a, b)| a == b).count();
    if common <= 1 {
        return target.display().to_string();
    }
    let mut relative = PathBuf::new();
    for _ in common..from.len() {
        relative.push("..");
    }
    relative.extend(&to[common..]);
    relative.to_string_lossy().replace('\\', "/")
}

/// Reads a text file.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|source| FileError::Read {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picked_paths_are_stored_relative_to_the_graph() {
        let graph = Path::new("/work/looks/sketch.ron");
        assert_eq!(
            relative_to_graph(Path::new("/work/looks/paper.png"), Some(graph)),
            "paper.png"
        );
        assert_eq!(
            relative_to_graph(Path::new("/work/looks/img/a.png"), Some(graph)),
            "img/a.png"
        );
        assert_eq!(
            relative_to_graph(Path::new("/work/assets/a.png"), Some(graph)),
            "../assets/a.png"
        );
        assert_eq!(
            relative_to_graph(Path::new("/opt/a.png"), Some(graph)),
            "/opt/a.png"
        );
        assert_eq!(
            relative_to_graph(Path::new("/work/a.png"), None),
            "/work/a.png"
        );
    }

    #[test]
    fn autosave_is_offered_only_when_newer_and_different() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("look.ron");
        std::fs::write(&file, "saved").unwrap();
        assert!(recoverable_autosave(Some(&file), dir.path()).is_none());
        let autosave = autosave_path(Some(&file), dir.path());
        assert_eq!(autosave, dir.path().join(".look.ron.autosave"));
        std::fs::write(&autosave, "saved").unwrap();
        assert!(
            recoverable_autosave(Some(&file), dir.path()).is_none(),
            "same text"
        );
        std::fs::write(&autosave, "newer work").unwrap();
        let (_, text) = recoverable_autosave(Some(&file), dir.path()).expect("offered");
        assert_eq!(text, "newer work");
        remove_autosave(Some(&file), dir.path());
        assert!(!autosave.exists());
    }

    #[test]
    fn recent_files_keep_the_newest_first_without_duplicates() {
        let dir = tempfile::tempdir().unwrap();
        let mut recent = RecentFiles::default();
        let a = dir.path().join("a.ron");
        let b = dir.path().join("b.ron");
        std::fs::write(&a, "").unwrap();
        std::fs::write(&b, "").unwrap();
        recent.push(&a, dir.path()).unwrap();
        recent.push(&b, dir.path()).unwrap();
        recent.push(&a, dir.path()).unwrap();
        let loaded = RecentFiles::load(dir.path());
        let names: Vec<String> = loaded
            .paths
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["a.ron", "b.ron"]);
    }

    #[test]
    fn a_failed_atomic_write_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("g.ron");
        write_atomic(&file, b"one").unwrap();
        let missing = dir.path().join("no/such/dir/g.ron");
        let err = write_atomic(&missing, b"two").unwrap_err();
        assert!(err.to_string().contains("no/such/dir/g.ron"), "{err}");
        assert_eq!(std::fs::read(&file).unwrap(), b"one");
    }

    /// A save was set to 0644 whatever the umask, and replacing a 0666 file kept 0666:
    /// now a saved graph is never more open than a new file under this umask.
    #[cfg(unix)]
    #[test]
    fn a_saved_file_is_never_more_open_than_the_umask_allows() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        // What this process's umask leaves of 0666, as a new file shows it.
        let probe = crate::atomic::temp_in(dir.path()).unwrap();
        let new = mode(probe.path());
        let fresh = dir.path().join("new.ron");
        write_atomic(&fresh, b"one").unwrap();
        assert_eq!(mode(&fresh), new, "a new save gets a new file's mode");
        let open = dir.path().join("open.ron");
        std::fs::write(&open, b"old").unwrap();
        std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o666)).unwrap();
        write_atomic(&open, b"two").unwrap();
        assert_eq!(mode(&open), 0o666 & new, "a replaced 0666 file is narrowed");
        let private = dir.path().join("private.ron");
        std::fs::write(&private, b"old").unwrap();
        std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&private, b"three").unwrap();
        assert_eq!(mode(&private), 0o600 & new, "a private file stays private");
    }
}
