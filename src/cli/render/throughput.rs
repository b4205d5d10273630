//! `inkgraph bench --throughput`: how fast `render --frames` turns a turntable into
//! files, against what its GPU frames alone cost, in one run.
//!
//! Each round renders the same 48-frame turntable twice, in alternating order: once to
//! GPU completion only (each frame waited for, nothing read back: the GPU frame), and
//! once through the frame job itself ([`render_frames`]: posing, submitting, reading
//! back, encoding and writing PNGs into a temporary folder). The share of the job's
//! wall time spent outside its GPU frames is what reading back and writing cost that
//! the overlap did not hide. One frame is also taken apart step by step (the GPU
//! frame, the reader's readback to 8 bits, the writer's PNG), to say where that time
//! goes.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use cpu_time::ThreadTime;

use inkgraph::frames::ClipTime;
use inkgraph::graph::Graph;
use inkgraph::runtime::Renderer;

use super::claim::Policy;
use super::frames::{FrameRange, Timeline, Turntable};
use super::interrupt::Interrupt;
use super::job::{render_frames, Job, ModelFiles};
use crate::cli::output::{png_bytes, write_atomic};
use crate::cli::progress::Steps;
use crate::cli::speed::quantiles;

/// The turntable's length, as the render-farm issue measures it.
const TURNTABLE_FRAMES: u32 = 48;

/// What `bench --throughput` was asked for.
pub struct ThroughputArgs {
    /// The look (default: the embedded one).
    pub graph: Graph,
    /// The model, shown on the renderer already.
    pub renderer: Renderer,
    /// Sizes measured.
    pub sizes: Vec<(u32, u32)>,
    /// Rounds per size.
    pub rounds: usize,
    /// Where to write the results as JSON.
    pub json: Option<PathBuf>,
}

/// One size's measurements: per round, the GPU frames' total and the job's wall.
struct SizeResult {
    size: (u32, u32),
    gpu_ms: Vec<f64>,
    job_ms: Vec<f64>,
    steps: FrameSteps,
}

/// One frame taken apart, in ms.
#[derive(Default)]
struct FrameSteps {
    gpu: f64,
    read_back: f64,
    encode: f64,
}

