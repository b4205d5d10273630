//! Test helpers shared by the integration tests (`tests/common`) and the crate's own
//! unit tests, which include this file by path (`#[path]`): a skip that must not look
//! like a pass, and what a run left in a folder.

use std::path::{Path, PathBuf};

/// `../shared/assets` (the larger set beside the repository), or `None` when it is
/// absent, as in a user's fresh clone. A skip must not look like a pass, so the line
/// naming `what` was not checked goes to the real stderr, which libtest does not
/// capture: plain `cargo test` shows it. With `INKGRAPH_REQUIRE_SHARED=1` (set in CI) a
/// missing folder fails the test instead.
pub fn shared_assets(what: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/assets");
    if dir.is_dir() {
        return Some(dir);
    }
    skipped(
        what,
        "../shared/assets, which is absent",
        "INKGRAPH_REQUIRE_SHARED",
    );
    None
}

/// Says on the real stderr, which libtest does not capture, that `what` was not
/// checked because it needs `needs`; fails instead when `required_by` is set (CI sets
/// it where it provides what is needed).
pub fn skipped(what: &str, needs: &str, required_by: &str) {
    assert!(
        std::env::var_os(required_by).is_none(),
        "{what} needs {needs} ({required_by} is set)"
    );
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED (not checked): {what}: needs {needs}"
    );
}

/// The names in `dir`, sorted, hidden ones (temporary files) included: what a test
/// checks a run left behind.
pub fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read the folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
