//! `inkgraph bench --accuracy`: what accuracy costs in time. Each knob (supersampling,
//! the antialias node's coverage, FXAA, shadow-map resolution and filter, outline
//! softness, reversed-Z, the tonal art map's size and levels) is swept with everything else at the graph's own settings; for
//! each value, the frame time (median and p90 over repeated frames) and the GPU time of
//! the passes the knob touches, and the error of the final image against a
//! maximum-quality reference of the same scene (supersample 4, the largest shadow map,
//! PCF 5×5, reversed-Z): FLIP (mean and p99, `flip.rs`), PSNR, and FLIP over the region
//! the knob affects (edges for anti-aliasing, the shadow boundary for shadows), so a
//! local effect is not diluted by the whole image.
//!
//! Written to DIR: accuracy.csv, accuracy.md (the table) and accuracy.png (error against
//! time per knob, with the Pareto front).

use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use inkgraph::graph::{Catalog, Endpoint, Graph, Link, Node, ParamSet, SocketType};
use inkgraph::runtime::{FrameStats, Gpu, Image, Renderer, StepState, MAX_SUPERSAMPLE};
use inkgraph::scene::Model;

use super::flip::flip_map;

mod report;

/// The flags of `bench --accuracy` (the graph, model and size are `bench`'s own).
#[derive(clap::Args)]
pub struct AccuracyArgs {
    /// Measure what accuracy costs in time: sweep each quality knob and write
    /// accuracy.csv, accuracy.md and accuracy.png to --out.
    #[arg(long)]
    pub accuracy: bool,
    /// Fewer values, 3 frames each, 128x128 unless --size is given: a few minutes on a
    /// CPU adapter.
    #[arg(long, requires = "accuracy")]
    pub quick: bool,
    /// Directory for the results.
    #[arg(
        long,
        value_name = "DIR",
        default_value = "accuracy",
        requires = "accuracy"
    )]
    pub out: PathBuf,
    /// Print the cheapest value of each knob whose mean FLIP stays under X.
    #[arg(long, value_name = "X", requires = "accuracy")]
    pub budget_flip: Option<f64>,
}

/// The settings one frame is rendered with.
#[derive(Clone, Debug)]
struct Setting {
    supersample: u32,
    fxaa: bool,
    /// (node kind, parameter, value as written in a graph) applied to every such node.
    params: Vec<(&'static str, &'static str, String)>,
}

/// A knob: its values, and which node kinds' passes it touches (`None`: all).
struct Knob {
    name: &'static str,
    values: Vec<String>,
    touches: Option<&'static [&'static str]>,
    region: Region,
    /// The knob's own reference, as (knob, value) changes to the base setting: its best
    /// value with everything else as swept (for FXAA: supersampling 4×). Errors against
    /// it isolate the knob from the other knobs' error.
    own_reference: (&'static str, String),
}

#[derive(Clone, Copy, PartialEq)]
enum Region {
    Edges,
    ShadowBoundary,
    Whole,
}

impl Region {
    fn name(self) -> &'static str {
        match self {
            Region::Edges => "edges",
            Region::ShadowBoundary => "shadow_boundary",
            Region::Whole => "image",
        }
    }
}

impl Knob {
    /// `base` with this knob at `value`.
    fn apply(&self, base: &Setting, value: &str) -> Setting {
        apply(self.name, base, value)
    }
}

