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
    // wgpu's backends log their probing as errors on the way to a working adapter (EGL:
    // "DRI2: failed to load driver"; the Vulkan loader: "Found no drivers!" on a GL-only
    // machine); real wgpu errors reach the renderer and are reported. egui-wgpu warns
    // "Software rasterizer detected" on lavapipe, which is where inkgraph is meant to run
    // too. RUST_LOG shows all.
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,wgpu_hal=off,egui_wgpu=error"),
    )
    .init();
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

#[cfg(test)]
mod tests {
    //! The README's commands are the first thing a user runs: every `inkgraph …` or
    //! `cargo run -- …` line in its `sh` code blocks must parse with this CLI and name
    //! files that exist in the repository (outputs: folders that exist).

    use std::path::Path;

    use clap::Parser;

    use super::Cli;

    /// The `sh` code blocks' lines, comments dropped and `\` continuations joined.
    fn shell_lines(markdown: &str) -> Vec<String> {
        let mut lines = Vec::new();
        let mut in_sh = false;
        let mut pending = String::new();
        for line in markdown.lines() {
            let trimmed = line.trim();
            if let Some(info) = trimmed.strip_prefix("```") {
                in_sh = !in_sh && matches!(info.trim(), "sh" | "bash" | "shell" | "console");
                continue;
            }
            if !in_sh || trimmed.starts_with('#') {
                continue;
            }
            match trimmed.strip_suffix('\\') {
                Some(head) => {
                    pending.push_str(head);
                    pending.push(' ');
                }
                None => {
                    pending.push_str(trimmed);
                    lines.push(std::mem::take(&mut pending));
                }
            }
        }
        lines
    }

    /// The inkgraph arguments of a line, or `None` when it runs something else.
    fn inkgraph_args(line: &str) -> Option<Vec<String>> {
        let words: Vec<String> = line.split_whitespace().map(str::to_owned).collect();
        match words.first().map(String::as_str) {
            Some("inkgraph") => Some(words[1..].to_vec()),
            Some("cargo") if words.get(1).map(String::as_str) == Some("run") => {
                let dashes = words.iter().position(|w| w == "--")?;
                Some(words[dashes + 1..].to_vec())
            }
            _ => None,
        }
    }

    const OUTPUT_FLAGS: [&str; 4] = ["-o", "--out", "--stats-json", "--json"];
    const FILE_EXTENSIONS: [&str; 5] = ["ron", "gltf", "glb", "obj", "png"];

    #[test]
    fn every_readme_command_parses_and_names_existing_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
        let mut checked = 0;
        for line in shell_lines(&readme) {
            let Some(args) = inkgraph_args(&line) else {
                continue;
            };
            assert!(
                !line.contains(['<', '>', '"', '\'', '$', '*']),
                "README: `{line}` has placeholders or shell syntax; write it as a user types it"
            );
            let argv = std::iter::once("inkgraph".to_owned()).chain(args.iter().cloned());
            if let Err(e) = Cli::try_parse_from(argv) {
                panic!("README: `{line}` does not parse:\n{e}");
            }
            for (i, word) in args.iter().enumerate() {
                // A clone has only the repository: `../shared` is not there.
                assert!(
                    !Path::new(word)
                        .components()
                        .any(|c| c == std::path::Component::ParentDir),
                    "README: `{line}` names {word}, outside the repository"
                );
                let is_output = i > 0 && OUTPUT_FLAGS.contains(&args[i - 1].as_str());
                let is_file = Path::new(word)
                    .extension()
                    .is_some_and(|e| FILE_EXTENSIONS.contains(&e.to_string_lossy().as_ref()));
                if is_output {
                    let folder = Path::new(word).parent().unwrap_or(Path::new(""));
                    assert!(
                        root.join(folder).is_dir(),
                        "README: `{line}` writes into {}, which does not exist",
                        folder.display()
                    );
                } else if is_file {
                    assert!(
                        root.join(word).is_file(),
                        "README: `{line}` names {word}, which does not exist"
                    );
                }
            }
            checked += 1;
        }
        // The two opening commands, the image recipes: a README without them is broken.
        assert!(checked >= 20, "only {checked} commands found in README.md");
    }

    #[test]
    fn the_readme_reader_joins_continued_lines_and_a_bad_flag_fails_to_parse() {
        let bad_flag = "```sh\ncargo run -- render --no-such-flag\n```\n";
        let args = inkgraph_args(&shell_lines(bad_flag)[0]).expect("an inkgraph line");
        assert!(Cli::try_parse_from(std::iter::once("inkgraph".to_owned()).chain(args)).is_err());
        let continued = "```sh\ninkgraph render \\\n    --size 8x8\n# a comment\n```\n";
        assert_eq!(shell_lines(continued), vec!["inkgraph render  --size 8x8"]);
        assert_eq!(inkgraph_args("sudo apt-get install x"), None);
    }
}
