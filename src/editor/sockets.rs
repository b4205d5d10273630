//! The sockets of the graph view: their colours, the pins that record where egui-snarl
//! draws them (it keeps pin positions to itself, and the editor needs them for wire
//! gestures and tests), and the input and output rows. Separate from
//! [`super::viewer`], which draws the nodes and takes the wire hooks.

use egui::{Color32, Rect, Ui};
use egui_snarl::ui::{PinInfo, PinWireInfo, SnarlPin, SnarlStyle};
use egui_snarl::{InPin, InPinId, NodeId, OutPin, OutPinId, Snarl};

use crate::graph::{Endpoint, SocketType};

use super::graph_view::{Action, PinRects, ViewNode, WireHint};
use super::viewer::Viewer;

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
        SocketType::TonalArtMap => Color32::from_rgb(110, 190, 110),
    }
}

impl Viewer<'_> {
    pub(super) fn tracked(&self, info: PinInfo, key: (NodeId, usize, bool)) -> TrackedPin {
        TrackedPin {
            info,
            key,
            rects: self.pins.clone(),
        }
    }

    pub(super) fn endpoint_out(
        &self,
        snarl: &Snarl<ViewNode>,
        pin: OutPinId,
    ) -> Option<(Endpoint, SocketType)> {
        let node = snarl.get_node(pin.node)?;
        let s = node.spec?.sockets(true).nth(pin.output)?;
        Some((
            Endpoint {
                node: node.id.clone(),
                socket: s.name.to_string(),
            },
            s.ty,
        ))
    }

    pub(super) fn endpoint_in(
        &self,
        snarl: &Snarl<ViewNode>,
        pin: InPinId,
    ) -> Option<(Endpoint, SocketType)> {
        let node = snarl.get_node(pin.node)?;
        let s = node.spec?.sockets(false).nth(pin.input)?;
        Some((
            Endpoint {
                node: node.id.clone(),
                socket: s.name.to_string(),
            },
            s.ty,
        ))
    }

    /// An input's row: its name ("(optional)" where it is), its type on hover, lit or
    /// dimmed while a wire is dragged from an output.
    pub(super) fn input_row(
        &mut self,
        pin: &InPin,
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) -> TrackedPin {
        let key = (pin.id.node, pin.id.input, false);
        let Some((end, ty)) = self.endpoint_in(snarl, pin.id) else {
            return self.tracked(PinInfo::circle(), key);
        };
        let doc = snarl
            .get_node(pin.id.node)
            .and_then(|n| n.spec)
            .and_then(|s| s.sockets(false).nth(pin.id.input));
        let text = match doc {
            Some(s) if s.optional => format!("{} (optional)", s.name),
            _ => end.socket.clone(),
        };
        let hint = self.hint(&end, ty, false);
        ui.add(egui::Label::new(hinted(text.into(), hint)).selectable(false))
            .on_hover_text(format!("{ty}: {}", doc.map_or("", |s| s.doc)));
        self.tracked(pin_info(ty, hint), key)
    }

    /// An output's row: its name, a click shows it in the preview.
    pub(super) fn output_row(
        &mut self,
        pin: &OutPin,
        ui: &mut Ui,
        snarl: &mut Snarl<ViewNode>,
    ) -> TrackedPin {
        let key = (pin.id.node, pin.id.output, true);
        let Some((end, ty)) = self.endpoint_out(snarl, pin.id) else {
            return self.tracked(PinInfo::circle(), key);
        };
        let doc = snarl
            .get_node(pin.id.node)
            .and_then(|n| n.spec)
            .and_then(|s| s.sockets(true).nth(pin.id.output))
            .map_or("", |s| s.doc);
        let hint = self.hint(&end, ty, true);
        let mut text = hinted(egui::RichText::new(&end.socket), hint);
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
        let hint = self.hint(&end, ty, true);
        let tracked = self.tracked(pin_info(ty, hint), key);
        if r.clicked() {
            self.actions.push(Action::Preview(end));
        }
        tracked
    }

    /// How the socket `end` of type `ty` (an output or an input) shows the dragged
    /// wire, if one is dragged towards its direction; recorded for [`Viewer::hints`].
    fn hint(&mut self, end: &Endpoint, ty: SocketType, output: bool) -> Option<WireHint> {
        let (wire, from_output) = self.dragged_wire?;
        if from_output == output {
            return None;
        }
        let hint = match wire == ty {
            true => WireHint::Fits,
            false => WireHint::Refused,
        };
        self.hints
            .insert((end.node.clone(), end.socket.clone()), hint);
        Some(hint)
    }
}

/// A socket's pin: its type's colour, ringed while it fits the dragged wire, faded
/// while it does not.
fn pin_info(ty: SocketType, hint: Option<WireHint>) -> PinInfo {
    let colour = socket_colour(ty);
    match hint {
        None => PinInfo::circle().with_fill(colour),
        Some(WireHint::Fits) => PinInfo::circle()
            .with_fill(colour)
            .with_stroke(egui::Stroke::new(2.0, Color32::WHITE)),
        Some(WireHint::Refused) => PinInfo::circle().with_fill(colour.gamma_multiply(0.25)),
    }
}

/// A socket's name as [`pin_info`] draws its pin.
fn hinted(text: egui::RichText, hint: Option<WireHint>) -> egui::RichText {
    match hint {
        None => text,
        Some(WireHint::Fits) => text.strong(),
        Some(WireHint::Refused) => text.weak(),
    }
}
