//! Pass fusion: pointwise chains planned as one pass (no GPU), the generated WGSL, the
//! uniform layouts the fused passes rely on, and fused frames equal to unfused ones.

mod common;

use inkgraph::graph::{Graph, SocketType};
use inkgraph::nodes::registry;
use inkgraph::plan::{Fusion, GroupLimits, Plan};
use inkgraph::runtime::{
    fusable, generate, positions_read_as_depth, resolve_kinds, storage_class, values_drawn, Kinds,
    NodeKind, RenderedFrame, ShaderComposer,
};

/// Which nodes may fuse, as the runtime decides on an adapter that renders 32-bit floats.
fn pointwise(graph: &Graph) -> impl Fn(&str) -> bool + '_ {
    let kinds = kinds(graph);
    move |id: &str| fusable(graph, &kinds, true, id)
}

fn kinds(graph: &Graph) -> Kinds<'_> {
    resolve_kinds(graph, registry()).expect("kinds")
}

fn fused(graph: &Graph) -> Plan {
    fused_as(graph, Fusion::InTrees)
}

fn fused_as(graph: &Graph, fusion: Fusion) -> Plan {
    from_depth(
        graph,
        Plan::build(graph, 64, 64, 8192, &storage_class).expect("plan"),
    )
    .fused(
        &pointwise(graph),
        (fusion, GroupLimits::webgpu_default()),
        &storage_class,
    )
}

/// [`Plan::positions_from_depth`] as the runtime calls it, before fusion.
fn from_depth(graph: &Graph, plan: Plan) -> Plan {
    positions_read_as_depth(graph, plan, &kinds(graph))
}

/// [`Plan::drawn`] as the runtime calls it: the values of a surface kind (the scene)
/// with one value off the model.
fn drawn(graph: &Graph, plan: Plan) -> Plan {
    values_drawn(graph, plan, &kinds(graph), true)
}

/// Node ids of each group, in order.
fn groups(plan: &Plan) -> Vec<Vec<&str>> {
    plan.groups
        .iter()
        .map(|g| {
            plan.steps[g.members.clone()]
                .iter()
                .map(|s| s.node.as_str())
                .collect()
        })
        .collect()
}

const CHAIN: &str = r#"(
    version: 1,
    nodes: {
        "scene": (kind: "scene"),
        "lighting": (kind: "lighting"),
        "cel": (kind: "cel_quantize"),
        "tone": (kind: "tone_map"),
        "gamma": (kind: "gamma", params: { "mode": "srgb" }),
    },
    links: [
        "scene.albedo -> lighting.albedo",
        "scene.normal -> lighting.normal",
        "scene.position -> lighting.position",
        "lighting.terms -> cel.terms",
        "scene.albedo -> tone.albedo",
        "cel.terms -> tone.terms",
        "tone.color -> gamma.color",
    ],
    output: "gamma.color",
)"#;

#[test]
fn a_pointwise_chain_is_planned_as_one_pass() {
    let plan = fused(&common::graph(CHAIN));
    assert_eq!(groups(&plan), [["lighting", "cel", "tone", "gamma"]]);
    // The intermediates live in registers: only the scene's reads and the output are
    // textures.
    let internal: Vec<&str> = (0..plan.resources.len())
        .filter(|r| plan.is_internal(*r))
        .map(|r| plan.resources[r].producer.node.as_str())
        .collect();
    assert_eq!(internal, ["lighting", "cel", "tone"]);
    // The group reads albedo and writes the output: they never share a texture.
    let output = &plan.resources[plan.output];
    for step in &plan.steps[plan.groups[0].members.clone()] {
        for rid in step.inputs.iter().flatten() {
            if !plan.is_internal(*rid) {
                assert_ne!(plan.resources[*rid].slot, output.slot, "{}", step.node);
            }
        }
    }
}

/// Each member's own resources, as the runtime passes them to `generate`.
fn kind_of(graph: &Graph) -> Box<dyn Fn(&str) -> &'static (dyn NodeKind + 'static) + '_> {
    Box::new(move |id: &str| {
        registry()
            .implementation(graph.nodes[id].spec.kind)
            .expect("kind")
    })
}

/// Each resource's value off the model, as the runtime passes it to `generate` (the
/// presets have one scene and one shadow map).
fn off_model<'a>(graph: &'a Graph, plan: &'a Plan) -> impl Fn(usize) -> Option<[f32; 4]> + 'a {
    move |rid| {
        let producer = &plan.resources[rid].producer;
        registry()
            .implementation(graph.nodes[&producer.node].spec.kind)
            .expect("kind")
            .hints()
            .off_model(&producer.socket)
    }
}

/// The generated WGSL of the plan's first group.
fn first_group_wgsl(graph: &Graph, plan: &Plan) -> String {
    group_pass(graph, plan, 0).wgsl
}

fn sketch() -> Graph {
    common::preset("sketch.ron")
}

/// The generated pass of group `g` of `plan`, as the runtime generates it.
fn group_pass(graph: &Graph, plan: &Plan, g: usize) -> inkgraph::runtime::Generated {
    generate(
        graph,
        plan,
        &plan.groups[g],
        &kind_of(graph),
        &off_model(graph, plan),
    )
}

#[test]
fn a_node_read_by_two_consumers_ends_its_group_of_in_trees() {
    // sketch.ron: lighting.terms feeds cel and hatch, so lighting roots a group of its
    // own (with the shadow lookup it alone reads); cel to gamma is one group. The
    // outline and its dilation are neighbourhood kinds and stay passes.
    let sketch = sketch();
    let plan = fused(&sketch);
    assert_eq!(
        groups(&plan),
        [
            vec!["shadow", "lighting"],
            vec![
                "cel",
                "hatch",
                "tone",
                "hatch_ink",
                "outline_ink",
                "paper",
                "gamma"
            ]
        ]
    );
    for id in ["scene", "outline", "thicken"] {
        let index = plan.steps.iter().position(|s| s.node == id).expect(id);
        assert_eq!(plan.group_of(index), None, "{id}");
    }
    // Shared groups (frames that keep nothing): the light terms stay in registers, read
    // by both cel and hatch, and the lookup and lighting join cel to gamma.
    let shared = fused_as(&sketch, Fusion::Shared);
    assert_eq!(
        groups(&shared),
        [vec![
            "shadow",
            "lighting",
            "cel",
            "hatch",
            "tone",
            "hatch_ink",
            "outline_ink",
            "paper",
            "gamma"
        ]]
    );
    let terms = shared
        .resources
        .iter()
        .position(|r| r.producer.node == "lighting")
        .expect("terms");
    assert!(shared.is_internal(terms), "the light terms have no texture");
}