/// `base` with the knob `name` at `value`.
fn apply(name: &str, base: &Setting, value: &str) -> Setting {
    {
        let mut s = base.clone();
        match name {
            "supersample" => s.supersample = value.parse().expect("knob values are numbers"),
            "fxaa" => s.fxaa = value == "on",
            "shadow_resolution" => s.params.push(("shadow_map", "resolution", value.into())),
            "shadow_filter" => s.params.push(("shadow_map", "filter", value.into())),
            "reversed_z" => s.params.push(("scene", "reversed_z", value.into())),
            "depth_buffer" => s.params.push(("scene", "depth_buffer", value.into())),
            "gbuffer_precision" => s.params.push(("scene", "gbuffer_precision", value.into())),
            "antialias" => s.params.push(("antialias", "mode", value.into())),
            "outline_softness" => s.params.push(("outline_tangent", "softness", value.into())),
            "outline_despeckle" => s
                .params
                .push(("outline_tangent", "despeckle", value.into())),
            "tam_size" => s.params.push(("tam", "size", value.into())),
            "tam_levels" => s.params.push(("tam", "levels", value.into())),
            other => unreachable!("unknown knob {other}"),
        }
        s
    }
}

/// One measured value of a knob.
struct Row {
    knob: &'static str,
    value: String,
    frame_ms: f64,
    frame_p90_ms: f64,
    knob_ms: f64,
    knob_p90_ms: f64,
    /// Whether `knob_ms` is GPU time (timestamps) or the frame's wall time.
    gpu_timed: bool,
    flip_mean: f64,
    flip_p99: f64,
    psnr_db: f64,
    region: &'static str,
    region_flip: f64,
    /// Mean FLIP against the knob's own reference (only this knob differs).
    own_flip: f64,
    /// The same, over the knob's region.
    own_region_flip: f64,
}

fn has_kind(graph: &Graph, kind: &str) -> bool {
    graph.nodes.values().any(|n| n.spec.kind == kind)
}

fn knobs(graph: &Graph, quick: bool, max_shadow: u32) -> Vec<Knob> {
    let pick = |full: Vec<&str>, short: Vec<&str>| -> Vec<String> {
        (if quick { short } else { full })
            .into_iter()
            .map(String::from)
            .collect()
    };
    let mut knobs = vec![Knob {
        name: "supersample",
        values: pick(vec!["1", "2", "3", "4"], vec!["1", "2"]),
        touches: None,
        region: Region::Edges,
        own_reference: ("supersample", MAX_SUPERSAMPLE.to_string()),
    }];
    if output_type(graph) == Some(SocketType::Color) {
        knobs.push(Knob {
            name: "fxaa",
            values: pick(vec!["off", "on"], vec!["off", "on"]),
            touches: Some(&["fxaa"]),
            region: Region::Edges,
            own_reference: ("supersample", MAX_SUPERSAMPLE.to_string()),
        });
    }
    if has_kind(graph, "antialias") {
        knobs.push(Knob {
            name: "antialias",
            values: pick(vec!["off", "coverage"], vec!["off", "coverage"]),
            touches: Some(&["antialias"]),
            region: Region::Edges,
            own_reference: ("supersample", MAX_SUPERSAMPLE.to_string()),
        });
    }
    if has_kind(graph, "shadow_map") {
        let resolutions: Vec<String> = [256u32, 512, 1024, 2048, 4096]
            .into_iter()
            .filter(|r| *r <= max_shadow)
            .map(|r| r.to_string())
            .collect();
        knobs.push(Knob {
            name: "shadow_resolution",
            values: if quick {
                vec!["256".into(), "1024".into()]
            } else {
                resolutions
            },
            touches: Some(&["shadow_map"]),
            region: Region::ShadowBoundary,
            own_reference: ("shadow_resolution", max_shadow.to_string()),
        });
        knobs.push(Knob {
            name: "shadow_filter",
            values: pick(
                vec!["none", "bilinear", "pcf3", "pcf5"],
                vec!["none", "pcf3"],
            ),
            touches: Some(&["shadow_map"]),
            region: Region::ShadowBoundary,
            own_reference: ("shadow_filter", "pcf5".into()),
        });
    }
    if has_kind(graph, "outline_tangent") {
        knobs.push(Knob {
            name: "outline_softness",
            values: pick(vec!["0.0", "0.25", "0.5", "0.9"], vec!["0.0", "0.5"]),
            touches: Some(&["outline_tangent"]),
            region: Region::Edges,
            own_reference: ("supersample", MAX_SUPERSAMPLE.to_string()),
        });
        knobs.push(Knob {
            name: "outline_despeckle",
            values: pick(vec!["0", "3"], vec!["0", "3"]),
            touches: Some(&["outline_tangent"]),
            region: Region::Edges,
            own_reference: ("supersample", MAX_SUPERSAMPLE.to_string()),
        });
    }
    if has_kind(graph, "tam") {
        // The map's side and mip levels (every value within the coarsest level's
        // 8-texel floor at the default stroke width). A map of another size is other
        // strokes: the error says how far the look moves, not only how much is lost.
        knobs.push(Knob {
            name: "tam_size",
            values: pick(vec!["64", "128", "256", "512"], vec!["128", "256"]),
            touches: Some(&["tam_hatch"]),
            region: Region::Whole,
            own_reference: ("tam_size", "512".into()),
        });
        knobs.push(Knob {
            name: "tam_levels",
            values: pick(vec!["1", "2", "4", "6"], vec!["2", "4"]),
            touches: Some(&["tam_hatch"]),
            region: Region::Whole,
            own_reference: ("tam_levels", "6".into()),
        });
    }
    if has_kind(graph, "scene") {
        knobs.push(Knob {
            name: "reversed_z",
            values: pick(vec!["false", "true"], vec!["false", "true"]),
            touches: Some(&["scene"]),
            region: Region::Whole,
            own_reference: ("reversed_z", "true".into()),
        });
        knobs.push(Knob {
            name: "depth_buffer",
            values: pick(vec!["fixed24", "float32"], vec!["fixed24", "float32"]),
            touches: Some(&["scene"]),
            region: Region::Whole,
            own_reference: ("depth_buffer", "float32".into()),
        });
        knobs.push(Knob {
            name: "gbuffer_precision",
            values: pick(vec!["half", "full"], vec!["half", "full"]),
            touches: Some(&["scene"]),
            region: Region::Edges,
            own_reference: ("gbuffer_precision", "full".into()),
        });
    }
    knobs
}

