//! Bad input gives a `ModelError` naming the file and the problem, never a panic;
//! recoverable problems give a model plus warnings.

use std::path::{Path, PathBuf};

use crate::scene::{load_model, load_model_from_bytes, load_model_with, LoadOptions, ModelError};
use crate::untrusted::Confinement;

/// Load options that allow files outside the model's folder.
pub(super) fn anywhere() -> LoadOptions {
    LoadOptions {
        confinement: Confinement::anywhere(),
        ..LoadOptions::default()
    }
}

/// `tests/data/bad_models` of the crate. It is in the repository, so a missing folder
/// is a broken checkout: the test fails rather than passing without checking.
fn bad_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_models");
    if dir.is_dir() {
        Some(dir)
    } else {
        panic!("{} is missing from the checkout", dir.display())
    }
}

/// Loads `name` from `tests/data/bad_models`, expects an error whose message
/// names the file and contains every one of `needles`.
fn expect_error(name: &str, needles: &[&str]) -> Option<ModelError> {
    let path = bad_dir()?.join(name);
    let err = match load_model(&path) {
        Ok(m) => panic!(
            "{name} loaded ({} triangles) but should fail",
            m.triangle_count()
        ),
        Err(e) => e,
    };
    let msg = err.to_string();
    println!("{name}: {msg}");
    assert!(
        msg.contains(&path.display().to_string()),
        "message does not name the file: {msg}"
    );
    for n in needles {
        assert!(msg.contains(n), "message lacks {n:?}: {msg}");
    }
    Some(err)
}

#[test]
fn truncated_glb_is_a_gltf_error() {
    let Some(e) = expect_error("truncated.glb", &["invalid glTF", "truncated"]) else {
        return;
    };
    assert!(matches!(e, ModelError::Gltf { .. }));
}

#[test]
fn gltf_that_is_not_json_is_a_gltf_error() {
    let Some(e) = expect_error("not_json.gltf", &["invalid glTF", "JSON does not parse"]) else {
        return;
    };
    assert!(matches!(e, ModelError::Gltf { .. }));
}

#[test]
fn obj_face_index_out_of_range_names_the_line_and_index() {
    expect_error(
        "index_out_of_range.obj",
        &["line 5", "index 9 is out of range", "3 vertices"],
    );
}

#[test]
fn obj_nan_vertex_is_a_non_finite_position_error() {
    expect_error("nan_vertex.obj", &["line 1", "non-finite position", "NaN"]);
}

/// A finite coordinate beyond `f32` is named as such, with its line, not reported as
/// the degenerate sliver its triangle is (the file once rendered with a warning that
/// one of its two triangles was dropped, and with one triangle failed as "all
/// degenerate").
#[test]
fn obj_vertex_beyond_the_drawable_range_is_out_of_range() {
    expect_error(
        "huge_vertex.obj",
        &[
            "line 1",
            "vertex 1: coordinates out of range",
            "1e39",
            "±3.4e38",
        ],
    );
}

/// A glTF node translation of 1e308 (infinite in the loader's `f32` matrix) is a
/// position out of range, not "a non-finite position (NaN, NaN, NaN)" as if the file
/// held NaN.
#[test]
fn gltf_node_translation_beyond_the_drawable_range_is_out_of_range() {
    expect_error(
        "far_node.gltf",
        &[
            "mesh 0 primitive 0: vertex 0: coordinates out of range",
            "±3.4e38",
        ],
    );
}

#[test]
fn obj_without_faces_says_it_has_no_faces() {
    let Some(e) = expect_error("no_faces.obj", &["no triangles", "no faces"]) else {
        return;
    };
    assert!(matches!(e, ModelError::NoTriangles { .. }));
}

#[test]
fn missing_file_names_the_path() {
    let Some(e) = expect_error("does_not_exist.obj", &["not found"]) else {
        return;
    };
    assert!(matches!(e, ModelError::NotFound { .. }));
    expect_error("does_not_exist.glb", &["not found"]);
}