#[test]
fn a_value_is_rounded_in_the_pass_only_where_a_threshold_downstream_could_tell() {
    // sketch.ron fused whole: the light terms go on to cel's levels and hatch's tests,
    // so they are rounded as their half-float texture would store them; cel's terms go
    // only through tone map, ink, paper and gamma (continuous), so neither they nor the
    // colours after them are. The 8-bit hatch ink keeps its range, unrounded.
    let sketch = sketch();
    let plan = fused_as(&sketch, Fusion::Shared);
    let g = plan
        .groups
        .iter()
        .position(|g| g.members.len() > 5)
        .expect("the look in one group");
    let code = group_pass(&sketch, &plan, g).wgsl;
    let main = &code[code.find("fn fs_main(").expect("fs_main")..];
    // The value a member's result is passed on as: the line after its call.
    let passed = |kind: &str| {
        let mut lines = main
            .lines()
            .skip_while(|l| !l.contains(&format!("{kind}::apply")));
        lines.next().unwrap_or_else(|| panic!("{kind} in {main}"));
        lines.next().expect("its value").to_string()
    };
    for (kind, value) in [
        ("shadow_map", "as_r8unorm(o_0.shadow)"),
        ("lighting", "as_rgba16f(o_1.terms)"),
        ("cel_quantize", "= o_2.terms;"),
        ("hatch", "as_unorm_range(o_3.ink)"),
        ("tone_map", "= o_4.color;"),
        ("paper", "= o_7.color;"),
    ] {
        let line = passed(kind);
        assert!(line.contains(value), "{kind}: {line} in {main}");
    }
}

#[test]
fn members_with_resources_of_their_own_get_them_bound_in_the_fused_pass() {
    // paper takes its texture (the baked grain), the shadow lookup the light's depth
    // map and its comparison sampler: bound after the group's input textures (textures
    // first, then samplers), passed to their `apply`.
    let mut sketch = sketch();
    let plan = fused(&sketch);
    let call = |code: &str, kind: &str| {
        code.lines()
            .find(|l| l.contains(&format!("{kind}::apply")))
            .unwrap_or_else(|| panic!("{kind} in {code}"))
            .to_string()
    };
    let generated = |graph: &Graph, g: usize| group_pass(graph, &plan, g);
    let look = generated(&sketch, 1);
    assert_eq!(look.preparing, ["paper"]);
    let first = plan.groups[1].members.len() + look.textures.len();
    let line = format!("@group(1) @binding({first}) var own_0: texture_2d<f32>;");
    assert!(look.wgsl.contains(&line), "{line} in {}", look.wgsl);
    let paper = call(&look.wgsl, "paper");
    assert!(paper.ends_with(", own_0);"), "{paper}");

    let lit = generated(&sketch, 0);
    assert_eq!(lit.preparing, ["shadow"]);
    let first = plan.groups[0].members.len() + lit.textures.len();
    for (k, ty) in [
        "own_0: texture_depth_2d",
        "own_sampler_0: sampler_comparison",
    ]
    .iter()
    .enumerate()
    {
        let line = format!("@group(1) @binding({}) var {ty};", first + k);
        assert!(lit.wgsl.contains(&line), "{line} in {}", lit.wgsl);
    }
    let lookup = call(&lit.wgsl, "shadow_map");
    assert!(
        lookup.contains("shadow_map::apply(") && lookup.ends_with(", own_0, own_sampler_0);"),
        "{lookup}"
    );
    // The filter picks the function: no filter runs another's code.
    sketch
        .nodes
        .get_mut("shadow")
        .expect("shadow")
        .params
        .set("filter", inkgraph::graph::Value::Choice("pcf5"));
    let pcf5 = call(&generated(&sketch, 0).wgsl, "shadow_map");
    assert!(pcf5.contains("shadow_map::apply_pcf5("), "{pcf5}");
}

