//! Fuzzing in the test suite (`arbtest`): the RON graph (parse, check, plan), the OBJ
//! loader and the glTF loader get mutated copies of the files in `tests/fuzz_corpus/`
//! (plus, for graphs, graphs generated from the node catalog; for glTF, the
//! compressed and quantized fixtures of `tests/data/gltf_transform/`). The property is that no
//! input panics, and that a graph the checker accepts gets a plan the runtime can run
//! (every pass writes something, every required input has a texture): `validate` and
//! `render` agree.
//!
//! `cargo test --test fuzz` runs `INKGRAPH_FUZZ_CASES` inputs per target (default 3000:
//! a few seconds); a longer run is e.g. `INKGRAPH_FUZZ_CASES=200000 cargo test --release
//! --test fuzz -- --nocapture`. A failure prints `arbtest` seed; `ARBTEST_SEED=0x…`
//! replays it. cargo-fuzz would need a nightly toolchain, which this project does not
//! require, hence `arbtest` on stable (docs/stability.md).

mod common;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use arbtest::arbitrary::{self, Unstructured};
use inkgraph::graph::{
    load_str, Catalog, Graph, NodeSpec, ParamType, FORMAT_VERSION, OLDEST_VERSION,
};
use inkgraph::nodes::registry;
use inkgraph::plan::{NodeState, Plan};
use inkgraph::runtime::storage_class;

/// Inputs per target.
fn cases() -> u64 {
    std::env::var("INKGRAPH_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000)
}

/// The seed files of one target.
fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = common::root().join("tests/fuzz_corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("entry").path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} has seed files", dir.display());
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().expect("name").to_string_lossy().to_string();
            (name, std::fs::read(&p).expect("read seed"))
        })
        .collect()
}

/// Applies 1 to 8 random edits (byte flips, dictionary tokens, deletions, duplicated
/// ranges, splices from another seed) to a copy of a random seed.
fn mutate(
    u: &mut Unstructured<'_>,
    seeds: &[(String, Vec<u8>)],
    tokens: &[&str],
) -> arbitrary::Result<(String, Vec<u8>)> {
    let (name, seed) = u.choose(seeds)?;
    let mut data = seed.clone();
    for _ in 0..u.int_in_range(1..=8)? {
        let at = if data.is_empty() {
            0
        } else {
            u.int_in_range(0..=data.len() - 1)?
        };
        match u.int_in_range(0..=5)? {
            0 if !data.is_empty() => data[at] ^= 1 << u.int_in_range(0..=7)?,
            1 => {
                let token = u.choose(tokens)?;
                data.splice(at..at, token.bytes());
            }
            2 if !data.is_empty() => {
                let end = (at + u.int_in_range(1..=64)?).min(data.len());
                data.drain(at..end);
            }
            3 if !data.is_empty() => {
                let end = (at + u.int_in_range(1..=64)?).min(data.len());
                let copy = data[at..end].to_vec();
                data.splice(at..at, copy);
            }
            4 => {
                let (_, other) = u.choose(seeds)?;
                if !other.is_empty() {
                    let from = u.int_in_range(0..=other.len() - 1)?;
                    let end = (from + u.int_in_range(1..=128)?).min(other.len());
                    data.splice(at..at, other[from..end].iter().copied());
                }
            }
            _ if !data.is_empty() => data[at] = u.arbitrary()?,
            _ => {}
        }
    }
    Ok((name.clone(), data))
}

