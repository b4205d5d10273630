//! `inkgraph farm slurm`: a frame job as a Slurm job array. Writes the array script
//! (`contrib/slurm/inkgraph-array.sh`, one chunk of frames per task, requeue-safe
//! through `--no-overwrite`) into the job's folder and submits it with `sbatch`,
//! followed by a job that merges the tasks' manifests once they have all ended. The
//! render options are checked by `render`'s own parser first, as each task will run
//! them, so a typo fails here rather than on every node.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::Parser;

use super::render::RenderArgs;

/// The job-array script, as `contrib/slurm/` holds it.
const ARRAY_SCRIPT: &str = include_str!("../../contrib/slurm/inkgraph-array.sh");

/// `inkgraph farm`.
#[derive(clap::Args)]
pub struct FarmArgs {
    #[command(subcommand)]
    scheduler: Scheduler,
}

#[derive(clap::Subcommand)]
enum Scheduler {
    /// Submit a frame job to Slurm as a job array, one chunk of frames per task.
    #[command(
        after_help = "Example:\n  inkgraph farm slurm --frames 48 --chunk 12 --job-dir job -o job/f_####.png --dry-run -- graphs/sketch.ron --size 512x512\n\nThe options after -- go to every task's `inkgraph render`."
    )]
    Slurm(SlurmArgs),
}

/// `inkgraph farm slurm`.
#[derive(clap::Args)]
struct SlurmArgs {
    /// The job's frames: 1 to N (each task's turntable turns over all N).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=14_400))]
    frames: u32,
    /// Frames a task renders: the array has ceil(N / CHUNK) tasks.
    #[arg(long, value_name = "CHUNK", default_value_t = 12,
          value_parser = clap::value_parser!(u32).range(1..))]
    chunk: u32,
    /// Output template, as `render -o` (a shared folder every node sees).
    #[arg(short, long)]
    out: String,
    /// Folder for the script, the tasks' logs and manifests, and the merged
    /// manifest.json (made if missing).
    #[arg(long, value_name = "DIR")]
    job_dir: PathBuf,
    /// An option for both sbatch calls (repeatable), e.g. --sbatch=--partition=gpu.
    #[arg(long = "sbatch", value_name = "OPTION", allow_hyphen_values = true)]
    sbatch: Vec<String>,
    /// Write the script and print the sbatch commands without running them.
    #[arg(long)]
    dry_run: bool,
    /// `inkgraph render` options for every task (the graph, --model, --size, --turn…).
    #[arg(last = true)]
    render: Vec<String>,
}

/// Runs `inkgraph farm`.
pub fn run(args: FarmArgs) -> anyhow::Result<ExitCode> {
    match args.scheduler {
        Scheduler::Slurm(args) => slurm(args),
    }
}

/// The render command line task `task` of the job runs, as the array script builds it.
fn task_command(args: &SlurmArgs, task: u32, job_dir: &Path) -> Vec<String> {
    let first = (task - 1) * args.chunk + 1;
    let last = (task * args.chunk).min(args.frames);
    let mut words = vec!["render".to_string()];
    words.extend(args.render.iter().cloned());
    words.extend([
        "--frames".into(),
        format!("{first}-{last}"),
        "--turn-frames".into(),
        args.frames.to_string(),
        "-o".into(),
        args.out.clone(),
        "--no-overwrite".into(),
        "--manifest".into(),
        job_dir
            .join(format!("manifest_{task}.json"))
            .display()
            .to_string(),
    ]);
    words
}

/// A word as a POSIX shell reads it back: bare when it is plain, else single-quoted.
fn quote(word: &str) -> String {
    let plain = !word.is_empty()
        && !word.starts_with('#')
        && word
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_./=:,@%+#".contains(&b));
    match plain {
        true => word.to_string(),
        false => format!("'{}'", word.replace('\'', r"'\''")),
    }
}