#[test]
fn a_pass_reading_the_g_buffer_draws_the_background_with_its_constants_and_covers_the_model() {
    // cel.ron's one group (the shadow lookup to gamma) reads albedo, normal and position,
    // all 0 off the model.
    let cel = common::preset("cel.ron");
    let plan = fused(&cel);
    let generated = group_pass(&cel, &plan, 0);
    assert!(generated.covered);
    assert_eq!(generated.surface, None, "nothing drawn in this plan");
    let entry = |code: &str, name: &str| {
        let start = code
            .find(&format!("fn {name}("))
            .unwrap_or_else(|| panic!("{name} in {code}"));
        let end = code[start..].find("\n}\n").expect("end") + start;
        code[start..end].to_string()
    };
    let code = &generated.wgsl;
    // Every value loaded: one full-screen triangle reaches the model's pixels.
    assert!(entry(code, "vs_model_pixels").contains("model_pixels_vertex(index)"));
    assert!(!code.contains("fn vs_model_depth("), "{code}");
    let (main, background) = (entry(code, "fs_main"), entry(code, "fs_background"));
    let loads = |body: &str| body.matches("textureLoad(").count();
    assert_eq!(loads(&main), 3, "{main}");
    assert_eq!(
        loads(&background),
        0,
        "all constant off the model: {background}"
    );
    let zeros = |body: &str| body.matches("vec4<f32>(0.0, 0.0, 0.0, 0.0)").count();
    assert_eq!(zeros(&background), 3, "{background}");
    // Both entries run the same members.
    let calls = |body: &str| {
        body.lines()
            .filter(|l| l.contains("::apply"))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    assert_eq!(calls(&main), calls(&background));

    // Nothing else reads the G-buffer: the group draws its values from the model
    // instead of loading them, and the scene writes no target.
    let drawn = drawn(&cel, plan.clone());
    let scene = drawn
        .steps
        .iter()
        .find(|s| s.node == "scene")
        .expect("scene");
    assert!(
        scene.outputs.iter().all(Option::is_none),
        "{:?}",
        scene.outputs
    );
    let generated = group_pass(&cel, &drawn, 0);
    assert_eq!(generated.surface.as_deref(), Some("scene"));
    assert!(generated.textures.is_empty(), "{:?}", generated.textures);
    let code = &generated.wgsl;
    assert!(entry(code, "vs_model_depth").contains("surface::surface_vertex(position, normal, uv)"));
    assert!(!code.contains("fn vs_model_pixels("), "{code}");
    let (main, background) = (entry(code, "fs_main"), entry(code, "fs_background"));
    assert_eq!(loads(&main), 0, "{main}");
    assert_eq!(main.matches("surface::surface(").count(), 1, "{main}");
    assert_eq!(zeros(&background), 3, "{background}");
    assert_eq!(calls(&main), calls(&background));

    // A group reading nothing constant off the model stays one full-screen pass.
    let plain = generate(&cel, &plan, &plan.groups[0], &kind_of(&cel), &|_| None);
    assert!(
        !plain.covered && !plain.wgsl.contains("fs_background"),
        "{}",
        plain.wgsl
    );
}

#[test]
fn a_pass_drawing_values_samples_the_colour_texture_only_for_the_albedo() {
    // cel.ron's group draws the albedo, normal and position: one sample. With the albedo
    // left a texture (as where a neighbourhood kind reads it too), none: the shader
    // compiler keeps an unused sample.
    let cel = common::preset("cel.ron");
    let fused = fused(&cel);
    let samples = |albedo_drawn: bool| {
        let surface: Vec<bool> = fused
            .resources
            .iter()
            .map(|r| {
                r.producer.node == "scene"
                    && matches!(r.producer.socket.as_str(), "normal" | "position")
                    || (albedo_drawn && r.producer.socket == "albedo")
            })
            .collect();
        let plan = fused
            .clone()
            .drawn(&|rid| surface[rid], &pointwise(&cel), &storage_class);
        let generated = group_pass(&cel, &plan, 0);
        assert_eq!(generated.surface.as_deref(), Some("scene"));
        generated.wgsl.matches("textureSample(base_texture").count()
    };
    assert_eq!(samples(true), 1);
    assert_eq!(samples(false), 0);
}

#[test]
fn values_an_outline_reads_stay_textures_and_the_rest_are_drawn() {
    // sketch.ron: the tangent-plane outline loads the face normal, the shading normal
    // (for what is smooth), the material ids (for their borders) and, for its
    // positions, the depth (`positions_from_depth`), which hatch and thicken load too
    // (not constant off the model); the albedo, position and mask only fused passes
    // read, so the scene writes none of them.
    let sketch = sketch();
    let plan = drawn(&sketch, fused(&sketch));
    let scene = plan
        .steps
        .iter()
        .find(|s| s.node == "scene")
        .expect("scene");
    let spec = sketch.nodes["scene"].spec;
    let written: Vec<&str> = spec
        .outputs
        .iter()
        .zip(&scene.outputs)
        .filter(|(_, rid)| rid.is_some())
        .map(|(s, _)| s.name)
        .collect();
    assert_eq!(written, ["normal", "depth", "face_normal", "material"]);
    let values: Vec<&str> = plan
        .resources
        .iter()
        .filter(|r| r.drawn)
        .map(|r| r.producer.socket.as_str())
        .collect();
    assert_eq!(values, ["albedo", "position", "mask"]);
    // The frame's output is never drawn, even where only fused passes read it.
    let mut albedo = sketch.clone();
    albedo.output = inkgraph::graph::Endpoint {
        node: "scene".into(),
        socket: "albedo".into(),
    };
    let plan = drawn(&albedo, fused(&albedo));
    assert!(plan.resources.iter().all(|r| !r.drawn));
}

#[test]
fn a_node_read_outside_its_group_or_by_a_neighbourhood_kind_ends_a_chain() {
    // gamma's only reader is fxaa, a neighbourhood kind: gamma roots the group and
    // writes its texture.
    let with_fxaa = common::graph(
        &CHAIN
            .replace(
                r#""gamma": (kind: "gamma", params: { "mode": "srgb" }),"#,
                r#""gamma": (kind: "gamma", params: { "mode": "srgb" }), "aa": (kind: "fxaa"),"#,
            )
            .replace(
                r#""tone.color -> gamma.color","#,
                r#""tone.color -> gamma.color", "gamma.color -> aa.color","#,
            )
            .replace(r#"output: "gamma.color""#, r#"output: "aa.color""#),
    );
    let plan = fused(&with_fxaa);
    assert_eq!(groups(&plan), [["lighting", "cel", "tone", "gamma"]]);
    assert!(
        plan.steps.iter().any(|s| s.node == "aa") && plan.group_of(plan.steps.len() - 1).is_none()
    );

    // tone read by gamma and by an ink: with both as roots, tone ends its chain.
    let two_readers = common::graph(&CHAIN.replace(
        r#""tone.color -> gamma.color","#,
        r#""tone.color -> gamma.color", "tone.color -> ink.color", "scene.mask -> ink.mask","#,
    ).replace(
        r#""gamma": (kind: "gamma", params: { "mode": "srgb" }),"#,
        r#""gamma": (kind: "gamma", params: { "mode": "srgb" }), "ink": (kind: "ink"),"#,
    ));
    // With gamma alone as the root, ink is culled and the whole chain fuses.
    let plan = fused(&two_readers);
    assert_eq!(groups(&plan), [["lighting", "cel", "tone", "gamma"]]);
    let roots = [
        inkgraph::graph::Endpoint {
            node: "gamma".into(),
            socket: "color".into(),
        },
        inkgraph::graph::Endpoint {
            node: "ink".into(),
            socket: "color".into(),
        },
    ];
    let plan = Plan::build_for(&two_readers, &roots, 64, 64, 8192, &storage_class)
        .expect("plan")
        .fused(
            &pointwise(&two_readers),
            (Fusion::InTrees, GroupLimits::webgpu_default()),
            &storage_class,
        );
    assert_eq!(groups(&plan), [["lighting", "cel", "tone"]]);
    assert!(plan.groups.iter().all(|g| {
        let root = &plan.steps[g.root()].node;
        root != "gamma" && root != "ink"
    }));
}

#[test]
fn a_bypassed_node_inside_a_chain_vanishes_from_the_generated_code() {
    let mut graph = common::graph(CHAIN);
    let plan = fused(&graph);
    let code = first_group_wgsl(&graph, &plan);
    assert!(code.contains("gamma::apply"), "{code}");
    // γ = 1 in power mode is the identity: gamma is bypassed, the chain ends at tone.
    graph.set_param("gamma", "mode", "power").expect("mode");
    graph.set_param("gamma", "gamma", "1.0").expect("gamma");
    let plan = fused(&graph);
    assert_eq!(groups(&plan), [["lighting", "cel", "tone"]]);
    let code = first_group_wgsl(&graph, &plan);
    assert!(!code.contains("gamma"), "{code}");
    assert!(code.contains("tone_map::apply"), "{code}");
}

/// Every kind's uniform, as `uniform_struct!` laid it out, is its shader's `Params` as
/// naga lays it out: the same size, each field a member of the same name, offset and size.
#[test]
fn each_kind_uniform_matches_the_wgsl_params_layout() {
    let mut composer = ShaderComposer::new().expect("shared modules");
    let mut checked = 0;
    for kind in registry().all() {
        let spec = kind.spec();
        let (_, module) = composer
            .compose_kind(&inkgraph::runtime::shaders_of(*kind))
            .unwrap_or_else(|e| panic!("{e}"));
        // With the defaults of what its parameter inputs carry (`tam_hatch`: a `tam`'s),
        // as it runs.
        let params = spec
            .param_inputs
            .iter()
            .flat_map(|input| {
                registry()
                    .specs()
                    .filter(move |s| s.param_outputs.iter().any(|o| o.ty == input.ty))
            })
            .fold(
                inkgraph::graph::ParamSet::defaults(spec.params),
                |params, source| {
                    params.with_carried(&inkgraph::graph::ParamSet::defaults(source.params))
                },
            );
        let uniform = kind.uniform(&params);
        // The uniform named `params`: group 1's first binding in every kind but the
        // scene, whose group 1 is the model's material (bound per draw).
        let global = module
            .global_variables
            .iter()
            .find(|(_, g)| g.name.as_deref() == Some("params") && g.binding.is_some());
        let Some((_, global)) = global else {
            assert!(
                uniform.is_empty(),
                "{}: bytes but no Params binding",
                spec.kind
            );
            continue;
        };
        let wgsl = wgsl_members(&module, global.ty);
        let rust: Vec<(&str, u32, u32)> = uniform
            .fields()
            .iter()
            .map(|f| (f.name, f.offset as u32, f.size as u32))
            .collect();
        assert_eq!(
            uniform.len() as u32,
            wgsl.span,
            "{}: the Rust struct's size vs the WGSL Params' span ({rust:?})",
            spec.kind
        );
        assert_uniform_layouts_match(spec.kind, &rust, &wgsl.members);
        checked += 1;
    }
    assert!(checked >= 10, "{checked} kinds checked");
}

/// The span of the WGSL struct `ty` and its members' names, offsets and sizes.
struct WgslStruct {
    span: u32,
    members: Vec<(String, u32, u32)>,
}

fn wgsl_members(
    module: &wgpu::naga::Module,
    ty: wgpu::naga::Handle<wgpu::naga::Type>,
) -> WgslStruct {
    let wgpu::naga::TypeInner::Struct { members, span } = &module.types[ty].inner else {
        panic!("Params is not a struct");
    };
    let members = members
        .iter()
        .map(|m| {
            (
                m.name.clone().unwrap_or_default(),
                m.offset,
                module.types[m.ty].inner.size(module.to_ctx()),
            )
        })
        .collect();
    WgslStruct {
        span: *span,
        members,
    }
}

/// Every field of the Rust uniform (name, offset, size) but padding (`_pad…`) is a WGSL
/// member of the same name at the same offset and of the same size, and every member but
/// padding is a field.
fn assert_uniform_layouts_match(
    kind: &str,
    rust: &[(&str, u32, u32)],
    wgsl: &[(String, u32, u32)],
) {
    let padding = |name: &str| name.starts_with("_pad");
    let rust: Vec<(&str, u32, u32)> = rust.iter().copied().filter(|f| !padding(f.0)).collect();
    let wgsl: Vec<(&str, u32, u32)> = wgsl
        .iter()
        .map(|(name, offset, size)| (name.as_str(), *offset, *size))
        .filter(|m| !padding(m.0))
        .collect();
    assert_eq!(
        rust, wgsl,
        "{kind}: Rust uniform fields vs WGSL Params members (name, offset, size)"
    );
}

#[test]
fn the_uniform_layout_check_refuses_a_wrong_name_offset_or_size() {
    let wgsl = vec![
        ("white".to_string(), 0, 4),
        ("_pad_a".to_string(), 4, 12),
        ("background".to_string(), 16, 12),
    ];
    let good = [
        ("white", 0, 4),
        ("_pad", 4, 12),
        ("background", 16, 12),
        ("_pad_b", 28, 4),
    ];
    assert_uniform_layouts_match("good", &good, &wgsl);
    let wrong = [
        [("whit", 0, 4), ("background", 16, 12)],
        [("white", 4, 4), ("background", 16, 12)],
        [("white", 0, 4), ("background", 16, 16)],
    ];
    for fields in wrong {
        let refused =
            std::panic::catch_unwind(|| assert_uniform_layouts_match("wrong", &fields, &wgsl));
        assert!(refused.is_err(), "{fields:?} passed");
    }
    let missing = [("white", 0, 4)];
    assert!(
        std::panic::catch_unwind(|| assert_uniform_layouts_match("missing", &missing, &wgsl))
            .is_err()
    );
}

#[test]
fn a_slider_change_after_fusion_reruns_only_its_group_and_builds_no_pipeline() {
    let sketch = common::graph(
        &std::fs::read_to_string(common::root().join("graphs/sketch.ron")).expect("sketch"),
    );
    let model = inkgraph::defaults::model();
    let mut renderer = common::renderer(model);
    renderer.set_incremental(true);
    let first = renderer.render(&sketch, 48, 48).expect("first");
    let group = first
        .stats
        .node("tone")
        .expect("tone")
        .group
        .expect("tone fused");
    let built = renderer.pipelines_built();
    let mut moved = sketch.clone();
    moved.set_param("tone", "white", "2.0").expect("white");
    let second = renderer.render(&moved, 48, 48).expect("second");
    assert_eq!(
        renderer.pipelines_built(),
        built,
        "a slider built a pipeline"
    );
    for node in &second.stats.nodes {
        let expected = match node.group {
            Some(g) if g == group => "fused",
            // Downstream of the group: paper, gamma and antialias re-run.
            _ if ["paper", "gamma", "antialias"].contains(&node.id.as_str()) => {
                if node.group.is_some() {
                    "fused"
                } else {
                    "ran"
                }
            }
            _ => "cached",
        };
        assert_eq!(node.state, expected, "{}", node.id);
    }
    assert_ne!(
        first.image.pixels, second.image.pixels,
        "the white point moved nothing"
    );
}

/// The largest difference of any channel of any pixel between two frames.
fn worst_difference(a: &RenderedFrame, b: &RenderedFrame) -> f32 {
    a.image
        .pixels
        .iter()
        .zip(&b.image.pixels)
        .flat_map(|(a, b)| (0..4).map(move |c| (a[c] - b[c]).abs()))
        .fold(0.0f32, f32::max)
}

#[test]
fn fused_and_unfused_frames_agree_within_one_level_on_every_preset_and_model() {
    // And fused frames repeated agree exactly with the first.

    let mut models = common::all_models("fused_and_unfused_frames_agree");
    if let Some(shared) = common::shared_assets("fused_and_unfused_frames_agree on ../shared") {
        models.push(shared.join("Fox.glb"));
        models.push(shared.join("teapot.obj"));
    }
    let presets: Vec<Graph> = common::preset_files()
        .iter()
        .map(|p| inkgraph::graph::load_file(p, registry()).expect("preset"))
        .collect();
    let mut renderer = common::renderer(inkgraph::defaults::model());
    let mut fused_somewhere = 0;
    for path in &models {
        renderer.set_model(inkgraph::scene::load_model(path).expect("model"));
        for (graph, file) in presets.iter().zip(common::preset_files()) {
            renderer.set_fuse(false);
            let plain = renderer.render(graph, 64, 64).expect("unfused");
            renderer.set_fuse(true);
            let fused = renderer.render(graph, 64, 64).expect("fused");
            if fused.stats.nodes.iter().any(|n| n.state == "fused") {
                fused_somewhere += 1;
                assert!(
                    fused.stats.passes < plain.stats.passes,
                    "{}",
                    file.display()
                );
            }
            let worst = worst_difference(&plain, &fused);
            let off = plain
                .image
                .pixels
                .iter()
                .zip(&fused.image.pixels)
                .filter(|(a, b)| (0..4).any(|c| (a[c] - b[c]).abs() > 1.0 / 255.0))
                .count();
            assert!(
                worst <= 1.0 / 255.0,
                "{} on {}: fused differs by {worst} at {off} pixels",
                file.display(),
                path.display()
            );
            // The same frame twice more: the second draws the kept background, the
            // third copies it in (`Renderer`'s kept backgrounds).
            for again in 0..2 {
                let steady = renderer.render(graph, 64, 64).expect("fused again");
                assert!(
                    steady.image.pixels == fused.image.pixels,
                    "{} on {}: steady frame {again} differs",
                    file.display(),
                    path.display()
                );
            }
        }
    }
    assert!(fused_somewhere > 0, "no preset fused anything");
}

#[test]
fn a_steady_frame_builds_no_pipeline_and_no_bind_group() {
    let sketch = common::graph(
        &std::fs::read_to_string(common::root().join("graphs/sketch.ron")).expect("sketch"),
    );
    let mut renderer = common::renderer(inkgraph::defaults::model());
    for fuse in [true, false] {
        renderer.set_fuse(fuse);
        // The first frame fills the texture pool; from the second on, each frame takes
        // the same textures.
        renderer.render(&sketch, 40, 40).expect("warm-up");
        let first = renderer.render(&sketch, 40, 40).expect("first");
        let (pipelines, groups) = (renderer.pipelines_built(), renderer.bind_groups_created());
        let second = renderer.render(&sketch, 40, 40).expect("second");
        assert_eq!(renderer.pipelines_built(), pipelines, "fuse {fuse}");
        assert_eq!(renderer.bind_groups_created(), groups, "fuse {fuse}");
        assert_eq!(first.image.pixels, second.image.pixels, "fuse {fuse}");
    }
}

#[test]
fn only_the_kinds_that_read_the_pixel_position_say_so() {
    // `uses_pixel` decides whether a pass's background may be one cleared value: it
    // must agree with the module, whose `apply*` functions get the pixel as their
    // second argument.
    let words = |code: &str| -> Vec<String> {
        code.split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .filter(|w| !w.is_empty())
            .map(str::to_string)
            .collect()
    };
    for kind in registry().all() {
        let Some(module) = kind.pointwise() else {
            continue;
        };
        let code: String = module
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        let mut reads = false;
        let mut applies = 0;
        for (start, _) in code.match_indices("fn apply") {
            let name = &code[start + 3..start + code[start..].find('(').expect("arguments")];
            let text = common::wgsl_function(&code, name);
            let open = text.find('(').expect("arguments");
            let pixel = text[open + 1..]
                .split(',')
                .nth(1)
                .and_then(|a| a.split(':').next())
                .expect("a pixel argument")
                .trim()
                .to_string();
            let body = &text[text.find('{').expect("body")..];
            reads |= words(body).contains(&pixel);
            applies += 1;
        }
        assert!(applies > 0, "{}", kind.spec().kind);
        assert_eq!(kind.hints().uses_pixel, reads, "{}", kind.spec().kind);
    }
}

#[test]
fn a_uniform_background_is_found_once_and_cleared_to() {
    // cel.ron off the model is tone_map's background colour through gamma: one value,
    // so the group clears its target to it instead of drawing it on every pixel. It is
    // found by drawing one pixel the first time (a conversion pass), kept while the
    // parameters stay, and found again when they change; the image matches the
    // unfused frame's, which draws every pass full-screen.
    let mut cel = common::preset("cel.ron");
    let plan = fused(&cel);
    let generated = group_pass(&cel, &plan, 0);
    assert!(generated.uniform_background);
    let sketch = sketch();
    let plan = fused(&sketch);
    let look = group_pass(&sketch, &plan, 1);
    assert!(
        look.covered && !look.uniform_background,
        "hatch and paper read the pixel"
    );

    let model = inkgraph::defaults::model();
    let mut renderer = common::renderer(model.clone());
    let mut unfused = common::renderer(model);
    unfused.set_fuse(false);
    let mut corners = Vec::new();
    for colour in ["[0.2, 0.4, 0.6]", "[0.9, 0.1, 0.3]"] {
        cel.set_param("tone", "background", colour).expect("set");
        let first = renderer.render(&cel, 48, 48).expect("first");
        let again = renderer.render(&cel, 48, 48).expect("again");
        assert_eq!(
            first.stats.conversion_passes,
            again.stats.conversion_passes + 1,
            "{colour}: found once, then cleared to"
        );
        assert_eq!(first.image.pixels, again.image.pixels, "{colour}");
        let reference = unfused.render(&cel, 48, 48).expect("unfused");
        assert_eq!(first.image.pixels[0], reference.image.pixels[0], "{colour}");
        corners.push(first.image.pixels[0]);
    }
    assert_ne!(corners[0], corners[1], "the new colour was found");
}

#[test]
fn a_model_of_small_triangles_has_its_g_buffer_loaded_and_renders_as_unfused() {
    // The Fox's 576 triangles are over 16 pixels of its region each at 256², under 16
    // at 128² and under 2 at 48² (framed on its vertices). Under 16 the scene writes
    // every value sketch.ron's last group reads, which then shades the model's pixels
    // by one full-screen triangle instead of drawing the mesh again. cel.ron's scene
    // runs only if it loads them (else it writes nothing), so it does only under 2.
    // Either way the frame is the unfused one.
    let all = ["albedo", "normal", "position", "mask"];
    let cases: [(&str, u32, &[&str]); 5] = [
        (
            "sketch.ron",
            256,
            &["depth", "face_normal", "material", "normal"],
        ),
        (
            "sketch.ron",
            128,
            &[&all[..], &["depth", "face_normal", "material"]].concat(),
        ),
        ("cel.ron", 256, &[]),
        ("cel.ron", 128, &[]),
        ("cel.ron", 48, &all[..3]),
    ];
    let mut renderer = common::renderer(common::fox());
    // And with reversed-Z (the depth cleared to 0), loading.
    let reversed = [false, false, false, false, true];
    for ((preset, size, scene_writes), reversed) in cases.into_iter().zip(reversed) {
        let mut graph = common::preset(preset);
        graph
            .set_param("scene", "reversed_z", &reversed.to_string())
            .expect("reversed_z");
        renderer.set_fuse(false);
        let plain = renderer.render(&graph, size, size).expect("unfused");
        renderer.set_fuse(true);
        let fused = renderer.render(&graph, size, size).expect("fused");
        let mut written = fused.stats.node("scene").expect("scene").outputs.clone();
        written.sort();
        let mut expected: Vec<&str> = scene_writes.to_vec();
        expected.sort();
        assert_eq!(written, expected, "{preset} at {size}²");
        let worst = worst_difference(&plain, &fused);
        assert!(
            worst <= 1.0 / 255.0,
            "{preset} at {size}² (reversed-Z {reversed}): fused differs by {worst}"
        );
    }
}

#[test]
fn sketch_with_a_depth_outline_renders_fused_as_unfused() {
    // The shared group then draws every G-buffer value but the depth, which hatch loads
    // with the outline's mask: lavapipe's shader compiler (Mesa 22.3) crashed the process
    // on that pass until `surface::stored` became a select.
    let text = std::fs::read_to_string(common::root().join("graphs/sketch.ron"))
        .expect("sketch.ron")
        .replace(r#"kind: "outline_tangent""#, r#"kind: "outline_depth""#)
        .replace(
            "\"scene.position -> outline.position\",\n        \"scene.face_normal -> outline.normal\",\n        \"scene.normal -> outline.shading_normal\",\n        \"scene.material -> outline.material\",",
            "\"scene.depth -> outline.depth\",",
        );
    let graph = common::graph(&text);
    assert_eq!(graph.nodes["outline"].spec.kind, "outline_depth");
    // A coarse model, so the group draws its values (on small triangles it loads them).
    let mut renderer = common::renderer(common::coarse_model());
    renderer.set_fuse(false);
    let plain = renderer.render(&graph, 96, 96).expect("unfused");
    renderer.set_fuse(true);
    let fused = renderer.render(&graph, 96, 96).expect("fused");
    let group = fused
        .stats
        .nodes
        .iter()
        .find(|n| n.id == "gamma")
        .expect("gamma");
    assert_eq!(group.state, "fused");
    let worst = worst_difference(&plain, &fused);
    assert!(worst <= 1.0 / 255.0, "fused differs by {worst}");
    assert!(fused.stats.node("scene").expect("scene").outputs == ["depth"]);
    // The outline inked the model's silhouette: near-black pixels on the image.
    let dark = fused
        .image
        .pixels
        .iter()
        .filter(|p| p[0] < 0.2 && p[1] < 0.2)
        .count();
    assert!(dark > 50, "{dark} dark pixels");
}

/// The outputs the scene step writes in `plan`.
fn scene_writes<'a>(graph: &'a Graph, plan: &Plan) -> Vec<&'a str> {
    let scene = plan
        .steps
        .iter()
        .find(|s| s.node == "scene")
        .expect("scene");
    graph.nodes["scene"]
        .spec
        .outputs
        .iter()
        .zip(&scene.outputs)
        .filter(|(_, rid)| rid.is_some())
        .map(|(s, _)| s.name)
        .collect()
}

#[test]
fn an_outline_reads_positions_as_the_depth_and_the_scene_stores_none() {
    // outline_tangent.ron: the tangent-plane outline is the only reader of the
    // positions; it reads the scene's depth, made for it, and rebuilds them (its
    // `*_from_depth` entries), so the scene stores 4 bytes a pixel there, not 16. (It
    // loads the shading normal and the material ids too.)
    let graph = common::preset("outline_tangent.ron");
    let stored = Plan::build(&graph, 64, 64, 8192, &storage_class)
        .expect("plan")
        .fused(
            &pointwise(&graph),
            (Fusion::Shared, GroupLimits::webgpu_default()),
            &storage_class,
        );
    assert_eq!(
        scene_writes(&graph, &drawn(&graph, stored)),
        ["normal", "position", "face_normal", "material"]
    );
    let plan = drawn(&graph, fused_as(&graph, Fusion::Shared));
    assert_eq!(
        scene_writes(&graph, &plan),
        ["normal", "depth", "face_normal", "material"]
    );
    let outline = plan
        .steps
        .iter()
        .find(|s| s.node == "outline")
        .expect("outline");
    let read = &plan.resources[outline.inputs[0].expect("wired")];
    assert_eq!(
        (read.producer.socket.as_str(), read.ty),
        ("depth", SocketType::Depth)
    );
    assert!(plan
        .resources
        .iter()
        .all(|r| r.ty != SocketType::Position || r.drawn));
    // Unfused sketch.ron: lighting and the shadow lookup load the positions, so the scene
    // writes them for those, and the outline still reads the depth hatch reads too.
    let sketch = sketch();
    let plan = from_depth(
        &sketch,
        Plan::build(&sketch, 64, 64, 8192, &storage_class).expect("plan"),
    );
    assert_eq!(
        scene_writes(&sketch, &plan),
        [
            "albedo",
            "normal",
            "depth",
            "position",
            "mask",
            "face_normal",
            "material"
        ]
    );
    let outline = plan
        .steps
        .iter()
        .find(|s| s.node == "outline")
        .expect("outline");
    let hatch = plan
        .steps
        .iter()
        .find(|s| s.node == "hatch")
        .expect("hatch");
    assert_eq!(outline.inputs[0], hatch.inputs[1]);
    // A position the frame returns (the editor's preview of it) stays a texture.
    let mut preview = graph.clone();
    preview.output = inkgraph::graph::Endpoint {
        node: "scene".into(),
        socket: "position".into(),
    };
    let roots = [preview.output.clone(), graph.output.clone()];
    let plan = Plan::build_for(&preview, &roots, 64, 64, 8192, &storage_class).expect("plan");
    let plan = from_depth(&preview, plan);
    assert_eq!(
        scene_writes(&preview, &plan),
        [
            "albedo",
            "normal",
            "depth",
            "position",
            "face_normal",
            "material"
        ]
    );
}

/// A 96² frame of `graph` on the Fox from a renderer of its own: what a kept
/// background must reproduce.
fn fresh_fox(graph: &Graph) -> RenderedFrame {
    fresh_fox_as(graph, false)
}

/// [`fresh_fox`] from a renderer in incremental mode or not: where a node is read
/// twice, an incremental frame's groups end there (`Fusion::InTrees`), and its values
/// may be a rounding away from a one-shot frame's.
fn fresh_fox_as(graph: &Graph, incremental: bool) -> RenderedFrame {
    let mut renderer = common::renderer(common::fox());
    renderer.set_incremental(incremental);
    renderer.render(graph, 96, 96).expect("fresh")
}

#[test]
fn a_kept_background_is_drawn_again_only_where_the_lines_marked_their_ink() {
    // sketch.ron's last pass keeps its paper background; of the outlines' rectangle it
    // draws again only the pixels thicken marked as inked (a pass of their own), since
    // its background varies only with that mask: every steady frame equals the first.
    // The paper at opacity 0.5, so the lines show off the model (at 1 they do not: the
    // next test).
    let mut sketch = sketch();
    sketch
        .set_param("paper", "opacity", "0.5")
        .expect("opacity");
    let mut renderer = common::renderer(common::fox());
    let first = renderer.render(&sketch, 96, 96).expect("first");
    let kept = renderer.render(&sketch, 96, 96).expect("kept");
    let steady = renderer.render(&sketch, 96, 96).expect("steady");
    assert!(kept.image.pixels == first.image.pixels);
    assert!(steady.image.pixels == first.image.pixels);
    // The scene, the outline and its despeckle, thicken, then the last group: the
    // background over thicken's marks, and the model (the light's map is kept), and the
    // antialias's blend (its coverage is kept too); GL adds its conversions of 32-bit
    // floats.
    assert_eq!(steady.stats.passes - steady.stats.conversion_passes, 7);
    // A thicker line marks more pixels: the same holds after the slider moves.
    let mut thicker = sketch.clone();
    thicker.set_param("thicken", "passes", "2").expect("passes");
    let fresh = fresh_fox(&thicker);
    let moved = renderer.render(&thicker, 96, 96).expect("moved");
    assert!(moved.image.pixels == fresh.image.pixels);
    assert!(moved.image.pixels != steady.image.pixels);
    // The kept background holds zeros where the lines are, so it does not depend on
    // their reach: the moved slider draws no background again, only thicken's second
    // pass more.
    assert_eq!(moved.stats.passes - moved.stats.conversion_passes, 8);
    // The kept background holds after a frame that drew a larger region (the slider
    // back) and after another look was lent the pool's textures in between.
    let back = renderer.render(&sketch, 96, 96).expect("back");
    assert!(back.image.pixels == first.image.pixels);
    let cel = common::preset("cel.ron");
    let other = renderer.render(&cel, 96, 96).expect("another look");
    assert!(other.image.pixels != first.image.pixels);
    for again in 0..2 {
        let frame = renderer.render(&sketch, 96, 96).expect("sketch again");
        assert!(frame.image.pixels == first.image.pixels, "frame {again}");
    }
    // outline_tangent.ron's outline marks its own ink, also in its one pass without
    // the despeckle search.
    let mut outline = common::preset("outline_tangent.ron");
    outline
        .set_param("outline", "despeckle", "0")
        .expect("despeckle");
    let fresh = fresh_fox(&outline);
    for _ in 0..3 {
        let frame = renderer.render(&outline, 96, 96).expect("outline");
        assert!(frame.image.pixels == fresh.image.pixels);
    }
}

#[test]
fn a_background_the_lines_do_not_show_on_is_kept_and_never_drawn_again() {
    // sketch.ron as shipped: off the model the paper at opacity 1 is all that shows, so
    // the last pass's kept background does not vary with the lines below it. A steady
    // frame copies it in and draws the model alone; thicken marks nothing for it.
    let sketch = sketch();
    let mut renderer = common::renderer(common::fox());
    let first = renderer.render(&sketch, 96, 96).expect("first");
    for frame in 0..2 {
        let kept = renderer.render(&sketch, 96, 96).expect("kept");
        assert!(kept.image.pixels == first.image.pixels, "frame {frame}");
    }
    let steady = renderer.render(&sketch, 96, 96).expect("steady");
    assert!(steady.image.pixels == first.image.pixels);
    // The scene, the outline and its despeckle, thicken, the model and the antialias's
    // blend: no pass over the lines' marks.
    let drawn = |frame: &RenderedFrame| frame.stats.passes - frame.stats.conversion_passes;
    assert_eq!(drawn(&steady), 6);
    // Below opacity 1 the lines show through the paper: drawn again over thicken's
    // marks, as a fresh renderer draws them; and back at 1, the kept background again.
    let mut translucent = sketch.clone();
    translucent
        .set_param("paper", "opacity", "0.5")
        .expect("opacity");
    let fresh = fresh_fox(&translucent);
    assert!(fresh.image.pixels != first.image.pixels);
    for frame in 0..3 {
        let moved = renderer.render(&translucent, 96, 96).expect("moved");
        assert!(moved.image.pixels == fresh.image.pixels, "frame {frame}");
        if frame == 2 {
            assert_eq!(drawn(&moved), 7);
        }
    }
    // Thicker lines change only thicken's output, not the background's key: what shows
    // of them off the model is drawn again, not kept from the thinner ones.
    translucent
        .set_param("thicken", "passes", "2")
        .expect("passes");
    let fresh = fresh_fox(&translucent);
    let thicker = renderer.render(&translucent, 96, 96).expect("thicker");
    assert!(thicker.image.pixels == fresh.image.pixels);
    let back = renderer.render(&sketch, 96, 96).expect("back");
    assert!(back.image.pixels == first.image.pixels);
    assert_eq!(drawn(&back), 6);
}

#[test]
fn incremental_frames_keep_or_redraw_the_paper_background_as_its_opacity_moves() {
    // The editor's frames (incremental): paper's opacity and thicken's passes moved in
    // turn, each frame equal to a fresh renderer's.
    let mut graph = sketch();
    let mut renderer = common::renderer(common::fox());
    renderer.set_incremental(true);
    for (opacity, passes) in [
        ("1", "1"),
        ("0.5", "1"),
        ("0.5", "2"),
        ("1", "2"),
        ("0.7", "1"),
        ("1", "1"),
    ] {
        graph
            .set_param("paper", "opacity", opacity)
            .expect("opacity");
        graph
            .set_param("thicken", "passes", passes)
            .expect("passes");
        let fresh = fresh_fox(&graph);
        for frame in 0..3 {
            let got = renderer.render(&graph, 96, 96).expect("frame");
            assert!(
                got.image.pixels == fresh.image.pixels,
                "opacity {opacity}, {passes} passes, frame {frame}"
            );
        }
    }
}

/// Guards the clear values of earlier uniform backgrounds in a kept background's key
/// (`inputs` in `Renderer::background_key`): a new `lighting.background` changes only
/// the lighting group's clear, and the last group's kept background, drawn from it,
/// must be drawn again. Checked by leaving `inputs` out of that hash: the third frame
/// then showed the kept background of the old colour (19 467 values off at 96²). Each
/// frame against a fresh incremental renderer's: lighting read three times ends an
/// incremental frame's group, not a one-shot frame's.
#[test]
fn a_kept_background_is_drawn_again_when_an_earlier_clear_changes() {
    let mut graph = common::sketch_inking_the_light();
    let mut renderer = common::renderer(common::fox());
    renderer.set_incremental(true);
    let first = renderer.render(&graph, 96, 96).expect("first");
    assert!(first.image.pixels == fresh_fox_as(&graph, true).image.pixels);
    // The model's light moves, its background does not: the last group's background
    // key is seen a second time, and kept.
    graph
        .set_param("lighting", "ambient", "0.31")
        .expect("ambient");
    let kept = renderer.render(&graph, 96, 96).expect("kept");
    assert!(kept.image.pixels == fresh_fox_as(&graph, true).image.pixels);
    graph
        .set_param("lighting", "background", "[0.9, 0.1, 0.1]")
        .expect("background");
    let fresh = fresh_fox_as(&graph, true);
    let red = renderer.render(&graph, 96, 96).expect("new background");
    assert!(fresh.image.pixels != kept.image.pixels, "the colour shows");
    let stale = red
        .image
        .pixels
        .iter()
        .zip(&fresh.image.pixels)
        .flat_map(|(a, b)| (0..4).filter(move |&c| a[c] != b[c]))
        .count();
    assert_eq!(stale, 0, "values differing from a fresh renderer's frame");
}

#[test]
fn a_group_never_binds_more_than_the_stage_allows() {
    // A 200-node chain of gamma nodes would be one group of 200 uniforms: it is split
    // into groups within the limits, covering every step, each read from the last.
    let mut nodes = String::from(r#""scene": (kind: "scene"),"#);
    let mut links = Vec::new();
    let mut from = "scene.albedo".to_string();
    for i in 0..200 {
        nodes.push_str(&format!("\"g{i}\": (kind: \"gamma\"),"));
        links.push(format!("\"{from} -> g{i}.color\""));
        from = format!("g{i}.color");
    }
    let graph = common::graph(&format!(
        "(version: 1, nodes: {{ {nodes} }}, links: [{}], output: \"{from}\")",
        links.join(", ")
    ));
    for limits in [GroupLimits::webgpu_default(), GroupLimits::of_stage(5, 6)] {
        let plan = Plan::build(&graph, 64, 64, 8192, &storage_class)
            .expect("plan")
            .fused(&pointwise(&graph), (Fusion::Shared, limits), &storage_class);
        assert!(plan
            .groups
            .iter()
            .all(|g| g.members.len() <= limits.members));
        let grouped: usize = plan.groups.iter().map(|g| g.members.len()).sum();
        let alone = plan.steps.len() - grouped;
        assert!(
            plan.groups.len() >= 200 / limits.members && alone <= 1 + plan.groups.len(),
            "{limits:?}: {} groups, {alone} steps alone",
            plan.groups.len()
        );
    }
}
