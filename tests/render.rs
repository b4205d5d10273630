//! Rendering on the adapter wgpu finds (lavapipe in CI): the model lands where the
//! camera says, unused branches never run, and the default look is shaded.

mod common;

use glam::{Vec3, Vec4Swizzles};
use inkgraph::graph::{Endpoint, Graph};
use inkgraph::scene::procedural::default_scene;
use inkgraph::scene::{frame, CameraMode, CameraSetup, Framing};

/// Centroid and area (pixels) of the covered part of a mask image.
fn coverage(image: &inkgraph::runtime::Image) -> (f32, f32, f32) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in 0..image.height {
        for x in 0..image.width {
            if image.at(x, y)[0] > 0.5 {
                sx += x as f32 + 0.5;
                sy += y as f32 + 0.5;
                n += 1.0;
            }
        }
    }
    (sx / n, sy / n, n)
}

/// Where the camera puts the model's bounding-box centre, in pixels.
fn predicted_centre(
    mode: CameraMode,
    framing: Framing,
    size: u32,
    offset_x_radii: f32,
) -> (f32, f32) {
    let model = default_scene();
    let setup = CameraSetup {
        mode,
        framing,
        rotate_deg: Vec3::ZERO,
        fov_y_deg: 40.0,
        aspect: 1.0,
        ..Default::default()
    };
    let camera = frame(&model.bounds, &setup, &model.cameras).expect("camera");
    let right = camera.view.inverse().x_axis.truncate();
    let centre = camera.model.transform_point3(model.bounds.center())
        + right * offset_x_radii * model.bounds.radius();
    let clip = camera.proj * camera.view * centre.extend(1.0);
    let ndc = clip.xy() / clip.w;
    (
        (ndc.x * 0.5 + 0.5) * size as f32,
        (0.5 - ndc.y * 0.5) * size as f32,
    )
}

#[test]
fn the_model_is_where_the_camera_says() {
    let size = 96;
    for (mode, name) in [
        (CameraMode::Isometric, "iso"),
        (CameraMode::Orthographic, "ortho"),
    ] {
        let graph = common::scene_only("mask", &format!("\"camera\": \"{name}\""));
        let frame = common::render(&graph, default_scene(), size);
        let (cx, cy, area) = coverage(&frame.image);
        assert!(
            area > 0.05 * (size * size) as f32,
            "{name}: the model covers {area} px"
        );
        let (px, py) = predicted_centre(mode, Framing::Fit, size, 0.0);
        // The mask's centroid is the silhouette's, not the box centre's: allow 15% of the image.
        let tolerance = 0.15 * size as f32;
        assert!(
            (cx - px).abs() < tolerance && (cy - py).abs() < tolerance,
            "{name}: centroid ({cx}, {cy}) vs camera ({px}, {py})"
        );
    }
}

#[test]
fn translating_the_model_moves_it_by_the_projected_offset() {
    let size = 128;
    let base = common::render(
        &common::scene_only("mask", "\"camera\": \"ortho\", \"framing\": \"sphere\""),
        default_scene(),
        size,
    );
    // Sphere framing leaves room at the sides: the moved model stays whole in the frame.
    let moved = common::render(
        &common::scene_only(
            "mask",
            "\"camera\": \"ortho\", \"framing\": \"sphere\", \"translate\": [0.25, 0.0, 0.0]",
        ),
        default_scene(),
        size,
    );
    let (x0, y0, a0) = coverage(&base.image);
    let (x1, y1, a1) = coverage(&moved.image);
    let expected = predicted_centre(CameraMode::Orthographic, Framing::Sphere, size, 0.25).0
        - predicted_centre(CameraMode::Orthographic, Framing::Sphere, size, 0.0).0;
    assert!(expected > 5.0, "the offset is visible: {expected} px");
    assert!(
        ((x1 - x0) - expected).abs() < 1.0,
        "moved {} px, camera says {expected}",
        x1 - x0
    );
    assert!(
        (y1 - y0).abs() < 0.5 && (a1 - a0).abs() / a0 < 0.05,
        "same height and area"
    );
}

