//! `inkgraph info MODEL`: what a model file holds, as a user checks it before a render:
//! its meshes and triangles, materials, skins and joints, the clips `render --animation`
//! plays (with their durations), cameras, lights, the extensions it uses and which of
//! them inkgraph ignores, and the loader's warnings. The model is loaded as `render`
//! loads it, so what is listed is what would be drawn.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use inkgraph::scene::{gltf_facts, load_model_with, GltfFacts, LoadOptions, Model};

use super::assets::AssetArgs;

/// Arguments of `inkgraph info`.
#[derive(clap::Args)]
#[command(after_help = "Example:\n  inkgraph info assets/Fox.glb")]
pub struct InfoArgs {
    /// The model: .gltf, .glb or .obj.
    model: PathBuf,
    #[command(flatten)]
    assets: AssetArgs,
}

/// Prints the model's inventory.
pub fn run(args: InfoArgs) -> anyhow::Result<ExitCode> {
    let options = LoadOptions {
        confinement: args.assets.confinement()?,
        ..LoadOptions::default()
    };
    let model = load_model_with(&args.model, &options)?;
    let facts = match is_gltf(&args.model) {
        true => {
            let bytes = inkgraph::untrusted::read_file(&args.model, options.max_bytes)
                .with_context(|| args.model.display().to_string())?;
            Some(gltf_facts(&bytes).map_err(|e| anyhow::anyhow!("{}: {e}", args.model.display()))?)
        }
        false => None,
    };
    print!("{}", inventory(&args.model, &model, facts.as_ref()));
    Ok(ExitCode::SUCCESS)
}

fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// The inventory as text: one line a fact, aligned.
fn inventory(path: &Path, model: &Model, facts: Option<&GltfFacts>) -> String {
    let mut lines: Vec<(&str, String)> = Vec::new();
    let drawn = format!(
        "{} drawn, {} vertices, {} draw calls",
        model.triangle_count(),
        model.vertices.len(),
        model.primitives.len()
    );
    match facts {
        Some(f) => {
            lines.push((
                "meshes",
                format!(
                    "{} ({} primitives), {} nodes",
                    f.meshes, f.primitives, f.nodes
                ),
            ));
            lines.push(("triangles", drawn));
        }
        None => lines.push(("triangles", drawn)),
    }
    lines.push((
        "materials",
        format!(
            "{}, {} textures",
            model.materials.len(),
            model.textures.len()
        ),
    ));
    if let Some(f) = facts {
        let skins: Vec<String> = f
            .skins
            .iter()
            .map(|(name, joints)| format!("\"{name}\" with {joints} joints"))
            .collect();
        lines.push(("skins", counted(&skins)));
    }
    let clips: Vec<String> = model
        .motion
        .iter()
        .flat_map(|m| m.clips())
        .enumerate()
        .map(|(i, c)| format!("{i}: \"{}\" {:.2} s", c.name, c.duration))
        .collect();
    lines.push(("clips", counted(&clips)));
    lines.push(("cameras", model.cameras.len().to_string()));
    lines.push(("lights", format!("{} directional", model.lights.len())));
    if let Some(f) = facts {
        lines.push(("extensions", names(&f.extensions_used)));
        lines.push(("required", names(&f.extensions_required)));
        lines.push(("ignored", names(&f.extensions_ignored)));
    }
    let mut text = format!("{}\n", path.display());
    for (label, value) in lines {
        text.push_str(&format!("  {label:<12}{value}\n"));
    }
    for warning in &model.warnings {
        text.push_str(&format!("  warning     {warning}\n"));
    }
    text
}

/// `none`, or the count and the items.
fn counted(items: &[String]) -> String {
    match items.len() {
        0 => "none".to_string(),
        n => format!("{n}: {}", items.join(", ")),
    }
}

/// `none`, or the names joined.
fn names(items: &[String]) -> String {
    match items.is_empty() {
        true => "none".to_string(),
        false => items.join(", "),
    }
}
