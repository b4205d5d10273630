//! The planner without a GPU: culling, order, bypass and texture aliasing.

mod common;

use inkgraph::plan::{NodeState, Plan};
use inkgraph::runtime::{storage_class, texel_bytes};

const BRANCHED: &str = r#"(
    version: 1,
    nodes: {
        "scene": (kind: "scene"),
        "lighting": (kind: "lighting"),
        "gamma": (kind: "gamma"),
        "unused_light": (kind: "lighting"),
        "unused_gamma": (kind: "gamma"),
    },
    links: [
        "scene.albedo -> lighting.albedo",
        "scene.normal -> lighting.normal",
        "scene.position -> lighting.position",
        "lighting.color -> gamma.color",
        "scene.albedo -> unused_light.albedo",
        "scene.normal -> unused_light.normal",
        "scene.position -> unused_light.position",
        "unused_light.color -> unused_gamma.color",
    ],
    output: "gamma.color",
)"#;

#[test]
fn culls_nodes_unreachable_from_output() {
    let plan = Plan::build(&common::graph(BRANCHED), 64, 64, 8192, &storage_class).expect("plan");
    let order: Vec<&str> = plan.steps.iter().map(|s| s.node.as_str()).collect();
    assert_eq!(order, ["scene", "lighting", "gamma"]);
    assert_eq!(plan.states["unused_light"], NodeState::Culled);
    assert_eq!(plan.states["unused_gamma"], NodeState::Culled);
}

#[test]
fn only_outputs_somebody_reads_get_a_texture() {
    let plan = Plan::build(&common::graph(BRANCHED), 64, 64, 8192, &storage_class).expect("plan");
    let scene = &plan.steps[0];
    // albedo, normal, depth, position, mask, zbuffer, face_normal, material,
    // rest_position: depth, mask, zbuffer, face_normal, material and rest_position are
    // read by nobody.
    let written: Vec<bool> = scene.outputs.iter().map(Option::is_some).collect();
    assert_eq!(
        written,
        [true, true, false, true, false, false, false, false, false]
    );
    // lighting.terms is not read either.
    assert_eq!(
        plan.steps[1]
            .outputs
            .iter()
            .map(Option::is_some)
            .collect::<Vec<_>>(),
        [true, false]
    );
}

#[test]
fn textures_are_reused_after_their_last_reader() {
    let plan = Plan::build(&common::graph(BRANCHED), 64, 64, 8192, &storage_class).expect("plan");
    assert_eq!(plan.resources.len(), 5);
    // gamma's colour is written after scene.albedo's last read: they share a slot.
    assert_eq!(plan.slots.len(), 4);
    assert!(plan.pooled_bytes(texel_bytes) < plan.naive_bytes(texel_bytes));
    for a in &plan.resources {
        for b in &plan.resources {
            if a.slot == b.slot && a.producer != b.producer {
                let disjoint = a.last_use < b.first_use || b.last_use < a.first_use;
                assert!(
                    disjoint,
                    "{} and {} overlap in one slot",
                    a.producer, b.producer
                );
            }
        }
    }
}

#[test]
fn identity_gamma_is_bypassed_and_its_input_passed_through() {
    let mut graph = common::graph(BRANCHED);
    graph.set_param("gamma", "gamma", "1.0").expect("set");
    let plan = Plan::build(&graph, 64, 64, 8192, &storage_class).expect("plan");
    assert_eq!(plan.states["gamma"], NodeState::Bypassed);
    assert_eq!(plan.steps.len(), 2);
    assert_eq!(
        plan.resources[plan.output].producer.to_string(),
        "lighting.color"
    );
}

#[test]
fn impossible_sizes_are_plan_errors() {
    let graph = common::graph(BRANCHED);
    for (w, h) in [(0, 10), (10, 0), (9000, 10)] {
        let e = Plan::build(&graph, w, h, 8192, &storage_class)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("impossible image size") && e.contains("8192"),
            "{e}"
        );
    }
}

