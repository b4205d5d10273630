//! Adding a node: the kind search (by name, then by doc, filtered to the kinds that can
//! take a dropped wire), the searchable menu that shows it, and the edit that adds the
//! picked kind wired to the dropped wire. Separate from [`super::graph_view`]: none of it
//! knows snarl, and the same menu serves the canvas menu, a dropped wire and the
//! Space / Shift+A popup.

use egui::Ui;

use crate::graph::edit::Edit;
use crate::graph::{Catalog, Endpoint, NodeSpec};

use super::graph_view::WireEnd;

/// The search menu's typed text lives in egui memory under this id.
const SEARCH_ID: &str = "inkgraph.search";

/// Whether `spec` can take the dropped wire (has a socket of its type on the other side).
pub fn accepts(spec: &NodeSpec, wire: &WireEnd) -> bool {
    match wire {
        WireEnd::From(_, ty) => spec.sockets(false).any(|s| s.ty == *ty),
        WireEnd::To(_, ty) => spec.sockets(true).any(|s| s.ty == *ty),
    }
}

/// Kinds matching `query` (case-insensitive, in the kind name or its doc; kind-name
/// matches first), filtered to those that accept `wire`.
pub fn search(catalog: &dyn Catalog, query: &str, wire: Option<&WireEnd>) -> Vec<&'static str> {
    let q = query.trim().to_lowercase();
    let mut by_name = Vec::new();
    let mut by_doc = Vec::new();
    for kind in catalog.kinds() {
        let Some(spec) = catalog.spec(kind) else {
            continue;
        };
        if wire.is_some_and(|w| !accepts(spec, w)) {
            continue;
        }
        if kind.contains(&q) || kind.replace('_', " ").contains(&q) {
            by_name.push(kind);
        } else if spec.doc.to_lowercase().contains(&q) {
            by_doc.push(kind);
        }
    }
    by_name.extend(by_doc);
    by_name
}

/// The searchable kind list: a text field (focused) and the matching kinds; Enter picks
/// the first. Returns the picked kind.
pub fn search_menu(
    ui: &mut Ui,
    catalog: &dyn Catalog,
    wire: Option<&WireEnd>,
) -> Option<&'static str> {
    let id = egui::Id::new(SEARCH_ID);
    let mut query: String = ui.data(|d| d.get_temp(id)).unwrap_or_default();
    let field = ui.add(
        egui::TextEdit::singleline(&mut query)
            .hint_text("search node kinds")
            .desired_width(180.0),
    );
    if !field.has_focus() && !field.lost_focus() {
        field.request_focus();
    }
    ui.data_mut(|d| d.insert_temp(id, query.clone()));
    let found = search(catalog, &query, wire);
    let mut picked = None;
    if field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
        picked = found.first().copied();
    }
    ui.separator();
    if found.is_empty() {
        ui.label(egui::RichText::new("no kind matches").weak());
    }
    for kind in found.iter().take(14) {
        let doc = catalog.spec(kind).map_or("", |s| s.doc);
        if ui.button(*kind).on_hover_text(doc).clicked() {
            picked = Some(*kind);
        }
    }
    if picked.is_some() {
        ui.data_mut(|d| d.remove::<String>(id));
    }
    picked
}

/// Forgets the typed text (a search cancelled with Esc or a click outside).
pub fn forget_query(ctx: &egui::Context) {
    ctx.data_mut(|d| d.remove::<String>(egui::Id::new(SEARCH_ID)));
}

/// The edit that adds a node of `kind` at `pos` with id `id`, wired to `wire`.
pub fn add_edit(
    id: String,
    kind: &'static str,
    pos: (f32, f32),
    spec: &NodeSpec,
    wire: Option<WireEnd>,
) -> Edit {
    let add = Edit::AddNode {
        id: id.clone(),
        node: crate::graph::NodeDocument {
            kind: kind.to_string(),
            pos,
            params: Default::default(),
            muted: false,
            collapsed: false,
            thumbnail_hidden: false,
        },
    };
    let connect = match wire {
        Some(WireEnd::From(from, ty)) => {
            spec.sockets(false)
                .find(|s| s.ty == ty)
                .map(|s| Edit::Connect {
                    from,
                    to: Endpoint {
                        node: id.clone(),
                        socket: s.name.to_string(),
                    },
                })
        }
        Some(WireEnd::To(to, ty)) => {
            spec.sockets(true)
                .find(|s| s.ty == ty)
                .map(|s| Edit::Connect {
                    from: Endpoint {
                        node: id.clone(),
                        socket: s.name.to_string(),
                    },
                    to,
                })
        }
        None => None,
    };
    match connect {
        Some(c) => Edit::Batch(vec![add, c]),
        None => add,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::SocketType;
    use crate::nodes::registry;

    fn end(node: &str, socket: &str) -> Endpoint {
        Endpoint {
            node: node.into(),
            socket: socket.into(),
        }
    }

    #[test]
    fn search_finds_cel_first_and_filters_by_dropped_wire() {
        assert_eq!(
            search(registry(), "cel", None).first(),
            Some(&"cel_quantize")
        );
        let from_depth = WireEnd::From(end("scene", "depth"), SocketType::Depth);
        let kinds = search(registry(), "", Some(&from_depth));
        assert!(kinds.contains(&"outline_depth"), "{kinds:?}");
        assert!(!kinds.contains(&"gamma"), "{kinds:?}");
        for kind in kinds {
            assert!(accepts(registry().spec(kind).unwrap(), &from_depth));
        }
    }

    /// Adds a `kind` node `id` wired to `wire` into `doc`.
    fn add_wired(
        doc: &mut crate::graph::GraphDocument,
        id: &str,
        kind: &'static str,
        wire: WireEnd,
    ) {
        let spec = registry().spec(kind).unwrap();
        add_edit(id.into(), kind, (0.0, 0.0), spec, Some(wire))
            .apply(doc, registry())
            .expect("add and wire");
    }

    #[test]
    fn a_node_added_from_a_dropped_wire_is_wired_to_its_first_matching_socket() {
        let mut doc = crate::graph::GraphDocument::from_ron(crate::defaults::GRAPH_RON)
            .unwrap()
            .migrate();
        let from_depth = WireEnd::From(end("scene", "depth"), SocketType::Depth);
        add_wired(&mut doc, "od", "outline_depth", from_depth);
        assert!(
            doc.links.contains(&"scene.depth -> od.depth".to_string()),
            "{:?}",
            doc.links
        );
        let into_gamma = WireEnd::To(end("gamma", "color"), SocketType::Color);
        add_wired(&mut doc, "t2", "tone_map", into_gamma);
        assert!(
            doc.links.contains(&"t2.color -> gamma.color".to_string()),
            "{:?}",
            doc.links
        );
    }
}
