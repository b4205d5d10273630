//! The node graph, drawn by egui-snarl. The [`Snarl`] here is a *view* rebuilt from the
//! graph document whenever its structure changes; it is never read back as the source of
//! truth. Everything the user does in it becomes an [`Action`] that the app turns into
//! an [`Edit`] (or refuses, saying why).

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::rc::Rc;

use egui::emath::TSTransform;
use egui::{Color32, Pos2, Rect, Ui};
use egui_snarl::ui::{AnyPins, PinInfo, PinWireInfo, SnarlPin, SnarlStyle, SnarlViewer};
use egui_snarl::{InPin, InPinId, NodeId, OutPin, OutPinId, Snarl};

use crate::graph::edit::{parse_endpoint, parse_link, Edit};
use crate::graph::{Catalog, Endpoint, GraphDocument, NodeSpec, SocketType};
use crate::runtime::StepState;

/// One node as the view shows it.
pub struct ViewNode {
    /// The node id in the document.
    pub id: String,
    /// The kind name as written (it may be unknown).
    pub kind: String,
    /// The kind's declaration; `None` for a kind this build does not know (shown as
    /// missing, without sockets).
    pub spec: Option<&'static NodeSpec>,
    /// Muted in the document.
    pub muted: bool,
}

/// What the user did in the graph this frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Apply an edit (`dragging` merges it into the current undo step).
    Edit(Edit, bool),
    /// Select one node (a plain click).
    Select(String),
    /// Show this output socket in the large preview.
    Preview(Endpoint),
    /// Add a node of `kind` at `pos` (graph space), wired to `wire` when a dropped wire
    /// opened the search.
    Add {
        /// The kind.
        kind: &'static str,
        /// Where (graph space).
        pos: (f32, f32),
        /// The dropped wire's end: an output to wire into the new node, or an input the
        /// new node must drive.
        wire: Option<WireEnd>,
    },
    /// Mute or unmute, remove, duplicate a node from its context menu.
    NodeCommand(String, NodeCommand),
}

/// The end of a wire dropped on empty canvas.
#[derive(Debug, Clone, PartialEq)]
pub enum WireEnd {
    /// An output socket: the new node's first input of its type is wired from it.
    From(Endpoint, SocketType),
    /// An input socket: the new node's first output of its type is wired to it.
    To(Endpoint, SocketType),
}

/// Commands of a node's context menu.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NodeCommand {
    /// Toggle the mute flag.
    ToggleMute,
    /// Remove the node.
    Remove,
    /// Duplicate it.
    Duplicate,
    /// Make its first output the graph's output.
    SetOutput,
}

/// The snarl view and its mapping to document ids.
pub struct GraphView {
    /// The view.
    pub snarl: Snarl<ViewNode>,
    /// Document id → snarl node.
    pub ids: BTreeMap<String, NodeId>,
    /// What the view was built from (nodes, kinds, wires, mute flags).
    structure: String,
    /// Node rectangles of the last frame (graph space), for clicks and fitting the view.
    pub rects: BTreeMap<String, Rect>,
    /// Pin rectangles of the last frame (graph space).
    pub pins: PinRects,
    /// The graph → screen transform of the last frame.
    pub to_global: TSTransform,
    /// The screen rectangle of the graph widget.
    pub viewport: Rect,
    /// Fit the nodes into the view on the next frame: all of them (Home), or as many
    /// as fit at a legible zoom (a graph just opened).
    pub fit_requested: Option<Fit>,
}

/// How the view is fitted to the nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fit {
    /// Every node in the view, at whatever zoom that takes (Home).
    All,
    /// At a zoom where titles and socket names are whole ([`LEGIBLE_SCALE`] to 1):
    /// all the nodes when they fit, else the graph from its left end (its inputs), the
    /// rest a pan away. Below that zoom egui's glyphs lose their thin strokes (the
    /// underscores of `hatch_ink` vanished), so a graph never opens there.
    Legible,
}

/// The smallest zoom a graph opens at (see [`Fit::Legible`]).
pub const LEGIBLE_SCALE: f32 = 0.8;

impl Default for GraphView {
    fn default() -> Self {
        GraphView {
            snarl: Snarl::new(),
            ids: BTreeMap::new(),
            structure: String::new(),
            rects: BTreeMap::new(),
            pins: PinRects::default(),
            to_global: TSTransform::IDENTITY,
            viewport: Rect::NOTHING,
            fit_requested: None,
        }
    }
}