/// Every step that runs writes something: a pass with no target is a wgpu validation
/// error, and a producer nobody reads any more must be culled instead.
fn assert_every_step_writes(plan: &Plan, what: &str) {
    for step in &plan.steps {
        assert!(
            step.outputs.iter().any(Option::is_some),
            "{what}: step {} runs but nothing reads any of its outputs",
            step.node
        );
    }
}

#[test]
fn producers_read_only_by_a_bypassed_node_are_culled() {
    // An ink node at opacity 0 passes its colour through: its mask (the outline and its
    // dilation) is read by nobody, so those passes must not run.
    for file in common::preset_files() {
        let base = inkgraph::graph::load_file(&file, inkgraph::nodes::registry()).expect("preset");
        let bypassable: Vec<(String, &str, &str)> = base
            .nodes
            .values()
            .filter_map(|n| match n.spec.kind {
                "ink" | "paper" => Some((n.id.clone(), "opacity", "0")),
                "dilate" => Some((n.id.clone(), "passes", "0")),
                "gamma" => Some((n.id.clone(), "gamma", "1.0")),
                _ => None,
            })
            .collect();
        for (id, param, value) in &bypassable {
            let mut graph = base.clone();
            graph.set_param(id, param, value).expect("set");
            let plan = Plan::build(&graph, 64, 64, 8192, &storage_class).expect("plan");
            let what = format!("{} with {id}.{param}={value}", file.display());
            assert_eq!(plan.states[id], NodeState::Bypassed, "{what}");
            assert_every_step_writes(&plan, &what);
        }
        // And all of them at once: chains of bypassed nodes resolve through each other.
        let mut graph = base.clone();
        for (id, param, value) in &bypassable {
            graph.set_param(id, param, value).expect("set");
        }
        let plan = Plan::build(&graph, 64, 64, 8192, &storage_class).expect("plan");
        assert_every_step_writes(&plan, &format!("{} all bypassed", file.display()));
    }
}

#[test]
fn bypassed_ink_culls_the_outline_it_no_longer_reads() {
    let mut graph = inkgraph::graph::load_file(
        &common::root().join("graphs/sketch.ron"),
        inkgraph::nodes::registry(),
    )
    .expect("sketch");
    graph.set_param("outline_ink", "opacity", "0").expect("set");
    let plan = Plan::build(&graph, 64, 64, 8192, &storage_class).expect("plan");
    assert_eq!(plan.states["outline_ink"], NodeState::Bypassed);
    assert_eq!(plan.states["outline"], NodeState::Culled);
    assert_eq!(plan.states["thicken"], NodeState::Culled);
    assert_eq!(plan.states["hatch"], NodeState::Run);
}

#[test]
fn bypassed_paper_culls_a_mask_producer_nothing_else_reads() {
    // paper's mask comes from a dilation only paper reads: at opacity 0 the dilation
    // and the outline it thickens must be culled, not run with no target.
    let mut graph = common::graph(
        r#"(
    version: 1,
    nodes: {
        "scene": (kind: "scene"),
        "outline": (kind: "outline_tangent"),
        "thick": (kind: "dilate"),
        "paper": (kind: "paper", params: { "opacity": 0.0 }),
    },
    links: [
        "scene.position -> outline.position",
        "scene.normal -> outline.normal",
        "outline.outline -> thick.mask",
        "scene.albedo -> paper.color",
        "thick.mask -> paper.mask",
    ],
    output: "paper.color",
)"#,
    );
    let plan = Plan::build(&graph, 64, 64, 8192, &storage_class).expect("plan");
    assert_eq!(plan.states["paper"], NodeState::Bypassed);
    assert_eq!(plan.states["thick"], NodeState::Culled);
    assert_eq!(plan.states["outline"], NodeState::Culled);
    assert_every_step_writes(&plan, "paper at opacity 0");
    graph.set_param("paper", "opacity", "0.5").expect("set");
    let plan = Plan::build(&graph, 64, 64, 8192, &storage_class).expect("plan");
    assert_eq!(plan.states["thick"], NodeState::Run);
}
