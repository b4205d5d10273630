//! `cargo bench`: what inkgraph costs on the CPU, per preset in `graphs/`, with criterion:
//! reading a graph (parse, validate against the registry, plan), and the runtime's
//! per-frame overhead, measured on a frame in which every node is cached (incremental
//! mode: planning, cache keys, bind groups and an empty submit, no pass) and on a 16×16
//! frame (every pass encoded, next to no pixels). The GPU side is `inkgraph bench
//! --speed` and `--accuracy`; these numbers are what a faster GPU cannot remove.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};

use inkgraph::graph::load_str;
use inkgraph::nodes::registry;
use inkgraph::plan::Plan;
use inkgraph::runtime::{storage_class, Gpu, Renderer};

#[path = "../tests/common/mod.rs"]
mod common;

/// Every preset's name and text.
fn presets() -> Vec<(String, String)> {
    common::preset_files()
        .into_iter()
        .map(|p| {
            let name = p.file_stem().expect("stem").to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).expect("read preset"))
        })
        .collect()
}

fn load_validate_plan(c: &mut Criterion) {
    let mut group = c.benchmark_group("load_validate_plan");
    for (name, text) in presets() {
        group.bench_function(&name, |b| {
            b.iter(|| {
                let graph = load_str(&text, Path::new("preset.ron"), registry()).expect("valid");
                Plan::build(&graph, 512, 512, 8192, &storage_class).expect("plan")
            })
        });
    }
    group.finish();
}

fn frame_overhead(c: &mut Criterion) {
    let Ok(gpu) = Gpu::headless() else {
        eprintln!("SKIPPED frame_overhead: no GPU adapter (see README, Setup)");
        return;
    };
    let mut renderer =
        Renderer::new(gpu, inkgraph::defaults::model(), registry()).expect("renderer");
    let mut group = c.benchmark_group("frame_overhead");
    group.sample_size(20);
    for (name, text) in presets() {
        let graph = load_str(&text, Path::new("preset.ron"), registry()).expect("valid");
        renderer.set_incremental(true);
        renderer
            .frame(&graph, 64, 64, std::slice::from_ref(&graph.output))
            .expect("warm");
        group.bench_function(format!("{name}/all_cached"), |b| {
            b.iter(|| {
                renderer
                    .frame(&graph, 64, 64, std::slice::from_ref(&graph.output))
                    .expect("frame")
            })
        });
        renderer.set_incremental(false);
        group.bench_function(format!("{name}/16x16"), |b| {
            b.iter(|| {
                renderer
                    .frame(&graph, 16, 16, std::slice::from_ref(&graph.output))
                    .expect("frame");
                // To completion, so frames do not queue up on the GPU.
                let _ = renderer
                    .gpu()
                    .device
                    .poll(wgpu::PollType::wait_indefinitely());
            })
        });
    }
    group.finish();
}

criterion_group!(benches, load_validate_plan, frame_overhead);
criterion_main!(benches);