/// Runs `property` on `cases()` generated inputs, each from its own `arbtest` seed
/// (input sizes growing from 64 bytes to 16 KiB), and prints how many ran.
fn fuzz(name: &str, mut property: impl FnMut(&mut Unstructured<'_>) -> arbitrary::Result<()>) {
    install_panic_counter();
    let n = cases();
    let ran = AtomicUsize::new(0);
    let panics_before = CAUGHT.load(Ordering::Relaxed);
    for i in 0..n {
        // arbtest seeds: random high half, input size in the low half.
        let random = (i.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) ^ (0xC0FF_EE00 + i);
        let size = 64 + (i * 16_320 / n.max(1));
        arbtest::arbtest(|u| {
            ran.fetch_add(1, Ordering::Relaxed);
            property(u)
        })
        .seed((random << 32) | size)
        .run();
    }
    // Panics that reached here failed the test; these were caught inside a loader's
    // guard (the glTF loader turns a panic in the `gltf` crate into an error).
    let caught = CAUGHT.load(Ordering::Relaxed) - panics_before;
    println!(
        "fuzz {name}: {} inputs, no panic escaped ({caught} caught by a loader's guard, at most: the count is shared by the targets running at once)",
        ran.load(Ordering::Relaxed)
    );
}

/// Panics seen by the panic hook, in any thread of this test binary.
static CAUGHT: AtomicUsize = AtomicUsize::new(0);

/// Counts panics and prints one line for each (where it happened), instead of the
/// default backtrace for a panic that a loader catches anyway.
fn install_panic_counter() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            CAUGHT.fetch_add(1, Ordering::Relaxed);
            if std::env::var_os("INKGRAPH_FUZZ_VERBOSE").is_some() {
                default(info);
            } else {
                eprintln!("panic: {info}");
            }
        }));
    });
}

/// The plan invariants the runtime relies on: every pass writes at least one texture
/// and every required input of a pass has one.
fn assert_runnable(graph: &Graph, what: &str) {
    let plan = match Plan::build(graph, 16, 16, 8192, &storage_class) {
        Ok(plan) => plan,
        Err(e) => panic!("{what}: a checked graph does not plan: {e}"),
    };
    for step in &plan.steps {
        let node = &graph.nodes[&step.node];
        assert!(
            step.outputs.iter().any(Option::is_some),
            "{what}: {} runs but writes nothing",
            step.node
        );
        for (socket, input) in node.spec.inputs.iter().zip(&step.inputs) {
            assert!(
                socket.optional || input.is_some(),
                "{what}: {}.{} has no texture",
                step.node,
                socket.name
            );
        }
    }
    assert!(
        plan.states.values().any(|s| *s != NodeState::Culled),
        "{what}: something reaches the output"
    );
}

const RON_TOKENS: &[&str] = &[
    "\"",
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "->",
    ".",
    "\n",
    "0",
    "-1",
    "1e-50",
    "1e40",
    "0.0",
    "NaN",
    "inf",
    "true",
    "\"scene\"",
    "kind:",
    "params:",
    "pos:",
    "\"opacity\": 0",
    "\"passes\": 0",
    "\"gamma\": 1.0",
    "\"light\": \"custom\"",
    "\"light_direction\": [0,0,0]",
    "\"ink\"",
    "\"dilate\"",
    "\"paper\"",
    "\"x\": (kind: \"gamma\"),",
    "\"scene.mask -> x.color\"",
    "version: 1",
    "output: \"scene.albedo\"",
    "\u{e9}",
    "\0",
];

#[test]
fn fuzz_graph_parse_check_and_plan() {
    let seeds = corpus("graph");
    let kinds = registry().kinds();
    fuzz("graph", |u| {
        if u.ratio(1, 2)? {
            let (name, bytes) = mutate(u, &seeds, RON_TOKENS)?;
            let text = String::from_utf8_lossy(&bytes);
            if let Ok(graph) = load_str(&text, Path::new(&name), registry()) {
                assert_runnable(&graph, &format!("mutated {name}:\n{text}"));
            }
        } else {
            let text = generated_graph(u, &kinds)?;
            if let Ok(mut graph) = load_str(&text, Path::new("generated.ron"), registry()) {
                assert_runnable(&graph, &format!("generated:\n{text}"));
                // And after random `--set` edits, which are checked like the file.
                let ids: Vec<String> = graph.nodes.keys().cloned().collect();
                for _ in 0..u.int_in_range(0..=3)? {
                    let id = u.choose(&ids)?;
                    let params: Vec<&str> =
                        graph.nodes[id].spec.params.iter().map(|p| p.name).collect();
                    if params.is_empty() {
                        continue;
                    }
                    let param = *u.choose(&params)?;
                    let value = *u.choose(&[
                        "0", "1", "-1", "1e-50", "0.5", "2,3,4", "srgb", "custom", "0,0,0", "x",
                    ])?;
                    let _ = graph.set_param(id, param, value);
                }
                assert_runnable(&graph, &format!("generated and edited:\n{text}"));
            }
        }
        Ok(())
    });
}

