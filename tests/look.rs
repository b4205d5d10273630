//! The look at the defaults, measured as the round-3 comparison with Blender and three.js
//! measured it (shared/DESIGN.md, "How the look is measured"): smooth silhouettes,
//! colours that keep their hue, lines without specks and without blobs on thin parts.
//! Each measure is taken on a shipped model or a generated one with the traits of the
//! held-out peers' models (a saturated yellow texture; a T-posed figure with thin rings).

mod common;

use glam::Vec3;
use inkgraph::graph::{Endpoint, Graph};
use inkgraph::runtime::Renderer;
use inkgraph::scene::Model;

/// Test renders stay at or below 256².
const SIZE: u32 = 256;

/// 8-bit display values, row-major, as the PNG holds them.
struct Picture {
    size: usize,
    pixels: Vec<[u8; 3]>,
}

impl Picture {
    fn of(pixels: &[[f32; 4]], size: u32) -> Picture {
        let to8 = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        Picture {
            size: size as usize,
            pixels: pixels
                .iter()
                .map(|p| [to8(p[0]), to8(p[1]), to8(p[2])])
                .collect(),
        }
    }

    fn at(&self, x: usize, y: usize) -> [f64; 3] {
        self.pixels[y * self.size + x].map(f64::from)
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

/// `graph`'s output on `model`, and the same frame with the model moved out of view:
/// the background alone (the paper's grain included), to tell the model's pixels by.
fn render_with_background(graph: &Graph, model: &Model) -> (Picture, Picture) {
    let mut renderer = common::renderer(model.clone());
    let image = render(&mut renderer, graph);
    let mut away = graph.clone();
    away.set_param("scene", "translate", "10,0,0")
        .expect("translate");
    let background = render(&mut renderer, &away);
    (image, background)
}

fn render(renderer: &mut Renderer, graph: &Graph) -> Picture {
    let frame = renderer.render(graph, SIZE, SIZE).expect("render");
    Picture::of(&frame.image.pixels, SIZE)
}

/// The pixels within one (8-neighbourhood) of the model's geometric outline: where the
/// scene's mask changes. A preset whose light faces are the paper's own colour
/// (paper.ron: no textures, paper over all) has model pixels that pass for background;
/// the lines around those faces are not the silhouette, and are not measured as such.
fn outline_band(graph: &Graph, model: &Model) -> Vec<bool> {
    let mut renderer = common::renderer(model.clone());
    let mask = Endpoint {
        node: "scene".into(),
        socket: "mask".into(),
    };
    let inside: Vec<bool> = common::render_roots(&mut renderer, graph, SIZE, &[mask])[0]
        .iter()
        .map(|p| p[0] > 0.5)
        .collect();
    let n = SIZE as usize;
    (0..n * n)
        .map(|i| {
            let (x, y) = ((i % n) as i64, (i / n) as i64);
            let around = (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (x + dx, y + dy)));
            around
                .filter(|(x, y)| (0..n as i64).contains(x) && (0..n as i64).contains(y))
                .any(|(x, y)| inside[y as usize * n + x as usize] != inside[i])
        })
        .collect()
}

/// The model's pixels: those differing from the background by more than 8/255 in some
/// channel.
fn model_mask(image: &Picture, background: &Picture) -> Vec<bool> {
    image
        .pixels
        .iter()
        .zip(&background.pixels)
        .map(|(a, b)| (0..3).any(|i| a[i].abs_diff(b[i]) > 8))
        .collect()
}

/// Blended silhouette share: of the model pixels with a background 4-neighbour (3 px
/// from the border skipped) in `band`, the share lying between that neighbour's colour
/// and the fill 1-2 px inward (the one farther from the background; skipped if it is
/// within 40 of it) at t in [0.15, 0.85], within 0.3× the segment's length of it.
fn blended_share(image: &Picture, mask: &[bool], band: &[bool]) -> f64 {
    let n = image.size;
    let (mut counted, mut blended) = (0usize, 0usize);
    for y in 3..n - 3 {
        for x in 3..n - 3 {
            if !mask[y * n + x] || !band[y * n + x] {
                continue;
            }
            let steps = [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)];
            let Some((dx, dy)) = steps
                .into_iter()
                .find(|(dx, dy)| !mask[(y as i64 + dy) as usize * n + (x as i64 + dx) as usize])
            else {
                continue;
            };
            let at = |k: i64| image.at((x as i64 - k * dx) as usize, (y as i64 - k * dy) as usize);
            let background = at(-1);
            let fill = [at(1), at(2)]
                .into_iter()
                .max_by(|a, b| distance(*a, background).total_cmp(&distance(*b, background)))
                .expect("two");
            let length = distance(fill, background);
            if length < 40.0 {
                continue;
            }
            counted += 1;
            let here = at(0);
            let segment: Vec<f64> = (0..3).map(|i| fill[i] - background[i]).collect();
            let t = (0..3)
                .map(|i| (here[i] - background[i]) * segment[i])
                .sum::<f64>()
                / (length * length);
            let off: [f64; 3] = std::array::from_fn(|i| background[i] + t * segment[i]);
            if (0.15..=0.85).contains(&t) && distance(here, off) <= 0.3 * length {
                blended += 1;
            }
        }
    }
    assert!(
        counted > 100,
        "too few silhouette pixels measured: {counted}"
    );
    blended as f64 / counted as f64
}

