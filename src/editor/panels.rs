//! The panels around the graph: the menu bar, the status bar, the large preview (with
//! the timeline under it, [`super::timeline`]) and the selected node's parameters. Separate from the graph panel and the dialogs: each of
//! these only draws what the app holds and turns a click into a call of the app's
//! commands; none keeps state of its own.

use egui::{Color32, Pos2};

use crate::graph::edit::Edit;
use crate::graph::{Catalog, Endpoint};

use super::app::{set_param, EditorApp};
use super::browser::Browse;
use super::dialogs::Then;
use super::files;
use super::params;

/// The colour of errors and problems.
pub(super) const ERROR: Color32 = Color32::from_rgb(230, 90, 90);

impl EditorApp {
    /// File, Edit and the keys button.
    pub(super) fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                ui.menu_button("New from preset", |ui| {
                    if ui.button("sketch (embedded default)").clicked() {
                        self.guarded(Then::New(None));
                        ui.close();
                    }
                    for preset in files::presets() {
                        let name = preset
                            .file_stem()
                            .map_or(String::new(), |s| s.to_string_lossy().into_owned());
                        if ui.button(name).clicked() {
                            self.guarded(Then::New(Some(preset)));
                            ui.close();
                        }
                    }
                });
                if ui.button("Open…").clicked() {
                    self.browse(Browse::Open);
                    ui.close();
                }
                ui.menu_button("Open recent", |ui| {
                    if self.session.recent.paths.is_empty() {
                        ui.label("(none)");
                    }
                    for path in self.session.recent.paths.clone() {
                        if ui.button(path.display().to_string()).clicked() {
                            self.guarded(Then::Open(path));
                            ui.close();
                        }
                    }
                });
                if ui.button("Save (Ctrl+S)").clicked() {
                    self.save();
                    ui.close();
                }
                if ui.button("Save as…").clicked() {
                    self.browse(Browse::SaveAs);
                    ui.close();
                }
                if ui.button("Load model…").clicked() {
                    self.browse(Browse::Model);
                    ui.close();
                }
                ui.separator();
                if ui.button("Export PNG…").clicked() {
                    self.open_export_dialog();
                    ui.close();
                }
                if ui.button("Copy the command line").clicked() {
                    let cmd = self.command_line();
                    ui.ctx().copy_text(cmd.clone());
                    self.message = Some((format!("copied: {cmd}"), false));
                    ui.close();
                }
                ui.separator();
                if ui.button("Quit").clicked() {
                    self.guarded(Then::Quit);
                    ui.close();
                }
            });
            ui.menu_button("Edit", |ui| {
                let history = &self.session.history;
                let (can_undo, can_redo) = (history.can_undo(), history.can_redo());
                if ui
                    .add_enabled(can_undo, egui::Button::new("Undo (Ctrl+Z)"))
                    .clicked()
                {
                    self.undo();
                    ui.close();
                }
                if ui
                    .add_enabled(can_redo, egui::Button::new("Redo (Ctrl+Shift+Z)"))
                    .clicked()
                {
                    self.redo();
                    ui.close();
                }
            });
            ui.menu_button("View", |ui| {
                ui.checkbox(&mut self.show_thumbnails, "Thumbnails")
                    .on_hover_text("a thumbnail under every node (off: none are rendered)");
            });
            if ui.button("Keys (F1)").clicked() {
                self.show_keys = !self.show_keys;
            }
        });
    }

    /// Frame costs, the export's progress and the last message.
    pub(super) fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if let Some(stats) = self.link.stats.as_ref().filter(|_| self.options.timings) {
                ui.label(format!(
                    "frame {:.1} ms · {} passes · textures {:.1} MiB · {}",
                    stats.frame_ms,
                    stats.passes,
                    stats.peak_texture_bytes as f64 / (1024.0 * 1024.0),
                    stats.adapter
                ));
            }
            if let Some(ms) = self.link.latency_ms.filter(|_| self.options.timings) {
                ui.label(format!("· change to preview {ms:.0} ms"));
            }
            if let Some((step, of, name)) = &self.link.exporting {
                ui.add(
                    egui::ProgressBar::new(*step as f32 / *of as f32)
                        .desired_width(160.0)
                        .text(format!("exporting: {name}")),
                );
                if ui
                    .button("cancel")
                    .on_hover_text("stop before the next frame (the frames written stay)")
                    .clicked()
                {
                    self.cancel_export();
                }
            }
            if let Some((text, error)) = &self.message {
                let colour = if *error {
                    ERROR
                } else {
                    ui.visuals().text_color()
                };
                ui.label(egui::RichText::new(text).color(colour));
            }
        });
    }

    /// The large preview with its camera gestures, and what keeps it from being current.
    pub(super) fn preview_panel(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label(egui::RichText::new(format!("preview: {}", self.previewed)).strong());
            if ui
                .button("iso view")
                .on_hover_text("back to the isometric camera, no rotation or offset")
                .clicked()
            {
                self.reset_camera();
            }
        });
        let side = self.options.preview_size as f32;
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(side, side), egui::Sense::click_and_drag());
        self.preview_rect = rect;
        match &self.link.preview {
            Some(shown) => {
                let shown_rect =
                    egui::Rect::from_center_size(rect.center(), shown.fitted(rect.size()));
                ui.painter().rect_filled(rect, 0.0, Color32::from_gray(30));
                ui.painter().image(
                    shown.id,
                    shown_rect,
                    egui::Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                    Color32::WHITE,
                );
            }
            None => {
                ui.painter().rect_filled(rect, 0.0, Color32::from_gray(30));
                ui.painter().text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    "rendering…",
                    egui::FontId::proportional(14.0),
                    Color32::GRAY,
                );
            }
        }
        if self.problems.any() {
            ui.painter().text(
                rect.left_top() + egui::vec2(6.0, 6.0),
                egui::Align2::LEFT_TOP,
                "graph has problems: last good frame",
                egui::FontId::proportional(12.0),
                ERROR,
            );
        }
        self.camera_gestures(ui, &response);
        self.timeline_panel(ui);
        for p in &self.problems.graph {
            ui.colored_label(ERROR, p);
        }
        if let Some(error) = &self.shaders.error {
            ui.colored_label(ERROR, "shader error: the last good shaders keep running");
            ui.label(
                egui::RichText::new(error)
                    .monospace()
                    .color(Color32::from_rgb(230, 150, 150)),
            );
        }
    }

    /// The selected node's parameters, mute flag and `use as output`.
    pub(super) fn params_panel(&mut self, ui: &mut egui::Ui) {
        let id = match self.selected.iter().collect::<Vec<_>>()[..] {
            [id] => id.clone(),
            _ => {
                ui.label(egui::RichText::new("click a node to edit its parameters").weak());
                return;
            }
        };
        let Some(node) = self.session.doc.nodes.get(&id) else {
            return;
        };
        let Some(spec) = self.catalog.spec(&node.kind) else {
            ui.colored_label(ERROR, format!("{id}: unknown kind \"{}\"", node.kind));
            return;
        };
        ui.label(egui::RichText::new(format!("{id} ({})", spec.kind)).strong())
            .on_hover_text(spec.doc);
        let muted = node.muted;
        let mut toggle = false;
        ui.horizontal(|ui| {
            let mut m = muted;
            if ui.checkbox(&mut m, "muted (M)").changed() {
                toggle = true;
            }
            if let Some(out) = spec.outputs.first() {
                if ui.button("use as output").clicked() {
                    let edit = Edit::SetOutput {
                        output: Endpoint {
                            node: id.clone(),
                            socket: out.name.to_string(),
                        },
                    };
                    self.apply(edit, false);
                }
            }
        });
        if toggle {
            self.apply(
                Edit::SetMuted {
                    node: id.clone(),
                    muted: !muted,
                },
                false,
            );
        }
        if let Some(problems) = self.problems.nodes.get(&id) {
            for p in problems {
                ui.colored_label(ERROR, format!("node \"{id}\": {p}"));
            }
        }
        let doc_params = self.session.doc.nodes[&id].params.clone();
        let out = params::show(ui, spec.params, |name| {
            let pspec = spec.param(name).expect("spec lists it");
            doc_params
                .get(name)
                .and_then(|v| crate::graph::check_value(pspec, v).ok())
                .unwrap_or_else(|| crate::graph::default_value(&pspec.ty))
        });
        if let Some(change) = out.change {
            let edit = set_param(&id, change.param, change.value);
            self.apply(edit, change.dragging);
        }
        if out.drag_ended {
            self.session.history.end_drag();
        }
        if let Some(param) = out.browse {
            self.browse(Browse::Param { node: id, param });
        }
    }
}
