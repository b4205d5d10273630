//! The `tam` source node (issue #33): a tonal art map's generator parameters on a node
//! of their own, linked to `tam_hatch`'s `map` (a parameter socket: no texture of the
//! frame). It renders the look the single `tam_hatch` node rendered, byte for byte; a
//! `tam` that feeds nothing live costs nothing; a map cannot be linked to a frame socket
//! nor a frame to the map; an older file with the map's parameters on `tam_hatch` reads
//! with a `tam` node made from them and a note; the map is shown as its layers.

mod common;

use inkgraph::graph::{load_str, Endpoint, GraphError, SocketType};
use inkgraph::nodes::registry;
use inkgraph::plan::{NodeState, Plan};
use inkgraph::runtime::StepState;

const SIZE: u32 = 96;

/// The links from the scene and the light into `tam_hatch` node `tam`.
const INTO_TAM: &str = r#""scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal",
    "scene.position -> lighting.position", "lighting.terms -> tam.terms",
    "scene.depth -> tam.depth", "scene.normal -> tam.normal", "scene.mask -> tam.mask","#;

/// A map of other parameters than the defaults, with blend mode and a finer scale.
const MAP: &str = r#""tones": 5, "seed": 7, "angle": 30.0, "cross_tone": 2"#;
const LOOK: &str = r#""mode": "blend", "scale": 0.5"#;

/// A graph of `version` with `nodes` beside the scene and the light, and `links` after
/// [`INTO_TAM`], rendering `output`.
fn graph_text(version: u32, nodes: &str, links: &str, output: &str) -> String {
    format!(
        r#"(version: {version}, nodes: {{
            "scene": (kind: "scene"), "lighting": (kind: "lighting"), {nodes}
        }}, links: [ {INTO_TAM} {links} ], output: "{output}")"#
    )
}

/// The graph with the map's parameters on a `tam` node `map` (version 4).
fn with_tam_node(map: &str, extra: &str) -> String {
    graph_text(
        4,
        &format!(
            r#""map": (kind: "tam", params: {{ {map} }}), "tam": (kind: "tam_hatch", params: {{ {LOOK} }}), {extra}"#
        ),
        r#""map.map -> tam.map","#,
        "tam.ink",
    )
}

fn load(text: &str) -> Result<inkgraph::graph::Graph, GraphError> {
    load_str(text, std::path::Path::new("look.ron"), registry())
}

