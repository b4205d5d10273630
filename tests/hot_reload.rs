//! Shader hot reload in the runtime: shaders read from a folder replace the embedded
//! ones; a change re-runs the nodes with the new code; a broken file is refused with its
//! file and line, and the last good pipelines keep rendering.

mod common;

use inkgraph::runtime::ShaderOverrides;

const GAMMA_APPLY: &str = "    let inv = 1.0 / params.gamma;";
/// A gamma that paints everything pure red: easy to see in the image.
const RED_GAMMA: &str = "    return Out(vec4<f32>(1.0, 0.0, 0.0, 1.0));";

fn red_fraction(image: &inkgraph::runtime::Image) -> f64 {
    let red = image
        .pixels
        .iter()
        .filter(|p| p[0] > 0.99 && p[1] < 0.01 && p[2] < 0.01)
        .count();
    red as f64 / image.pixels.len() as f64
}

#[test]
fn an_edited_shader_takes_effect_and_a_broken_one_keeps_the_last_good_pipelines() {
    let (_guard, shaders) = common::shaders_copy();
    let graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(inkgraph::defaults::model());
    renderer.set_incremental(true);
    let before = renderer.render(&graph, 48, 48).expect("render").image;
    assert!(red_fraction(&before) < 0.01);

    // The checkout's own files: the same shaders as the embedded ones, the same image.
    let same = ShaderOverrides::read_dir(&shaders).expect("read shaders");
    assert!(renderer.set_shaders(same.clone()).expect("compose"));
    let again = renderer.render(&graph, 48, 48).expect("render");
    assert_eq!(again.image.pixels, before.pixels);
    assert!(again.stats.passes > 0, "a reload re-runs the nodes");
    assert!(!renderer.set_shaders(same).expect("compose"), "no change");

    // An edit in a pointwise module reaches its (fused) pass.
    let gamma = shaders.join("pointwise/gamma.wgsl");
    common::edit_file(&gamma, GAMMA_APPLY, &format!("{RED_GAMMA}\n{GAMMA_APPLY}"));
    let red = ShaderOverrides::read_dir(&shaders).expect("read shaders");
    assert!(renderer.set_shaders(red).expect("the edit composes"));
    let edited = renderer.render(&graph, 48, 48).expect("render").image;
    assert!(red_fraction(&edited) > 0.99, "{}", red_fraction(&edited));

    // A syntax error: refused with file and line; rendering goes on as before.
    let cel = shaders.join("pointwise/cel_quantize.wgsl");
    common::edit_file(&cel, "fn apply(params", "oops fn apply(params");
    let broken = ShaderOverrides::read_dir(&shaders).expect("read shaders");
    let error = renderer
        .set_shaders(broken)
        .expect_err("a broken shader is refused")
        .to_string();
    assert!(
        error.contains("shaders/pointwise/cel_quantize.wgsl:"),
        "{error}"
    );
    // naga_oil's report points at the line: "┌─ shaders/pointwise/cel_quantize.wgsl:LINE:COLUMN".
    let line = error
        .split("┌─ shaders/pointwise/cel_quantize.wgsl:")
        .nth(1)
        .and_then(|rest| rest.split(':').next())
        .and_then(|n| n.trim().parse::<usize>().ok());
    let expected = std::fs::read_to_string(&cel)
        .expect("read")
        .lines()
        .position(|l| l.contains("oops"))
        .map(|i| i + 1);
    assert_eq!(line, expected, "{error}");
    let kept = renderer.render(&graph, 48, 48).expect("render").image;
    assert_eq!(
        kept.pixels, edited.pixels,
        "the last good shaders keep running"
    );
}

#[test]
fn a_broken_shared_module_is_refused_too() {
    let (_guard, shaders) = common::shaders_copy();
    common::edit_file(&shaders.join("shared/safe.wgsl"), "fn ", "fn fn ");
    let mut renderer = common::renderer(inkgraph::defaults::model());
    let error = renderer
        .set_shaders(ShaderOverrides::read_dir(&shaders).expect("read"))
        .expect_err("refused")
        .to_string();
    assert!(error.contains("shaders/shared/safe.wgsl"), "{error}");
    let graph = inkgraph::defaults::graph().expect("default graph");
    renderer
        .render(&graph, 16, 16)
        .expect("the embedded shaders still render");
}

#[test]
fn a_pass_without_an_entry_point_the_runtime_builds_from_is_refused_by_name() {
    // A copy of shaders/ from an older version lacks the newer entry points: refused at
    // reload, naming the file and the entry, not taken and failing at the next frame.
    let (_guard, shaders) = common::shaders_copy();
    let graph = inkgraph::graph::load_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/sketch.ron"),
        inkgraph::nodes::registry(),
    )
    .expect("sketch.ron");
    let mut renderer = common::renderer(inkgraph::defaults::model());
    let before = renderer.render(&graph, 40, 40).expect("render").image;
    common::edit_file(
        &shaders.join("dilate.wgsl"),
        "fn fs_main(",
        "fn fs_main_renamed(",
    );
    let error = renderer
        .set_shaders(ShaderOverrides::read_dir(&shaders).expect("read"))
        .expect_err("refused")
        .to_string();
    assert!(
        error.contains("shaders/dilate.wgsl") && error.contains("`fs_main` (fragment)"),
        "{error}"
    );
    assert!(
        !error.contains("fs_marked"),
        "only the missing entry: {error}"
    );
    let after = renderer.render(&graph, 40, 40).expect("render").image;
    assert_eq!(
        after.pixels, before.pixels,
        "the last good shaders keep running"
    );
}
