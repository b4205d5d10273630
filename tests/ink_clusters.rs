//! Outlines draw lines, not dots: a crease test that fires at some pixels only leaves
//! isolated clusters of ink (≤ 3 pixels, 8-connected, inside the model) that `dilate`
//! then grows into blots. Counted on the outline mask of `outline_tangent.ron` (the
//! default look's method: face normals, crease angle, slope-aware distance) at 512² on
//! every model: with `despeckle` off (what the crease test itself leaves) and at the
//! default (none left, the lines kept). `INKGRAPH_CLUSTER_DEBUG=DIR` writes each default
//! mask there (ink white, model dark blue) to look at.

mod common;

use inkgraph::graph::{Endpoint, Graph};
use inkgraph::runtime::Renderer;

const SIZE: u32 = 512;

/// Pieces of at most `small` pixels.
fn small_clusters(on: &[bool], small: usize) -> usize {
    common::pieces(on, SIZE as usize, SIZE as usize)
        .iter()
        .filter(|p| p.size <= small)
        .count()
}

/// `outline_tangent.ron`, and the same with `despeckle` off.
fn presets() -> (Graph, Graph) {
    let graph = inkgraph::graph::load_file(
        &common::root().join("graphs/outline_tangent.ron"),
        inkgraph::nodes::registry(),
    )
    .expect("preset");
    let mut raw = graph.clone();
    raw.set_param("outline", "despeckle", "0")
        .expect("despeckle off");
    (graph, raw)
}

/// The outline's ink inside the model, and the model's mask.
fn ink_inside(renderer: &mut Renderer, graph: &Graph) -> (Vec<bool>, Vec<bool>) {
    let roots = [
        Endpoint {
            node: "outline".into(),
            socket: "outline".into(),
        },
        Endpoint {
            node: "scene".into(),
            socket: "mask".into(),
        },
    ];
    let frame = renderer.frame(graph, SIZE, SIZE, &roots).expect("frame");
    let ink = renderer.read_back(&frame.outputs[0]).expect("ink");
    let mask = renderer.read_back(&frame.outputs[1]).expect("mask");
    let inside: Vec<bool> = mask.pixels.iter().map(|m| m[0] > 0.5).collect();
    let on = ink
        .pixels
        .iter()
        .zip(&inside)
        .map(|(i, &m)| i[0] > 0.5 && m)
        .collect();
    (on, inside)
}

#[test]
fn tangent_outlines_leave_no_isolated_ink_clusters_on_any_model_and_keep_their_lines() {
    let (graph, raw_graph) = presets();
    let mut counts = Vec::new();
    for path in common::all_models("isolated ink clusters") {
        let model = inkgraph::scene::load_model_with(&path, &Default::default()).expect("model");
        let mut renderer = common::renderer(model);
        let (raw, _) = ink_inside(&mut renderer, &raw_graph);
        let (on, inside) = ink_inside(&mut renderer, &graph);
        let name = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        if let Ok(dir) = std::env::var("INKGRAPH_CLUSTER_DEBUG") {
            let shown = image::RgbImage::from_fn(SIZE, SIZE, |x, y| {
                let i = (y * SIZE + x) as usize;
                match (on[i], inside[i]) {
                    (true, _) => image::Rgb([255, 255, 255]),
                    (false, true) => image::Rgb([40, 40, 60]),
                    (false, false) => image::Rgb([0, 0, 0]),
                }
            });
            shown
                .save(std::path::Path::new(&dir).join(format!("{name}.png")))
                .expect("write the debug mask");
        }
        // Despeckle only takes ink away: its pass runs on the pixels the first marked.
        assert!(
            on.iter().zip(&raw).all(|(&o, &r)| !o || r),
            "{name}: despeckle inked a pixel the outline left blank"
        );
        let ink = |on: &[bool]| on.iter().filter(|&&o| o).count();
        counts.push((
            name,
            small_clusters(&raw, 3),
            small_clusters(&on, 3),
            ink(&raw),
            ink(&on),
        ));
    }
    eprintln!(
        "isolated clusters (≤ 3 px) without, with despeckle; ink pixels inside the model \
         without, with: {counts:?}"
    );
    for (name, raw_clusters, clusters, raw_ink, ink) in &counts {
        // The crease test alone, measured on lavapipe: faceted models (Fox 2, spider 10,
        // the boxes 0) are lines; smooth ones keep the ends of fading creases as dots
        // (Spot 12-20, teapot 22, bunny 41), more since stills are framed on the
        // model's vertices (larger on screen: with the box fit, Fox 1, teapot 2, spider
        // 5, Spot 15-27, bunny 35). Before the crease angle and the slope-aware
        // distance: Fox 334, Spot 131, teapot 67, spider 293, bunny 164.
        let bound = match name.as_str() {
            "spider.obj" => 10,
            "teapot.obj" => 25,
            n if n.starts_with("spot") || n.starts_with("stanford") => 45,
            _ => 5,
        };
        assert!(
            *raw_clusters <= bound,
            "{name}: {raw_clusters} isolated clusters without despeckle (bound {bound})"
        );
        // At the defaults: at most 5 (the target; despeckle drops every piece
        // of ≤ 3 px, so 0), and the lines kept: the specks are a few percent of the ink
        // at most (measured: bunny 2.4 %, Spot 1.5 %, Fox 0.04 %).
        assert!(*clusters <= 5, "{name}: {clusters} isolated clusters");
        assert!(
            *ink as f64 >= 0.95 * *raw_ink as f64,
            "{name}: despeckle kept {ink} of {raw_ink} ink pixels"
        );
        if *raw_ink > 0 {
            assert!(*ink > 50, "{name}: the outline keeps its lines ({ink} px)");
        }
    }
}