#[test]
fn a_tam_node_linked_to_tam_hatch_renders_the_single_nodes_look_byte_for_byte() {
    // The look as version 3 wrote it: the map's parameters on tam_hatch.
    let single = graph_text(
        3,
        &format!(r#""tam": (kind: "tam_hatch", params: {{ {LOOK}, {MAP} }}),"#),
        "",
        "tam.ink",
    );
    let model = inkgraph::defaults::model();
    let old = common::render(&common::graph(&single), model.clone(), SIZE).image;
    let new = common::render(&common::graph(&with_tam_node(MAP, "")), model.clone(), SIZE).image;
    let inked = new.pixels.iter().filter(|p| p[0] > 0.5).count();
    assert!(inked > 100, "the card is hatched ({inked} px inked)");
    assert!(old.pixels == new.pixels, "the same map, the same look");
    // The map's parameters do reach tam_hatch: another seed is other strokes.
    let reseeded = MAP.replace("\"seed\": 7", "\"seed\": 8");
    let other = common::render(&common::graph(&with_tam_node(&reseeded, "")), model, SIZE).image;
    let differ = other
        .pixels
        .iter()
        .zip(&new.pixels)
        .filter(|(a, b)| (a[0] - b[0]).abs() > 0.5)
        .count();
    assert!(
        differ > inked / 4,
        "seed 8 draws other strokes ({differ} px differ)"
    );
}

#[test]
fn a_tam_node_is_folded_into_the_tam_hatch_it_feeds_and_one_that_feeds_nothing_costs_nothing() {
    // A second map, read by nothing, whose stroke file does not exist: were it
    // generated, the frame would fail.
    let text = with_tam_node(
        MAP,
        r#""spare": (kind: "tam", params: { "stroke": "missing.png", "size": 512 }),"#,
    );
    let graph = common::graph(&text);
    let plan = Plan::build(&graph, SIZE, SIZE, 4096, &|_| 0).expect("plan");
    assert_eq!(plan.states["map"], NodeState::Folded);
    assert_eq!(plan.states["spare"], NodeState::Culled);
    assert_eq!(plan.states["tam"], NodeState::Run);
    // No pass and no texture for either map: they carry parameters.
    assert!(plan
        .steps
        .iter()
        .all(|s| s.node != "map" && s.node != "spare"));
    assert!(plan
        .resources
        .iter()
        .all(|r| r.ty != SocketType::TonalArtMap));
    let frame = common::render(&graph, inkgraph::defaults::model(), SIZE);
    let state = |id: &str| {
        frame
            .stats
            .nodes
            .iter()
            .find(|n| n.id == id)
            .map(|n| n.state)
            .unwrap_or_else(|| panic!("{id} in the stats"))
    };
    assert_eq!(state("map"), StepState::Folded);
    assert_eq!(state("spare"), StepState::Culled);
    // In tam.ron, tam_hatch still fuses into its pointwise group.
    let preset = common::render(
        &common::preset("tam.ron"),
        inkgraph::defaults::model(),
        SIZE,
    );
    let states: Vec<(&str, StepState)> = preset
        .stats
        .nodes
        .iter()
        .map(|n| (n.id.as_str(), n.state))
        .collect();
    assert!(states.contains(&("tam", StepState::Fused)), "{states:?}");
    assert!(states.contains(&("map", StepState::Folded)), "{states:?}");
    // Unlinked, tam_hatch has no map: the usual message for a required input.
    let unlinked = text.replace(r#""map.map -> tam.map","#, "");
    let error = load(&unlinked).expect_err("no map").to_string();
    assert!(
        error.contains(r#"required input "map" (TonalArtMap) is not connected"#),
        "{error}"
    );
}

#[test]
fn a_map_links_only_to_a_map() {
    for (link, says) in [
        (
            "map.map -> tam.mask",
            "wrong socket type: map is TonalArtMap but mask expects Mask",
        ),
        (
            "scene.mask -> tam.map",
            "wrong socket type: mask is Mask but map expects TonalArtMap",
        ),
    ] {
        let text = with_tam_node(MAP, "").replace(
            r#""map.map -> tam.map","#,
            &format!(r#""map.map -> tam.map", "{link}","#),
        );
        let text = match link.starts_with("map.") {
            // mask is driven by the scene already: drive it from the map alone.
            true => text.replace(r#""scene.mask -> tam.mask","#, ""),
            false => text.replace(r#""map.map -> tam.map","#, ""),
        };
        let error = load(&text).expect_err(link).to_string();
        assert!(
            error.contains("look.ron:") && error.contains(says),
            "{link}: {error}"
        );
    }
    // A map is not an image: the graph's output cannot be one, nor can a frame be.
    let text = with_tam_node(MAP, "").replace(r#"output: "tam.ink""#, r#"output: "map.map""#);
    let error = load(&text).expect_err("map output").to_string();
    assert!(
        error.contains(r#""map.map" is a TonalArtMap"#) && error.contains("not an image"),
        "{error}"
    );
    let graph = common::graph(&with_tam_node(MAP, ""));
    let roots = [Endpoint {
        node: "map".into(),
        socket: "map".into(),
    }];
    let error = Plan::build_for(&graph, &roots, SIZE, SIZE, 4096, &|_| 0)
        .expect_err("a frame of the map")
        .to_string();
    assert!(error.contains("not an image"), "{error}");
}

#[test]
fn an_older_file_with_the_maps_parameters_on_tam_hatch_reads_with_a_tam_node_and_a_note() {
    // Every generator parameter, off its default, as version 3 wrote them.
    let moved = r#""tones": 4, "size": 128, "levels": 3, "width": 2.0, "length": 0.25,
        "angle": 10.0, "cross_angle": -70.0, "cross_tone": 1, "candidates": 6,
        "jitter": 2.0, "seed": 3, "stroke": """#;
    let text = graph_text(
        3,
        &format!(r#""tam": (kind: "tam_hatch", params: {{ {LOOK}, {moved} }}),"#),
        "",
        "tam.ink",
    );
    let graph = load(&text).unwrap_or_else(|e| panic!("{e}"));
    let map = &graph.nodes["tam_map"];
    assert_eq!(map.spec.kind, "tam");
    let expected = common::graph(&with_tam_node(moved, ""));
    assert_eq!(
        map.params, expected.nodes["map"].params,
        "every parameter moved"
    );
    assert_eq!(graph.nodes["tam"].params, expected.nodes["tam"].params);
    assert_eq!(graph.param_links.len(), 1);
    assert_eq!(graph.param_links[0].from.to_string(), "tam_map.map");
    assert_eq!(graph.param_links[0].to.to_string(), "tam.map");
    assert_eq!(graph.notes.len(), 1, "{:?}", graph.notes);
    let note = &graph.notes[0];
    assert!(
        note.contains(r#"node "tam""#) && note.contains(r#""tam_map""#) && note.contains("tones"),
        "{note}"
    );
    // Saved, it is version 4 with the tam node, and reads back without a note.
    let saved = graph.to_document().to_ron();
    let again = load(&saved).unwrap_or_else(|e| panic!("{e}\n{saved}"));
    assert!(
        saved.contains("version: 4") && saved.contains(r#"kind: "tam","#),
        "{saved}"
    );
    assert!(again.notes.is_empty(), "{:?}", again.notes);
    // A version-4 file keeps them where version 4 puts them, and says where that is.
    let misplaced = with_tam_node("", "").replace(LOOK, &format!("{LOOK}, \"tones\": 4"));
    let error = load(&misplaced)
        .expect_err("tones on tam_hatch")
        .to_string();
    assert!(
        error.contains(r#"unknown parameter "tones" for kind "tam_hatch""#)
            && error.contains(r#"a parameter of the "tam" node linked to its "map" input"#),
        "{error}"
    );
    // And `--set` says the same of a loaded graph.
    let mut graph = common::graph(&with_tam_node(MAP, ""));
    let error = graph.set_param("tam", "tones", "3").expect_err("tones");
    assert!(error.contains("map.tones"), "{error}");
    graph
        .set_param("map", "tones", "3")
        .expect("set on the map");
}

#[test]
fn a_maps_picture_is_its_layers() {
    let graph = common::graph(&with_tam_node(MAP, ""));
    let mut renderer = common::renderer(inkgraph::defaults::model());
    let socket = Endpoint {
        node: "map".into(),
        socket: "map".into(),
    };
    let mut shows_its_layers = |graph: &inkgraph::graph::Graph, seed: &str| {
        let shown = renderer.picture(graph, &socket).expect("picture");
        let gpu = renderer.gpu();
        let image = inkgraph::runtime::read_display(&gpu.device, &gpu.queue, &shown).expect("read");
        let layers = inkgraph::nodes::tonal_art_map::generate(&inkgraph::nodes::tam_params(
            &graph.nodes["map"].params,
        ))
        .expect("map")
        .layers_image();
        assert_eq!((image.width, image.height), layers.dimensions());
        let shown: Vec<u8> = image.to_rgb8().pixels().map(|p| p[0]).collect();
        assert!(
            shown == layers.into_raw(),
            "the picture of seed {seed} is its layers image"
        );
    };
    shows_its_layers(&graph, "7");
    // A picture is uploaded only when it changed: another seed (the same size) is
    // shown, and going back shows the first again, never a stale texture.
    let mut reseeded = graph.clone();
    reseeded.set_param("map", "seed", "8").expect("seed");
    shows_its_layers(&reseeded, "8");
    shows_its_layers(&graph, "7 again");
    // A frame socket has no picture: a clear error, not a blank texture.
    let ink = Endpoint {
        node: "tam".into(),
        socket: "ink".into(),
    };
    let error = renderer.picture(&graph, &ink).expect_err("ink").to_string();
    assert!(error.contains("tam.ink"), "{error}");
}
