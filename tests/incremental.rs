//! Incremental frames: a node re-runs only when its parameters, its inputs, the scene or
//! the camera changed; everything else is served from the outputs kept from last frame.

mod common;

use inkgraph::graph::{Graph, ParamSpec, ParamType, Value};
use inkgraph::nodes::registry;
use inkgraph::runtime::FrameStats;
use inkgraph::scene::procedural::default_scene;

fn states(stats: &FrameStats) -> Vec<(String, &'static str)> {
    stats
        .nodes
        .iter()
        .map(|n| (n.id.clone(), n.state.name()))
        .collect()
}

fn state_of(stats: &FrameStats, id: &str) -> &'static str {
    stats
        .node(id)
        .unwrap_or_else(|| panic!("{id} listed"))
        .state
        .name()
}

#[test]
fn a_second_identical_frame_runs_no_pass_and_gives_the_same_image() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    renderer.set_incremental(true);
    let first = renderer.render(&graph, 48, 48).expect("first frame");
    assert!(first.stats.passes >= 3);
    let second = renderer.render(&graph, 48, 48).expect("second frame");
    assert_eq!(second.stats.passes, 0, "{:?}", states(&second.stats));
    assert!(
        second.stats.nodes.iter().all(|n| n.state == "cached"),
        "{:?}",
        states(&second.stats)
    );
    assert_eq!(first.image.pixels, second.image.pixels);
}

/// Whether a node's state says it was rendered this frame: its own pass, or in a fused
/// group's.
fn reran(state: &str) -> bool {
    state == "ran" || state == "fused"
}

#[test]
fn changing_a_late_parameter_reruns_only_that_node_and_its_downstream() {
    let mut graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    renderer.set_incremental(true);
    renderer.render(&graph, 48, 48).expect("first frame");
    graph.set_param("gamma", "mode", "srgb").expect("set");
    let frame = renderer.render(&graph, 48, 48).expect("after gamma change");
    assert_eq!(state_of(&frame.stats, "scene"), "cached");
    assert_eq!(state_of(&frame.stats, "lighting"), "cached");
    // gamma re-runs in its fused group (cel to gamma): one pass, over the depth of the
    // model the frame before drew (same camera), which lets it shade the model's
    // pixels only; then the antialias blends the silhouette over its kept coverage:
    // one pass more.
    assert!(reran(state_of(&frame.stats, "gamma")));
    assert_eq!(state_of(&frame.stats, "antialias"), "ran");
    assert_eq!(frame.stats.passes, 2);
    let fresh = common::render(&graph, default_scene(), 48);
    assert_eq!(
        frame.image.pixels, fresh.image.pixels,
        "over the kept depth"
    );

    graph.set_param("lighting", "ambient", "0.5").expect("set");
    let frame = renderer
        .render(&graph, 48, 48)
        .expect("after lighting change");
    assert_eq!(state_of(&frame.stats, "scene"), "cached");
    assert!(reran(state_of(&frame.stats, "lighting")));
    assert!(
        reran(state_of(&frame.stats, "gamma")),
        "downstream of a changed node re-runs"
    );
}

#[test]
fn a_camera_or_size_change_reruns_everything_and_matches_a_fresh_render() {
    let mut graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    renderer.set_incremental(true);
    renderer.render(&graph, 48, 48).expect("first frame");
    graph.set_param("scene", "rotate", "0,30,0").expect("set");
    let frame = renderer.render(&graph, 48, 48).expect("rotated");
    assert!(
        frame.stats.nodes.iter().all(|n| reran(n.state.name())),
        "{:?}",
        states(&frame.stats)
    );
    let fresh = common::render(&graph, default_scene(), 48);
    assert_eq!(
        frame.image.pixels, fresh.image.pixels,
        "incremental and one-shot renders agree"
    );
    let resized = renderer.render(&graph, 40, 48).expect("resized");
    assert!(resized.stats.nodes.iter().all(|n| reran(n.state.name())));
}

