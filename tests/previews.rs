//! What the editor asks of the runtime: one frame for several sockets (the preview and
//! every thumbnail), GPU textures with the readback as a separate step, and retained
//! outputs that survive switching the preview, evicted by a memory budget.

mod common;

use inkgraph::graph::Endpoint;
use inkgraph::scene::procedural::default_scene;

fn endpoint(text: &str) -> Endpoint {
    let (node, socket) = text.split_once('.').expect("node.socket");
    Endpoint {
        node: node.to_string(),
        socket: socket.to_string(),
    }
}

/// Every node's first output socket: what the editor's thumbnails show.
fn thumbnails(graph: &inkgraph::graph::Graph) -> Vec<Endpoint> {
    graph
        .nodes
        .values()
        .map(|n| Endpoint {
            node: n.id.clone(),
            socket: n.spec.outputs[0].name.to_string(),
        })
        .collect()
}

#[test]
fn one_frame_renders_several_sockets_and_each_matches_its_own_render() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    let roots = [
        endpoint("scene.normal"),
        graph.output.clone(),
        endpoint("outline.outline"),
    ];
    let frame = renderer.frame(&graph, 48, 48, &roots).expect("frame");
    assert_eq!(frame.outputs.len(), 3);
    // A renderer of its own: this one would reuse the frame's light depth map.
    let alone = common::renderer(default_scene())
        .render(&graph, 48, 48)
        .expect("output alone");
    // Not counting conversions (GL's clears and unpacking, which grow with the targets
    // the scene writes: the normal here, drawn by the fused passes alone).
    let passes = |s: &inkgraph::runtime::FrameStats| s.passes - s.conversion_passes;
    assert!(
        passes(&frame.stats) <= passes(&alone.stats) + 1,
        "the roots share one plan: {} vs {} passes",
        passes(&frame.stats),
        passes(&alone.stats)
    );
    for (texture, root) in frame.outputs.iter().zip(&roots) {
        assert_eq!(&texture.socket, root);
    }
    // Read back after the fact, in any order.
    let output = renderer.read_back(&frame.outputs[1]);
    let frame = renderer.frame(&graph, 48, 48, &roots).expect("frame again");
    let output_again = renderer.read_back(&frame.outputs[1]).expect("read back");
    assert!(output.is_ok());
    assert_eq!(output_again.pixels, alone.image.pixels);
    let mut single = graph.clone();
    single.output = endpoint("scene.normal");
    let normal = renderer.render(&single, 48, 48).expect("normal alone");
    let normal_root = renderer.read_back(&frame.outputs[0]).expect("read back");
    assert_eq!(normal_root.pixels, normal.image.pixels);
}

#[test]
fn switching_the_preview_between_rendered_sockets_reruns_nothing() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    // The thumbnails read each node's first output. The scene's normal is loaded by
    // the tangent outline (its shading normals), so it is held from the first frame
    // on any model, and previewing it runs nothing.
    let rerun_for_normal = [
        (common::coarse_model(), Vec::<&str>::new()),
        (default_scene(), vec![]),
    ];
    for (model, first_normal) in rerun_for_normal {
        let mut renderer = common::renderer(model);
        renderer.set_incremental(true);
        let mut roots = thumbnails(&graph);
        roots.push(graph.output.clone());
        renderer.frame(&graph, 48, 48, &roots).expect("first frame");
        for (preview, reruns) in [
            ("scene.normal", first_normal),
            ("lighting.color", vec![]),
            ("outline.outline", vec![]),
            ("scene.albedo", vec![]),
            ("scene.normal", vec![]),
        ] {
            let mut roots = thumbnails(&graph);
            roots.push(endpoint(preview));
            let frame = renderer.frame(&graph, 48, 48, &roots).expect("frame");
            let ran: Vec<&str> = frame
                .stats
                .nodes
                .iter()
                .filter(|n| n.state == "ran")
                .map(|n| n.id.as_str())
                .collect();
            assert_eq!(ran, reruns, "previewing {preview}");
            // Not counting conversions (GL's clears and unpacking).
            let passes = frame.stats.passes - frame.stats.conversion_passes;
            assert_eq!(passes as usize, reruns.len(), "previewing {preview}");
        }
    }
}

#[test]
fn retained_outputs_survive_a_preview_switch_and_are_evicted_beyond_the_budget() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    // A coarse model, whose albedo the look's passes draw rather than load.
    let mut renderer = common::renderer(common::coarse_model());
    renderer.set_incremental(true);
    let whole = [graph.output.clone()];
    let early = [endpoint("scene.albedo")];
    renderer.frame(&graph, 48, 48, &whole).expect("whole look");
    let full = renderer.cached_bytes();
    // Previewing the albedo alone needs only the scene (its pass again: the look's
    // passes draw the albedo, `Plan::drawn`); the rest is kept (budget 1 GiB)…
    renderer.frame(&graph, 48, 48, &early).expect("albedo");
    assert_eq!(
        renderer.cached_bytes(),
        full + 48 * 48 * 8,
        "the albedo added"
    );
    let back = renderer.frame(&graph, 48, 48, &whole).expect("whole again");
    assert_eq!(back.stats.passes, 0, "the look was evicted");
    // …until the budget is below it: then only the last frame's outputs stay.
    renderer.set_cache_budget(1);
    renderer.frame(&graph, 48, 48, &early).expect("albedo");
    assert!(
        renderer.cached_bytes() < full,
        "{} of {full}",
        renderer.cached_bytes()
    );
    let again = renderer.frame(&graph, 48, 48, &whole).expect("whole again");
    assert!(again.stats.passes > 0, "evicted nodes must run again");
    assert_eq!(
        again.stats.node("scene").expect("scene").state,
        "cached",
        "the scene served the last frame and stays"
    );
}

#[test]
fn a_socket_the_graph_does_not_have_is_an_error() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    let error = renderer
        .frame(&graph, 16, 16, &[endpoint("nobody.color")])
        .err()
        .expect("an unknown root is refused");
    assert!(error.to_string().contains("nobody.color"), "{error}");
    assert!(renderer.frame(&graph, 16, 16, &[]).is_err());
}

#[test]
fn display_textures_show_what_the_png_shows_without_a_cpu_copy() {
    let graph = inkgraph::defaults::graph().expect("default graph");
    let mut renderer = common::renderer(default_scene());
    let roots = [
        graph.output.clone(),
        endpoint("scene.normal"),
        endpoint("outline.outline"),
    ];
    let frame = renderer.frame(&graph, 40, 40, &roots).expect("frame");
    for shown in &frame.outputs {
        let png = renderer.read_back(shown).expect("read back").to_rgb8();
        let shown_texture = renderer.display(shown).expect("display");
        assert_eq!(
            shown_texture.texture.format(),
            inkgraph::runtime::DISPLAY_FORMAT
        );
        let gpu = renderer.gpu();
        let displayed = inkgraph::runtime::read_display(&gpu.device, &gpu.queue, &shown_texture)
            .expect("read the display texture")
            .to_rgb8();
        let worst = png
            .pixels()
            .zip(displayed.pixels())
            .flat_map(|(p, d)| (0..3).map(move |c| (i32::from(p.0[c]) - i32::from(d.0[c])).abs()))
            .max()
            .expect("pixels");
        // One step of 8-bit rounding at most (the display pass and the PNG encode round separately).
        assert!(
            worst <= 1,
            "{}: the display differs from the PNG by {worst}/255",
            shown.socket
        );
    }
}
