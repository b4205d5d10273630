//! No wgpu error ends in a panic or an abort: a failing pipeline, a frame over the memory
//! budget and an image too large for one readback buffer are errors that name what went
//! wrong (the node, the estimate), and the renderer keeps working afterwards.

mod common;

use std::process::Command;

use inkgraph::graph::{load_str, Catalog, NodeSpec, ParamSet, SocketSpec, SocketType};
use inkgraph::nodes::registry;
use inkgraph::runtime::{
    Gpu, KindCatalog, NodeKind, PassContext, Renderer, RuntimeError, UniformBytes,
};

inkgraph::uniform_struct! {
    /// The test kinds' uniform: `Params` in `NAN_WGSL`, and 16 bytes as dilate's.
    struct Settings {
        settings: [f32; 4],
    }
}

/// A kind whose pipeline names a fragment entry point its shader does not have: wgpu
/// rejects the pipeline with a validation error, which by default panics.
struct BrokenPipeline;

static BROKEN_SPEC: NodeSpec = NodeSpec {
    kind: "broken_pipeline",
    doc: "test kind: its pipeline is invalid",
    inputs: &[SocketSpec::required(
        "color",
        SocketType::Color,
        "any colour",
    )],
    outputs: &[SocketSpec::required(
        "color",
        SocketType::Color,
        "never written",
    )],
    params: &[],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

impl NodeKind for BrokenPipeline {
    fn spec(&self) -> &'static NodeSpec {
        &BROKEN_SPEC
    }

    // A borrowed shader with the same bindings (a uniform, one texture) and no pointwise
    // module: a pointwise kind would have to use the default pass.
    fn wgsl(&self) -> Option<&'static str> {
        Some(include_str!("../shaders/dilate.wgsl"))
    }

    fn uniform(&self, _params: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Settings { settings: [0.0; 4] })
    }

    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        ctx.fullscreen("fs_no_such_entry_point")
    }
}

/// The registry plus one test kind, for the checker and the renderer.
struct Plus(&'static dyn NodeKind);

impl Catalog for Plus {
    fn spec(&self, kind: &str) -> Option<&'static NodeSpec> {
        if kind == self.0.spec().kind {
            return Some(self.0.spec());
        }
        Catalog::spec(registry(), kind)
    }

    fn kinds(&self) -> Vec<&'static str> {
        let mut kinds = registry().kinds();
        kinds.push(self.0.spec().kind);
        kinds
    }
}

impl KindCatalog for Plus {
    fn implementation(&self, kind: &str) -> Option<&'static dyn NodeKind> {
        if kind == self.0.spec().kind {
            return Some(self.0);
        }
        registry().implementation(kind)
    }
}

static WITH_BROKEN: Plus = Plus(&BrokenPipeline);
static WITH_NAN: Plus = Plus(&NanAt57);

fn renderer(kinds: &'static dyn KindCatalog) -> Renderer {
    let gpu = Gpu::headless().unwrap_or_else(|e| panic!("no GPU adapter: {e}"));
    Renderer::new(gpu, inkgraph::defaults::model(), kinds).expect("renderer")
}

#[test]
fn a_failing_pipeline_is_an_error_naming_its_node_and_the_renderer_recovers() {
    let graph = load_str(
        r#"(version: 1, nodes: {
            "scene": (kind: "scene"),
            "oops": (kind: "broken_pipeline"),
        }, links: ["scene.albedo -> oops.color"], output: "oops.color")"#,
        std::path::Path::new("<broken>"),
        &WITH_BROKEN,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = renderer(&WITH_BROKEN);
    let error = match renderer.render(&graph, 32, 32) {
        Ok(_) => panic!("an invalid pipeline rendered"),
        Err(e) => e,
    };
    assert!(
        matches!(&error, RuntimeError::NodeGpu { node, .. } if node == "oops"),
        "{error:?}"
    );
    assert!(
        error.to_string().contains("fs_no_such_entry_point"),
        "{error}"
    );
    // Nothing is left half-done: a good graph renders on the same renderer.
    let good = common::graph(
        r#"(version: 1, nodes: { "scene": (kind: "scene") }, links: [], output: "scene.albedo")"#,
    );
    let frame = renderer
        .render(&good, 32, 32)
        .expect("a good frame after the error");
    assert!(frame.image.pixels.iter().any(|p| p[3] > 0.5));
}

#[test]
fn a_frame_over_the_memory_budget_is_refused_with_the_estimate() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = renderer(registry());
    renderer.set_memory_budget(1 << 20);
    let error = match renderer.render(&graph, 256, 256) {
        Ok(_) => panic!("a frame of several MiB passed a 1 MiB budget"),
        Err(e) => e,
    };
    let text = error.to_string();
    assert!(matches!(error, RuntimeError::Memory(_)), "{error:?}");
    assert!(
        text.contains("256x256")
            && text.contains("budget of 1.00 MiB")
            && text.contains("--max-memory"),
        "{text}"
    );
    // Under a budget that fits, the same renderer renders.
    renderer.set_memory_budget(inkgraph::runtime::DEFAULT_MEMORY_BUDGET);
    renderer.render(&graph, 32, 32).expect("within budget");
}