#[test]
fn unsupported_extension_lists_the_supported_ones() {
    let Some(e) = expect_error("model.stl", &["\"stl\"", ".gltf", ".glb", ".obj"]) else {
        return;
    };
    assert!(matches!(e, ModelError::UnsupportedFormat { .. }));
    let e = load_model(Path::new("no_extension"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no_extension") && e.contains(".obj"), "{e}");
}

pub(super) fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn hostile_obj_lines_are_errors_with_line_numbers_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str)] = &[
        ("f -9223372036854775808 1 2\n", "out of range"),
        (
            "f 1/99999999999999999999 2 3\n",
            "cannot read the face corner",
        ),
        (
            "f 1/2 2/2 3/2\n",
            "texture coordinate index 2 is out of range",
        ),
        ("f 0 1 2\n", "index 0 is out of range"),
        ("f 1 2 3/4/5/6\n", "cannot read the face corner"),
        ("v 1 2\n", "cannot read the vertex position"),
        ("v inf 0 0\n", "non-finite"),
        ("v 1 1 1 0\n", "invalid w"),
        ("vn 1 0\n", "cannot read the normal"),
    ];
    for (i, (extra, needle)) in cases.iter().enumerate() {
        let p = write(
            dir.path(),
            &format!("case{i}.obj"),
            format!("{TRIANGLE}{extra}").as_bytes(),
        );
        let e = load_model(&p).expect_err(extra).to_string();
        assert!(
            e.contains("line 4") && e.contains(needle) && e.contains(&format!("case{i}.obj")),
            "{extra:?} → {e}"
        );
    }
}

#[test]
fn lenient_obj_forms_load() {
    let dir = tempfile::tempdir().unwrap();
    // Tabs, vt with one value, vertex colours, w, relative indices, a line
    // element, CRLF, a comment with Latin-1 bytes.
    let text = b"# caf\xe9\r\nv\t0 0 0 1 0 0\r\nv 2 0 0 2\r\nv 0 1 0\r\nvt 0.5\r\nvt 1 1\r\nvt 0 1\r\nf -3/1 -2/2 -1/3\r\nl 1 2\r\n";
    let p = write(dir.path(), "lenient.obj", text);
    let m = load_model(&p).unwrap();
    assert_eq!(m.triangle_count(), 1);
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("ignored 1 point, line")),
        "{:?}",
        m.warnings
    );
    // w = 2 halves the second vertex: x = 1. vt flipped: (0.5, 0) → (0.5, 1).
    let xs: Vec<f32> = m
        .vertices
        .iter()
        .map(|v| v.position[0] + m.origin.x as f32)
        .collect();
    assert!(xs.contains(&1.0), "{xs:?}");
    assert_eq!(m.vertices[0].uv, [0.5, 1.0]);
}

#[test]
fn missing_mtl_and_missing_texture_are_warnings_with_default_material() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "nomtl.obj",
        format!("mtllib missing.mtl\nusemtl red\n{TRIANGLE}f 1 2 3\n").as_bytes(),
    );
    let m = load_model(&p).unwrap();
    assert_eq!(m.materials.len(), 1);
    assert_eq!(m.materials[0].name, "default");
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("missing.mtl") && w.contains("not found")),
        "{:?}",
        m.warnings
    );
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("'red' is used but not defined")),
        "{:?}",
        m.warnings
    );

    write(
        dir.path(),
        "a.mtl",
        b"newmtl red\nKd 1 0 0\nmap_Kd -s 1 1 1 sub\\gone.png\nnewmtl short\nKd 0.5\n",
    );
    let p = write(
        dir.path(),
        "tex.obj",
        format!("mtllib a.mtl\n{TRIANGLE}usemtl red\nf 1 2 3\nusemtl short\nf 3 2 1\n").as_bytes(),
    );
    let m = load_model(&p).unwrap();
    assert_eq!(m.materials.len(), 2);
    let red = m.materials.iter().find(|x| x.name == "red").unwrap();
    assert_eq!(red.base_color, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(red.texture, None);
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("gone.png") && w.contains("not found")),
        "{:?}",
        m.warnings
    );
    let short = m.materials.iter().find(|x| x.name == "short").unwrap();
    assert!(
        (short.base_color[0] - 0.214_041).abs() < 1e-5
            && short.base_color[0] == short.base_color[2]
    );
}

