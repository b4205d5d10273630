//! Wavefront OBJ + MTL loading through `tobj` (`triangulate`, `single_index`).
//!
//! The OBJ text is checked line by line *before* `tobj` sees it, so every problem
//! is reported with its line number and no input can reach a `tobj` panic (it has
//! index arithmetic that overflows on absurd relative indices, and MTL colour
//! parsing that panics on short `Kd` lines): out-of-range or malformed face
//! indices, unreadable or non-finite positions are [`ModelError`]s; `vt u` is
//! completed to `vt u 0`, vertex colours and `w` are folded away, line (`l`) and
//! one/two-vertex faces are dropped with a warning, and tabs become spaces.
//!
//! Faces with more than three corners (quads, pentagons) are triangulated as fans
//! by `tobj`. Several objects/groups and materials are supported; triangles are
//! grouped per used material. Materials: `Kd` is linearized from sRGB with the
//! exact sRGB curve (the one the GPU applies to sRGB textures; the paper's
//! `pow 2.2` differs by < 0.01), `d` becomes alpha, `map_Kd` is loaded relative to
//! its MTL's folder (backslashes read as separators, `-option value` prefixes
//! skipped, case-insensitive file match as a fallback) and multiplied by `Kd`
//! (a material with a texture and no `Kd` gets white, one with neither the
//! default grey). Only materials some face uses are kept, in order of first use. A
//! missing MTL or texture is a warning and the default material / no texture, never
//! a failure. OBJ `vt` (origin bottom-left) is flipped to the top-left convention
//! of [`crate::scene::Vertex::uv`]; without `vt`, uvs are (0,0).
//!
//! Precision: coordinates are read in `f64` (the pre-scan, and `tobj` with its
//! `use_f64` feature) and only become `f32` after recentring, so an OBJ 1e7 units
//! from the origin keeps its shape, like glTF (whose node offsets are `f64` too).
//!
//! Normals: a mesh without `vn` gets normals smooth within
//! [`LoadOptions::crease_angle_degrees`] (30° by default): a cube is flat-shaded, a
//! sphere smooth, as in Blender's auto smooth.

use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};

use super::builder::{MeshPart, ModelBuilder, MAX_COORDINATE};
use super::error::{file_label, ModelError};
use super::load::{LoadOptions, MAX_MTL_FILE_BYTES};
use super::model::{Material, Model};
use super::normals;
use super::texture::{load_image_file, srgb_to_linear};
use crate::untrusted::{read_file, Confinement};

/// Loads an OBJ file; its MTL libraries and textures are looked up next to it.
pub(crate) fn load_obj_path(
    bytes: &[u8],
    path: &Path,
    options: &LoadOptions,
) -> Result<Model, ModelError> {
    let file = file_label(path);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    load(bytes, Some(&dir), &file, &stem(path), options)
}

/// Loads an OBJ from memory. There is no folder to find MTL libraries in, so a
/// `mtllib` line only produces a warning and the default material is used.
pub(crate) fn load_obj_bytes(
    bytes: &[u8],
    name_hint: &str,
    options: &LoadOptions,
) -> Result<Model, ModelError> {
    load(bytes, None, name_hint, &stem(Path::new(name_hint)), options)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_owned())
}

fn obj_error(file: &str, line: usize, message: impl Into<String>) -> ModelError {
    ModelError::Obj {
        file: file.to_owned(),
        line,
        message: message.into(),
    }
}

/// What the pre-scan learned, plus the text `tobj` will parse.
struct Prescan {
    text: String,
    faces: usize,
    dropped_elements: usize,
    used_material_names: Vec<String>,
}

fn parse_f32(tok: &str) -> Option<f32> {
    tok.parse::<f32>().ok()
}

