//! The models of one `render` run: `--model` given several times, or `@list.txt` (one
//! path a line; blank lines and lines starting with `#` are skipped), rendered one
//! after another on one device with one look, each to its own files through the
//! output template's `{model}`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use super::template::{field_name, OutputTemplate};

/// The models `--model` names, lists expanded, in order; `[None]` for the embedded
/// scene when none is given. A list that cannot be read, or that names nothing, is an
/// error naming it.
pub fn expand(given: &[PathBuf]) -> anyhow::Result<Vec<Option<PathBuf>>> {
    let mut models = Vec::new();
    for path in given {
        let Some(list) = path.to_str().and_then(|p| p.strip_prefix('@')) else {
            models.push(Some(path.clone()));
            continue;
        };
        let text = std::fs::read_to_string(list)
            .with_context(|| format!("--model @{list}: cannot read the list of models"))?;
        let before = models.len();
        models.extend(
            text.lines()
                .map(str::trim)
                .filter(|line| !line.is_empty() && !line.starts_with('#'))
                .map(|line| Some(PathBuf::from(line))),
        );
        if models.len() == before {
            bail!("--model @{list}: the list names no model (one path a line)");
        }
    }
    // A catalogue's missing file is found before the first model renders, not after;
    // what else is wrong with one, the loader says when it reaches it.
    for model in models.iter().flatten() {
        if std::fs::symlink_metadata(model).is_err() {
            bail!("{}: model file not found", model.display());
        }
    }
    if models.is_empty() {
        models.push(None);
    }
    Ok(models)
}

/// The model as messages and the manifest name it.
pub fn label(model: Option<&Path>) -> String {
    match model {
        Some(path) => path.display().to_string(),
        None => "<default scene>".to_string(),
    }
}

/// Fails when two models of the run would write the same files: several models need
/// `{model}` in the output name, and models of the same name (`a/Fox.glb`, `b/Fox.glb`)
/// cannot share a folder.
pub fn check_distinct(models: &[Option<PathBuf>], out: &OutputTemplate) -> anyhow::Result<()> {
    if models.len() < 2 {
        return Ok(());
    }
    if !out.names_the_model() {
        bail!(
            "-o {}: {} models would write the same files; put {{model}} in the name, e.g. renders/{{model}}_####.png",
            out.raw().display(),
            models.len()
        );
    }
    let mut seen = std::collections::HashMap::new();
    for model in models {
        let name = field_name(model.as_deref());
        if let Some(before) = seen.insert(name.clone(), model) {
            bail!(
                "--model: {} and {} are both {{model}} = \"{name}\" and would write the same files; rename one, or render them in separate runs",
                label(before.as_deref()),
                label(model.as_deref())
            );
        }
    }
    Ok(())
}

/// The SHA-256 of a file's bytes (none for the embedded look or scene).
pub fn file_sha256(path: Option<&Path>) -> anyhow::Result<Option<String>> {
    let Some(path) = path else {
        return Ok(None);
    };
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    Ok(Some(crate::cli::manifest::sha256(&bytes)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_list_expands_in_place_and_several_models_need_their_own_files() {
        let dir = tempfile::tempdir().expect("tempdir");
        let file = |name: &str| dir.path().join(name);
        let list = file("models.txt");
        let text = format!(
            "# catalogue\n{}\n\n  {}  \n",
            file("a.glb").display(),
            file("b.obj").display()
        );
        std::fs::write(&list, text).unwrap();
        let at = format!("@{}", list.display());
        let error = expand(&[PathBuf::from(&at)]).unwrap_err().to_string();
        assert!(error.contains("a.glb: model file not found"), "{error}");
        for name in ["first.glb", "a.glb", "b.obj"] {
            std::fs::write(file(name), "").unwrap();
        }
        let models = expand(&[file("first.glb"), PathBuf::from(&at)]).unwrap();
        let expected: Vec<Option<PathBuf>> = ["first.glb", "a.glb", "b.obj"]
            .into_iter()
            .map(|name| Some(file(name)))
            .collect();
        assert_eq!(models, expected);
        assert_eq!(expand(&[]).unwrap(), [None]);

        std::fs::write(&list, "# nothing\n").unwrap();
        let error = expand(&[PathBuf::from(&at)]).unwrap_err().to_string();
        assert!(error.contains("names no model"), "{error}");

        let plain = OutputTemplate::parse("f_####.png").unwrap();
        let error = check_distinct(&models, &plain).unwrap_err().to_string();
        assert!(error.contains("{model}"), "{error}");
        let named = OutputTemplate::parse("{model}_####.png").unwrap();
        check_distinct(&models, &named).unwrap();
        let twins = [
            Some(PathBuf::from("a/Fox.glb")),
            Some(PathBuf::from("b/Fox.glb")),
        ];
        let error = check_distinct(&twins, &named).unwrap_err().to_string();
        assert!(error.contains("a/Fox.glb and b/Fox.glb"), "{error}");
    }
}