#[test]
fn texture_path_with_backslashes_and_wrong_case_is_found() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("Tex")).unwrap();
    let img = image::RgbaImage::from_pixel(2, 3, image::Rgba([10, 20, 30, 255]));
    img.save(dir.path().join("Tex/Wood.PNG")).unwrap();
    write(
        dir.path(),
        "m.mtl",
        b"newmtl wood\nmap_Kd .\\Tex\\wood.png\n",
    );
    let p = write(
        dir.path(),
        "m.obj",
        format!("mtllib m.mtl\n{TRIANGLE}usemtl wood\nf 1 2 3\n").as_bytes(),
    );
    let m = load_model(&p).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(m.textures.len(), 1);
    assert_eq!((m.textures[0].width, m.textures[0].height), (2, 3));
    assert_eq!(&m.textures[0].rgba8_srgb[..4], &[10, 20, 30, 255]);
    // Kd absent with a texture → white, so the texture shows as it is.
    assert_eq!(m.materials[0].base_color, [1.0; 4]);
}

#[test]
fn corrupt_texture_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "bad.png", b"not a png at all");
    write(dir.path(), "m.mtl", b"newmtl x\nKd 1 1 1\nmap_Kd bad.png\n");
    let p = write(
        dir.path(),
        "m.obj",
        format!("mtllib m.mtl\n{TRIANGLE}usemtl x\nf 1 2 3\n").as_bytes(),
    );
    let m = load_model(&p).unwrap();
    assert!(m.textures.is_empty());
    assert!(
        m.warnings.iter().any(|w| w.contains("bad.png")),
        "{:?}",
        m.warnings
    );
}

#[test]
fn obj_from_bytes_warns_about_its_mtllib() {
    let m = load_model_from_bytes(
        format!("mtllib x.mtl\n{TRIANGLE}f 1 2 3\n").as_bytes(),
        "mem.obj",
    )
    .unwrap();
    assert_eq!(m.triangle_count(), 1);
    assert!(
        m.warnings.iter().any(|w| w.contains("loaded from memory")),
        "{:?}",
        m.warnings
    );
    let e = load_model_from_bytes(b"f 1 2 3\n", "mem.obj")
        .unwrap_err()
        .to_string();
    assert!(e.contains("mem.obj") && e.contains("out of range"), "{e}");
    let e = load_model_from_bytes(b"", "mem.fbx")
        .unwrap_err()
        .to_string();
    assert!(e.contains("mem.fbx") && e.contains(".glb"), "{e}");
}

/// A minimal glTF with one triangle, whose accessor/bufferView JSON is given.
pub(super) fn gltf_with(accessors: &str, views: &str, primitive: &str, extra: &str) -> String {
    // 3 vec3 positions (36 bytes) + 3 u16 indices (6 bytes, padded to 8) = 44 bytes.
    let bytes: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .chain([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()))
        .collect();
    let b64 = base64_encode(&bytes);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}{extra}],
"meshes":[{{"primitives":[{primitive}]}}],
"buffers":[{{"byteLength":44,"uri":"data:application/octet-stream;base64,{b64}"}}],
"bufferViews":[{views}],"accessors":[{accessors}]}}"#
    )
}

