//! `inkgraph render`: graph + model → image, headless.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};

use inkgraph::graph::Graph;
use inkgraph::nodes::registry;
use inkgraph::runtime::{Gpu, Renderer};
use inkgraph::scene::{load_model_with, ClipInfo, LoadOptions, Model};

use super::assets::AssetArgs;
use super::manifest::{Manifest, ManifestLog, Source};
use super::output::prepare_outputs;
use super::progress::Steps;

mod catalogue;
mod claim;
mod frames;
mod interrupt;
mod job;
pub mod parse;
mod template;
pub mod throughput;
use frames::{FrameRange, Timeline, Turntable};
use inkgraph::frames::ClipTime;
use interrupt::Interrupt;
use job::{render_frames, Job, ModelFiles, Outcome};
use parse::{parse_bytes, parse_degrees, parse_fps, parse_seconds, parse_size};
use template::{field_name, OutputTemplate};

/// Arguments of `inkgraph render`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  inkgraph render\n  inkgraph render graphs/basic.ron --model assets/teapot.obj --size 256x256 -o teapot.png\n  inkgraph render --set lighting.specular_exponent=8 --camera perspective --rotate 0,30,0\n  inkgraph render graphs/sketch.ron --model assets/Fox.glb --frames 24 -o fox_##.png\n  inkgraph render graphs/sketch.ron --frames 13-24 --turn-frames 48 --no-overwrite -o job/f_####.png --manifest job/manifest_2.json\n\nExit status: 0 when every frame is on disk (rendered now or before) or another worker's; 1 on an error (the frames written before it stay); 2 for a bad command line; 128 + N after signal N (SIGINT, SIGTERM) between frames."
)]
pub struct RenderArgs {
    /// Graph file (.ron); default: the embedded default look.
    graph: Option<PathBuf>,
    /// Model file (.gltf, .glb, .obj); default: the embedded procedural scene. Give it
    /// several times, or @LIST (a file of paths, one a line), to render a catalogue
    /// with one look in one process: the device and the pipelines are made once.
    #[arg(long, value_name = "PATH|@LIST")]
    model: Vec<PathBuf>,
    /// Output image (.png), a template: {model} and {look} are the model's and the
    /// graph's file names without extension; the frame number goes where {frame} (four
    /// digits) or a run of # (as many digits, more if the number needs them) says.
    #[arg(short, long, default_value = "render.png", value_parser = OutputTemplate::parse)]
    out: OutputTemplate,
    /// Image size as WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512", value_parser = parse_size)]
    size: (u32, u32),
    /// Override a parameter: NODE.PARAM=VALUE (repeatable), e.g. gamma.mode=srgb.
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    sets: Vec<String>,
    /// Camera of the scene node: iso, ortho, perspective or file (the model's camera).
    #[arg(long)]
    camera: Option<String>,
    /// Model rotation in degrees, X,Y,Z (Euler, X first).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    rotate: Option<String>,
    /// Most memory a frame may take (textures + reading the image back), e.g. 512M, 8G;
    /// a larger frame is refused up front with the estimate. It also caps the model's
    /// files (the model and its glTF buffers together).
    #[arg(long, value_name = "BYTES", default_value = "4G", value_parser = parse_bytes)]
    max_memory: u64,
    /// Most nodes a frame may run (culled and bypassed ones do not count); a longer
    /// graph is refused before it is rendered.
    #[arg(long, value_name = "N", default_value_t = inkgraph::plan::Limits::default().nodes)]
    max_nodes: usize,
    /// Most passes a frame's nodes may run (a dilate node runs one per pixel of growth);
    /// a longer graph is refused before it is rendered.
    #[arg(long, value_name = "N", default_value_t = inkgraph::plan::Limits::default().passes)]
    max_passes: u64,
    /// After each pass, check its float outputs for NaN/Inf on the GPU; fail naming the
    /// node, the socket and the first bad pixel.
    #[arg(long)]
    check_finite: bool,
    /// Write per-node states and timings as JSON (a template, as -o).
    #[arg(long, value_name = "PATH", value_parser = OutputTemplate::parse)]
    stats_json: Option<OutputTemplate>,
    /// Keep every frame whose file exists and decodes as a PNG (a re-run after a
    /// failure, a kill or a requeue renders only what is missing; an empty or cut-off
    /// file is rendered again).
    #[arg(long)]
    no_overwrite: bool,
    /// Claim each frame with an empty placeholder file before rendering it, as Blender
    /// does, so several workers on one shared folder never render the same frame
    /// twice; implies --no-overwrite. A worker holds its placeholders locked (flock):
    /// one a killed worker left is taken over by the next run.
    #[arg(long)]
    placeholders: bool,
    /// Go on past a frame that fails to render or to be written (it is told and
    /// recorded); the exit status is still 1. Without it the first failure ends the run.
    #[arg(long)]
    keep_going: bool,
    /// Keep a JSON record of the run, rewritten as it goes (at most once a second) and
    /// at its end: the inkgraph version,
    /// the look's and the models' SHA-256, size, fps, settings and, per frame, {frame,
    /// t, path, sha256, ms, status}. `inkgraph manifest merge` joins chunks' records,
    /// `inkgraph manifest verify` checks the files.
    #[arg(long, value_name = "PATH")]
    manifest: Option<PathBuf>,
    /// Run one full-screen pass per node instead of fusing chains of pointwise nodes
    /// into one generated pass, shading the model's pixels only and cutting outlines to
    /// the model's rectangle (to compare; the image is the same within 1/255).
    #[arg(long)]
    no_fuse: bool,
    /// Supersampling: render every pass at K× the size in each direction (K² samples a
    /// pixel) and box-filter down; widths stay in output pixels. 1 = off.
    #[arg(long, value_name = "K", default_value_t = 1,
          value_parser = clap::value_parser!(u32).range(1..=inkgraph::runtime::MAX_SUPERSAMPLE as i64))]
    supersample: u32,
    /// Render frames: N frames (1-N), or the frames a render farm sends (1-48, every
    /// second one 1-48x2, a list 3-8,13,15-16). With --animation, frame F shows the
    /// clip at --time + (F − 1) / --fps seconds; without it (or with --turn) the
    /// model also turns by --turn degrees about Y over --turn-frames frames, from the
    /// rotation --rotate or the file gives, fitted by its bounding sphere
    /// (scene.framing = sphere, unless --set gives the framing) so it keeps its size.
    /// A frame's number alone decides its pose, so a chunk of a job renders the same
    /// images as the whole. Each frame is written as
    /// OUT with its number: in place of {frame} or a run of '#' in the file name
    /// (fox_##.png → fox_01.png …), else before the extension (render_0001.png …);
    /// --stats-json likewise. A one-frame chunk is A-A (7-7): a plain 7 is a count. The pipelines, the paper grain and whatever does not move with the
    /// model are made once for all the frames.
    #[arg(long, value_name = "N|RANGE", default_value = "1",
          value_parser = |text: &str| FrameRange::parse(text, MAX_FRAMES))]
    frames: FrameRange,
    /// Degrees the model turns over --turn-frames frames; 360 makes a loop (the frame
    /// after the last would be the first again). Negative turns the other way.
    /// Default 360 without --animation; with it, the model turns only when --turn says.
    #[arg(long, value_name = "DEGREES", allow_hyphen_values = true,
          requires = "frames", value_parser = parse_degrees)]
    turn: Option<f32>,
    /// The turntable's length in frames: frame F is turned by --turn × (F − 1) / N.
    /// Default: the highest frame of --frames. A farm that splits a job passes the
    /// job's length to every chunk.
    #[arg(long, value_name = "N", requires = "frames",
          value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_FRAMES)))]
    turn_frames: Option<u32>,
    /// Play a clip of the model (glTF animations: skins, morph targets, node motion),
    /// by name or index (`inkgraph info MODEL` lists them). The camera frames every pose
    /// of the clip, so a moving character does not make it breathe.
    #[arg(long, value_name = "NAME|INDEX")]
    animation: Option<String>,
    /// Seconds into the clip: the still's pose, or the first frame's. Times before the
    /// start or past the end hold the clip's first or last pose.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0, allow_hyphen_values = true,
          requires = "animation", value_parser = parse_seconds)]
    time: f32,
    /// Frames a second of the clip: frame F is at --time + (F − 1) / FPS.
    #[arg(long, value_name = "FPS", default_value_t = 24.0, requires = "animation",
          value_parser = parse_fps)]
    fps: f32,
    #[command(flatten)]
    assets: AssetArgs,
}

