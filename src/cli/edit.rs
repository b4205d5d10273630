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
}

/// Runs the editor until its window closes.
pub fn run_edit(args: EditArgs) -> anyhow::Result<ExitCode> {
    let options = EditorOptions {
        graph: args.graph,
        model: args.model,
        ..Default::default()
    };
    run(options)?;
    Ok(ExitCode::SUCCESS)
}