fn output_type(graph: &Graph) -> Option<SocketType> {
    let node = graph.nodes.get(&graph.output.node)?;
    node.spec
        .outputs
        .iter()
        .find(|s| s.name == graph.output.socket)
        .map(|s| s.ty)
}

/// `graph` with the setting's parameters and, when asked, FXAA before the output.
fn graph_for(base: &Graph, setting: &Setting) -> anyhow::Result<Graph> {
    let mut graph = base.clone();
    for (kind, param, value) in &setting.params {
        let ids: Vec<String> = graph
            .nodes
            .values()
            .filter(|n| n.spec.kind == *kind)
            .map(|n| n.id.clone())
            .collect();
        for id in ids {
            graph
                .set_param(&id, param, value)
                .map_err(|e| anyhow::anyhow!("setting {id}.{param} = {value}: {e}"))?;
        }
    }
    if setting.fxaa {
        let registry = inkgraph::nodes::registry();
        let spec = Catalog::spec(registry, "fxaa").context("this build has no fxaa kind")?;
        let id = "accuracy_fxaa".to_string();
        graph.nodes.insert(
            id.clone(),
            Node {
                id: id.clone(),
                spec,
                params: ParamSet::defaults(spec.params),
                pos: (0.0, 0.0),
                muted: false,
                collapsed: false,
                thumbnail_hidden: false,
            },
        );
        let input = Endpoint {
            node: id.clone(),
            socket: "color".into(),
        };
        graph.links.push(Link {
            from: graph.output.clone(),
            to: input.clone(),
        });
        graph.output = input;
    }
    Ok(graph)
}

fn percentile(values: &[f64], p: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let i = ((v.len() - 1) as f64 * p).round() as usize;
    v[i]
}

