//! The `inkgraph` command line: the product's front door. Subcommands render, validate
//! and list nodes; errors are one paragraph on stderr and a non-zero exit code.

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
    /// Check graph files; prints `ok` or every problem with file:line:column.
    Validate(cli::validate::ValidateArgs),
    /// List every node kind with its sockets and parameters.
    Nodes(cli::nodes::NodesArgs),
    /// Measure the runtime: culling, incremental frames, texture memory.
    Bench(cli::bench::BenchArgs),
}

fn main() -> ExitCode {
    // wgpu's backends log their probing as errors on the way to a working adapter (EGL:
    // "DRI2: failed to load driver"; the Vulkan loader: "Found no drivers!" on a GL-only
    // machine); real wgpu errors reach the renderer and are reported. RUST_LOG shows all.
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,wgpu_hal=off"),
    )
    .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => cli::render::run(args),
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
