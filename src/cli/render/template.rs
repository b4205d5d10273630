//! `render -o`'s output template: the fields `{model}` and `{look}` (anywhere in the
//! path) name the model and the look a file shows, so one run over a catalogue writes a
//! file per model; the frame number goes where `{frame}` or a run of `#` says
//! ([`inkgraph::frames::numbered`]). Checked when the command line is read, so a typo in
//! a field fails before any render.

use std::path::{Path, PathBuf};

use inkgraph::frames::FRAME_FIELD;

/// The fields an output template may hold.
const FIELDS: [&str; 3] = [FRAME_FIELD, "{model}", "{look}"];

/// An output path with its fields still in it, checked: every `{…}` is a known field.
#[derive(Clone, Debug)]
pub struct OutputTemplate(PathBuf);

impl OutputTemplate {
    /// Checks `text`'s fields; an unknown one (or a `{` without its `}`) is an error
    /// quoting it and naming the fields there are.
    pub fn parse(text: &str) -> Result<OutputTemplate, String> {
        let mut rest = text;
        while let Some(open) = rest.find('{') {
            let field = match rest[open..].find('}') {
                Some(close) => &rest[open..open + close + 1],
                None => &rest[open..],
            };
            if !FIELDS.contains(&field) {
                return Err(format!(
                    "\"{text}\": unknown field \"{field}\"; an output name may hold {} (the frame number, four digits; or a run of # as wide as the padding), {} (the model file's name without its extension) and {} (the graph file's)",
                    FIELDS[0], FIELDS[1], FIELDS[2]
                ));
            }
            rest = &rest[open + field.len()..];
        }
        Ok(OutputTemplate(PathBuf::from(text)))
    }

    /// The path as written, fields and all.
    pub fn raw(&self) -> &Path {
        &self.0
    }

    /// Whether the template has a place for the model's name.
    pub fn names_the_model(&self) -> bool {
        self.0.to_string_lossy().contains("{model}")
    }

    /// The path with `{model}` and `{look}` filled in (the frame number is the frame
    /// range's to place).
    pub fn fill(&self, model: &str, look: &str) -> PathBuf {
        let text = self.0.to_string_lossy();
        if !text.contains("{model}") && !text.contains("{look}") {
            return self.0.clone();
        }
        PathBuf::from(text.replace("{model}", model).replace("{look}", look))
    }
}

/// What `{model}` or `{look}` becomes for the file at `path`: its name without the
/// extension (`assets/Fox.glb` → `Fox`), or `default` for the embedded one.
pub fn field_name(path: Option<&Path>) -> String {
    path.and_then(Path::file_stem)
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_else(|| "default".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_the_model_and_the_look_anywhere_and_refuses_unknown_fields() {
        let template = OutputTemplate::parse("out/{look}/{model}_{frame}.png").unwrap();
        assert!(template.names_the_model());
        assert_eq!(
            template.fill("Fox", "sketch"),
            Path::new("out/sketch/Fox_{frame}.png")
        );
        assert_eq!(field_name(Some(Path::new("assets/Fox.glb"))), "Fox");
        assert_eq!(field_name(None), "default");
        for (text, quoted) in [
            ("f_{frames}.png", "{frames}"),
            ("f_{model.png", "{model.png"),
            ("{}", "{}"),
        ] {
            let error = OutputTemplate::parse(text).unwrap_err();
            assert!(error.contains(&format!("\"{quoted}\"")), "{error}");
            assert!(error.contains("{look}"), "{error}");
        }
        assert!(!OutputTemplate::parse("f_####.png")
            .unwrap()
            .names_the_model());
    }
}
