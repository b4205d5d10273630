//! The tonal art map's costs in `bench --speed` (#33): generating each `tam` node's
//! map, once, on the CPU (a frame after the first keeps it), and a frame with
//! `tam_hatch` against the same graph with `hatch` in its place: per node one pass
//! each (`--no-fuse`'s GPU times), and the fused frames, in trivial passes.

use std::time::Instant;

use inkgraph::graph::Graph;
use inkgraph::nodes::generator_params;
use inkgraph::nodes::tonal_art_map::generate;
use inkgraph::runtime::ImageCache;

use super::{quantiles, Case, TrivialTimes};

/// Generates every `tam` node's map of the measured graphs, once, with the stroke
/// image the node names (decoded first, not timed), and prints the time; returns the
/// rows for the JSON report.
pub(super) fn generation(cases: &[Case]) -> anyhow::Result<Vec<serde_json::Value>> {
    let mut rows = Vec::new();
    let mut images = ImageCache::default();
    for case in cases.iter().filter(|c| !c.fuse) {
        for node in case.graph.nodes.values().filter(|n| n.spec.kind == "tam") {
            let failed = |e: String| anyhow::anyhow!("{}: node {:?}: {e}", case.name, node.id);
            let stroke = images
                .decoded_param(case.graph.base_dir.as_deref(), &node.params, "stroke")
                .map_err(failed)?;
            let (params, _) = generator_params(&node.params, stroke.as_ref()).map_err(failed)?;
            let start = Instant::now();
            generate(&params).map_err(|e| failed(format!("tonal art map: {e}")))?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            let written = node.params.path("stroke");
            let stroke = match written {
                "" => "the built-in stroke".to_string(),
                written => format!("the stroke {written}"),
            };
            println!(
                "{} {:?}: tonal art map of {} tones, {}² × {} levels, {stroke}, generated in {ms:.1} ms on the CPU ({} build), once",
                case.name,
                node.id,
                params.tones,
                params.size,
                params.levels,
                build_profile()
            );
            rows.push(serde_json::json!({
                "graph": case.name, "node": node.id, "tones": params.tones,
                "size": params.size, "levels": params.levels, "stroke": written,
                "ms": ms, "profile": build_profile(),
            }));
        }
    }
    Ok(rows)
}

/// The profile this binary was built with: a generation's time differs between the
/// two (the dev profile builds this crate at opt-level 1, with debug assertions).
fn build_profile() -> &'static str {
    if cfg!(debug_assertions) {
        "dev"
    } else {
        "release"
    }
}

/// For each graph with `tam_hatch` and each with `hatch` in its place (the same node
/// kinds otherwise), prints the two nodes' GPU times as one pass each (`--no-fuse`'s
/// frames) and the fused frames' difference, in trivial passes; returns the rows for
/// the JSON report.
pub(super) fn against_hatch(cases: &[Case], trivial: &TrivialTimes) -> Vec<serde_json::Value> {
    let mut rows = Vec::new();
    for tam in cases
        .iter()
        .filter(|c| !c.fuse && has(&c.graph, "tam_hatch"))
    {
        let twins = cases
            .iter()
            .filter(|c| !c.fuse && has(&c.graph, "hatch"))
            .filter(|c| kinds(&c.graph, "hatch") == kinds(&tam.graph, "tam_hatch"));
        for hatch in twins {
            let extra = fused_frame_ms(cases, &tam.name)
                .zip(fused_frame_ms(cases, &hatch.name))
                .map(|(a, b)| (a - b) / trivial.wall);
            let tam_ms = node_ms(tam, "tam_hatch");
            let hatch_ms = node_ms(hatch, "hatch");
            println!(
                "{} against {}: one pass each, tam_hatch {}, hatch {}; fused frame {}",
                tam.name,
                hatch.name,
                passes(tam_ms, trivial),
                passes(hatch_ms, trivial),
                extra.map_or("not measured (--no-fuse)".to_string(), |x| format!(
                    "{x:+.2} trivial passes"
                )),
            );
            rows.push(serde_json::json!({
                "graph": tam.name, "against": hatch.name,
                "tam_hatch_gpu_ms": tam_ms, "hatch_gpu_ms": hatch_ms,
                "fused_frame_extra_trivial_passes": extra,
            }));
        }
    }
    rows
}

/// The median wall time of graph `name`'s fused frames, where they were measured.
fn fused_frame_ms(cases: &[Case], name: &str) -> Option<f64> {
    let case = cases.iter().find(|c| c.fuse && c.name == name)?;
    Some(quantiles(case.samples.iter().map(|s| s.wall_ms).collect()).0)
}

fn has(graph: &Graph, kind: &str) -> bool {
    graph.nodes.values().any(|n| n.spec.kind == kind)
}

/// The graph's node kinds that run passes, sorted, with `kind` written as `tam_hatch`:
/// equal for a graph with `tam_hatch` (and the `tam` node it reads, which has no pass)
/// and one with `hatch` in its place.
fn kinds(graph: &Graph, kind: &str) -> Vec<&'static str> {
    let mut kinds: Vec<&'static str> = graph
        .nodes
        .values()
        .filter(|n| !n.spec.outputs.is_empty())
        .map(|n| {
            if n.spec.kind == kind {
                "tam_hatch"
            } else {
                n.spec.kind
            }
        })
        .collect();
    kinds.sort_unstable();
    kinds
}

/// The median GPU time of `case`'s `kind` node (a case of one pass per node), where
/// timestamps were taken.
fn node_ms(case: &Case, kind: &str) -> Option<f64> {
    let node = case.graph.nodes.values().find(|n| n.spec.kind == kind)?;
    let (_, times) = case.node_gpu_ms.iter().find(|(id, _)| *id == node.id)?;
    Some(quantiles(times.clone()).0)
}

fn passes(ms: Option<f64>, trivial: &TrivialTimes) -> String {
    match ms {
        Some(ms) => format!("{ms:.2} ms ({:.2} trivial passes)", ms / trivial.wall),
        None => "not timed (the adapter has no timestamp queries)".to_string(),
    }
}
