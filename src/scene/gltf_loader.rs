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
//! What is not: skins and animations. A skinned mesh (the Fox) is drawn in its
//! bind pose, placed by its node transform alone; morph targets are ignored too.
//! Other primitive modes (points, lines, strips, fans) are skipped with a warning,
//! as are point and spot lights. An image that cannot be loaded is a warning (the
//! material is drawn untextured), not an error.
//!
//! Primitives without `NORMAL` get flat normals (each face its own, as the glTF spec
//! requires). Application-specific attributes (`_NAME`) are ignored. The base colour
//! texture's `KHR_texture_transform` (offset, rotation, scale, texCoord) is applied
//! to the uvs. Buffers and images in external files must be regular files inside the
//! model's folder (unless [`LoadOptions::confinement`] allows more); the buffers'
//! declared sizes must fit [`LoadOptions::max_bytes`], only a buffer's declared
//! `byteLength` is read, and an image file over 256 MiB is refused.
//!
//! A required extension that is neither implemented nor harmless to ignore (Draco,
//! meshopt, `KHR_mesh_quantization` — the `gltf` crate does not decode quantized
//! accessors — or any unknown one) is an error naming it. The `gltf` crate indexes
//! buffers with offsets from the file; it validates most of them, zero-count
//! accessors are skipped before they reach it, and any reading failure it still does
//! not catch is turned into a [`ModelError::Gltf`] instead of a panic.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use glam::{DMat3, DMat4, DVec3, Vec3};
use gltf::mesh::Mode;

use super::builder::{MeshPart, ModelBuilder};
use super::error::{file_label, ModelError};
use super::gltf_files::{decode_image, read_buffers};
use super::light::intensity_from_lux;
use super::load::LoadOptions;
use super::model::{FileProjection, Material, Model};
use super::normals;
use super::texture::from_gltf_image;

/// Required extensions that change how geometry is stored: without them the
/// accessors cannot be read, so such files are rejected with a clear message.
const GEOMETRY_EXTENSIONS: [&str; 3] = [
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_mesh_quantization",
];