/// Guards the scratch targets' part of the memory estimate (`NodeKind::scratch_bytes`:
/// here the light's depth map), which the budget test above cannot tell from the
/// textures: at 64×64 the frame's textures and readback are well under 1 MiB, and a
/// 4096² light map (the resolution's maximum) is 64 MiB by itself. Checked by leaving
/// `scratch` out of the total in `check_memory`: the large map then rendered.
#[test]
fn a_light_map_over_the_memory_budget_is_refused_with_its_scratch_figure() {
    let mut graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = renderer(registry());
    renderer.set_memory_budget(64 << 20);
    graph
        .set_param("shadow", "resolution", "4096")
        .expect("resolution");
    let error = match renderer.render(&graph, 64, 64) {
        Ok(_) => panic!("a 64 MiB light map passed a 64 MiB budget"),
        Err(e) => e,
    };
    assert!(matches!(error, RuntimeError::Memory(_)), "{error:?}");
    let text = error.to_string();
    let (scratch, unit) = scratch_figure(&text);
    assert!(scratch > 0.0, "{text}");
    assert_eq!(unit, "MiB", "64 MiB of scratch reads in MiB: {text}");
    // A 512² map (1 MiB) fits the same budget.
    graph
        .set_param("shadow", "resolution", "512")
        .expect("resolution");
    renderer.render(&graph, 64, 64).expect("within budget");
}

/// The scratch figure of a memory error and its unit: "…, 64.02 MiB of scratch
/// targets, …" has them before the words.
fn scratch_figure(text: &str) -> (f64, String) {
    let head = text
        .split(" of scratch targets")
        .next()
        .filter(|head| head.len() < text.len())
        .unwrap_or_else(|| panic!("no scratch figure in: {text}"));
    let mut words = head.rsplit(' ');
    let (unit, figure) = (words.next(), words.next());
    let figure = figure
        .and_then(|f| f.parse().ok())
        .unwrap_or_else(|| panic!("no scratch figure in: {text}"));
    (figure, unit.unwrap_or_default().to_string())
}

/// Guards the scene's part of the scratch figure: its rest-position pass borrows a
/// depth and a packed target of its own (12 bytes a pixel more) only in frames that
/// read `rest_position`, so a frame that does not is not refused for it. Checked
/// against the estimate before, which counted 24 bytes a pixel in every frame: the
/// albedo frame's figure was 24 MiB.
#[test]
fn the_scene_counts_its_rest_position_pass_only_in_frames_that_read_it() {
    let mut renderer = renderer(registry());
    renderer.set_memory_budget(1 << 20);
    let mut scratch = |output: &str| {
        let graph = common::scene_only(output, "");
        match renderer.render(&graph, 1024, 1024) {
            Ok(_) => panic!("a 1024² frame of {output} passed a 1 MiB budget"),
            Err(e) => scratch_figure(&e.to_string()),
        }
    };
    assert_eq!(scratch("albedo"), (12.0, "MiB".to_string()));
    assert_eq!(scratch("rest_position"), (24.0, "MiB".to_string()));
}

#[test]
fn an_impossible_size_is_refused_before_anything_is_allocated_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    for args in [
        &["render", "--size", "16384x16384", "-o", "big.png"][..],
        &[
            "render",
            "--size",
            "4096x4096",
            "--max-memory",
            "64M",
            "-o",
            "big.png",
        ][..],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .expect("run inkgraph");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(
            !err.contains("panicked") && !err.contains("memory allocation"),
            "{err}"
        );
        assert!(
            err.contains(" GiB") || err.contains(" MiB"),
            "{args:?}: {err}"
        );
        assert!(!dir.path().join("big.png").exists());
    }
}

#[test]
fn max_memory_rejects_sizes_that_are_not_sizes() {
    let out = Command::new(env!("CARGO_BIN_EXE_inkgraph"))
        .args(["render", "--max-memory", "lots"])
        .output()
        .expect("run inkgraph");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("512M or 4G"), "{err}");
}

#[test]
fn a_lost_device_is_an_error_not_an_abort() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = renderer(registry());
    renderer
        .render(&graph, 16, 16)
        .expect("a frame before the loss");
    renderer.gpu().device.destroy();
    match renderer.render(&graph, 16, 16) {
        Err(RuntimeError::DeviceLost(reason)) => assert!(!reason.is_empty()),
        Err(other) => panic!("expected a device-lost error, got {other:?}"),
        Ok(_) => panic!("rendered on a destroyed device"),
    }
}

