//! The model-loading entry points: [`load_model`] (from a path) and
//! [`load_model_from_bytes`], dispatching on the file extension to the glTF or
//! OBJ loader.

use std::path::Path;

use super::error::{file_label, ModelError};
use super::gltf_loader::{load_gltf_bytes, load_gltf_path};
use super::model::Model;
use super::normals::DEFAULT_CREASE_DEGREES;
use super::obj_loader::{load_obj_bytes, load_obj_path};

/// Choices a caller can make about how a model is read; [`Default`] is what
/// [`load_model`] uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadOptions {
    /// For meshes without normals in an OBJ file: faces meeting at a larger angle (in
    /// degrees, 0 to 180) are shaded apart, smaller ones smoothly. 30° by default, so
    /// hard edges stay hard and curved surfaces smooth. (glTF meshes without normals
    /// are always flat, as the glTF spec requires.)
    pub crease_angle_degrees: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            crease_angle_degrees: DEFAULT_CREASE_DEGREES,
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
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => {}
        Ok(_) => {
            return Err(ModelError::Io {
                file,
                message: "not a regular file".to_owned(),
            });
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(ModelError::NotFound { file });
        }
        Err(e) => {
            return Err(ModelError::Io {
                file,
                message: e.to_string(),
            });
        }
    }
    let model = match format {
        Format::Gltf => load_gltf_path(path),
        Format::Obj => load_obj_path(path, options),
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
        Format::Gltf => load_gltf_bytes(bytes, name_hint),
        Format::Obj => load_obj_bytes(bytes, name_hint, options),
    }
}
