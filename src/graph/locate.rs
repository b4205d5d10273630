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

/// Position of a node's entry in `nodes: { "id": ( ... ) }`.
pub fn node(text: &str, id: &str) -> Option<(usize, usize)> {
    let nodes = text.find("nodes").unwrap_or(0);
    find_key(text, id, nodes).map(|at| line_column(text, at))
}

/// Position of a node's field (e.g. `kind`), falling back to the node itself.
pub fn node_field(text: &str, id: &str, field: &str) -> Option<(usize, usize)> {
    let nodes = text.find("nodes").unwrap_or(0);
    let at = find_key(text, id, nodes)?;
    let end = text[at..].find("\n    \"").map_or(text.len(), |i| at + i);
    let found = text[at..end].find(&format!("{field}:")).map(|i| at + i);
    Some(line_column(text, found.unwrap_or(at)))
}

/// Position of a parameter key inside a node's entry, falling back to the node itself.
pub fn param(text: &str, id: &str, param: &str) -> Option<(usize, usize)> {
    let nodes = text.find("nodes").unwrap_or(0);
    let at = find_key(text, id, nodes)?;
    let after_id = at + id.len() + 2;
    Some(line_column(
        text,
        find_key(text, param, after_id).unwrap_or(at),
    ))
}

/// Position of a quoted string literal (a link or the output), first occurrence.
pub fn literal(text: &str, value: &str) -> Option<(usize, usize)> {
    text.find(&format!("\"{value}\""))
        .map(|at| line_column(text, at))
}
