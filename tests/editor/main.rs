//! The editor, driven through its UI with egui_kittest (wgpu on whatever adapter exists,
//! lavapipe in CI, no display), one module per concern: the document as a file, editing,
//! previews, the timeline, the selection and Blender's gestures; `support` holds what
//! they share.
#![cfg(feature = "editor")]

#[path = "../common/mod.rs"]
mod common;

mod document;
mod editing;
mod gestures;
mod nodes;
mod performance;
mod previews;
mod selection;
mod support;
mod timeline;
mod wires;
