//! `inkgraph bench --preview`: the editor's change-to-preview time, measured through the
//! editor itself (its preview worker, incremental renderer and native textures) on a
//! headless device. Three changes, in rotating order each round: a late parameter (the
//! output node's), an early one (a node the scene feeds, farthest from the output) and
//! a camera turn, after which every node re-runs: the full frame the others are compared
//! with. Timed per change: from the edit to the finished preview (the worker's clock,
//! GPU work included), to the finished preview and thumbnails, and the UI thread's frame
//! times while the worker renders (the UI never waits on a render).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;

use inkgraph::editor::app::{headless_render_state, EditorApp, EditorOptions};
use inkgraph::graph::edit::Edit;
use inkgraph::graph::Value;

use super::output::write_atomic;

/// What `bench --preview` uses of the bench arguments.
pub struct PreviewBenchArgs {
    /// The graph file; `None` = the embedded default look.
    pub graph: Option<PathBuf>,
    /// The model file; `None` = the embedded scene.
    pub model: Option<PathBuf>,
    /// Side of the (square) preview.
    pub size: u32,
    /// Timed rounds after two warm-up rounds.
    pub rounds: usize,
    /// Where to write JSON.
    pub json: Option<PathBuf>,
}

/// One change, and what it measured each round.
struct Change {
    name: String,
    /// The two edits it alternates between.
    edits: [Edit; 2],
    to_preview_ms: Vec<f64>,
    to_thumbnails_ms: Vec<f64>,
    ui_frame_ms: Vec<f64>,
    passes: Vec<u32>,
}

/// The editor's options for a benchmark of `graph` on `model`, its recent files and
/// autosaves in a scratch folder (returned: it lives as long as the run), not the
/// user's; after checking that `json`, when given, can be written.
pub(super) fn bench_editor(
    json: &Option<PathBuf>,
    graph: &Option<PathBuf>,
    model: &Option<PathBuf>,
) -> anyhow::Result<(tempfile::TempDir, EditorOptions)> {
    if let Some(path) = json {
        super::output::check_writable(path)?;
    }
    let scratch = tempfile::tempdir().context("a scratch folder")?;
    let options = EditorOptions {
        graph: graph.clone(),
        model: model.clone(),
        config_dir: scratch.path().join("config"),
        data_dir: scratch.path().join("data"),
        autosave_every: Duration::from_secs(3600),
        ..Default::default()
    };
    Ok((scratch, options))
}

/// Runs the measurement and prints a table.
pub fn run(args: PreviewBenchArgs) -> anyhow::Result<ExitCode> {
    let (_scratch, options) = bench_editor(&args.json, &args.graph, &args.model)?;
    let options = EditorOptions {
        preview_size: args.size,
        thumbnail_size: 64,
        timings: true,
        shaders: None,
        ..options
    };
    let mut app = EditorApp::new(options, headless_render_state()?)?;
    app.settle();
    let graph = inkgraph::graph::check(app.document(), inkgraph::nodes::registry(), None)
        .map_err(|d| anyhow::anyhow!("the graph has problems: {}", d[0]))?;
    let scene = super::bench::scene_id(&graph)?;
    let float_change = |(node, param, value): (String, String, String)| -> anyhow::Result<Change> {
        let current = graph.nodes[&node].params.f32(&param);
        let other: f32 = value.parse().context("a float value")?;
        let set = |v: f32| Edit::SetParam {
            node: node.clone(),
            param: param.clone(),
            value: Value::Float(v),
        };
        Ok(Change::new(
            format!("{node}.{param}"),
            [set(other), set(current)],
        ))
    };
    let turn = |y: f32| Edit::SetParam {
        node: scene.clone(),
        param: "rotate".to_string(),
        value: Value::Vec3([0.0, y, 0.0]),
    };
    let mut changes = vec![
        Change::new(
            "camera turn (full frame)".to_string(),
            [turn(10.0), turn(0.0)],
        ),
        float_change(super::bench::late_parameter(&graph)?)?,
        float_change(super::bench::early_parameter(&graph)?)?,
    ];

    let ctx = egui::Context::default();
    let bar = indicatif::ProgressBar::new((args.rounds + 2) as u64);
    for round in 0..args.rounds + 2 {
        bar.inc(1);
        for k in 0..changes.len() {
            let change = &mut changes[(round + k) % 3];
            let edit = change.edits[round % 2].clone();
            let started = Instant::now();
            app.apply(edit, false);
            // The UI goes on drawing while the worker renders: time its frames.
            let mut ui_frames = Vec::new();
            loop {
                let frame = Instant::now();
                let mut output = ctx.run_ui(egui::RawInput::default(), |ui| app.show(ui));
                // Nothing is painted: the font atlas' uploads are not needed.
                output.textures_delta.clear();
                ui_frames.push(frame.elapsed().as_secs_f64() * 1e3);
                if !app.rendering() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(2));
            }
            let done = started.elapsed().as_secs_f64() * 1e3;
            if round >= 2 {
                change
                    .to_preview_ms
                    .push(app.latency_ms().unwrap_or(f64::NAN));
                change.to_thumbnails_ms.push(done);
                change.ui_frame_ms.extend(ui_frames);
                change
                    .passes
                    .push(app.frame_stats().map_or(0, |s| s.passes));
            }
        }
    }
    bar.finish_and_clear();

    let full = median(&changes[0].to_preview_ms);
    let adapter = app
        .frame_stats()
        .map_or(String::new(), |s| s.adapter.clone());
    println!(
        "change to preview in the editor, {adapter}, {0}x{0} preview, 64x64 thumbnails, {1} rounds (medians; the preview time is the worker's, edit to finished image)",
        args.size, args.rounds
    );
    println!(
        "{:<28} {:>12} {:>10} {:>22} {:>14} {:>8}",
        "change", "to preview", "vs full", "preview + thumbnails", "UI frame max", "passes"
    );
    let mut json = Vec::new();
    for change in &changes {
        let preview = median(&change.to_preview_ms);
        let ui_max = change.ui_frame_ms.iter().copied().fold(0.0, f64::max);
        println!(
            "{:<28} {:>9.1} ms {:>10.3} {:>19.1} ms {:>11.1} ms {:>8}",
            change.name,
            preview,
            preview / full,
            median(&change.to_thumbnails_ms),
            ui_max,
            change.passes.last().copied().unwrap_or(0)
        );
        json.push(serde_json::json!({
            "change": change.name,
            "to_preview_ms": preview,
            "ratio_to_full": preview / full,
            "to_preview_and_thumbnails_ms": median(&change.to_thumbnails_ms),
            "ui_frame_median_ms": median(&change.ui_frame_ms),
            "ui_frame_max_ms": ui_max,
            "preview_passes": change.passes.last().copied().unwrap_or(0),
        }));
    }
    if let Some(path) = &args.json {
        let report = serde_json::json!({
            "adapter": adapter, "preview_size": args.size, "thumbnail_size": 64,
            "rounds": args.rounds, "changes": json,
        });
        write_atomic(path, serde_json::to_string_pretty(&report)?.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}

impl Change {
    fn new(name: String, edits: [Edit; 2]) -> Change {
        Change {
            name,
            edits,
            to_preview_ms: Vec::new(),
            to_thumbnails_ms: Vec::new(),
            ui_frame_ms: Vec::new(),
            passes: Vec::new(),
        }
    }
}

/// The median of a series (each has one value per timed round, at least one).
fn median(values: &[f64]) -> f64 {
    super::speed::quantiles(values.to_vec()).0
}
