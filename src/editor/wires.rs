//! Gestures on the wires themselves, Blender's: Ctrl+right-drag cuts the wires its stroke
//! crosses, and a node with no wires dropped on a wire is inserted into it. Both need the
//! wires' shapes, which egui-snarl keeps to itself, so [`curve`] rebuilds the curve it
//! draws from the pins' positions. Separate from [`super::selection`] (clicks and drags
//! on nodes) and [`super::graph_panel`] (the view's own actions).

use egui::{vec2, Color32, Pos2, Stroke};

use crate::graph::edit::{parse_link, Edit};
use crate::graph::{Catalog, Endpoint, SocketType};

use super::app::EditorApp;

/// Points sampled along a wire.
const SAMPLES: usize = 32;

/// egui-snarl's wire from an output at `from` to an input at `to` (graph space), as
/// points along it. Its default style is a fifth-degree Bézier curve that leaves the
/// output rightwards and enters the input from the left, `frame` long each way (shorter
/// for a short wire); these are its control points for a wire running left to right,
/// and an approximation of the loop it draws for one running back.
pub(super) fn curve(from: Pos2, to: Pos2, frame: f32) -> Vec<Pos2> {
    let frame = frame.min((to - from).length() / 6.0);
    let from_2 = from + vec2(frame, 0.0);
    let to_2 = to - vec2(frame, 0.0);
    let along = (to_2 - from_2).normalized() * frame;
    let points = [from, from_2, from_2 + along, to_2 - along, to_2, to];
    (0..=SAMPLES)
        .map(|i| bezier(&points, i as f32 / SAMPLES as f32))
        .collect()
}

/// The Bézier curve of `points` at `t` (de Casteljau).
fn bezier(points: &[Pos2; 6], t: f32) -> Pos2 {
    let mut p = *points;
    for n in (1..p.len()).rev() {
        for i in 0..n {
            p[i] = p[i].lerp(p[i + 1], t);
        }
    }
    p[0]
}

/// Whether two polylines cross.
fn crosses(a: &[Pos2], b: &[Pos2]) -> bool {
    a.windows(2)
        .any(|s| b.windows(2).any(|t| segments_cross(s[0], s[1], t[0], t[1])))
}

/// Whether segment `p`–`q` crosses or touches segment `r`–`s` (each one's ends on
/// either side of the other's line, or on it: a stroke through a sampled point of a
/// wire cuts it). Two segments on one line never cross.
fn segments_cross(p: Pos2, q: Pos2, r: Pos2, s: Pos2) -> bool {
    let side = |a: Pos2, b: Pos2, c: Pos2| (b - a).x * (c - a).y - (b - a).y * (c - a).x;
    let (r_side, s_side) = (side(p, q, r), side(p, q, s));
    let collinear = r_side == 0.0 && s_side == 0.0;
    !collinear && r_side * s_side <= 0.0 && side(r, s, p) * side(r, s, q) <= 0.0
}

impl EditorApp {
    /// The length egui-snarl gives a wire's horizontal ends (3 pin sizes, a pin being
    /// 0.6 of the interaction height), in graph space.
    fn wire_frame(ui: &egui::Ui) -> f32 {
        ui.spacing().interact_size.y * 0.6 * 3.0
    }

    /// Whether a cut stroke is being drawn (the canvas must not pan meanwhile).
    pub(super) fn cutting(&self) -> bool {
        self.cut.is_some()
    }

    /// Ctrl+right-drag on the graph: the stroke is drawn while the button is held, and
    /// on release every wire it crossed is removed, in one undo step.
    pub(super) fn cut_wires(&mut self, ui: &egui::Ui) {
        let (command, pressed, down, at) = ui.input(|i| {
            (
                i.modifiers.command,
                i.pointer.secondary_pressed(),
                i.pointer.secondary_down(),
                i.pointer.latest_pos(),
            )
        });
        let Some(stroke) = self.cut.as_mut() else {
            if let Some(at) = at.filter(|a| command && pressed && self.view.viewport.contains(*a)) {
                self.cut = Some(vec![at]);
            }
            return;
        };
        if down {
            if let Some(at) = at.filter(|a| stroke.last().is_none_or(|l| l.distance(*a) > 2.0)) {
                stroke.push(at);
            }
            let painter = ui.ctx().layer_painter(egui::LayerId::new(
                egui::Order::Foreground,
                egui::Id::new("inkgraph.cut"),
            ));
            let dashes = egui::Shape::dashed_line(
                stroke,
                Stroke::new(1.5, Color32::from_rgb(240, 90, 90)),
                6.0,
                4.0,
            );
            painter.extend(dashes);
            return;
        }
        let stroke: Vec<Pos2> = self
            .cut
            .take()
            .unwrap_or_default()
            .into_iter()
            .map(|p| self.view.to_graph(p))
            .collect();
        let frame = Self::wire_frame(ui);
        let edits: Vec<Edit> = self
            .view
            .wires(&self.session.doc)
            .into_iter()
            .filter(|(_, _, a, b)| crosses(&stroke, &curve(*a, *b, frame)))
            .map(|(_, to, _, _)| Edit::Disconnect { to })
            .collect();
        if !edits.is_empty() {
            self.apply(Edit::Batch(edits), false);
        }
    }

