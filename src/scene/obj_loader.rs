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
//! (The MTL side, libraries, materials and their textures, is `mtl.rs`.)
//!
//! Precision: coordinates are read in `f64` (the pre-scan, and `tobj` with its
//! `use_f64` feature) and only become `f32` after recentring, so an OBJ 1e7 units
//! from the origin keeps its shape, like glTF (whose node offsets are `f64` too).
//!
//! Normals: a mesh without `vn` gets normals smooth within
//! [`LoadOptions::crease_angle_degrees`] (30° by default): a cube is flat-shaded, a
//! sphere smooth, as in Blender's auto smooth.

use std::collections::HashSet;
use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};

use super::builder::{MeshPart, ModelBuilder, MAX_COORDINATE};
use super::error::{file_label, ModelError};
use super::load::LoadOptions;
use super::model::Model;
use super::mtl::{MtlLibraries, ObjMaterials};
use super::normals;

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

pub(super) fn parse_f32(tok: &str) -> Option<f32> {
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

/// Checks the OBJ text ([`prescan`]), parses it with `tobj` (which reads the MTL
/// libraries it names through [`MtlLibraries`]), then adds each object with its
/// material to the model.
fn load(
    bytes: &[u8],
    dir: Option<&Path>,
    file: &str,
    name: &str,
    options: &LoadOptions,
) -> Result<Model, ModelError> {
    let src = String::from_utf8_lossy(bytes);
    let scan = prescan(&src, file)?;
    if scan.faces == 0 {
        return Err(ModelError::NoTriangles {
            file: file.to_owned(),
            detail: "; the OBJ has no faces ('f' lines with 3 or more corners)".to_owned(),
        });
    }

    let libraries = MtlLibraries::new(dir, file, &options.confinement);
    let (objects, materials) = parse_obj(&scan.text, file, |mtl| libraries.load(mtl))?;
    let (library_warnings, material_dirs) = libraries.finish();

    let mut b = ModelBuilder::new(name, file);
    for w in library_warnings {
        b.warn(w);
    }
    warn_dropped_and_undefined(&mut b, &scan, &materials);

    let mut model_materials =
        ObjMaterials::new(&materials, material_dirs, dir, &options.confinement);
    for obj in &objects {
        let label = format!("object '{}'", obj.name);
        let material = model_materials.for_object(&mut b, obj.mesh.material_id);
        add_object(
            &mut b,
            &obj.mesh,
            &label,
            material,
            options.crease_angle_degrees,
        )?;
    }
    b.build()
}

/// Parses the checked OBJ text with `tobj` (faces triangulated, one index per
/// corner), `load_mtl` reading the material libraries; a failure, or a panic in
/// `tobj` all the same, is an error.
fn parse_obj(
    text: &str,
    file: &str,
    load_mtl: impl Fn(&Path) -> tobj::MTLLoadResult,
) -> Result<(Vec<tobj::Model>, Vec<tobj::Material>), ModelError> {
    let tobj_options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let loaded = catch_unwind(AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut Cursor::new(text.as_bytes()), &tobj_options, load_mtl)
    }));
    match loaded {
        Ok(Ok((objects, materials))) => Ok((objects, materials.unwrap_or_default())),
        Ok(Err(e)) => Err(obj_error(file, 0, format!("the OBJ reader failed: {e}"))),
        Err(_) => Err(obj_error(
            file,
            0,
            "the OBJ reader failed unexpectedly on this file",
        )),
    }
}

/// Warns about what the pre-scan dropped (points, lines, faces of one or two
/// corners) and about materials that faces use but no library defines.
fn warn_dropped_and_undefined(b: &mut ModelBuilder, scan: &Prescan, materials: &[tobj::Material]) {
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
}

/// Adds one `tobj` object (its triangles share one material): its positions, its
/// normals and uvs where every corner has them, and without normals, normals smooth
/// within `crease_angle_degrees` (split at sharper edges).
fn add_object(
    b: &mut ModelBuilder,
    mesh: &tobj::Mesh,
    label: &str,
    material: u32,
    crease_angle_degrees: f64,
) -> Result<(), ModelError> {
    if !mesh.positions.len().is_multiple_of(3) {
        return Err(obj_error(
            b.file(),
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
    let normals: Option<Vec<Vec3>> = per_corner(
        b,
        label,
        "normals; normals computed instead",
        &mesh.normals,
        3,
        n,
        |c| DVec3::new(c[0], c[1], c[2]).as_vec3(),
    );
    let uvs: Option<Vec<[f32; 2]>> = per_corner(
        b,
        label,
        "texture coordinates; uvs set to (0,0)",
        &mesh.texcoords,
        2,
        n,
        |c| [c[0] as f32, 1.0 - c[1] as f32],
    );
    let (positions, normals, uvs, indices) = match normals {
        Some(n) => (positions, Some(n), uvs, mesh.indices.clone()),
        None if mesh.indices.iter().all(|&i| (i as usize) < n) => {
            let split =
                normals::crease_normals(&positions, &mesh.indices, crease_angle_degrees, false);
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
        label,
        material,
        positions: &positions,
        normals: normals.as_deref(),
        uvs: uvs.as_deref(),
        indices: Some(&indices),
        flip_winding: false,
    })
}

/// An object's per-corner values from `tobj`'s flat list `values`, `width` numbers
/// for each of its `corners`, each made by `make`: `None` when it has none, and
/// (with the warning "`label`: only some corners have `missing`") when only some
/// corners have them.
fn per_corner<T>(
    b: &mut ModelBuilder,
    label: &str,
    missing: &str,
    values: &[f64],
    width: usize,
    corners: usize,
    make: impl Fn(&[f64]) -> T,
) -> Option<Vec<T>> {
    if values.is_empty() {
        None
    } else if values.len() == width * corners {
        Some(values.chunks_exact(width).map(make).collect())
    } else {
        b.warn(format!("{label}: only some corners have {missing}"));
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
