//! `inkgraph bench --runtime`: measures, in one run on one scene, what the runtime saves
//! by simulating only what the output needs: an unused branch, incremental frames after
//! a late parameter or a camera change, and pooled texture memory.
//!
//! Scenarios are measured in rotating order each round, so drift in the machine's load
//! touches all alike. Each frame is timed twice: wall time, and the CPU time of this
//! process (all threads). On a software adapter (lavapipe) the GPU *is* this process's
//! CPU, and CPU time ignores the time a virtual machine's vCPU is stolen, which makes
//! single wall-clock frames spike to 2x; ratios then come from CPU time. On a real GPU
//! they come from wall time. Ratios are what to compare across machines.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use cpu_time::ProcessTime;
use indicatif::{ProgressBar, ProgressStyle};

use inkgraph::graph::{load_file, Graph, Link, ParamType};
use inkgraph::runtime::{Gpu, Renderer};
use inkgraph::scene::Model;

use super::output::write_atomic;

/// Arguments of `inkgraph bench`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("benchmark").required(true).args(["runtime", "speed", "accuracy", "preview", "throughput", "window"])))]
pub struct BenchArgs {
    /// Measure the runtime's savings: unused branch, late-parameter and camera changes
    /// under incremental frames, pooled texture memory.
    #[arg(long)]
    runtime: bool,
    /// Measure frame cost per graph: median and p90 wall and CPU time to GPU completion,
    /// the readback apart, passes, bytes written per pixel, and each frame as a multiple
    /// of one trivial full-screen pass timed in the same run; the three.js peer too,
    /// where Chromium is installed.
    #[arg(long)]
    speed: bool,
    /// Measure the editor's change-to-preview time through the editor itself (its
    /// preview worker and incremental renderer, headless): a late and an early
    /// parameter against a camera change (everything re-runs), and the UI thread's
    /// frame times while a preview renders.
    #[arg(long)]
    preview: bool,
    /// Measure the editor's frame times in its real window (needs a display: Xvfb
    /// without one): the graph panned with Shift+wheel, then zoomed with the wheel,
    /// --frames frames each (default 120), every frame asked for at once; in a window
    /// of --size (default 1400x860, the editor's).
    #[arg(long)]
    window: bool,
    /// Measure `render --frames`' output: a 48-frame turntable written as PNGs, in
    /// frames a second, against its GPU frames alone (the share of wall time outside
    /// them is what the readback and PNG encoding did not hide), at 512², 1024² and
    /// 2048² (or --size).
    #[arg(long)]
    throughput: bool,
    /// Graphs to measure. --runtime: one, default the embedded default look; --speed:
    /// any number, default every preset in graphs/.
    graphs: Vec<PathBuf>,
    /// One full-screen pass per node instead of fused pointwise chains, covered passes
    /// and outlines cut to the model's rectangle (--speed: measure only that; by
    /// default it measures both, side by side).
    #[arg(long)]
    no_fuse: bool,
    /// --speed: the three.js peer's folder (its README says how to set it up).
    #[arg(long, value_name = "DIR", default_value = "../shared/peers/threejs")]
    peer: PathBuf,
    /// `--accuracy` and its flags (src/cli/accuracy.rs).
    #[command(flatten)]
    accuracy: super::accuracy::AccuracyArgs,
    /// Model file; default: the embedded scene.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Frame size as WIDTHxHEIGHT (default 512x512; --accuracy: 256x256, --quick 128x128).
    #[arg(long, value_parser = super::render::parse::parse_size)]
    size: Option<(u32, u32)>,
    /// Timed rounds (after 2 warm-up rounds); each round times every scenario once
    /// (default 21; --throughput: 3, each a whole turntable).
    #[arg(long, value_parser = parse_rounds)]
    frames: Option<usize>,
    /// Also write the results as JSON.
    #[arg(long, value_name = "PATH")]
    json: Option<PathBuf>,
}

impl BenchArgs {
    /// What `--speed` uses of the arguments.
    fn speed_args(self) -> super::speed::SpeedArgs {
        super::speed::SpeedArgs {
            graphs: self.graphs,
            model: self.model,
            size: self.size.unwrap_or((512, 512)),
            frames: self.frames.unwrap_or(ROUNDS),
            json: self.json,
            peer: self.peer,
            no_fuse: self.no_fuse,
        }
    }
}

