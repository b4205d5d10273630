//! Helpers shared by the integration tests: a renderer on whatever adapter exists (in
//! CI a missing adapter is a failure, not a skip), graphs from text, shared assets.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use inkgraph::graph::{load_str, Graph};
use inkgraph::nodes::registry;
use inkgraph::runtime::{Gpu, RenderedFrame, Renderer};
use inkgraph::scene::Model;

mod files;
pub mod glb;
#[allow(unused_imports)] // each test crate uses some of the helpers
pub use files::{names_in, shared_assets, skipped};

/// A renderer showing `model`. Panics with the adapter error when there is no GPU
/// adapter at all: tests must not pass silently without one.
pub fn renderer(model: Model) -> Renderer {
    let gpu =
        Gpu::headless().unwrap_or_else(|e| panic!("no GPU adapter for the render tests: {e}"));
    Renderer::new(gpu, model, registry()).expect("renderer")
}

/// A graph checked from RON text.
pub fn graph(text: &str) -> Graph {
    load_str(text, Path::new("<test graph>"), registry()).unwrap_or_else(|e| panic!("{e}"))
}

/// Renders `graph` on `model` at `size`×`size`.
pub fn render(graph: &Graph, model: Model, size: u32) -> RenderedFrame {
    renderer(model)
        .render(graph, size, size)
        .unwrap_or_else(|e| panic!("render failed: {e}"))
}

