//! The file browser (open, save as, load model, export, a `Path` parameter's `…`): one
//! egui-file-dialog for every purpose, told what it is for by a [`Browse`]. Separate
//! because its purpose travels with it: what happens to the picked file is decided when
//! it comes back, possibly frames later.

use std::path::PathBuf;

use crate::graph::Value;

use super::app::{set_param, EditorApp};
use super::dialogs::{Dialog, Then};
use super::files;

/// What the file browser was opened for.
#[derive(Clone, Debug, PartialEq)]
pub enum Browse {
    /// Open a graph.
    Open,
    /// Save the graph under a new name.
    SaveAs,
    /// Load a model.
    Model,
    /// Choose the export's file; the export dialog comes back with these settings.
    ExportTo(ExportSettings),
    /// Set a `Path` parameter.
    Param {
        /// The node.
        node: String,
        /// The parameter.
        param: &'static str,
    },
}

/// The export dialog's settings besides the file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportSettings {
    /// Width to export at.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Supersampling factor.
    pub supersample: u32,
    /// Every frame of the clip shown, numbered, in place of one still.
    pub frames: bool,
}

/// The file browser's filters.
const GRAPH_FILES: &str = "graphs (.ron)";
const MODEL_FILES: &str = "models (.gltf .glb .obj)";
const IMAGE_FILES: &str = "images (.png .jpg)";

/// The file browser with its filters, closed.
pub(super) fn file_browser() -> egui_file_dialog::FileDialog {
    egui_file_dialog::FileDialog::new()
        .add_file_filter_extensions(GRAPH_FILES, vec!["ron"])
        .add_file_filter_extensions(MODEL_FILES, vec!["gltf", "glb", "obj"])
        .add_file_filter_extensions(IMAGE_FILES, vec!["png", "jpg", "jpeg"])
}

impl EditorApp {
    /// What the file browser is open for, while it is open.
    pub fn browsing(&self) -> Option<Browse> {
        (*self.browser.state() == egui_file_dialog::DialogState::Open)
            .then(|| self.browser.user_data::<Browse>().cloned())
            .flatten()
    }

    /// Opens the file browser for `purpose`, in the graph's folder.
    pub fn browse(&mut self, purpose: Browse) {
        let folder = self.session.folder().unwrap_or_else(|| PathBuf::from("."));
        let default_file_name = match &purpose {
            Browse::SaveAs => self
                .session
                .file
                .as_ref()
                .and_then(|f| f.file_name())
                .map_or("graph.ron".to_string(), |n| {
                    n.to_string_lossy().into_owned()
                }),
            Browse::ExportTo(_) => "render.png".to_string(),
            _ => String::new(),
        };
        let config = self.browser.config_mut();
        config.initial_directory = folder;
        config.default_file_name = default_file_name;
        config.default_file_filter = Some(
            match &purpose {
                Browse::Open | Browse::SaveAs => GRAPH_FILES,
                Browse::Model => MODEL_FILES,
                Browse::ExportTo(_) | Browse::Param { .. } => IMAGE_FILES,
            }
            .to_string(),
        );
        match purpose {
            Browse::SaveAs | Browse::ExportTo(_) => self.browser.save_file(),
            _ => self.browser.pick_file(),
        }
        self.browser.set_user_data(purpose);
    }

    /// Draws the file browser while it is open and acts on a picked file.
    pub(super) fn file_browser(&mut self, ctx: &egui::Context) {
        self.browser.update(ctx);
        let Some(path) = self.browser.take_picked() else {
            return;
        };
        let Some(purpose) = self.browser.user_data::<Browse>().cloned() else {
            return;
        };
        self.picked(purpose, path);
    }

    /// Does what the file browser was opened for with `path` (tests call it directly).
    pub fn picked(&mut self, purpose: Browse, path: PathBuf) {
        match purpose {
            Browse::Open => self.guarded(Then::Open(path)),
            Browse::SaveAs => {
                self.save_as(&path);
            }
            Browse::Model => self.load_model(&path),
            Browse::ExportTo(settings) => {
                self.dialog = Some(Dialog::Export {
                    path: path.display().to_string(),
                    settings,
                })
            }
            Browse::Param { node, param } => {
                let stored = files::relative_to_graph(&path, self.session.file.as_deref());
                let edit = set_param(&node, param, Value::Path(stored));
                self.apply(edit, false);
            }
        }
    }
}
