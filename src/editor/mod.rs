//! The editor (`inkgraph edit`, cargo feature `editor`): an eframe window with the node
//! graph (egui-snarl) and live previews rendered through the runtime's
//! [`crate::runtime::Renderer`], editing the same RON files as the CLI.
//!
//! Invariant: the graph document is the source of truth. Every change is an
//! [`crate::graph::edit::Edit`]; the snarl view and the previews are rebuilt from the
//! document. Nothing outside this module imports egui.

pub mod app;
pub mod files;
pub mod graph_view;
pub mod node_search;
pub mod params;
pub mod preview;