/// A random graph over the catalog: up to 8 nodes of random kinds with random values
/// for some parameters (in and out of range), random links between sockets of the
/// same type, and a random output.
fn generated_graph(u: &mut Unstructured<'_>, kinds: &[&'static str]) -> arbitrary::Result<String> {
    let count = u.int_in_range(1..=8)?;
    let mut nodes = Vec::new();
    for i in 0..count {
        let kind = if i == 0 { "scene" } else { *u.choose(kinds)? };
        let spec = registry().spec(kind).expect("listed kind");
        let mut params = Vec::new();
        for p in spec.params {
            if !u.ratio(1, 3)? {
                continue;
            }
            let value = match p.ty {
                ParamType::Float { min, max, .. } => {
                    let pick =
                        *u.choose(&[f64::from(min), f64::from(max), 0.0, 1e-50, -1.0, 1.5])?;
                    format!("{pick:?}")
                }
                ParamType::Int { min, max, .. } => format!("{}", u.choose(&[min, max, 0, -1, 1])?),
                ParamType::Bool { .. } => format!("{}", u.arbitrary::<bool>()?),
                ParamType::Choice { options, .. } => format!("\"{}\"", u.choose(options)?),
                ParamType::Vec3 { .. } => "[0.0, 0.0, 0.0]".to_string(),
                ParamType::Path => "\"\"".to_string(),
            };
            params.push(format!("\"{}\": {value}", p.name));
        }
        nodes.push((format!("n{i}"), kind, params.join(", ")));
    }
    // Frame sockets, then parameter sockets (a `tam` node's map into `tam_hatch`'s).
    let mut links = Vec::new();
    let frame = |s: &'static NodeSpec| (s.inputs, s.outputs);
    let param = |s: &'static NodeSpec| (s.param_inputs, s.param_outputs);
    for sockets in [frame, param] {
        for (to, to_kind, _) in &nodes {
            for input in sockets(registry().spec(to_kind).expect("kind")).0 {
                let sources: Vec<(String, &str)> = nodes
                    .iter()
                    .filter(|(from, _, _)| from != to)
                    .flat_map(|(from, kind, _)| {
                        sockets(registry().spec(kind).expect("kind"))
                            .1
                            .iter()
                            .filter(|o| o.ty == input.ty)
                            .map(move |o| (from.clone(), o.name))
                    })
                    .collect();
                if !sources.is_empty() && !u.ratio(1, 8)? {
                    let (from, socket) = u.choose(&sources)?;
                    links.push(format!("\"{from}.{socket} -> {to}.{}\"", input.name));
                }
            }
        }
    }
    // The output is a frame socket: of a node with one (a `tam` node has none).
    let with_outputs: Vec<_> = nodes
        .iter()
        .filter(|(_, kind, _)| !registry().spec(kind).expect("kind").outputs.is_empty())
        .collect();
    let (out_id, out_kind, _) = u.choose(&with_outputs)?;
    let outputs = registry().spec(out_kind).expect("kind").outputs;
    let output = format!("{out_id}.{}", u.choose(outputs)?.name);
    let body: Vec<String> = nodes
        .iter()
        .map(|(id, kind, params)| format!("\"{id}\": (kind: \"{kind}\", params: {{ {params} }})"))
        .collect();
    // This build's version, or the oldest, which `migrate` brings up (a `tam_hatch`
    // without a map link is given a `tam` node).
    let version = *u.choose(&[FORMAT_VERSION, OLDEST_VERSION])?;
    Ok(format!(
        "(version: {version}, nodes: {{ {} }}, links: [ {} ], output: \"{output}\")",
        body.join(", "),
        links.join(", ")
    ))
}

