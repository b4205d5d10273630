//! The glTF extensions inkgraph knows and what it does with each ([`EXTENSIONS`], the
//! table docs/models.md shows), and the parse that applies it before the
//! `gltf` crate validates the document ([`parse`]).
//!
//! The crate refuses every required extension it does not implement itself (its
//! message is the validator's, `extensionsRequired[0] = "…": Unsupported extension`),
//! and a texture whose image is only given by `EXT_texture_webp` fails its validation
//! as "missing data". So the document is parsed without validation, each extension it
//! requires is checked against the table here (an unsupported one is an error in
//! plain words), the textures are pointed at the image this loader can decode, and
//! only then is the document validated. Decoding the data itself (meshopt buffers,
//! quantized accessors) needs the buffers and happens after they are read
//! (`gltf_decode`). What the file uses and this loader ignores is warned once by name.
//! No file is read here: the buffers are the caller's.

use gltf::json;

use super::motion::repair;

/// What inkgraph does with one glTF extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    /// Decoded or read: the file draws as its author meant.
    Read,
    /// Not decoded: what the file gives as a fallback is drawn instead.
    Fallback,
    /// Not read: it changes only what this renderer does not draw (PBR shading, for a
    /// renderer whose look is its graph), so a file that requires it still loads.
    Ignored,
    /// Not decoded, and a file cannot be drawn without it: a file that requires it is
    /// refused; one that only uses it draws its uncompressed copy.
    Refused,
}

/// One extension: its name, what inkgraph does with it, and why, in words for the
/// README's table and the warnings.
#[derive(Clone, Copy, Debug)]
pub struct Extension {
    /// The extension's name, as `extensionsUsed` gives it.
    pub name: &'static str,
    /// What inkgraph does with it.
    pub support: Support,
    /// How, or why not.
    pub detail: &'static str,
}

/// Every extension inkgraph knows. One not listed is unknown: ignored with a warning
/// when only used, refused when required.
pub const EXTENSIONS: &[Extension] = &[
    Extension {
        name: "KHR_mesh_quantization",
        support: Support::Read,
        detail: "8- and 16-bit integer positions, normals, uvs, weights and keys, dequantised to float (the node transform carries the scale and offset)",
    },
    Extension {
        name: "EXT_meshopt_compression",
        support: Support::Read,
        detail: "vertex, index and animation buffers decoded by meshoptimizer, with its octahedral, quaternion and exponential filters; a file that only uses it falls back to its uncompressed buffers where the compressed data does not decode",
    },
    Extension {
        name: "EXT_texture_webp",
        support: Support::Read,
        detail: "WebP images, decoded by the image crate",
    },
    Extension {
        name: "KHR_lights_punctual",
        support: Support::Read,
        detail: "directional lights; point and spot lights are skipped with a warning",
    },
    Extension {
        name: "KHR_texture_transform",
        support: Support::Read,
        detail: "the base colour texture's offset, rotation, scale and texCoord",
    },
    Extension {
        name: "KHR_texture_basisu",
        support: Support::Fallback,
        detail: "KTX2 (Basis Universal) images are not decoded: the texture's PNG or JPEG fallback is drawn; without one the material is drawn untextured, with a warning",
    },
    Extension {
        name: "KHR_draco_mesh_compression",
        support: Support::Refused,
        detail: "no Draco decoder: the Rust ones are alpha or unfinished, and a C++ one would be a second large native build for one codec; convert it with `gltf-transform copy IN OUT` (which writes the mesh uncompressed) or `gltf-transform meshopt IN OUT` (compressed as inkgraph reads), or re-export without Draco",
    },
    Extension {
        name: "KHR_materials_unlit",
        support: Support::Ignored,
        detail: "material shading: the look's graph shades every model",
    },
    Extension {
        name: "KHR_materials_emissive_strength",
        support: Support::Ignored,
        detail: "material shading: the look's graph shades every model",
    },
    Extension {
        name: "KHR_materials_ior",
        support: Support::Ignored,
        detail: "material shading: the look's graph shades every model",
    },
    Extension {
        name: "KHR_materials_specular",
        support: Support::Ignored,
        detail: "material shading: the look's graph shades every model",
    },
    Extension {
        name: "KHR_materials_transmission",
        support: Support::Ignored,
        detail: "material shading: the look's graph shades every model",
    },
    Extension {
        name: "KHR_materials_volume",
        support: Support::Ignored,
        detail: "material shading: the look's graph shades every model",
    },
];

/// The entry for `name`, `None` for an extension inkgraph does not know.
pub(crate) fn extension(name: &str) -> Option<&'static Extension> {
    EXTENSIONS.iter().find(|e| e.name == name)
}

/// Why a glTF file was not parsed: the `gltf` crate's error (container, JSON or
/// validation), or a required extension inkgraph cannot honour.
#[derive(Debug)]
pub(crate) enum ParseFailure {
    /// The crate's error.
    Gltf(gltf::Error),
    /// A required extension that is refused or unknown: its name and why, in words.
    Required {
        /// The extension.
        extension: String,
        /// Why it cannot be honoured and what to do.
        reason: String,
    },
}

