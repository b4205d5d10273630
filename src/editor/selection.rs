//! The one selection: the editor's set of node ids, the only one there is. A click
//! selects a node, Shift+click toggles it, Shift+drag on the canvas adds the nodes the
//! box meets, a click on empty canvas or Esc clears it, and dragging a selected node
//! moves them all (one undo step per drag). egui-snarl keeps a selection of its own by slab index, which the
//! editor cannot clear and which lands on other nodes once the view is rebuilt (a
//! hidden, stale selection that Delete acted on), so snarl is shown without Shift (its
//! only way to select) and never holds one. Separate from [`super::graph_panel`], which
//! turns view actions into edits.

use egui::{Color32, Pos2, Rect, Stroke, StrokeKind};

use crate::graph::edit::Edit;

use super::app::EditorApp;

/// Pointer travel (screen points) below which a Shift+drag is a Shift+click.
const BOX_MIN: f32 = 4.0;

/// Runs `show` (the snarl widget) with Shift hidden from it, so that it never selects:
/// Shift+click and Shift+drag are the editor's (see the module doc).
pub(super) fn without_shift<R>(ui: &mut egui::Ui, show: impl FnOnce(&mut egui::Ui) -> R) -> R {
    let modifiers = ui.input(|i| i.modifiers);
    ui.ctx().input_mut(|i| i.modifiers.shift = false);
    let shown = show(ui);
    ui.ctx().input_mut(|i| i.modifiers = modifiers);
    shown
}

impl EditorApp {
    /// Whether a box selection is being dragged (the canvas must not pan meanwhile).
    pub(super) fn boxing(&self) -> bool {
        self.box_origin.is_some()
    }

    /// Clicks and Shift+drags on the graph: select, toggle, clear, box.
    pub(super) fn pointer_selection(&mut self, ui: &egui::Ui) {
        let busy = self.search.is_some() || ui.ctx().any_popup_open();
        let (shift, toggle, pressed, down, clicked, at) = ui.input(|i| {
            (
                i.modifiers.shift,
                i.modifiers.shift || i.modifiers.command,
                i.pointer.primary_pressed(),
                i.pointer.primary_down(),
                i.pointer.primary_clicked(),
                i.pointer.interact_pos(),
            )
        });
        let Some(at) = at.filter(|p| self.view.viewport.contains(*p)) else {
            self.box_origin = None;
            return;
        };
        if busy {
            return;
        }
        let on = self.view.node_at(at).map(str::to_string);
        if pressed && shift && on.is_none() {
            self.box_origin = Some(at);
        }
        if let Some(origin) = self.box_origin {
            let rect = Rect::from_two_pos(origin, at);
            if down {
                let painter = ui.ctx().layer_painter(egui::LayerId::new(
                    egui::Order::Foreground,
                    egui::Id::new("inkgraph.box_selection"),
                ));
                let colour = Color32::from_rgb(90, 160, 255);
                painter.rect(
                    rect,
                    0.0,
                    colour.gamma_multiply(0.15),
                    Stroke::new(1.0, colour),
                    StrokeKind::Inside,
                );
                return;
            }
            self.box_origin = None;
            if rect.width().max(rect.height()) >= BOX_MIN {
                self.selected.extend(self.view.nodes_in(rect));
                return;
            }
        }
        if clicked {
            match on {
                // Shift+click and Ctrl+click toggle: taken out if it was in, else added.
                Some(id) if toggle && !self.selected.remove(&id) => {
                    self.selected.insert(id);
                }
                Some(_) if toggle => {}
                Some(id) => self.select(&id),
                None if !toggle => self.selected.clear(),
                None => {}
            }
        }
    }

    /// Node drags: the dragged node moves, and with it every selected node when it is
    /// one of them; one undo step per drag (the moves of a frame are one edit, which
    /// the next frame's of the same nodes merges into). A node dragged alone and
    /// dropped on a wire is inserted into it, a step of its own.
    pub(super) fn drag_nodes(&mut self, ui: &egui::Ui) {
        let (pointer_down, pointer) =
            ui.input(|i| (i.pointer.primary_down(), i.pointer.latest_pos()));
        let dragged = self.view.dragged(&self.session.doc);
        if dragged.is_empty() {
            match (self.dragged_node.clone(), pointer) {
                // Held still: the wire it would go into stays lit.
                (Some(id), Some(at)) if pointer_down => self.show_insertion(ui, &id, at),
                _ if pointer_down => {}
                (dropped, at) => {
                    self.session.history.end_drag();
                    self.dragged_node = None;
                    if let (Some(id), Some(at)) = (dropped, at) {
                        self.insert_on_wire(ui, &id, at);
                    }
                }
            }
            return;
        }
        let along = dragged
            .iter()
            .find(|(id, _)| self.selected.contains(id))
            .map(|(_, delta)| *delta);
        let mut moved = dragged;
        if let Some(delta) = along {
            moved.retain(|(id, _)| !self.selected.contains(id));
            moved.extend(self.selected.iter().map(|id| (id.clone(), delta)));
        }
        self.dragged_node = match moved.as_slice() {
            [(id, _)] => Some(id.clone()),
            _ => None,
        };
        match (self.dragged_node.clone(), pointer) {
            (Some(id), Some(at)) => self.show_insertion(ui, &id, at),
            _ => self.insertion_hint = None,
        }
        let edits: Vec<Edit> = moved
            .into_iter()
            .filter_map(|(node, delta)| {
                let old = self.session.doc.nodes.get(&node)?.pos;
                let pos = Pos2::new(old.0, old.1) + delta;
                Some(Edit::Move {
                    node,
                    pos: (pos.x, pos.y),
                })
            })
            .collect();
        let edit = match <[Edit; 1]>::try_from(edits) {
            Ok([one]) => one,
            Err(many) => Edit::Batch(many),
        };
        self.apply(edit, pointer_down);
    }
}