const OBJ_TOKENS: &[&str] = &[
    "\n",
    " ",
    "/",
    "//",
    "v ",
    "vn ",
    "vt ",
    "f ",
    "l ",
    "o x\n",
    "g y\n",
    "s off\n",
    "usemtl m\n",
    "mtllib none.mtl\n",
    "-1",
    "0",
    "9",
    "-2147483648",
    "99999999999",
    "1e38",
    "1e7",
    "-1e-45",
    "nan",
    "inf",
    "0.5",
    "\t",
    "\r\n",
    "#",
    "\\\n",
    "f 1 2 3\n",
    "v 1e30 0 0\n",
    "v 0 0 0 0\n",
    "f 1/1/1 2/2/2 3/3/3\n",
];

#[test]
fn fuzz_obj_loader() {
    let seeds = corpus("obj");
    fuzz("obj", |u| {
        let (_, bytes) = mutate(u, &seeds, OBJ_TOKENS)?;
        if let Ok(model) = inkgraph::scene::load_model_from_bytes(&bytes, "fuzz.obj") {
            assert_model_usable(&model);
        }
        Ok(())
    });
}

const GLTF_TOKENS: &[&str] = &[
    "0",
    "1",
    "-1",
    "4294967295",
    "18446744073709551615",
    "1e40",
    "null",
    "\"\"",
    "[]",
    "{}",
    ",",
    ":",
    "\"count\":0,",
    "\"byteOffset\":3,",
    "\"byteStride\":4,",
    "\"componentType\":5121,",
    "\"componentType\":5122,",
    "\"type\":\"VEC2\",",
    "\"mode\":0,",
    "\"_APP\":0,",
    "\"extensionsRequired\":[\"KHR_mesh_quantization\"],",
    "\"extensionsUsed\":[\"KHR_texture_transform\"],",
    "\"children\":[0],",
    "\"matrix\":[0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0],",
    "\"scale\":[0,0,0],",
    "\"uri\":\"/dev/zero\",",
    "\"uri\":\".\",",
    "\"uri\":\"%ff%fe\",",
    "\"sparse\":{\"count\":1},",
    "\"EXT_meshopt_compression\"",
    "\"mode\":\"TRIANGLES\",",
    "\"mode\":\"INDICES\",",
    "\"filter\":\"OCTAHEDRAL\",",
    "\"filter\":\"QUATERNION\",",
    "\"filter\":\"EXPONENTIAL\",",
    "\"byteStride\":256,",
    "\"count\":4294967295,",
    "\"fallback\":true",
    "\"normalized\":true,",
    "\"componentType\":5120,",
    "\"componentType\":5123,",
    "\"EXT_texture_webp\":{\"source\":0}",
    "\"KHR_texture_basisu\":{\"source\":0}",
    "\"mimeType\":\"image/ktx2\",",
    "\"NORMAL\"",
    "\"TEXCOORD_0\"",
    "\"POSITION\"",
];

