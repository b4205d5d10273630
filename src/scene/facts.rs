//! What a glTF file holds beyond what is drawn, for `inkgraph info`: its meshes, skins
//! and their joints, and the extensions it uses, with those the loader does not read
//! (as `gltf_extensions` lists them: a fallback or an ignored one).
//! Read from the JSON alone (no buffers), after the same parse the loader runs.

use super::gltf_extensions::{self, extension, Support};

/// A glTF file's structure.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfFacts {
    /// Meshes, and their primitives in all.
    pub meshes: usize,
    /// Primitives over all meshes.
    pub primitives: usize,
    /// Nodes.
    pub nodes: usize,
    /// Each skin's name (or "skin N") and how many joints it has.
    pub skins: Vec<(String, usize)>,
    /// Cameras.
    pub cameras: usize,
    /// `extensionsUsed`.
    pub extensions_used: Vec<String>,
    /// `extensionsRequired`.
    pub extensions_required: Vec<String>,
    /// The used extensions the loader does not read.
    pub extensions_ignored: Vec<String>,
}

/// The facts of the glTF file in `bytes` (`.gltf` or `.glb`), or the parser's message.
pub fn gltf_facts(bytes: &[u8]) -> Result<GltfFacts, String> {
    let prepared = gltf_extensions::parse(bytes).map_err(|e| e.to_string())?;
    let document = prepared.parsed.document;
    let used = prepared.used;
    Ok(GltfFacts {
        meshes: document.meshes().count(),
        primitives: document.meshes().map(|m| m.primitives().count()).sum(),
        nodes: document.nodes().count(),
        skins: document
            .skins()
            .map(|s| {
                let name = s
                    .name()
                    .map_or_else(|| format!("skin {}", s.index()), str::to_owned);
                (name, s.joints().count())
            })
            .collect(),
        cameras: document.cameras().count(),
        extensions_ignored: used
            .iter()
            .filter(|e| extension(e).is_none_or(|e| e.support != Support::Read))
            .cloned()
            .collect(),
        extensions_required: prepared.required,
        extensions_used: used,
    })
}