/// Most frames one `render --frames` writes (ten minutes of film at 24 frames a second).
const MAX_FRAMES: u32 = 14_400;

/// Frames from this many pixels up (2048², several seconds on a CPU adapter) show
/// their steps on a terminal.
const LARGE_FRAME_PIXELS: u64 = 2048 * 2048;

/// Renders and writes the image (and the stats) atomically, once per frame and model.
pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    let extension = args
        .out
        .raw()
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if extension.as_deref() != Some("png") {
        bail!(
            "{}: unsupported output format; use a .png file name",
            args.out.raw().display()
        );
    }
    // Caught from the start, so that no signal ends the run while a file is half written.
    let interrupt = Interrupt::catch()?;
    let models = catalogue::expand(&args.model)?;
    catalogue::check_distinct(&models, &args.out)?;
    let look = field_name(args.graph.as_deref());
    let outputs: Vec<ModelFiles> = models
        .iter()
        .map(|model| {
            let name = field_name(model.as_deref());
            ModelFiles {
                model: catalogue::label(model.as_deref()),
                out: args.out.fill(&name, &look),
                stats: args.stats_json.as_ref().map(|s| s.fill(&name, &look)),
            }
        })
        .collect();
    // Where the results go is checked first: a bad folder should not cost a render. The
    // first frame's files stand for all: a later frame's that cannot be written stops
    // the run there, keeping the frames before it.
    let first = args.frames.numbers()[0];
    let first_files: Vec<PathBuf> = outputs
        .iter()
        .flat_map(|files| std::iter::once(&files.out).chain(&files.stats))
        .map(|path| args.frames.path(path, first))
        .chain(args.manifest.clone())
        .collect();
    prepare_outputs(&first_files.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
    let mut graph = match &args.graph {
        Some(path) => super::validate::load_warning(path)?,
        None => inkgraph::defaults::graph()?,
    };
    // A turntable keeps the model's size as it turns; set first, so `--set` may say
    // otherwise.
    let turns = !args.frames.is_single() && (args.turn.is_some() || args.animation.is_none());
    let turning_scene = match turns {
        false => None,
        true => Some(the_scene(&graph, "--frames")?),
    };
    if let Some(scene) = &turning_scene {
        graph
            .set_param(scene, "framing", "sphere")
            .map_err(|e| anyhow::anyhow!("--frames: {e}"))?;
    }
    apply_overrides(&mut graph, &args)?;
    let turntable = turning_scene.map(|scene| Turntable {
        start: graph.nodes[&scene].params.vec3("rotate"),
        scene,
        turn: args.turn.unwrap_or(360.0),
        period: args.turn_frames.unwrap_or(args.frames.last()),
    });
    let manifest = match &args.manifest {
        Some(path) => Some(ManifestLog::create(
            path,
            manifest_header(&args, &models, turntable.as_ref())?,
        )?),
        None => None,
    };
    let clip = args.animation.as_ref().map(|_| ClipTime {
        start: args.time,
        fps: args.fps,
    });
    let timeline = Timeline { turntable, clip };
    let progress = progress_for(&args, models.len());
    let job = Job {
        frames: &args.frames,
        size: args.size,
        policy: claim::Policy {
            no_overwrite: args.no_overwrite || args.placeholders,
            placeholders: args.placeholders,
        },
        keep_going: args.keep_going,
        manifest: manifest.as_ref(),
        clip_time: ClipTime {
            start: args.time,
            fps: args.fps,
        },
        progress: &progress,
        interrupt: &interrupt,
        saved_lines: true,
    };
    let mut renderer: Option<Renderer> = None;
    let mut failed = Vec::new();
    for (index, (model, files)) in models.iter().zip(&outputs).enumerate() {
        let renderer = show_model(&mut renderer, model.as_deref(), &args, &graph, &progress)?;
        if index == 0 {
            progress.next();
        }
        // A camera error here is the render's own, and reported by it.
        if let Ok(Some(warning)) = super::view::out_of_view(renderer, &graph, args.size) {
            match models.len() {
                1 => progress.println(&format!("warning: {warning}")),
                _ => progress.println(&format!("warning: {}: {warning}", files.model)),
            }
        }
        let outcome = render_frames(renderer, &mut graph, &timeline, &job, files)?;
        let processed = outcome.written.len()
            + outcome.kept.len()
            + outcome.claimed.len()
            + outcome.failed.len();
        // A signal that came after the last frame was written cost nothing: the run is
        // done.
        let unfinished = processed < args.frames.len() as usize || index + 1 < models.len();
        if let Some(signal) = interrupt.signal().filter(|_| unfinished) {
            progress.finish();
            if let Some(log) = &manifest {
                log.flush()?;
            }
            eprintln!(
                "{}",
                args.frames
                    .interrupted_line(signal, &outcome.written, &files.out)
            );
            return Ok(ExitCode::from(128 + signal as u8));
        }
        report(&outcome, &args, files, &renderer.gpu().describe());
        failed.extend(
            outcome
                .failed
                .iter()
                .map(|f| format!("{} frame {f}", files.model)),
        );
    }
    progress.finish();
    if let Some(log) = &manifest {
        log.flush()?;
    }
    if !failed.is_empty() {
        bail!("{} frames failed: {}", failed.len(), failed.join(", "));
    }
    Ok(ExitCode::SUCCESS)
}