pub(super) fn base64_encode(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                s.push(T[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

pub(super) const VIEWS: &str =
    r#"{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}"#;
pub(super) const ACCESSORS: &str = r#"{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}"#;
pub(super) const PRIM: &str = r#"{"attributes":{"POSITION":0},"indices":1}"#;

#[test]
fn minimal_gltf_from_bytes_loads() {
    let m = load_model_from_bytes(gltf_with(ACCESSORS, VIEWS, PRIM, "").as_bytes(), "tri.gltf")
        .unwrap();
    assert_eq!(m.triangle_count(), 1);
}

#[test]
fn gltf_with_inconsistent_accessors_is_an_error_not_a_panic() {
    let cases = [
        // Accessor reading past its view.
        (
            r#"{"bufferView":0,"componentType":5126,"count":30,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}"#,
            VIEWS,
        ),
        // View past the buffer.
        (
            ACCESSORS,
            r#"{"buffer":0,"byteOffset":0,"byteLength":3600},{"buffer":0,"byteOffset":36,"byteLength":6}"#,
        ),
        // Zero-count accessors.
        (
            r#"{"bufferView":0,"componentType":5126,"count":0,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5123,"count":0,"type":"SCALAR"}"#,
            VIEWS,
        ),
        // Index out of range for 3 vertices.
        (
            r#"{"bufferView":0,"componentType":5126,"count":2,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}"#,
            VIEWS,
        ),
    ];
    for (i, (acc, views)) in cases.iter().enumerate() {
        let name = format!("case{i}.gltf");
        match load_model_from_bytes(gltf_with(acc, views, PRIM, "").as_bytes(), &name) {
            Ok(m) => panic!("case {i} loaded {} triangles", m.triangle_count()),
            Err(e) => {
                let msg = e.to_string();
                println!("case {i}: {msg}");
                assert!(msg.starts_with(&format!("{name}: ")), "{msg}");
            }
        }
    }
}

#[test]
fn gltf_points_primitive_is_skipped_with_a_warning() {
    let prims = format!(r#"{PRIM},{{"attributes":{{"POSITION":0}},"mode":0}}"#);
    let m = load_model_from_bytes(gltf_with(ACCESSORS, VIEWS, &prims, "").as_bytes(), "p.gltf")
        .unwrap();
    assert_eq!(m.triangle_count(), 1);
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("skipped 1 primitives in mode Points")),
        "{:?}",
        m.warnings
    );
    let only_points = r#"{"attributes":{"POSITION":0},"mode":0}"#;
    let e = load_model_from_bytes(
        gltf_with(ACCESSORS, VIEWS, only_points, "").as_bytes(),
        "p.gltf",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("p.gltf") && e.contains("no triangle"), "{e}");
}

#[test]
fn gltf_with_missing_external_buffer_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let text = gltf_with(ACCESSORS, VIEWS, PRIM, "").replace(
        &format!("data:application/octet-stream;base64,{}", {
            let s = gltf_with(ACCESSORS, VIEWS, PRIM, "");
            let start = s.find("base64,").unwrap() + 7;
            let end = s[start..].find('"').unwrap() + start;
            s[start..end].to_owned()
        }),
        "gone.bin",
    );
    let p = write(dir.path(), "ext.gltf", text.as_bytes());
    let e = load_model(&p).unwrap_err().to_string();
    assert!(
        e.contains("ext.gltf") && e.contains("gone.bin") && e.contains("not found"),
        "{e}"
    );
}

#[test]
fn gltf_light_and_camera_are_read_in_the_recentred_frame() {
    // Node 1: a sun pointing down (rotated -90° about X), 683 lux, red.
    // Node 2: a perspective camera at z = 5.
    let extra = r#",{"rotation":[-0.7071068,0,0,0.7071068],"extensions":{"KHR_lights_punctual":{"light":0}}},{"translation":[0,0,5],"camera":0}"#;
    let mut text = gltf_with(ACCESSORS, VIEWS, PRIM, extra);
    text = text.replace(r#""nodes":[0]"#, r#""nodes":[0,1,2]"#);
    text = text.replacen(
        r#""asset":{"version":"2.0"}"#,
        r#""asset":{"version":"2.0"},"extensionsUsed":["KHR_lights_punctual"],
"extensions":{"KHR_lights_punctual":{"lights":[{"type":"directional","color":[1,0,0],"intensity":683}]}},
"cameras":[{"type":"perspective","perspective":{"yfov":0.7,"znear":0.1}}]"#,
        1,
    );
    let m = load_model_from_bytes(text.as_bytes(), "lit.gltf")
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(m.lights.len(), 1, "{:?}", m.warnings);
    let l = m.lights[0];
    assert!(
        l.direction.abs_diff_eq(glam::Vec3::NEG_Y, 1e-5),
        "{}",
        l.direction
    );
    assert!(
        l.color.abs_diff_eq(glam::Vec3::new(2.0, 0.0, 0.0), 1e-4),
        "{}",
        l.color
    );
    assert_eq!(crate::scene::key_light(&m, glam::Mat4::IDENTITY), l);
    assert_eq!(m.cameras.len(), 1);
    let cam_pos = m.cameras[0].world_from_camera.w_axis.truncate().as_dvec3() + m.origin;
    assert!(
        (cam_pos - glam::DVec3::new(0.0, 0.0, 5.0)).length() < 1e-6,
        "{cam_pos}"
    );
    let setup = crate::scene::CameraSetup {
        mode: crate::scene::CameraMode::File,
        ..Default::default()
    };
    let c = crate::scene::frame(&m.bounds, &setup, &m.cameras).unwrap();
    assert!(
        (c.near - 0.1).abs() < 1e-7 && c.far > 5.0 && c.far < 7.0,
        "{} {}",
        c.near,
        c.far
    );
}

#[test]
fn real_glb_loads_from_bytes_too() {
    let path = super::assets_dir().join("Fox.glb");
    let bytes = std::fs::read(&path).expect("assets/Fox.glb");
    let from_bytes = load_model_from_bytes(&bytes, "Fox.glb").unwrap();
    let from_path = load_model(&path).unwrap();
    assert_eq!(from_bytes.vertices, from_path.vertices);
    assert_eq!(from_bytes.textures.len(), 1);
    // Truncations of a real GLB at many points: always an error, never a panic.
    for cut in (0..bytes.len()).step_by(997) {
        let r = load_model_from_bytes(&bytes[..cut], "cut.glb");
        assert!(r.is_err(), "cut at {cut} loaded");
        assert!(r.unwrap_err().to_string().starts_with("cut.glb: "));
    }
}

#[test]
fn randomly_corrupted_real_files_never_panic() {
    let shared = super::assets_dir();
    // Deterministic xorshift, so a failure is reproducible.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for (rel, name) in [
        ("Fox.glb", "fuzz.glb"),
        ("SimpleSparseAccessor.gltf", "fuzz.gltf"),
        ("spot/spot_control_mesh.obj", "fuzz.obj"),
    ] {
        let original = std::fs::read(shared.join(rel)).unwrap();
        let (mut ok, mut failed) = (0, 0);
        for _ in 0..150 {
            let mut bytes = original.clone();
            for _ in 0..1 + next() % 8 {
                let at = (next() % bytes.len() as u64) as usize;
                bytes[at] = match next() % 4 {
                    0 => 0,
                    1 => 0xff,
                    2 => b"0123456789-.e/ \n"[(next() % 16) as usize],
                    _ => next() as u8,
                };
            }
            match load_model_from_bytes(&bytes, name) {
                Ok(m) => {
                    ok += 1;
                    assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
                    assert!(m.vertices.iter().all(|v| {
                        v.position
                            .iter()
                            .chain(&v.normal)
                            .chain(&v.uv)
                            .all(|c| c.is_finite())
                    }));
                }
                Err(e) => {
                    failed += 1;
                    assert!(e.to_string().starts_with(&format!("{name}: ")), "{e}");
                }
            }
        }
        println!("{rel}: {ok} corrupted copies loaded, {failed} rejected");
    }
}

#[test]
fn gltf_requiring_mesh_compression_is_rejected_by_name() {
    let text = gltf_with(ACCESSORS, VIEWS, PRIM, "").replacen(
        r#""asset":{"version":"2.0"}"#,
        r#""asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"]"#,
        1,
    );
    let e = load_model_from_bytes(text.as_bytes(), "draco.gltf")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("draco.gltf") && e.contains("KHR_draco_mesh_compression"),
        "{e}"
    );
}

