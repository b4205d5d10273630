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

/// Every node shader's entry points translate to GLSL ES 3.0 and none of them gathers
/// (ES 3.0 has no `textureGather`, and its compiler refuses a shader that calls it
/// anywhere). Composed for an adapter that gathers (`GATHERS`), the kinds add their
/// `*_gathered` entries: those translate to ES 3.1 and do gather.
#[test]
fn every_node_shader_translates_to_glsl_es_3_0() {
    let (mut translated, mut gathered) = (0, 0);
    for gathers in [false, true] {
        for (file, module) in common::every_kind_shader(gathers) {
            for entry in &module.entry_points {
                let gathering = entry.name.ends_with("_gathered");
                assert!(
                    gathers || !gathering,
                    "{file} {}: composed without GATHERS",
                    entry.name
                );
                if gathers && !gathering {
                    continue;
                }
                let version = if gathering { 310 } else { 300 };
                let text = glsl(&module, entry, version).unwrap_or_else(|e| {
                    panic!("{file} {}: not GLSL ES {version}: {e}", entry.name)
                });
                assert_eq!(
                    text.contains("textureGather"),
                    gathering,
                    "{file} {}: only the *_gathered entries gather",
                    entry.name
                );
                translated += usize::from(!gathering);
                gathered += usize::from(gathering);
            }
        }
    }
    assert!(
        translated >= 2 * registry().all().len(),
        "{translated} entry points"
    );
    assert!(gathered >= 6, "{gathered} gathered entry points");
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
    assert_eq!(module.entry_points.len(), 3);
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

/// Kernels that gather their neighbours (four texels an instruction) render exactly as
/// the ones that load them texel by texel, which adapters without gathers (GL below
/// ES 3.1) run: every look with a neighbourhood kernel, on the Fox and on the default
/// scene, at a size that is no power of two (gathers address texels by normalized
/// coordinates).
#[test]
fn gathering_kernels_render_as_loading_ones() {
    let open = |gathers: bool, model| {
        let mut gpu =
            Gpu::headless().unwrap_or_else(|e| panic!("no GPU adapter for the render tests: {e}"));
        if gathers {
            assert!(
                gpu.gathers,
                "{} ({:?}) gathers",
                gpu.info.name, gpu.info.backend
            );
        }
        gpu.gathers = gathers;
        Renderer::new(gpu, model, registry()).expect("renderer")
    };
    let mut looks: Vec<_> = ["sketch.ron", "outline_tangent.ron", "outline_depth.ron"]
        .into_iter()
        .map(|look| (look, common::preset(look)))
        .collect();
    // Two dilate passes: the first writes a scratch texture, not the marks.
    let mut wider = common::preset("sketch.ron");
    wider.set_param("thicken", "passes", "2").expect("passes");
    looks.push(("sketch.ron, thicken.passes 2", wider));
    for model in [common::fox(), inkgraph::defaults::model()] {
        let mut gathering = open(true, model.clone());
        let mut loading = open(false, model);
        for (look, graph) in &looks {
            let a = gathering.render(graph, 150, 110).expect("gathering frame");
            let b = loading.render(graph, 150, 110).expect("loading frame");
            let differ = a
                .image
                .pixels
                .iter()
                .zip(&b.image.pixels)
                .filter(|(p, q)| p != q)
                .count();
            assert_eq!(
                differ, 0,
                "{look}: {differ} pixels differ between gathers and loads"
            );
        }
    }
}
