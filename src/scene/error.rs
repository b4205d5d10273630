//! The one error type of the scene module, [`ModelError`].
//!
//! Every variant that comes from reading a file carries the file's name (`file`,
//! as the user gave it) and says what is wrong, so a message printed on its own
//! is enough to find and fix the problem. Camera errors have no file: they come
//! from command-line values.

use std::path::Path;

/// Why a model could not be loaded, assembled or framed.
///
/// Loading never panics on bad input; every problem ends up here instead.
/// Recoverable problems (a missing MTL or texture, an unsupported primitive
/// mode, …) are not errors: they are pushed to `Model::warnings`.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The path does not exist (or is not a file).
    #[error("{file}: model file not found")]
    NotFound {
        /// The path as given.
        file: String,
    },

    /// The file exists but could not be read.
    #[error("{file}: cannot read the file: {message}")]
    Io {
        /// The path as given.
        file: String,
        /// The operating system's reason.
        message: String,
    },

    /// The extension is not one the loader knows.
    #[error(
        "{file}: unsupported model format {extension:?}; supported extensions are .gltf, .glb and .obj"
    )]
    UnsupportedFormat {
        /// The path or name hint as given.
        file: String,
        /// The extension found (empty when there is none).
        extension: String,
    },

    /// The glTF/GLB could not be parsed or its buffers could not be loaded
    /// (corrupt JSON, truncated GLB, missing `.bin`, invalid accessors, …).
    #[error("{file}: invalid glTF: {message}")]
    Gltf {
        /// The path or name hint as given.
        file: String,
        /// What the glTF reader (or this loader) found wrong.
        message: String,
    },

    /// The glTF requires an extension inkgraph cannot honour (see README's table of
    /// extensions): the file says it cannot be drawn without it.
    #[error("{file}: {message}")]
    UnsupportedExtension {
        /// The path or name hint as given.
        file: String,
        /// The extension's name.
        extension: String,
        /// That the file requires it, why it cannot be honoured and what to do.
        message: String,
    },

    /// The OBJ could not be parsed.
    #[error("{file}: line {line}: {message}")]
    Obj {
        /// The path or name hint as given.
        file: String,
        /// 1-based line number of the offending line (0 when unknown).
        line: usize,
        /// What is wrong on that line.
        message: String,
    },

    /// A triangle refers to a vertex that does not exist.
    #[error(
        "{file}: {part}: index {index} is out of range (the part has {vertex_count} vertices)"
    )]
    IndexOutOfRange {
        /// The path or name hint as given.
        file: String,
        /// Which mesh / primitive / object of the file.
        part: String,
        /// The offending index.
        index: u64,
        /// How many vertices the part has.
        vertex_count: usize,
    },

    /// A vertex position is NaN, infinite or beyond [`super::builder::MAX_COORDINATE`]:
    /// a coordinate in the file, or a node transform placing it, too large to draw.
    #[error(
        "{file}: {part}: vertex {vertex}: coordinates out of range: its position is {value}, \
         and inkgraph draws coordinates within ±{max:.1e}, the largest 32-bit float (the \
         file's coordinates, or the transforms that place them, are beyond that)"
    )]
    PositionOutOfRange {
        /// The path or name hint as given.
        file: String,
        /// Which mesh / primitive / object of the file.
        part: String,
        /// The vertex number inside the part.
        vertex: usize,
        /// The position as printed.
        value: String,
        /// The largest coordinate drawn.
        max: f64,
    },

    /// After loading (and dropping degenerate triangles) nothing is left to draw.
    #[error("{file}: the model has no triangles to draw{detail}")]
    NoTriangles {
        /// The path or name hint as given.
        file: String,
        /// Extra context, starting with "; " when not empty.
        detail: String,
    },

    /// The model has more vertices or indices than a `u32` index can address.
    #[error("{file}: the model is too large ({count} vertices or indices; the limit is {limit})")]
    TooLarge {
        /// The path or name hint as given.
        file: String,
        /// The count that overflowed.
        count: usize,
        /// The largest count supported.
        limit: u64,
    },

    /// The model's size is outside what `f32` rendering can frame: too small, its
    /// extent underflows (an empty image); too large, it overflows (non-finite bounds).
    #[error("{file}: the model's bounding radius is {radius:e} {unit}, {what}; inkgraph draws radii from {min:e} to {max:e}: rescale the model")]
    Scale {
        /// The path or name hint as given.
        file: String,
        /// The radius of the bounding sphere, in the file's units.
        radius: f64,
        /// "too small" or "too large".
        what: &'static str,
        /// "units" (the file's).
        unit: &'static str,
        /// The smallest radius drawn.
        min: f64,
        /// The largest radius drawn.
        max: f64,
    },

    /// `--camera file` was asked for but the model has no camera.
    #[error("the model has no camera; use --camera iso|ortho|perspective")]
    NoFileCamera,

    /// A camera parameter is out of range (aspect, field of view, rotation, mode name).
    #[error("invalid camera setting: {0}")]
    InvalidCamera(String),
}

/// How paths are printed in error messages and warnings: as the user gave them.
pub(crate) fn file_label(path: &Path) -> String {
    path.display().to_string()
}
