//! Input that is not a widget's: the editor's keys, the search popup they open, and
//! files dropped on the window. Separate because these read egui's raw input for the
//! whole window (every key of [`super::keys::KEYS`] not handled by snarl is here) rather
//! than one panel's.

use std::collections::BTreeSet;
use std::path::PathBuf;

use egui::Key;

use crate::graph::edit::fragment;

use super::app::EditorApp;
use super::dialogs::Then;
use super::graph_view::Fit;
use super::node_search;

impl EditorApp {
    /// A dropped model loads, a dropped graph opens (asking first).
    pub(super) fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        for path in dropped {
            let ext = path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default();
            match ext.as_str() {
                "gltf" | "glb" | "obj" => self.load_model(&path),
                "ron" => self.guarded(Then::Open(path)),
                _ => {
                    self.message = Some((
                        format!(
                            "{}: drop a .gltf, .glb or .obj model or a .ron graph",
                            path.display()
                        ),
                        true,
                    ))
                }
            }
        }
    }

    /// The editor's keys (see [`super::keys::KEYS`]).
    pub(super) fn keyboard(&mut self, ctx: &egui::Context) {
        if self.dialog.is_some() {
            return;
        }
        let typing = ctx.egui_wants_keyboard_input();
        let command = |i: &egui::InputState, key| i.modifiers.command && i.key_pressed(key);
        let (undo, redo, save) = ctx.input(|i| {
            let undo = command(i, Key::Z) && !i.modifiers.shift;
            let redo = (command(i, Key::Z) && i.modifiers.shift) || command(i, Key::Y);
            (undo, redo, command(i, Key::S))
        });
        if save {
            self.save();
        }
        if typing {
            return;
        }
        if undo {
            self.undo();
        }
        if redo {
            self.redo();
        }
        let pointer = ctx
            .input(|i| i.pointer.latest_pos())
            .unwrap_or(self.view.viewport.center());
        let in_graph = self.view.viewport.contains(pointer);
        self.timeline_keys(ctx, in_graph);
        let pressed = |key| ctx.input(|i| i.key_pressed(key) && !i.modifiers.command);
        if pressed(Key::F1) {
            self.show_keys = !self.show_keys;
        }
        if pressed(Key::Home) {
            self.view.fit_requested = Some(Fit::All);
        }
        let shift_a = ctx.input(|i| i.modifiers.shift && i.key_pressed(Key::A));
        if in_graph && (pressed(Key::Space) || shift_a) && self.search.is_none() {
            self.search = Some((pointer, self.view.to_graph(pointer)));
        }
        if pressed(Key::Escape) {
            self.selected.clear();
        }
        let targets = self.targets();
        if !targets.is_empty() {
            if pressed(Key::Delete) || pressed(Key::Backspace) {
                self.remove(&targets);
            }
            if ctx.input(|i| i.key_pressed(Key::M) && !i.modifiers.any()) {
                self.toggle_mute(&targets);
            }
            if ctx.input(|i| i.key_pressed(Key::H) && !i.modifiers.any()) {
                self.toggle_collapse(&targets);
            }
            if ctx.input(|i| command(i, Key::D)) {
                self.duplicate(&targets);
            }
        }
        let events = ctx.input(|i| i.events.clone());
        // The windowing layer turns Ctrl+C into a Copy event; a bare key event (tests,
        // other integrations) copies too.
        let copy_key = ctx.input(|i| command(i, Key::C));
        let copy = copy_key
            || events
                .iter()
                .any(|e| matches!(e, egui::Event::Copy | egui::Event::Cut));
        if copy && !targets.is_empty() {
            let set: BTreeSet<String> = targets.iter().cloned().collect();
            ctx.copy_text(fragment(&self.session.doc, &set).to_ron());
            self.message = Some((format!("copied {} node(s) as RON", set.len()), false));
        }
        for event in events {
            match event {
                egui::Event::Paste(text) if in_graph => {
                    let at = self.view.to_graph(pointer);
                    self.paste_text(&text, at);
                }
                _ => {}
            }
        }
    }

    /// The node search opened by Space or Shift+A, where the pointer was.
    pub(super) fn search_popup(&mut self, ctx: &egui::Context) {
        let Some((screen, graph)) = self.search else {
            return;
        };
        let mut picked = None;
        let area = egui::Area::new(egui::Id::new("inkgraph.search_popup"))
            .order(egui::Order::Foreground)
            .fixed_pos(screen)
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    picked = node_search::search_menu(ui, self.catalog, None);
                });
            });
        let escape = ctx.input(|i| i.key_pressed(Key::Escape));
        let clicked_outside = ctx.input(|i| i.pointer.any_pressed())
            && !area
                .response
                .rect
                .contains(ctx.input(|i| i.pointer.interact_pos()).unwrap_or(screen));
        if let Some(kind) = picked {
            self.search = None;
            self.add_node(kind, (graph.x, graph.y), None);
        } else if escape || clicked_outside {
            // A cancelled search starts empty next time, and its Esc clears nothing else.
            self.search = None;
            node_search::forget_query(ctx);
            ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, Key::Escape));
        }
    }
}