fn rgb(image: &Image) -> Vec<[f32; 3]> {
    image
        .pixels
        .iter()
        .map(|p| [p[0], p[1], p[2]].map(|c| c.clamp(0.0, 1.0)))
        .collect()
}

fn psnr(reference: &[[f32; 3]], test: &[[f32; 3]]) -> f64 {
    let mse: f64 = reference
        .iter()
        .zip(test)
        .flat_map(|(a, b)| (0..3).map(move |c| f64::from(a[c] - b[c]).powi(2)))
        .sum::<f64>()
        / (reference.len() * 3) as f64;
    // Equal images: capped, so the table stays finite.
    (10.0 * (1.0 / mse.max(1e-10)).log10()).min(100.0)
}

/// Pixels within one pixel of where `value` is "inside" (dilated by 1).
fn dilated(width: usize, height: usize, inside: impl Fn(usize, usize) -> bool) -> Vec<bool> {
    let core: Vec<bool> = (0..width * height)
        .map(|i| inside(i % width, i / width))
        .collect();
    (0..width * height)
        .map(|i| {
            let (x, y) = ((i % width) as isize, (i / width) as isize);
            (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    nx >= 0
                        && ny >= 0
                        && (nx as usize) < width
                        && (ny as usize) < height
                        && core[ny as usize * width + nx as usize]
                })
            })
        })
        .collect()
}

/// Edges of the reference: a luma step of more than 0.05 to a 4-neighbour.
fn edge_region(reference: &[[f32; 3]], width: usize, height: usize) -> Vec<bool> {
    let luma: Vec<f32> = reference
        .iter()
        .map(|p| 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2])
        .collect();
    dilated(width, height, |x, y| {
        let here = luma[y * width + x];
        [(1, 0), (0, 1)].iter().any(|(dx, dy)| {
            let (nx, ny) = (x + dx, y + dy);
            nx < width && ny < height && (luma[ny * width + nx] - here).abs() > 0.05
        })
    })
}

/// Where the reference's (soft, PCF 5×5 and supersampled) shadow is neither lit nor dark.
fn shadow_region(shadow: &Image) -> Vec<bool> {
    let (w, h) = (shadow.width as usize, shadow.height as usize);
    dilated(w, h, |x, y| {
        let v = shadow.pixels[y * w + x][0];
        v > 0.02 && v < 0.98
    })
}

/// GPU milliseconds of the passes of `kinds` in one frame (`None` without timestamps).
fn gpu_ms_of(stats: &FrameStats, kinds: Option<&[&str]>) -> Option<f64> {
    let mut total = 0.0;
    for node in &stats.nodes {
        if kinds.is_none_or(|k| k.contains(&node.kind.as_str())) && node.state == StepState::Ran {
            total += node.gpu_ms?;
        }
    }
    Some(total)
}

