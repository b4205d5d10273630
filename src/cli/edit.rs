//! `inkgraph edit`: opens the editor window on a graph file and a model.

use std::path::PathBuf;
use std::process::ExitCode;

use inkgraph::editor::app::{run, EditorOptions};

/// Arguments of `inkgraph edit`.
#[derive(clap::Args)]
#[command(
    after_help = "Keys: F1 in the window lists them (Space adds a node, M mutes, Ctrl+Z undoes).\n\nExamples:\n  inkgraph edit\n  inkgraph edit graphs/sketch.ron --model teapot.obj"
)]
pub struct EditArgs {
    /// Graph file (.ron); default: the embedded default look, untitled.
    graph: Option<PathBuf>,
    /// Model file (.gltf, .glb, .obj); default: the embedded procedural scene.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Read the WGSL shaders from this folder and reload them when a file changes (an
    /// error is shown with file:line and the last good shaders keep running); default:
    /// the checkout's shaders/ when run from one.
    #[arg(long, value_name = "DIR")]
    shaders: Option<PathBuf>,
    /// Use only the shaders built into the binary.
    #[arg(long, conflicts_with = "shaders")]
    no_shader_reload: bool,
}

/// Runs the editor until its window closes.
pub fn run_edit(args: EditArgs) -> anyhow::Result<ExitCode> {
    let checkout = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders"));
    let shaders = match args.shaders {
        Some(dir) if !dir.is_dir() => {
            anyhow::bail!("--shaders {}: not a folder", dir.display())
        }
        Some(dir) => Some(dir),
        None if args.no_shader_reload => None,
        None => checkout.is_dir().then_some(checkout),
    };
    let options = EditorOptions {
        graph: args.graph,
        model: args.model,
        shaders,
        ..Default::default()
    };
    run(options)?;
    Ok(ExitCode::SUCCESS)
}
