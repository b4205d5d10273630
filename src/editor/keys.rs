//! The editor's keys and gestures, as one table that the F1 window draws. Separate so
//! that the list has one home, whoever else shows it.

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

/// Every key and gesture of the editor, as the F1 window lists them.
pub const KEYS: &[Key] = &[
    key(
        "Space / Shift+A / right click",
        "add a node: type to search (\"cel\"), Enter picks the first",
    ),
    key(
        "drag from a socket",
        "wire; drop on empty canvas to add a node wired to it",
    ),
    key("click", "select a node and show its parameters"),
    key("click an output socket", "show it in the preview"),
    key(
        "Shift+drag / Shift+click",
        "box-select / add to the selection",
    ),
    key("Delete / Backspace", "remove the selection"),
    key("M", "mute / unmute the selection (bypass)"),
    key("Ctrl+D", "duplicate the selection"),
    key("Ctrl+C / Ctrl+V", "copy / paste nodes as RON text"),
    key("Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y", "undo / redo"),
    key("Ctrl+S", "save"),
    key("Home", "fit the graph in the view"),
    key(
        "drag / Shift+drag / scroll on the preview",
        "orbit / pan / dolly the camera",
    ),
    key("F1", "this list"),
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