/// Runs the sweep and writes the results.
pub fn run(
    args: &AccuracyArgs,
    graph: &Graph,
    model: Model,
    size: Option<(u32, u32)>,
) -> anyhow::Result<std::process::ExitCode> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating the output directory {}", args.out.display()))?;
    let (width, height) = size.unwrap_or(if args.quick { (128, 128) } else { (256, 256) });
    let frames = if args.quick { 3 } else { 9 };
    let gpu = Gpu::headless()?;
    let max_shadow = gpu.max_texture_side.min(4096);
    let adapter = gpu.describe();
    let mut renderer = Renderer::new(gpu, model, inkgraph::nodes::registry())?;
    renderer.set_incremental(false);
    let mut sweep = Sweep {
        renderer: &mut renderer,
        graph,
        width,
        height,
    };

    let knobs = knobs(graph, args.quick, max_shadow);
    let total: usize = knobs.iter().map(|k| k.values.len()).sum::<usize>() + 1;
    let progress = ProgressBar::new(total as u64);
    progress.set_style(
        ProgressStyle::with_template("{msg:32} {bar:40} {pos}/{len} {elapsed}")
            .context("progress template")?,
    );

    progress.set_message("reference");
    let reference = sweep.reference(max_shadow)?;
    progress.inc(1);

    let base = Setting {
        supersample: 1,
        fxaa: false,
        params: Vec::new(),
    };
    // Every setting once (its image, and the warm-up of its pipelines), then `frames`
    // rounds each timing every setting once: interleaved, so drift in the machine's
    // load touches all settings alike.
    let mut runs = Vec::new();
    for knob in &knobs {
        for value in &knob.values {
            progress.set_message(format!("{} = {value}", knob.name));
            let setting = knob.apply(&base, value);
            let (graph, image) = sweep.render(&setting)?;
            runs.push(Run {
                knob,
                value,
                setting,
                graph,
                image,
                stats: Vec::new(),
            });
            progress.inc(1);
        }
    }
    progress.set_message("timing");
    progress.set_length((total + frames) as u64);
    for _ in 0..frames {
        for run in runs.iter_mut() {
            sweep.renderer.set_supersample(run.setting.supersample)?;
            run.stats
                .push(sweep.renderer.render(&run.graph, width, height)?.stats);
        }
        progress.inc(1);
    }
    progress.set_message("errors");
    let mut own_references = std::collections::HashMap::new();
    for knob in &knobs {
        let (name, value) = &knob.own_reference;
        let (_, image) = sweep.render(&apply(name, &base, value))?;
        own_references.insert(knob.name, rgb(&image));
    }
    let rows: Vec<Row> = runs
        .iter()
        .map(|run| run.row(&reference, &own_references[run.knob.name]))
        .collect();
    progress.finish_and_clear();

    report::write_results(args, &rows, &adapter, &format!("{width}x{height}"), frames)?;
    Ok(std::process::ExitCode::SUCCESS)
}

/// The renderer, the graph and the frame size every setting is rendered with.
struct Sweep<'a> {
    renderer: &'a mut Renderer,
    graph: &'a Graph,
    width: u32,
    height: u32,
}

impl Sweep<'_> {
    /// The graph with `setting`, and its image.
    fn render(&mut self, setting: &Setting) -> anyhow::Result<(Graph, Image)> {
        let g = graph_for(self.graph, setting)?;
        self.renderer.set_supersample(setting.supersample)?;
        let image = self.renderer.render(&g, self.width, self.height)?.image;
        Ok((g, image))
    }

    /// The reference: every knob at its most accurate (supersample 4, the largest
    /// shadow map with PCF 5×5, reversed-Z), with its edges and shadow boundary.
    fn reference(&mut self, max_shadow: u32) -> anyhow::Result<Reference> {
        let graph = self.graph;
        let mut reference_setting = Setting {
            supersample: MAX_SUPERSAMPLE,
            fxaa: false,
            params: Vec::new(),
        };
        if has_kind(graph, "shadow_map") {
            reference_setting
                .params
                .push(("shadow_map", "resolution", max_shadow.to_string()));
            reference_setting
                .params
                .push(("shadow_map", "filter", "pcf5".into()));
        }
        if has_kind(graph, "scene") {
            reference_setting
                .params
                .push(("scene", "reversed_z", "true".into()));
        }
        let reference_graph = graph_for(graph, &reference_setting)?;
        self.renderer
            .set_supersample(reference_setting.supersample)?;
        // The shadow map's own output too, for the shadow boundary.
        let mut roots = vec![reference_graph.output.clone()];
        let shadow_node = reference_graph
            .nodes
            .values()
            .find(|n| n.spec.kind == "shadow_map")
            .map(|n| n.id.clone());
        if let Some(id) = &shadow_node {
            roots.push(Endpoint {
                node: id.clone(),
                socket: "shadow".into(),
            });
        }
        let frame = self
            .renderer
            .frame(&reference_graph, self.width, self.height, &roots)?;
        let reference_image = self.renderer.read_back(&frame.outputs[0])?;
        let shadow_image = match frame.outputs.get(1) {
            Some(t) => Some(self.renderer.read_back(t)?),
            None => None,
        };
        let image = rgb(&reference_image);
        let (w, h) = (self.width as usize, self.height as usize);
        let edges = edge_region(&image, w, h);
        let shadow_boundary = shadow_image.as_ref().map(shadow_region);
        Ok(Reference {
            image,
            width: w,
            height: h,
            edges,
            shadow_boundary,
        })
    }
}