/// Renders `graph` incrementally, changes one parameter, renders again: the node must
/// re-run (its cache key holds the parameter even where it never reaches a uniform),
/// and the image must equal a one-shot render of the changed graph.
fn a_change_reruns(mut graph: inkgraph::graph::Graph, node: &str, param: &str, value: &str) {
    let mut renderer = common::renderer(default_scene());
    renderer.set_incremental(true);
    let before = renderer.render(&graph, 48, 48).expect("first frame");
    graph.set_param(node, param, value).expect("set");
    let after = renderer.render(&graph, 48, 48).expect("second frame");
    assert!(
        reran(state_of(&after.stats, node)),
        "{node}.{param}={value}: {:?}",
        states(&after.stats)
    );
    let fresh = common::render(&graph, default_scene(), 48);
    assert_eq!(
        after.image.pixels, fresh.image.pixels,
        "{node}.{param}={value}: incremental and one-shot renders agree"
    );
    assert_ne!(
        before.image.pixels, after.image.pixels,
        "{node}.{param}={value} changes the image"
    );
}

/// A 16² grey image of mean about `level` in `dir` (a paper texture): its name, as a
/// graph whose folder is `dir` names it.
fn paper_image(dir: &std::path::Path, name: &str, level: u8) -> String {
    let path = dir.join(name);
    image::GrayImage::from_fn(16, 16, |x, y| {
        image::Luma([level.wrapping_add((x * 7 + y * 3) as u8)])
    })
    .save(&path)
    .expect("png");
    name.to_owned()
}

#[test]
fn dilate_passes_shadow_resolution_and_the_paper_texture_are_in_the_cache_key() {
    let sketch = inkgraph::defaults::graph().expect("default graph");
    a_change_reruns(sketch.clone(), "thicken", "passes", "4");
    a_change_reruns(sketch.clone(), "shadow", "resolution", "256");

    // Two paper images that differ: switching the path must re-run the paper node.
    let dir = tempfile::tempdir().expect("tempdir");
    let (light, dark) = (
        paper_image(dir.path(), "light.png", 230),
        paper_image(dir.path(), "dark.png", 60),
    );
    let mut graph = sketch;
    // The paths are relative to the graph's folder, where image files must be.
    graph.base_dir = Some(dir.path().to_path_buf());
    graph.set_param("paper", "texture", &light).expect("set");
    a_change_reruns(graph, "paper", "texture", &dark);
}

/// A value of parameter `spec` other than `value`, in its range and far enough from it
/// to change what the node draws (a quarter of it, or a fiftieth of the range from 0),
/// as the text `Graph::set_param` checks; each option of a choice in turn; `paper`, a
/// path's other value.
fn other_values(spec: &ParamSpec, value: &Value, paper: &str) -> Vec<String> {
    let moved = |v: f32, min: f32, max: f32| {
        let span = max - min;
        let step = if v == 0.0 {
            span * 0.02
        } else {
            v.abs() * 0.25
        }
        .min(span * 0.25);
        if v + step <= max {
            v + step
        } else {
            v - step
        }
    };
    match (&spec.ty, value) {
        (ParamType::Float { min, max, .. }, Value::Float(v)) => {
            vec![moved(*v, *min, *max).to_string()]
        }
        (ParamType::Int { min, max, .. }, Value::Int(v)) => {
            let step = ((v.abs() as f32 * 0.25).round() as i32).max(1);
            let moved = if v + step <= *max { v + step } else { v - step };
            vec![moved.max(*min).to_string()]
        }
        (ParamType::Bool { .. }, Value::Bool(b)) => vec![(!b).to_string()],
        (ParamType::Choice { options, .. }, Value::Choice(c)) => options
            .iter()
            .filter(|o| *o != c)
            .map(|o| format!("{o:?}"))
            .collect(),
        (ParamType::Vec3 { min, max, .. }, Value::Vec3(v)) => {
            let [x, y, z] = v.map(|c| moved(c, *min, *max));
            vec![format!("[{x}, {y}, {z}]")]
        }
        (ParamType::Path, Value::Path(p)) => {
            vec![format!("{:?}", if p.is_empty() { paper } else { "" })]
        }
        (ty, value) => panic!("{}: a {value:?} for a {ty:?}", spec.name),
    }
}

/// One frame's inputs besides the graph: the model (by index), size and supersampling.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Setting {
    model: usize,
    size: u32,
    supersample: u32,
}