    /// The wire a node dragged alone would be inserted into if dropped now, with the
    /// pointer at `pointer` (screen): when it has no wires and meets a wire whose types
    /// it has (an input of the wire's type and an output of its input's). Of several
    /// wires it meets, the one nearest the pointer.
    fn insertion(&self, ui: &egui::Ui, id: &str, pointer: Pos2) -> Option<Insertion> {
        let doc = &self.session.doc;
        let wired = doc
            .links
            .iter()
            .filter_map(|l| parse_link(l))
            .any(|(from, to)| from.node == id || to.node == id);
        let spec = doc.nodes.get(id).and_then(|n| self.catalog.spec(&n.kind));
        let (Some(spec), Some(rect), false) = (spec, self.view.rects.get(id), wired) else {
            return None;
        };
        let at = self.view.to_graph(pointer);
        let frame = Self::wire_frame(ui);
        let type_of = |end: &Endpoint, output: bool| -> Option<SocketType> {
            let spec = self.catalog.spec(&doc.nodes.get(&end.node)?.kind)?;
            Some(spec.socket(output, &end.socket)?.ty)
        };
        self.view
            .wires(doc)
            .into_iter()
            .filter_map(|(from, to, a, b)| {
                let points = curve(a, b, frame);
                if !points.iter().any(|p| rect.contains(*p)) {
                    return None;
                }
                let input = spec
                    .sockets(false)
                    .find(|s| Some(s.ty) == type_of(&from, true))?;
                let output = spec
                    .sockets(true)
                    .find(|s| Some(s.ty) == type_of(&to, false))?;
                let distance = points
                    .iter()
                    .map(|p| p.distance(at))
                    .fold(f32::MAX, f32::min);
                let insertion = Insertion {
                    from,
                    to,
                    input: input.name,
                    output: output.name,
                    points,
                };
                Some((distance, insertion))
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, insertion)| insertion)
    }

    /// While a node is dragged alone, the wire it would be inserted into is lit, a
    /// glow under it and under the nodes (Blender's highlight), so the drop is no
    /// surprise; none is lit when its types fit no wire it meets.
    pub(super) fn show_insertion(&mut self, ui: &egui::Ui, id: &str, pointer: Pos2) {
        let Some(insertion) = self.insertion(ui, id, pointer) else {
            self.insertion_hint = None;
            return;
        };
        if let Some((layer, slot)) = self.view.insertion_slot {
            // egui-snarl's layer is in graph space: the glow keeps 6 points on screen.
            let width = 6.0 / self.view.to_global.scaling.max(f32::EPSILON);
            ui.ctx().layer_painter(layer).set(
                slot,
                egui::Shape::line(
                    insertion.points,
                    Stroke::new(width, Color32::from_rgb(255, 200, 90)),
                ),
            );
        }
        self.insertion_hint = Some((insertion.from, insertion.to));
    }

    /// A node dropped after a drag, with the pointer at `pointer` (screen): wired into
    /// the wire [`EditorApp::insertion`] finds, in one undo step.
    pub(super) fn insert_on_wire(&mut self, ui: &egui::Ui, id: &str, pointer: Pos2) {
        self.insertion_hint = None;
        let Some(Insertion {
            from,
            to,
            input,
            output,
            ..
        }) = self.insertion(ui, id, pointer)
        else {
            return;
        };
        let socket = |socket: &str| Endpoint {
            node: id.to_string(),
            socket: socket.to_string(),
        };
        self.apply(
            Edit::Batch(vec![
                Edit::Connect {
                    from,
                    to: socket(input),
                },
                Edit::Connect {
                    from: socket(output),
                    to,
                },
            ]),
            false,
        );
    }
}

/// Where a dragged node would go in: the wire's ends, the node's sockets that take and
/// give its type, and the wire's curve (graph space).
struct Insertion {
    from: Endpoint,
    to: Endpoint,
    input: &'static str,
    output: &'static str,
    points: Vec<Pos2>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wire_passes_through_the_midpoint_of_its_pins_and_a_stroke_across_it_crosses() {
        let (a, b) = (Pos2::new(0.0, 0.0), Pos2::new(300.0, 120.0));
        let points = curve(a, b, 32.0);
        assert_eq!((points[0], *points.last().unwrap()), (a, b));
        let middle = points[SAMPLES / 2];
        assert!(middle.distance(Pos2::new(150.0, 60.0)) < 0.01, "{middle:?}");
        let across = [Pos2::new(150.0, 40.0), Pos2::new(150.0, 80.0)];
        assert!(crosses(&across, &points));
        let beside = [Pos2::new(150.0, 90.0), Pos2::new(150.0, 130.0)];
        assert!(!crosses(&beside, &points));
        let along = [Pos2::new(-40.0, 0.0), Pos2::new(-10.0, 0.0)];
        assert!(!crosses(&along, &points), "on the wire's line, before it");
    }
}
