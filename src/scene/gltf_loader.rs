//! glTF 2.0 (`.gltf`, `.glb`) loading through the `gltf` crate.
//!
//! What is read: every `Triangles` primitive of every mesh instance in the
//! default scene (or the first scene; all root nodes when the file has no scene),
//! with node transforms composed down the hierarchy in `f64` (normals by the
//! inverse transpose, winding reversed under mirroring transforms); base colour
//! factor and texture, reading the texture's own `TEXCOORD_n` set as the uv;
//! indexed and non-indexed primitives; sparse accessors (resolved by the crate's
//! reader); images in any decoded format, expanded to sRGB RGBA8;
//! `KHR_lights_punctual` directional lights; and cameras.
//!
//! Skins, morph targets and animations are read by [`super::motion`]: the vertices
//! are the rest pose (a skinned mesh as its joints place it, morph targets at their
//! default weights), and a file with clips gets a [`super::motion::Motion`] that poses
//! the model in time. What stays ignored: animated cameras and lights (they stay at
//! rest, with a warning: only geometry moves), tangent morph displacements, and the
//! other primitive modes (points, lines, strips, fans), skipped with a warning as are
//! point and spot lights. An image that
//! cannot be loaded is a warning (the material is drawn untextured), not an error.
//!
//! Primitives without `NORMAL` get flat normals (each face its own, as the glTF spec
//! requires). Application-specific attributes (`_NAME`) are ignored. The base colour
//! texture's `KHR_texture_transform` (offset, rotation, scale, texCoord) is applied
//! to the uvs. Buffers and images in external files must be regular files inside the
//! model's folder (unless [`LoadOptions::confinement`] allows more); the buffers'
//! declared sizes must fit [`LoadOptions::max_bytes`], only a buffer's declared
//! `byteLength` is read, and an image file over 256 MiB is refused.
//!
//! Extensions are handled as `gltf_extensions` lists them (README's table): a required
//! one that cannot be honoured is a [`ModelError::UnsupportedExtension`], one used and
//! ignored a warning; meshopt-compressed views and quantized accessors are decoded
//! (`gltf_decode`) before anything reads them. The `gltf` crate indexes
//! buffers with offsets from the file; it validates most of them, zero-count
//! accessors are skipped before they reach it, and any reading failure it still does
//! not catch is turned into a [`ModelError::Gltf`] instead of a panic.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use glam::{DMat4, DVec3, Vec3};
use gltf::mesh::Mode;

use super::builder::{MeshPart, ModelBuilder};
use super::error::{file_label, ModelError};
use super::gltf_decode::{decode, Decoded};
use super::gltf_extensions::{self, ParseFailure};
use super::gltf_files::{decode_image, read_buffers};
use super::gltf_primitive::PrimitiveSource;
use super::light::intensity_from_lux;
use super::load::LoadOptions;
use super::model::{FileProjection, Material, Model};
use super::motion::load::{Instance, RigBuilder};
use super::motion::repair;
use super::texture::from_gltf_image;

/// Loads a `.gltf` (external buffers and images resolved next to it, or data:
/// URIs) or `.glb` file.
pub(crate) fn load_gltf_path(
    bytes: &[u8],
    path: &Path,
    options: &LoadOptions,
) -> Result<Model, ModelError> {
    let file = file_label(path);
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    let source = Source {
        bytes,
        base: Some(&base),
        file: &file,
        name: &model_name(path),
    };
    load(&source, options)
}

/// Loads a self-contained glTF from memory: a `.glb`, or a `.gltf` whose buffers
/// and images are data: URIs. There is no folder to resolve external files in: an
/// external buffer is an error, an external image a warning (drawn untextured).
/// `name_hint` names the model in messages.
pub(crate) fn load_gltf_bytes(
    bytes: &[u8],
    name_hint: &str,
    options: &LoadOptions,
) -> Result<Model, ModelError> {
    let source = Source {
        bytes,
        base: None,
        file: name_hint,
        name: &model_name(Path::new(name_hint)),
    };
    load(&source, options)
}