/// Timed rounds where `--frames` does not say.
const ROUNDS: usize = 21;

/// `--frames`: a whole number of at least 1 (0 rounds measure nothing; it used to run
/// one round silently).
fn parse_rounds(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(0) => Err("at least 1 timed round is needed, got 0".to_string()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!(
            "\"{text}\" is not a whole number of rounds, e.g. 21"
        )),
    }
}

/// One timed frame.
#[derive(Clone, Copy)]
struct Sample {
    wall_ms: f64,
    cpu_ms: f64,
    passes: u32,
}

/// Renders one frame and times it on both clocks.
fn timed(
    renderer: &mut Renderer,
    graph: &Graph,
    (width, height): (u32, u32),
) -> anyhow::Result<Sample> {
    let cpu = ProcessTime::now();
    let frame = renderer.render(graph, width, height)?;
    Ok(Sample {
        wall_ms: frame.stats.frame_ms,
        cpu_ms: cpu.elapsed().as_secs_f64() * 1e3,
        passes: frame.stats.passes,
    })
}

/// Runs the benchmark asked for: `--accuracy`, `--speed` and `--preview` in their own
/// modules, `--runtime` here ([`run_runtime`]).
pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    if args.accuracy.accuracy {
        let (graph, model) = graph_and_model(&args)?;
        return super::accuracy::run(&args.accuracy, &graph, model, args.size);
    }
    if let Some(path) = &args.json {
        super::output::check_writable(path)?;
    }
    if args.speed {
        return super::speed::run(args.speed_args());
    }
    if args.throughput {
        let (graph, model) = graph_and_model(&args)?;
        let renderer = Renderer::new(Gpu::headless()?, model, inkgraph::nodes::registry())?;
        let sizes = match args.size {
            Some(size) => vec![size],
            None => vec![(512, 512), (1024, 1024), (2048, 2048)],
        };
        return super::render::throughput::run(super::render::throughput::ThroughputArgs {
            graph,
            renderer,
            sizes,
            rounds: args.frames.unwrap_or(3),
            json: args.json,
        });
    }
    if args.preview {
        #[cfg(feature = "editor")]
        return super::preview_bench::run(super::preview_bench::PreviewBenchArgs {
            graph: args.graphs.first().cloned(),
            model: args.model,
            size: args.size.unwrap_or((384, 384)).0,
            rounds: args.frames.unwrap_or(ROUNDS),
            json: args.json,
        });
        #[cfg(not(feature = "editor"))]
        bail!("bench --preview measures the editor: build with the `editor` feature");
    }
    if args.window {
        #[cfg(feature = "editor")]
        return super::window_bench::run(super::window_bench::WindowBenchArgs {
            graph: args.graphs.first().cloned(),
            model: args.model,
            size: args.size.unwrap_or({
                let [width, height] = inkgraph::editor::app::WINDOW_SIZE;
                (width as u32, height as u32)
            }),
            frames: args.frames.unwrap_or(120),
            json: args.json,
        });
        #[cfg(not(feature = "editor"))]
        bail!("bench --window measures the editor: build with the `editor` feature");
    }
    run_runtime(args)
}

/// The first graph given (default: the embedded look) and the model (default: the
/// embedded scene), loaded with the graph's load options.
fn graph_and_model(args: &BenchArgs) -> anyhow::Result<(Graph, Model)> {
    let graph = match args.graphs.first() {
        Some(path) => load_file(path, inkgraph::nodes::registry())?,
        None => inkgraph::defaults::graph()?,
    };
    let model = match &args.model {
        Some(path) => {
            inkgraph::scene::load_model_with(path, &inkgraph::nodes::load_options(&graph))?
        }
        None => inkgraph::defaults::model(),
    };
    Ok((graph, model))
}