impl std::fmt::Display for ParseFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParseFailure::Gltf(e) => e.fmt(f),
            ParseFailure::Required { extension, reason } => {
                write!(
                    f,
                    "the file requires the glTF extension {extension}, and {reason}"
                )
            }
        }
    }
}

/// A parsed, valid document with the extensions as the file declared them (the
/// document itself no longer requires the ones handled here) and one warning per
/// extension it uses that is not read.
pub(crate) struct Prepared {
    pub(crate) parsed: repair::Parsed,
    /// The file's `extensionsUsed`.
    pub(crate) used: Vec<String>,
    /// The file's `extensionsRequired`.
    pub(crate) required: Vec<String>,
    /// One sentence per extension used and not read.
    pub(crate) warnings: Vec<String>,
}

/// Parses a `.gltf` or `.glb`: refuses a required extension inkgraph cannot honour,
/// points textures at the image it decodes, then validates (see the module's doc).
pub(crate) fn parse(bytes: &[u8]) -> Result<Prepared, ParseFailure> {
    let gltf::Gltf { document, blob } =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(ParseFailure::Gltf)?;
    let mut root = document.into_json();
    let used = root.extensions_used.clone();
    let required = std::mem::take(&mut root.extensions_required);
    for name in &required {
        check_required(name)?;
    }
    let warnings = used
        .iter()
        .filter_map(|name| warning_for_used(name, required.contains(name)))
        .collect();
    choose_texture_sources(&mut root);
    let parsed = repair::parse(root, blob).map_err(ParseFailure::Gltf)?;
    Ok(Prepared {
        parsed,
        used,
        required,
        warnings,
    })
}

/// `Ok` when a file requiring `name` can be drawn: an extension read, used as a
/// fallback or harmless to ignore.
fn check_required(name: &str) -> Result<(), ParseFailure> {
    let reason = match extension(name) {
        Some(e) if e.support != Support::Refused => return Ok(()),
        Some(e) => format!("inkgraph does not decode it ({})", e.detail),
        None => format!(
            "inkgraph does not know it, and the file says it cannot be drawn without it (known: {})",
            EXTENSIONS
                .iter()
                .filter(|e| e.support != Support::Refused)
                .map(|e| e.name)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    Err(ParseFailure::Required {
        extension: name.to_owned(),
        reason,
    })
}

/// The warning for an extension the file uses (`required`: and requires) that is
/// not read; `None` for one that is (a texture without a usable image is warned
/// where it is drawn).
fn warning_for_used(name: &str, required: bool) -> Option<String> {
    match extension(name) {
        Some(e) if matches!(e.support, Support::Read | Support::Fallback) => None,
        Some(e) if e.support == Support::Ignored => Some(format!(
            "the file uses the extension {name}, which is ignored ({})",
            e.detail
        )),
        // A refused one that is required never gets here: the file was refused.
        Some(e) if !required => Some(format!(
            "the file uses the extension {name} without requiring it, which is not decoded; its uncompressed copy is drawn ({})",
            e.detail
        )),
        _ => Some(format!(
            "the file uses the extension {name}, which inkgraph does not know; it is ignored"
        )),
    }
}

/// The image index an extension object on a texture names (`{"source": N}`).
fn extension_source(texture: &json::Texture, name: &str) -> Option<u32> {
    let value = texture.extensions.as_ref()?.others.get(name)?;
    value.get("source")?.as_u64()?.try_into().ok()
}

/// Points each texture at the image this loader decodes: its `EXT_texture_webp`
/// image, else its own `source` (for `KHR_texture_basisu`, the PNG or JPEG
/// fallback), else its KTX2 image (not decoded: the material is drawn untextured,
/// and the warning names the extension). An index out of range is left for the
/// validation to report.
fn choose_texture_sources(root: &mut json::Root) {
    for texture in &mut root.textures {
        // The crate gives a texture without `source` this placeholder index.
        let has_source = texture.source.value() != u32::MAX as usize;
        let chosen = extension_source(texture, "EXT_texture_webp").or_else(|| {
            (!has_source)
                .then(|| extension_source(texture, "KHR_texture_basisu"))
                .flatten()
        });
        if let Some(image) = chosen {
            texture.source = json::Index::new(image);
        }
    }
}

/// Whether `image` is a KTX2 image (`KHR_texture_basisu`), by its MIME type or file
/// name: it is not decoded, and the warning says why.
pub(crate) fn is_ktx2(image: &gltf::Image<'_>) -> bool {
    match image.source() {
        gltf::image::Source::View { mime_type, .. } => mime_type == "image/ktx2",
        gltf::image::Source::Uri { uri, mime_type } => {
            mime_type == Some("image/ktx2")
                || uri.starts_with("data:image/ktx2")
                || uri.to_ascii_lowercase().ends_with(".ktx2")
        }
    }
}