/// The share of the model's pixels with two or more channels at 255.
fn two_channel_share(image: &Picture, mask: &[bool]) -> f64 {
    let clipped = image
        .pixels
        .iter()
        .zip(mask)
        .filter(|(p, m)| **m && p.iter().filter(|v| **v == 255).count() >= 2)
        .count();
    clipped as f64 / mask.iter().filter(|m| **m).count() as f64
}

/// The pixel of the `SIZE`² frame that `camera` projects world point `p` into.
fn front_pixel(camera: &inkgraph::scene::CameraMatrices, p: Vec3) -> (usize, usize) {
    let clip = (camera.proj * camera.view * camera.model).project_point3(p);
    (
        ((clip.x + 1.0) * 0.5 * SIZE as f32) as usize,
        ((1.0 - clip.y) * 0.5 * SIZE as f32) as usize,
    )
}

#[test]
fn every_preset_blends_its_silhouette_at_the_defaults() {
    // Before the antialias node every preset measured 0.00-0.02 on both models (each
    // silhouette pixel either the model's or the background's); with it, 0.6-0.8 at
    // 512², as three.js's 4× MSAA (0.69-0.83).
    let models = [("Fox", common::fox()), ("spot", spot())];
    let mut failures = Vec::new();
    for path in common::preset_files() {
        let graph = inkgraph::graph::load_file(&path, inkgraph::nodes::registry())
            .unwrap_or_else(|e| panic!("{e}"));
        for (name, model) in &models {
            let (image, background) = render_with_background(&graph, model);
            let band = outline_band(&graph, model);
            let share = blended_share(&image, &model_mask(&image, &background), &band);
            let preset = path.file_name().expect("name").to_string_lossy();
            println!("{preset} on {name}: blended silhouette share {share:.2}");
            if share < 0.6 {
                failures.push(format!("{preset} on {name}: {share:.2}"));
            }
        }
    }
    assert!(failures.is_empty(), "blended share under 0.6: {failures:?}");
}

#[test]
fn without_the_antialias_node_the_silhouette_is_jagged() {
    // The measure can fail: the same frame with the node off blends next to nothing.
    let mut graph = common::preset("cel.ron");
    graph.set_param("antialias", "mode", "off").expect("off");
    let (image, background) = render_with_background(&graph, &common::fox());
    let band = outline_band(&graph, &common::fox());
    let share = blended_share(&image, &model_mask(&image, &background), &band);
    assert!(share < 0.1, "{share:.2}");
}

