//! Cross-file tests of the scene module: the shipped test models, bad files,
//! camera framing, computed normals and motion (skins, morph targets, clips). They
//! live inside `scene/` so they travel with it; data outside the module is found
//! relative to `CARGO_MANIFEST_DIR`
//! (`assets/`, `tests/data/bad_models`, and `../shared/assets` for the few files too
//! big or too restricted to ship: see [`shared_dir`]).

use std::io::Write;
use std::path::PathBuf;

mod bad_models;
mod camera_framing;
mod computed_normals;
mod far_obj;
mod motion;
mod motion_broken;
mod motion_fixture;
mod shared_assets;
mod untrusted_files;

/// The models shipped in the repository (`assets/`): always present.
fn assets_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets")
}

/// `../shared/assets` (the larger set beside the repository), or `None` when it is
/// absent, as in a user's fresh clone. A skip must not look like a pass: the line goes
/// to the real stderr (not libtest's captured output), so plain `cargo test` shows it,
/// and with `INKGRAPH_REQUIRE_SHARED=1` (set in CI) a missing folder fails the test.
fn shared_dir(what: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/assets");
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var_os("INKGRAPH_REQUIRE_SHARED").is_none(),
        "{what} needs ../shared/assets, which is absent (INKGRAPH_REQUIRE_SHARED is set)"
    );
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED (not checked): {what}: ../shared/assets is absent"
    );
    None
}
