//! Every class of bad graph file gets its own message, with file:line:column and the
//! expected name or range, and never a panic. The files live in `tests/bad_graphs/`.

mod common;

use inkgraph::graph::load_file;
use inkgraph::nodes::registry;

/// (file, substrings the error must contain).
const CASES: &[(&str, &[&str])] = &[
    (
        "syntax.ron",
        &["syntax.ron:4:33", "syntax error", "Expected comma"],
    ),
    ("truncated.ron", &["truncated.ron:16:", "syntax error"]),
    ("empty.ron", &["empty.ron:1:1", "the file is empty"]),
    (
        "garbage.ron",
        &["garbage.ron:1:1", "not a text file", "invalid UTF-8"],
    ),
    (
        "unknown_field.ron",
        &[
            "unknown_field.ron:4:",
            "colour",
            "expected one of `kind`, `pos`, `params`, or `muted`",
        ],
    ),
    (
        "bad_version.ron",
        &[
            "bad_version.ron:2:5",
            "unsupported format version 7",
            "reads version 1",
        ],
    ),
    (
        "unknown_kind.ron",
        &[
            "unknown_kind.ron:6:13",
            "node \"light\"",
            "unknown node kind \"lightning\"",
            "did you mean \"lighting\"",
        ],
    ),
    (
        "unknown_socket.ron",
        &[
            "unknown_socket.ron:9:9",
            "no output socket \"normals\"",
            "did you mean \"normal\"",
        ],
    ),
    (
        "unknown_param.ron",
        &[
            "unknown_param.ron:8:17",
            "unknown parameter \"specular_exponant\"",
            "did you mean \"specular_exponent\"",
        ],
    ),
    (
        "wrong_socket_type.ron",
        &[
            "wrong_socket_type.ron:9:9",
            "wrong socket type",
            "depth is Depth but normal expects Normal",
        ],
    ),
    (
        "missing_input.ron",
        &[
            "missing_input.ron:5:9",
            "node \"lighting\"",
            "required input \"position\"",
            "not connected",
        ],
    ),
    (
        "cycle.ron",
        &["cycle.ron:", "cycle", "first -> second -> first"],
    ),
    (
        "out_of_range.ron",
        &[
            "out_of_range.ron:8:17",
            "node \"gamma\"",
            "5.0 is out of range",
            "[1, 3]",
        ],
    ),
    (
        "rounds_to_zero.ron",
        &[
            "rounds_to_zero.ron:9:17",
            "node \"tone\"",
            "out of range",
            "(0, 1000]",
        ],
    ),
    (
        "duplicate_id.ron",
        &["duplicate_id.ron:6:", "duplicate node id \"look\""],
    ),
    (
        "zero_light_direction.ron",
        &[
            "zero_light_direction.ron:8:17",
            "node \"scene\"",
            "light_direction",
            "non-zero",
        ],
    ),
    (
        "wrong_value_type.ron",
        &[
            "wrong_value_type.ron:8:17",
            "expected one of \"power\", \"srgb\", found 3",
        ],
    ),
    (
        "bad_output.ron",
        &[
            "bad_output.ron:6:5",
            "no output socket \"colour\"",
            "albedo, normal, depth",
        ],
    ),
];

#[test]
fn each_bad_graph_class_reports_its_message_with_position() {
    let dir = common::root().join("tests/bad_graphs");
    let mut seen = 0;
    for (file, expected) in CASES {
        let path = dir.join(file);
        let error = match load_file(&path, registry()) {
            Ok(_) => panic!("{file} was accepted"),
            Err(e) => e.to_string(),
        };
        for part in *expected {
            assert!(
                error.contains(part),
                "{file}: error does not mention {part:?}:\n{error}"
            );
        }
        seen += 1;
    }
    let on_disk = std::fs::read_dir(&dir).expect("bad_graphs").count();
    assert_eq!(seen, on_disk, "every file in tests/bad_graphs has a case");
}

#[test]
fn all_problems_are_reported_at_once() {
    let text = r#"(
    version: 1,
    nodes: {
        "a": (kind: "gama"),
        "b": (kind: "gamma", params: { "gamma": 9.0, "mood": "srgb" }),
    },
    links: ["nowhere.color -> b.color"],
    output: "b.color",
)"#;
    let error = inkgraph::graph::load_str(text, std::path::Path::new("many.ron"), registry())
        .unwrap_err()
        .to_string();
    for part in [
        "4 problems",
        "unknown node kind \"gama\"",
        "9.0 is out of range",
        "\"mood\"",
        "no node \"nowhere\"",
    ] {
        assert!(error.contains(part), "missing {part:?} in:\n{error}");
    }
}