/// The two modes a renderer keeps things in between frames: incremental (the editor's)
/// and one-shot (`render --frames`). Each fuses differently (`Fusion::InTrees` and
/// `Fusion::Shared`), so a frame is compared with a fresh renderer's of its own mode.
const MODES: [bool; 2] = [true, false];

/// A frame's pixels in each of [`MODES`].
type Frames = [Vec<[f32; 4]>; 2];

/// A renderer of each of [`MODES`] that keeps things across frames, each frame of which
/// must equal the frame of a renderer made for it alone on the same device.
struct Kept {
    gpu: inkgraph::runtime::Gpu,
    models: Vec<inkgraph::scene::Model>,
    renderers: [inkgraph::runtime::Renderer; 2],
    setting: Setting,
    fresh_frames: usize,
}

impl Kept {
    fn new(models: Vec<inkgraph::scene::Model>) -> Kept {
        let gpu = inkgraph::runtime::Gpu::headless()
            .unwrap_or_else(|e| panic!("no GPU adapter for the render tests: {e}"));
        let renderers = MODES.map(|incremental| {
            let mut renderer =
                inkgraph::runtime::Renderer::new(gpu.clone(), models[0].clone(), registry())
                    .expect("renderer");
            renderer.set_incremental(incremental);
            renderer
        });
        Kept {
            gpu,
            models,
            renderers,
            setting: Setting {
                model: 0,
                size: 64,
                supersample: 1,
            },
            fresh_frames: 0,
        }
    }

    /// The frames of `graph` at `setting` from renderers of their own, one per mode; an
    /// error where the frame cannot be made.
    fn fresh(&mut self, graph: &Graph, setting: Setting) -> Result<Frames, String> {
        let mut frame = |incremental| {
            self.fresh_frames += 1;
            let mut renderer = inkgraph::runtime::Renderer::new(
                self.gpu.clone(),
                self.models[setting.model].clone(),
                registry(),
            )
            .expect("renderer");
            renderer.set_incremental(incremental);
            renderer
                .set_supersample(setting.supersample)
                .expect("supersample");
            renderer
                .render(graph, setting.size, setting.size)
                .map(|f| f.image.pixels)
                .map_err(|e| e.to_string())
        };
        Ok([frame(MODES[0])?, frame(MODES[1])?])
    }

    /// Renders `graph` at `setting` on each kept renderer and asserts its frame equals
    /// `expected`'s of its mode ([`Kept::fresh`]) bit for bit.
    fn check(&mut self, what: &str, graph: &Graph, setting: Setting, expected: &Frames) {
        for ((renderer, incremental), expected) in
            self.renderers.iter_mut().zip(MODES).zip(expected)
        {
            let mode = if incremental {
                "incremental"
            } else {
                "one-shot"
            };
            if setting.model != self.setting.model {
                renderer.set_model(self.models[setting.model].clone());
            }
            renderer
                .set_supersample(setting.supersample)
                .expect("supersample");
            let got = renderer
                .render(graph, setting.size, setting.size)
                .unwrap_or_else(|e| panic!("{what}, {mode}: {e}"))
                .image
                .pixels;
            let off = got
                .iter()
                .zip(expected)
                .flat_map(|(a, b)| (0..4).filter(move |&c| a[c].to_bits() != b[c].to_bits()))
                .count();
            assert_eq!(
                off, 0,
                "{what}: values of the {mode} frame that differ from a fresh renderer's"
            );
        }
        self.setting = setting;
    }

    /// Asserts each kept renderer refuses `graph` at the current setting, as a fresh
    /// one did.
    fn refuses(&mut self, what: &str, graph: &Graph) {
        let size = self.setting.size;
        for renderer in &mut self.renderers {
            assert!(renderer.render(graph, size, size).is_err(), "{what}");
        }
    }
}

