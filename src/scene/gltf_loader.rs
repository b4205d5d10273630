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
//! to the uvs. Buffers and images in external files must be regular files; only a
//! buffer's declared `byteLength` is read, and an image file over 256 MiB is refused.
//!
//! A required extension that is neither implemented nor harmless to ignore (Draco,
//! meshopt, `KHR_mesh_quantization` — the `gltf` crate does not decode quantized
//! accessors — or any unknown one) is an error naming it. The `gltf` crate indexes
//! buffers with offsets from the file; it validates most of them, zero-count
//! accessors are skipped before they reach it, and any reading failure it still does
//! not catch is turned into a [`ModelError::Gltf`] instead of a panic.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use glam::{DMat3, DMat4, DVec3, Vec3};
use gltf::mesh::Mode;

use super::builder::{MeshPart, ModelBuilder};
use super::error::{file_label, ModelError};
use super::light::intensity_from_lux;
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
pub(crate) fn load_gltf_path(path: &Path) -> Result<Model, ModelError> {
    let file = file_label(path);
    let bytes = std::fs::read(path).map_err(|e| ModelError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    load(&bytes, Some(&base), &file, &model_name(path))
}

/// Loads a self-contained glTF from memory: a `.glb`, or a `.gltf` whose buffers
/// and images are data: URIs. There is no folder to resolve external files in: an
/// external buffer is an error, an external image a warning (drawn untextured).
/// `name_hint` names the model in messages.
pub(crate) fn load_gltf_bytes(bytes: &[u8], name_hint: &str) -> Result<Model, ModelError> {
    load(bytes, None, name_hint, &model_name(Path::new(name_hint)))
}

fn model_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_owned())
}

fn gltf_error(file: &str, message: impl Into<String>) -> ModelError {
    ModelError::Gltf {
        file: file.to_owned(),
        message: message.into(),
    }
}

/// Runs the loader, turning a panic inside the `gltf` crate (it slices buffers with
/// offsets from the file) into an error, so a hostile file cannot crash the app.
fn load(bytes: &[u8], base: Option<&Path>, file: &str, name: &str) -> Result<Model, ModelError> {
    match catch_unwind(AssertUnwindSafe(|| load_unguarded(bytes, base, file, name))) {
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

/// Names the buffer that failed to load, for a useful message.
fn describe_buffer_error(doc: &gltf::Document, base: Option<&Path>, e: &gltf::Error) -> String {
    if let gltf::Error::BufferLength {
        buffer,
        expected,
        actual,
    } = e
    {
        return format!(
            "buffer {buffer} has {actual} bytes but declares {expected} (is the file truncated?)"
        );
    }
    for buffer in doc.buffers() {
        match buffer.source() {
            gltf::buffer::Source::Uri(uri) if !uri.starts_with("data:") => match base {
                None => {
                    return format!(
                        "buffer {} refers to the external file '{uri}', which cannot be resolved when loading from memory",
                        buffer.index()
                    );
                }
                Some(dir) => {
                    let path = dir.join(uri);
                    if !path.is_file() {
                        return format!(
                            "buffer {} refers to '{uri}', which was not found ({}): {e}",
                            buffer.index(),
                            path.display()
                        );
                    }
                }
            },
            gltf::buffer::Source::Bin if e.to_string().contains("binary") => {
                return format!(
                    "buffer {} refers to the GLB's BIN chunk, which is missing",
                    buffer.index()
                );
            }
            _ => {}
        }
    }
    format!("cannot load the buffers: {e}")
}

/// The file an external (not `data:`) URI names, resolved against `base`; `None`
/// for `data:` URIs and schemes the `gltf` crate refuses itself.
fn external_path(base: &Path, uri: &str) -> Option<PathBuf> {
    if uri.starts_with("data:") {
        return None;
    }
    if let Some(rest) = uri
        .strip_prefix("file://")
        .or_else(|| uri.strip_prefix("file:"))
    {
        return Some(PathBuf::from(percent_decode(rest)));
    }
    if uri.contains(':') {
        return None;
    }
    Some(base.join(percent_decode(uri)))
}

/// `%20` → ` ` (URIs in glTF are percent-encoded); malformed escapes are kept as
/// written, and bytes that are not UTF-8 are replaced, so any URI decodes.
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Opens an external file a glTF refers to, refusing what is not a regular file (a
/// device, a FIFO, a folder: reading one could block or never end).
fn open_regular(path: &Path, what: &str, uri: &str) -> Result<std::fs::File, String> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => {}
        Ok(_) => {
            return Err(format!(
                "{what} refers to '{uri}' ({}), which is not a regular file",
                path.display()
            ));
        }
        Err(e) => {
            return Err(format!(
                "{what} refers to '{uri}', which was not found ({}): {e}",
                path.display()
            ));
        }
    }
    std::fs::File::open(path).map_err(|e| format!("{what}: cannot open '{uri}': {e}"))
}

/// Reads every buffer: the GLB's BIN chunk, `data:` URIs, or external files. An
/// external file must be a regular file and only its declared `byteLength` is read,
/// so a `uri` naming a huge file costs no more than the file says.
fn read_buffers(
    document: &gltf::Document,
    base: Option<&Path>,
    mut blob: Option<Vec<u8>>,
    file: &str,
) -> Result<Vec<gltf::buffer::Data>, ModelError> {
    use std::io::Read;
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let what = format!("buffer {}", buffer.index());
        let external = match (buffer.source(), base) {
            (gltf::buffer::Source::Uri(uri), Some(dir)) => {
                external_path(dir, uri).map(|p| (p, uri))
            }
            _ => None,
        };
        let mut data = match external {
            Some((path, uri)) => {
                let f = open_regular(&path, &what, uri).map_err(|m| gltf_error(file, m))?;
                let mut data = Vec::new();
                f.take(buffer.length() as u64)
                    .read_to_end(&mut data)
                    .map_err(|e| gltf_error(file, format!("{what}: cannot read '{uri}': {e}")))?;
                data
            }
            None => {
                gltf::buffer::Data::from_source_and_blob(buffer.source(), base, &mut blob)
                    .map_err(|e| gltf_error(file, describe_buffer_error(document, base, &e)))?
                    .0
            }
        };
        if data.len() < buffer.length() {
            let e = gltf::Error::BufferLength {
                buffer: buffer.index(),
                expected: buffer.length(),
                actual: data.len(),
            };
            return Err(gltf_error(file, describe_buffer_error(document, base, &e)));
        }
        while data.len() % 4 != 0 {
            data.push(0);
        }
        buffers.push(gltf::buffer::Data(data));
    }
    Ok(buffers)
}

