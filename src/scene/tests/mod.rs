//! Cross-file tests of the scene module: the shared test models, bad files,
//! camera framing and computed normals. They live inside `scene/` so they travel
//! with it; data outside the module is found relative to `CARGO_MANIFEST_DIR`
//! (`../shared/assets`, `tests/data/bad_models`) and a test that needs a missing
//! folder prints "skipped: …" and returns.

mod bad_models;
mod camera_framing;
mod computed_normals;
mod far_obj;
mod shared_assets;
