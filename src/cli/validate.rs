//! `inkgraph validate GRAPH.ron...`: checks each file and reports every problem.

use std::path::PathBuf;
use std::process::ExitCode;

use inkgraph::graph::load_file;
use inkgraph::nodes::registry;

/// Arguments of `inkgraph validate`.
#[derive(clap::Args)]
pub struct ValidateArgs {
    /// Graph files to check.
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

/// Prints `FILE: ok` or the errors of each file; fails when any file fails.
pub fn run(args: ValidateArgs) -> anyhow::Result<ExitCode> {
    let mut failed = 0;
    for file in &args.files {
        match load_file(file, registry()) {
            Ok(_) => println!("{}: ok", file.display()),
            Err(e) => {
                failed += 1;
                eprintln!("{e}");
            }
        }
    }
    if failed > 0 {
        eprintln!("{failed} of {} graph files failed", args.files.len());
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