/// An image file larger than this is not read (a texture this renderer can use is
/// far smaller; the limit keeps a wrong `uri` from reading gigabytes).
const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// Checks an external image before the `gltf` crate reads it whole: a regular file
/// of at most [`MAX_IMAGE_FILE_BYTES`].
fn check_image_source(image: &gltf::Image<'_>, base: Option<&Path>) -> Result<(), String> {
    let (gltf::image::Source::Uri { uri, .. }, Some(dir)) = (image.source(), base) else {
        return Ok(());
    };
    let Some(path) = external_path(dir, uri) else {
        return Ok(());
    };
    let f = open_regular(&path, &format!("image {}", image.index()), uri)?;
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    if len > MAX_IMAGE_FILE_BYTES {
        return Err(format!(
            "'{uri}' has {len} bytes, more than the {} MiB an image may have",
            MAX_IMAGE_FILE_BYTES >> 20
        ));
    }
    Ok(())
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
    file: &str,
    name: &str,
) -> Result<Model, ModelError> {
    precheck(bytes).map_err(|m| gltf_error(file, m))?;
    let gltf::Gltf { document, blob } =
        gltf::Gltf::from_slice(bytes).map_err(|e| gltf_error(file, describe_parse_error(&e)))?;
    let buffers = read_buffers(&document, base, blob, file)?;

    let mut b = ModelBuilder::new(name, file);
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
        let decoded = check_image_source(&image, base)
            .and_then(|()| {
                gltf::image::Data::from_source(image.source(), base, &buffers)
                    .map_err(|e| e.to_string())
            })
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
                    (Some(acc), Some((nm, _))) if accessor_readable(&acc) => {
                        reader.read_normals().map(|it| {
                            it.map(|n| {
                                (nm * Vec3::from_array(n).as_dvec3())
                                    .normalize_or_zero()
                                    .as_vec3()
                            })
                            .collect()
                        })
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
                Some(acc) if accessor_readable(&acc) => {
                    reader.read_tex_coords(uv_set).map(|t| match &uv_transform {
                        Some(tt) => t
                            .into_f32()
                            .map(|uv| transform_uv(uv, tt.offset(), tt.rotation(), tt.scale()))
                            .collect(),
                        None => t.into_f32().collect(),
                    })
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
