//! Models as an attacker would write them (issue: untrusted input on a shared farm):
//! buffers that declare more than the budget, files shorter or longer than declared,
//! URIs that climb out of the model's folder, and optional attributes that cannot be
//! read. Each case is small and generated here (sparse files cost no disk).

use super::bad_models::{anywhere, gltf_external, gltf_with, write, ACCESSORS, VIEWS};
use crate::scene::{load_model, load_model_with, LoadOptions};
use crate::untrusted::Confinement;

/// The 44-byte triangle glTF of [`gltf_external`], its buffer in `uri` declaring
/// `declared` bytes.
fn gltf_declaring(uri: &str, declared: u64) -> (String, Vec<u8>) {
    let (text, bytes) = gltf_external(uri);
    (
        text.replace(
            r#""byteLength":44,"uri""#,
            &format!(r#""byteLength":{declared},"uri""#),
        ),
        bytes,
    )
}

/// A 1 KB `.gltf` whose buffer declares 10 GiB (a sparse file of that size beside it)
/// was read whole: 10.5 GB of RAM for 37 s, then an unrelated message. The declared
/// sizes are now checked against the model's budget (`--max-memory`) before a byte is
/// read.
#[cfg(target_os = "linux")]
#[test]
fn a_buffer_declaring_more_than_the_budget_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let (text, _) = gltf_declaring("huge.bin", 10 << 30);
    let huge = std::fs::File::create(dir.path().join("huge.bin")).unwrap();
    huge.set_len(10 << 30).unwrap();
    let p = write(dir.path(), "huge.gltf", text.as_bytes());
    let before = super::bad_models::thread_bytes_read();
    let e = load_model(&p).unwrap_err().to_string();
    let read = super::bad_models::thread_bytes_read() - before;
    assert!(
        e.contains("huge.gltf") && e.contains("10.00 GiB") && e.contains("4.00 GiB"),
        "{e}"
    );
    assert!(
        e.contains("--max-memory"),
        "the message names the flag: {e}"
    );
    assert!(read < 1 << 20, "refusing read {read} bytes");
    // The budget is the caller's: a smaller one refuses a smaller buffer.
    let (text, bytes) = gltf_declaring("small.bin", 44);
    write(dir.path(), "small.bin", &bytes);
    let p = write(dir.path(), "small.gltf", text.as_bytes());
    let budget = text.len() as u64 + 40;
    let tight = LoadOptions {
        max_bytes: budget,
        ..LoadOptions::default()
    };
    let e = load_model_with(&p, &tight).unwrap_err().to_string();
    assert!(
        e.contains("declare 44 bytes") && e.contains(&format!("budget of {budget} bytes")),
        "{e}"
    );
    let roomy = LoadOptions {
        max_bytes: budget + 4,
        ..LoadOptions::default()
    };
    assert_eq!(load_model_with(&p, &roomy).unwrap().triangle_count(), 1);
}

/// A buffer file shorter than its `byteLength` is an error that says both sizes; a
/// longer one is read up to `byteLength`, with a warning saying so.
#[test]
fn a_buffer_file_shorter_or_longer_than_declared_is_reported_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let (text, bytes) = gltf_external("short.bin");
    write(dir.path(), "short.bin", &bytes[..20]);
    let p = write(dir.path(), "short.gltf", text.as_bytes());
    let e = load_model(&p).unwrap_err().to_string();
    assert!(
        e.contains("'short.bin' has 20 bytes") && e.contains("declares 44"),
        "{e}"
    );

    let (text, mut bytes) = gltf_external("long.bin");
    bytes.extend([0u8; 100]);
    write(dir.path(), "long.bin", &bytes);
    let p = write(dir.path(), "long.gltf", text.as_bytes());
    let m = load_model(&p).unwrap();
    assert_eq!(m.triangle_count(), 1);
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("'long.bin' has 144 bytes") && w.contains("first 44")),
        "{:?}",
        m.warnings
    );
}

