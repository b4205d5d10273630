//! The editor (`inkgraph edit`, cargo feature `editor`): a window with the node
//! graph (egui-snarl) and live previews rendered through the runtime's
//! [`crate::runtime::Renderer`], editing the same RON files as the CLI.
//!
//! Invariant: the graph document is the source of truth. Every change is an
//! [`crate::graph::edit::Edit`]; the snarl view and the previews are rebuilt from the
//! document. Nothing outside this module imports egui.

pub mod app;
mod browser;
mod camera;
mod command_line;
mod dialogs;
mod export;
pub mod files;
mod frame_log;
mod graph_panel;
pub mod graph_view;
mod input;
pub mod keys;
pub mod node_search;
mod panels;
pub mod params;
pub mod preview;
mod preview_link;
mod problems;
mod selection;
mod session;
mod shader_watch;
mod sockets;
mod timeline;
mod viewer;
mod window;
pub mod window_bench;
mod wires;