/// Measures every size and prints the table (and writes the JSON when asked).
pub fn run(mut args: ThroughputArgs) -> anyhow::Result<ExitCode> {
    let scene = super::the_scene(&args.graph, "bench --throughput")?;
    args.graph
        .set_param(&scene, "framing", "sphere")
        .map_err(|e| anyhow::anyhow!("bench --throughput: {e}"))?;
    let turntable = Turntable {
        start: args.graph.nodes[&scene].params.vec3("rotate"),
        scene,
        turn: 360.0,
        period: TURNTABLE_FRAMES,
    };
    let timeline = Timeline {
        turntable: Some(turntable),
        clip: None,
    };
    let adapter = args.renderer.gpu().describe();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // Caught once for every size: each catch adds handlers that stay for the process.
    let interrupt = Interrupt::catch()?;
    let mut results = Vec::new();
    for size in args.sizes.clone() {
        eprintln!(
            "{}x{}: {} rounds of {TURNTABLE_FRAMES} frames",
            size.0, size.1, args.rounds
        );
        results.push(measure(&mut args, &timeline, &interrupt, size)?);
    }
    println!(
        "throughput of render --frames {TURNTABLE_FRAMES} (a turntable) on {adapter}, {cores} cores, median of {} rounds",
        args.rounds
    );
    println!(
        "{:>9} {:>11} {:>9} {:>9} {:>9} | one frame: GPU (wall), reader and writer (cpu)",
        "size", "GPU frame", "job fps", "GPU fps", "outside"
    );
    let mut rows = Vec::new();
    for r in &results {
        let frames = f64::from(TURNTABLE_FRAMES);
        let (gpu, _) = quantiles(r.gpu_ms.clone());
        let (job, _) = quantiles(r.job_ms.clone());
        // Per round, so a slow round of one does not meet a fast round of the other.
        let outside: Vec<f64> = r
            .gpu_ms
            .iter()
            .zip(&r.job_ms)
            .map(|(gpu, job)| (1.0 - gpu / job).max(0.0))
            .collect();
        let (outside, _) = quantiles(outside);
        let s = &r.steps;
        println!(
            "{:>9} {:>8.1} ms {:>9.2} {:>9.2} {:>8.0}% | {:>7.1} ms, {:>5.1} ms, {:>5.1} ms",
            format!("{}x{}", r.size.0, r.size.1),
            gpu / frames,
            frames / job * 1e3,
            frames / gpu * 1e3,
            outside * 100.0,
            s.gpu,
            s.read_back,
            s.encode
        );
        rows.push(serde_json::json!({
            "size": [r.size.0, r.size.1], "gpu_frame_ms": gpu / frames, "job_fps": frames / job * 1e3,
            "gpu_fps": frames / gpu * 1e3, "outside_share": outside,
            "rounds": {"gpu_total_ms": r.gpu_ms, "job_total_ms": r.job_ms},
            "one_frame_ms": {"gpu": s.gpu, "read_back_rgb8_cpu": s.read_back, "png_cpu": s.encode},
        }));
    }
    println!("outside: the share of the job's wall time outside its GPU frames (readback, PNG and writing the overlap did not hide)");
    if let Some(path) = &args.json {
        let json = serde_json::json!({
            "adapter": adapter, "cores": cores, "frames": TURNTABLE_FRAMES,
            "rounds": args.rounds, "sizes": rows,
        });
        write_atomic(path, serde_json::to_string_pretty(&json)?.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The rounds at one size, after one warm-up frame (pipelines, the paper grain).
fn measure(
    args: &mut ThroughputArgs,
    timeline: &Timeline,
    interrupt: &Interrupt,
    size: (u32, u32),
) -> anyhow::Result<SizeResult> {
    let folder = tempfile::tempdir().context("a temporary folder for the frames")?;
    let frames = FrameRange::count(TURNTABLE_FRAMES);
    let progress = Steps::new(false, &["frames"]);
    let job = Job {
        frames: &frames,
        size,
        policy: Policy::default(),
        keep_going: false,
        manifest: None,
        clip_time: ClipTime {
            start: 0.0,
            fps: 24.0,
        },
        progress: &progress,
        interrupt,
        saved_lines: false,
    };
    let files = ModelFiles {
        model: "bench".to_string(),
        out: folder.path().join("f_####.png"),
        stats: None,
    };
    let (graph, renderer) = (&mut args.graph, &mut args.renderer);
    let steps = one_frame_apart(renderer, graph, timeline, size)?;
    let mut result = SizeResult {
        size,
        gpu_ms: Vec::new(),
        job_ms: Vec::new(),
        steps,
    };
    for round in 0..args.rounds {
        for first in [round % 2 == 0, round % 2 == 1] {
            let started = Instant::now();
            match first {
                true => {
                    gpu_frames(renderer, graph, timeline, &frames, size)?;
                    result.gpu_ms.push(started.elapsed().as_secs_f64() * 1e3);
                }
                false => {
                    render_frames(renderer, graph, timeline, &job, &files)?;
                    result.job_ms.push(started.elapsed().as_secs_f64() * 1e3);
                }
            }
        }
    }
    Ok(result)
}

/// Every frame rendered and waited for, nothing read back.
fn gpu_frames(
    renderer: &mut Renderer,
    graph: &mut Graph,
    timeline: &Timeline,
    frames: &FrameRange,
    (width, height): (u32, u32),
) -> anyhow::Result<()> {
    for &number in frames.numbers() {
        timeline.pose(graph, renderer, number)?;
        renderer.frame(graph, width, height, std::slice::from_ref(&graph.output))?;
        wait(renderer)?;
    }
    Ok(())
}

fn wait(renderer: &Renderer) -> anyhow::Result<()> {
    renderer
        .gpu()
        .device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| anyhow::anyhow!("waiting for the GPU: {e}"))?;
    Ok(())
}

/// Frame 1 step by step on this thread (after one frame to warm up): the GPU frame's
/// wall time with the copy of its image, then the CPU time this thread spends reading
/// it back to 8-bit RGB (mapping and decoding, as the frame job's reader does) and
/// encoding the PNG (as its writer does): what each stage costs a frame, told apart
/// from other load on the machine.
fn one_frame_apart(
    renderer: &mut Renderer,
    graph: &mut Graph,
    timeline: &Timeline,
    (width, height): (u32, u32),
) -> anyhow::Result<FrameSteps> {
    timeline.pose(graph, renderer, 1)?;
    renderer.render(graph, width, height)?;
    let started = Instant::now();
    let pending = renderer.submit(graph, width, height)?;
    wait(renderer)?;
    let gpu = started.elapsed().as_secs_f64() * 1e3;
    let ms = |since: ThreadTime| since.elapsed().as_secs_f64() * 1e3;
    let started = ThreadTime::now();
    let (rgb, _) = pending.finish_rgb8()?;
    let read_back = ms(started);
    let started = ThreadTime::now();
    png_bytes(&rgb)?;
    Ok(FrameSteps {
        gpu,
        read_back,
        encode: ms(started),
    })
}