#[test]
fn an_unused_branch_is_culled_and_runs_no_pass() {
    let text = r#"(
        version: 1,
        nodes: {
            "scene": (kind: "scene"),
            "lighting": (kind: "lighting"),
            "gamma": (kind: "gamma"),
            "heavy": (kind: "lighting", params: { "specular_exponent": 500.0 }),
            "heavy_gamma": (kind: "gamma"),
            "heavy_scene": (kind: "scene", params: { "rotate": [0.0, 90.0, 0.0] }),
        },
        links: [
            "scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position",
            "lighting.color -> gamma.color",
            "heavy_scene.albedo -> heavy.albedo", "heavy_scene.normal -> heavy.normal", "scene.position -> heavy.position",
            "heavy.color -> heavy_gamma.color",
        ],
        output: "gamma.color",
    )"#;
    let frame = common::render(&common::graph(text), common::coarse_model(), 32);
    // Lighting and gamma fused into one pass, which draws the G-buffer values it reads
    // from the model over the model's depth (so it shades the model's pixels only):
    // the scene itself writes nothing. The unused branch's own scene does not count.
    assert_eq!(frame.stats.passes - frame.stats.conversion_passes, 2);
    for id in ["heavy", "heavy_gamma", "heavy_scene"] {
        let node = frame.stats.node(id).expect("listed");
        assert_eq!(node.state, "culled");
        assert_eq!(node.gpu_ms, None);
    }
    assert_eq!(frame.stats.node("lighting").expect("listed").state, "fused");
    let scene = frame.stats.node("scene").expect("listed");
    assert!(scene.outputs.is_empty(), "drawn: {:?}", scene.outputs);
}

#[test]
fn default_look_is_shaded_and_finite() {
    let graph = inkgraph::defaults::graph().expect("embedded graph");
    let frame = common::render(&graph, default_scene(), 64);
    assert!(
        frame
            .image
            .pixels
            .iter()
            .all(|p| p.iter().all(|v| v.is_finite())),
        "no NaN/Inf"
    );
    let lum: Vec<f32> = frame
        .image
        .pixels
        .iter()
        .map(|p| p[0] + p[1] + p[2])
        .collect();
    let mean = lum.iter().sum::<f32>() / lum.len() as f32;
    let var = lum.iter().map(|l| (l - mean).powi(2)).sum::<f32>() / lum.len() as f32;
    assert!(var.sqrt() > 0.05, "not a flat colour (std {})", var.sqrt());
}

#[test]
fn translating_along_the_view_axis_never_clips_the_model() {
    // The documented range is [-10, 10] radii; near/far used to stay put, so the model
    // was cut from about ±0.5 radii and gone by ±3.
    let size = 64;
    let mask = |params: &str| {
        common::render(&common::scene_only("mask", params), default_scene(), size).image
    };
    for camera in ["iso", "ortho"] {
        let base = mask(&format!("\"camera\": \"{camera}\""));
        for z in [-10.0, -3.0, -0.5, 0.5, 3.0, 10.0] {
            let moved = mask(&format!(
                "\"camera\": \"{camera}\", \"translate\": [0.0, 0.0, {z}]"
            ));
            // Orthographic: the same picture wherever the model is along the axis.
            let differ = (0..base.pixels.len())
                .filter(|&i| (base.pixels[i][0] - moved.pixels[i][0]).abs() > 0.5)
                .count();
            assert_eq!(
                differ, 0,
                "{camera} translate z {z}: {differ} pixels differ"
            );
        }
    }
    // Perspective: nearer is bigger, farther smaller, never cut by the depth range.
    let (_, _, area0) = coverage(&mask("\"camera\": \"perspective\""));
    for (z, bigger) in [(-3.0, false), (-0.5, false), (0.5, true)] {
        let (_, _, area) = coverage(&mask(&format!(
            "\"camera\": \"perspective\", \"translate\": [0.0, 0.0, {z}]"
        )));
        assert!(
            area > 0.05 * area0,
            "perspective translate z {z}: covers {area} px"
        );
        assert_eq!(
            area > area0,
            bigger,
            "perspective translate z {z}: {area} vs {area0} px"
        );
    }
}

#[test]
fn a_frame_after_one_with_the_other_depth_direction_is_drawn_as_by_a_fresh_renderer() {
    // The covered passes test the model's depth: their pipelines must follow the
    // frame's depth direction (reversed-Z flips it), not the first frame's.
    let graph = common::preset("sketch.ron");
    let mut reversed = graph.clone();
    reversed
        .set_param("scene", "reversed_z", "true")
        .expect("reversed_z");
    let model = common::fox();
    let roots = [
        Endpoint {
            node: "shadow".into(),
            socket: "shadow".into(),
        },
        graph.output.clone(),
    ];
    let images = |renderer: &mut inkgraph::runtime::Renderer, g: &Graph| {
        common::render_roots(renderer, g, 64, &roots)
    };
    for (before, after) in [(&reversed, &graph), (&graph, &reversed)] {
        let fresh = images(&mut common::renderer(model.clone()), after);
        let mut renderer = common::renderer(model.clone());
        images(&mut renderer, before);
        let next = images(&mut renderer, after);
        assert_eq!(fresh[0], next[0], "the shadow");
        assert_eq!(fresh[1], next[1], "the image");
    }
}

