//! The graph view's [`SnarlViewer`]: how egui-snarl draws each node (title, frame,
//! footer with thumbnail, cost and problems), its menus, the wire hooks that become
//! [`Action`]s, and the view transform (wheel zoom about the pointer, fits). Separate
//! from [`super::graph_view`], the view's model, and [`super::sockets`], the pins.

use std::collections::{BTreeMap, BTreeSet};

use egui::emath::TSTransform;
use egui::{Color32, Pos2, Rect, Ui};
use egui_snarl::ui::{AnyPins, SnarlPin, SnarlViewer};
use egui_snarl::{InPin, NodeId, OutPin, Snarl};

use crate::graph::edit::Edit;
use crate::graph::{Catalog, Endpoint};
use crate::runtime::StepState;

use super::graph_view::{
    Action, DraggedWire, Fit, NodeCommand, PinRects, ViewNode, WireEnd, WireHint, LEGIBLE_SCALE,
};

/// What the viewer shows besides the view itself, and where it puts the user's actions.
pub struct Viewer<'a> {
    /// The catalog for the search menu.
    pub catalog: &'a dyn Catalog,
    /// Problems per node id (the messages `inkgraph validate` prints).
    pub problems: &'a BTreeMap<String, Vec<String>>,
    /// Per node: state (ran/cached/culled/bypassed) and GPU time of the last preview.
    pub costs: &'a BTreeMap<String, (StepState, Option<f64>)>,
    /// Show each node's cost line (off in snapshot tests: GPU times vary, and whether a
    /// node ran or was cached depends on what rendered before).
    pub timings: bool,
    /// Per node: its thumbnail texture.
    pub thumbnails: &'a BTreeMap<String, super::preview::Shown>,
    /// The socket shown in the large preview.
    pub previewed: &'a Endpoint,
    /// The graph's output socket.
    pub output: Option<Endpoint>,
    /// Selected node ids.
    pub selected: &'a BTreeSet<String>,
    /// Collected actions.
    pub actions: Vec<Action>,
    /// Node rectangles reported this frame.
    pub rects: BTreeMap<String, Rect>,
    /// Where pins are drawn (shared with the [`GraphView`](super::graph_view::GraphView)).
    pub pins: PinRects,
    /// The current transform, reported by snarl (and overridden by a fit).
    pub to_global: TSTransform,
    /// A fit to compute this frame: (viewport, node bounds, how).
    pub fit: Option<(Rect, Rect, Fit)>,
    /// Keep last frame's transform (a box selection is being dragged, which would
    /// otherwise pan the canvas).
    pub hold_transform: bool,
    /// The wheel turned over the graph this frame: (pointer on screen, scroll delta).
    /// The wheel zooms about the pointer, as in Blender; egui's scene would pan.
    pub wheel_zoom: Option<(Pos2, egui::Vec2)>,
    /// The wire being dragged from a socket, if one is: the sockets it fits light up.
    pub dragged_wire: Option<DraggedWire>,
    /// How each socket showed the dragged wire this frame (kept as
    /// [`GraphView::hints`](super::graph_view::GraphView::hints)).
    pub hints: BTreeMap<(String, String), WireHint>,
}

/// Zoom per scrolled point: one wheel notch (about 50 points) zooms by about 1.1.
const WHEEL_ZOOM: f32 = 0.002;