/// Required extensions this loader implements (lights, uv transforms) or whose
/// absence only changes shading details this renderer does not use anyway. Any other
/// required extension is refused: the file says it cannot be drawn without it.
const SUPPORTED_EXTENSIONS: [&str; 8] = [
    "KHR_lights_punctual",
    "KHR_texture_transform",
    "KHR_materials_unlit",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_volume",
];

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
    load(bytes, Some(&base), options, &file, &model_name(path))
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
    load(
        bytes,
        None,
        options,
        name_hint,
        &model_name(Path::new(name_hint)),
    )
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
fn load(
    bytes: &[u8],
    base: Option<&Path>,
    options: &LoadOptions,
    file: &str,
    name: &str,
) -> Result<Model, ModelError> {
    match catch_unwind(AssertUnwindSafe(|| {
        load_unguarded(bytes, base, options, file, name)
    })) {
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

/// `uv` moved by `KHR_texture_transform`: scale, then rotate, then offset (the
/// extension's `T * R * S`).
fn transform_uv(uv: [f32; 2], offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> [f32; 2] {
    let (sin, cos) = rotation.sin_cos();
    let (u, v) = (uv[0] * scale[0], uv[1] * scale[1]);
    [
        cos * u + sin * v + offset[0],
        -sin * u + cos * v + offset[1],
    ]
}

/// A vertex attribute a primitive can do without (normals, uvs), for the warning that
/// names it when its data cannot be read whole, and what is used instead.
struct OptionalAttribute<'a> {
    label: &'a str,
    name: &'a str,
    instead: &'a str,
}

impl OptionalAttribute<'_> {
    /// `read` when it has one value per vertex; otherwise a warning (an accessor whose
    /// data lies outside its buffer, or whose count is not the vertex count, would be
    /// silently replaced or read short) and `None`.
    fn whole<T>(
        &self,
        b: &mut ModelBuilder,
        read: Option<Vec<T>>,
        vertices: usize,
    ) -> Option<Vec<T>> {
        let problem = match &read {
            None => {
                "its data cannot be read (empty, no buffer view, or outside its buffer)".to_owned()
            }
            Some(values) if values.len() != vertices => {
                format!("it has {} values for {vertices} vertices", values.len())
            }
            Some(_) => return read,
        };
        b.warn(format!(
            "{}: {} is not used: {problem}; {}",
            self.label, self.name, self.instead
        ));
        None
    }
}

/// An accessor is safe to hand to the crate's reader when it has elements (a
/// zero count would underflow its end computation) and, if sparse, a non-empty
/// substitution list.
fn accessor_readable(acc: &gltf::Accessor<'_>) -> bool {
    acc.count() > 0 && acc.sparse().is_none_or(|s| s.count() > 0)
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

fn load_unguarded(
    bytes: &[u8],
    base: Option<&Path>,
    options: &LoadOptions,
    file: &str,
    name: &str,
) -> Result<Model, ModelError> {
    precheck(bytes).map_err(|m| gltf_error(file, m))?;
    let gltf::Gltf { document, blob } =
        gltf::Gltf::from_slice(bytes).map_err(|e| gltf_error(file, describe_parse_error(&e)))?;
    let (buffers, buffer_warnings) =
        read_buffers(&document, base, blob, bytes.len() as u64, options, file)?;

    let mut b = ModelBuilder::new(name, file);
    for warning in buffer_warnings {
        b.warn(warning);
    }
    for ext in document.extensions_required() {
        if GEOMETRY_EXTENSIONS.contains(&ext) {
            return Err(gltf_error(
                file,
                format!(
                    "the file requires the extension {ext}, which is not supported (re-export it without mesh compression or quantization)"
                ),
            ));
        }
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            return Err(gltf_error(
                file,
                format!(
                    "the file requires the extension {ext}, which is not supported (supported: {})",
                    SUPPORTED_EXTENSIONS.join(", ")
                ),
            ));
        }
    }

    // Images: decode each one lazily, once, when a material uses it.
    let mut texture_of_image: HashMap<usize, Option<u32>> = HashMap::new();
    let mut texture_for = |b: &mut ModelBuilder, image: gltf::Image<'_>| -> Option<u32> {
        if let Some(&t) = texture_of_image.get(&image.index()) {
            return t;
        }
        let label = image
            .name()
            .map(str::to_owned)
            .or_else(|| match image.source() {
                gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                    Some(uri.to_owned())
                }
                _ => None,
            })
            .unwrap_or_else(|| format!("image {}", image.index()));
        let decoded = decode_image(&image, base, &buffers, options)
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
        texture_of_image.insert(image.index(), t);
        t
    };

    // Materials, one per document material, same indices.
    for mat in document.materials() {
        let pbr = mat.pbr_metallic_roughness();
        let texture = pbr
            .base_color_texture()
            .and_then(|info| texture_for(&mut b, info.texture().source()));
        b.add_material(Material {
            name: mat
                .name()
                .map(str::to_owned)
                .unwrap_or_else(|| format!("material {}", mat.index().unwrap_or(0))),
            base_color: pbr.base_color_factor(),
            texture,
        });
    }
    let doc_material_count = b.material_count() as u32;
    let mut default_material: Option<u32> = None;

    // Nodes to visit.
    let roots: Vec<gltf::Node<'_>> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().collect(),
        None => {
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
    };

    let mut skipped_modes: HashMap<String, usize> = HashMap::new();
    let mut ignored_lights = 0usize;
    let mut skins = 0usize;
    let mut primitives_seen = 0usize;
    let mut stack: Vec<(gltf::Node<'_>, DMat4)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, DMat4::IDENTITY))
        .collect();
    // glTF nodes form a tree (one parent each); a file that breaks this (a cycle,
    // or a node under two parents) must not loop or explode, so each node is
    // visited once.
    let mut visited = vec![false; document.nodes().count()];
    let mut revisits = 0usize;
    while let Some((node, parent)) = stack.pop() {
        match visited.get_mut(node.index()) {
            Some(seen) if !*seen => *seen = true,
            _ => {
                revisits += 1;
                continue;
            }
        }
        let local = glam::Mat4::from_cols_array_2d(&node.transform().matrix()).as_dmat4();
        let world = parent * local;
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child, world));
        }

        if let Some(light) = node.light() {
            match light.kind() {
                gltf::khr_lights_punctual::Kind::Directional => {
                    let dir = world.transform_vector3(DVec3::NEG_Z);
                    let color =
                        Vec3::from_array(light.color()) * intensity_from_lux(light.intensity());
                    b.add_light(dir, color);
                }
                _ => ignored_lights += 1,
            }
        }
        if let Some(camera) = node.camera() {
            let projection = match camera.projection() {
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
            };
            b.add_camera(world, projection);
        }
        let Some(mesh) = node.mesh() else { continue };
        if node.skin().is_some() {
            skins += 1;
        }
        let normal_matrix = {
            let m3 = DMat3::from_mat4(world);
            let det = m3.determinant();
            if det.is_finite() && det.abs() > 1e-300 {
                Some((m3.inverse().transpose(), det < 0.0))
            } else {
                None
            }
        };
        let flip = normal_matrix.is_some_and(|(_, f)| f);
        let mesh_name = mesh
            .name()
            .map(|n| format!("mesh '{n}'"))
            .unwrap_or_else(|| format!("mesh {}", mesh.index()));

        for prim in mesh.primitives() {
            let label = format!("{mesh_name} primitive {}", prim.index());
            if prim.mode() != Mode::Triangles {
                *skipped_modes
                    .entry(format!("{:?}", prim.mode()))
                    .or_default() += 1;
                continue;
            }
            let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else {
                b.warn(format!("{label} has no POSITION attribute and was skipped"));
                continue;
            };
            if !accessor_readable(&pos_acc) {
                b.warn(format!(
                    "{label} has an empty POSITION accessor and was skipped"
                ));
                continue;
            }
            // A buffer view whose stride is shorter than one element would make the
            // crate read overlapping elements (a debug assertion in it).
            let short_stride = prim
                .attributes()
                .map(|(_, a)| a)
                .chain(prim.indices())
                .find(|a| {
                    a.view()
                        .and_then(|v| v.stride())
                        .is_some_and(|stride| stride < a.size())
                });
            if let Some(acc) = short_stride {
                return Err(gltf_error(
                    file,
                    format!(
                        "{label}: accessor {} has {}-byte elements but its buffer view's byteStride is {}",
                        acc.index(),
                        acc.size(),
                        acc.view().and_then(|v| v.stride()).unwrap_or(0)
                    ),
                ));
            }
            for (semantic, acc) in [
                ("POSITION", Some(pos_acc.clone())),
                ("NORMAL", prim.get(&gltf::Semantic::Normals)),
            ] {
                if let Some(acc) = acc
                    .as_ref()
                    .filter(|a| a.dimensions() != gltf::accessor::Dimensions::Vec3)
                {
                    return Err(gltf_error(
                        file,
                        format!(
                            "{label}: {semantic} is a {:?} accessor; glTF requires VEC3",
                            acc.dimensions()
                        ),
                    ));
                }
                if let Some(acc) = acc.filter(|a| a.data_type() != gltf::accessor::DataType::F32) {
                    // Integer positions or normals need KHR_mesh_quantization, which
                    // this loader does not decode: refuse rather than read garbage.
                    return Err(gltf_error(
                        file,
                        format!(
                            "{label}: {semantic} uses component type {:?}; only float is supported (KHR_mesh_quantization is not)",
                            acc.data_type()
                        ),
                    ));
                }
            }
            let reader = prim.reader(|buf| buffers.get(buf.index()).map(|d| d.0.as_slice()));
            let Some(positions) = reader.read_positions() else {
                return Err(gltf_error(
                    file,
                    format!(
                        "{label}: the POSITION data cannot be read (no buffer view, or it lies outside its buffer)"
                    ),
                ));
            };
            let positions: Vec<DVec3> = positions
                .map(|p| world.transform_point3(Vec3::from_array(p).as_dvec3()))
                .collect();
            if positions.len() != pos_acc.count() {
                return Err(gltf_error(
                    file,
                    format!(
                        "{label}: POSITION has {} of its {} elements",
                        positions.len(),
                        pos_acc.count()
                    ),
                ));
            }

            let normals: Option<Vec<Vec3>> =
                match (prim.get(&gltf::Semantic::Normals), normal_matrix) {
                    (Some(acc), Some((nm, _))) => {
                        let read = accessor_readable(&acc)
                            .then(|| reader.read_normals())
                            .flatten()
                            .map(|it| {
                                it.map(|n| {
                                    (nm * Vec3::from_array(n).as_dvec3())
                                        .normalize_or_zero()
                                        .as_vec3()
                                })
                                .collect()
                            });
                        let attribute = OptionalAttribute {
                            label: &label,
                            name: "NORMAL",
                            instead: "flat normals are computed instead",
                        };
                        attribute.whole(&mut b, read, positions.len())
                    }
                    _ => None,
                };

            let material = prim.material();
            let base_texture = material.pbr_metallic_roughness().base_color_texture();
            let uv_transform = base_texture
                .as_ref()
                .and_then(|info| info.texture_transform());
            let uv_set = uv_transform
                .as_ref()
                .and_then(|t| t.tex_coord())
                .or_else(|| base_texture.as_ref().map(|info| info.tex_coord()))
                .unwrap_or(0);
            let uvs: Option<Vec<[f32; 2]>> = match prim.get(&gltf::Semantic::TexCoords(uv_set)) {
                // The crate reads float and unsigned normalized uvs; the signed forms
                // of KHR_mesh_quantization would reach an `unreachable!` in it.
                Some(acc) if acc.dimensions() != gltf::accessor::Dimensions::Vec2 => {
                    b.warn(format!(
                        "{label}: TEXCOORD_{uv_set} is a {:?} accessor, not VEC2; uvs set to (0,0)",
                        acc.dimensions()
                    ));
                    None
                }
                Some(acc)
                    if !matches!(
                        acc.data_type(),
                        gltf::accessor::DataType::F32
                            | gltf::accessor::DataType::U8
                            | gltf::accessor::DataType::U16
                    ) =>
                {
                    b.warn(format!(
                        "{label}: TEXCOORD_{uv_set} uses component type {:?}, which is not supported; uvs set to (0,0)",
                        acc.data_type()
                    ));
                    None
                }
                Some(acc) => {
                    let read = accessor_readable(&acc)
                        .then(|| reader.read_tex_coords(uv_set))
                        .flatten()
                        .map(|t| match &uv_transform {
                            Some(tt) => t
                                .into_f32()
                                .map(|uv| transform_uv(uv, tt.offset(), tt.rotation(), tt.scale()))
                                .collect(),
                            None => t.into_f32().collect(),
                        });
                    let name = format!("TEXCOORD_{uv_set}");
                    let attribute = OptionalAttribute {
                        label: &label,
                        name: &name,
                        instead: "uvs set to (0,0)",
                    };
                    attribute.whole(&mut b, read, positions.len())
                }
                _ => {
                    if material
                        .pbr_metallic_roughness()
                        .base_color_texture()
                        .is_some()
                    {
                        b.warn(format!(
                            "{label} has no TEXCOORD_{uv_set} for its base colour texture; uvs set to (0,0)"
                        ));
                    }
                    None
                }
            };

            let indices: Option<Vec<u32>> = match prim.indices() {
                Some(acc) => {
                    if !accessor_readable(&acc) {
                        b.warn(format!(
                            "{label} has an empty index accessor and was skipped"
                        ));
                        continue;
                    }
                    // glTF indices are unsigned; the crate's reader would reach an
                    // `unreachable!` on any other component type.
                    use gltf::accessor::DataType;
                    if !matches!(
                        acc.data_type(),
                        DataType::U8 | DataType::U16 | DataType::U32
                    ) {
                        return Err(gltf_error(
                            file,
                            format!(
                                "{label}: the indices use component type {:?}; glTF indices are unsigned bytes, shorts or ints",
                                acc.data_type()
                            ),
                        ));
                    }
                    match reader.read_indices() {
                        Some(it) => Some(it.into_u32().collect()),
                        None => {
                            return Err(gltf_error(
                                file,
                                format!(
                                    "{label}: the index data cannot be read (no buffer view, or it lies outside its buffer)"
                                ),
                            ));
                        }
                    }
                }
                None => None,
            };

            // Without NORMAL the spec asks for flat normals: unweld every face. (With
            // an index out of range, leave the part as it is: the builder reports it.)
            let (positions, normals, uvs, indices) = match normals {
                Some(n) => (positions, Some(n), uvs, indices),
                None => {
                    let all: Vec<u32> = match indices {
                        Some(i) => i,
                        None => (0..positions.len() as u32).collect(),
                    };
                    if all.iter().any(|&i| i as usize >= positions.len()) {
                        (positions, None, uvs, Some(all))
                    } else {
                        let split = normals::flat_normals(&positions, &all, flip);
                        let uvs = match uvs {
                            Some(uv) if uv.len() == positions.len() => Some(split.gather(&uv)),
                            other => other,
                        };
                        (
                            split.gather(&positions),
                            Some(split.normals),
                            uvs,
                            Some(split.indices),
                        )
                    }
                }
            };

            let material_index = match material.index() {
                Some(i) if (i as u32) < doc_material_count => i as u32,
                _ => *default_material
                    .get_or_insert_with(|| b.add_material(Material::default_grey())),
            };
            b.add_mesh(MeshPart {
                label: &label,
                material: material_index,
                positions: &positions,
                normals: normals.as_deref(),
                uvs: uvs.as_deref(),
                indices: indices.as_deref(),
                flip_winding: flip,
            })?;
            primitives_seen += 1;
        }
    }

    if revisits > 0 {
        b.warn(format!(
            "the node hierarchy is not a tree ({revisits} nodes reached more than once, or in a cycle); each node is drawn once"
        ));
    }
    for (mode, n) in skipped_modes {
        b.warn(format!(
            "skipped {n} primitives in mode {mode} (only triangles are drawn)"
        ));
    }
    if ignored_lights > 0 {
        b.warn(format!(
            "ignored {ignored_lights} point/spot lights (only directional lights are used)"
        ));
    }
    if skins > 0 {
        log::info!(
            "{file}: {skins} skinned mesh instances drawn in bind pose (skins and animations are ignored)"
        );
    }
    if primitives_seen == 0 {
        let mut detail = "; the scene has no readable triangle primitives".to_owned();
        if !b.warnings().is_empty() {
            detail.push_str(&format!(" ({})", b.warnings().join("; ")));
        }
        return Err(ModelError::NoTriangles {
            file: file.to_owned(),
            detail,
        });
    }
    b.build()
}
