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
    // albedo, normal, depth, position, mask, zbuffer, face_normal: depth, mask, zbuffer
    // and face_normal are read by nobody.
    let written: Vec<bool> = scene.outputs.iter().map(Option::is_some).collect();
    assert_eq!(written, [true, true, false, true, false, false, false]);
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
