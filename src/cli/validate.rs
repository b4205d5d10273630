//! `inkgraph validate GRAPH.ron...`: checks each file and reports every problem.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use inkgraph::graph::{load_file, Graph, GraphError};
use inkgraph::nodes::registry;
use inkgraph::runtime::check_paths;

use super::assets::AssetArgs;

/// Arguments of `inkgraph validate`.
#[derive(clap::Args)]
pub struct ValidateArgs {
    /// Graph files to check.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    #[command(flatten)]
    assets: AssetArgs,
}

/// The graph file `file`, what reading it changed printed as warnings (an older
/// version's `tam_hatch` given a `tam` node): `validate` and `render` alike.
pub fn load_warning(file: &Path) -> Result<Graph, GraphError> {
    let graph = load_file(file, registry())?;
    for note in &graph.notes {
        eprintln!("warning: {}: {note}", file.display());
    }
    Ok(graph)
}

/// Prints `FILE: ok` or the errors of each file (the graph, then the image files it
/// names, as `render` would open them); fails when any file fails.
pub fn run(args: ValidateArgs) -> anyhow::Result<ExitCode> {
    let confinement = args.assets.confinement()?;
    let mut failed = 0;
    for file in &args.files {
        let problems = match load_warning(file) {
            Ok(graph) => check_paths(&graph, &confinement)
                .into_iter()
                .map(|problem| format!("{}: {problem}", file.display()))
                .collect(),
            Err(e) => vec![e.to_string()],
        };
        if problems.is_empty() {
            println!("{}: ok", file.display());
        } else {
            failed += 1;
            for problem in problems {
                eprintln!("{problem}");
            }
        }
    }
    if failed > 0 {
        eprintln!("{failed} of {} graph files failed", args.files.len());
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