#[test]
fn a_g_buffer_beyond_the_adapters_target_limits_is_an_error_naming_the_scene() {
    // WebGL2's downlevel limits: 4 colour targets, 32 bytes per sample. A graph reading
    // every scene output needs 6 targets (41 bytes) in the G-buffer pass.
    let mut gpu = Gpu::headless().unwrap_or_else(|e| panic!("no GPU adapter: {e}"));
    gpu.targets.max_attachments = 4;
    gpu.targets.max_bytes_per_sample = 32;
    let mut renderer =
        Renderer::new(gpu, inkgraph::defaults::model(), registry()).expect("renderer");
    let graph = common::graph(
        r#"(version: 1, nodes: {
            "scene": (kind: "scene"),
            "lighting": (kind: "lighting"),
            "shadow": (kind: "shadow_map"),
            "lines": (kind: "outline_depth"),
            "lines2": (kind: "outline_depth"),
            "raw": (kind: "linear_depth"),
            "ink": (kind: "ink"),
            "ink2": (kind: "ink"),
            "ink3": (kind: "ink"),
        }, links: [
            "scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal",
            "scene.position -> lighting.position", "scene.position -> shadow.position",
            "scene.normal -> shadow.normal", "shadow.shadow -> lighting.shadow",
            "scene.zbuffer -> raw.zbuffer", "raw.depth -> lines.depth",
            "scene.depth -> lines2.depth", "lighting.color -> ink.color",
            "lines.outline -> ink.mask", "ink.color -> ink2.color",
            "lines2.outline -> ink2.mask", "ink2.color -> ink3.color",
            "scene.mask -> ink3.mask",
        ], output: "ink3.color")"#,
    );
    let error = match renderer.render(&graph, 32, 32) {
        Ok(_) => panic!("six targets passed a four-target limit"),
        Err(e) => e,
    };
    let text = error.to_string();
    assert!(
        matches!(&error, RuntimeError::Limits { node, .. } if node == "scene"),
        "{error:?}"
    );
    assert!(text.contains("allows 4 targets and 32 bytes"), "{text}");
}

/// A kind that writes its first parameter slot (a NaN here) at pixel (5, 7) and copies
/// its input elsewhere.
struct NanAt57;

static NAN_SPEC: NodeSpec = NodeSpec {
    kind: "nan_at_5_7",
    doc: "test kind: one NaN texel",
    inputs: &[SocketSpec::required(
        "color",
        SocketType::Color,
        "any colour",
    )],
    outputs: &[SocketSpec::required(
        "color",
        SocketType::Color,
        "the input, NaN at (5, 7)",
    )],
    params: &[],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

const NAN_WGSL: &str = r#"
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of}
struct Params { settings: vec4<f32> }
@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var color_in: texture_2d<f32>;
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}
@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = pixel_of(in.clip);
    let c = textureLoad(color_in, p, 0);
    return select(c, vec4<f32>(params.settings.x), p.x == 5 && p.y == 7);
}
"#;

impl NodeKind for NanAt57 {
    fn spec(&self) -> &'static NodeSpec {
        &NAN_SPEC
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(NAN_WGSL)
    }

    fn uniform(&self, _params: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Settings {
            settings: [f32::NAN, 0.0, 0.0, 0.0],
        })
    }
}

#[test]
fn check_finite_names_the_node_socket_and_pixel_of_a_nan() {
    let graph = load_str(
        r#"(version: 1, nodes: {
            "scene": (kind: "scene"),
            "bad": (kind: "nan_at_5_7"),
            "gamma": (kind: "gamma"),
        }, links: ["scene.albedo -> bad.color", "bad.color -> gamma.color"], output: "gamma.color")"#,
        std::path::Path::new("<nan>"),
        &WITH_NAN,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = renderer(&WITH_NAN);
    // Unchecked, the NaN goes unnoticed (gamma's safe pow even hides it in the image).
    let bad = inkgraph::graph::Endpoint {
        node: "bad".to_string(),
        socket: "color".to_string(),
    };
    let frame = renderer
        .frame(&graph, 16, 16, &[bad])
        .expect("unchecked frame");
    let image = renderer.read_back(&frame.outputs[0]).expect("read back");
    assert!(image.at(5, 7).iter().any(|v| v.is_nan()));
    renderer
        .render(&graph, 16, 16)
        .expect("an unchecked frame succeeds");
    renderer.set_check_finite(true);
    let error = match renderer.render(&graph, 16, 16) {
        Ok(_) => panic!("the NaN went unnoticed"),
        Err(e) => e,
    };
    match &error {
        RuntimeError::NonFinite {
            node,
            socket,
            x,
            y,
            count,
        } => {
            // The first node whose output holds it, not the later ones it flows into.
            assert_eq!((node.as_str(), socket.as_str()), ("bad", "color"));
            assert_eq!((*x, *y), (5, 7));
            assert_eq!(*count, 1);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert!(error.to_string().contains("pixel (5, 7)"), "{error}");
}
