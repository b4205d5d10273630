//! The node graph, drawn by egui-snarl. The [`Snarl`] here is a *view* rebuilt from the
//! graph document whenever its structure changes; it is never read back as the source of
//! truth. Everything the user does in it becomes an [`Action`] that the app turns into
//! an [`Edit`] (or refuses, saying why). The viewer that draws it is
//! `viewer.rs`, its sockets `sockets.rs`.

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::rc::Rc;

use egui::emath::TSTransform;
use egui::{Pos2, Rect};
use egui_snarl::{InPinId, NodeId, OutPinId, Snarl};

use crate::graph::edit::{parse_endpoint, parse_link, Edit};
use crate::graph::{Catalog, Endpoint, GraphDocument, NodeSpec, SocketType};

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
    /// Collapsed in the document (drawn as its title, wires kept).
    pub collapsed: bool,
    /// Its thumbnail hidden in the document.
    pub thumbnail_hidden: bool,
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
    /// Collapse it to its title, or open it.
    ToggleCollapse,
    /// Hide its thumbnail, or show it again.
    ToggleThumbnail,
}

/// How a socket is drawn while a wire is dragged: one the wire can connect to lights
/// up, any other of the opposite direction dims.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WireHint {
    /// Of the dragged wire's type.
    Fits,
    /// Of another type: a drop there is refused.
    Refused,
}

/// The wire being dragged from a socket: its type, and whether it comes from an output
/// (it then ends on an input).
pub type DraggedWire = (SocketType, bool);

/// The snarl view and its mapping to document ids.
pub struct GraphView {
    /// The view.
    pub snarl: Snarl<ViewNode>,
    /// Document id → snarl node.
    pub ids: BTreeMap<String, NodeId>,
    /// What the view was built from (nodes, kinds, wires, mute and collapse flags).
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
    /// The sockets lit or dimmed in the last frame for the dragged wire, by (node,
    /// socket); empty when no wire is dragged.
    pub hints: BTreeMap<(String, String), WireHint>,
    /// This frame's place for the lit wire of a node dropped on it: the first shape
    /// of egui-snarl's layer, under its wires and nodes.
    pub insertion_slot: Option<(egui::LayerId, egui::layers::ShapeIdx)>,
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
            hints: BTreeMap::new(),
            insertion_slot: None,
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
                .map(|(id, n)| (id, &n.kind, n.muted, n.collapsed, n.thumbnail_hidden))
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
                    collapsed: node.collapsed,
                    thumbnail_hidden: node.thumbnail_hidden,
                };
                let pos = Pos2::new(node.pos.0, node.pos.1);
                let nid = match node.collapsed {
                    true => self.snarl.insert_node_collapsed(pos, view),
                    false => self.snarl.insert_node(pos, view),
                };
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
        let output = spec.sockets(true).position(|s| s.name == end.socket)?;
        Some(OutPinId { node, output })
    }

    fn in_pin(&self, end: &Endpoint) -> Option<InPinId> {
        let node = *self.ids.get(&end.node)?;
        let spec = self.snarl.get_node(node)?.spec?;
        let input = spec.sockets(false).position(|s| s.name == end.socket)?;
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
        let end = Endpoint {
            node: node.to_string(),
            socket: socket.to_string(),
        };
        Some(self.to_global * self.pin_rect(&end, output)?.center())
    }

    /// A pin's rectangle in the last frame (graph space).
    fn pin_rect(&self, end: &Endpoint, output: bool) -> Option<Rect> {
        let id = *self.ids.get(&end.node)?;
        let spec = self.snarl.get_node(id)?.spec?;
        let index = spec.sockets(output).position(|s| s.name == end.socket)?;
        self.pins.borrow().get(&(id, index, output)).copied()
    }

    /// The socket whose pin is under a screen position in the last frame: its end and
    /// type, and whether it is an output.
    pub fn pin_at(&self, screen: Pos2) -> Option<(Endpoint, SocketType, bool)> {
        let at = self.to_graph(screen);
        let pins = self.pins.borrow();
        let (node, index, output) = *pins
            .iter()
            .find(|(_, rect)| rect.expand(1.0).contains(at))?
            .0;
        let view = self.snarl.get_node(node)?;
        let socket = view.spec?.sockets(output).nth(index)?;
        let end = Endpoint {
            node: view.id.clone(),
            socket: socket.name.to_string(),
        };
        Some((end, socket.ty, output))
    }

    /// Every wire of `doc` whose two pins were drawn in the last frame: its ends, and
    /// where its pins are (graph space).
    pub fn wires(&self, doc: &GraphDocument) -> Vec<(Endpoint, Endpoint, Pos2, Pos2)> {
        doc.links
            .iter()
            .filter_map(|l| parse_link(l))
            .filter_map(|(from, to)| {
                let a = self.pin_rect(&from, true)?.center();
                let b = self.pin_rect(&to, false)?.center();
                Some((from, to, a, b))
            })
            .collect()
    }

    /// Graph-space position of a screen position.
    pub fn to_graph(&self, screen: Pos2) -> Pos2 {
        self.to_global.inverse() * screen
    }

    /// Screen position of a graph-space position.
    pub fn to_screen(&self, graph: Pos2) -> Pos2 {
        self.to_global * graph
    }
}

/// Pin rectangles by (snarl node, socket index, is output), in graph space, as snarl
/// drew them.
pub type PinRects = Rc<RefCell<HashMap<(NodeId, usize, bool), Rect>>>;

/// The graph's output as an endpoint, if well formed.
pub fn output_of(doc: &GraphDocument) -> Option<Endpoint> {
    parse_endpoint(&doc.output)
}
