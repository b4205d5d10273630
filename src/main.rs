//! The `inkgraph` command line: the product's front door. Subcommands render, edit,
//! validate and list nodes; errors are one paragraph on stderr and a non-zero exit code.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Node-graph non-photorealistic rendering: cel shading, outlines, paper, hatching.
#[derive(Parser)]
#[command(name = "inkgraph", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a graph on a model to an image (defaults: the embedded look and model).
    Render(cli::render::RenderArgs),
    /// Open the node-graph editor with a live preview (F1 in the window lists the keys).
    #[cfg(feature = "editor")]
    Edit(cli::edit::EditArgs),
    /// Check graph files; prints `ok` or every problem with file:line:column.
    Validate(cli::validate::ValidateArgs),
    /// List every node kind with its sockets and parameters.
    Nodes(cli::nodes::NodesArgs),
    /// Measure the runtime: culling, incremental frames, texture memory.
    Bench(cli::bench::BenchArgs),
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => cli::render::run(args),
        #[cfg(feature = "editor")]
        Command::Edit(args) => cli::edit::run_edit(args),
        Command::Validate(args) => cli::validate::run(args),
        Command::Nodes(args) => cli::nodes::run(args),
        Command::Bench(args) => cli::bench::run(args),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}
