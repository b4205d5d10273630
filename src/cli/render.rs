//! `inkgraph render`: graph + model → image, headless.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};

use inkgraph::graph::{load_file, Graph};
use inkgraph::nodes::registry;
use inkgraph::runtime::{Gpu, Renderer};
use inkgraph::scene::load_model;

use super::output::{png_bytes, write_all_atomic};

/// Arguments of `inkgraph render`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  inkgraph render\n  inkgraph render graphs/basic.ron --model teapot.obj --size 256x256 -o teapot.png\n  inkgraph render --set lighting.specular_exponent=8 --camera perspective --rotate 0,30,0"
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
    /// Write per-node states and timings as JSON.
    #[arg(long, value_name = "PATH")]
    stats_json: Option<PathBuf>,
}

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

/// Renders and writes the image (and the stats) atomically.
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
    let mut graph = match &args.graph {
        Some(path) => load_file(path, registry())?,
        None => inkgraph::defaults::graph()?,
    };
    apply_overrides(&mut graph, &args)?;

    let model = match &args.model {
        Some(path) => load_model(path)?,
        None => inkgraph::defaults::model(),
    };
    for warning in &model.warnings {
        log::warn!(
            "{}: {warning}",
            args.model
                .as_deref()
                .unwrap_or(Path::new("<default scene>"))
                .display()
        );
    }

    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(gpu, model)?;
    let (width, height) = args.size;
    let frame = renderer
        .render(&graph, width, height)
        .context("render failed")?;

    let png = png_bytes(&frame.image.to_rgb8())?;
    let json = match &args.stats_json {
        Some(_) => {
            Some(serde_json::to_string_pretty(&frame.stats.to_json()).context("stats JSON")?)
        }
        None => None,
    };
    // The image and the stats are one result: both are written, or neither is.
    let mut files: Vec<(&Path, &[u8])> = vec![(&args.out, &png)];
    if let (Some(path), Some(json)) = (&args.stats_json, &json) {
        files.push((path, json.as_bytes()));
    }
    write_all_atomic(&files)?;
    eprintln!(
        "wrote {} ({width}x{height}) on {} in {:.1} ms",
        args.out.display(),
        renderer.gpu().describe(),
        frame.stats.frame_ms
    );
    Ok(ExitCode::SUCCESS)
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
    let scenes: Vec<String> = graph
        .nodes
        .values()
        .filter(|n| n.spec.kind == "scene")
        .map(|n| n.id.clone())
        .collect();
    let [scene] = scenes.as_slice() else {
        bail!(
            "--camera/--rotate need exactly one scene node in the graph, found {}",
            scenes.len()
        );
    };
    for (param, value) in scene_params {
        if let Some(value) = value {
            graph
                .set_param(scene, param, value)
                .map_err(|e| anyhow::anyhow!("--{param} {value}: {e}"))?;
        }
    }
    Ok(())
}
