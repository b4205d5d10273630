//! What `inkgraph render` shows with no arguments: an embedded graph and a procedural
//! scene, compiled into the binary so a fresh install needs no files at all.

use std::path::Path;

use crate::graph::{load_str, Graph, GraphError};
use crate::nodes::registry;
use crate::scene::procedural::default_scene;
use crate::scene::Model;

/// The embedded default look, as RON.
pub const GRAPH_RON: &str = include_str!("../graphs/sketch.ron");

/// How the embedded graph is named in messages.
pub const GRAPH_NAME: &str = "<embedded graphs/sketch.ron>";

/// The embedded default graph, checked.
pub fn graph() -> Result<Graph, GraphError> {
    load_str(GRAPH_RON, Path::new(GRAPH_NAME), registry())
}

/// The embedded default model: a procedural scene (no asset file, no license to carry).
pub fn model() -> Model {
    default_scene()
}