/// The maximum-quality image the errors are measured against, and its regions.
struct Reference {
    image: Vec<[f32; 3]>,
    width: usize,
    height: usize,
    edges: Vec<bool>,
    /// `None` without a shadow map.
    shadow_boundary: Option<Vec<bool>>,
}

impl Reference {
    /// The pixels of `region`; `None`: the whole image.
    fn mask(&self, region: Region) -> Option<&Vec<bool>> {
        match region {
            Region::Edges => Some(&self.edges),
            Region::ShadowBoundary => self.shadow_boundary.as_ref(),
            Region::Whole => None,
        }
    }
}

/// One knob value as swept: its setting and graph, its image, and its timed frames.
struct Run<'k> {
    knob: &'k Knob,
    value: &'k String,
    setting: Setting,
    graph: Graph,
    image: Image,
    stats: Vec<FrameStats>,
}

impl Run<'_> {
    /// The run's row: its times (the knob's passes' GPU time where every frame has
    /// timestamps, else the frame's), and its errors against the reference and the
    /// knob's `own_reference`, over the image and over the knob's region.
    fn row(&self, reference: &Reference, own_reference: &[[f32; 3]]) -> Row {
        let (w, h) = (reference.width, reference.height);
        let frame_ms: Vec<f64> = self.stats.iter().map(|s| s.frame_ms).collect();
        let gpu: Option<Vec<f64>> = self
            .stats
            .iter()
            .map(|s| gpu_ms_of(s, self.knob.touches))
            .collect();
        let gpu_timed = gpu.is_some();
        let knob_ms = gpu.unwrap_or_else(|| frame_ms.clone());
        let test = rgb(&self.image);
        let own_map = flip_map(own_reference, &test, w, h);
        let map = flip_map(&reference.image, &test, w, h);
        let all: Vec<f64> = map.iter().map(|v| f64::from(*v)).collect();
        let mean = all.iter().sum::<f64>() / all.len() as f64;
        let region_mask = reference.mask(self.knob.region);
        let region_values = in_region(&all, region_mask);
        let region_flip = if region_values.is_empty() {
            mean
        } else {
            region_values.iter().sum::<f64>() / region_values.len() as f64
        };
        let own_all: Vec<f64> = own_map.iter().map(|v| f64::from(*v)).collect();
        let own_flip = own_all.iter().sum::<f64>() / own_map.len() as f64;
        let own_region = in_region(&own_all, region_mask);
        let own_region_flip = own_region.iter().sum::<f64>() / own_region.len().max(1) as f64;
        Row {
            knob: self.knob.name,
            value: self.value.clone(),
            frame_ms: percentile(&frame_ms, 0.5),
            frame_p90_ms: percentile(&frame_ms, 0.9),
            knob_ms: percentile(&knob_ms, 0.5),
            knob_p90_ms: percentile(&knob_ms, 0.9),
            gpu_timed,
            flip_mean: mean,
            flip_p99: percentile(&all, 0.99),
            psnr_db: psnr(&reference.image, &test),
            region: self.knob.region.name(),
            region_flip,
            own_flip,
            own_region_flip,
        }
    }
}

/// The values inside `mask` (all of them without one).
fn in_region(values: &[f64], mask: Option<&Vec<bool>>) -> Vec<f64> {
    match mask {
        Some(mask) => values
            .iter()
            .zip(mask)
            .filter(|(_, m)| **m)
            .map(|(v, _)| *v)
            .collect(),
        None => values.to_vec(),
    }
}
