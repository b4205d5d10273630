//! The modal dialogs (unsaved changes, export, autosave recovery) and the "ask before
//! dropping unsaved work" rule that opens the first of them. Separate from the panels:
//! a dialog takes the keyboard and the screen until it is answered, and decides what
//! runs after it.

use std::path::{Path, PathBuf};

use crate::graph::edit::canonical_ron;

use super::app::EditorApp;
use super::browser::{Browse, ExportSettings};
use super::files;

/// What a confirmation dialog does when the user agrees to drop unsaved work.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Then {
    Quit,
    Open(PathBuf),
    New(Option<PathBuf>),
}

/// The modal dialog on screen, if any.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Dialog {
    Discard(Then),
    Export {
        path: String,
        settings: ExportSettings,
    },
    Recover {
        autosave: PathBuf,
        text: String,
    },
}

impl Dialog {
    /// The export dialog with its first settings.
    pub(super) fn export() -> Dialog {
        Dialog::Export {
            path: "render.png".to_string(),
            settings: ExportSettings {
                width: 1024,
                height: 1024,
                supersample: 1,
                frames: false,
            },
        }
    }
}

/// What a dialog's frame decided: whether it closes, and the dialog to keep drawing
/// when it does not (the export dialog's edited fields).
struct Answer {
    close: bool,
    keep: Dialog,
}

impl EditorApp {
    /// Opens the export dialog (File → Export PNG…).
    pub fn open_export_dialog(&mut self) {
        self.dialog = Some(Dialog::export());
    }

    /// Runs `then` now, or asks first when there is unsaved work.
    pub(super) fn guarded(&mut self, then: Then) {
        if self.is_dirty() {
            self.dialog = Some(Dialog::Discard(then));
        } else {
            self.run_then(then);
        }
    }

    fn run_then(&mut self, then: Then) {
        match then {
            Then::Quit => self.window.close(),
            Then::Open(path) => self.open(&path),
            Then::New(preset) => self.new_from(preset.as_deref()),
        }
    }

    /// The window's close button asks first when there is unsaved work.
    pub(super) fn handle_close(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested())
            && !self.window.allow_close
            && self.is_dirty()
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.dialog = Some(Dialog::Discard(Then::Quit));
        }
    }

    /// Draws the dialog on screen, if any.
    pub(super) fn dialogs(&mut self, ctx: &egui::Context) {
        // The dialog is taken out while it is drawn; its buttons may open another one
        // (Save → Save as), which then replaces it.
        let Some(dialog) = self.dialog.take() else {
            return;
        };
        let mut answer = Answer {
            close: false,
            keep: dialog.clone(),
        };
        egui::Modal::new(egui::Id::new("inkgraph.dialog")).show(ctx, |ui| {
            ui.set_min_width(360.0);
            match dialog {
                Dialog::Discard(then) => answer.close = self.discard_dialog(ui, &then),
                Dialog::Export { path, settings } => {
                    answer = self.export_dialog(ui, path, settings)
                }
                Dialog::Recover { autosave, text } => {
                    answer.close = self.recover_dialog(ui, &autosave, &text)
                }
            }
        });
        if !answer.close && self.dialog.is_none() {
            self.dialog = Some(answer.keep);
        }
    }

    /// "The graph has unsaved changes": save, discard or cancel, then `then`. Returns
    /// whether the dialog closes.
    fn discard_dialog(&mut self, ui: &mut egui::Ui, then: &Then) -> bool {
        let mut close = false;
        ui.label("The graph has unsaved changes.");
        ui.horizontal(|ui| {
            if ui.button("Save").clicked() {
                close = true;
                if self.save() {
                    self.run_then(then.clone());
                }
            }
            if ui.button("Discard changes").clicked() {
                close = true;
                files::remove_autosave(self.session.file.as_deref(), &self.options.data_dir);
                self.session
                    .mark_saved(canonical_ron(&self.session.doc, self.catalog));
                self.run_then(then.clone());
            }
            if ui.button("Cancel").clicked() {
                close = true;
            }
        });
        close
    }

    /// The export settings: file, size, supersampling, and (a clip shown) a still or
    /// every frame of the clip, numbered as `inkgraph render --frames` numbers them.
    fn export_dialog(
        &mut self,
        ui: &mut egui::Ui,
        mut path: String,
        mut settings: ExportSettings,
    ) -> Answer {
        let mut close = false;
        ui.label("Export PNG (the same render as `inkgraph render`):");
        ui.horizontal(|ui| {
            ui.text_edit_singleline(&mut path);
            if ui.button("…").on_hover_text("choose the file").clicked() {
                close = true;
                self.browse(Browse::ExportTo(settings));
            }
        });
        ui.horizontal(|ui| {
            ui.add(
                egui::DragValue::new(&mut settings.width)
                    .range(1..=8192)
                    .prefix("w "),
            );
            ui.add(
                egui::DragValue::new(&mut settings.height)
                    .range(1..=8192)
                    .prefix("h "),
            );
            ui.add(
                egui::DragValue::new(&mut settings.supersample)
                    .range(1..=crate::runtime::MAX_SUPERSAMPLE)
                    .prefix("supersample ")
                    .suffix("×"),
            )
            .on_hover_text("render at k× the size and filter down (anti-aliasing)");
        });
        let clip = self.timeline.state();
        let frames = match clip.clip {
            Some(name) => {
                let label = format!(
                    "every frame of {name}: 1–{} at {} fps",
                    clip.frames, clip.fps
                );
                ui.checkbox(&mut settings.frames, label)
                    .on_hover_text("frame F at (F − 1) / fps seconds, into the file numbered F");
                settings.frames.then_some(clip.frames)
            }
            None => None,
        };
        let out = PathBuf::from(path.trim());
        match frames {
            Some(count) => ui.label(format!(
                "writes {} … {}",
                crate::frames::numbered(&out, 1).display(),
                crate::frames::numbered(&out, count).display()
            )),
            None => ui.label(format!("writes {}", out.display())),
        };
        ui.horizontal(|ui| {
            if ui.button("Export").clicked() {
                close = true;
                let size = (settings.width, settings.height);
                match frames {
                    Some(_) => self.export_frames(out.clone(), size, settings.supersample),
                    None => self.export(out.clone(), size, settings.supersample),
                }
            }
            if ui.button("Cancel").clicked() {
                close = true;
            }
        });
        Answer {
            close,
            keep: Dialog::Export { path, settings },
        }
    }

    /// "Unsaved work from an earlier session was found": restore or discard it.
    /// Returns whether the dialog closes.
    fn recover_dialog(&mut self, ui: &mut egui::Ui, autosave: &Path, text: &str) -> bool {
        let mut close = false;
        ui.label(format!(
            "Unsaved work from an earlier session was found:\n{}",
            autosave.display()
        ));
        ui.horizontal(|ui| {
            if ui.button("Restore").clicked() {
                self.restore(autosave, text);
                close = true;
            }
            if ui.button("Discard").clicked() {
                files::remove_autosave(self.session.file.as_deref(), &self.options.data_dir);
                close = true;
            }
        });
        close
    }
}