/// The spot cow (textured, smooth, shipped).
fn spot() -> Model {
    inkgraph::scene::load_model_with(
        &common::assets().join("spot/spot_triangulated.obj"),
        &Default::default(),
    )
    .expect("assets/spot")
}

/// A stand-in for the glTF Duck: an egg of a body and a head, textured a saturated
/// yellow (255, 220, 0), whose luma (205) is the default background's (201).
fn yellow_duck() -> Model {
    let yellow = [1.0, 1.0, 1.0, 1.0];
    let body = scaled(
        common::sphere(Vec3::ZERO, 1.0, yellow),
        Vec3::new(1.25, 0.85, 0.95),
        Vec3::new(0.0, 0.45, 0.0),
        0.5,
    );
    let head = scaled(
        common::sphere(Vec3::ZERO, 1.0, yellow),
        Vec3::ONE,
        Vec3::new(0.45, 1.05, 0.0),
        0.3,
    );
    let mut model = common::model(vec![body, head], None);
    model.textures.push(inkgraph::scene::Texture {
        name: "yellow".into(),
        width: 2,
        height: 2,
        rgba8_srgb: [255, 220, 0, 255].repeat(4),
    });
    for material in &mut model.materials {
        material.texture = Some(0);
    }
    model
}

/// `part` (around the origin) stretched by `scale`, made `radius` large and moved to
/// `center`; normals follow the stretch.
fn scaled(mut part: common::Part, scale: Vec3, center: Vec3, radius: f32) -> common::Part {
    for v in &mut part.vertices {
        v.position = (Vec3::from(v.position) * scale * radius + center).into();
        v.normal = (Vec3::from(v.normal) / scale).normalize().into();
    }
    part
}

/// HSV hue in degrees of a colour (0-255) with some chroma, else `None`.
fn hue(c: [f64; 3]) -> Option<f64> {
    let chroma = c[0].max(c[1]).max(c[2]) - c[0].min(c[1]).min(c[2]);
    (chroma >= 8.0).then(|| common::hue(c))
}

/// Of the model's inner pixels (not on the silhouette, which blends with the
/// background), the share whose hue is more than 10° from the albedo's, the albedo
/// display-encoded by the same gamma.
fn hue_shifted_share(graph: &Graph, model: &Model) -> f64 {
    let mut renderer = common::renderer(model.clone());
    let roots = [
        graph.output.clone(),
        Endpoint {
            node: "scene".into(),
            socket: "albedo".into(),
        },
        Endpoint {
            node: "scene".into(),
            socket: "mask".into(),
        },
    ];
    let images = common::render_roots(&mut renderer, graph, SIZE, &roots);
    let n = SIZE as usize;
    let inner = |i: usize| {
        let (x, y) = (i % n, i / n);
        x > 0
            && y > 0
            && x + 1 < n
            && y + 1 < n
            && [i - 1, i + 1, i - n, i + n, i]
                .iter()
                .all(|k| images[2][*k][0] > 0.5)
    };
    let (mut measured, mut shifted) = (0usize, 0usize);
    for i in (0..n * n).filter(|i| inner(*i)) {
        let albedo = images[1][i].map(|v| 255.0 * f64::from(v.max(0.0)).powf(1.0 / 2.2));
        let lit = images[0][i].map(|v| (255.0 * f64::from(v.clamp(0.0, 1.0))).round());
        let (Some(want), Some(got)) = (
            hue([albedo[0], albedo[1], albedo[2]]),
            hue([lit[0], lit[1], lit[2]]),
        ) else {
            continue;
        };
        measured += 1;
        let off = (want - got).abs();
        if off.min(360.0 - off) > 10.0 {
            shifted += 1;
        }
    }
    assert!(measured > 1000, "too few coloured pixels: {measured}");
    shifted as f64 / measured as f64
}

