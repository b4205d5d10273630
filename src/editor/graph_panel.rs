//! The graph panel: the snarl view drawn from the document, and the graph commands its
//! actions and the keys run (add, remove, duplicate, mute, paste, select). Separate from
//! [`super::graph_view`], which knows snarl and nothing of the app: this file is where a
//! view action becomes an edit of the document.

use std::collections::{BTreeMap, BTreeSet};

use egui::Pos2;

use crate::graph::edit::{fragment, fresh_id, paste, Edit};
use crate::graph::{Catalog, Endpoint, GraphDocument, NodeDocument, ViewFlag};

use super::app::EditorApp;
use super::graph_view::{self, Action, NodeCommand};
use super::node_search;
use super::selection;
use super::viewer::Viewer;

/// The snarl widget's id (its transform and node sizes live in egui memory under it).
const SNARL_ID: &str = "inkgraph.graph";

impl EditorApp {
    /// The bounds of every node (as drawn last frame, else as placed in the document)
    /// when a fit was asked for (Home, a graph opened): (viewport, node bounds, how).
    fn take_fit(&mut self) -> Option<(egui::Rect, egui::Rect, graph_view::Fit)> {
        let fit = self.view.fit_requested.take()?;
        let bounds = self
            .view
            .rects
            .values()
            .copied()
            .reduce(|a, b| a.union(b))
            .or_else(|| {
                self.session
                    .doc
                    .nodes
                    .values()
                    .map(|n| {
                        egui::Rect::from_min_size(
                            Pos2::new(n.pos.0, n.pos.1),
                            egui::vec2(180.0, 160.0),
                        )
                    })
                    .reduce(|a, b| a.union(b))
            });
        bounds.map(|b| (self.view.viewport, b, fit))
    }

    /// The wheel over the graph, unless Shift is held (Shift+wheel pans) or a popup is
    /// open: (pointer, scroll delta) for [`Viewer::wheel_zoom`].
    fn wheel_zoom(&self, ui: &egui::Ui) -> Option<(Pos2, egui::Vec2)> {
        let (pointer, delta, shift) = ui.input(|i| {
            (
                i.pointer.latest_pos(),
                i.smooth_scroll_delta(),
                i.modifiers.shift,
            )
        });
        let pointer = pointer.filter(|p| self.view.viewport.contains(*p))?;
        let over_popup = ui.ctx().any_popup_open() || self.search.is_some();
        (delta != egui::Vec2::ZERO && !shift && !over_popup).then_some((pointer, delta))
    }