/// A buffer `uri` of `../../../../etc/passwd` was read as mesh data. A URI that leaves
/// the model's folder, by `..`, an absolute `file:` URI or a symlink, is refused by
/// default with a message naming the flags that allow it; with them it loads.
#[test]
fn buffer_uris_that_leave_the_models_folder_are_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let model_dir = dir.path().join("model");
    std::fs::create_dir(&model_dir).unwrap();
    let (_, bytes) = gltf_external("x");
    let outside = write(dir.path(), "outside.bin", &bytes);
    let mut uris = vec![
        "../outside.bin".to_owned(),
        "..%2Foutside.bin".to_owned(),
        "../../../../etc/passwd".to_owned(),
        format!("file://{}", outside.display()),
    ];
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&outside, model_dir.join("link.bin")).unwrap();
        uris.push("link.bin".to_owned());
    }
    for (i, uri) in uris.iter().enumerate() {
        let (text, _) = gltf_external(uri);
        let p = write(&model_dir, &format!("m{i}.gltf"), text.as_bytes());
        let e = load_model(&p).unwrap_err().to_string();
        assert!(
            e.contains("outside the model's folder") && e.contains("--allow-outside-assets"),
            "{uri}: {e}"
        );
        if uri.contains("passwd") {
            continue;
        }
        let m = load_model_with(&p, &anywhere()).unwrap_or_else(|e| panic!("{uri}: {e}"));
        assert_eq!(m.triangle_count(), 1, "{uri}");
        let rooted = LoadOptions {
            confinement: Confinement::with_root(dir.path()).unwrap(),
            ..LoadOptions::default()
        };
        let m = load_model_with(&p, &rooted).unwrap_or_else(|e| panic!("{uri}: {e}"));
        assert_eq!(m.triangle_count(), 1, "{uri}");
    }
}

/// Image URIs follow the same rule; an image that cannot be loaded is a warning (the
/// material is drawn untextured), naming why.
#[test]
fn image_uris_that_leave_the_models_folder_are_refused_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let model_dir = dir.path().join("model");
    std::fs::create_dir(&model_dir).unwrap();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([255, 0, 0, 255]))
        .save(dir.path().join("red.png"))
        .unwrap();
    let prim = r#"{"attributes":{"POSITION":0},"indices":1,"material":0}"#;
    let text = gltf_with(ACCESSORS, VIEWS, prim, "").replace(
        r#""meshes":["#,
        r#""images":[{"uri":"../red.png"}],"textures":[{"source":0}],
"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],"meshes":["#,
    );
    let p = write(&model_dir, "img.gltf", text.as_bytes());
    let m = load_model(&p).unwrap_or_else(|e| panic!("{e}"));
    assert!(m.textures.is_empty());
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("../red.png") && w.contains("outside the model's folder")),
        "{:?}",
        m.warnings
    );
    let m = load_model_with(&p, &anywhere()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.textures.len(), 1, "{:?}", m.warnings);
}

/// An OBJ's material library and its textures stay inside the model's folder too.
#[test]
fn obj_material_libraries_outside_the_models_folder_are_refused_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let model_dir = dir.path().join("model");
    std::fs::create_dir(&model_dir).unwrap();
    write(dir.path(), "red.mtl", b"newmtl red\nKd 1 0 0\n");
    let obj = "mtllib ../red.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let p = write(&model_dir, "tri.obj", obj.as_bytes());
    let m = load_model(&p).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("../red.mtl") && w.contains("outside the model's folder")),
        "{:?}",
        m.warnings
    );
    let m = load_model_with(&p, &anywhere()).unwrap_or_else(|e| panic!("{e}"));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(m.materials[0].name, "red");
}

/// A `NORMAL` accessor that cannot be read (count 2e9, byteOffset 2^62) was silently
/// replaced by flat normals, while the same on `POSITION` is an error. Every optional
/// attribute now gets the same check, and one that fails is a warning naming it and
/// what is used instead.
#[test]
fn an_unreadable_optional_attribute_is_a_warning_that_names_it() {
    let normal = r#",{"bufferView":0,"byteOffset":4611686018427387904,"componentType":5126,"count":2000000000,"type":"VEC3"}"#;
    let short = r#",{"bufferView":0,"componentType":5126,"count":2,"type":"VEC3"}"#;
    for (case, accessor) in [("unreadable", normal), ("short", short)] {
        let prim = r#"{"attributes":{"POSITION":0,"NORMAL":2},"indices":1}"#;
        let text = gltf_with(&format!("{ACCESSORS}{accessor}"), VIEWS, prim, "");
        let m = crate::scene::load_model_from_bytes(text.as_bytes(), "normal.gltf")
            .unwrap_or_else(|e| panic!("{case}: {e}"));
        assert_eq!(m.triangle_count(), 1);
        assert!(
            m.warnings
                .iter()
                .any(|w| w.contains("NORMAL is not used") && w.contains("flat normals")),
            "{case}: {:?}",
            m.warnings
        );
    }
}