/// Checks and normalizes the OBJ text; see the module docs for what is rewritten.
fn prescan(src: &str, file: &str) -> Result<Prescan, ModelError> {
    let mut out = String::with_capacity(src.len());
    let (mut nv, mut nvt, mut nvn) = (0usize, 0usize, 0usize);
    let mut faces = 0usize;
    let mut dropped_elements = 0usize;
    let mut used: Vec<String> = Vec::new();
    for (i, raw) in src.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.replace('\t', " ");
        let mut words = line.split_whitespace();
        let keyword = words.next();
        let args: Vec<&str> = words.collect();
        match keyword {
            Some("v") => {
                // f64, and written back in f64 for tobj (its `use_f64` feature): an
                // OBJ 1e7 units from the origin keeps its shape until recentring.
                let nums: Option<Vec<f64>> = args.iter().map(|t| t.parse::<f64>().ok()).collect();
                let Some(nums) = nums.filter(|n| matches!(n.len(), 3 | 4 | 6 | 7)) else {
                    return Err(obj_error(
                        file,
                        line_no,
                        format!(
                            "cannot read the vertex position '{}': expected 3 numbers (optionally w or r g b)",
                            line.trim()
                        ),
                    ));
                };
                let w = if nums.len() == 4 { nums[3] } else { 1.0 };
                if w == 0.0 || !w.is_finite() {
                    return Err(obj_error(
                        file,
                        line_no,
                        format!("vertex {} has an invalid w = {w}", nv + 1),
                    ));
                }
                let p = [nums[0] / w, nums[1] / w, nums[2] / w];
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(obj_error(
                        file,
                        line_no,
                        format!(
                            "vertex {} has a non-finite position ({}, {}, {})",
                            nv + 1,
                            p[0],
                            p[1],
                            p[2]
                        ),
                    ));
                }
                if p.iter().any(|c| c.abs() > MAX_COORDINATE) {
                    return Err(obj_error(
                        file,
                        line_no,
                        format!(
                            "vertex {}: coordinates out of range: its position ({:?}, {:?}, \
                             {:?}) has a coordinate beyond ±{MAX_COORDINATE:.1e}, the \
                             largest 32-bit float",
                            nv + 1,
                            p[0],
                            p[1],
                            p[2]
                        ),
                    ));
                }
                nv += 1;
                // `{:?}` prints the shortest string that round-trips exactly.
                out.push_str(&format!("v {:?} {:?} {:?}\n", p[0], p[1], p[2]));
                continue;
            }
            Some("vt") => {
                let nums: Option<Vec<f32>> = args.iter().map(|t| parse_f32(t)).collect();
                match nums {
                    Some(n) if !n.is_empty() => {
                        nvt += 1;
                        let v = n.get(1).copied().unwrap_or(0.0);
                        out.push_str(&format!("vt {:?} {:?}\n", n[0], v));
                    }
                    _ => {
                        return Err(obj_error(
                            file,
                            line_no,
                            format!("cannot read the texture coordinate '{}'", line.trim()),
                        ));
                    }
                }
                continue;
            }
            Some("vn") => {
                let nums: Option<Vec<f32>> = args.iter().map(|t| parse_f32(t)).collect();
                match nums {
                    Some(n) if n.len() >= 3 => {
                        nvn += 1;
                        out.push_str(&format!("vn {:?} {:?} {:?}\n", n[0], n[1], n[2]));
                    }
                    _ => {
                        return Err(obj_error(
                            file,
                            line_no,
                            format!(
                                "cannot read the normal '{}': expected 3 numbers",
                                line.trim()
                            ),
                        ));
                    }
                }
                continue;
            }
            Some("f") => {
                for tok in &args {
                    check_face_vertex(tok, [nv, nvt, nvn], file, line_no)?;
                }
                if args.len() < 3 {
                    dropped_elements += 1;
                    continue;
                }
                faces += 1;
            }
            Some("l") | Some("p") => {
                dropped_elements += 1;
                continue;
            }
            Some("usemtl") => {
                // The name as tobj reads it: everything after the first space.
                let name = line
                    .trim()
                    .split_once(' ')
                    .map(|(_, n)| n.trim().to_owned())
                    .unwrap_or_default();
                if name.is_empty() {
                    // tobj rejects an empty usemtl; treat it as "no material".
                    continue;
                }
                if !used.contains(&name) {
                    used.push(name);
                }
            }
            _ => {}
        }
        out.push_str(line.trim());
        out.push('\n');
    }
    Ok(Prescan {
        text: out,
        faces,
        dropped_elements,
        used_material_names: used,
    })
}

