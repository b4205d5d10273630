//! The node registry keeps its promises: one kind = one Rust file + its WGSL (its pass,
//! its pointwise module, or both), every shader composes and validates, and the
//! committed node reference is current.

mod common;

use std::collections::BTreeSet;

use inkgraph::graph::ParamType;
use inkgraph::nodes::registry;

#[test]
fn every_kind_has_its_shader_and_every_shader_its_kind() {
    let root = common::root();
    let stems = |dir: &str| -> BTreeSet<String> {
        std::fs::read_dir(root.join(dir))
            .unwrap_or_else(|e| panic!("{dir}: {e}"))
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
            .map(|p| p.file_stem().expect("stem").to_string_lossy().to_string())
            .collect()
    };
    let passes = stems("shaders");
    let pointwise = stems("shaders/pointwise");
    // A kind whose outputs all carry its parameters (`tam`) has no pass, so no WGSL.
    let passless = |s: &inkgraph::graph::NodeSpec| s.outputs.is_empty();
    let kinds: BTreeSet<String> = registry()
        .specs()
        .filter(|s| !passless(s))
        .map(|s| s.kind.to_string())
        .collect();
    assert_eq!(
        kinds,
        passes.union(&pointwise).cloned().collect(),
        "shaders/*.wgsl, shaders/pointwise/*.wgsl and the registered kinds differ"
    );
    for kind in registry().all() {
        let name = kind.spec().kind;
        assert!(
            root.join(format!("src/nodes/{name}.rs")).is_file(),
            "src/nodes/{name}.rs is missing"
        );
        // The embedded text is the file's: a kind's pass is its own file or, for a
        // pointwise kind without one, the runtime's generated pass.
        let file = |path: String| std::fs::read_to_string(root.join(path)).ok();
        assert_eq!(
            kind.wgsl(),
            file(format!("shaders/{name}.wgsl")).as_deref(),
            "{name}"
        );
        assert_eq!(
            kind.pointwise(),
            file(format!("shaders/pointwise/{name}.wgsl")).as_deref(),
            "{name}"
        );
        assert_eq!(
            kind.wgsl().is_some() || kind.pointwise().is_some(),
            !passless(kind.spec()),
            "{name}: a kind has a shader exactly when it has a frame output"
        );
        assert!(
            !passless(kind.spec()) || !kind.spec().param_outputs.is_empty(),
            "{name} has no output at all"
        );
    }
}

#[test]
fn every_shared_wgsl_module_is_registered() {
    let on_disk: BTreeSet<String> = std::fs::read_dir(common::root().join("shaders/shared"))
        .expect("shaders/shared")
        .map(|e| {
            format!(
                "shaders/shared/{}",
                e.expect("entry").file_name().to_string_lossy()
            )
        })
        .collect();
    let registered: BTreeSet<String> = inkgraph::runtime::SHARED_MODULES
        .iter()
        .map(|(p, _)| p.to_string())
        .collect();
    assert_eq!(on_disk, registered);
}

#[test]
fn every_kind_documents_its_sockets_and_parameters_with_valid_defaults() {
    for spec in registry().specs() {
        assert!(!spec.doc.is_empty(), "{} has no doc", spec.kind);
        for s in spec.sockets(false).chain(spec.sockets(true)) {
            assert!(!s.doc.is_empty(), "{}.{} has no doc", spec.kind, s.name);
            // Parameter sockets, and only they, carry a parameter type.
            let params = spec.param_inputs.iter().chain(spec.param_outputs);
            let is_param = params.clone().any(|p| p.name == s.name);
            assert_eq!(s.ty.carries_params(), is_param, "{}.{}", spec.kind, s.name);
        }
        for p in spec.params {
            assert!(!p.doc.is_empty(), "{}.{} has no doc", spec.kind, p.name);
            let ok = match p.ty {
                ParamType::Float {
                    default,
                    min,
                    max,
                    min_exclusive,
                } => {
                    default <= max
                        && if min_exclusive {
                            default > min
                        } else {
                            default >= min
                        }
                }
                ParamType::Int { default, min, max } => (min..=max).contains(&default),
                ParamType::Choice { default, options } => options.contains(&default),
                ParamType::Vec3 { default, min, max } => {
                    default.iter().all(|v| (min..=max).contains(v))
                }
                ParamType::Bool { .. } | ParamType::Path => true,
            };
            assert!(ok, "{}.{}: default outside its range", spec.kind, p.name);
        }
    }
}

#[test]
fn committed_node_reference_is_current() {
    common::assert_generated_doc_current(
        "docs/nodes.md",
        &inkgraph::docs::nodes_markdown(),
        "run `cargo run -- nodes --markdown > docs/nodes.md` (or INKGRAPH_UPDATE_DOCS=1 cargo test)",
    );
}

/// With and without the `*_gathered` entries (`GATHERS`).
#[test]
fn every_kind_shader_composes_and_validates() {
    for (file, module) in [false, true]
        .into_iter()
        .flat_map(common::every_kind_shader)
    {
        let mut validator = wgpu::naga::valid::Validator::new(
            wgpu::naga::valid::ValidationFlags::all(),
            wgpu::naga::valid::Capabilities::all(),
        );
        validator
            .validate(&module)
            .unwrap_or_else(|e| panic!("{file}: {e:?}"));
        let entry_points: Vec<&str> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert!(
            entry_points.contains(&"vs_main") && entry_points.contains(&"fs_main"),
            "{file}: {entry_points:?}"
        );
    }
}
