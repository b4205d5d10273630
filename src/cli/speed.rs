//! `inkgraph bench --speed`: what a frame of each look costs, in units that mean the same
//! on lavapipe and on a GPU.
//!
//! Every round times, in rotating order, one trivial full-screen pass (read one RGBA16F
//! texture, write one, at the frame size) and one frame of every graph, with `--no-fuse`'s
//! one pass per node and fused (pointwise chains as one generated pass), side by side. A
//! frame is timed to GPU completion (the bench waits for the queue, as the peer's
//! `gl.finish()`) without GPU timestamp queries, as the peer's frames are; the same frame
//! is then rendered again with them, for each pass's GPU time. Reading the image back is
//! timed apart. Frames are reported as
//! multiples of the trivial pass: a look that costs "6 trivial passes" costs that on any
//! adapter. The three.js peer (`../shared/peers/threejs`) runs after, in the same process
//! run, where Chromium and its `node_modules` are installed; otherwise the report says
//! why it was not measured.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use anyhow::{bail, Context};
use cpu_time::ProcessTime;

use inkgraph::graph::{load_file, Graph};
use inkgraph::nodes::registry;
use inkgraph::runtime::{
    draw_fullscreen_triangle, texel_bytes, FrameStats, Gpu, Renderer, StepState,
};

use super::output::write_atomic;

mod hatching;

/// What `bench --speed` was asked for.
pub struct SpeedArgs {
    pub graphs: Vec<PathBuf>,
    pub model: Option<PathBuf>,
    pub size: (u32, u32),
    pub frames: usize,
    pub json: Option<PathBuf>,
    pub peer: PathBuf,
    pub no_fuse: bool,
}

/// One timed frame (or trivial pass) on both clocks.
#[derive(Clone, Copy, Default)]
struct Sample {
    wall_ms: f64,
    cpu_ms: f64,
    readback_wall_ms: f64,
    readback_cpu_ms: f64,
}

/// Median and 90th percentile of a series (not empty).
pub(crate) fn quantiles(mut values: Vec<f64>) -> (f64, f64) {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    let p90 = ((n as f64 * 0.9).ceil() as usize).clamp(1, n) - 1;
    (values[n / 2], values[p90])
}

/// A graph measured in one mode.
struct Case {
    name: String,
    graph: Graph,
    fuse: bool,
    samples: Vec<Sample>,
    passes: u32,
    bytes_per_pixel: u64,
    /// Per node (or fused group, named by its members), GPU time of each timed frame.
    node_gpu_ms: Vec<(String, Vec<f64>)>,
}

