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
    let mut renderer = Renderer::new(Gpu::headless()?, model)?;
    let frames = args.frames.max(1);
    let progress = ProgressBar::new(5 * (frames as u64 + 2));
    progress.set_style(
        ProgressStyle::with_template("{msg:24} {bar:40} {pos}/{len}")
            .context("progress template")?,
    );

    // (a) Unused heavy branch: a full copy of the graph that does not reach the output.
    progress.set_message("unused branch");
    renderer.set_incremental(false);
    let with_branch = with_unused_copy(&graph);
    let (plain_ms, branch_ms) = interleaved_medians(
        &mut renderer,
        [&graph, &with_branch],
        width,
        height,
        frames,
        &progress,
    )?;

    // (d) Texture memory: the pool's peak against one texture per resource.
    let frame = renderer.render(&graph, width, height)?;
    let naive = frame.stats.naive_texture_bytes;
    let pooled_peak = frame.stats.peak_texture_bytes;

    // (b) and (c): incremental frames.
    renderer.set_incremental(true);
    progress.set_message("full frames");
    let full_ms = median_frame_ms(
        &mut renderer,
        &graph,
        width,
        height,
        frames,
        &progress,
        |r, _, _| {
            r.clear_cache();
            Ok(())
        },
    )?;
    progress.set_message("late parameter change");
    let (late_node, late_param, values) = late_parameter(&graph)?;
    let late_ms = median_frame_ms(
        &mut renderer,
        &graph,
        width,
        height,
        frames,
        &progress,
        |_, g, i| {
            g.set_param(&late_node, &late_param, &values[i % 2])
                .map_err(anyhow::Error::msg)
        },
    )?;
    progress.set_message("camera change");
    let camera_ms = median_frame_ms(
        &mut renderer,
        &graph,
        width,
        height,
        frames,
        &progress,
        |_, g, i| {
            g.set_param(
                &scene_id(g)?,
                "rotate",
                if i % 2 == 0 { "0,2,0" } else { "0,3,0" },
            )
            .map_err(anyhow::Error::msg)
        },
    )?;
    progress.finish_and_clear();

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

/// Median frame time over `frames` frames after two warm-ups; `before` may edit the
/// graph or the renderer before each frame (frame index given).
fn median_frame_ms(
    renderer: &mut Renderer,
    graph: &Graph,
    width: u32,
    height: u32,
    frames: usize,
    progress: &ProgressBar,
    mut before: impl FnMut(&mut Renderer, &mut Graph, usize) -> anyhow::Result<()>,
) -> anyhow::Result<f64> {
    let mut graph = graph.clone();
    let mut times = Vec::with_capacity(frames);
    for i in 0..frames + 2 {
        before(renderer, &mut graph, i)?;
        let frame = renderer.render(&graph, width, height)?;
        if i >= 2 {
            times.push(frame.stats.frame_ms);
        }
        progress.inc(1);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// Median frame times of two graphs rendered alternately in ABBA order (so drift in
/// the machine's load and warm-up effects affect both alike), after two warm-up rounds.
fn interleaved_medians(
    renderer: &mut Renderer,
    graphs: [&Graph; 2],
    width: u32,
    height: u32,
    frames: usize,
    progress: &ProgressBar,
) -> anyhow::Result<(f64, f64)> {
    let mut times = [Vec::new(), Vec::new()];
    for i in 0..frames + 2 {
        // ABBA order: whichever goes first in a round pays for waking the device.
        let order = if i % 2 == 0 { [0, 1] } else { [1, 0] };
        for g in order {
            let frame = renderer.render(graphs[g], width, height)?;
            if i >= 2 {
                times[g].push(frame.stats.frame_ms);
            }
        }
        progress.inc(2);
    }
    let median = |t: &mut Vec<f64>| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    Ok((median(&mut times[0]), median(&mut times[1])))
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

/// The output node and one of its float parameters, with two values to alternate.
fn late_parameter(graph: &Graph) -> anyhow::Result<(String, String, [String; 2])> {
    let node = &graph.nodes[&graph.output.node];
    for p in node.spec.params {
        if let ParamType::Float { min, max, .. } = p.ty {
            let a = min + (max - min) * 0.25;
            let b = min + (max - min) * 0.75;
            return Ok((
                node.id.clone(),
                p.name.to_string(),
                [format!("{a}"), format!("{b}")],
            ));
        }
    }
    bail!(
        "the output node \"{}\" has no float parameter to vary",
        node.id
    )
}
