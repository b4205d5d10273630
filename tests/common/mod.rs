//! Helpers shared by the integration tests: a renderer on whatever adapter exists (in
//! CI a missing adapter is a failure, not a skip), graphs from text, shared assets.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use inkgraph::graph::{load_str, Graph};
use inkgraph::nodes::registry;
use inkgraph::runtime::{Gpu, RenderedFrame, Renderer};
use inkgraph::scene::Model;

/// A renderer showing `model`. Panics with the adapter error when there is no GPU
/// adapter at all: tests must not pass silently without one.
pub fn renderer(model: Model) -> Renderer {
    let gpu =
        Gpu::headless().unwrap_or_else(|e| panic!("no GPU adapter for the render tests: {e}"));
    Renderer::new(gpu, model).expect("renderer")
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

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `../shared/assets`, or `None` (after printing the skip line) when it is absent, as in
/// a user's fresh clone.
pub fn shared_assets() -> Option<PathBuf> {
    let dir = root().join("../shared/assets");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!("skipped: ../shared not present");
        None
    }
}

/// A graph with the scene wired straight to the output socket `output` (e.g. `mask`).
pub fn scene_only(output: &str, scene_params: &str) -> Graph {
    graph(&format!(
        r#"(version: 1, nodes: {{ "scene": (kind: "scene", params: {{ {scene_params} }}) }}, links: [], output: "scene.{output}")"#
    ))
}