#[test]
fn fuzz_gltf_loader() {
    let mut seeds = corpus("gltf");
    // The decoders' inputs (#35): glTF-Transform's meshopt (octahedral normals),
    // quantized and WebP boxes and the meshopt Fox (quaternion and exponential
    // filters), as GLBs (mutations reach their binary data) and as .gltf text with a
    // data: URI (mutations of the JSON keep the container whole).
    for name in [
        "box_meshopt.glb",
        "box_quantize.glb",
        "box_webp.glb",
        "fox_meshopt.glb",
    ] {
        let glb = std::fs::read(common::root().join("tests/data/gltf_transform").join(name))
            .expect("fixture");
        seeds.push((
            name.replace(".glb", ".gltf"),
            common::glb::embedded_gltf(&glb),
        ));
        seeds.push((name.to_owned(), glb));
    }
    fuzz("gltf", |u| {
        let (name, bytes) = mutate(u, &seeds, GLTF_TOKENS)?;
        let hint = if name.ends_with(".glb") {
            "fuzz.glb"
        } else {
            "fuzz.gltf"
        };
        if let Ok(model) = inkgraph::scene::load_model_from_bytes(&bytes, hint) {
            assert_model_usable(&model);
        }
        Ok(())
    });
}

/// What the renderer relies on in a loaded model: finite data, unit normals, indices
/// in range, a frameable size.
fn assert_model_usable(model: &inkgraph::scene::Model) {
    assert!(!model.indices.is_empty() && model.indices.len().is_multiple_of(3));
    assert!(model
        .indices
        .iter()
        .all(|&i| (i as usize) < model.vertices.len()));
    for v in &model.vertices {
        let n = glam::Vec3::from_array(v.normal);
        assert!(
            glam::Vec3::from_array(v.position).is_finite(),
            "position {:?}",
            v.position
        );
        assert!((n.length() - 1.0).abs() < 1e-3, "normal {n}");
        assert!(v.uv.iter().all(|x| x.is_finite()), "uv {:?}", v.uv);
    }
    let r = model.bounds.radius();
    assert!(r.is_finite() && r > 0.0, "radius {r}");
    for p in &model.primitives {
        assert!((p.material as usize) < model.materials.len());
    }
}

/// Pieces the path fuzzer joins into URIs and `Path` parameters: climbs, separators,
/// encodings, absolute and device paths, and the fixture's files (FIFO, folder,
/// symlinks out and in a loop).
const PATH_PIECES: &[&str] = &[
    "..",
    "/",
    "./",
    "\\",
    "%2e%2e",
    "%2F",
    "%00",
    "file://",
    "file:",
    "data:",
    ":",
    "?",
    "#",
    "//",
    "inside.bin",
    "inside.png",
    "sub",
    "secret.bin",
    "secret.png",
    "model",
    "graph",
    "fifo",
    "dir",
    "link_out",
    "link_in",
    "loop",
    "/etc/passwd",
    "/dev/zero",
    "/dev/stdin",
    "/proc/self/mem",
    "\u{1F600}",
    "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
];

/// A folder with a model folder and a graph folder inside (each with its own valid
/// files, a FIFO, a folder, a symlink out, one in and a loop) and, beside them, secret
/// files a confined path must never reach.
struct PathFixture {
    _dir: tempfile::TempDir,
    top: PathBuf,
    model: PathBuf,
    graph: PathBuf,
}

