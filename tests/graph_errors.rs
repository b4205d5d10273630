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
            "expected one of `kind`, `pos`, `params`, `muted`, `collapsed`, or `thumbnail_hidden`",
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
        "tam_size.ron",
        &[
            "tam_size.ron:9:17",
            "node \"tam\"",
            "size 200 is not a power of two",
        ],
    ),
    (
        "wrong_value_type.ron",
        &[
            "wrong_value_type.ron:8:17",
            "expected one of \"power\", \"srgb\", found 3",
        ],
    ),
    // The parser's advice to its own callers (ron's `recursion_limit`, raw identifiers,
    // serde's untagged enum) is replaced by what the file needs.
    (
        "too_deep.ron",
        &["too_deep.ron:7:", "nested too deeply", "at most 128 levels"],
    ),
    (
        "not_a_name.ron",
        &[
            "not_a_name.ron:6:13",
            "`is-muted` is not a name",
            "letters, digits and `_`",
        ],
    ),
    (
        "not_a_value.ron",
        &[
            "not_a_value.ron:7:",
            "expected a parameter value",
            "a list of numbers",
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

/// Each copy of a repeated link is reported where it is written, not all at the first
/// copy's place, and a file of many copies lists the first 50 problems and counts the
/// rest (a million copies once printed 169 MB, every line at the same 32:9).
#[test]
fn repeated_links_are_each_reported_at_their_own_line_and_the_list_is_capped() {
    let graph = |copies: usize| {
        let link = "        \"scene.albedo -> gamma.color\",\n";
        format!(
            "(\n    version: 1,\n    nodes: {{\n        \"scene\": (kind: \"scene\"),\n        \
             \"gamma\": (kind: \"gamma\"),\n    }},\n    links: [\n{}    ],\n    \
             output: \"gamma.color\",\n)\n",
            link.repeat(copies)
        )
    };
    let error = |copies| {
        inkgraph::graph::load_str(
            &graph(copies),
            std::path::Path::new("copies.ron"),
            registry(),
        )
        .unwrap_err()
        .to_string()
    };
    // Links from line 8: the first copy is the link, each later one a problem.
    let three = error(3);
    let lines: Vec<&str> = three.lines().skip(1).collect();
    assert_eq!(lines.len(), 2, "{three}");
    assert!(lines[0].contains("copies.ron:9:9:"), "{three}");
    assert!(lines[1].contains("copies.ron:10:9:"), "{three}");

    let many = error(201);
    let listed: Vec<&str> = many
        .lines()
        .filter(|l| l.contains("driven twice"))
        .collect();
    assert!(many.starts_with("copies.ron: 200 problems"), "{many}");
    assert_eq!(listed.len(), 50, "{many}");
    assert!(listed[49].contains("copies.ron:58:9:"), "{many}");
    assert!(
        many.ends_with("… and 150 more problems (the first 50 are listed)"),
        "{many}"
    );
}

/// A light direction however short is a direction: `[1e-10, 0, 0]` was refused as
/// "[0, 0, 0] has no direction" (its squared length is under the old test's 1e-12).
#[test]
fn a_short_light_direction_is_a_direction() {
    let graph = |direction: &str| {
        format!(
            r#"(version: 1, nodes: {{ "scene": (kind: "scene", params: {{ "light": "custom", "light_direction": {direction} }}) }}, links: [], output: "scene.albedo")"#
        )
    };
    let load =
        |text: &str| inkgraph::graph::load_str(text, std::path::Path::new("light.ron"), registry());
    assert!(load(&graph("[1e-10, 0.0, 0.0]")).is_ok());
    let error = load(&graph("[0.0, 0.0, 0.0]")).unwrap_err().to_string();
    assert!(error.contains("[0, 0, 0] has no direction"), "{error}");
}
