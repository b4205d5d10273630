//! The RON format: canonical files round-trip byte for byte; edits survive save/load.

mod common;

use inkgraph::graph::{check, GraphDocument};
use inkgraph::nodes::registry;

#[test]
fn presets_are_canonical_and_round_trip_byte_identical() {
    for file in common::preset_files() {
        let text = std::fs::read_to_string(&file).expect("read preset");
        let doc =
            GraphDocument::from_ron(&text).unwrap_or_else(|e| panic!("{}: {e:?}", file.display()));
        let saved = doc.to_ron();
        assert_eq!(
            saved,
            text,
            "{} is not in canonical form (save it with to_ron)",
            file.display()
        );
        let reloaded = GraphDocument::from_ron(&saved).expect("reload");
        assert_eq!(
            reloaded.to_ron(),
            saved,
            "{}: save → load → save changed bytes",
            file.display()
        );
    }
}

#[test]
fn checked_graph_saves_back_to_the_same_document() {
    for file in common::preset_files() {
        let text = std::fs::read_to_string(&file).expect("read preset");
        let doc = GraphDocument::from_ron(&text).expect("parse");
        let graph = check(&doc, registry(), Some(&text))
            .unwrap_or_else(|e| panic!("{}: {e:?}", file.display()));
        let again = graph.to_document();
        assert_eq!(
            again.to_ron(),
            GraphDocument::from_ron(&again.to_ron())
                .expect("parse")
                .to_ron()
        );
        let rechecked = check(&again, registry(), None).expect("saved graph checks");
        assert_eq!(rechecked.nodes.len(), graph.nodes.len());
        assert_eq!(rechecked.links, graph.links);
    }
}

#[test]
fn a_parameter_edit_survives_save_and_load() {
    let text = inkgraph::defaults::GRAPH_RON;
    let mut graph = common::graph(text);
    graph.set_param("gamma", "mode", "srgb").expect("set");
    graph
        .set_param("lighting", "background", "0.1,0.2,0.3")
        .expect("set vector");
    let saved = graph.to_document().to_ron();
    assert!(saved.contains("\"mode\": \"srgb\""), "{saved}");
    let reloaded = common::graph(&saved);
    assert_eq!(reloaded.nodes["gamma"].params.choice("mode"), "srgb");
    let bg = reloaded.nodes["lighting"].params.vec3("background");
    assert!(
        (bg[0] - 0.1).abs() < 1e-6 && (bg[2] - 0.3).abs() < 1e-6,
        "{bg:?}"
    );
}

#[test]
fn set_param_rejects_out_of_range_and_unknown_names() {
    let mut graph = common::graph(inkgraph::defaults::GRAPH_RON);
    let e = graph.set_param("gamma", "gamma", "7").unwrap_err();
    assert!(e.contains("out of range") && e.contains("[1, 3]"), "{e}");
    let e = graph.set_param("gama", "gamma", "2").unwrap_err();
    assert!(e.contains("did you mean \"gamma\""), "{e}");
    let e = graph.set_param("gamma", "mod", "srgb").unwrap_err();
    assert!(e.contains("did you mean \"mode\""), "{e}");
}

#[test]
fn a_presets_positions_and_meta_survive_load_and_save() {
    for file in common::preset_files() {
        let text = std::fs::read_to_string(&file).expect("read preset");
        let doc = GraphDocument::from_ron(&text).expect("parse");
        let graph = inkgraph::graph::load_file(&file, registry()).expect("load");
        let saved = GraphDocument::from_ron(&graph.to_document().to_ron()).expect("reparse");
        assert_eq!(saved.meta, doc.meta, "{}: meta", file.display());
        assert!(
            !doc.meta.name.is_empty(),
            "{}: presets have a name",
            file.display()
        );
        for (id, node) in &doc.nodes {
            assert_eq!(
                saved.nodes[id].pos,
                node.pos,
                "{}: {id}.pos",
                file.display()
            );
        }
    }
}
