//! The model-loading entry points: [`load_model`] (from a path) and
//! [`load_model_from_bytes`], dispatching on the file extension to the glTF or
//! OBJ loader.

use std::path::Path;

use super::error::{file_label, ModelError};
use super::gltf_loader::{load_gltf_bytes, load_gltf_path};
use super::model::Model;
use super::normals::DEFAULT_CREASE_DEGREES;
use super::obj_loader::{load_obj_bytes, load_obj_path};
use crate::untrusted::{Confinement, ReadError};

/// Choices a caller can make about how a model is read; [`Default`] is what
/// [`load_model`] uses.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadOptions {
    /// For meshes without normals in an OBJ file: faces meeting at a larger angle (in
    /// degrees, 0 to 180) are shaded apart, smaller ones smoothly. 30° by default, so
    /// hard edges stay hard and curved surfaces smooth. (glTF meshes without normals
    /// are always flat, as the glTF spec requires.)
    pub crease_angle_degrees: f64,
    /// Most bytes the model's files may take: the model file itself and, for glTF,
    /// all its buffers together (a 1 KB `.gltf` may declare a 10 GB buffer). The CLI
    /// passes `--max-memory`; 4 GiB by default, as there.
    pub max_bytes: u64,
    /// Where the files a model names (glTF buffers and images, OBJ material libraries
    /// and their textures) may be: inside the model's folder unless allowed otherwise.
    pub confinement: Confinement,
}

/// [`LoadOptions::max_bytes`] by default.
pub const DEFAULT_MAX_MODEL_BYTES: u64 = 4 << 30;

/// An image file (a texture) larger than this is not read: a texture this renderer
/// can use is far smaller, and the limit keeps a wrong path from reading gigabytes.
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// An OBJ material library larger than this is not read (one is a few KiB).
pub const MAX_MTL_FILE_BYTES: u64 = 64 << 20;

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            crease_angle_degrees: DEFAULT_CREASE_DEGREES,
            max_bytes: DEFAULT_MAX_MODEL_BYTES,
            confinement: Confinement::confined(),
        }
    }
}

/// The extensions [`load_model`] understands (lower case, without the dot).
pub const SUPPORTED_EXTENSIONS: [&str; 3] = ["gltf", "glb", "obj"];

/// Which loader handles a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Gltf,
    Obj,
}

fn format_of(path: &Path, file: &str) -> Result<Format, ModelError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "gltf" | "glb" => Ok(Format::Gltf),
        "obj" => Ok(Format::Obj),
        _ => Err(ModelError::UnsupportedFormat {
            file: file.to_owned(),
            extension: ext,
        }),
    }
}

/// Loads a `.gltf`, `.glb` or `.obj` file (extension case-insensitive) into a
/// [`Model`] whose invariants are documented on the type.
///
/// Errors name the file and the problem: unsupported extension (listing the
/// supported ones), missing file, unreadable file, corrupt or truncated glTF/GLB,
/// OBJ lines that cannot be read (with the line number), out-of-range indices,
/// non-finite positions, and files with no triangles. Problems that still leave
/// something to draw (missing MTL or texture, skipped primitives, dropped
/// degenerate triangles, …) are reported in [`Model::warnings`] instead.
pub fn load_model(path: &Path) -> Result<Model, ModelError> {
    load_model_with(path, &LoadOptions::default())
}

/// [`load_model`] with explicit [`LoadOptions`].
pub fn load_model_with(path: &Path, options: &LoadOptions) -> Result<Model, ModelError> {
    let file = file_label(path);
    // A folder has no format to complain about: say what it is, and what to pass.
    if path.is_dir() {
        return Err(ModelError::Io {
            file,
            message: "is a folder, not a model file; pass the .gltf, .glb or .obj inside it"
                .to_owned(),
        });
    }
    let format = format_of(path, &file)?;
    let bytes = crate::untrusted::read_file(path, options.max_bytes).map_err(|e| match e {
        ReadError::NotFound => ModelError::NotFound { file: file.clone() },
        ReadError::TooLarge { .. } => ModelError::Io {
            file: file.clone(),
            message: format!("{e} (the model's budget: --max-memory)"),
        },
        _ => ModelError::Io {
            file: file.clone(),
            message: e.to_string(),
        },
    })?;
    let model = match format {
        Format::Gltf => load_gltf_path(&bytes, path, options),
        Format::Obj => load_obj_path(&bytes, path, options),
    }?;
    log::info!(
        "{file}: {} triangles, {} materials, {} textures, {} warnings",
        model.triangle_count(),
        model.materials.len(),
        model.textures.len(),
        model.warnings.len()
    );
    Ok(model)
}

/// Loads a model held in memory; `name_hint` is a file name whose extension
/// picks the format (`.glb`, `.gltf` or `.obj`) and which names the model in
/// messages.
///
/// Only self-contained data can be loaded this way: a `.gltf` must use data: URIs
/// (an external buffer is an error), and an OBJ's `mtllib` is not followed (a
/// warning; the default material is used).
pub fn load_model_from_bytes(bytes: &[u8], name_hint: &str) -> Result<Model, ModelError> {
    load_model_from_bytes_with(bytes, name_hint, &LoadOptions::default())
}

/// [`load_model_from_bytes`] with explicit [`LoadOptions`].
pub fn load_model_from_bytes_with(
    bytes: &[u8],
    name_hint: &str,
    options: &LoadOptions,
) -> Result<Model, ModelError> {
    match format_of(Path::new(name_hint), name_hint)? {
        Format::Gltf => load_gltf_bytes(bytes, name_hint, options),
        Format::Obj => load_obj_bytes(bytes, name_hint, options),
    }
}