#[test]
fn gltf_node_cycle_terminates_with_a_warning() {
    // Node 0 (the mesh) has children 1 and 2, which both have child 0 again.
    let mut text = gltf_with(
        ACCESSORS,
        VIEWS,
        PRIM,
        r#",{"children":[0]},{"children":[0,1]}"#,
    );
    text = text.replace(r#"[{"mesh":0},"#, r#"[{"mesh":0,"children":[1,2]},"#);
    match load_model_from_bytes(text.as_bytes(), "cycle.gltf") {
        Ok(m) => {
            assert_eq!(m.triangle_count(), 1);
            assert!(
                m.warnings.iter().any(|w| w.contains("not a tree")),
                "{:?}",
                m.warnings
            );
        }
        // Rejecting the cycle in validation is fine too; it must just not hang.
        Err(e) => assert!(e.to_string().starts_with("cycle.gltf: "), "{e}"),
    }
}

/// [`gltf_with`] with the buffer in the external file `uri` instead of a data: URI,
/// declaring `byte_length` bytes; returns the JSON and the 44 buffer bytes.
pub(super) fn gltf_external(uri: &str) -> (String, Vec<u8>) {
    let text = gltf_with(ACCESSORS, VIEWS, PRIM, "");
    let start = text.find("data:").unwrap();
    let end = text[start..].find('"').unwrap() + start;
    let b64 = text[start + "data:application/octet-stream;base64,".len()..end].to_owned();
    let bytes = base64_decode(&b64);
    (format!("{}{uri}{}", &text[..start], &text[end..]), bytes)
}

fn base64_decode(text: &str) -> Vec<u8> {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let vals: Vec<u32> = text
        .bytes()
        .filter(|&c| c != b'=')
        .map(|c| T.iter().position(|&t| t == c).unwrap() as u32)
        .collect();
    let mut out = Vec::new();
    for chunk in vals.chunks(4) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, v)| n | v << (18 - 6 * i));
        for k in 0..chunk.len().saturating_sub(1) {
            out.push((n >> (16 - 8 * k)) as u8);
        }
    }
    out
}