/// Measures every graph in both modes against the trivial pass, prints the table and
/// the peer's results, and writes the JSON report when asked.
pub fn run(args: SpeedArgs) -> anyhow::Result<ExitCode> {
    let paths = if args.graphs.is_empty() {
        presets()?
    } else {
        args.graphs.clone()
    };
    let model = match &args.model {
        Some(path) => inkgraph::scene::load_model(path)?,
        None => inkgraph::defaults::model(),
    };
    let (width, height) = args.size;
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(gpu, model, registry())?;
    renderer.set_incremental(false);
    let trivial = TrivialPass::new(renderer.gpu(), width, height);

    let mut cases = cases(&paths, &args)?;
    let trivial = time_rounds(&mut renderer, &trivial, &mut cases, &args)?;
    let adapter = renderer.gpu().describe();
    println!(
        "speed benchmark on {adapter}, {width}x{height}, {} rounds; frames to GPU completion, readback apart",
        args.frames
    );
    println!(
        "trivial full-screen pass (RGBA16F -> RGBA16F): median {:.2} ms wall ({:.2} ms cpu), p90 {:.2} ms",
        trivial.wall, trivial.cpu, trivial.wall_p90
    );
    let rows = print_cases(&cases, &trivial);
    let tam_generation = hatching::generation(&cases)?;
    let tam_against_hatch = hatching::against_hatch(&cases, &trivial);
    let peer = measure_peer(&args);
    print_peer(&peer, &cases, &trivial);

    if let Some(path) = &args.json {
        let peer_json = match &peer {
            Ok(results) => serde_json::json!({"measured": true, "results": results}),
            Err(why) => serde_json::json!({"measured": false, "reason": why.to_string()}),
        };
        let json = serde_json::json!({
            "adapter": adapter, "size": [width, height], "rounds": args.frames,
            "trivial_pass_ms": {"wall_median": trivial.wall, "wall_p90": trivial.wall_p90, "cpu_median": trivial.cpu},
            "graphs": rows,
            "tam_generation": tam_generation, "tam_hatch_against_hatch": tam_against_hatch,
            "peer": peer_json,
        });
        write_atomic(path, serde_json::to_string_pretty(&json)?.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// One case per graph and mode: one pass per node, then fused (unless `--no-fuse`),
/// named by the graph's file stem.
fn cases(paths: &[PathBuf], args: &SpeedArgs) -> anyhow::Result<Vec<Case>> {
    let mut cases = Vec::new();
    for path in paths {
        let graph = load_file(path, registry())?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string());
        for fuse in [false, true].into_iter().filter(|f| !*f || !args.no_fuse) {
            cases.push(Case {
                name: name.clone(),
                graph: graph.clone(),
                fuse,
                samples: Vec::with_capacity(args.frames),
                passes: 0,
                bytes_per_pixel: 0,
                node_gpu_ms: Vec::new(),
            });
        }
    }
    Ok(cases)
}

/// The trivial pass's medians: what frames are reported as multiples of.
struct TrivialTimes {
    wall: f64,
    wall_p90: f64,
    cpu: f64,
}

/// Times the trivial pass and every case once a round, in rotating order, for two
/// warm-up rounds and `args.frames` recorded ones; returns the trivial pass's times.
fn time_rounds(
    renderer: &mut Renderer,
    trivial: &TrivialPass,
    cases: &mut [Case],
    args: &SpeedArgs,
) -> anyhow::Result<TrivialTimes> {
    let mut trivial_samples = Vec::with_capacity(args.frames);
    let slots = cases.len() + 1;
    for round in 0..args.frames + 2 {
        for k in 0..slots {
            let which = (k + round) % slots;
            if which == cases.len() {
                let sample = trivial.time(renderer.gpu());
                if round >= 2 {
                    trivial_samples.push(sample);
                }
                continue;
            }
            let case = &mut cases[which];
            renderer.set_fuse(case.fuse);
            // Timed as the peer's frames are, without timestamp queries (on lavapipe
            // they cost a frame up to a tenth); each pass's GPU time comes from the
            // same frame profiled right after.
            renderer.set_profile(false);
            let (sample, stats) = time_frame(renderer, &case.graph, args.size)?;
            renderer.set_profile(true);
            let (_, profiled) = time_frame(renderer, &case.graph, args.size)?;
            case.passes = stats.passes;
            case.bytes_per_pixel = bytes_written_per_pixel(&stats);
            if round >= 2 {
                case.samples.push(sample);
                record_node_times(&mut case.node_gpu_ms, &profiled);
            }
        }
    }
    let (wall, wall_p90) = quantiles(trivial_samples.iter().map(|s| s.wall_ms).collect());
    let (cpu, _) = quantiles(trivial_samples.iter().map(|s| s.cpu_ms).collect());
    Ok(TrivialTimes {
        wall,
        wall_p90,
        cpu,
    })
}

/// Prints the table, a row per case (with its passes' GPU medians under it), and
/// returns the rows for the JSON report.
fn print_cases(cases: &[Case], trivial: &TrivialTimes) -> Vec<serde_json::Value> {
    println!(
        "{:<16} {:>7} {:>6} {:>5} {:>10} {:>9} {:>10} {:>9} {:>9} {:>11}",
        "graph",
        "mode",
        "passes",
        "B/px",
        "wall med",
        "wall p90",
        "cpu med",
        "cpu p90",
        "x trivial",
        "readback"
    );
    let mut rows = Vec::new();
    for case in cases {
        let (wall, wall_p90) = quantiles(case.samples.iter().map(|s| s.wall_ms).collect());
        let (cpu, cpu_p90) = quantiles(case.samples.iter().map(|s| s.cpu_ms).collect());
        let (readback, _) = quantiles(case.samples.iter().map(|s| s.readback_wall_ms).collect());
        let (readback_cpu, _) = quantiles(case.samples.iter().map(|s| s.readback_cpu_ms).collect());
        let mode = if case.fuse { "fused" } else { "no-fuse" };
        println!(
            "{:<16} {:>7} {:>6} {:>5} {:>7.2} ms {:>6.2} ms {:>7.2} ms {:>6.2} ms {:>9.2} {:>8.2} ms",
            case.name,
            mode,
            case.passes,
            case.bytes_per_pixel,
            wall,
            wall_p90,
            cpu,
            cpu_p90,
            wall / trivial.wall,
            readback
        );
        let per_node: Vec<String> = case
            .node_gpu_ms
            .iter()
            .map(|(name, times)| format!("{name} {:.2}", quantiles(times.clone()).0))
            .collect();
        if !per_node.is_empty() {
            println!("    gpu ms (median): {}", per_node.join(", "));
        }
        rows.push(serde_json::json!({
            "graph": case.name, "mode": mode, "passes": case.passes,
            "bytes_written_per_pixel": case.bytes_per_pixel,
            "wall_ms": {"median": wall, "p90": wall_p90},
            "cpu_ms": {"median": cpu, "p90": cpu_p90},
            "trivial_passes": {"wall": wall / trivial.wall, "cpu": cpu / trivial.cpu},
            "readback_ms": {"wall_median": readback, "cpu_median": readback_cpu},
            "gpu_ms_median": case.node_gpu_ms.iter()
                .map(|(name, times)| (name.clone(), serde_json::json!(quantiles(times.clone()).0)))
                .collect::<serde_json::Map<_, _>>(),
        }));
    }
    rows
}

/// Prints the three.js peer's frames (also as trivial passes) and each fused case
/// against them, or why the peer was not measured.
fn print_peer(
    peer: &Result<Vec<serde_json::Value>, String>,
    cases: &[Case],
    trivial: &TrivialTimes,
) {
    let results = match peer {
        Ok(results) => results,
        Err(why) => {
            println!("three.js peer: not measured ({why})");
            return;
        }
    };
    for r in results {
        let median = r["median_ms"].as_f64().unwrap_or(f64::NAN);
        println!(
            "three.js {:<8} median {median:.2} ms, p90 {:.2} ms ({:.2} trivial passes)",
            r["mode"].as_str().unwrap_or("?"),
            r["p90_ms"].as_f64().unwrap_or(f64::NAN),
            median / trivial.wall
        );
    }
    let toon = peer_median(results, "toon");
    let outline = peer_median(results, "outline");
    for case in cases.iter().filter(|c| c.fuse) {
        let (wall, _) = quantiles(case.samples.iter().map(|s| s.wall_ms).collect());
        println!(
            "{:<16} fused / three.js toon {:.2}, / toon + outline {:.2}",
            case.name,
            wall / toon,
            wall / outline
        );
    }
}

/// Every `graphs/*.ron` under the current directory, by name.
fn presets() -> anyhow::Result<Vec<PathBuf>> {
    let dir = Path::new("graphs");
    let entries = std::fs::read_dir(dir).with_context(|| {
        "bench --speed measures every preset in graphs/ by default, and there is no graphs/ \
         folder here: run it in the repository or name the graphs"
            .to_string()
    })?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        bail!("graphs/ holds no .ron file to measure");
    }
    Ok(paths)
}

/// One frame to GPU completion, then its readback, each on both clocks.
fn time_frame(
    renderer: &mut Renderer,
    graph: &Graph,
    (width, height): (u32, u32),
) -> anyhow::Result<(Sample, FrameStats)> {
    let (wall, cpu) = (Instant::now(), ProcessTime::now());
    let frame = renderer.frame(graph, width, height, std::slice::from_ref(&graph.output))?;
    // A profiled frame waits for its timestamps; this covers the rest, or all.
    let _ = renderer
        .gpu()
        .device
        .poll(wgpu::PollType::wait_indefinitely());
    let mut sample = Sample {
        wall_ms: wall.elapsed().as_secs_f64() * 1e3,
        cpu_ms: cpu.elapsed().as_secs_f64() * 1e3,
        ..Sample::default()
    };
    let (wall, cpu) = (Instant::now(), ProcessTime::now());
    renderer.read_back(&frame.outputs[0])?;
    sample.readback_wall_ms = wall.elapsed().as_secs_f64() * 1e3;
    sample.readback_cpu_ms = cpu.elapsed().as_secs_f64() * 1e3;
    Ok((sample, frame.stats))
}

/// Appends each pass's GPU time of `stats` to `times`: a node that ran, or a fused group
/// under its members' ids joined by `+` (its time counted once).
fn record_node_times(times: &mut Vec<(String, Vec<f64>)>, stats: &FrameStats) {
    let mut seen_groups = Vec::new();
    for node in stats.nodes.iter() {
        let Some(gpu_ms) = node.gpu_ms else { continue };
        let name = match node.group {
            Some(g) if seen_groups.contains(&g) => continue,
            Some(g) => {
                seen_groups.push(g);
                stats
                    .nodes
                    .iter()
                    .filter(|n| n.group == Some(g))
                    .map(|n| n.id.as_str())
                    .collect::<Vec<_>>()
                    .join("+")
            }
            None if node.state == StepState::Ran => node.id.clone(),
            None => continue,
        };
        match times.iter_mut().find(|(n, _)| *n == name) {
            Some((_, series)) => series.push(gpu_ms),
            None => times.push((name, vec![gpu_ms])),
        }
    }
}

/// Bytes the frame's passes write to node outputs per pixel (scratch targets such as
/// depth attachments and ping-pong buffers not counted).
fn bytes_written_per_pixel(stats: &FrameStats) -> u64 {
    stats
        .nodes
        .iter()
        .filter(|n| matches!(n.state, StepState::Ran | StepState::Fused))
        .filter_map(|n| Some((registry().implementation(&n.kind)?.spec(), &n.outputs)))
        .flat_map(|(spec, outputs)| outputs.iter().filter_map(|o| spec.output(o)))
        .map(|socket| texel_bytes(socket.ty))
        .sum()
}

/// The unit of the report: one full-screen triangle that loads one RGBA16F texel and
/// stores it into another texture of the frame's size.
struct TrivialPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    target: wgpu::TextureView,
}

