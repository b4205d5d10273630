//! `tam_hatch` (issue #33) on the GPU: the ink a tonal art map renders follows the
//! tone curve on a flat surface, Webb's thresholds leave far fewer grey pixels than
//! Praun's blend, strokes are only added as the light dims, zooming keeps the tone and
//! the strokes' width in pixels, triplanar and object strokes stay on a turning surface
//! where screen-space ones slide, and `bench --speed` times the map's generation and
//! `tam_hatch` against `hatch`.

mod common;

use glam::Vec3;

const SIZE: u32 = 160;

/// A square facing the front camera, filling most of the frame.
fn card() -> inkgraph::scene::Model {
    let corners = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    ];
    common::model(
        vec![common::quad(corners, Vec3::Z, [0.7, 0.7, 0.7, 1.0])],
        None,
    )
}

/// The card lit from `angle` degrees off its normal, so n·l = cos(angle), through
/// `tam_hatch` with `params`, output `output`.
fn lit_card(angle: f32, params: &str, output: &str) -> inkgraph::graph::Graph {
    let (sin, cos) = angle.to_radians().sin_cos();
    common::graph(&format!(
        r#"(version: 1, nodes: {{
            "scene": (kind: "scene", params: {{ "camera": "ortho", "light": "custom", "light_direction": [{sin}, 0.0, {cos}] }}),
            "lighting": (kind: "lighting"),
            "tam": (kind: "tam_hatch", params: {{ {params} }}),
        }}, links: [
            "scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position",
            "lighting.terms -> tam.terms", "scene.depth -> tam.depth", "scene.normal -> tam.normal", "scene.mask -> tam.mask",
        ], output: "{output}")"#
    ))
}

/// The red channel of `output` at each pixel of the card's interior (4 px in from its
/// edge, where the mask is exactly 1).
fn interior(
    renderer: &mut inkgraph::runtime::Renderer,
    graph: &inkgraph::graph::Graph,
    mask: &[bool],
) -> Vec<f32> {
    let image = renderer.render(graph, SIZE, SIZE).expect("render").image;
    image
        .pixels
        .iter()
        .zip(mask)
        .filter(|(_, &inside)| inside)
        .map(|(p, _)| p[0])
        .collect()
}