#[test]
fn a_saturated_yellow_keeps_its_hue_and_clips_no_two_channels() {
    // With each channel clipped on its own (the seed's tone map, kept as
    // `saturate: channel`), 9.5% of the duck's pixels had two channels at 255 in
    // cel.ron (a lemon rim, white blobs) and 10% in realistic.ron; keeping the hue
    // leaves none, and no inner pixel's hue more than 10° off the albedo's.
    let duck = yellow_duck();
    for preset in ["cel.ron", "realistic.ron"] {
        let graph = common::preset(preset);
        let (image, background) = render_with_background(&graph, &duck);
        let clipped = two_channel_share(&image, &model_mask(&image, &background));
        assert!(
            clipped <= 0.01,
            "{preset}: {:.2}% two channels at 255",
            100.0 * clipped
        );
        let shifted = hue_shifted_share(&graph, &duck);
        assert!(
            shifted <= 0.001,
            "{preset}: {:.2}% of pixels' hue > 10° off",
            100.0 * shifted
        );
        let mut clipping = graph.clone();
        clipping
            .set_param("tone", "saturate", "channel")
            .expect("channel");
        let (image, background) = render_with_background(&clipping, &duck);
        let clipped = two_channel_share(&image, &model_mask(&image, &background));
        assert!(
            clipped > 0.03,
            "{preset} clipping per channel: {:.2}%",
            100.0 * clipped
        );
    }
}

/// The share of the model's pixels that are the cel highlight (every channel ≥ 250).
fn highlight_share(image: &Picture, mask: &[bool]) -> f64 {
    let white = image
        .pixels
        .iter()
        .zip(mask)
        .filter(|(p, m)| **m && p.iter().all(|v| *v >= 250))
        .count();
    white as f64 / mask.iter().filter(|m| **m).count() as f64
}

#[test]
fn the_cel_highlight_is_a_highlight_not_a_blob() {
    // cel.ron on a grey sphere (white light, exponent 48): at the paper's threshold
    // (0.5 of two levels) the white disc was 2.7% of the model's pixels; at the default
    // 0.9 it is 0.4%, and still there.
    let sphere = common::model(
        vec![common::sphere(Vec3::ZERO, 1.0, [0.3, 0.3, 0.3, 1.0])],
        None,
    );
    let graph = common::preset("cel.ron");
    let share_at = |threshold: &str| {
        let mut g = graph.clone();
        g.set_param("cel", "specular_threshold", threshold)
            .expect("threshold");
        let (image, background) = render_with_background(&g, &sphere);
        highlight_share(&image, &model_mask(&image, &background))
    };
    let default = share_at("0.9");
    let paper = share_at("0.5");
    println!(
        "highlight: {:.2}% of the sphere (the paper's threshold: {:.2}%)",
        100.0 * default,
        100.0 * paper
    );
    assert!(
        default > 0.0 && default < 0.01,
        "default: {:.2}%",
        100.0 * default
    );
    assert!(
        paper > 2.0 * default,
        "paper's {:.2}% vs {:.2}%",
        100.0 * paper,
        100.0 * default
    );
}

/// The pixels of the recoloured ink (pure magenta, anti-aliased edges aside).
fn ink_mask(image: &Picture) -> Vec<bool> {
    image
        .pixels
        .iter()
        .map(|[r, g, b]| *r > 200 && *b > 200 && *g < 60)
        .collect()
}

/// `graph` with every ink node's line colour pure magenta, so its lines can be told
/// from the shading.
fn magenta_ink(graph: &Graph) -> Graph {
    let mut graph = graph.clone();
    let inks: Vec<String> = graph
        .nodes
        .values()
        .filter(|n| n.spec.kind == "ink")
        .map(|n| n.id.clone())
        .collect();
    for ink in inks {
        graph
            .set_param(&ink, "line_color", "1,0,1")
            .expect("colour");
    }
    graph
}

