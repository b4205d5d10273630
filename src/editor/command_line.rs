//! `File → Copy the command line`: the `inkgraph render` command that reproduces the
//! current view, the saved file plus a `--set` for each parameter changed since, and
//! the clip shown with its time.
//! Separate because it speaks the CLI's language (its quoting, its value syntax), not
//! the editor's.

use crate::graph::{check, Catalog, GraphDocument, Value};

use super::session::Session;

impl Session {
    /// The `inkgraph render` command line that reproduces the document, with the model
    /// posed at `clip` (name, seconds, the rate its camera frames it at).
    pub(super) fn command_line(
        &self,
        catalog: &dyn Catalog,
        clip: Option<(&str, f32, f32)>,
    ) -> String {
        let mut parts = vec!["inkgraph".to_string(), "render".to_string()];
        match &self.file {
            Some(f) => parts.push(shell_quote(&f.display().to_string())),
            None => parts.push("graphs/sketch.ron".to_string()),
        }
        if let Some(m) = &self.model_path {
            parts.push("--model".to_string());
            parts.push(shell_quote(&m.display().to_string()));
        }
        if let Some((name, time, fps)) = clip {
            parts.extend(["--animation".to_string(), shell_quote(name)]);
            parts.extend(["--time".to_string(), time.to_string()]);
            if fps != super::timeline::DEFAULT_FPS {
                parts.extend(["--fps".to_string(), fps.to_string()]);
            }
        }
        let saved = if self.file.is_some() {
            GraphDocument::from_ron(&self.saved).ok()
        } else {
            GraphDocument::from_ron(crate::defaults::GRAPH_RON).ok()
        };
        let (Ok(now), Some(Ok(before))) = (
            check(&self.doc, catalog, None),
            saved.map(|d| check(&d, catalog, None)),
        ) else {
            return parts.join(" ");
        };
        for (id, node) in &now.nodes {
            let Some(old) = before.nodes.get(id) else {
                continue;
            };
            for ((name, value), (_, old_value)) in node.params.iter().zip(old.params.iter()) {
                if value != old_value {
                    parts.push("--set".to_string());
                    parts.push(shell_quote(&format!("{id}.{name}={}", cli_value(value))));
                }
            }
        }
        parts.join(" ")
    }
}

/// A value as `--set` takes it.
fn cli_value(value: &Value) -> String {
    match value {
        Value::Float(x) => format!("{x}"),
        Value::Int(i) => i.to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Choice(c) => c.to_string(),
        Value::Vec3(v) => format!("{},{},{}", v[0], v[1], v[2]),
        Value::Path(p) => p.clone(),
    }
}

/// `s` as one shell word: as is when it holds nothing the shell reads, else quoted.
fn shell_quote(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "._-/=,:".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}