/// A glTF file to load: its bytes, the folder its relative URIs resolve in (none for
/// one from memory), how messages name it, and the model's name.
struct Source<'a> {
    bytes: &'a [u8],
    base: Option<&'a Path>,
    file: &'a str,
    name: &'a str,
}

fn model_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_owned())
}

pub(super) fn gltf_error(file: &str, message: impl Into<String>) -> ModelError {
    ModelError::Gltf {
        file: file.to_owned(),
        message: message.into(),
    }
}

/// Runs the loader, turning a panic inside the `gltf` crate (it slices buffers with
/// offsets from the file) into an error, so a hostile file cannot crash the app.
fn load(source: &Source<'_>, options: &LoadOptions) -> Result<Model, ModelError> {
    let file = source.file;
    match catch_unwind(AssertUnwindSafe(|| load_unguarded(source, options))) {
        Ok(result) => result,
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown failure".to_owned());
            Err(gltf_error(
                file,
                format!("the file's data is inconsistent and could not be read ({what})"),
            ))
        }
    }
}

/// Explains a `gltf::Error` from parsing the container and JSON.
fn describe_parse_error(e: &gltf::Error) -> String {
    match e {
        gltf::Error::Binary(b) => format!("corrupt or truncated GLB: {b}"),
        gltf::Error::Deserialize(j) => format!("the JSON does not parse: {j}"),
        gltf::Error::Validation(_) => format!("the document is not valid glTF 2.0: {e}"),
        gltf::Error::Io(io) => format!("cannot read: {io}"),
        other => other.to_string(),
    }
}

