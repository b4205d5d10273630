//! The same looks on every backend: every shader translates to GLSL ES (what wgpu's GL
//! backend and WebGL2 compile) without a device, and every preset renders on Vulkan
//! (lavapipe) and GL (llvmpipe) to images that agree.

mod common;

use inkgraph::graph::load_file;
use inkgraph::nodes::registry;
use inkgraph::runtime::{Gpu, Renderer, ShaderComposer};
use wgpu::naga;

/// GLSL of one entry point of `module` for GLSL ES `version`, or naga's error.
fn glsl(module: &naga::Module, entry: &naga::EntryPoint, version: u16) -> Result<String, String> {
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
    .map_err(|e| format!("{e:?}"))?;
    let options = naga::back::glsl::Options {
        version: naga::back::glsl::Version::new_gles(version),
        ..Default::default()
    };
    let pipeline = naga::back::glsl::PipelineOptions {
        shader_stage: entry.stage,
        entry_point: entry.name.clone(),
        multiview: None,
    };
    let mut out = String::new();
    let mut writer = naga::back::glsl::Writer::new(
        &mut out,
        module,
        &info,
        &options,
        &pipeline,
        naga::proc::BoundsCheckPolicies::default(),
    )
    .map_err(|e| format!("{e}"))?;
    writer.write().map_err(|e| format!("{e}"))?;
    Ok(out)
}

#[test]
fn every_node_shader_translates_to_glsl_es_3_0() {
    let mut composer = ShaderComposer::new().expect("shared modules");
    let mut translated = 0;
    for kind in registry().all() {
        let file = format!("shaders/{}.wgsl", kind.spec().kind);
        if let Some(source) = kind.pointwise() {
            composer
                .add_pointwise(kind.spec().kind, source)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let module = composer
            .compose(&file, kind.wgsl())
            .unwrap_or_else(|e| panic!("{e}"));
        for entry in &module.entry_points {
            glsl(&module, entry, 300)
                .unwrap_or_else(|e| panic!("{file} {}: not GLSL ES 3.0: {e}", entry.name));
            translated += 1;
        }
    }
    assert!(
        translated >= 2 * registry().all().len(),
        "{translated} entry points"
    );
}

#[test]
fn the_runtime_float_target_shader_translates_to_glsl_es_3_1() {
    // Compute shaders need GLSL ES 3.1: wgpu's GL backend has it. WebGL2 (ES 3.0) has no
    // compute and no float storage textures, so it will need another route for 32-bit
    // depth (ARCHITECTURE.md, Shaders); the node shaders above are ready for it.
    let mut composer = ShaderComposer::new().expect("shared modules");
    let file = "shaders/runtime/float_targets.wgsl";
    let source = std::fs::read_to_string(common::root().join(file)).expect("read shader");
    let module = composer
        .compose(file, &source)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(module.entry_points.len(), 2);
    for entry in &module.entry_points {
        glsl(&module, entry, 310).unwrap_or_else(|e| panic!("{file} {}: {e}", entry.name));
    }
}

/// The share of channels differing by more than `tolerance` between two images.
fn differing(a: &[[f32; 4]], b: &[[f32; 4]], tolerance: f32) -> f64 {
    let bad = a
        .iter()
        .zip(b)
        .flat_map(|(p, q)| p.iter().zip(q).take(3))
        .filter(|(x, y)| (x.clamp(0.0, 1.0) - y.clamp(0.0, 1.0)).abs() > tolerance)
        .count();
    bad as f64 / (a.len() * 3) as f64
}

#[test]
fn every_preset_renders_alike_on_vulkan_and_gl() {
    let open = |backends: wgpu::Backends| {
        let gpu = Gpu::headless_on(vec![backends])
            .unwrap_or_else(|e| panic!("this test needs both Vulkan and GL adapters: {e}"));
        assert_eq!(
            gpu.info.backend,
            if backends == wgpu::Backends::GL {
                wgpu::Backend::Gl
            } else {
                wgpu::Backend::Vulkan
            }
        );
        Renderer::new(gpu, inkgraph::defaults::model(), registry()).expect("renderer")
    };
    let mut vulkan = open(wgpu::Backends::VULKAN);
    let mut gl = open(wgpu::Backends::GL);
    for path in common::preset_files() {
        let graph = load_file(&path, registry()).unwrap_or_else(|e| panic!("{e}"));
        let a = vulkan.render(&graph, 96, 96).expect("vulkan frame");
        let b = gl.render(&graph, 96, 96).expect("gl frame");
        // Both are llvmpipe here, so most pixels match exactly; positions rebuilt from
        // the depth on GL differ in the last bits, which can flip a threshold test at a
        // few pixels. Tolerance: 2/255 per channel on all but 0.5% of the channels.
        let share = differing(&a.image.pixels, &b.image.pixels, 2.0 / 255.0);
        assert!(
            share <= 0.005,
            "{}: {:.2}% of channels differ between Vulkan and GL",
            path.display(),
            share * 100.0
        );
    }
}