/// Validates one face corner `v`, `v/vt`, `v//vn` or `v/vt/vn` against the counts
/// of positions, texture coordinates and normals defined so far (OBJ indices are
/// 1-based; negative ones count back from the last element).
fn check_face_vertex(
    tok: &str,
    counts: [usize; 3],
    file: &str,
    line: usize,
) -> Result<(), ModelError> {
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    const PLURALS: [&str; 3] = ["vertices", "texture coordinates", "normals"];
    let parts: Vec<&str> = tok.split('/').collect();
    if parts.len() > 3 || parts[0].is_empty() {
        return Err(obj_error(
            file,
            line,
            format!("cannot read the face corner '{tok}'"),
        ));
    }
    for (k, part) in parts.iter().enumerate() {
        if part.is_empty() {
            continue;
        }
        let Ok(x) = part.parse::<i64>() else {
            return Err(obj_error(
                file,
                line,
                format!("cannot read the face corner '{tok}'"),
            ));
        };
        let count = counts[k] as i64;
        let valid = if x > 0 {
            x <= count
        } else {
            x < 0 && count + x >= 0
        };
        if !valid {
            return Err(obj_error(
                file,
                line,
                format!(
                    "face {} index {x} is out of range: {count} {} defined before this line",
                    KINDS[k],
                    if count == 1 {
                        format!("{} is", KINDS[k])
                    } else {
                        format!("{} are", PLURALS[k])
                    }
                ),
            ));
        }
    }
    Ok(())
}

/// Makes MTL text safe for `tobj`: colour lines get exactly three numbers (a
/// single value is repeated, as the MTL spec says; `spectral`/`xyz` forms are
/// dropped), scalar lines with no number are dropped, tabs become spaces.
fn sanitize_mtl(src: &str, mtl: &str, warnings: &mut Vec<String>) -> String {
    let mut out = String::with_capacity(src.len());
    for (i, raw) in src.lines().enumerate() {
        let line = raw.replace('\t', " ");
        let mut words = line.split_whitespace();
        let keyword = words.next().unwrap_or("");
        let args: Vec<&str> = words.collect();
        match keyword {
            "Ka" | "Kd" | "Ks" | "Ke" | "Tf" => {
                let nums: Option<Vec<f32>> = args.iter().map(|t| parse_f32(t)).collect();
                match nums.as_deref() {
                    Some([r]) => out.push_str(&format!("{keyword} {r:?} {r:?} {r:?}\n")),
                    Some([r, g, b, ..]) => out.push_str(&format!("{keyword} {r:?} {g:?} {b:?}\n")),
                    _ => warnings.push(format!(
                        "{mtl}: line {}: unsupported colour '{}' ignored",
                        i + 1,
                        line.trim()
                    )),
                }
            }
            "Ns" | "Ni" | "d" | "Tr" => match args.iter().rev().find_map(|t| parse_f32(t)) {
                Some(v) => out.push_str(&format!("{keyword} {v:?}\n")),
                None => warnings.push(format!(
                    "{mtl}: line {}: unreadable value '{}' ignored",
                    i + 1,
                    line.trim()
                )),
            },
            "illum" => {
                if args.first().and_then(|t| t.parse::<u8>().ok()).is_some() {
                    out.push_str(line.trim());
                    out.push('\n');
                }
            }
            _ => {
                out.push_str(line.trim_end());
                out.push('\n');
            }
        }
    }
    out
}

/// The file name in a `map_Kd` value, with `-option args` prefixes removed.
fn texture_file_name(spec: &str) -> Option<String> {
    let tokens: Vec<&str> = spec.split_whitespace().collect();
    let is_num = |t: &str| t.parse::<f32>().is_ok();
    let mut i = 0;
    // Always leave at least one token: the file name.
    while i + 1 < tokens.len() && tokens[i].starts_with('-') && !is_num(tokens[i]) {
        let opt = tokens[i];
        i += 1;
        let (max_args, numeric_only) = match opt {
            "-blendu" | "-blendv" | "-cc" | "-clamp" | "-imfchan" | "-type" | "-texres"
            | "-boost" | "-bm" => (1, false),
            "-mm" => (2, true),
            "-o" | "-s" | "-t" => (3, true),
            _ => (3, true),
        };
        let mut taken = 0;
        while taken < max_args && i + 1 < tokens.len() && (!numeric_only || is_num(tokens[i])) {
            i += 1;
            taken += 1;
        }
    }
    let name = tokens[i..].join(" ");
    (!name.is_empty()).then_some(name)
}

/// Where an OBJ's files are looked up: beside the file that names them, and admitted
/// only inside the model's folder (unless [`LoadOptions::confinement`] allows more).
struct Lookup<'a> {
    model_dir: &'a Path,
    confinement: &'a Confinement,
}

impl Lookup<'_> {
    /// The file `name` names from `dir` ([`resolve_relative`]): `Ok(None)` when there
    /// is none, an error when it lies outside the model's folder.
    fn find(&self, dir: &Path, name: &str) -> Result<Option<PathBuf>, String> {
        let Some(found) = resolve_relative(dir, name) else {
            return Ok(None);
        };
        self.confinement
            .admit(
                self.model_dir,
                &found,
                Path::new(name),
                "the model's folder",
            )
            .map(Some)
    }
}