#[test]
fn the_lights_depth_map_is_drawn_again_only_when_the_light_or_the_model_moves() {
    // cel.ron on a coarse model: the second frame reuses the first's depth map and the
    // camera's depth of the model its covered pass tests (two passes fewer), and the
    // antialias's coverage, centre samples and marks (three fewer); a turned
    // model moves its shadow and its pixels, so that frame draws both again, and every
    // frame matches a fresh renderer's.
    let graph = common::preset("cel.ron");
    let model = common::coarse_model();
    let mut turned = graph.clone();
    turned
        .set_param("scene", "rotate", "0,40,0")
        .expect("rotate");
    let mut renderer = common::renderer(model.clone());
    let first = renderer.render(&graph, 64, 64).expect("first");
    let again = renderer.render(&graph, 64, 64).expect("again");
    // Not counting conversions (the uniform background found on the first frame).
    let passes = |f: &inkgraph::runtime::RenderedFrame| f.stats.passes - f.stats.conversion_passes;
    assert_eq!(
        passes(&again) + 2 + 3,
        passes(&first),
        "the light's pass, the model's depth and the coverage skipped"
    );
    assert_eq!(again.image.pixels, first.image.pixels);
    let moved = renderer.render(&turned, 64, 64).expect("turned");
    assert_eq!(
        passes(&moved),
        passes(&first),
        "the light's pass and the model's depth drawn again"
    );
    let fresh = common::renderer(model)
        .render(&turned, 64, 64)
        .expect("fresh");
    assert_eq!(moved.image.pixels, fresh.image.pixels);
    assert_ne!(moved.image.pixels, first.image.pixels);
}

#[test]
fn a_background_that_varies_by_pixel_is_kept_while_what_it_depends_on_stays() {
    // sketch.ron on the Fox: the paper background of its last group is drawn on every
    // pixel the first time a key is seen, drawn into a kept image outside the outline's
    // rectangle the second (one pass more), and copied in after (that pass fewer),
    // with only the rectangle drawn again. An outline slider leaves it kept; a paper
    // slider or a turned model makes it again. Every frame matches a fresh renderer's.
    let graph = common::preset("sketch.ron");
    let model = common::fox();
    let passes = |f: &inkgraph::runtime::RenderedFrame| f.stats.passes - f.stats.conversion_passes;
    let fresh = |graph: &inkgraph::graph::Graph| {
        common::renderer(model.clone())
            .render(graph, 96, 96)
            .expect("fresh")
            .image
            .pixels
    };
    let mut renderer = common::renderer(model.clone());
    renderer.render(&graph, 96, 96).expect("first");
    let fresh_kept = renderer.render(&graph, 96, 96).expect("second");
    let kept = renderer.render(&graph, 96, 96).expect("third");
    assert_eq!(
        passes(&kept) + 1,
        passes(&fresh_kept),
        "the kept image drawn once"
    );
    assert_eq!(kept.image.pixels, fresh(&graph));
    assert_eq!(fresh_kept.image.pixels, kept.image.pixels);

    let mut outline = graph.clone();
    outline
        .set_param("outline", "threshold", "0.3")
        .expect("threshold");
    for _ in 0..2 {
        let frame = renderer.render(&outline, 96, 96).expect("outline slider");
        assert_eq!(passes(&frame), passes(&kept), "still kept");
        assert_eq!(frame.image.pixels, fresh(&outline));
    }

    let mut paper = outline.clone();
    paper.set_param("paper", "opacity", "0.4").expect("opacity");
    let mut turned = outline.clone();
    turned
        .set_param("scene", "rotate", "0,40,0")
        .expect("rotate");
    for changed in [&paper, &turned] {
        let frames: Vec<_> = (0..3)
            .map(|_| renderer.render(changed, 96, 96).expect("changed"))
            .collect();
        assert_eq!(passes(&frames[1]), passes(&frames[2]) + 1, "made again");
        for frame in &frames {
            assert_eq!(frame.image.pixels, fresh(changed));
        }
    }

    // Supersampled, the kept image is of the supersampled size.
    renderer.set_supersample(2).expect("supersample");
    let frames: Vec<_> = (0..3)
        .map(|_| renderer.render(&graph, 48, 48).expect("supersampled"))
        .collect();
    let mut plain = common::renderer(model.clone());
    plain.set_supersample(2).expect("supersample");
    let once = plain.render(&graph, 48, 48).expect("fresh supersampled");
    for frame in &frames {
        assert_eq!(frame.image.pixels, once.image.pixels);
    }
}