impl GraphView {
    /// Rebuilds the view when the document's structure changed; otherwise only copies
    /// node positions (an undone move).
    pub fn sync(&mut self, doc: &GraphDocument, catalog: &dyn Catalog) {
        let structure = format!(
            "{:?}|{:?}",
            doc.nodes
                .iter()
                .map(|(id, n)| (id, &n.kind, n.muted))
                .collect::<Vec<_>>(),
            doc.links
        );
        if structure != self.structure {
            self.structure = structure;
            self.snarl = Snarl::new();
            self.ids.clear();
            for (id, node) in &doc.nodes {
                let view = ViewNode {
                    id: id.clone(),
                    kind: node.kind.clone(),
                    spec: catalog.spec(&node.kind),
                    muted: node.muted,
                };
                let nid = self
                    .snarl
                    .insert_node(Pos2::new(node.pos.0, node.pos.1), view);
                self.ids.insert(id.clone(), nid);
            }
            for (from, to) in doc.links.iter().filter_map(|l| parse_link(l)) {
                let (Some(out), Some(inp)) = (self.out_pin(&from), self.in_pin(&to)) else {
                    continue;
                };
                self.snarl.connect(out, inp);
            }
        } else {
            for (id, node) in &doc.nodes {
                if let Some(n) = self
                    .ids
                    .get(id)
                    .and_then(|nid| self.snarl.get_node_info_mut(*nid))
                {
                    n.pos = Pos2::new(node.pos.0, node.pos.1);
                }
            }
        }
    }

    fn out_pin(&self, end: &Endpoint) -> Option<OutPinId> {
        let node = *self.ids.get(&end.node)?;
        let spec = self.snarl.get_node(node)?.spec?;
        let output = spec.outputs.iter().position(|s| s.name == end.socket)?;
        Some(OutPinId { node, output })
    }

    fn in_pin(&self, end: &Endpoint) -> Option<InPinId> {
        let node = *self.ids.get(&end.node)?;
        let spec = self.snarl.get_node(node)?.spec?;
        let input = spec.inputs.iter().position(|s| s.name == end.socket)?;
        Some(InPinId { node, input })
    }

    /// Nodes dragged this frame: each node whose view position left its document
    /// position, and by how much (graph space).
    pub fn dragged(&self, doc: &GraphDocument) -> Vec<(String, egui::Vec2)> {
        self.snarl
            .nodes_pos_ids()
            .filter_map(|(_, pos, node)| {
                let old = doc.nodes.get(&node.id)?.pos;
                let delta = pos - Pos2::new(old.0, old.1);
                (delta.x.abs() > 0.01 || delta.y.abs() > 0.01).then(|| (node.id.clone(), delta))
            })
            .collect()
    }

    /// Ids of the nodes whose rectangle in the last frame meets `screen` (a box
    /// selection).
    pub fn nodes_in(&self, screen: Rect) -> BTreeSet<String> {
        let at = Rect::from_two_pos(self.to_graph(screen.min), self.to_graph(screen.max));
        self.rects
            .iter()
            .filter(|(_, r)| r.intersects(at))
            .map(|(id, _)| id.clone())
            .collect()
    }

    /// The node under a screen position (egui-snarl leaves selection by a plain click
    /// to the app).
    pub fn node_at(&self, screen: Pos2) -> Option<&str> {
        let at = self.to_graph(screen);
        self.rects
            .iter()
            .find(|(_, r)| r.contains(at))
            .map(|(id, _)| id.as_str())
    }

    /// A node's rectangle on screen in the last frame.
    pub fn screen_rect(&self, id: &str) -> Option<Rect> {
        self.rects.get(id).map(|r| self.to_global * *r)
    }

    /// Where a pin was drawn on screen in the last frame: `node.socket`, an output or an
    /// input (tests drag wires between pins).
    pub fn pin_screen_pos(&self, node: &str, socket: &str, output: bool) -> Option<Pos2> {
        let id = *self.ids.get(node)?;
        let spec = self.snarl.get_node(id)?.spec?;
        let sockets = if output { spec.outputs } else { spec.inputs };
        let index = sockets.iter().position(|s| s.name == socket)?;
        let rect = *self.pins.borrow().get(&(id, index, output))?;
        Some(self.to_global * rect.center())
    }

    /// Graph-space position of a screen position.
    pub fn to_graph(&self, screen: Pos2) -> Pos2 {
        self.to_global.inverse() * screen
    }
}

/// Pin rectangles by (snarl node, socket index, is output), in graph space, as snarl
/// drew them.
pub type PinRects = Rc<RefCell<HashMap<(NodeId, usize, bool), Rect>>>;

/// A pin that records where snarl draws it (egui-snarl keeps pin positions to itself).
pub struct TrackedPin {
    info: PinInfo,
    key: (NodeId, usize, bool),
    rects: PinRects,
}

impl SnarlPin for TrackedPin {
    fn draw(
        self,
        snarl_style: &SnarlStyle,
        style: &egui::Style,
        rect: Rect,
        painter: &egui::Painter,
    ) -> PinWireInfo {
        self.rects.borrow_mut().insert(self.key, rect);
        SnarlPin::draw(self.info, snarl_style, style, rect, painter)
    }
}