fn card_interior(renderer: &mut inkgraph::runtime::Renderer) -> Vec<bool> {
    let mask = renderer
        .render(
            &common::scene_only("mask", r#""camera": "ortho""#),
            SIZE,
            SIZE,
        )
        .expect("render")
        .image;
    let s = SIZE as i32;
    let on = |x: i32, y: i32| {
        x >= 0 && y >= 0 && x < s && y < s && mask.pixels[(y * s + x) as usize][0] >= 1.0
    };
    (0..s * s)
        .map(|i| (-4..=4).all(|d| on(i % s + d, i / s) && on(i % s, i / s + d)))
        .collect()
}

fn mean(values: &[f32]) -> f32 {
    values.iter().sum::<f32>() / values.len() as f32
}

/// The card at 11 steps of diffuse, 1 down to 0: for each, 1 − n·l as the lighting
/// measured it and the ink of every interior pixel.
fn diffuse_steps(renderer: &mut inkgraph::runtime::Renderer, params: &str) -> Vec<(f32, Vec<f32>)> {
    let mask = card_interior(renderer);
    assert!(
        mask.iter().filter(|&&m| m).count() > (SIZE * SIZE / 2) as usize,
        "the card fills the frame"
    );
    (0..=10)
        .map(|step| {
            let angle = (1.0 - step as f32 / 10.0).acos().to_degrees();
            let diffuse = mean(&interior(
                renderer,
                &lit_card(angle, params, "lighting.terms"),
                &mask,
            ));
            (
                1.0 - diffuse,
                interior(renderer, &lit_card(angle, params, "tam.ink"), &mask),
            )
        })
        .collect()
}

// At 0.5 pixels a texel the card (≈ 150 px) shows about 1.2 tiles of level 1 (128²):
// the mean over a part of a tile is the tile's tone within about a hundredth.
const MODES: [(&str, &str); 2] = [
    ("blend", r#""mode": "blend", "scale": 0.5"#),
    ("threshold", r#""mode": "threshold", "scale": 0.5"#),
];

#[test]
fn rendered_ink_follows_the_tone_curve_in_both_modes_and_thresholds_leave_few_greys() {
    let mut renderer = common::renderer(card());
    let mut greys = Vec::new();
    // The map's whole range, then the default curve (0.6 where n·l = 0).
    for darkest in [1.0f32, 0.6] {
        for (mode, params) in MODES {
            let params = format!(r#"{params}, "darkest": {darkest}"#);
            let steps = diffuse_steps(&mut renderer, &params);
            let mut previous = -1.0;
            for (unlit, ink) in &steps {
                let darkness = darkest * unlit;
                let ink_mean = mean(ink);
                println!("{mode}, darkest {darkest}: darkness {darkness:.3} ink {ink_mean:.4}");
                // The map's tones are within 0.02 of their targets; the rest is the part
                // of a tile the card shows.
                assert!(
                    (ink_mean - darkness).abs() <= 0.03,
                    "{mode}, darkest {darkest}: darkness {darkness:.3} renders ink {ink_mean:.4}"
                );
                assert!(
                    ink_mean > previous,
                    "{mode}, darkest {darkest}: ink {ink_mean:.4} at darkness {darkness:.3} is not above {previous:.4}"
                );
                previous = ink_mean;
            }
            if darkest == 1.0 {
                let grey = steps
                    .iter()
                    .flat_map(|(_, ink)| ink)
                    .filter(|&&v| v > 0.1 && v < 0.9)
                    .count() as f32;
                let all = steps.iter().map(|(_, ink)| ink.len()).sum::<usize>() as f32;
                greys.push(grey / all);
            }
        }
    }
    println!(
        "grey pixels: blend {:.4}, threshold {:.4}",
        greys[0], greys[1]
    );
    // Webb et al.'s point: thresholds keep strokes at full contrast.
    assert!(
        greys[1] <= greys[0] / 4.0,
        "grey share: threshold {:.4}, blend {:.4}",
        greys[1],
        greys[0]
    );
}

/// Each projection has an entry of its own for each mode (`TamHatch::pointwise_entry`),
/// in the fused shader and in the node's own pass: each renders the tone, fused and alone
/// alike, and the two modes differ (with one octave, as Webb's thresholds should: fewer
/// greys).
#[test]
fn every_mode_and_projection_renders_its_own_code_fused_and_alone() {
    let mut renderer = common::renderer(card());
    let mask = card_interior(&mut renderer);
    // n·l = 0.405: darkness 0.6 × 0.595 = 0.357, halfway between tones 1 and 2 of 6,
    // where blend mixes two images half and half.
    let (angle, darkness) = (0.405f32.acos().to_degrees(), 0.357);
    for projection in ["screen_shift", "triplanar", "object"] {
        let (mut greys, mut inks) = (Vec::new(), Vec::new());
        for mode in ["blend", "threshold"] {
            let params = format!(r#""mode": "{mode}", "projection": "{projection}", "scale": 0.5"#);
            let graph = lit_card(angle, &params, "tam.ink");
            let [fused, alone] = [true, false].map(|fuse| {
                renderer.set_fuse(fuse);
                interior(&mut renderer, &graph, &mask)
            });
            renderer.set_fuse(true);
            assert!(fused.iter().chain(&alone).all(|v| v.is_finite()));
            let (fused_mean, alone_mean) = (mean(&fused), mean(&alone));
            println!("{projection}, {mode}: ink {fused_mean:.4} fused, {alone_mean:.4} alone");
            assert!(
                (fused_mean - darkness).abs() <= 0.05,
                "{projection}, {mode}: ink {fused_mean:.4} at darkness {darkness}"
            );
            assert!(
                (fused_mean - alone_mean).abs() <= 0.01,
                "{projection}, {mode}: fused {fused_mean:.4}, alone {alone_mean:.4}"
            );
            let grey = fused.iter().filter(|&&v| v > 0.1 && v < 0.9).count();
            greys.push(grey as f32 / fused.len() as f32);
            inks.push(fused);
        }
        let apart = mean(
            &inks[0]
                .iter()
                .zip(&inks[1])
                .map(|(a, b)| (a - b).abs())
                .collect::<Vec<_>>(),
        );
        println!(
            "{projection}: grey share blend {:.4}, threshold {:.4}; modes apart {apart:.4}",
            greys[0], greys[1]
        );
        assert!(apart > 0.05, "{projection}: the modes draw the same ink");
        // `object` mixes two octaves of the map everywhere, which greys either mode.
        if projection != "object" {
            assert!(
                greys[1] <= greys[0] / 2.0,
                "{projection}: grey share threshold {:.4}, blend {:.4}",
                greys[1],
                greys[0]
            );
        }
    }
}

#[test]
fn as_the_light_dims_strokes_are_only_added() {
    let mut renderer = common::renderer(card());
    let mask = card_interior(&mut renderer);
    for (mode, params) in MODES {
        // Ten frames, n·l from 0.95 down to 0.05.
        let frames: Vec<Vec<f32>> = (0..10)
            .map(|k| {
                let diffuse = 0.95 - 0.1 * k as f32;
                interior(
                    &mut renderer,
                    &lit_card(diffuse.acos().to_degrees(), params, "tam.ink"),
                    &mask,
                )
            })
            .collect();
        for (k, pair) in frames.windows(2).enumerate() {
            let blanked = pair[0]
                .iter()
                .zip(&pair[1])
                .filter(|(&a, &b)| a >= 0.5 && b < 0.5)
                .count();
            let lighter = pair[0]
                .iter()
                .zip(&pair[1])
                .filter(|(&a, &b)| b < a - 1.0 / 255.0)
                .count();
            assert_eq!(
                blanked,
                0,
                "{mode}: {blanked} inked pixels turn blank from frame {k} to {}",
                k + 1
            );
            assert_eq!(
                lighter,
                0,
                "{mode}: {lighter} pixels lose ink from frame {k} to {}",
                k + 1
            );
        }
    }
}

/// One frame of a unit sphere turned `angle` degrees about the vertical, under the front
/// camera and a fixed light, through `tam_hatch` with `params`: the ink, the view-space
/// position and normal at each pixel.
fn turned_sphere(
    renderer: &mut inkgraph::runtime::Renderer,
    angle: f32,
    params: &str,
) -> Vec<Vec<[f32; 4]>> {
    let graph = common::graph(&format!(
        r#"(version: 1, nodes: {{
            "scene": (kind: "scene", params: {{ "camera": "ortho", "light": "custom", "light_direction": [0.3, 0.5, 0.8], "rotate": [0.0, {angle}, 0.0] }}),
            "lighting": (kind: "lighting"),
            "tam": (kind: "tam_hatch", params: {{ "scale": 2.0, {params} }}),
        }}, links: [
            "scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position",
            "lighting.terms -> tam.terms", "scene.depth -> tam.depth", "scene.normal -> tam.normal", "scene.mask -> tam.mask",
            "scene.rest_position -> tam.rest",
        ], output: "tam.ink")"#
    ));
    let root = |node: &str, socket: &str| inkgraph::graph::Endpoint {
        node: node.into(),
        socket: socket.into(),
    };
    common::render_roots(
        renderer,
        &graph,
        SIZE,
        &[
            root("tam", "ink"),
            root("scene", "position"),
            root("scene", "normal"),
        ],
    )
}

/// Of the surface points seen in two frames a degree apart (followed by turning each
/// frame's view-space point about the sphere's centre), the share whose pixel is inked
/// (≥ ½) in both or in neither.
fn kept_ink(frames: &[Vec<Vec<[f32; 4]>>], centre: Vec3) -> (f32, usize) {
    let s = SIZE as usize;
    let (mut kept, mut seen) = (0usize, 0usize);
    for pair in frames.windows(2) {
        let ([ink, position, normal], [next_ink, next_position, _]) = (&pair[0][..], &pair[1][..])
        else {
            unreachable!("three outputs")
        };
        // Front orthographic camera: pixels are an affine function of view x and y,
        // found from the two extreme covered pixels of each axis.
        let covered: Vec<usize> = (0..s * s).filter(|&i| position[i][3] > 0.5).collect();
        let fit = |axis: usize, pixel: &dyn Fn(usize) -> f32| {
            let (lo, hi) = covered
                .iter()
                .fold((covered[0], covered[0]), |(lo, hi), &i| {
                    (
                        if position[i][axis] < position[lo][axis] {
                            i
                        } else {
                            lo
                        },
                        if position[i][axis] > position[hi][axis] {
                            i
                        } else {
                            hi
                        },
                    )
                });
            let a = (pixel(hi) - pixel(lo)) / (position[hi][axis] - position[lo][axis]);
            (a, pixel(lo) - a * position[lo][axis])
        };
        let (ax, bx) = fit(0, &|i| (i % s) as f32 + 0.5);
        let (ay, by) = fit(1, &|i| (i / s) as f32 + 0.5);
        // The scene turns the model by +1° about world y (right-handed); the front
        // camera's view axes are the world's.
        let turn = glam::Quat::from_rotation_y(1f32.to_radians());
        for &i in covered.iter().filter(|&&i| normal[i][2] > 0.5) {
            let p = Vec3::new(position[i][0], position[i][1], position[i][2]);
            let q = centre + turn * (p - centre);
            let (x, y) = (
                (ax * q.x + bx).floor() as i64,
                (ay * q.y + by).floor() as i64,
            );
            if x < 0 || y < 0 || x >= s as i64 || y >= s as i64 {
                continue;
            }
            let j = y as usize * s + x as usize;
            let there = Vec3::new(
                next_position[j][0],
                next_position[j][1],
                next_position[j][2],
            );
            if next_position[j][3] > 0.5 && there.distance(q) < 0.02 {
                seen += 1;
                kept += usize::from((ink[i][0] >= 0.5) == (next_ink[j][0] >= 0.5));
            }
        }
    }
    (kept as f32 / seen.max(1) as f32, seen)
}

#[test]
fn on_a_turning_sphere_triplanar_and_object_strokes_stay_on_the_surface() {
    let sphere = common::model(
        vec![common::sphere(Vec3::ZERO, 1.0, [0.7, 0.7, 0.7, 1.0])],
        None,
    );
    let mut renderer = common::renderer(sphere);
    let mut shares = Vec::new();
    // A map seeded anew every frame: strokes that owe nothing to the frame before.
    let cases = [
        ("screen_shift", r#""projection": "screen_shift""#),
        ("triplanar", r#""projection": "triplanar""#),
        ("re-seeded", r#""projection": "triplanar", "seed": SEED"#),
        ("object", r#""projection": "object""#),
    ];
    for (name, params) in cases {
        let frames: Vec<_> = (0..6)
            .map(|k| {
                turned_sphere(
                    &mut renderer,
                    k as f32,
                    &params.replace("SEED", &(k + 10).to_string()),
                )
            })
            .collect();
        // The centre in view space: every point less its unit normal.
        let (position, normal) = (&frames[0][1], &frames[0][2]);
        let on: Vec<usize> = (0..position.len())
            .filter(|&i| position[i][3] > 0.5)
            .collect();
        let centre = on
            .iter()
            .map(|&i| {
                Vec3::new(
                    position[i][0] - normal[i][0],
                    position[i][1] - normal[i][1],
                    position[i][2] - normal[i][2],
                )
            })
            .sum::<Vec3>()
            / on.len() as f32;
        let (share, seen) = kept_ink(&frames, centre);
        println!("{name}: {share:.3} of {seen} surface points keep their ink from one degree to the next");
        shares.push(share);
    }
    // Measured on lavapipe and llvmpipe GL alike: 0.888 (screen_shift), 0.978 (triplanar),
    // 0.742 (re-seeded).
    assert!(
        shares[1] >= 0.95 && shares[1] > shares[0],
        "triplanar keeps {:.3}, screen_shift {:.3}",
        shares[1],
        shares[0]
    );
    assert!(
        shares[2] < shares[0] && shares[2] < shares[1] - 0.1,
        "re-seeded keeps {:.3}, screen_shift {:.3}",
        shares[2],
        shares[0]
    );
    assert!(
        shares[3] >= 0.95 && shares[3] > shares[0],
        "object keeps {:.3}, screen_shift {:.3}",
        shares[3],
        shares[0]
    );
}

#[test]
fn zooming_keeps_the_tone_through_and_between_the_levels() {
    let mut renderer = common::renderer(card());
    let mask = card_interior(&mut renderer);
    // Pixels a finest texel from 1 (level 0) to 0.25 (level 2), with the cross-fades
    // between levels at 0.7 and 0.35.
    for mode in ["blend", "threshold"] {
        for diffuse in [0.7f32, 0.4] {
            let darkness = 1.0 - diffuse;
            let means: Vec<f32> = [1.0f32, 0.7, 0.5, 0.35, 0.25]
                .iter()
                .map(|scale| {
                    let params = format!(r#""mode": "{mode}", "scale": {scale}, "darkest": 1.0"#);
                    mean(&interior(
                        &mut renderer,
                        &lit_card(diffuse.acos().to_degrees(), &params, "tam.ink"),
                        &mask,
                    ))
                })
                .collect();
            println!("{mode} at darkness {darkness:.1}: mean ink {means:?} at 1, 0.7, 0.5, 0.35, 0.25 px a texel");
            let spread = means.iter().cloned().fold(f32::MIN, f32::max)
                - means.iter().cloned().fold(f32::MAX, f32::min);
            assert!(
                spread <= 0.03,
                "{mode} at darkness {darkness:.1}: mean ink {means:?} over the zoom"
            );
        }
    }
}

/// The mean width, in pixels, of the strokes in `ink` (the card's interior pixels of a
/// `SIZE`² frame, `mask`): twice the inked area over the length of the strokes' edges,
/// which is the perimeter of a long thin stroke, about twice its length. The edge
/// length is the ink's total variation, the sum of its gradient's length between
/// interior pixels, so an edge counts the same at any angle and however it is filtered.
fn stroke_width(ink: &[f32], mask: &[bool]) -> f32 {
    let s = SIZE as usize;
    let mut full = vec![None; s * s];
    let mut k = 0;
    for (i, inside) in mask.iter().enumerate() {
        if *inside {
            full[i] = Some(ink[k]);
            k += 1;
        }
    }
    let (mut area, mut edges) = (0.0f32, 0.0f32);
    for y in 0..s - 1 {
        for x in 0..s - 1 {
            let i = y * s + x;
            if let (Some(v), Some(right), Some(down)) = (full[i], full[i + 1], full[i + s]) {
                area += v;
                edges += ((right - v).powi(2) + (down - v).powi(2)).sqrt();
            }
        }
    }
    2.0 * area / edges
}

#[test]
fn zooming_keeps_the_strokes_width_in_pixels() {
    let mut renderer = common::renderer(card());
    let mask = card_interior(&mut renderer);
    // A light tone (darkness 0.2, before the cross-hatching): strokes seldom meet, so
    // their edges are their outlines. Scales s and 2s on a level each (0.5 and 1 px a
    // finest texel) and in the cross-fade between two (0.35 and 0.7).
    for mode in ["blend", "threshold"] {
        for (s, double) in [(0.5f32, 1.0f32), (0.35, 0.7)] {
            let widths: Vec<f32> = [s, double]
                .iter()
                .map(|scale| {
                    let params = format!(r#""mode": "{mode}", "scale": {scale}, "darkest": 1.0"#);
                    let ink = interior(
                        &mut renderer,
                        &lit_card(0.8f32.acos().to_degrees(), &params, "tam.ink"),
                        &mask,
                    );
                    stroke_width(&ink, &mask)
                })
                .collect();
            println!(
                "{mode}: stroke width {:.2} px at {s} px a texel, {:.2} px at {double}",
                widths[0], widths[1]
            );
            assert!(
                (widths[0] - widths[1]).abs() <= 0.5,
                "{mode}: strokes {:.2} px wide at {s} px a texel, {:.2} px at {double}",
                widths[0],
                widths[1]
            );
        }
    }
}

/// `bench --speed` of `graphs` at 32² for one frame, run in `dir`: its stdout and its
/// JSON report.
fn bench_speed(dir: &std::path::Path, graphs: &[&std::path::Path]) -> (String, serde_json::Value) {
    let json = dir.join("speed.json");
    let mut args = vec!["bench", "--speed"];
    args.extend(graphs.iter().map(|g| g.to_str().expect("utf-8 path")));
    args.extend(["--frames", "1", "--size", "32x32", "--json"]);
    args.push(json.to_str().expect("utf-8 path"));
    let out = common::inkgraph(dir, &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    (stdout, common::read_json(&json))
}

#[test]
fn bench_speed_times_the_maps_generation_and_tam_hatch_against_hatch() {
    let dir = tempfile::tempdir().expect("tempdir");
    let graph = |name: &str| common::root().join("graphs").join(name);
    let (sketch, tam) = (graph("sketch.ron"), graph("tam.ron"));
    let (stdout, report) = bench_speed(dir.path(), &[&sketch, &tam]);
    // tam.ron's one map, the default: 6 tones of 256² × 4 levels.
    let generated = report["tam_generation"].as_array().expect("tam_generation");
    assert_eq!(generated.len(), 1, "{generated:?}");
    assert_eq!(generated[0]["graph"], "tam");
    assert_eq!(
        generated[0]["stroke"], "",
        "tam.ron draws the built-in stroke"
    );
    assert_eq!(
        (
            generated[0]["size"].as_u64(),
            generated[0]["levels"].as_u64()
        ),
        (Some(256), Some(4))
    );
    assert!(generated[0]["ms"].as_f64().expect("ms") > 0.0);
    // sketch.ron is tam.ron with hatch in tam_hatch's place; nothing else pairs.
    let against = report["tam_hatch_against_hatch"]
        .as_array()
        .expect("against");
    assert_eq!(against.len(), 1, "{against:?}");
    assert_eq!(
        (&against[0]["graph"], &against[0]["against"]),
        (&"tam".into(), &"sketch".into())
    );
    assert!(
        against[0]["fused_frame_extra_trivial_passes"].is_f64(),
        "{}",
        against[0]
    );
    assert!(
        stdout.contains("tam against sketch: one pass each"),
        "{stdout}"
    );
}

#[test]
fn bench_speed_generates_a_map_with_the_stroke_image_its_node_names() {
    let dir = tempfile::tempdir().expect("tempdir");
    image::RgbaImage::from_fn(32, 8, |x, _| image::Rgba([0, 0, 0, (x * 8) as u8]))
        .save(dir.path().join("bar.png"))
        .expect("write bar.png");
    let tam = std::fs::read_to_string(common::root().join("graphs/tam.ron")).expect("tam.ron");
    let with_stroke = tam.replacen(
        "kind: \"tam\",\n            pos: (440.0, 400.0),\n            params: {},",
        "kind: \"tam\",\n            pos: (440.0, 400.0),\n            params: { \"stroke\": \"bar.png\" },",
        1,
    );
    assert_ne!(
        with_stroke, tam,
        "tam.ron's map node moved: update this test"
    );
    let graph = dir.path().join("tam.ron");
    std::fs::write(&graph, with_stroke).expect("write the graph");
    let (stdout, report) = bench_speed(dir.path(), &[&graph]);
    let generated = report["tam_generation"].as_array().expect("tam_generation");
    assert_eq!(generated.len(), 1, "{generated:?}");
    assert_eq!(generated[0]["stroke"], "bar.png");
    assert!(
        stdout.contains("the stroke bar.png, generated in"),
        "{stdout}"
    );
}

#[test]
fn a_stroke_image_draws_the_map_and_a_missing_corrupt_or_blank_one_is_an_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A black bar on transparency, fading in and out along its length.
    image::RgbaImage::from_fn(32, 8, |x, _| {
        let end = (2.0 * x as f32 / 31.0 - 1.0).abs();
        image::Rgba([0, 0, 0, (255.0 * (1.0 - end * end)) as u8])
    })
    .save(dir.path().join("bar.png"))
    .expect("write bar.png");
    image::RgbaImage::from_pixel(16, 4, image::Rgba([255, 255, 255, 255]))
        .save(dir.path().join("white.png"))
        .expect("write white.png");
    std::fs::write(dir.path().join("broken.png"), b"not a PNG").expect("write broken.png");
    let mut renderer = common::renderer(card());
    let mask = card_interior(&mut renderer);
    let card_with = |stroke: &str, angle: f32| {
        let mut graph = lit_card(
            angle,
            &format!(r#""scale": 0.5, "darkest": 1.0, "stroke": "{stroke}""#),
            "tam.ink",
        );
        graph.base_dir = Some(dir.path().to_path_buf());
        graph
    };
    for (file, says) in [
        ("missing.png", "missing.png"),
        ("broken.png", "cannot decode"),
        ("white.png", "no ink"),
    ] {
        let error = renderer
            .render(&card_with(file, 60.0), SIZE, SIZE)
            .err()
            .unwrap_or_else(|| panic!("{file} renders"))
            .to_string();
        assert!(
            error.contains(r#"node "tam""#) && error.contains("stroke") && error.contains(says),
            "{file}: {error}"
        );
    }
    // The bar's map keeps the tone (n·l = 0.5 and 0.2) and is not the built-in stroke's.
    for diffuse in [0.5f32, 0.2] {
        let angle = diffuse.acos().to_degrees();
        let ink = interior(&mut renderer, &card_with("bar.png", angle), &mask);
        let builtin = interior(
            &mut renderer,
            &lit_card(angle, r#""scale": 0.5, "darkest": 1.0"#, "tam.ink"),
            &mask,
        );
        let (m, darkness) = (mean(&ink), 1.0 - diffuse);
        let differ = ink
            .iter()
            .zip(&builtin)
            .filter(|(a, b)| (*a - *b).abs() > 0.5)
            .count();
        println!("bar.png at darkness {darkness:.1}: mean ink {m:.4}; {differ} pixels differ from the built-in stroke's");
        assert!(
            (m - darkness).abs() <= 0.03,
            "bar.png: darkness {darkness:.1} renders {m:.4}"
        );
        assert!(
            differ > ink.len() / 10,
            "bar.png draws the built-in stroke ({differ} pixels differ)"
        );
    }
}

/// The README's image of the default map's layers (`docs/images/tam_layers.png`: tones
/// lightest to darkest from left to right, mip levels finest at the top, each at its
/// own size, ink dark on white) is what the generator makes (`layers_image`, which the
/// editor shows as a `tam` node's thumbnail); `INKGRAPH_UPDATE_DOCS=1` draws it again.
#[test]
fn the_readmes_image_of_the_maps_layers_is_the_generators() {
    use inkgraph::nodes::tonal_art_map::{generate, TamParams};
    let drawn = generate(&TamParams::default())
        .expect("the default map")
        .layers_image();
    let rel = "docs/images/tam_layers.png";
    let path = common::root().join(rel);
    if std::env::var_os("INKGRAPH_UPDATE_DOCS").is_some() {
        drawn
            .save(&path)
            .unwrap_or_else(|e| panic!("write {rel}: {e}"));
    }
    let committed = image::open(&path)
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
        .to_luma8();
    assert!(
        committed == drawn,
        "{rel} is stale: INKGRAPH_UPDATE_DOCS=1 cargo test --test tam"
    );
}