#[test]
fn a_steady_frame_draws_the_g_buffer_over_the_kept_depth_of_the_model_as_a_fresh_one_does() {
    // From the second frame of a camera on, the scene draws over the depth of the model
    // kept from the frame before, under an `Equal` test (each covered pixel shaded once,
    // no depth cleared or written). Every target holds what a fresh renderer's first
    // frame stores, with and without reversed-Z.
    let mut models = common::all_models("the steady G-buffer");
    if let Some(shared) = common::shared_assets("the steady G-buffer on ../shared") {
        models.push(shared.join("Fox.glb"));
    }
    let sockets = [
        "albedo",
        "normal",
        "depth",
        "position",
        "mask",
        "zbuffer",
        "face_normal",
    ];
    let roots: Vec<Endpoint> = sockets
        .iter()
        .map(|socket| Endpoint {
            node: "scene".into(),
            socket: socket.to_string(),
        })
        .collect();
    let targets = |renderer: &mut inkgraph::runtime::Renderer, graph: &Graph| {
        common::render_roots(renderer, graph, 48, &roots)
    };
    for path in &models {
        let model = inkgraph::scene::load_model(path).expect("model");
        for params in ["", r#""reversed_z": true"#] {
            let graph = common::scene_only("albedo", params);
            let fresh = targets(&mut common::renderer(model.clone()), &graph);
            let mut renderer = common::renderer(model.clone());
            targets(&mut renderer, &graph);
            let steady = targets(&mut renderer, &graph);
            for (socket, (fresh, steady)) in sockets.iter().zip(fresh.iter().zip(&steady)) {
                assert!(fresh == steady, "{socket} ({params}) on {}", path.display());
            }
        }
    }
}

#[test]
fn a_frame_without_profiling_renders_the_same_and_times_no_pass() {
    // `bench --speed` times frames without timestamp queries, as a peer's are, and
    // profiles the same frame after: the image is the same, only the GPU times are gone.
    let graph = common::preset("sketch.ron");
    let mut renderer = common::renderer(common::fox());
    let profiled = renderer.render(&graph, 64, 64).expect("profiled");
    renderer.set_profile(false);
    let plain = renderer.render(&graph, 64, 64).expect("plain");
    renderer.set_profile(true);
    let again = renderer.render(&graph, 64, 64).expect("profiled again");
    assert!(plain.image.pixels == profiled.image.pixels);
    assert!(again.image.pixels == profiled.image.pixels);
    let timed = |f: &inkgraph::runtime::RenderedFrame| {
        f.stats.nodes.iter().filter(|n| n.gpu_ms.is_some()).count()
    };
    assert_eq!(timed(&plain), 0);
    if renderer.gpu().timestamps {
        assert!(timed(&profiled) > 0 && timed(&again) == timed(&profiled));
    }
}

/// `render --frames` submits the next frame before the last one is read (its readback
/// and PNG overlap the GPU's work): a frame finished late, on another thread, after
/// later frames were submitted into the same pooled textures, still holds its own
/// image, not theirs. Three turntable poses of the sketch look on the Fox, at 200²
/// (not a multiple of 64 pixels: the copy's padded rows are decoded too).
#[test]
fn a_frame_read_after_later_ones_were_submitted_keeps_its_own_image() {
    let mut graph = common::preset("sketch.ron");
    let mut renderer = common::renderer(common::fox());
    let pose = |graph: &mut Graph, degrees: u32| {
        graph
            .set_param("scene", "rotate", &format!("0,{degrees},0"))
            .expect("rotate");
    };
    let angles = [0, 40, 80];
    let alone: Vec<_> = angles
        .iter()
        .map(|&degrees| {
            pose(&mut graph, degrees);
            renderer.render(&graph, 200, 200).expect("render").image
        })
        .collect();
    assert_ne!(alone[0].pixels, alone[1].pixels, "the poses differ");
    let pending: Vec<_> = angles
        .iter()
        .map(|&degrees| {
            pose(&mut graph, degrees);
            renderer.submit(&graph, 200, 200).expect("submit")
        })
        .collect();
    // The last first, the first last, each on a thread of its own.
    let mut read: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = pending
            .into_iter()
            .rev()
            .map(|frame| scope.spawn(move || frame.finish().expect("finish").image))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("join"))
            .collect()
    });
    read.reverse();
    for ((degrees, alone), read) in angles.iter().zip(&alone).zip(&read) {
        assert!(
            alone.pixels == read.pixels,
            "the frame at {degrees}° read after later ones differs from it rendered alone"
        );
    }
}
