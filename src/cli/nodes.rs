//! `inkgraph nodes`: the node reference, as text or as the markdown of `docs/nodes.md`.

use std::process::ExitCode;

/// Arguments of `inkgraph nodes`.
#[derive(clap::Args)]
pub struct NodesArgs {
    /// Print markdown (the form committed as docs/nodes.md).
    #[arg(long)]
    markdown: bool,
}

/// Prints the reference.
pub fn run(args: NodesArgs) -> anyhow::Result<ExitCode> {
    if args.markdown {
        print!("{}", inkgraph::docs::nodes_markdown());
    } else {
        print!("{}", inkgraph::docs::nodes_text());
    }
    Ok(ExitCode::SUCCESS)
}