/// The colour of a socket type, shared by pins and wires.
pub fn socket_colour(ty: SocketType) -> Color32 {
    match ty {
        SocketType::Color => Color32::from_rgb(230, 200, 60),
        SocketType::Depth => Color32::from_rgb(150, 150, 150),
        SocketType::Normal => Color32::from_rgb(120, 120, 240),
        SocketType::Position => Color32::from_rgb(90, 200, 220),
        SocketType::LightTerms => Color32::from_rgb(240, 140, 60),
        SocketType::Mask => Color32::from_rgb(235, 235, 235),
        SocketType::ShadowMap => Color32::from_rgb(150, 90, 200),
        SocketType::RawDepth => Color32::from_rgb(100, 100, 100),
        SocketType::Material => Color32::from_rgb(200, 120, 200),
    }
}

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
    /// Where pins are drawn (shared with the [`GraphView`]).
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
}

/// Zoom per scrolled point: one wheel notch (about 50 points) zooms by about 1.1.
const WHEEL_ZOOM: f32 = 0.002;

impl Viewer<'_> {
    fn tracked(&self, info: PinInfo, key: (NodeId, usize, bool)) -> TrackedPin {
        TrackedPin {
            info,
            key,
            rects: self.pins.clone(),
        }
    }

    fn endpoint_out(
        &self,
        snarl: &Snarl<ViewNode>,
        pin: OutPinId,
    ) -> Option<(Endpoint, SocketType)> {
        let node = snarl.get_node(pin.node)?;
        let s = node.spec?.outputs.get(pin.output)?;
        Some((
            Endpoint {
                node: node.id.clone(),
                socket: s.name.to_string(),
            },
            s.ty,
        ))
    }

    fn endpoint_in(&self, snarl: &Snarl<ViewNode>, pin: InPinId) -> Option<(Endpoint, SocketType)> {
        let node = snarl.get_node(pin.node)?;
        let s = node.spec?.inputs.get(pin.input)?;
        Some((
            Endpoint {
                node: node.id.clone(),
                socket: s.name.to_string(),
            },
            s.ty,
        ))
    }
}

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
        node.spec.map_or(0, |s| s.inputs.len())
    }

    fn outputs(&mut self, node: &ViewNode) -> usize {
        node.spec.map_or(0, |s| s.outputs.len())
    }

    fn show_input(
        &mut self,
        pin: &InPin,
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) -> impl SnarlPin + 'static {
        let spec = snarl
            .get_node(pin.id.node)
            .and_then(|n| n.spec)
            .and_then(|s| s.inputs.get(pin.id.input));
        let key = (pin.id.node, pin.id.input, false);
        match spec {
            Some(s) => {
                let text = if s.optional {
                    format!("{} (optional)", s.name)
                } else {
                    s.name.to_string()
                };
                ui.add(egui::Label::new(text).selectable(false))
                    .on_hover_text(format!("{}: {}", s.ty, s.doc));
                let info = PinInfo::circle().with_fill(socket_colour(s.ty));
                self.tracked(info, key)
            }
            None => self.tracked(PinInfo::circle(), key),
        }
    }

    fn show_output(
        &mut self,
        pin: &OutPin,
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) -> impl SnarlPin + 'static {
        let key = (pin.id.node, pin.id.output, true);
        let Some((end, ty)) = self.endpoint_out(snarl, pin.id) else {
            return self.tracked(PinInfo::circle(), key);
        };
        let doc = snarl
            .get_node(pin.id.node)
            .and_then(|n| n.spec)
            .and_then(|s| s.outputs.get(pin.id.output))
            .map_or("", |s| s.doc);
        let mut text = egui::RichText::new(&end.socket);
        if *self.previewed == end {
            text = text.strong().underline();
        }
        if self.output.as_ref() == Some(&end) {
            text = text.color(Color32::from_rgb(120, 220, 120));
        }
        let r = ui
            .add(
                egui::Label::new(text)
                    .sense(egui::Sense::click())
                    .selectable(false),
            )
            .on_hover_text(format!("{ty}: {doc}\nclick: show in the preview"));
        let info = PinInfo::circle().with_fill(socket_colour(ty));
        let tracked = self.tracked(info, key);
        if r.clicked() {
            self.actions.push(Action::Preview(end));
        }
        tracked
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
            if let Some(shown) = self.thumbnails.get(&n.id) {
                ui.add(egui::Image::new((shown.id, egui::vec2(64.0, 64.0))));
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
        for (label, command) in [
            (mute, NodeCommand::ToggleMute),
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

/// The graph's output as an endpoint, if well formed.
pub fn output_of(doc: &GraphDocument) -> Option<Endpoint> {
    parse_endpoint(&doc.output)
}
