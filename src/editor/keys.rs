//! The editor's keys and gestures, as one table: the F1 window draws it and
//! [`crate::docs::keys_markdown`] writes it to `docs/keys.md` (a test keeps the file
//! current). Separate so that the one list the user reads in the editor and in the docs
//! cannot drift apart.

/// One row of the keys table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    /// The keys or the gesture.
    pub keys: &'static str,
    /// What it does.
    pub does: &'static str,
}

const fn key(keys: &'static str, does: &'static str) -> Key {
    Key { keys, does }
}

/// Every key and gesture of the editor, as the F1 window and `docs/keys.md` list them.
pub const KEYS: &[Key] = &[
    key(
        "Space / Shift+A / right click on the canvas",
        "add a node: type to search (\"cel\"), Enter picks the first",
    ),
    key(
        "drag from a socket",
        "wire it (while dragging, the sockets it fits light up and the others dim); drop \
         on empty canvas to add a node wired to it (the search lists only kinds that \
         accept it)",
    ),
    key(
        "click / Shift+click or Ctrl+click",
        "select a node and show its parameters / add it to the selection or take it out",
    ),
    key(
        "Shift+drag on the canvas",
        "add the nodes the box meets to the selection",
    ),
    key("click on the canvas / Esc", "clear the selection"),
    key(
        "drag a node (by its title or body)",
        "move it, and every selected node with it when it is selected (one undo step)",
    ),
    key(
        "drop a node on a wire",
        "insert it: a node with no wires, into a wire whose type it takes and gives \
         (one undo step)",
    ),
    key(
        "click an output socket's label or dot",
        "show that socket in the preview",
    ),
    key(
        "Ctrl+drag from an input / an output",
        "move its wire / its wires to another socket (egui-snarl's gesture)",
    ),
    key(
        "right click on a wire / on a socket",
        "disconnect it / every wire of the socket",
    ),
    key(
        "Ctrl+right drag",
        "cut the wires the stroke crosses (one undo step)",
    ),
    key(
        "right click on a node",
        "its menu: mute, collapse, hide / show its thumbnail, duplicate, use as the \
         output, remove",
    ),
    key(
        "wheel / Ctrl+wheel / Shift+wheel",
        "zoom about the pointer / zoom / pan",
    ),
    key("drag the canvas", "pan"),
    key(
        "right click / Backspace over a parameter",
        "reset it to the kind's default (one undo step); a value typed into a slider \
         applies on Enter",
    ),
    key(
        "Delete / Backspace (pointer off a parameter)",
        "remove the selection",
    ),
    key(
        "M",
        "mute / unmute the selection (bypass: the first input of the output's type passes \
         through; saved in the file)",
    ),
    key(
        "H",
        "collapse / expand the selection (its wires stay; saved in the file)",
    ),
    key("Ctrl+D", "duplicate the selection"),
    key("Ctrl+C / Ctrl+V", "copy / paste nodes as RON text"),
    key(
        "Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y",
        "undo / redo (a slider or node drag is one step)",
    ),
    key("Ctrl+S", "save"),
    key(
        "Space (pointer off the graph)",
        "play / pause the clip shown in the timeline (a model with clips)",
    ),
    key(
        "Left / Right, Shift+Left / Shift+Right",
        "the clip's previous / next frame, its first / last frame",
    ),
    key(
        "Home",
        "fit every node in the view (a graph opens at a zoom where its labels read whole)",
    ),
    key(
        "drag / Shift+drag / scroll on the preview",
        "orbit / pan / dolly the camera (the scene node's \"rotate\" and \"translate\"); \
         the \"iso view\" button resets it",
    ),
    key("View → Thumbnails", "every node's thumbnail off / on"),
    key("F1", "show / hide this list of keys"),
];

/// The F1 window's contents: the table.
pub(super) fn help(ui: &mut egui::Ui) {
    egui::Grid::new("keys")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for Key { keys, does } in KEYS {
                ui.label(egui::RichText::new(*keys).monospace());
                ui.label(*does);
                ui.end_row();
            }
        });
}