/// Loads `path` (the embedded scene for none) and shows it: on a new renderer for the
/// run's first model, else on the one made for the first, whose device, pipelines and
/// paper grain carry over. The clip asked for is played on it.
fn show_model<'r>(
    renderer: &'r mut Option<Renderer>,
    path: Option<&Path>,
    args: &RenderArgs,
    graph: &Graph,
    progress: &Steps,
) -> anyhow::Result<&'r mut Renderer> {
    let confinement = args.assets.confinement()?;
    let model = match path {
        Some(path) => {
            let options = LoadOptions {
                max_bytes: args.max_memory,
                confinement: confinement.clone(),
                ..inkgraph::nodes::load_options(graph)
            };
            load_model_with(path, &options)?
        }
        None => inkgraph::defaults::model(),
    };
    // The loader only records warnings; they are printed here, once each.
    for warning in &model.warnings {
        progress.println(&format!("warning: {}: {warning}", catalogue::label(path)));
    }
    let renderer = match renderer {
        Some(renderer) => {
            renderer.set_model(model);
            renderer
        }
        None => {
            progress.next();
            renderer.insert(new_renderer(model, args, confinement)?)
        }
    };
    if let Some(asked) = &args.animation {
        let clip = clip_index(renderer.model(), asked)?;
        renderer.set_clip(Some(clip), args.fps)?;
    }
    Ok(renderer)
}