/// One frame of `graph` at `size`×`size` rendering `roots`, each read back: its pixels.
pub fn render_roots(
    renderer: &mut Renderer,
    graph: &Graph,
    size: u32,
    roots: &[inkgraph::graph::Endpoint],
) -> Vec<Vec<[f32; 4]>> {
    let frame = renderer.frame(graph, size, size, roots).expect("frame");
    frame
        .outputs
        .iter()
        .map(|t| renderer.read_back(t).expect("read back").pixels)
        .collect()
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Fails when the committed generated file `rel` (from the repository root) differs from
/// `expected`, saying `regenerate` (how to bring it up to date); with
/// `INKGRAPH_UPDATE_DOCS` set, writes `expected` there first.
pub fn assert_generated_doc_current(rel: &str, expected: &str, regenerate: &str) {
    let path = root().join(rel);
    if std::env::var_os("INKGRAPH_UPDATE_DOCS").is_some() {
        std::fs::write(&path, expected).unwrap_or_else(|e| panic!("write {rel}: {e}"));
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(committed == expected, "{rel} is stale: {regenerate}");
}

/// The preset `graphs/<name>`, loaded as the CLI loads a file.
pub fn preset(name: &str) -> Graph {
    inkgraph::graph::load_file(&root().join("graphs").join(name), registry())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// sketch.ron with the inked colour taken from the lighting (`lighting.color ->
/// hatch_ink.color`) and the paper at opacity 0.5: lighting, read by cel, hatch and the
/// ink, runs as a group of its own whose background is one value, cleared to
/// `lighting.background`, and the last group's background, drawn from that clear, is
/// kept (and drawn again over the lines' marks, which show through the paper).
pub fn sketch_inking_the_light() -> Graph {
    let text = std::fs::read_to_string(root().join("graphs/sketch.ron"))
        .expect("sketch")
        .replace(
            "\"tone.color -> hatch_ink.color\"",
            "\"lighting.color -> hatch_ink.color\"",
        );
    let mut graph = graph(&text);
    assert!(graph
        .links
        .iter()
        .any(|l| l.from.node == "lighting" && l.to.node == "hatch_ink"));
    graph.set_param("paper", "opacity", "0.5").expect("opacity");
    graph
}

/// The Fox shipped in `assets/` (glTF, 576 triangles).
pub fn fox() -> Model {
    inkgraph::scene::load_model_with(&assets().join("Fox.glb"), &Default::default())
        .expect("assets/Fox.glb")
}

/// The preset graphs in `graphs/`, sorted.
pub fn preset_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("graphs"))
        .expect("graphs/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "graphs/ has presets");
    files
}

/// The models shipped in the repository (`assets/`, see its LICENSES.md): always there.
pub fn assets() -> PathBuf {
    root().join("assets")
}

/// The models every "each model" test walks: all of `assets/`, relative to it.
pub const SHIPPED_MODELS: [&str; 9] = [
    "Fox.glb",
    "BoxTextured/BoxTextured.gltf",
    "SimpleSparseAccessor.gltf",
    "TriangleWithoutIndices.gltf",
    "spot/spot_triangulated.obj",
    "spot/spot_quadrangulated.obj",
    "spot/spot_control_mesh.obj",
    "teapot.obj",
    "spider/spider.obj",
];

/// The shipped models, then the shared-only bunny where `../shared` is present (`what`
/// names the test for the skip line), as absolute paths.
pub fn all_models(what: &str) -> Vec<PathBuf> {
    let mut models: Vec<PathBuf> = SHIPPED_MODELS.iter().map(|m| assets().join(m)).collect();
    if let Some(shared) = shared_assets(&format!("{what} on stanford-bunny.obj")) {
        models.push(shared.join("stanford-bunny.obj"));
    }
    models
}

/// A graph with the scene wired straight to the output socket `output` (e.g. `mask`).
pub fn scene_only(output: &str, scene_params: &str) -> Graph {
    graph(&format!(
        r#"(version: 1, nodes: {{ "scene": (kind: "scene", params: {{ {scene_params} }}) }}, links: [], output: "scene.{output}")"#
    ))
}

/// One piece of a test model: triangles with their own material colour.
#[derive(Clone)]
pub struct Part {
    /// Vertices (position, normal, uv).
    pub vertices: Vec<inkgraph::scene::Vertex>,
    /// Triangle list into `vertices`.
    pub indices: Vec<u32>,
    /// Linear base colour.
    pub color: [f32; 4],
}

/// A model built from `parts` (one primitive and material each). `bounds` defaults to
/// the box around all vertices; passing a box fixes the camera's framing.
pub fn model(parts: Vec<Part>, bounds: Option<inkgraph::scene::Aabb>) -> Model {
    use inkgraph::scene::{Aabb, Material, Primitive};
    let mut m = Model {
        name: "test".to_string(),
        vertices: Vec::new(),
        indices: Vec::new(),
        primitives: Vec::new(),
        materials: Vec::new(),
        textures: Vec::new(),
        bounds: Aabb {
            min: glam::Vec3::ZERO,
            max: glam::Vec3::ZERO,
        },
        origin: glam::DVec3::ZERO,
        lights: Vec::new(),
        cameras: Vec::new(),
        warnings: Vec::new(),
        motion: None,
        moving_extent: None,
    };
    for (i, part) in parts.into_iter().enumerate() {
        let base = m.vertices.len() as u32;
        m.primitives.push(Primitive {
            first_index: m.indices.len() as u32,
            index_count: part.indices.len() as u32,
            material: i as u32,
        });
        m.materials.push(Material {
            name: format!("part{i}"),
            base_color: part.color,
            texture: None,
        });
        m.indices.extend(part.indices.iter().map(|k| k + base));
        m.vertices.extend(part.vertices);
    }
    m.bounds = bounds.unwrap_or_else(|| {
        let points = m.vertices.iter().map(|v| glam::Vec3::from(v.position));
        let min = points
            .clone()
            .fold(glam::Vec3::splat(f32::MAX), glam::Vec3::min);
        let max = points.fold(glam::Vec3::splat(f32::MIN), glam::Vec3::max);
        Aabb { min, max }
    });
    m
}

/// A flat quad with corners `c[0..4]` (counter-clockwise seen from the side `normal`
/// points to); uv (0,0), (1,0), (1,1), (0,1).
pub fn quad(c: [glam::Vec3; 4], normal: glam::Vec3, color: [f32; 4]) -> Part {
    let uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    Part {
        vertices: (0..4)
            .map(|i| inkgraph::scene::Vertex {
                position: c[i].into(),
                normal: normal.normalize().into(),
                uv: uv[i],
            })
            .collect(),
        indices: vec![0, 1, 2, 0, 2, 3],
        color,
    }
}

/// A cube standing on a floor: 14 triangles, large on screen at any test size, so fused
/// passes draw the G-buffer values they read from the mesh (`Plan::drawn`). The
/// default scene's 14 500 triangles are small there, and have them loaded instead
/// (`runtime::region::small_triangles`).
pub fn coarse_model() -> Model {
    model(
        vec![
            floor(-0.5, 1.5, [0.6, 0.6, 0.6, 1.0]),
            cube(glam::Vec3::ZERO, 0.5, [0.8, 0.35, 0.2, 1.0]),
        ],
        None,
    )
}

/// A horizontal square at height `y`, facing +Y, of half-size `half`.
pub fn floor(y: f32, half: f32, color: [f32; 4]) -> Part {
    use glam::Vec3;
    quad(
        [
            Vec3::new(-half, y, half),
            Vec3::new(half, y, half),
            Vec3::new(half, y, -half),
            Vec3::new(-half, y, -half),
        ],
        Vec3::Y,
        color,
    )
}

/// An axis-aligned cube with flat faces.
pub fn cube(center: glam::Vec3, half: f32, color: [f32; 4]) -> Part {
    use glam::Vec3;
    let mut part = Part {
        vertices: Vec::new(),
        indices: Vec::new(),
        color,
    };
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            let u = if axis == 0 { Vec3::Y } else { Vec3::X };
            // u × v = n: the corners run counter-clockwise seen from outside.
            let v = n.cross(u);
            let corners = [n - u - v, n + u - v, n + u + v, n - u + v].map(|p| center + p * half);
            let face = quad(corners, n, color);
            let base = part.vertices.len() as u32;
            part.vertices.extend(face.vertices);
            part.indices.extend(face.indices.iter().map(|k| k + base));
        }
    }
    part
}