fn slurm(args: SlurmArgs) -> anyhow::Result<ExitCode> {
    // Each task's command line, parsed as the task's `inkgraph render` will parse it.
    #[derive(Parser)]
    struct Render {
        #[command(flatten)]
        args: RenderArgs,
    }
    let tasks = args.frames.div_ceil(args.chunk);
    Render::try_parse_from(task_command(&args, tasks, &args.job_dir)).map_err(|e| {
        let said = e.render().to_string();
        anyhow::anyhow!(
            "the render options after --: {}",
            said.trim_start_matches("error: ")
        )
    })?;
    std::fs::create_dir_all(&args.job_dir)
        .with_context(|| format!("--job-dir {}: cannot create it", args.job_dir.display()))?;
    // The tasks write into the output's folder, which must exist before they start
    // (one named by a field, {model}, is the user's to make).
    if let Some(folder) = Path::new(&args.out)
        .parent()
        .filter(|f| !f.to_string_lossy().contains('{'))
    {
        std::fs::create_dir_all(folder)
            .with_context(|| format!("-o {}: cannot create its folder", args.out))?;
    }
    let job_dir = std::path::absolute(&args.job_dir).context("--job-dir")?;
    let script = job_dir.join("inkgraph-array.sh");
    super::output::write_atomic(&script, ARRAY_SCRIPT.as_bytes())?;
    let here = std::env::current_dir().context("the current folder")?;
    let exe = std::env::current_exe().context("the inkgraph binary's path")?;
    let common: Vec<String> = [
        "--parsable".to_string(),
        format!("--chdir={}", here.display()),
        format!("--export=ALL,INKGRAPH={}", exe.display()),
    ]
    .into_iter()
    .chain(args.sbatch.iter().cloned())
    .collect();
    let mut array: Vec<String> = common.clone();
    array.extend([
        format!("--array=1-{tasks}"),
        format!("--output={}", job_dir.join("task_%a.log").display()),
        // A requeued task's log follows its first run's, which says where it stopped.
        "--open-mode=append".to_string(),
        script.display().to_string(),
        args.frames.to_string(),
        args.chunk.to_string(),
        args.out.clone(),
        job_dir.display().to_string(),
    ]);
    array.extend(args.render.iter().cloned());
    let merge_command = format!(
        "{} manifest merge {}/manifest_*.json -o {}",
        quote(&exe.display().to_string()),
        quote(&job_dir.display().to_string()),
        quote(&job_dir.join("manifest.json").display().to_string())
    );
    let merge = |job: &str| -> Vec<String> {
        let mut words = common.clone();
        words.extend([
            format!("--dependency=afterany:{job}"),
            "--kill-on-invalid-dep=yes".to_string(),
            format!("--output={}", job_dir.join("merge.log").display()),
            format!("--wrap={merge_command}"),
        ]);
        words
    };
    let line = |words: &[String]| {
        std::iter::once("sbatch".to_string())
            .chain(words.iter().map(|w| quote(w)))
            .collect::<Vec<_>>()
            .join(" ")
    };
    if args.dry_run {
        // As a shell runs them: the second waits for the first's job id.
        println!("ARRAY_JOB=$({})", line(&array));
        let placeholder = "ARRAY_JOB_ID";
        println!(
            "{}",
            line(&merge(placeholder)).replace(placeholder, "\"$ARRAY_JOB\"")
        );
        eprintln!(
            "wrote {}; not submitted (--dry-run): {tasks} tasks of {} frames",
            script.display(),
            args.chunk
        );
        return Ok(ExitCode::SUCCESS);
    }
    let array_job = sbatch(&array)?;
    let merge_job = sbatch(&merge(&array_job))?;
    println!("{array_job} {merge_job}");
    eprintln!(
        "submitted array job {array_job} ({tasks} tasks of {} frames; logs {}) and merge job {merge_job} ({} once every task has ended)",
        args.chunk,
        job_dir.join("task_N.log").display(),
        job_dir.join("manifest.json").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Runs `sbatch --parsable …`: the job id it prints.
fn sbatch(words: &[String]) -> anyhow::Result<String> {
    let out = std::process::Command::new("sbatch")
        .args(words)
        .output()
        .context("cannot run sbatch (is Slurm installed and on PATH?)")?;
    let said = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!(
            "sbatch failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    // `--parsable` prints `ID` or `ID;CLUSTER`.
    match said.trim().split(';').next() {
        Some(id) if !id.is_empty() && id.bytes().all(|b| b.is_ascii_digit()) => Ok(id.to_string()),
        _ => bail!("sbatch printed no job id: \"{}\"", said.trim()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_what_a_shell_would_split_or_expand() {
        assert_eq!(quote("job/f_####.png"), "job/f_####.png");
        assert_eq!(quote("a b"), "'a b'");
        assert_eq!(quote("it's"), r"'it'\''s'");
        assert_eq!(quote("$HOME"), "'$HOME'");
        assert_eq!(quote(""), "''");
        assert_eq!(quote("#x"), "'#x'", "a comment where a word starts");
    }
}