#[test]
fn gltf_buffer_that_is_not_a_regular_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("folder.bin")).unwrap();
    let mut uris = vec!["folder.bin".to_owned()];
    // A device would be read forever (/dev/zero) or block; refused before reading.
    if Path::new("/dev/zero").exists() {
        uris.push("file:///dev/zero".to_owned());
    }
    for (i, uri) in uris.iter().enumerate() {
        let (text, _) = gltf_external(uri);
        let p = write(dir.path(), &format!("dev{i}.gltf"), text.as_bytes());
        // Allowed outside the model's folder, so the file's type is what refuses it.
        let e = load_model_with(&p, &anywhere()).unwrap_err().to_string();
        assert!(
            e.contains(&format!("dev{i}.gltf")) && e.contains("not a file to read"),
            "{uri}: {e}"
        );
    }
}

/// Bytes this thread has read so far (Linux), to see how much a load reads.
#[cfg(target_os = "linux")]
pub(super) fn thread_bytes_read() -> u64 {
    let io = std::fs::read_to_string("/proc/thread-self/io").unwrap_or_default();
    io.lines()
        .find_map(|l| l.strip_prefix("rchar: "))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(0)
}

#[cfg(target_os = "linux")]
#[test]
fn gltf_buffer_reads_only_its_declared_byte_length() {
    let dir = tempfile::tempdir().unwrap();
    let (text, bytes) = gltf_external("big.bin");
    // The 44 declared bytes, then 64 MiB more (sparse: costs no disk).
    let big = std::fs::File::create(dir.path().join("big.bin")).unwrap();
    std::io::Write::write_all(&mut &big, &bytes).unwrap();
    big.set_len(64 << 20).unwrap();
    let p = write(dir.path(), "big.gltf", text.as_bytes());
    let before = thread_bytes_read();
    let m = load_model(&p).unwrap();
    let read = thread_bytes_read() - before;
    assert_eq!(m.triangle_count(), 1);
    assert!(
        read < 1 << 20,
        "loading read {read} bytes for a 44-byte buffer"
    );
}

#[test]
fn gltf_application_specific_attributes_are_ignored() {
    // `_TEMPERATURE` is a legal application-specific attribute (glTF 2.0 §3.7.2.1).
    let prim = r#"{"attributes":{"POSITION":0,"_TEMPERATURE":0},"indices":1}"#;
    let m = load_model_from_bytes(gltf_with(ACCESSORS, VIEWS, prim, "").as_bytes(), "app.gltf")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.triangle_count(), 1);
}

