//! Finds where a node, parameter or link is written in the source text, so that semantic
//! errors can carry a line:column like syntax errors do. serde does not keep spans for
//! map keys, so we look the names up in the text: a quoted key followed by `:`.

/// 1-based (line, column) of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// Offset of `"key"` followed (after blanks) by `:`, searching from `from`.
fn find_key(text: &str, key: &str, from: usize) -> Option<usize> {
    let quoted = format!("\"{key}\"");
    let mut start = from;
    while let Some(found) = text.get(start..)?.find(&quoted) {
        let at = start + found;
        let rest = text[at + quoted.len()..].trim_start();
        if rest.starts_with(':') {
            return Some(at);
        }
        start = at + quoted.len();
    }
    None
}

/// Offset of a node's entry in `nodes: { "id": ( ... ) }`.
pub fn node(text: &str, id: &str) -> Option<usize> {
    let nodes = text.find("nodes").unwrap_or(0);
    find_key(text, id, nodes)
}

/// Offset of a node's field (e.g. `kind`), falling back to the node itself.
pub fn node_field(text: &str, id: &str, field: &str) -> Option<usize> {
    let at = node(text, id)?;
    let end = text[at..].find("\n    \"").map_or(text.len(), |i| at + i);
    let found = text[at..end].find(&format!("{field}:")).map(|i| at + i);
    Some(found.unwrap_or(at))
}

/// Offset of a parameter key inside a node's entry, falling back to the node itself.
pub fn param(text: &str, id: &str, param: &str) -> Option<usize> {
    let at = node(text, id)?;
    let after_id = at + id.len() + 2;
    Some(find_key(text, param, after_id).unwrap_or(at))
}

/// Offset of a quoted string literal (a link or the output) at or after `from`.
pub fn literal(text: &str, value: &str, from: usize) -> Option<usize> {
    let found = text.get(from..)?.find(&format!("\"{value}\""))?;
    Some(from + found)
}

/// Turns byte offsets into 1-based (line, column) for many diagnostics of one text: the
/// line by a binary search over the line starts (found once), the column counted on
/// from the last offset when it is further along the same line. A file of a million
/// copies of one link has a million problems; counting each from the start of the
/// text (as [`line_column`] does) took time quadratic in its size.
pub struct Positions<'a> {
    text: &'a str,
    line_starts: Vec<usize>,
    /// The last offset asked for, its line index and its column.
    last: std::cell::Cell<(usize, usize, usize)>,
}

impl<'a> Positions<'a> {
    /// Indexes the lines of `text`.
    pub fn new(text: &'a str) -> Self {
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Positions {
            text,
            line_starts,
            last: std::cell::Cell::new((0, 0, 1)),
        }
    }

    /// 1-based (line, column) of a byte offset (clamped to the text).
    pub fn of(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&start| start <= offset) - 1;
        let (last_offset, last_line, last_column) = self.last.get();
        let (from, column) = if last_line == line && last_offset <= offset {
            (last_offset, last_column)
        } else {
            (self.line_starts[line], 1)
        };
        let column = column + self.text[from..offset].chars().count();
        self.last.set((offset, line, column));
        (line + 1, column)
    }
}