#[test]
fn despeckle_leaves_a_cubes_lines_as_they_are() {
    // A cube's creases and silhouette are long lines: despeckle (3) changes none of them.
    let cube = common::model(
        vec![common::cube(glam::Vec3::ZERO, 1.0, [0.7, 0.7, 0.7, 1.0])],
        None,
    );
    let (graph, raw_graph) = presets();
    let mut renderer = common::renderer(cube);
    let (raw, _) = ink_inside(&mut renderer, &raw_graph);
    let (on, _) = ink_inside(&mut renderer, &graph);
    assert!(
        raw.iter().filter(|&&o| o).count() > 500,
        "the cube has lines"
    );
    assert_eq!(raw, on, "lines are not specks");
}

#[test]
fn despeckle_drops_exactly_the_pieces_of_at_most_its_count() {
    // Against the 8-connected pieces of the raw outline found on the CPU, on the whole
    // frame, for every count: most ink pixels are decided from their 3×3 neighbourhood,
    // the rest by the search, and neither may differ from the pieces (those touching
    // the frame's border aside: the kernels clamp there).
    const SMALL: u32 = 256;
    let (_, raw_graph) = presets();
    let outline = |renderer: &mut Renderer, graph: &Graph| -> Vec<bool> {
        let roots = [Endpoint {
            node: "outline".into(),
            socket: "outline".into(),
        }];
        let frame = renderer.frame(graph, SMALL, SMALL, &roots).expect("frame");
        let ink = renderer.read_back(&frame.outputs[0]).expect("ink");
        ink.pixels.iter().map(|i| i[0] > 0.5).collect()
    };
    for path in common::all_models("despeckle against the pieces") {
        let model = inkgraph::scene::load_model_with(&path, &Default::default()).expect("model");
        let mut renderer = common::renderer(model);
        let raw = outline(&mut renderer, &raw_graph);
        let (pieces, label) = common::labelled_pieces(&raw, SMALL as usize, SMALL as usize);
        for count in 1..=3 {
            let mut graph = raw_graph.clone();
            graph
                .set_param("outline", "despeckle", &count.to_string())
                .expect("despeckle");
            let despeckled = outline(&mut renderer, &graph);
            let wrong = (0..raw.len())
                .filter(|&i| raw[i] && !pieces[label[i]].touches_edge)
                .filter(|&i| despeckled[i] != (pieces[label[i]].size > count))
                .count();
            let specks = pieces.iter().filter(|p| p.size <= count).count();
            assert_eq!(
                wrong,
                0,
                "{}: despeckle {count} ({specks} pieces to drop)",
                path.display()
            );
            assert!(
                despeckled.iter().zip(&raw).all(|(&d, &r)| !d || r),
                "despeckle inked a pixel"
            );
        }
    }
}