/// [`gltf_with`] requiring `ext`.
fn requiring(ext: &str) -> String {
    gltf_with(ACCESSORS, VIEWS, PRIM, "").replacen(
        r#""asset":{"version":"2.0"}"#,
        &format!(r#""asset":{{"version":"2.0"}},"extensionsUsed":["{ext}"],"extensionsRequired":["{ext}"]"#),
        1,
    )
}

#[test]
fn gltf_requiring_an_unsupported_extension_is_refused_by_name() {
    for ext in ["KHR_draco_mesh_compression", "EXT_made_up_for_this_test"] {
        let e = load_model_from_bytes(requiring(ext).as_bytes(), "req.gltf")
            .unwrap_err()
            .to_string();
        assert!(e.contains("req.gltf") && e.contains(ext), "{ext}: {e}");
    }
    // Extensions that only change shading this renderer does not do load.
    for ext in [
        "KHR_materials_emissive_strength",
        "KHR_texture_transform",
        "KHR_mesh_quantization",
    ] {
        load_model_from_bytes(requiring(ext).as_bytes(), "req.gltf")
            .unwrap_or_else(|e| panic!("{ext}: {e}"));
    }
}

#[test]
fn gltf_texture_transform_moves_the_uvs() {
    // One triangle with uvs (0,0) (1,0) (0,1) and a 1×1 PNG texture whose info has
    // KHR_texture_transform: scale 2, rotation 90°, offset (0.5, 0.25).
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(1, 1, image::Rgba([255, 0, 0, 255]))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut bin: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .chain(&[0f32, 0., 1., 0., 0., 1.])
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    let text = format!(
        r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_texture_transform"],"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_0":2}},"indices":1,"material":0}}]}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0,"extensions":{{"KHR_texture_transform":{{"offset":[0.5,0.25],"rotation":1.5707964,"scale":[2,2]}}}}}}}}}}],
"textures":[{{"source":0}}],"images":[{{"uri":"data:image/png;base64,{png}"}}],
"buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{b64}"}}],
"bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":24}},{{"buffer":0,"byteOffset":60,"byteLength":6}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},{{"bufferView":2,"componentType":5123,"count":3,"type":"SCALAR"}},{{"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"}}]}}"#,
        png = base64_encode(&png),
        b64 = base64_encode(&bin),
        len = bin.len()
    );
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "tt.gltf", text.as_bytes());
    let m = load_model(&p).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.textures.len(), 1, "{:?}", m.warnings);
    // u' = cos·2u + sin·2v + 0.5, v' = -sin·2u + cos·2v + 0.25 with the angle 90°.
    let expected = |u: f32, v: f32| [2.0 * v + 0.5, -2.0 * u + 0.25];
    let mut uvs: Vec<[f32; 2]> = m.vertices.iter().map(|v| v.uv).collect();
    uvs.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut want = vec![expected(0.0, 0.0), expected(1.0, 0.0), expected(0.0, 1.0)];
    want.sort_by(|a, b| a.partial_cmp(b).unwrap());
    for (got, want) in uvs.iter().zip(&want) {
        assert!(
            (got[0] - want[0]).abs() < 1e-5 && (got[1] - want[1]).abs() < 1e-5,
            "{uvs:?} vs {want:?}"
        );
    }
}

#[test]
fn gltf_inputs_the_gltf_crate_would_panic_on_get_their_own_message() {
    // Found by tests/fuzz.rs; each reached a panic inside the `gltf` crate, which the
    // loader's guard turned into a vague "inconsistent data" error.
    let mut glb = b"glTF".to_vec();
    glb.extend(2u32.to_le_bytes());
    glb.extend(4u32.to_le_bytes());
    let e = load_model_from_bytes(&glb, "short.glb")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("short.glb") && e.contains("12-byte header"),
        "{e}"
    );

    let prim = r#"{"attributes":{"POSITION":0,"NORMAL":7},"indices":1}"#;
    let e = load_model_from_bytes(
        gltf_with(ACCESSORS, VIEWS, prim, "").as_bytes(),
        "attr.gltf",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("attr.gltf") && e.contains("NORMAL refers to accessor 7"),
        "{e}"
    );

    let views = r#"{"buffer":0,"byteOffset":0,"byteLength":36,"byteStride":4},{"buffer":0,"byteOffset":36,"byteLength":6}"#;
    let e = load_model_from_bytes(
        gltf_with(ACCESSORS, views, PRIM, "").as_bytes(),
        "stride.gltf",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("stride.gltf") && e.contains("byteStride is 4"),
        "{e}"
    );
}
