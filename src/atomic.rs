//! The pieces of an atomic write that the command line's outputs (`cli/output.rs`) and
//! the editor's saves share: a temporary file beside the target, named for this host and
//! process (so a later run can tell a killed run's leftover from a live one's), created
//! with the permissions a new file gets, and the permissions a replaced file keeps.

use std::fs::Permissions;
use std::path::Path;

/// The temporary files' names: this prefix, the host, the pid, random letters, then
/// [`TEMP_SUFFIX`].
pub const TEMP_PREFIX: &str = ".inkgraph-";
/// The temporary files' suffix.
pub const TEMP_SUFFIX: &str = ".tmp";

/// This machine's name as it goes into temporary file names: a folder shared between
/// machines (NFS on a farm) holds other machines' temporary files, whose pids mean
/// nothing here. Characters other than letters, digits, `.`, `_` and `-` become `_`.
pub fn host() -> &'static str {
    static HOST: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HOST.get_or_init(|| {
        #[cfg(unix)]
        let name = rustix::system::uname()
            .nodename()
            .to_string_lossy()
            .into_owned();
        #[cfg(not(unix))]
        let name = std::env::var("COMPUTERNAME").unwrap_or_default();
        name.chars()
            .map(|c| match c {
                'a'..='z' | 'A'..='Z' | '0'..='9' | '.' | '_' | '-' => c,
                _ => '_',
            })
            .collect()
    })
}

/// A new temporary file in `dir`, named for this host and process. On Unix it is
/// created with mode 0666, which the kernel narrows by the umask, as for any new file:
/// that is also how the umask is read without changing it (`umask(2)` only reads by
/// setting, which races with other threads creating files).
pub fn temp_in(dir: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let prefix = format!("{TEMP_PREFIX}{}-{}-", host(), std::process::id());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(TEMP_SUFFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir)
}

/// The permissions `existing` less any that `new` (a new file's) lacks.
#[cfg(unix)]
pub fn narrowed(existing: Permissions, new: Permissions) -> Permissions {
    use std::os::unix::fs::PermissionsExt;
    Permissions::from_mode(existing.mode() & new.mode() & 0o777)
}

/// Only the read-only flag exists there: an existing file keeps it.
#[cfg(not(unix))]
pub fn narrowed(existing: Permissions, _new: Permissions) -> Permissions {
    existing
}