    /// The graph, node drags (one undo step per drag), the selection, and the actions
    /// of the view.
    pub(super) fn graph_panel(&mut self, ui: &mut egui::Ui) {
        self.view.viewport = ui.available_rect_before_wrap();
        let fit = self.take_fit();
        let output = graph_view::output_of(&self.session.doc);
        let no_thumbnails = BTreeMap::new();
        // From last frame's pins, before they are drawn again.
        let dragged_wire = self.dragged_wire(ui);
        // Pins are recorded as snarl draws them; nodes gone since do not linger.
        self.view.pins.borrow_mut().clear();
        let mut viewer = Viewer {
            catalog: self.catalog,
            problems: &self.problems.nodes,
            costs: &self.link.costs,
            timings: self.options.timings,
            thumbnails: match self.show_thumbnails {
                true => &self.link.thumbnails,
                false => &no_thumbnails,
            },
            previewed: &self.previewed,
            output,
            selected: &self.selected,
            actions: Vec::new(),
            rects: BTreeMap::new(),
            pins: self.view.pins.clone(),
            to_global: self.view.to_global,
            fit,
            hold_transform: self.boxing() || self.cutting(),
            wheel_zoom: self.wheel_zoom(ui),
            dragged_wire,
            hints: BTreeMap::new(),
        };
        let mut style = egui_snarl::ui::SnarlStyle::new();
        style.collapsible = Some(false);
        // Pins on the node's edge: egui-snarl 0.12 reserves an inside output pin's room
        // outside the node, so a label ran under its pin ("color" read "colo").
        style.pin_placement = Some(egui_snarl::ui::PinPlacement::Edge);
        // What lavapipe fills a frame is what limits panning a large graph on a machine
        // without a GPU (#32: 200 nodes at 30 frames a second): a node's drop shadow
        // covered more than the node itself, and the canvas's fill repeated the
        // window's clear. Both go; the window clears to the canvas's colour. Panning
        // and zooming a 200-node chain in a 1400×860 window (`bench --window`,
        // alternating runs) went from 43–62 to 29–33 ms a frame.
        let node_frame = egui::Frame::window(ui.style()).shadow(egui::Shadow::NONE);
        style.node_frame = Some(node_frame);
        if self.window.clears_to_canvas {
            style.bg_frame = Some(egui::Frame::canvas(ui.style()).fill(egui::Color32::TRANSPARENT));
        }
        // Reserved before egui-snarl draws, so that a wire lit for an insertion lies
        // under the nodes (and the wire itself), as in Blender.
        let snarl_layer = egui::LayerId::new(ui.layer_id().order, egui::Id::new(SNARL_ID));
        let slot = ui.ctx().layer_painter(snarl_layer).add(egui::Shape::Noop);
        self.view.insertion_slot = Some((snarl_layer, slot));
        let snarl = &mut self.view.snarl;
        selection::without_shift(ui, |ui| {
            egui_snarl::ui::SnarlWidget::new()
                .id(egui::Id::new(SNARL_ID))
                .style(style)
                .show(snarl, &mut viewer, ui)
        });
        let actions = std::mem::take(&mut viewer.actions);
        self.view.rects = std::mem::take(&mut viewer.rects);
        self.view.to_global = viewer.to_global;
        self.view.hints = std::mem::take(&mut viewer.hints);

        self.drag_nodes(ui);
        self.pointer_selection(ui);
        self.cut_wires(ui);
        self.click_output_pin(ui);
        for action in actions {
            self.act(action);
        }
    }

    /// The wire being dragged from a pin (the press began on one and the pointer has
    /// moved since), by last frame's pins.
    fn dragged_wire(&self, ui: &egui::Ui) -> Option<graph_view::DraggedWire> {
        let (down, origin, dragging) = ui.input(|i| {
            (
                i.pointer.primary_down(),
                i.pointer.press_origin(),
                i.pointer.is_decidedly_dragging(),
            )
        });
        let (_, ty, output) = self.view.pin_at(origin.filter(|_| down && dragging)?)?;
        Some((ty, output))
    }

    /// A click on an output's pin shows that output in the preview, as a click on its
    /// name does.
    fn click_output_pin(&mut self, ui: &egui::Ui) {
        let clicked = ui.input(|i| {
            i.pointer
                .interact_pos()
                .filter(|_| i.pointer.primary_clicked())
        });
        if let Some((end, _, true)) = clicked.and_then(|at| self.view.pin_at(at)) {
            self.previewed = end;
        }
    }

    /// Runs what the user did in the view.
    fn act(&mut self, action: Action) {
        match action {
            Action::Edit(edit, dragging) => {
                self.apply(edit, dragging);
            }
            Action::Select(id) => self.select(&id),
            Action::Preview(socket) => self.previewed = socket,
            Action::Add { kind, pos, wire } => self.add_node(kind, pos, wire),
            Action::NodeCommand(id, command) => match command {
                NodeCommand::ToggleMute => self.toggle_mute(&[id]),
                NodeCommand::Remove => self.remove(&[id]),
                NodeCommand::Duplicate => self.duplicate(&[id]),
                NodeCommand::ToggleCollapse => self.toggle_collapse(&[id]),
                NodeCommand::ToggleThumbnail => self.toggle_thumbnail(&[id]),
                NodeCommand::SetOutput => {
                    let out = self
                        .session
                        .doc
                        .nodes
                        .get(&id)
                        .and_then(|n| self.catalog.spec(&n.kind))
                        .and_then(|s| s.outputs.first());
                    if let Some(out) = out {
                        self.apply(
                            Edit::SetOutput {
                                output: Endpoint {
                                    node: id,
                                    socket: out.name.to_string(),
                                },
                            },
                            false,
                        );
                    }
                }
            },
        }
    }

