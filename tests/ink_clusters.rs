//! Outlines draw lines, not dots: a crease test that fires at some pixels only leaves
//! isolated clusters of ink (≤ 3 pixels, 8-connected, inside the model) that `dilate`
//! then grows into blots. Counted on the raw outline mask of `outline_tangent.ron` (the
//! default look's method: face normals, crease angle, slope-aware distance) at 512² on
//! every model. `INKGRAPH_CLUSTER_DEBUG=DIR` writes each mask there (ink white, model
//! dark blue) to look at.

mod common;

use inkgraph::graph::Endpoint;

/// Pieces of at most `small` pixels.
fn small_clusters(on: &[bool], width: usize, height: usize, small: usize) -> usize {
    common::pieces(on, width, height)
        .iter()
        .filter(|p| p.size <= small)
        .count()
}

#[test]
fn tangent_outlines_leave_few_isolated_ink_clusters_on_every_model() {
    const SIZE: u32 = 512;
    let graph = inkgraph::graph::load_file(
        &common::root().join("graphs/outline_tangent.ron"),
        inkgraph::nodes::registry(),
    )
    .expect("preset");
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
    let mut counts = Vec::new();
    for path in common::all_models("isolated ink clusters") {
        let model = inkgraph::scene::load_model_with(&path, &Default::default()).expect("model");
        let mut renderer = common::renderer(model);
        let frame = renderer.frame(&graph, SIZE, SIZE, &roots).expect("frame");
        let ink = renderer.read_back(&frame.outputs[0]).expect("ink");
        let mask = renderer.read_back(&frame.outputs[1]).expect("mask");
        let on: Vec<bool> = ink
            .pixels
            .iter()
            .zip(&mask.pixels)
            .map(|(i, m)| i[0] > 0.5 && m[0] > 0.5)
            .collect();
        let name = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        if let Ok(dir) = std::env::var("INKGRAPH_CLUSTER_DEBUG") {
            let shown = image::RgbImage::from_fn(SIZE, SIZE, |x, y| {
                let i = (y * SIZE + x) as usize;
                match (on[i], mask.pixels[i][0] > 0.5) {
                    (true, _) => image::Rgb([255, 255, 255]),
                    (false, true) => image::Rgb([40, 40, 60]),
                    (false, false) => image::Rgb([0, 0, 0]),
                }
            });
            shown
                .save(std::path::Path::new(&dir).join(format!("{name}.png")))
                .expect("write the debug mask");
        }
        let lines = on.iter().filter(|&&o| o).count();
        counts.push((
            name,
            small_clusters(&on, SIZE as usize, SIZE as usize, 3),
            lines,
        ));
    }
    eprintln!("isolated clusters (≤ 3 px) / ink pixels inside the model: {counts:?}");
    for (name, clusters, lines) in &counts {
        // Measured on lavapipe: faceted models (Fox 1, teapot 2, spider 5, the boxes
        // 0) are lines; smooth scanned ones keep the ends of fading creases as dots
        // (spot 15-27, bunny 35). Before the crease angle and the slope-aware distance:
        // Fox 334, spot 131, teapot 67, spider 293, bunny 164.
        let bound = match name.as_str() {
            "spider.obj" => 10,
            n if n.starts_with("spot") || n.starts_with("stanford") => 45,
            _ => 5,
        };
        assert!(
            *clusters <= bound,
            "{name}: {clusters} isolated clusters (bound {bound}) in {lines} ink pixels"
        );
        if *lines > 0 {
            assert!(
                *lines > 50,
                "{name}: the outline keeps its lines ({lines} px)"
            );
        }
    }
}