/// Three vec3 positions and three u16 indices (44 bytes, padded): the triangle
/// (0,0,0), (1,0,0), (0,`height`,0).
fn triangle_buffer(height: f32) -> Vec<u8> {
    [0f32, 0., 0., 1., 0., 0., 0., height, 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .chain([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()))
        .collect()
}

impl PathFixture {
    fn new() -> Self {
        let dir = tempfile::tempdir().expect("tempdir");
        let top = dir.path().canonicalize().expect("canonical");
        let png = |path: &Path| {
            image::GrayImage::from_pixel(2, 2, image::Luma([128]))
                .save(path)
                .expect("png")
        };
        std::fs::write(top.join("secret.bin"), triangle_buffer(3.0)).expect("secret");
        png(&top.join("secret.png"));
        let (model, graph) = (top.join("model"), top.join("graph"));
        for folder in [&model, &graph] {
            std::fs::create_dir_all(folder.join("sub")).expect("sub");
            std::fs::create_dir_all(folder.join("dir")).expect("dir");
            std::fs::write(folder.join("inside.bin"), triangle_buffer(1.0)).expect("bin");
            std::fs::write(folder.join("sub/inside.bin"), triangle_buffer(1.0)).expect("bin");
            png(&folder.join("inside.png"));
            png(&folder.join("sub/inside.png"));
            #[cfg(unix)]
            {
                let c = std::ffi::CString::new(folder.join("fifo").as_os_str().as_encoded_bytes())
                    .expect("path");
                assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo");
                std::os::unix::fs::symlink("../secret.bin", folder.join("link_out")).expect("ln");
                std::os::unix::fs::symlink("inside.bin", folder.join("link_in")).expect("ln");
                std::os::unix::fs::symlink("loop", folder.join("loop")).expect("ln");
            }
        }
        PathFixture {
            _dir: dir,
            top,
            model,
            graph,
        }
    }

    /// A path of 1 to 6 pieces (the fixture's own absolute folders among them).
    fn path(&self, u: &mut Unstructured<'_>) -> arbitrary::Result<String> {
        let mut path = String::new();
        for _ in 0..u.int_in_range(1..=6)? {
            match u.int_in_range(0..=9)? {
                0 => path.push_str(&self.top.display().to_string()),
                1 => path.push('/'),
                _ => path.push_str(u.choose(PATH_PIECES)?),
            }
        }
        Ok(path)
    }
}

/// Paths from the pieces above, as glTF buffer URIs and as a graph's `paper.texture`,
/// under the default confinement and with everything allowed. The properties: no
/// panic and no hang (a FIFO or device is refused, never waited on), and a confined
/// load never reads outside its folder: a model loaded from such a URI has the
/// inside triangle's shape (1:1), never the secret one's (1:3), and a texture path
/// `check_paths` accepts resolves inside the graph's folder.
#[test]
fn fuzz_paths() {
    use inkgraph::scene::{load_model_with, LoadOptions};
    use inkgraph::untrusted::Confinement;
    let fixture = PathFixture::new();
    let text = std::fs::read_to_string(common::root().join("graphs/paper.ron")).expect("preset");
    let mut graph = load_str(&text, &fixture.graph.join("g.ron"), registry()).expect("graph");
    graph.base_dir = Some(fixture.graph.clone());
    let gltf = |uri: &str| {
        let uri = serde_json::to_string(uri).expect("a JSON string");
        format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"buffers":[{{"byteLength":44,"uri":{uri}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":6}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,3,0]}},{{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}]}}"#
        )
    };
    let model_file = fixture.model.join("fuzz.gltf");
    let confined = LoadOptions::default();
    let anywhere = LoadOptions {
        confinement: Confinement::anywhere(),
        ..LoadOptions::default()
    };
    fuzz("paths", |u| {
        let path = fixture.path(u)?;
        std::fs::write(&model_file, gltf(&path)).expect("write the model");
        if let Ok(model) = load_model_with(&model_file, &confined) {
            let size = model.bounds.max - model.bounds.min;
            assert!(
                (size.y - size.x).abs() < 1e-3 * size.x,
                "{path:?}: a confined model read the secret buffer (size {size})"
            );
        }
        let _ = load_model_with(&model_file, &anywhere);

        if graph.set_param("paper", "texture", &path).is_ok() {
            let problems = inkgraph::runtime::check_paths(&graph, &Confinement::confined());
            if problems.is_empty() {
                let resolved = fixture.graph.join(&path).canonicalize().expect("accepted");
                assert!(
                    resolved.starts_with(&fixture.graph),
                    "{path:?}: accepted, but resolves to {}",
                    resolved.display()
                );
            }
            let _ = inkgraph::runtime::check_paths(&graph, &Confinement::anywhere());
        }
        Ok(())
    });
}