/// A renderer on the headless device with the run's limits and options.
fn new_renderer(
    model: Model,
    args: &RenderArgs,
    confinement: inkgraph::untrusted::Confinement,
) -> anyhow::Result<Renderer> {
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(gpu, model, registry())?;
    renderer.set_memory_budget(args.max_memory);
    renderer.set_confinement(confinement);
    renderer.set_limits(inkgraph::plan::Limits {
        nodes: args.max_nodes,
        passes: args.max_passes,
    });
    renderer.set_check_finite(args.check_finite);
    renderer.set_fuse(!args.no_fuse);
    renderer.set_supersample(args.supersample)?;
    Ok(renderer)
}

/// The manifest's header: what made the images. The settings are those that decide a
/// frame's pixels, the turntable's period as resolved (a chunk that left it to its own
/// last frame turns differently from the job, and merging says so).
fn manifest_header(
    args: &RenderArgs,
    models: &[Option<PathBuf>],
    turntable: Option<&Turntable>,
) -> anyhow::Result<Manifest> {
    let look = Source {
        path: args
            .graph
            .as_deref()
            .map_or(inkgraph::defaults::GRAPH_NAME.to_string(), |p| {
                p.display().to_string()
            }),
        sha256: Some(match &args.graph {
            Some(path) => catalogue::file_sha256(Some(path))?.unwrap_or_default(),
            None => super::manifest::sha256(inkgraph::defaults::GRAPH_RON.as_bytes()),
        }),
    };
    let models = models
        .iter()
        .map(|model| {
            Ok(Source {
                path: catalogue::label(model.as_deref()),
                sha256: catalogue::file_sha256(model.as_deref())?,
            })
        })
        .collect::<anyhow::Result<_>>()?;
    let mut settings: Vec<String> = args.sets.iter().map(|s| format!("--set {s}")).collect();
    let optional = [
        ("--camera", args.camera.clone()),
        ("--rotate", args.rotate.clone()),
        ("--animation", args.animation.clone()),
    ];
    settings.extend(
        optional
            .into_iter()
            .filter_map(|(flag, value)| value.map(|v| format!("{flag} {v}"))),
    );
    if let Some(turntable) = turntable {
        settings.push(format!("--turn {}", turntable.turn));
        settings.push(format!("--turn-frames {}", turntable.period));
    }
    if args.animation.is_some() {
        settings.push(format!("--time {}", args.time));
    }
    settings.push(format!("--supersample {}", args.supersample));
    if args.no_fuse {
        settings.push("--no-fuse".to_string());
    }
    Ok(Manifest {
        format: 1,
        inkgraph: env!("CARGO_PKG_VERSION").to_string(),
        look,
        models,
        width: args.size.0,
        height: args.size.1,
        fps: args.fps,
        settings,
        frames: Vec::new(),
    })
}