/// Every input a kept thing depends on, changed one at a time, against the key it is
/// kept under: each node's cached outputs (`node_key`), the uniform backgrounds' clears,
/// the kept backgrounds (`background_key`), the light's map (`shadow_map`'s key in the
/// image cache), the paper's image and baked grain, the kept cover depth and the
/// model's regions (the frame version), pipelines and bind groups (their key structs
/// and generated text). From a base state rendered three times (so its backgrounds are
/// kept and then copied in), each parameter of each node in turn takes another value
/// (every option of a choice), then the model, the size and the supersampling; every
/// frame of the kept renderers, the changed one and the one back at the base, must
/// equal a fresh renderer's. A key that misses an input serves what was kept for the
/// old value: checked by leaving the clears of earlier uniform backgrounds (`inputs`)
/// out of `background_key` (the second test fails at `lighting.background`), the
/// resolution (`side`) out of the light map's key (the second fails at
/// `shadow.resolution`), `frame_version` out of `node_key`, or the model's version out
/// of the frame version (both fail at the model changed inside its bounds: the camera
/// is a parameter of the scene node, in its key anyway), and the kept cover depth or
/// the model's regions reused whatever their frame version (both fail at
/// `scene.camera`), and a uniform background's clear found once whatever its pass's
/// key (the second fails at `lighting.background`).
fn every_input_is_in_the_key_it_is_kept_under(mut graph: Graph) {
    let dir = tempfile::tempdir().expect("tempdir");
    let paper = paper_image(dir.path(), "paper.png", 200);
    graph.base_dir = Some(dir.path().to_path_buf());
    // The Fox, the Fox shrunk inside the same bounds (the same camera, light and
    // frame uniforms: only the model's version tells them apart), another model.
    let fox = common::fox();
    let mut shrunk = fox.clone();
    let centre = fox.bounds.center();
    for v in &mut shrunk.vertices {
        v.position = (centre + (glam::Vec3::from(v.position) - centre) * 0.8).into();
    }
    let mut kept = Kept::new(vec![fox, shrunk, default_scene()]);
    let base = kept.setting;
    let expected = kept.fresh(&graph, base).expect("the base frame");
    for frame in 0..3 {
        kept.check(&format!("base frame {frame}"), &graph, base, &expected);
    }
    let mut ids: Vec<&String> = graph.nodes.keys().collect();
    ids.sort();
    for id in ids {
        for spec in graph.nodes[id].spec.params {
            let value = graph.nodes[id].params.get(spec.name);
            for text in other_values(spec, value, &paper) {
                let what = format!("{id}.{} = {text}", spec.name);
                let mut changed = graph.clone();
                changed
                    .set_param(id, spec.name, &text)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                match kept.fresh(&changed, base) {
                    Ok(frame) => kept.check(&what, &changed, base, &frame),
                    // A choice the model cannot take (a file camera on a model without
                    // one): the kept renderers refuse it too.
                    Err(_) => kept.refuses(&what, &changed),
                }
                kept.check(&format!("back from {what}"), &graph, base, &expected);
            }
        }
    }
    for (what, setting) in [
        (
            "the model changed inside its bounds",
            Setting { model: 1, ..base },
        ),
        ("another model", Setting { model: 2, ..base }),
        ("another size", Setting { size: 72, ..base }),
        (
            "supersampled",
            Setting {
                supersample: 2,
                ..base
            },
        ),
    ] {
        let frame = kept.fresh(&graph, setting).expect(what);
        kept.check(what, &graph, setting, &frame);
        kept.check(&format!("back from {what}"), &graph, base, &expected);
    }
    println!("{} fresh frames", kept.fresh_frames);
}

#[test]
fn every_input_of_sketch_is_in_the_key_it_is_kept_under() {
    // As shipped: the paper at opacity 1 hides the lines off the model, so the last
    // pass's kept background is never drawn again (until the opacity moves).
    every_input_is_in_the_key_it_is_kept_under(common::preset("sketch.ron"));
}

#[test]
fn every_input_of_a_kept_background_over_a_cleared_one_is_in_its_key() {
    // sketch.ron inking the light's colour: lighting runs as a group of its own, its
    // background one value cleared to, from which the last group's kept background is
    // drawn (`tests/fusion.rs`: a_kept_background_is_drawn_again_when_an_earlier_clear_changes).
    every_input_is_in_the_key_it_is_kept_under(common::sketch_inking_the_light());
}
