//! `inkgraph render`: graph + model → image, headless.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use anyhow::{bail, Context};

use inkgraph::graph::{load_file, Graph};
use inkgraph::nodes::registry;
use inkgraph::runtime::{Gpu, RenderedFrame, Renderer};
use inkgraph::scene::{load_model_with, ClipInfo, LoadOptions};

use super::assets::AssetArgs;
use super::output::{png_bytes, prepare_outputs, write_all_atomic};
use super::progress::Steps;

mod frames;
use frames::{FrameRange, Timeline, Turntable};
use inkgraph::frames::ClipTime;

/// Arguments of `inkgraph render`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  inkgraph render\n  inkgraph render graphs/basic.ron --model assets/teapot.obj --size 256x256 -o teapot.png\n  inkgraph render --set lighting.specular_exponent=8 --camera perspective --rotate 0,30,0\n  inkgraph render graphs/sketch.ron --model assets/Fox.glb --frames 24 -o fox_##.png"
)]
pub struct RenderArgs {
    /// Graph file (.ron); default: the embedded default look.
    graph: Option<PathBuf>,
    /// Model file (.gltf, .glb, .obj); default: the embedded procedural scene.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Output image (.png).
    #[arg(short, long, default_value = "render.png")]
    out: PathBuf,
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
    /// Write per-node states and timings as JSON.
    #[arg(long, value_name = "PATH")]
    stats_json: Option<PathBuf>,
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
    /// OUT with its number: in place of a run of '#' in the file name (fox_##.png →
    /// fox_01.png …), else before the extension (render_0001.png …); --stats-json
    /// likewise. The pipelines, the paper grain and whatever does not move with the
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

/// A finite time in seconds.
fn parse_seconds(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(seconds) if seconds.is_finite() => Ok(seconds),
        _ => Err(format!("\"{text}\" is not a time in seconds such as 0.4")),
    }
}

/// A frame rate in (0, 1000].
fn parse_fps(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(fps) if fps > 0.0 && fps <= 1000.0 => Ok(fps),
        _ => Err(format!(
            "\"{text}\" is not a frame rate: a number of frames a second above 0 and at most 1000, such as 24"
        )),
    }
}

/// Frames from this many pixels up (2048², several seconds on a CPU adapter) show
/// their steps on a terminal.
const LARGE_FRAME_PIXELS: u64 = 2048 * 2048;

/// `WIDTHxHEIGHT` → (width, height); the planner checks the device's limits.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("\"{text}\" is not WIDTHxHEIGHT, e.g. 512x512"))?;
    let parse = |s: &str| {
        s.trim().parse::<u32>().map_err(|_| {
            format!("\"{text}\" is not WIDTHxHEIGHT with whole positive numbers, e.g. 512x512")
        })
    };
    let size = (parse(w)?, parse(h)?);
    if size.0 == 0 || size.1 == 0 {
        return Err(format!(
            "impossible image size \"{text}\": width and height must be at least 1"
        ));
    }
    Ok(size)
}

/// A finite angle in degrees.
fn parse_degrees(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(degrees) if degrees.is_finite() => Ok(degrees),
        _ => Err(format!(
            "\"{text}\" is not an angle in degrees such as 360 or -90"
        )),
    }
}

/// `4G`, `512M`, `64K`, `1.5GiB` or a plain byte count → bytes.
pub fn parse_bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let digits = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(digits);
    let scale: u64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        _ => return Err(format!("\"{text}\" is not a size such as 512M or 4G")),
    };
    match number.parse::<f64>() {
        Ok(n) if n.is_finite() && n > 0.0 => Ok((n * scale as f64) as u64),
        _ => Err(format!("\"{text}\" is not a size such as 512M or 4G")),
    }
}