/// Pieces of ink (8-connected) of at most 3 pixels: dots where a line was meant.
fn specks(ink: &[bool]) -> usize {
    let n = SIZE as usize;
    common::pieces(ink, n, n)
        .iter()
        .filter(|p| p.size <= 3)
        .count()
}

#[test]
fn the_depth_outline_draws_creases_not_dots() {
    // outline_depth.ron on the Fox: as the paper prints the test (|Laplacian| above a
    // threshold at each pixel) its shallow creases came out dotted, 282 pieces of at
    // most 3 px at 512² and ~100 here; testing the turn of the surface's slope, the
    // creases are whole lines and as much of them is inked.
    let fox = common::fox();
    let graph = magenta_ink(&common::preset("outline_depth.ron"));
    let mut paper = graph.clone();
    paper
        .set_param("outline", "method", "paper")
        .expect("paper");
    let ink_of = |g: &Graph| ink_mask(&render(&mut common::renderer(fox.clone()), g));
    let (ink, paper_ink) = (ink_of(&graph), ink_of(&paper));
    let count = |ink: &[bool]| ink.iter().filter(|i| **i).count();
    println!(
        "specks: {} (paper's test: {}); ink {} px (paper's test: {})",
        specks(&ink),
        specks(&paper_ink),
        count(&ink),
        count(&paper_ink)
    );
    assert!(specks(&ink) <= 10, "{} specks", specks(&ink));
    assert!(
        specks(&paper_ink) > 40,
        "the paper's test: {} specks",
        specks(&paper_ink)
    );
    assert!(count(&ink) * 10 >= count(&paper_ink) * 9, "creases lost");
}

/// A ring of `radius` about the `axis` through `center` (a tube of `tube`, 12 sides: 30°
/// facets, smooth-shaded).
fn ring(center: Vec3, axis: Vec3, radius: f32, tube: f32) -> common::Part {
    let (segments, sides) = (48u32, 12u32);
    let u = axis.any_orthonormal_vector();
    let v = axis.cross(u);
    let mut vertices = Vec::new();
    for i in 0..=segments {
        let a = std::f32::consts::TAU * i as f32 / segments as f32;
        let out = u * a.cos() + v * a.sin();
        for j in 0..=sides {
            let b = std::f32::consts::TAU * j as f32 / sides as f32;
            let normal = out * b.cos() + axis * b.sin();
            vertices.push(inkgraph::scene::Vertex {
                position: (center + out * radius + normal * tube).into(),
                normal: normal.into(),
                uv: [i as f32 / segments as f32, j as f32 / sides as f32],
            });
        }
    }
    common::Part {
        vertices,
        indices: common::grid_indices(segments, sides),
        color: [0.8, 0.35, 0.1, 1.0],
    }
}

/// A closed cylinder's side along `axis` through `center`, smooth-shaded, 16 sides.
fn limb(center: Vec3, axis: Vec3, radius: f32, half: f32) -> common::Part {
    let sides = 16u32;
    let u = axis.any_orthonormal_vector();
    let v = axis.cross(u);
    let mut vertices = Vec::new();
    for i in 0..=1 {
        for j in 0..=sides {
            let b = std::f32::consts::TAU * j as f32 / sides as f32;
            let normal = u * b.cos() + v * b.sin();
            let along = axis * half * if i == 0 { -1.0 } else { 1.0 };
            vertices.push(inkgraph::scene::Vertex {
                position: (center + along + normal * radius).into(),
                normal: normal.into(),
                uv: [j as f32 / sides as f32, i as f32],
            });
        }
    }
    common::Part {
        vertices,
        indices: common::grid_indices(1, sides),
        color: [0.55, 0.6, 0.7, 1.0],
    }
}

