//! `inkgraph bench --runtime`: measures, in one run on one scene, what the runtime saves
//! by simulating only what the output needs (issue: culling, bypass, reuse, incremental
//! frames). Frame times are medians of repeated frames; ratios are what to compare
//! across machines, absolute times only on a real GPU.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressStyle};

use inkgraph::graph::{load_file, Graph, Link, ParamType};
use inkgraph::runtime::{Gpu, Renderer};

use super::output::write_atomic;

/// Arguments of `inkgraph bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Measure the runtime's savings: unused branch, late-parameter and camera changes
    /// under incremental frames, pooled texture memory.
    #[arg(long, required = true)]
    runtime: bool,
    /// Graph to measure; default: the embedded default look.
    graph: Option<PathBuf>,
    /// Model file; default: the embedded scene.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Frame size as WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512", value_parser = super::render::parse_size)]
    size: (u32, u32),
    /// Timed frames per measurement (after 2 warm-up frames).
    #[arg(long, default_value_t = 9)]
    frames: usize,
    /// Also write the results as JSON.
    #[arg(long, value_name = "PATH")]
    json: Option<PathBuf>,
}

/// Runs the four measurements and prints a table.
pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    if !args.runtime {
        bail!("choose a benchmark: --runtime");
    }
    let graph = match &args.graph {
        Some(path) => load_file(path, inkgraph::nodes::registry())?,
        None => inkgraph::defaults::graph()?,
    };
    let model = match &args.model {
        Some(path) => inkgraph::scene::load_model(path)?,
        None => inkgraph::defaults::model(),
    };
    let (width, height) = args.size;
    let frames = args.frames.max(1);
    let progress = ProgressBar::new(2 * (frames as u64 + 2));
    progress.set_style(
        ProgressStyle::with_template("{msg:24} {bar:40} {pos}/{len}")
            .context("progress template")?,
    );
    let mut bench = Bench {
        renderer: Renderer::new(Gpu::headless()?, model)?,
        frames,
        progress,
    };

    // (a) Unused heavy branch: a full copy of the graph that does not reach the output.
    bench.progress.set_message("unused branch");
    bench.renderer.set_incremental(false);
    let with_branch = with_unused_copy(&graph);
    let [plain_ms, branch_ms] = bench.interleaved(|renderer, which| {
        let g = if which == 0 { &graph } else { &with_branch };
        Ok(renderer.render(g, width, height)?.stats.frame_ms)
    })?;

    // (d) Texture memory: the pool's peak against a fresh texture for every use.
    let frame = bench.renderer.render(&graph, width, height)?;
    let naive = frame.stats.naive_texture_bytes;
    let pooled_peak = frame.stats.peak_texture_bytes;

    // (b) and (c), incremental frames: a full frame (nothing kept), and a frame after one
    // change from a warm cache of the unchanged graph.
    bench.progress.set_message("incremental frames");
    bench.renderer.set_incremental(true);
    let (late_node, late_param, late_value) = late_parameter(&graph)?;
    let scene = scene_id(&graph)?;
    let mut late_graph = graph.clone();
    late_graph
        .set_param(&late_node, &late_param, &late_value)
        .map_err(anyhow::Error::msg)?;
    let mut camera_graph = graph.clone();
    camera_graph
        .set_param(&scene, "rotate", "0,3,0")
        .map_err(anyhow::Error::msg)?;
    let [full_ms, late_ms, camera_ms] = bench.interleaved(|renderer, which| {
        if which == 0 {
            renderer.clear_cache();
            return Ok(renderer.render(&graph, width, height)?.stats.frame_ms);
        }
        renderer.render(&graph, width, height)?;
        let changed = if which == 1 {
            &late_graph
        } else {
            &camera_graph
        };
        Ok(renderer.render(changed, width, height)?.stats.frame_ms)
    })?;
    bench.progress.finish_and_clear();
    let renderer = bench.renderer;

    let gpu = renderer.gpu().describe();
    println!("runtime benchmark on {gpu}, {width}x{height}, median of {frames} frames");
    println!(
        "(a) unused heavy branch: {branch_ms:8.2} ms vs {plain_ms:8.2} ms without it: ratio {:.3}",
        branch_ms / plain_ms
    );
    println!("(b) late parameter ({late_node}.{late_param}) change: {late_ms:8.2} ms vs full frame {full_ms:8.2} ms: ratio {:.3}", late_ms / full_ms);
    println!(
        "(c) camera change:       {camera_ms:8.2} ms vs full frame {full_ms:8.2} ms: ratio {:.3}",
        camera_ms / full_ms
    );
    println!(
        "(d) texture memory: pool peak {:.2} MiB vs {:.2} MiB without aliasing: ratio {:.3}",
        pooled_peak as f64 / 1048576.0,
        naive as f64 / 1048576.0,
        pooled_peak as f64 / naive as f64
    );
    if let Some(path) = &args.json {
        let json = serde_json::json!({
            "adapter": gpu, "size": [width, height], "frames": frames,
            "unused_branch": {"with_ms": branch_ms, "without_ms": plain_ms, "ratio": branch_ms / plain_ms},
            "late_parameter": {"node": late_node, "param": late_param, "ms": late_ms, "full_ms": full_ms, "ratio": late_ms / full_ms},
            "camera_change": {"ms": camera_ms, "full_ms": full_ms, "ratio": camera_ms / full_ms},
            "texture_memory": {"pool_peak_bytes": pooled_peak, "naive_bytes": naive, "ratio": pooled_peak as f64 / naive as f64},
        });
        write_atomic(path, serde_json::to_string_pretty(&json)?.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The renderer and the settings every measurement shares.
struct Bench {
    renderer: Renderer,
    frames: usize,
    progress: ProgressBar,
}

impl Bench {
    /// Median times of `N` scenarios measured in rotating order each round (so drift in
    /// the machine's load and warm-up effects touch all alike), after two warm-up rounds.
    /// `measure(renderer, scenario)` returns one timed frame's milliseconds.
    fn interleaved<const N: usize>(
        &mut self,
        mut measure: impl FnMut(&mut Renderer, usize) -> anyhow::Result<f64>,
    ) -> anyhow::Result<[f64; N]> {
        let mut times: [Vec<f64>; N] = std::array::from_fn(|_| Vec::with_capacity(self.frames));
        for round in 0..self.frames + 2 {
            for k in 0..N {
                let which = (k + round) % N;
                let ms = measure(&mut self.renderer, which)?;
                if round >= 2 {
                    times[which].push(ms);
                }
            }
            self.progress.inc(1);
        }
        Ok(times.map(|mut t| {
            t.sort_by(f64::total_cmp);
            t[t.len() / 2]
        }))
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
    for link in &graph.links {
        let mut copy: Link = link.clone();
        copy.from.node = format!("{}_unused", link.from.node);
        copy.to.node = format!("{}_unused", link.to.node);
        out.links.push(copy);
    }
    out
}

fn scene_id(graph: &Graph) -> anyhow::Result<String> {
    graph
        .nodes
        .values()
        .find(|n| n.spec.kind == "scene")
        .map(|n| n.id.clone())
        .context("the graph has no scene node")
}

/// The output node and one of its float parameters, with a value other than its own.
fn late_parameter(graph: &Graph) -> anyhow::Result<(String, String, String)> {
    let node = &graph.nodes[&graph.output.node];
    for p in node.spec.params {
        if let ParamType::Float { min, max, .. } = p.ty {
            let current = node.params.f32(p.name);
            let other = if current > (min + max) * 0.5 {
                min + (max - min) * 0.25
            } else {
                min + (max - min) * 0.75
            };
            return Ok((node.id.clone(), p.name.to_string(), format!("{other}")));
        }
    }
    bail!(
        "the output node \"{}\" has no float parameter to vary",
        node.id
    )
}