/// One model's line on stderr: what it wrote, how fast, and what it left.
fn report(outcome: &Outcome, args: &RenderArgs, files: &ModelFiles, on: &str) {
    let (width, height) = args.size;
    let path = |number: u32| args.frames.path(&files.out, number).display().to_string();
    let mut line = match (outcome.frame_ms.split_first(), outcome.written.as_slice()) {
        (Some((only, [])), [number]) => {
            format!(
                "wrote {} ({width}x{height}) on {on} in {only:.1} ms",
                path(*number)
            )
        }
        (Some((first_ms, rest)), [first, .., last]) => {
            let (median, _) = super::speed::quantiles(rest.to_vec());
            format!(
                "wrote {} … {} ({} frames, {width}x{height}) on {on}: the first in {first_ms:.1} ms, the others in {median:.1} ms (median)",
                path(*first),
                path(*last),
                outcome.written.len(),
            )
        }
        _ => format!(
            "wrote none of the {} frames of {}",
            args.frames.len(),
            files.model
        ),
    };
    if !outcome.kept.is_empty() {
        line += &format!("; kept {} already rendered", outcome.kept.len());
    }
    if !outcome.claimed.is_empty() {
        line += &format!("; left {} to other workers", outcome.claimed.len());
    }
    eprintln!("{line}");
}

/// The steps a run shows: a large still's, or one a frame.
fn progress_for(args: &RenderArgs, models: usize) -> Steps {
    let (width, height) = args.size;
    let large = u64::from(width) * u64::from(height) >= LARGE_FRAME_PIXELS;
    match args.frames.is_single() {
        true => Steps::new(
            large,
            &[
                "loading the model",
                "opening the GPU",
                "rendering",
                "encoding the PNG",
                "writing",
            ],
        ),
        false => Steps::with_len(
            true,
            &["loading the model", "opening the GPU", "rendering frames"],
            2 + u64::from(args.frames.len()) * models as u64,
        ),
    }
}

/// The clip `asked` names: a clip of that name, else its index.
fn clip_index(model: &inkgraph::scene::Model, asked: &str) -> anyhow::Result<usize> {
    let clips = model.motion.as_ref().map(|m| m.clips()).unwrap_or_default();
    ClipInfo::index_in(clips, asked)
        .or_else(|| {
            asked
                .trim()
                .parse::<usize>()
                .ok()
                .filter(|&i| i < clips.len())
        })
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--animation {asked}: {}",
                inkgraph::runtime::no_such_clip(&model.name, &format!("\"{asked}\""), clips)
            )
        })
}

/// The id of the graph's one scene node, which `flag` sets.
fn the_scene(graph: &Graph, flag: &str) -> anyhow::Result<String> {
    let scenes: Vec<&String> = graph
        .nodes
        .values()
        .filter(|n| n.spec.kind == "scene")
        .map(|n| &n.id)
        .collect();
    match scenes.as_slice() {
        [scene] => Ok((*scene).clone()),
        _ => bail!(
            "{flag} needs exactly one scene node in the graph, found {}",
            scenes.len()
        ),
    }
}

/// `--set`, `--camera` and `--rotate`, checked like values in the file.
fn apply_overrides(graph: &mut Graph, args: &RenderArgs) -> anyhow::Result<()> {
    for set in &args.sets {
        let (target, value) = set
            .split_once('=')
            .with_context(|| format!("--set {set}: expected NODE.PARAM=VALUE"))?;
        let (node, param) = target
            .split_once('.')
            .with_context(|| format!("--set {set}: expected NODE.PARAM=VALUE"))?;
        graph
            .set_param(node, param, value)
            .map_err(|e| anyhow::anyhow!("--set {set}: {e}"))?;
    }
    let scene_params = [("camera", &args.camera), ("rotate", &args.rotate)];
    if scene_params.iter().all(|(_, v)| v.is_none()) {
        return Ok(());
    }
    let scene = the_scene(graph, "--camera/--rotate")?;
    for (param, value) in scene_params {
        if let Some(value) = value {
            graph
                .set_param(&scene, param, value)
                .map_err(|e| anyhow::anyhow!("--{param} {value}: {e}"))?;
        }
    }
    Ok(())
}