/// Checks what the `gltf` crate would panic on before validating (found by
/// `tests/fuzz.rs`): a GLB header whose length is shorter than the header itself, and
/// a primitive attribute naming an accessor that does not exist.
fn precheck(bytes: &[u8]) -> Result<(), String> {
    let json: &[u8] = if bytes.starts_with(b"glTF") {
        let word = |at: usize| {
            bytes
                .get(at..at + 4)
                .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as usize)
        };
        match (word(8), word(12)) {
            (Some(length), _) if length < 12 => {
                return Err(format!(
                    "corrupt or truncated GLB: the header gives a length of {length} bytes, less than the 12-byte header"
                ));
            }
            (Some(_), Some(chunk)) => bytes
                .get(20..20usize.saturating_add(chunk))
                .unwrap_or_default(),
            _ => return Ok(()),
        }
    } else {
        bytes
    };
    // Only a document that parses is looked at; the crate reports the rest itself.
    let Ok(root) = serde_json::from_slice::<serde_json::Value>(json) else {
        return Ok(());
    };
    let accessors = root["accessors"].as_array().map_or(0, Vec::len);
    for (m, mesh) in root["meshes"].as_array().into_iter().flatten().enumerate() {
        for (p, prim) in mesh["primitives"]
            .as_array()
            .into_iter()
            .flatten()
            .enumerate()
        {
            for (name, index) in prim["attributes"].as_object().into_iter().flatten() {
                if let Some(i) = index.as_u64().filter(|&i| i as usize >= accessors) {
                    return Err(format!(
                        "mesh {m} primitive {p}: attribute {name} refers to accessor {i}, but the file has {accessors} accessors"
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Parses the file and reads its buffers, refuses extensions it cannot honour, then
/// adds its materials and walks its node tree into the model. (Panics in the `gltf`
/// crate are caught by [`load`].)
fn load_unguarded(source: &Source<'_>, options: &LoadOptions) -> Result<Model, ModelError> {
    let Source {
        bytes,
        base,
        file,
        name,
    } = *source;
    precheck(bytes).map_err(|m| gltf_error(file, m))?;
    let prepared = gltf_extensions::parse(bytes).map_err(|e| match e {
        ParseFailure::Gltf(e) => gltf_error(file, describe_parse_error(&e)),
        ParseFailure::Required { ref extension, .. } => ModelError::UnsupportedExtension {
            file: file.to_owned(),
            extension: extension.clone(),
            message: e.to_string(),
        },
    })?;
    let repair::Parsed {
        document,
        blob,
        warnings: repair_warnings,
        original_channels,
    } = prepared.parsed;
    let (buffers, buffer_warnings) =
        read_buffers(&document, base, blob, bytes.len() as u64, options, file)?;
    let Decoded {
        document,
        buffers,
        warnings: decode_warnings,
    } = decode(document, buffers, bytes.len() as u64, options.max_bytes)
        .map_err(|m| gltf_error(file, m))?;

    let mut b = ModelBuilder::new(name, file);
    for warning in prepared
        .warnings
        .into_iter()
        .chain(buffer_warnings)
        .chain(decode_warnings)
        .chain(repair_warnings)
    {
        b.warn(warning);
    }

    let mut textures = ImageTextures {
        base,
        buffers: &buffers,
        options,
        of_image: HashMap::new(),
    };
    add_materials(&mut b, &document, &mut textures);

    let roots: Vec<usize> = scene_roots(&mut b, &document)
        .iter()
        .map(|n| n.index())
        .collect();
    let input_bytes = buffers.iter().map(|d| d.0.len() as u64).sum::<u64>() + bytes.len() as u64;
    let mut rig = RigBuilder::new(
        &document,
        &roots,
        &buffers,
        file,
        input_bytes,
        options.max_bytes,
    );
    rig.read_clips(&mut b, &document, &original_channels)?;
    let mut walk = NodeWalk::new(file, &buffers, b.material_count() as u32);
    walk.visit(&mut b, &document, &mut rig)?;
    walk.report(&mut b, rig.tree().revisits())?;
    let (mut model, order) = b.build_with_order()?;
    rig.finish(&mut model, &order);
    Ok(model)
}

/// The textures made from the file's images. Each image is decoded lazily, when a
/// material first uses it, and once: a second material using it shares the texture,
/// and an image that failed is not tried (nor warned about) again.
struct ImageTextures<'a> {
    base: Option<&'a Path>,
    buffers: &'a [gltf::buffer::Data],
    options: &'a LoadOptions,
    /// Image index → its texture in the builder, `None` where it could not be loaded.
    of_image: HashMap<usize, Option<u32>>,
}

impl ImageTextures<'_> {
    /// The texture for `image`, or `None` (with a warning, drawn untextured) when it
    /// cannot be loaded.
    fn texture_for(&mut self, b: &mut ModelBuilder, image: gltf::Image<'_>) -> Option<u32> {
        if let Some(&t) = self.of_image.get(&image.index()) {
            return t;
        }
        let label = image_label(&image);
        let decoded = decode_image(&image, self.base, self.buffers, self.options)
            .and_then(|data| from_gltf_image(&data, label.clone()));
        let t = match decoded {
            Ok(tex) => Some(b.add_texture(tex)),
            Err(e) => {
                b.warn(format!(
                    "texture '{label}' could not be loaded ({e}); drawn untextured"
                ));
                None
            }
        };
        self.of_image.insert(image.index(), t);
        t
    }
}

/// Names an image in warnings: its name, else its file's URI (a data: URI says
/// nothing), else its index.
fn image_label(image: &gltf::Image<'_>) -> String {
    image
        .name()
        .map(str::to_owned)
        .or_else(|| match image.source() {
            gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                Some(uri.to_owned())
            }
            _ => None,
        })
        .unwrap_or_else(|| format!("image {}", image.index()))
}

/// Adds one material per document material, in the document's order, so that a
/// primitive's material index is its index in the builder too.
fn add_materials(
    b: &mut ModelBuilder,
    document: &gltf::Document,
    textures: &mut ImageTextures<'_>,
) {
    for mat in document.materials() {
        let pbr = mat.pbr_metallic_roughness();
        let texture = pbr
            .base_color_texture()
            .and_then(|info| textures.texture_for(b, info.texture().source()));
        b.add_material(Material {
            name: mat
                .name()
                .map(str::to_owned)
                .unwrap_or_else(|| format!("material {}", mat.index().unwrap_or(0))),
            base_color: pbr.base_color_factor(),
            texture,
        });
    }
}

/// The nodes the walk starts from: the root nodes of the default scene, or of the
/// first scene; in a file without a scene, every node that is no node's child (with
/// a warning, when there are any).
fn scene_roots<'d>(b: &mut ModelBuilder, document: &'d gltf::Document) -> Vec<gltf::Node<'d>> {
    if let Some(scene) = document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        return scene.nodes().collect();
    }
    let mut is_child = vec![false; document.nodes().count()];
    for n in document.nodes() {
        for c in n.children() {
            if let Some(slot) = is_child.get_mut(c.index()) {
                *slot = true;
            }
        }
    }
    let roots: Vec<_> = document.nodes().filter(|n| !is_child[n.index()]).collect();
    if !roots.is_empty() {
        b.warn("the file has no scene; drawing all root nodes".to_owned());
    }
    roots
}