/// A stand-in for the held-out robot: a T-posed figure of an egg of a body, a low-poly
/// head, thin limbs and thin rings about them and its waist. Its parts are as wide on
/// screen at 256² (the tests' size) as the robot's at the comparison's 512²: twice as
/// thick for their length (rings' tubes 6-8 px, limbs 12-14 px).
fn t_posed_robot() -> Model {
    let grey = [0.55, 0.6, 0.7, 1.0];
    let mut parts = vec![
        scaled(
            common::sphere(Vec3::ZERO, 1.0, grey),
            Vec3::new(0.36, 0.5, 0.22),
            Vec3::new(0.0, 1.3, 0.0),
            1.0,
        ),
        common::sphere_with(Vec3::new(0.0, 2.0, 0.0), 0.22, (10, 6), grey),
    ];
    for side in [-1.0f32, 1.0] {
        parts.push(limb(Vec3::new(side * 0.85, 1.6, 0.0), Vec3::X, 0.12, 0.5));
        parts.push(limb(Vec3::new(side * 0.18, 0.45, 0.0), Vec3::Y, 0.14, 0.4));
        for x in [0.6, 1.1] {
            parts.push(ring(Vec3::new(side * x, 1.6, 0.0), Vec3::X, 0.15, 0.036));
        }
        parts.push(ring(Vec3::new(side * 0.18, 0.6, 0.0), Vec3::Y, 0.17, 0.036));
    }
    parts.push(ring(Vec3::new(0.0, 0.85, 0.0), Vec3::Y, 0.32, 0.05));
    common::model(parts, None)
}

/// Ink pixels whose whole 5×5 neighbourhood is ink: a blob, not a line.
fn thick_ink(ink: &[bool]) -> usize {
    let n = SIZE as usize;
    (2..n - 2)
        .flat_map(|y| (2..n - 2).map(move |x| (x, y)))
        .filter(|(x, y)| (0..25).all(|k| ink[(y + k / 5 - 2) * n + x + k % 5 - 2]))
        .count()
}

#[test]
fn sketch_lines_leave_the_thin_parts_of_a_figure_visible() {
    // sketch.ron on a T-posed figure with thin rings and limbs: its lines used to grow
    // across the thin parts (dilated on every side, and every 30° facet edge of a ring a
    // crease), inking the rings solid. Grown only onto what lies behind them, with
    // creases where the shading breaks, the lines stay under a quarter of the figure and
    // make no blobs. (The lines: the outline's ink; the hatching is tone, kept dark.)
    let robot = t_posed_robot();
    let mut graph = magenta_ink(&common::preset("sketch.ron"));
    graph
        .set_param("hatch_ink", "line_color", "0.02,0.02,0.03")
        .expect("hatch colour");
    let measure = |g: &Graph| {
        let (image, background) = render_with_background(g, &robot);

        let model = model_mask(&image, &background);
        let ink = ink_mask(&image);
        let share =
            ink.iter().filter(|i| **i).count() as f64 / model.iter().filter(|m| **m).count() as f64;
        (share, thick_ink(&ink))
    };
    let (share, thick) = measure(&graph);

    let mut before = graph.clone();
    before.links.retain(|l| {
        !((l.to.node == "thicken" && l.to.socket == "depth")
            || (l.to.node == "outline" && l.to.socket == "shading_normal"))
    });
    let (share_before, thick_before) = measure(&before);
    println!(
        "ink {:.1}% of the figure, {thick} px in blobs (before: {:.1}%, {thick_before} px)",
        100.0 * share,
        100.0 * share_before
    );
    assert!(share <= 0.25, "ink {:.1}%", 100.0 * share);
    assert!(thick <= 20, "{thick} px of ink blobs");
    assert!(
        thick_before > 10 * thick.max(10),
        "before: {thick_before} px"
    );
}