/// A UV sphere with smooth normals.
pub fn sphere(center: glam::Vec3, radius: f32, color: [f32; 4]) -> Part {
    sphere_with(center, radius, (64, 32), color)
}

/// A UV sphere of `segments` × `rings` quads with smooth (interpolated) normals: a
/// low-poly one is the smooth-shaded low-poly model of the tangent-outline tests.
pub fn sphere_with(
    center: glam::Vec3,
    radius: f32,
    (segments, rings): (u32, u32),
    color: [f32; 4],
) -> Part {
    let mut vertices = Vec::new();
    for r in 0..=rings {
        for s in 0..=segments {
            let theta = std::f32::consts::PI * r as f32 / rings as f32;
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let n = glam::Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            vertices.push(inkgraph::scene::Vertex {
                position: (center + n * radius).into(),
                normal: n.into(),
                uv: [s as f32 / segments as f32, r as f32 / rings as f32],
            });
        }
    }
    Part {
        vertices,
        indices: grid_indices(rings, segments),
        color,
    }
}

/// Two triangles per cell of a (rows + 1) × (columns + 1) vertex grid, row by row: the
/// indices of a sphere, a ring or a tube swept along its rows.
pub fn grid_indices(rows: u32, columns: u32) -> Vec<u32> {
    let mut indices = Vec::new();
    for r in 0..rows {
        for c in 0..columns {
            let a = r * (columns + 1) + c;
            let b = a + columns + 1;
            indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    indices
}

/// HSV hue in degrees of an RGB colour with some chroma (max − min > 0; callers decide
/// how grey is too grey to have one).
pub fn hue(c: [f64; 3]) -> f64 {
    let max = c[0].max(c[1]).max(c[2]);
    let chroma = max - c[0].min(c[1]).min(c[2]);
    let h = if max == c[0] {
        ((c[1] - c[2]) / chroma).rem_euclid(6.0)
    } else if max == c[1] {
        (c[2] - c[0]) / chroma + 2.0
    } else {
        (c[0] - c[1]) / chroma + 4.0
    };
    h * 60.0
}

/// The camera the scene node builds for `model` with `mode` at a square frame.
pub fn camera(model: &Model, mode: inkgraph::scene::CameraMode) -> inkgraph::scene::CameraMatrices {
    camera_framed(model, mode, inkgraph::scene::Framing::Fit)
}

/// [`camera`] with the scene's `framing`: `Sphere` depends on the model's bounds alone,
/// so a fixture that fixes its bounds (`model(parts, Some(bounds))`) fixes its camera
/// whatever its geometry (`"framing": "sphere"` in its graph).
pub fn camera_framed(
    model: &Model,
    mode: inkgraph::scene::CameraMode,
    framing: inkgraph::scene::Framing,
) -> inkgraph::scene::CameraMatrices {
    let setup = inkgraph::scene::CameraSetup {
        mode,
        rotate_deg: glam::Vec3::ZERO,
        fov_y_deg: 40.0,
        aspect: 1.0,
        framing,
        ..Default::default()
    };
    inkgraph::scene::frame_model(model, &setup).expect("camera")
}

/// World positions of a view-space position image (with no model rotation or offset the
/// model frame is the world frame); `None` where the pixel is background.
pub fn world_positions(
    positions: &inkgraph::runtime::Image,
    camera: &inkgraph::scene::CameraMatrices,
) -> Vec<Option<glam::Vec3>> {
    let world_from_view = camera.view.inverse();
    positions
        .pixels
        .iter()
        .map(|p| {
            (p[3] > 0.5)
                .then(|| world_from_view.transform_point3(glam::Vec3::new(p[0], p[1], p[2])))
        })
        .collect()
}

/// A copy of the repository's `shaders/` in a fresh temporary folder (hot-reload tests
/// edit it); the folder lives as long as the returned guard.
pub fn shaders_copy() -> (tempfile::TempDir, PathBuf) {
    fn copy(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).expect("create shader folder");
        for entry in std::fs::read_dir(from).expect("read shaders/") {
            let entry = entry.expect("entry");
            let target = to.join(entry.file_name());
            if entry.file_type().expect("type").is_dir() {
                copy(&entry.path(), &target);
            } else {
                std::fs::copy(entry.path(), &target).expect("copy shader");
            }
        }
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let shaders = dir.path().join("shaders");
    copy(&root().join("shaders"), &shaders);
    (dir, shaders)
}

/// Replaces `from` by `to` in the file at `path` (which must contain it).
pub fn edit_file(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).expect("read");
    assert!(text.contains(from), "{} has no {from:?}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).expect("write");
}

/// One 8-connected piece of `on` pixels.
pub struct Piece {
    /// Its pixel count.
    pub size: usize,
    /// Whether it touches the image's border.
    pub touches_edge: bool,
}

/// The 8-connected pieces of the `on` pixels of a `width`×`height` image (8 neighbours:
/// a steep stroke one pixel thick steps diagonally).
pub fn pieces(on: &[bool], width: usize, height: usize) -> Vec<Piece> {
    labelled_pieces(on, width, height).0
}

/// [`pieces`], with the index of each pixel's piece among them (`usize::MAX` off).
pub fn labelled_pieces(on: &[bool], width: usize, height: usize) -> (Vec<Piece>, Vec<usize>) {
    let mut label = vec![usize::MAX; on.len()];
    let mut pieces = Vec::new();
    for start in 0..on.len() {
        if !on[start] || label[start] != usize::MAX {
            continue;
        }
        let mut stack = vec![start];
        label[start] = pieces.len();
        let mut piece = Piece {
            size: 0,
            touches_edge: false,
        };
        while let Some(i) = stack.pop() {
            piece.size += 1;
            let (x, y) = (i % width, i / width);
            piece.touches_edge |= x == 0 || y == 0 || x == width - 1 || y == height - 1;
            for (dx, dy) in (-1i64..=1).flat_map(|dy| (-1i64..=1).map(move |dx| (dx, dy))) {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if nx < 0 || ny < 0 || nx >= width as i64 || ny >= height as i64 {
                    continue;
                }
                let j = ny as usize * width + nx as usize;
                if on[j] && label[j] == usize::MAX {
                    label[j] = pieces.len();
                    stack.push(j);
                }
            }
        }
        pieces.push(piece);
    }
    (pieces, label)
}

/// The text of `fn name(...) { ... }` in `source` (brace-matched).
pub fn wgsl_function(source: &str, name: &str) -> String {
    wgsl_item(source, &format!("fn {name}("))
}

/// The text of `struct name { … }` in WGSL `source` (a node's `Params`, so a test
/// builds the very struct the shader reads).
pub fn wgsl_struct(source: &str, name: &str) -> String {
    wgsl_item(source, &format!("struct {name} {{"))
}

/// The item of `source` that starts with `head`, through its closing brace.
fn wgsl_item(source: &str, head: &str) -> String {
    let start = source
        .find(head)
        .unwrap_or_else(|| panic!("{head} not found"));
    let open = start + source[start..].find('{').expect("body");
    let mut depth = 0;
    for (i, c) in source[open..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return source[start..=open + i].to_string();
                }
            }
            _ => {}
        }
    }
    panic!("{head}: unbalanced braces")
}

/// Every registered kind's shader, composed as a renderer composes it for an adapter
/// that gathers or not (`ShaderComposer::set_gathers`): (file, module) pairs.
pub fn every_kind_shader(gathers: bool) -> Vec<(String, wgpu::naga::Module)> {
    let mut composer = inkgraph::runtime::ShaderComposer::new().expect("shared modules compose");
    composer.set_gathers(gathers);
    registry()
        .all()
        .iter()
        .filter(|kind| kind.wgsl().is_some() || kind.pointwise().is_some())
        .map(|kind| {
            composer
                .compose_kind(&inkgraph::runtime::shaders_of(*kind))
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect()
}

/// Runs the inkgraph binary with `args` in `dir`.
pub fn inkgraph(dir: &Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run inkgraph")
}

/// A JSON file (a manifest), parsed.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The frame numbers whose entry in a render manifest has `status`, in its order.
pub fn frames_with(manifest: &serde_json::Value, status: &str) -> Vec<u64> {
    manifest["frames"]
        .as_array()
        .expect("a manifest's frames")
        .iter()
        .filter(|f| f["status"] == status)
        .map(|f| f["frame"].as_u64().expect("a frame number"))
        .collect()
}
