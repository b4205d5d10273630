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
    /// What a model file holds: meshes, triangles, materials, skins, clips, cameras,
    /// extensions (and which are ignored).
    Info(cli::info::InfoArgs),
    /// Measure the runtime: culling, incremental frames, texture memory.
    Bench(cli::bench::BenchArgs),
    /// Render manifests (`render --manifest`): merge a job's chunks, verify the files.
    Manifest(cli::manifest::ManifestArgs),
    /// Hand a frame job to a render farm's scheduler (Slurm: a job array).
    Farm(cli::farm::FarmArgs),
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
        Command::Info(args) => cli::info::run(args),
        Command::Bench(args) => cli::bench::run(args),
        Command::Manifest(args) => cli::manifest::run(args),
        Command::Farm(args) => cli::farm::run(args),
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
    //! The README's and the docs' commands are the first thing a user runs: every
    //! `inkgraph …` or `cargo run -- …` line in the `sh` code blocks of README.md and of
    //! every docs/*.md must parse with this CLI and name files that exist in the
    //! repository (outputs: folders that exist). A failure names the file and the line.

    use std::path::Path;

    use clap::Parser;

    use super::Cli;

    /// The `sh` code blocks' lines with the 1-based line each starts on, comments
    /// dropped and `\` continuations joined.
    fn shell_lines(markdown: &str) -> Vec<(usize, String)> {
        let mut lines = Vec::new();
        let mut in_sh = false;
        let mut pending = String::new();
        let mut start = 0;
        for (index, line) in markdown.lines().enumerate() {
            let trimmed = line.trim();
            if let Some(info) = trimmed.strip_prefix("```") {
                in_sh = !in_sh && matches!(info.trim(), "sh" | "bash" | "shell" | "console");
                continue;
            }
            if !in_sh || trimmed.starts_with('#') {
                continue;
            }
            if pending.is_empty() {
                start = index + 1;
            }
            match trimmed.strip_suffix('\\') {
                Some(head) => {
                    pending.push_str(head);
                    pending.push(' ');
                }
                None => {
                    pending.push_str(trimmed);
                    lines.push((start, std::mem::take(&mut pending)));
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

    /// Checks every command of one markdown file (`name`, relative to the repository,
    /// for the messages) and returns how many it checked.
    fn check_commands(root: &Path, name: &str, markdown: &str) -> usize {
        let mut checked = 0;
        for (number, line) in shell_lines(markdown) {
            let Some(args) = inkgraph_args(&line) else {
                continue;
            };
            let at = format!("{name}:{number}");
            assert!(
                !line.contains(['<', '>', '"', '\'', '$', '*']),
                "{at}: `{line}` has placeholders or shell syntax; write it as a user types it"
            );
            let argv = std::iter::once("inkgraph".to_owned()).chain(args.iter().cloned());
            if let Err(e) = Cli::try_parse_from(argv) {
                panic!("{at}: `{line}` does not parse:\n{e}");
            }
            for (i, word) in args.iter().enumerate() {
                // A clone has only the repository: `../shared` is not there.
                assert!(
                    !Path::new(word)
                        .components()
                        .any(|c| c == std::path::Component::ParentDir),
                    "{at}: `{line}` names {word}, outside the repository"
                );
                let is_output = i > 0 && OUTPUT_FLAGS.contains(&args[i - 1].as_str());
                let is_file = Path::new(word)
                    .extension()
                    .is_some_and(|e| FILE_EXTENSIONS.contains(&e.to_string_lossy().as_ref()));
                if is_output {
                    let folder = Path::new(word).parent().unwrap_or(Path::new(""));
                    assert!(
                        root.join(folder).is_dir(),
                        "{at}: `{line}` writes into {}, which does not exist",
                        folder.display()
                    );
                } else if is_file {
                    assert!(
                        root.join(word).is_file(),
                        "{at}: `{line}` names {word}, which does not exist"
                    );
                }
            }
            checked += 1;
        }
        checked
    }

    #[test]
    fn every_readme_and_docs_command_parses_and_names_existing_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
        // The README opens with the two commands a newcomer runs, and CI runs that test
        // command.
        let opening: Vec<String> = shell_lines(&readme)
            .into_iter()
            .take(2)
            .map(|(_, line)| line)
            .collect();
        assert_eq!(
            opening,
            ["cargo run -- render", "cargo test --locked"],
            "README.md must open with the render and the test command"
        );
        let in_readme = check_commands(root, "README.md", &readme);
        // The opening render, the default image's and the gallery's recipes, the
        // editor: a README without them is broken.
        assert!(
            in_readme >= 10,
            "only {in_readme} commands found in README.md"
        );

        let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
            .expect("docs/")
            .map(|entry| entry.expect("docs/ entry").path())
            .filter(|path| path.extension().is_some_and(|e| e == "md"))
            .collect();
        docs.sort();
        let mut in_docs = 0;
        for path in &docs {
            let name = format!("docs/{}", path.file_name().unwrap().to_string_lossy());
            let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{name}: {e}"));
            in_docs += check_commands(root, &name, &text);
        }
        // cli.md's examples (7), models.md's and looks.md's image recipes (4 and 7),
        // performance.md's and accuracy.md's benches: 29 when this was written.
        assert!(
            in_docs >= 25,
            "only {in_docs} commands found in {} docs/*.md files",
            docs.len()
        );
    }

    #[test]
    fn the_readme_reader_joins_continued_lines_and_a_bad_flag_fails_to_parse() {
        let bad_flag = "```sh\ncargo run -- render --no-such-flag\n```\n";
        let args = inkgraph_args(&shell_lines(bad_flag)[0].1).expect("an inkgraph line");
        assert!(Cli::try_parse_from(std::iter::once("inkgraph".to_owned()).chain(args)).is_err());
        let continued = "text\n```sh\ninkgraph render \\\n    --size 8x8\n# a comment\n```\n";
        assert_eq!(
            shell_lines(continued),
            vec![(3, "inkgraph render  --size 8x8".to_owned())]
        );
        assert_eq!(inkgraph_args("sudo apt-get install x"), None);
    }

    #[test]
    fn a_bad_command_in_a_doc_is_reported_with_the_docs_name_and_line() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let bad = "# A doc\n\n```sh\ncargo run -- render --no-such-flag\n```\n";
        let panic = std::panic::catch_unwind(|| check_commands(root, "docs/bad.md", bad))
            .expect_err("an unknown flag must fail");
        let message = panic.downcast_ref::<String>().expect("a formatted message");
        assert!(message.starts_with("docs/bad.md:4: "), "{message}");
        let missing = "```sh\ninkgraph render graphs/no_such_look.ron\n```\n";
        let panic = std::panic::catch_unwind(|| check_commands(root, "docs/bad.md", missing))
            .expect_err("a missing file must fail");
        let message = panic.downcast_ref::<String>().expect("a formatted message");
        assert!(message.starts_with("docs/bad.md:2: "), "{message}");
    }

    /// The `COMMAND = [...]` word list of a contrib script (JavaScript or Python: a
    /// list of double-quoted strings), each of `fields` replaced by its value, as the
    /// script and the farm fill them in.
    fn farm_command(path: &str, fields: &[(&str, &str)]) -> Vec<String> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(root.join(path)).expect(path);
        let start = text.find("COMMAND = [").expect("a COMMAND list") + "COMMAND = ".len();
        let end = start + text[start..].find(']').expect("the list's end");
        // Both languages allow a comma after the last word; JSON does not.
        let list = format!("{}]", text[start..end].trim_end().trim_end_matches(','));
        let words: Vec<String> =
            serde_json::from_str(&list).unwrap_or_else(|e| panic!("{path}: {e}"));
        words
            .into_iter()
            .map(|mut word| {
                for (field, value) in fields {
                    word = word.replace(field, value);
                }
                word
            })
            .collect()
    }

    #[test]
    fn the_flamenco_and_opencue_scripts_commands_parse_as_inkgraph_commands() {
        // Frames 13-24 of a 48-frame job, as each script and its farm fill them in.
        let common = [
            ("{graph}", "graphs/sketch.ron"),
            ("{model}", "assets/Fox.glb"),
            ("{size}", "64x64"),
            ("{job_dir}", "shot"),
        ];
        let flamenco = [
            ("{frames}", "13-24"),
            ("{turn_frames}", "48"),
            ("{output}", "f_####.png"),
        ];
        let flamenco = farm_command(
            "contrib/flamenco/inkgraph.js",
            &[&common[..], &flamenco].concat(),
        );
        let opencue = [
            ("#FRAME_START#", "13"),
            ("#FRAME_END#", "24"),
            ("{frames}", "48"),
            ("{out}", "f_####.png"),
        ];
        let opencue = farm_command(
            "contrib/opencue/inkgraph_outline.py",
            &[&common[..], &opencue].concat(),
        );
        assert_eq!(opencue[0], "inkgraph");
        for (script, args) in [("flamenco", &flamenco[..]), ("opencue", &opencue[1..])] {
            let argv = std::iter::once("inkgraph").chain(args.iter().map(String::as_str));
            if let Err(e) = Cli::try_parse_from(argv) {
                panic!("contrib/{script}: {args:?} does not parse:\n{e}");
            }
            let frames = args.iter().position(|w| w == "--frames").expect("--frames");
            assert_eq!(args[frames + 1], "13-24", "{script}");
            assert!(
                args.iter().any(|w| w == "--no-overwrite"),
                "{script}: requeue-safe"
            );
            assert!(
                !args
                    .iter()
                    .any(|w| w.contains(['{', '#'].as_slice()) && !w.contains("####")),
                "{script}: a field left unfilled in {args:?}"
            );
        }
        // The check can fail: a word the parser does not know is refused.
        let mut wrong = flamenco.clone();
        wrong[0] = "rendr".to_string();
        assert!(Cli::try_parse_from(std::iter::once("inkgraph".to_string()).chain(wrong)).is_err());
    }
}