#[test]
fn two_surfaces_that_cross_are_parted_by_a_line() {
    // Blender's Line Art draws intersections; here they are creases: where two smooth
    // spheres cross, their shading normals break (by about 80° here), and the tangent
    // outline inks the curve where they meet, which no triangle edge runs along.
    let grey = [0.6, 0.6, 0.6, 1.0];
    let model = common::model(
        vec![
            common::sphere(Vec3::new(-0.35, 0.0, 0.0), 0.6, grey),
            common::sphere(Vec3::new(0.35, 0.0, 0.0), 0.6, grey),
        ],
        None,
    );
    let mut graph = magenta_ink(&common::preset("outline_tangent.ron"));
    graph
        .set_param("scene", "camera", "ortho")
        .expect("front view");
    let ink = ink_mask(&render(&mut common::renderer(model.clone()), &graph));
    // In the front view the spheres meet along the vertical line through the middle
    // (x = 0, |y| < 0.47): the middle column's pixels between the two outlines are inked.
    let camera = common::camera_framed(
        &model,
        inkgraph::scene::CameraMode::Orthographic,
        inkgraph::scene::Framing::Fit,
    );
    let n = SIZE as usize;
    let to_pixel = |p: Vec3| front_pixel(&camera, p);
    let (x, top) = to_pixel(Vec3::new(0.0, 0.35, 0.6));
    let (_, bottom) = to_pixel(Vec3::new(0.0, -0.35, 0.6));
    let inked = (top..=bottom)
        .filter(|y| (x.saturating_sub(2)..=x + 2).any(|x| ink[y * n + x]))
        .count();
    let rows = bottom - top + 1;
    println!("intersection: {inked} of {rows} rows inked within 2 px of x = {x}");
    assert!(rows > 40 && inked == rows, "{inked} of {rows}");
}

#[test]
fn where_two_materials_meet_on_a_smooth_surface_there_is_a_line() {
    // A sphere whose upper and lower halves are two materials of one colour: no crease,
    // no change of depth or shading, only the material changes at the equator. The
    // tangent outline reading scene.material inks it; without that link, nothing does.
    let grey = [0.6, 0.6, 0.6, 1.0];
    let whole = common::sphere(Vec3::ZERO, 1.0, grey);
    let (mut upper, mut lower) = (Vec::new(), Vec::new());
    for triangle in whole.indices.chunks(3) {
        let y: f32 = triangle
            .iter()
            .map(|i| whole.vertices[*i as usize].position[1])
            .sum();
        if y > 0.0 { &mut upper } else { &mut lower }.extend_from_slice(triangle);
    }
    let half = |indices: Vec<u32>| common::Part {
        vertices: whole.vertices.clone(),
        indices,
        color: grey,
    };
    let model = common::model(vec![half(upper), half(lower)], None);
    let mut graph = magenta_ink(&common::preset("outline_tangent.ron"));
    graph
        .set_param("scene", "camera", "ortho")
        .expect("front view");
    let camera = common::camera_framed(
        &model,
        inkgraph::scene::CameraMode::Orthographic,
        inkgraph::scene::Framing::Fit,
    );
    let n = SIZE as usize;
    // The equator's middle third, seen from the front: a horizontal line through the
    // centre.
    let to_pixel = |p: Vec3| front_pixel(&camera, p);
    let (left, y) = to_pixel(Vec3::new(-0.33, 0.0, 1.0));
    let (right, _) = to_pixel(Vec3::new(0.33, 0.0, 1.0));
    let columns_inked = |g: &Graph| {
        let ink = ink_mask(&render(&mut common::renderer(model.clone()), g));
        (left..=right)
            .filter(|x| (y.saturating_sub(2)..=y + 2).any(|y| ink[y * n + x]))
            .count()
    };
    let mut without = graph.clone();
    without.links.retain(|l| l.to.socket != "material");
    let (with_line, without_line) = (columns_inked(&graph), columns_inked(&without));
    let columns = right - left + 1;
    println!(
        "material border: {with_line} of {columns} columns inked ({without_line} without the link)"
    );
    assert!(
        columns > 40 && with_line == columns,
        "{with_line} of {columns}"
    );
    assert_eq!(without_line, 0);
}