/// Renders and writes the image (and the stats) atomically, once per frame.
pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    let extension = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if extension.as_deref() != Some("png") {
        bail!(
            "{}: unsupported output format; use a .png file name",
            args.out.display()
        );
    }
    // Caught from the start, so that no signal ends the run while a file is half written.
    let interrupt = Interrupt::catch()?;
    // Where the results go is checked first: a bad folder should not cost a render. The
    // first frame's files stand for all: a later frame's that cannot be written stops
    // the run there, keeping the frames before it.
    let first_files: Vec<PathBuf> = std::iter::once(&args.out)
        .chain(&args.stats_json)
        .map(|path| args.frames.path(path, args.frames.numbers()[0]))
        .collect();
    prepare_outputs(&first_files.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
    let mut graph = match &args.graph {
        Some(path) => load_file(path, registry())?,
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

    let (width, height) = args.size;
    let progress = progress_for(&args);
    let confinement = args.assets.confinement()?;
    let model = match &args.model {
        Some(path) => {
            let options = LoadOptions {
                max_bytes: args.max_memory,
                confinement: confinement.clone(),
                ..inkgraph::nodes::load_options(&graph)
            };
            load_model_with(path, &options)?
        }
        None => inkgraph::defaults::model(),
    };
    // The loader only records warnings; they are printed here, once each.
    let source = args
        .model
        .as_deref()
        .unwrap_or(Path::new("<default scene>"))
        .display();
    for warning in &model.warnings {
        progress.println(&format!("warning: {source}: {warning}"));
    }

    progress.next();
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
    let clip = match &args.animation {
        Some(asked) => {
            let clip = clip_index(renderer.model(), asked)?;
            renderer.set_clip(Some(clip), args.fps)?;
            Some(ClipTime {
                start: args.time,
                fps: args.fps,
            })
        }
        None => None,
    };
    let timeline = Timeline { turntable, clip };
    // A camera error here is the render's own, and reported by it.
    if let Ok(Some(warning)) = super::view::out_of_view(&renderer, &graph, args.size) {
        progress.println(&format!("warning: {warning}"));
    }
    progress.next();

    let frame_ms = render_frames(
        &mut renderer,
        &mut graph,
        &args,
        &timeline,
        &progress,
        &interrupt,
    )?;
    progress.finish();
    // A signal that came after the last frame was written cost nothing: the run is done.
    if let Some(signal) = interrupt
        .signal()
        .filter(|_| frame_ms.len() < args.frames.len() as usize)
    {
        eprintln!(
            "{}",
            args.frames
                .interrupted_line(signal, frame_ms.len(), &args.out)
        );
        return Ok(ExitCode::from(128 + signal as u8));
    }
    let on = renderer.gpu().describe();
    match frame_ms.split_first() {
        Some((only, [])) => eprintln!(
            "wrote {} ({width}x{height}) on {on} in {only:.1} ms",
            args.out.display()
        ),
        Some((first, rest)) => {
            let numbers = args.frames.numbers();
            let (median, _) = super::speed::quantiles(rest.to_vec());
            eprintln!(
                "wrote {} … {} ({} frames, {width}x{height}) on {on}: the first in {first:.1} ms, the others in {:.1} ms (median)",
                args.frames.path(&args.out, numbers[0]).display(),
                args.frames.path(&args.out, numbers[numbers.len() - 1]).display(),
                numbers.len(),
                median
            );
        }
        None => {}
    }
    Ok(ExitCode::SUCCESS)
}

/// SIGINT and SIGTERM, caught so that a render stops between frames and leaves no
/// temporary file (their default action ends the process wherever it is, a write
/// included). A second one takes the default action at once, for a frame too slow to
/// wait for; the temporary file that may leave is named for this process, and the next
/// run over the folder removes it (`output::prepare_outputs`).
struct Interrupt {
    /// Set by the first signal: arms the default action for the next one.
    caught: Arc<AtomicBool>,
    /// The last signal caught; 0 for none.
    signal: Arc<AtomicUsize>,
}

impl Interrupt {
    fn catch() -> anyhow::Result<Interrupt> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        use signal_hook::flag;
        let interrupt = Interrupt {
            caught: Arc::default(),
            signal: Arc::default(),
        };
        for signal in [SIGINT, SIGTERM] {
            // Actions run in the order registered: the default action looks at the flag
            // before this signal sets it.
            flag::register_conditional_default(signal, Arc::clone(&interrupt.caught))
                .and_then(|_| flag::register(signal, Arc::clone(&interrupt.caught)))
                .and_then(|_| {
                    flag::register_usize(signal, Arc::clone(&interrupt.signal), signal as usize)
                })
                .context("cannot catch SIGINT and SIGTERM")?;
        }
        Ok(interrupt)
    }

    /// The signal caught, if any.
    fn signal(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            signal => Some(signal as i32),
        }
    }
}