/// Finds `name` (an MTL-relative path, maybe with backslashes or a Windows drive)
/// next to the MTL: exact path, then a case-insensitive match, then the bare file
/// name in the MTL's folder.
fn resolve_relative(dir: &Path, name: &str) -> Option<PathBuf> {
    let normalized = name.replace('\\', "/");
    let rel = Path::new(&normalized);
    let direct = dir.join(rel);
    if direct.is_file() {
        return Some(direct);
    }
    let case_insensitive = |folder: &Path, file: &str| -> Option<PathBuf> {
        let want = file.to_lowercase();
        std::fs::read_dir(folder).ok()?.flatten().find_map(|e| {
            let p = e.path();
            (p.is_file() && e.file_name().to_string_lossy().to_lowercase() == want).then_some(p)
        })
    };
    let file_name = rel.file_name()?.to_string_lossy().into_owned();
    let in_parent = direct
        .parent()
        .and_then(|parent| case_insensitive(parent, &file_name));
    if in_parent.is_some() {
        return in_parent;
    }
    let bare = dir.join(&file_name);
    if bare.is_file() {
        return Some(bare);
    }
    case_insensitive(dir, &file_name)
}

fn load(
    bytes: &[u8],
    dir: Option<&Path>,
    file: &str,
    name: &str,
    options: &LoadOptions,
) -> Result<Model, ModelError> {
    let model_folder = dir;
    let src = String::from_utf8_lossy(bytes);
    let scan = prescan(&src, file)?;
    if scan.faces == 0 {
        return Err(ModelError::NoTriangles {
            file: file.to_owned(),
            detail: "; the OBJ has no faces ('f' lines with 3 or more corners)".to_owned(),
        });
    }

    let warnings: RefCell<Vec<String>> = RefCell::new(Vec::new());
    // Material name → folder of the MTL that defined it (for map_Kd paths).
    let material_dirs: RefCell<HashMap<String, PathBuf>> = RefCell::new(HashMap::new());
    let loader = |mtl: &Path| -> tobj::MTLLoadResult {
        let shown = mtl.display().to_string();
        let Some(dir) = dir else {
            warnings.borrow_mut().push(format!(
                "material library '{shown}' not loaded (the OBJ was loaded from memory); using the default material"
            ));
            return Err(tobj::LoadError::OpenFileFailed);
        };
        let lookup = Lookup {
            model_dir: dir,
            confinement: &options.confinement,
        };
        let path = match lookup.find(dir, &shown) {
            Ok(Some(path)) => path,
            Ok(None) => {
                warnings.borrow_mut().push(format!(
                    "material library '{shown}' not found next to {file}; using the default material"
                ));
                return Err(tobj::LoadError::OpenFileFailed);
            }
            Err(outside) => {
                warnings.borrow_mut().push(format!(
                    "material library {outside}; using the default material"
                ));
                return Err(tobj::LoadError::OpenFileFailed);
            }
        };
        let text = match read_file(&path, MAX_MTL_FILE_BYTES) {
            Ok(b) => String::from_utf8_lossy(&b).into_owned(),
            Err(e) => {
                warnings.borrow_mut().push(format!(
                    "material library {} {e}; using the default material",
                    path.display()
                ));
                return Err(tobj::LoadError::OpenFileFailed);
            }
        };
        let mtl_label = path.display().to_string();
        let clean = sanitize_mtl(&text, &mtl_label, &mut warnings.borrow_mut());
        let parsed = catch_unwind(AssertUnwindSafe(|| {
            tobj::load_mtl_buf(&mut Cursor::new(clean.as_bytes()))
        }))
        .unwrap_or(Err(tobj::LoadError::GenericFailure));
        match parsed {
            Ok((mats, map)) => {
                let mtl_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
                for m in &mats {
                    material_dirs
                        .borrow_mut()
                        .insert(m.name.clone(), mtl_dir.clone());
                }
                Ok((mats, map))
            }
            Err(e) => {
                warnings.borrow_mut().push(format!(
                    "material library {mtl_label} cannot be parsed ({e}); using the default material"
                ));
                Err(e)
            }
        }
    };
    let tobj_options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let loaded = catch_unwind(AssertUnwindSafe(|| {
        tobj::load_obj_buf(
            &mut Cursor::new(scan.text.as_bytes()),
            &tobj_options,
            loader,
        )
    }));
    let (objects, materials) = match loaded {
        Ok(Ok(r)) => r,
        Ok(Err(e)) => return Err(obj_error(file, 0, format!("the OBJ reader failed: {e}"))),
        Err(_) => {
            return Err(obj_error(
                file,
                0,
                "the OBJ reader failed unexpectedly on this file",
            ));
        }
    };
    let materials = materials.unwrap_or_default();

    let mut b = ModelBuilder::new(name, file);
    for w in warnings.into_inner() {
        b.warn(w);
    }
    if scan.dropped_elements > 0 {
        b.warn(format!(
            "ignored {} point, line or one/two-corner face elements",
            scan.dropped_elements
        ));
    }
    let defined: HashSet<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    for n in &scan.used_material_names {
        if !defined.contains(n.as_str()) {
            b.warn(format!(
                "material '{n}' is used but not defined; drawn with the default material"
            ));
        }
    }

    let material_dirs = material_dirs.into_inner();
    let mut builder_material: HashMap<Option<usize>, u32> = HashMap::new();
    let mut texture_cache: HashMap<PathBuf, Option<u32>> = HashMap::new();
    for obj in &objects {
        let mesh = &obj.mesh;
        let label = format!("object '{}'", obj.name);
        let mat_key = mesh.material_id.filter(|&i| i < materials.len());
        let material = match builder_material.get(&mat_key) {
            Some(&m) => m,
            None => {
                let m = match mat_key {
                    None => b.add_material(Material::default_grey()),
                    Some(i) => {
                        let mtl = &materials[i];
                        let dir = material_dirs.get(&mtl.name).cloned().unwrap_or_default();
                        let texture = mtl
                            .diffuse_texture
                            .clone()
                            .or_else(|| {
                                mtl.unknown_param
                                    .iter()
                                    .find(|(k, _)| k.eq_ignore_ascii_case("map_kd"))
                                    .map(|(_, v)| v.clone())
                            })
                            .and_then(|spec| {
                                let lookup = Lookup {
                                    model_dir: model_folder.unwrap_or(&dir),
                                    confinement: &options.confinement,
                                };
                                let found = TextureSpec {
                                    dir: &dir,
                                    spec: &spec,
                                    material: &mtl.name,
                                };
                                load_texture(&mut b, &mut texture_cache, &lookup, found)
                            });
                        let kd = mtl.diffuse.map(|c| c.map(|x| x as f32)).unwrap_or(
                            if texture.is_some() {
                                [1.0; 3]
                            } else {
                                [0.8; 3]
                            },
                        );
                        let alpha = mtl
                            .dissolve
                            .map(|d| d as f32)
                            .filter(|d| d.is_finite())
                            .unwrap_or(1.0)
                            .clamp(0.0, 1.0);
                        b.add_material(Material {
                            name: mtl.name.clone(),
                            base_color: [
                                srgb_to_linear(kd[0]),
                                srgb_to_linear(kd[1]),
                                srgb_to_linear(kd[2]),
                                alpha,
                            ],
                            texture,
                        })
                    }
                };
                builder_material.insert(mat_key, m);
                m
            }
        };

        if mesh.positions.len() % 3 != 0 {
            return Err(obj_error(
                file,
                0,
                format!("{label}: incomplete vertex data"),
            ));
        }
        let n = mesh.positions.len() / 3;
        let positions: Vec<DVec3> = mesh
            .positions
            .chunks_exact(3)
            .map(|p| DVec3::new(p[0], p[1], p[2]))
            .collect();
        let normals: Option<Vec<Vec3>> = if mesh.normals.is_empty() {
            None
        } else if mesh.normals.len() == 3 * n {
            Some(
                mesh.normals
                    .chunks_exact(3)
                    .map(|c| DVec3::new(c[0], c[1], c[2]).as_vec3())
                    .collect(),
            )
        } else {
            b.warn(format!(
                "{label}: only some corners have normals; normals computed instead"
            ));
            None
        };
        let uvs: Option<Vec<[f32; 2]>> = if mesh.texcoords.is_empty() {
            None
        } else if mesh.texcoords.len() == 2 * n {
            Some(
                mesh.texcoords
                    .chunks_exact(2)
                    .map(|c| [c[0] as f32, 1.0 - c[1] as f32])
                    .collect(),
            )
        } else {
            b.warn(format!(
                "{label}: only some corners have texture coordinates; uvs set to (0,0)"
            ));
            None
        };
        // Without normals: smooth within the crease angle, split at sharper edges.
        let (positions, normals, uvs, indices) = match normals {
            Some(n) => (positions, Some(n), uvs, mesh.indices.clone()),
            None if mesh.indices.iter().all(|&i| (i as usize) < n) => {
                let split = normals::crease_normals(
                    &positions,
                    &mesh.indices,
                    options.crease_angle_degrees,
                    false,
                );
                let uvs = uvs.map(|uv| split.gather(&uv));
                (
                    split.gather(&positions),
                    Some(split.normals),
                    uvs,
                    split.indices,
                )
            }
            None => (positions, None, uvs, mesh.indices.clone()),
        };
        b.add_mesh(MeshPart {
            label: &label,
            material,
            positions: &positions,
            normals: normals.as_deref(),
            uvs: uvs.as_deref(),
            indices: Some(&indices),
            flip_winding: false,
        })?;
    }
    b.build()
}

