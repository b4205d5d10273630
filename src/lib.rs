//! inkgraph: a node-graph effect editor and headless runtime for non-photorealistic
//! rendering (cel shading, outlines, paper, hatching) over real 3D models.
//!
//! The layers, from data to GPU (see ARCHITECTURE.md):
//! [`graph`] (the RON document and its checks) → [`plan`] (cull, order, bypass,
//! allocate) → [`runtime`] (wgpu execution) with the techniques in [`nodes`] and the
//! models, cameras and lights in [`scene`].

pub mod atomic;
pub mod defaults;
pub mod docs;
#[cfg(feature = "editor")]
pub mod editor;
pub mod frames;
pub mod graph;
pub mod nodes;
pub mod plan;
pub mod runtime;
pub mod scene;
pub mod units;
pub mod untrusted;
