//! `inkgraph render`: graph + model → image, headless.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};

use inkgraph::graph::{load_file, Graph};
use inkgraph::nodes::registry;
use inkgraph::runtime::{Gpu, Renderer};
use inkgraph::scene::load_model_with;

use super::output::{check_writable, png_bytes, write_all_atomic};
use super::progress::Steps;

/// Arguments of `inkgraph render`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  inkgraph render\n  inkgraph render graphs/basic.ron --model assets/teapot.obj --size 256x256 -o teapot.png\n  inkgraph render --set lighting.specular_exponent=8 --camera perspective --rotate 0,30,0"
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
    /// a larger frame is refused up front with the estimate.
    #[arg(long, value_name = "BYTES", default_value = "4G", value_parser = parse_bytes)]
    max_memory: u64,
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
    // Where the results go is checked first: a bad folder should not cost a render.
    check_writable(&args.out)?;
    if let Some(path) = &args.stats_json {
        check_writable(path)?;
    }
    let mut graph = match &args.graph {
        Some(path) => load_file(path, registry())?,
        None => inkgraph::defaults::graph()?,
    };
    apply_overrides(&mut graph, &args)?;

    let (width, height) = args.size;
    let progress = Steps::new(
        u64::from(width) * u64::from(height) >= LARGE_FRAME_PIXELS,
        &[
            "loading the model",
            "opening the GPU",
            "rendering",
            "encoding the PNG",
            "writing",
        ],
    );
    let model = match &args.model {
        Some(path) => load_model_with(path, &inkgraph::nodes::load_options(&graph))?,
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
    renderer.set_check_finite(args.check_finite);
    renderer.set_fuse(!args.no_fuse);
    renderer.set_supersample(args.supersample)?;
    progress.next();
    let frame = renderer
        .render(&graph, width, height)
        .context("render failed")?;

    progress.next();
    let png = png_bytes(&frame.image.to_rgb8())?;
    progress.next();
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
    progress.finish();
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