    /// Adds a node of `kind` at `pos` (graph space), wired to a dropped wire, selected.
    pub fn add_node(
        &mut self,
        kind: &'static str,
        pos: (f32, f32),
        wire: Option<graph_view::WireEnd>,
    ) {
        let Some(spec) = self.catalog.spec(kind) else {
            return;
        };
        let id = fresh_id(&self.session.doc, kind);
        let edit = node_search::add_edit(id.clone(), kind, pos, spec, wire);
        if self.apply(edit, false) {
            self.select(&id);
        }
    }

    /// The nodes a key acts on: the selection.
    pub(super) fn targets(&self) -> Vec<String> {
        self.selected
            .iter()
            .filter(|id| self.session.doc.nodes.contains_key(*id))
            .cloned()
            .collect()
    }

    /// Mutes every given node that is unmuted, or unmutes them all when all are muted.
    pub fn toggle_mute(&mut self, ids: &[String]) {
        self.toggle_flag(
            ids,
            |n| n.muted,
            |node, muted| Edit::SetMuted { node, muted },
        );
    }

    /// Collapses every given node that is open, or opens them all when all are
    /// collapsed.
    pub fn toggle_collapse(&mut self, ids: &[String]) {
        self.toggle_flag(
            ids,
            |n| n.collapsed,
            |node, on| Edit::SetViewFlag {
                node,
                flag: ViewFlag::Collapsed,
                on,
            },
        );
    }

    /// Hides the thumbnail of every given node that shows one (it is then not rendered),
    /// or shows them all again when all are hidden.
    pub fn toggle_thumbnail(&mut self, ids: &[String]) {
        self.toggle_flag(
            ids,
            |n| n.thumbnail_hidden,
            |node, on| Edit::SetViewFlag {
                node,
                flag: ViewFlag::ThumbnailHidden,
                on,
            },
        );
    }

    /// Sets a node flag on every given node where it is unset, or unsets it on all when
    /// all have it ("all", not "any": a mixed selection gets the flag), one undo step.
    fn toggle_flag(
        &mut self,
        ids: &[String],
        flag: fn(&NodeDocument) -> bool,
        set: fn(String, bool) -> Edit,
    ) {
        let all = ids
            .iter()
            .all(|id| self.session.doc.nodes.get(id).is_some_and(flag));
        let edits: Vec<Edit> = ids.iter().map(|id| set(id.clone(), !all)).collect();
        if !edits.is_empty() {
            self.apply(Edit::Batch(edits), false);
        }
    }

    /// Removes the nodes, one undo step.
    pub(super) fn remove(&mut self, ids: &[String]) {
        let edits: Vec<Edit> = ids
            .iter()
            .map(|id| Edit::RemoveNode { id: id.clone() })
            .collect();
        if !edits.is_empty() {
            self.apply(Edit::Batch(edits), false);
        }
    }

    /// Copies the nodes 40 right and down of where they are, and selects the copies.
    pub(super) fn duplicate(&mut self, ids: &[String]) {
        let set: BTreeSet<String> = ids.iter().cloned().collect();
        let frag = fragment(&self.session.doc, &set);
        let Some(min) = frag
            .nodes
            .values()
            .map(|n| n.pos)
            .reduce(|a, b| (a.0.min(b.0), a.1.min(b.1)))
        else {
            return;
        };
        let (edit, new_ids) = paste(&self.session.doc, &frag, (min.0 + 40.0, min.1 + 40.0));
        if self.apply(edit, false) {
            self.selected = new_ids.into_iter().collect();
        }
    }

    /// Pastes RON nodes at `at` (graph space), selected.
    pub(super) fn paste_text(&mut self, text: &str, at: Pos2) {
        match GraphDocument::from_ron(text) {
            Ok(frag) if !frag.nodes.is_empty() => {
                let (edit, new_ids) = paste(&self.session.doc, &frag, (at.x, at.y));
                if self.apply(edit, false) {
                    self.selected = new_ids.into_iter().collect();
                }
            }
            Ok(_) => {}
            Err(e) => {
                self.message = Some((
                    format!(
                        "paste: not inkgraph nodes ({}:{}: {})",
                        e.line, e.column, e.message
                    ),
                    true,
                ))
            }
        }
    }
}