/// A `map_Kd` value as an MTL gives it.
struct TextureSpec<'a> {
    /// The MTL's folder, which the value is relative to.
    dir: &'a Path,
    /// The value, options and all.
    spec: &'a str,
    /// The material it belongs to, for warnings.
    material: &'a str,
}

/// Loads (once per file) the texture named by a `map_Kd` value, relative to the
/// MTL's folder and inside the model's. Problems become warnings and `None`.
fn load_texture(
    b: &mut ModelBuilder,
    cache: &mut HashMap<PathBuf, Option<u32>>,
    lookup: &Lookup<'_>,
    texture: TextureSpec<'_>,
) -> Option<u32> {
    let TextureSpec {
        dir,
        spec,
        material,
    } = texture;
    let Some(name) = texture_file_name(spec) else {
        b.warn(format!(
            "material '{material}': cannot read the map_Kd value '{spec}'"
        ));
        return None;
    };
    let path = match lookup.find(dir, &name) {
        Ok(Some(path)) => path,
        Ok(None) => {
            b.warn(format!(
                "texture '{name}' of material '{material}' not found in {}; drawn untextured",
                dir.display()
            ));
            return None;
        }
        Err(outside) => {
            b.warn(format!(
                "material '{material}': texture {outside}; drawn untextured"
            ));
            return None;
        }
    };
    if let Some(&t) = cache.get(&path) {
        return t;
    }
    let t = match load_image_file(&path) {
        Ok(tex) => Some(b.add_texture(tex)),
        Err(e) => {
            b.warn(format!("material '{material}': {e}; drawn untextured"));
            None
        }
    };
    cache.insert(path, t);
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_kd_options_are_skipped_and_spaces_kept() {
        assert_eq!(
            texture_file_name(".\\SpiderTex.jpg").as_deref(),
            Some(".\\SpiderTex.jpg")
        );
        assert_eq!(
            texture_file_name("-s 1 1 1 -o 0.5 0.5 -bm 0.2 my tex.png").as_deref(),
            Some("my tex.png")
        );
        assert_eq!(
            texture_file_name("-clamp on a.png").as_deref(),
            Some("a.png")
        );
        assert_eq!(texture_file_name("-blendu").as_deref(), Some("-blendu"));
        assert_eq!(texture_file_name("   "), None);
    }

    #[test]
    fn face_indices_are_checked_with_relative_ones() {
        assert!(check_face_vertex("3", [3, 0, 0], "f", 1).is_ok());
        assert!(check_face_vertex("-3", [3, 0, 0], "f", 1).is_ok());
        assert!(check_face_vertex("1//1", [3, 0, 1], "f", 1).is_ok());
        for bad in [
            "4",
            "0",
            "-4",
            "1/1",
            "1//2",
            "-9223372036854775808",
            "x",
            "1/2/3/4",
            "/1",
        ] {
            let e = check_face_vertex(bad, [3, 0, 1], "m.obj", 7)
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("m.obj: line 7: "), "{bad}: {e}");
        }
    }

    #[test]
    fn short_and_odd_mtl_colours_cannot_break_the_parser() {
        let mut w = Vec::new();
        let clean = sanitize_mtl(
            "newmtl a\nKd 0.5\nKs spectral x.rfl\nNs\nd -halo 0.5\n",
            "x.mtl",
            &mut w,
        );
        assert!(clean.contains("Kd 0.5 0.5 0.5"));
        assert!(clean.contains("d 0.5"));
        assert_eq!(w.len(), 2, "{w:?}");
        let (mats, _) = tobj::load_mtl_buf(&mut Cursor::new(clean.as_bytes())).unwrap();
        assert_eq!(mats[0].diffuse, Some([0.5, 0.5, 0.5]));
    }
}
