//! Cross-file tests of the scene module: the shipped test models, bad files,
//! camera framing, computed normals and motion (skins, morph targets, clips, and
//! the GPU's poses against the CPU's). They
//! live inside `scene/` so they travel with it; data outside the module is found
//! relative to `CARGO_MANIFEST_DIR`
//! (`assets/`, `tests/data/bad_models`, and `../shared/assets` for the few files too
//! big or too restricted to ship: see [`shared_dir`]).

use std::path::PathBuf;

mod bad_models;
mod camera_framing;
mod computed_normals;
mod far_obj;
mod motion;
mod motion_broken;
mod motion_fixture;
mod motion_gpu;
mod shared_assets;
mod untrusted_files;

/// The models shipped in the repository (`assets/`): always present.
fn assets_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets")
}

/// `../shared/assets`, or `None` (with a visible skip line) when it is absent: the
/// integration tests' helper, included by path so the two cannot drift.
#[path = "../../../tests/common/files.rs"]
#[allow(dead_code)]
mod files;
use files::shared_assets as shared_dir;
