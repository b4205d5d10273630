//! `inkgraph bench --window`: the editor's frame times in its real window while a
//! graph pans and zooms (`editor::window_bench` drives it), printed as a table and
//! written as JSON when asked. It needs a display (Xvfb on a machine without one).

use std::path::PathBuf;
use std::process::ExitCode;

use inkgraph::editor::app::run_benchmark;

use super::output::write_atomic;

/// What `bench --window` uses of the bench arguments.
pub struct WindowBenchArgs {
    /// The graph file; `None` = the embedded default look.
    pub graph: Option<PathBuf>,
    /// The model file; `None` = the embedded scene.
    pub model: Option<PathBuf>,
    /// The window's inner size, in points.
    pub size: (u32, u32),
    /// Timed frames a gesture.
    pub frames: usize,
    /// Where to write JSON.
    pub json: Option<PathBuf>,
}

/// Opens the window, drives it, and reports.
pub fn run(args: WindowBenchArgs) -> anyhow::Result<ExitCode> {
    let (_scratch, options) =
        super::preview_bench::bench_editor(&args.json, &args.graph, &args.model)?;
    let (width, height) = args.size;
    let report = run_benchmark(options, [width as f32, height as f32], args.frames)?;
    if report.gestures.len() < 2
        || report
            .gestures
            .iter()
            .any(|g| g.intervals_ms.is_empty() || g.cpu_ms.is_empty())
    {
        anyhow::bail!("the window closed before its gestures were done");
    }
    let graph = args
        .graph
        .as_ref()
        .map_or("the default look".to_string(), |p| p.display().to_string());
    println!(
        "editor window {width}x{height}, {graph}, {}: {} frames a gesture, each asked for at once (medians)",
        report.adapter, args.frames
    );
    println!(
        "{:<8} {:>14} {:>16} {:>10} {:>10} {:>14} {:>14}",
        "gesture", "frame", "frames a second", "p90", "max", "UI CPU", "process CPU"
    );
    let mut json = Vec::new();
    for g in &report.gestures {
        let (median, p90) = super::speed::quantiles(g.intervals_ms.clone());
        let max = g.intervals_ms.iter().copied().fold(0.0, f64::max);
        let cpu = super::speed::quantiles(g.cpu_ms.clone()).0;
        let process = super::speed::quantiles(g.process_cpu_ms.clone()).0;
        println!(
            "{:<8} {:>11.1} ms {:>16.1} {:>7.1} ms {:>7.1} ms {:>11.1} ms {:>11.1} ms",
            g.gesture,
            median,
            1e3 / median,
            p90,
            max,
            cpu,
            process
        );
        json.push(serde_json::json!({
            "gesture": g.gesture, "frame_median_ms": median, "fps": 1e3 / median,
            "frame_p90_ms": p90, "frame_max_ms": max, "ui_cpu_median_ms": cpu, "process_cpu_median_ms": process,
            "frames": g.intervals_ms.len(),
        }));
    }
    if let Some(path) = &args.json {
        let doc = serde_json::json!({
            "adapter": report.adapter, "window": [width, height], "graph": graph,
            "gestures": json,
        });
        write_atomic(path, serde_json::to_string_pretty(&doc)?.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