/// A camera's projection as the file gives it.
fn file_projection(camera: &gltf::Camera<'_>) -> FileProjection {
    match camera.projection() {
        gltf::camera::Projection::Perspective(p) => FileProjection::Perspective {
            yfov_rad: p.yfov(),
            aspect: p.aspect_ratio(),
            znear: p.znear(),
            zfar: p.zfar(),
        },
        gltf::camera::Projection::Orthographic(o) => FileProjection::Orthographic {
            xmag: o.xmag(),
            ymag: o.ymag(),
            znear: o.znear(),
            zfar: o.zfar(),
        },
    }
}

/// The walk down the node tree: what it needs from the file, what it keeps between
/// nodes, and the counts behind the warnings it gives at the end
/// ([`NodeWalk::report`]).
struct NodeWalk<'a> {
    file: &'a str,
    buffers: &'a [gltf::buffer::Data],
    /// How many materials the document has: a primitive with no material, or an
    /// index past them, gets the default grey one.
    doc_material_count: u32,
    /// The default grey material, added when a primitive first needs it.
    default_material: Option<u32>,
    /// Primitives not drawn for their mode (points, lines, …), by mode.
    skipped_modes: HashMap<String, usize>,
    /// Point and spot lights, which are not used.
    ignored_lights: usize,
    /// Primitives added to the model.
    primitives_seen: usize,
}

impl<'a> NodeWalk<'a> {
    fn new(file: &'a str, buffers: &'a [gltf::buffer::Data], doc_material_count: u32) -> Self {
        Self {
            file,
            buffers,
            doc_material_count,
            default_material: None,
            skipped_modes: HashMap::new(),
            ignored_lights: 0,
            primitives_seen: 0,
        }
    }

    /// Visits the scene's nodes in the order of `rig`'s tree (depth first from the
    /// roots, in the file's order; glTF nodes form a tree, and a file that breaks this,
    /// with a cycle or a node under two parents, has each node visited once), and adds
    /// each node's light, camera and mesh, placed by its rest world transform.
    fn visit(
        &mut self,
        b: &mut ModelBuilder,
        document: &gltf::Document,
        rig: &mut RigBuilder<'_>,
    ) -> Result<(), ModelError> {
        let nodes: Vec<gltf::Node<'_>> = document.nodes().collect();
        let order = rig.tree().scene_order().to_vec();
        for index in order {
            let Some(node) = nodes.get(index as usize) else {
                continue;
            };
            let world = rig.tree().rest_world(node.index());
            if let Some(light) = node.light() {
                self.add_light(b, &light, world);
            }
            if let Some(camera) = node.camera() {
                b.add_camera(world, file_projection(&camera));
            }
            let Some(mesh) = node.mesh() else { continue };
            let instance = rig.instance(b, node, &mesh)?;
            self.add_mesh_instance(b, &mesh, rig, &instance)?;
        }
        Ok(())
    }