const TRIVIAL_WGSL: &str = r#"
@group(0) @binding(0) var source: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(source, vec2<i32>(floor(p.xy)), 0);
}
"#;

impl TrivialPass {
    fn new(gpu: &Gpu, width: u32, height: u32) -> Self {
        let device = &gpu.device;
        let texture = |label| {
            device
                .create_texture(&inkgraph::runtime::texture_2d(
                    label,
                    (width, height),
                    wgpu::TextureFormat::Rgba16Float,
                    wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::RENDER_ATTACHMENT,
                ))
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let (source, target) = (
            texture("bench.trivial.source"),
            texture("bench.trivial.target"),
        );
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("bench.trivial"),
            source: wgpu::ShaderSource::Wgsl(TRIVIAL_WGSL.into()),
        });
        let pipeline = inkgraph::runtime::fullscreen_render_pipeline(
            device,
            "bench.trivial",
            None,
            (&module, "fs_main"),
            &[Some(wgpu::TextureFormat::Rgba16Float)],
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("bench.trivial"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&source),
            }],
        });
        TrivialPass {
            pipeline,
            bind_group,
            target,
        }
    }

    /// Encodes, submits and waits for one pass.
    fn time(&self, gpu: &Gpu) -> Sample {
        let (wall, cpu) = (Instant::now(), ProcessTime::now());
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("bench.trivial"),
            });
        draw_fullscreen_triangle(
            &mut encoder,
            "bench.trivial",
            (&self.target, wgpu::Color::TRANSPARENT),
            &self.pipeline,
            &[&self.bind_group],
        );
        gpu.queue.submit([encoder.finish()]);
        let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
        Sample {
            wall_ms: wall.elapsed().as_secs_f64() * 1e3,
            cpu_ms: cpu.elapsed().as_secs_f64() * 1e3,
            ..Sample::default()
        }
    }
}