/// `--runtime`: the four measurements on one graph, printed as a table (and written as
/// JSON when asked).
fn run_runtime(args: BenchArgs) -> anyhow::Result<ExitCode> {
    if args.graphs.len() > 1 {
        bail!(
            "bench --runtime measures one graph; {} were given",
            args.graphs.len()
        );
    }
    let (graph, model) = graph_and_model(&args)?;
    let size = args.size.unwrap_or((512, 512));
    let rounds = args.frames.unwrap_or(ROUNDS);
    let gpu = Gpu::headless()?;
    let cpu_clock = gpu.info.device_type == wgpu::DeviceType::Cpu;
    let progress = ProgressBar::new(2 * (rounds as u64 + 2));
    progress.set_style(
        ProgressStyle::with_template("{msg:24} {bar:40} {pos}/{len}")
            .context("progress template")?,
    );
    let mut bench = Bench {
        renderer: Renderer::new(gpu, model, inkgraph::nodes::registry())?,
        rounds,
        progress,
    };
    bench.renderer.set_fuse(!args.no_fuse);

    let unused = bench.unused_branch(&graph, size)?;
    // (d) Texture memory: the pool's peak against a fresh texture for every use.
    let stats = bench.renderer.render(&graph, size.0, size.1)?.stats;
    let (pooled_peak, naive) = (stats.peak_texture_bytes, stats.naive_texture_bytes);
    let (late, incremental) = bench.incremental_frames(&graph, size)?;
    bench.progress.finish_and_clear();

    let results = RuntimeResults {
        adapter: bench.renderer.gpu().describe(),
        size,
        rounds,
        cpu_clock,
        unused,
        late,
        incremental,
        pooled_peak,
        naive,
    };
    results.print();
    if let Some(path) = &args.json {
        write_atomic(
            path,
            serde_json::to_string_pretty(&results.json())?.as_bytes(),
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

/// What `--runtime` measured, for the table and the JSON report.
struct RuntimeResults {
    adapter: String,
    size: (u32, u32),
    rounds: usize,
    /// Whether ratios come from process CPU time (a software adapter) or wall time.
    cpu_clock: bool,
    /// (a) The graph (0) and the graph with an unused copy (1).
    unused: Rounds<2>,
    /// The node and parameter (b) changes.
    late: (String, String),
    /// A full frame (0), after the late parameter change (1), after a camera change (2).
    incremental: Rounds<3>,
    /// (d) The pool's peak texture bytes, and a fresh texture per use.
    pooled_peak: u64,
    naive: u64,
}

impl RuntimeResults {
    fn clock(&self) -> &'static str {
        if self.cpu_clock {
            "process CPU time (software adapter)"
        } else {
            "wall time"
        }
    }

    /// (a)'s ratio, (b)'s, (c)'s and (d)'s.
    fn ratios(&self) -> [f64; 4] {
        let cpu_clock = self.cpu_clock;
        let ratio = |r: &Rounds<3>, a: usize| r.median(a, cpu_clock) / r.median(0, cpu_clock);
        let branch_ratio = self.unused.median(1, cpu_clock) / self.unused.median(0, cpu_clock);
        let (late_ratio, camera_ratio) = (ratio(&self.incremental, 1), ratio(&self.incremental, 2));
        let memory_ratio = self.pooled_peak as f64 / self.naive as f64;
        [branch_ratio, late_ratio, camera_ratio, memory_ratio]
    }

    fn print(&self) {
        let [branch_ratio, late_ratio, camera_ratio, memory_ratio] = self.ratios();
        let (unused, incremental) = (&self.unused, &self.incremental);
        let (late_node, late_param) = &self.late;
        let (size, rounds, clock) = (self.size, self.rounds, self.clock());
        println!("runtime benchmark on {}, {}x{}, {rounds} rounds; medians of wall (cpu) ms; ratios from {clock}", self.adapter, size.0, size.1);
        println!(
            "(a) unused heavy branch:  {} vs {} without it: ratio {branch_ratio:.3}, {} vs {} passes",
            unused.show(1),
            unused.show(0),
            unused.passes(1),
            unused.passes(0)
        );
        println!("(b) late parameter change ({late_node}.{late_param}): {} vs full frame {}: ratio {late_ratio:.3}", incremental.show(1), incremental.show(0));
        println!(
            "(c) camera change:        {} vs full frame {}: ratio {camera_ratio:.3}",
            incremental.show(2),
            incremental.show(0)
        );
        println!(
            "(d) texture memory: pool peak {:.2} MiB vs {:.2} MiB with a fresh texture per use: ratio {memory_ratio:.3}",
            self.pooled_peak as f64 / 1048576.0,
            self.naive as f64 / 1048576.0
        );
    }

    fn json(&self) -> serde_json::Value {
        let [branch_ratio, late_ratio, camera_ratio, memory_ratio] = self.ratios();
        let (unused, incremental) = (&self.unused, &self.incremental);
        let (late_node, late_param) = &self.late;
        let (size, rounds, clock) = (self.size, self.rounds, self.clock());
        let (pooled_peak, naive) = (self.pooled_peak, self.naive);
        serde_json::json!({
            "adapter": self.adapter, "size": [size.0, size.1], "rounds": rounds, "ratio_clock": clock,
            "unused_branch": {"with": unused.json(1), "without": unused.json(0), "ratio": branch_ratio},
            "late_parameter": {"node": late_node, "param": late_param, "changed": incremental.json(1), "full": incremental.json(0), "ratio": late_ratio},
            "camera_change": {"changed": incremental.json(2), "full": incremental.json(0), "ratio": camera_ratio},
            "texture_memory": {"pool_peak_bytes": pooled_peak, "naive_bytes": naive, "ratio": memory_ratio},
        })
    }
}

/// The renderer and the settings every measurement shares.
struct Bench {
    renderer: Renderer,
    rounds: usize,
    progress: ProgressBar,
}

impl Bench {
    /// Samples of `N` scenarios measured in rotating order each round, after two warm-up
    /// rounds. `measure(renderer, scenario)` renders and times one frame.
    fn interleaved<const N: usize>(
        &mut self,
        mut measure: impl FnMut(&mut Renderer, usize) -> anyhow::Result<Sample>,
    ) -> anyhow::Result<Rounds<N>> {
        let mut samples: [Vec<Sample>; N] =
            std::array::from_fn(|_| Vec::with_capacity(self.rounds));
        for round in 0..self.rounds + 2 {
            for k in 0..N {
                let which = (k + round) % N;
                let sample = measure(&mut self.renderer, which)?;
                if round >= 2 {
                    samples[which].push(sample);
                }
            }
            self.progress.inc(1);
        }
        Ok(Rounds { samples })
    }

    /// (a) Unused heavy branch: the graph (0) against it with a full copy of itself
    /// that does not reach the output (1), every frame simulated from scratch.
    fn unused_branch(&mut self, graph: &Graph, size: (u32, u32)) -> anyhow::Result<Rounds<2>> {
        self.progress.set_message("unused branch");
        self.renderer.set_incremental(false);
        let with_branch = with_unused_copy(graph);
        self.interleaved::<2>(|renderer, which| {
            timed(
                renderer,
                if which == 0 { graph } else { &with_branch },
                size,
            )
        })
    }

    /// (b) and (c), incremental frames: a full frame (nothing kept, 0), and a frame
    /// after one change from a warm cache of the unchanged graph: a late parameter
    /// (1, whose node and parameter are returned) and the camera (2).
    fn incremental_frames(
        &mut self,
        graph: &Graph,
        size: (u32, u32),
    ) -> anyhow::Result<((String, String), Rounds<3>)> {
        self.progress.set_message("incremental frames");
        self.renderer.set_incremental(true);
        let (late_node, late_param, late_value) = late_parameter(graph)?;
        let mut late_graph = graph.clone();
        late_graph
            .set_param(&late_node, &late_param, &late_value)
            .map_err(anyhow::Error::msg)?;
        let mut camera_graph = graph.clone();
        camera_graph
            .set_param(&scene_id(graph)?, "rotate", "0,3,0")
            .map_err(anyhow::Error::msg)?;
        let incremental = self.interleaved::<3>(|renderer, which| {
            if which == 0 {
                renderer.clear_cache();
                return timed(renderer, graph, size);
            }
            renderer.render(graph, size.0, size.1)?;
            timed(
                renderer,
                if which == 1 {
                    &late_graph
                } else {
                    &camera_graph
                },
                size,
            )
        })?;
        Ok(((late_node, late_param), incremental))
    }
}

/// Timed frames per scenario, one per round.
struct Rounds<const N: usize> {
    samples: [Vec<Sample>; N],
}

impl<const N: usize> Rounds<N> {
    /// Median frame time of scenario `k` on the CPU clock or the wall clock.
    fn median(&self, k: usize, cpu: bool) -> f64 {
        let mut values: Vec<f64> = self.samples[k]
            .iter()
            .map(|s| if cpu { s.cpu_ms } else { s.wall_ms })
            .collect();
        values.sort_by(f64::total_cmp);
        values[values.len() / 2]
    }

    /// Passes of scenario `k` (the same every round).
    fn passes(&self, k: usize) -> u32 {
        self.samples[k][0].passes
    }

    /// `wall (cpu) ms` medians for the table.
    fn show(&self, k: usize) -> String {
        format!(
            "{:6.2} ({:6.2}) ms",
            self.median(k, false),
            self.median(k, true)
        )
    }

    /// Medians of scenario `k` for the JSON report.
    fn json(&self, k: usize) -> serde_json::Value {
        serde_json::json!({"wall_ms": self.median(k, false), "cpu_ms": self.median(k, true), "passes": self.passes(k)})
    }
}

/// The graph plus a renamed copy of all its nodes and links that reaches nothing.
fn with_unused_copy(graph: &Graph) -> Graph {
    let mut out = graph.clone();
    for (id, node) in &graph.nodes {
        let mut copy = node.clone();
        copy.id = format!("{id}_unused");
        out.nodes.insert(copy.id.clone(), copy);
    }
    let copy = |link: &Link| {
        let mut copy = link.clone();
        copy.from.node = format!("{}_unused", link.from.node);
        copy.to.node = format!("{}_unused", link.to.node);
        copy
    };
    out.links.extend(graph.links.iter().map(copy));
    out.param_links.extend(graph.param_links.iter().map(copy));
    out
}

pub(crate) fn scene_id(graph: &Graph) -> anyhow::Result<String> {
    graph
        .nodes
        .values()
        .find(|n| n.spec.kind == "scene")
        .map(|n| n.id.clone())
        .context("the graph has no scene node")
}

/// The node nearest the output (the output itself, else upstream of it, breadth
/// first) with a float parameter, that parameter, and a value other than its own: the
/// antialias node at the end of every preset has none.
pub(crate) fn late_parameter(graph: &Graph) -> anyhow::Result<(String, String, String)> {
    let mut queue = std::collections::VecDeque::from([graph.output.node.as_str()]);
    let mut seen = std::collections::BTreeSet::new();
    while let Some(node) = queue.pop_front() {
        if !seen.insert(node) {
            continue;
        }
        if let Some(found) = float_parameter(graph, node) {
            return Ok(found);
        }
        queue.extend(
            graph
                .links
                .iter()
                .filter(|l| l.to.node == node)
                .map(|l| l.from.node.as_str()),
        );
    }
    anyhow::bail!(
        "no node upstream of the output \"{}\" has a float parameter to vary",
        graph.output.node
    )
}

/// A node the scene feeds directly, the one farthest from the output (a change there
/// re-runs most of the graph but not the scene), and one of its float parameters
/// (`bench --preview`'s edit, an editor benchmark).
#[cfg(feature = "editor")]
pub(crate) fn early_parameter(graph: &Graph) -> anyhow::Result<(String, String, String)> {
    let scene = scene_id(graph)?;
    fn hops(graph: &Graph, node: &str, output: &str) -> Option<usize> {
        if node == output {
            return Some(0);
        }
        let next = graph.links.iter().filter(|l| l.from.node == node);
        next.filter_map(|l| hops(graph, &l.to.node, output))
            .max()
            .map(|h| h + 1)
    }
    let mut fed: Vec<(usize, &str)> = graph
        .links
        .iter()
        .filter(|l| l.from.node == scene)
        .filter_map(|l| {
            Some((
                hops(graph, &l.to.node, &graph.output.node)?,
                l.to.node.as_str(),
            ))
        })
        .collect();
    fed.sort();
    fed.dedup();
    fed.iter()
        .rev()
        .find_map(|(_, node)| float_parameter(graph, node))
        .context("no node fed by the scene has a float parameter to vary")
}

/// The first float parameter of `node` and a value other than its own.
fn float_parameter(graph: &Graph, node: &str) -> Option<(String, String, String)> {
    let node = graph.nodes.get(node)?;
    node.spec.params.iter().find_map(|p| match p.ty {
        ParamType::Float { min, max, .. } => {
            let current = node.params.f32(p.name);
            let other = if current > (min + max) * 0.5 {
                min + (max - min) * 0.25
            } else {
                min + (max - min) * 0.75
            };
            Some((node.id.clone(), p.name.to_string(), format!("{other}")))
        }
        _ => None,
    })
}