    /// Adds a directional light shining down the node's −Z; counts any other kind.
    fn add_light(
        &mut self,
        b: &mut ModelBuilder,
        light: &gltf::khr_lights_punctual::Light<'_>,
        world: DMat4,
    ) {
        match light.kind() {
            gltf::khr_lights_punctual::Kind::Directional => {
                let dir = world.transform_vector3(DVec3::NEG_Z);
                let color = Vec3::from_array(light.color()) * intensity_from_lux(light.intensity());
                b.add_light(dir, color);
            }
            _ => self.ignored_lights += 1,
        }
    }

    /// Adds every triangle primitive of one instance of `mesh`, placed by `rig`
    /// (its node, or its skin's joints); other modes are counted, unreadable
    /// primitives skipped with a warning.
    fn add_mesh_instance(
        &mut self,
        b: &mut ModelBuilder,
        mesh: &gltf::Mesh<'_>,
        rig: &mut RigBuilder<'_>,
        instance: &Instance,
    ) -> Result<(), ModelError> {
        let mesh_name = mesh
            .name()
            .map(|n| format!("mesh '{n}'"))
            .unwrap_or_else(|| format!("mesh {}", mesh.index()));
        for prim in mesh.primitives() {
            let label = format!("{mesh_name} primitive {}", prim.index());
            if prim.mode() != Mode::Triangles {
                *self
                    .skipped_modes
                    .entry(format!("{:?}", prim.mode()))
                    .or_default() += 1;
                continue;
            }
            let source = PrimitiveSource {
                prim: &prim,
                buffers: self.buffers,
                label: &label,
                file: self.file,
            };
            let Some(local) = source.read(b)? else {
                continue;
            };
            let part = rig.place(b, instance, &prim, local, &label)?;
            let material = self.material_index(b, &prim.material());
            b.add_mesh(MeshPart {
                label: &label,
                material,
                positions: &part.positions,
                normals: part.normals.as_deref(),
                uvs: part.uvs.as_deref(),
                indices: part.indices.as_deref(),
                flip_winding: instance.mirrored(),
            })?;
            self.primitives_seen += 1;
        }
        Ok(())
    }

    /// The builder's index of a primitive's material: the document's own, or the
    /// default grey one for a primitive without a (valid) material.
    fn material_index(&mut self, b: &mut ModelBuilder, material: &gltf::Material<'_>) -> u32 {
        match material.index() {
            Some(i) if (i as u32) < self.doc_material_count => i as u32,
            _ => *self
                .default_material
                .get_or_insert_with(|| b.add_material(Material::default_grey())),
        }
    }

    /// Gives the warnings the walk saved for its end (`revisits`: the nodes the walk
    /// reached again), and refuses a scene in which
    /// no triangle primitive could be read (naming the warnings that say why).
    fn report(self, b: &mut ModelBuilder, revisits: usize) -> Result<(), ModelError> {
        if revisits > 0 {
            b.warn(format!(
                "the node hierarchy is not a tree ({revisits} nodes reached more than once, or in a cycle); each node is drawn once"
            ));
        }
        for (mode, n) in self.skipped_modes {
            b.warn(format!(
                "skipped {n} primitives in mode {mode} (only triangles are drawn)"
            ));
        }
        if self.ignored_lights > 0 {
            b.warn(format!(
                "ignored {} point/spot lights (only directional lights are used)",
                self.ignored_lights
            ));
        }
        if self.primitives_seen == 0 {
            let mut detail = "; the scene has no readable triangle primitives".to_owned();
            if !b.warnings().is_empty() {
                detail.push_str(&format!(" ({})", b.warnings().join("; ")));
            }
            return Err(ModelError::NoTriangles {
                file: self.file.to_owned(),
                detail,
            });
        }
        Ok(())
    }
}