/// Renders every frame and writes each one's files atomically as it is done. A second
/// thread converts, encodes and writes a frame while the next one renders: a 512² PNG
/// takes longer to deflate than the frame took to draw. Frames finished before an
/// error (a render's or a write's) keep their files; the error names the frame. After
/// a signal, the frame being written is finished and the rest are dropped, the one
/// rendering too; the times returned are those of the frames written.
fn render_frames(
    renderer: &mut Renderer,
    graph: &mut Graph,
    args: &RenderArgs,
    timeline: &Timeline,
    progress: &Steps,
    interrupt: &Interrupt,
) -> anyhow::Result<Vec<f64>> {
    let (width, height) = args.size;
    let one_frame = args.frames.is_single();
    std::thread::scope(|scope| {
        // One frame waits while one is written: two read-back images in memory at most.
        let (send, frames) = std::sync::mpsc::sync_channel::<(u32, RenderedFrame)>(0);
        let writer = scope.spawn(move || -> anyhow::Result<Vec<f64>> {
            let mut frame_ms = Vec::with_capacity(args.frames.len() as usize);
            for (number, frame) in frames {
                if interrupt.signal().is_some() {
                    break;
                }
                let png = png_bytes(&frame.image.to_rgb8())?;
                if one_frame {
                    progress.next();
                }
                let stats = match &args.stats_json {
                    Some(path) => Some((
                        args.frames.path(path, number),
                        serde_json::to_string_pretty(&frame.stats.to_json())
                            .context("stats JSON")?,
                    )),
                    None => None,
                };
                // A frame's image and stats are one result: both are written, or neither.
                let out = args.frames.path(&args.out, number);
                let mut files: Vec<(&Path, &[u8])> = vec![(&out, &png)];
                if let Some((path, json)) = &stats {
                    files.push((path, json.as_bytes()));
                }
                write_all_atomic(&files)?;
                progress.next();
                frame_ms.push(frame.stats.frame_ms);
            }
            Ok(frame_ms)
        });
        let mut rendered = Ok(());
        for &number in args.frames.numbers() {
            if interrupt.signal().is_some() {
                break;
            }
            let posed = timeline.pose(graph, renderer, number);
            let frame = posed.and_then(|()| {
                renderer
                    .render(graph, width, height)
                    .with_context(|| match one_frame {
                        true => "render failed".to_string(),
                        false => format!(
                            "{}: frame {number}: render failed",
                            args.frames.path(&args.out, number).display()
                        ),
                    })
            });
            match frame {
                // A frame that finished rendering after a signal is dropped.
                Ok(_) if interrupt.signal().is_some() => break,
                Ok(frame) => {
                    if one_frame {
                        progress.next();
                    }
                    // A closed channel means the writer failed (its error is the one
                    // told) or stopped for a signal.
                    if send.send((number, frame)).is_err() {
                        break;
                    }
                }
                Err(error) => {
                    rendered = Err(error);
                    break;
                }
            }
        }
        drop(send);
        let written = writer
            .join()
            .map_err(|_| anyhow::anyhow!("the thread writing the frames panicked"))?;
        rendered.and(written)
    })
}

/// The steps a run shows: a large still's, or one a frame.
fn progress_for(args: &RenderArgs) -> Steps {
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
            2 + u64::from(args.frames.len()),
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