/// The peer's `PEER_RESULT` records for toon and toon + outline on the same model and
/// size, or why it could not run.
fn measure_peer(args: &SpeedArgs) -> Result<Vec<serde_json::Value>, String> {
    let (width, height) = args.size;
    if width != height {
        return Err(format!(
            "the peer renders square frames; --size is {width}x{height}"
        ));
    }
    let Some(model) = &args.model else {
        return Err("no --model file (the peer loads the same .glb)".to_string());
    };
    let model = std::fs::canonicalize(model).map_err(|e| format!("{}: {e}", model.display()))?;
    if !args.peer.join("run.mjs").is_file() {
        return Err(format!("no peer at {}", args.peer.display()));
    }
    if !args.peer.join("node_modules").is_dir() {
        return Err(format!(
            "{} has no node_modules: run `npm install` there",
            args.peer.display()
        ));
    }
    if !Path::new("/usr/bin/chromium").is_file() {
        return Err("no /usr/bin/chromium: `apt-get install -y chromium`".to_string());
    }
    let out = tempfile::tempdir().map_err(|e| e.to_string())?;
    let output = Command::new("node")
        .current_dir(&args.peer)
        .args(["run.mjs", "--models"])
        .arg(&model)
        .args(["--modes", "toon,outline", "--sizes", &width.to_string()])
        .args([
            "--frames",
            &args.frames.max(5).to_string(),
            "--gl",
            "angle",
            "--out",
        ])
        .arg(out.path())
        .output()
        .map_err(|e| format!("running node: {e}"))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let mut results: Vec<serde_json::Value> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("PEER_RESULT "))
        .filter_map(|j| serde_json::from_str(j).ok())
        .collect();
    // The image lies in a folder deleted below, and Chromium's console is noise here.
    for r in results.iter_mut().filter_map(|r| r.as_object_mut()) {
        r.remove("png");
        r.remove("console");
    }
    if results.is_empty() || results.iter().any(|r| r["ok"] != serde_json::json!(true)) {
        let err = String::from_utf8_lossy(&output.stderr);
        return Err(format!(
            "the peer failed: {} {}",
            results
                .iter()
                .filter_map(|r| r["error"].as_str())
                .collect::<Vec<_>>()
                .join("; "),
            err.lines().last().unwrap_or("")
        ));
    }
    Ok(results)
}

fn peer_median(results: &[serde_json::Value], mode: &str) -> f64 {
    results
        .iter()
        .find(|r| r["mode"] == mode)
        .and_then(|r| r["median_ms"].as_f64())
        .unwrap_or(f64::NAN)
}