impl SnarlViewer<ViewNode> for Viewer<'_> {
    /// The id once, and the kind only where it differs (`hatch_ink (ink)`, `gamma`).
    fn title(&mut self, node: &ViewNode) -> String {
        match node.spec {
            Some(_) if node.kind == node.id => node.id.clone(),
            Some(_) => format!("{} ({})", node.id, node.kind),
            None => format!("{} (missing kind \"{}\")", node.id, node.kind),
        }
    }

    fn node_frame(
        &mut self,
        default: egui::Frame,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        snarl: &Snarl<ViewNode>,
    ) -> egui::Frame {
        let Some(n) = snarl.get_node(node) else {
            return default;
        };
        let mut frame = default;
        if n.muted {
            frame = frame.multiply_with_opacity(0.45);
        }
        if self.problems.contains_key(&n.id) {
            frame = frame.stroke(egui::Stroke::new(2.0, Color32::from_rgb(220, 60, 60)));
        } else if self.selected.contains(&n.id) {
            frame = frame.stroke(egui::Stroke::new(2.0, Color32::from_rgb(90, 160, 255)));
        }
        frame
    }

    fn show_header(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) {
        let Some(n) = snarl.get_node(node) else {
            return;
        };
        let mut title = egui::RichText::new(self.title(n));
        if n.muted {
            title = title.weak().italics();
        }
        if self.problems.contains_key(&n.id) {
            title = title.color(Color32::from_rgb(230, 80, 80));
        }
        // Not selectable: a drag on the title moves the node instead of selecting text.
        ui.add(egui::Label::new(title).selectable(false));
        if n.muted {
            ui.label(egui::RichText::new("muted").small().weak());
        }
    }

    fn inputs(&mut self, node: &ViewNode) -> usize {
        node.spec.map_or(0, |s| s.sockets(false).count())
    }

    fn outputs(&mut self, node: &ViewNode) -> usize {
        node.spec.map_or(0, |s| s.sockets(true).count())
    }
    fn show_input(
        &mut self,
        pin: &InPin,
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) -> impl SnarlPin + 'static {
        self.input_row(pin, ui, snarl)
    }

    fn show_output(
        &mut self,
        pin: &OutPin,
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) -> impl SnarlPin + 'static {
        self.output_row(pin, ui, snarl)
    }

    fn has_footer(&mut self, _node: &ViewNode) -> bool {
        true
    }

    /// Below the sockets (not between them, which would widen every node): the
    /// thumbnail, what the node cost in the last preview, its problems.
    fn show_footer(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) {
        let Some(n) = snarl.get_node(node) else {
            return;
        };
        ui.vertical(|ui| {
            let hidden = n.thumbnail_hidden;
            if let Some(shown) = self.thumbnails.get(&n.id).filter(|_| !hidden) {
                let size = shown.fitted(egui::vec2(64.0, 64.0));
                ui.add(egui::Image::new((shown.id, size)));
            }
            if let Some((state, gpu)) = self.costs.get(&n.id).filter(|_| self.timings) {
                let text = match gpu {
                    Some(ms) if *state == StepState::Ran => format!("{state} {ms:.2} ms"),
                    _ => state.to_string(),
                };
                ui.label(egui::RichText::new(text).small().weak());
            }
            if let Some(problems) = self.problems.get(&n.id) {
                for p in problems {
                    ui.label(
                        egui::RichText::new(p)
                            .small()
                            .color(Color32::from_rgb(230, 80, 80)),
                    );
                }
            }
        });
    }

    fn final_node_rect(
        &mut self,
        node: NodeId,
        rect: Rect,
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) {
        let Some(n) = snarl.get_node(node) else {
            return;
        };
        let _ = ui;
        self.rects.insert(n.id.clone(), rect);
    }

    fn connect(&mut self, from: &OutPin, to: &InPin, snarl: &mut Snarl<ViewNode>) {
        if let (Some((f, _)), Some((t, _))) = (
            self.endpoint_out(snarl, from.id),
            self.endpoint_in(snarl, to.id),
        ) {
            self.actions
                .push(Action::Edit(Edit::Connect { from: f, to: t }, false));
        }
    }

    fn disconnect(&mut self, _from: &OutPin, to: &InPin, snarl: &mut Snarl<ViewNode>) {
        if let Some((t, _)) = self.endpoint_in(snarl, to.id) {
            self.actions
                .push(Action::Edit(Edit::Disconnect { to: t }, false));
        }
    }

    fn drop_inputs(&mut self, pin: &InPin, snarl: &mut Snarl<ViewNode>) {
        if !pin.remotes.is_empty() {
            self.disconnect(&snarl.out_pin(pin.remotes[0]), pin, snarl);
        }
    }

    fn drop_outputs(&mut self, pin: &OutPin, snarl: &mut Snarl<ViewNode>) {
        let edits: Vec<Edit> = pin
            .remotes
            .iter()
            .filter_map(|r| self.endpoint_in(snarl, *r))
            .map(|(t, _)| Edit::Disconnect { to: t })
            .collect();
        if !edits.is_empty() {
            self.actions.push(Action::Edit(Edit::Batch(edits), false));
        }
    }

    fn has_graph_menu(&mut self, _pos: Pos2, _snarl: &mut Snarl<ViewNode>) -> bool {
        true
    }

    fn show_graph_menu(&mut self, pos: Pos2, ui: &mut Ui, _snarl: &mut Snarl<ViewNode>) {
        if let Some(kind) = super::node_search::search_menu(ui, self.catalog, None) {
            self.actions.push(Action::Add {
                kind,
                pos: (pos.x, pos.y),
                wire: None,
            });
            ui.close();
        }
    }

    fn has_dropped_wire_menu(&mut self, _src: AnyPins, _snarl: &mut Snarl<ViewNode>) -> bool {
        true
    }

    fn show_dropped_wire_menu(
        &mut self,
        pos: Pos2,
        ui: &mut Ui,
        src: AnyPins,
        snarl: &mut Snarl<ViewNode>,
    ) {
        let wire = match src {
            AnyPins::Out(pins) => pins
                .first()
                .and_then(|p| self.endpoint_out(snarl, *p))
                .map(|(e, ty)| WireEnd::From(e, ty)),
            AnyPins::In(pins) => pins
                .first()
                .and_then(|p| self.endpoint_in(snarl, *p))
                .map(|(e, ty)| WireEnd::To(e, ty)),
        };
        let Some(wire) = wire else {
            return;
        };
        if let Some(kind) = super::node_search::search_menu(ui, self.catalog, Some(&wire)) {
            self.actions.push(Action::Add {
                kind,
                pos: (pos.x, pos.y),
                wire: Some(wire),
            });
            ui.close();
        }
    }

    fn has_node_menu(&mut self, _node: &ViewNode) -> bool {
        true
    }

    fn show_node_menu(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) {
        let Some(n) = snarl.get_node(node) else {
            return;
        };
        let id = n.id.clone();
        let mute = if n.muted { "Unmute (M)" } else { "Mute (M)" };
        let collapse = if n.collapsed {
            "Expand (H)"
        } else {
            "Collapse (H)"
        };
        let thumbnail = if n.thumbnail_hidden {
            "Show thumbnail"
        } else {
            "Hide thumbnail"
        };
        for (label, command) in [
            (mute, NodeCommand::ToggleMute),
            (collapse, NodeCommand::ToggleCollapse),
            (thumbnail, NodeCommand::ToggleThumbnail),
            ("Duplicate (Ctrl+D)", NodeCommand::Duplicate),
            ("Use as the graph's output", NodeCommand::SetOutput),
            ("Remove (Delete)", NodeCommand::Remove),
        ] {
            if ui.button(label).clicked() {
                self.actions.push(Action::NodeCommand(id.clone(), command));
                ui.close();
            }
        }
    }

    fn current_transform(&mut self, to_global: &mut TSTransform, _snarl: &mut Snarl<ViewNode>) {
        if self.hold_transform {
            *to_global = self.to_global;
        }
        if let Some((pointer, delta)) = self.wheel_zoom.take() {
            // Undo egui's pan by the same delta, then zoom about the pointer.
            let unpanned = TSTransform::from_translation(-delta) * *to_global;
            let factor = (delta.x + delta.y) * WHEEL_ZOOM;
            let scale = (unpanned.scaling * factor.exp()).clamp(0.1, 2.0);
            let zoom = scale / unpanned.scaling;
            *to_global = TSTransform::from_translation(pointer.to_vec2())
                * TSTransform::from_scaling(zoom)
                * TSTransform::from_translation(-pointer.to_vec2())
                * unpanned;
        }
        if let Some((viewport, bounds, fit)) = self.fit.take() {
            let bounds = bounds.expand(40.0);
            let whole =
                (viewport.width() / bounds.width()).min(viewport.height() / bounds.height());
            let scale = match fit {
                Fit::All => whole.clamp(0.1, 2.0),
                Fit::Legible => whole.clamp(LEGIBLE_SCALE, 1.0),
            };
            let mut offset = viewport.center().to_vec2() - bounds.center().to_vec2() * scale;
            if bounds.width() * scale > viewport.width() {
                offset.x = viewport.left() - bounds.left() * scale;
            }
            if bounds.height() * scale > viewport.height() {
                offset.y = viewport.top() - bounds.top() * scale;
            }
            *to_global = TSTransform::new(offset, scale);
        }
        self.to_global = *to_global;
    }
}
