//! The paper's techniques do what the paper says, measured on analytic scenes: cel
//! levels, shadow shape and acne, tone-map white point, outline behaviour at grazing
//! angles, dilation width, the paper background, the hatch pattern following the model.
//! Each tolerance says why it is what it is.

mod common;

use glam::{Vec2, Vec3};
use inkgraph::runtime::Image;
use inkgraph::scene::{CameraMode, Framing};

const GREY: [f32; 4] = [0.7, 0.7, 0.7, 1.0];

/// A graph from RON node and link lists, output `output`.
fn graph(nodes: &str, links: &str, output: &str) -> inkgraph::graph::Graph {
    common::graph(&format!(
        "(version: 1, nodes: {{ {nodes} }}, links: [ {links} ], output: \"{output}\")"
    ))
}

/// The shadow mask of `model` under a custom light toward `to_light`.
fn shadow_image(
    model: inkgraph::scene::Model,
    to_light: Vec3,
    shadow_params: &str,
    size: u32,
) -> (Image, Image) {
    let light = format!(
        "\"light\": \"custom\", \"light_direction\": [{}, {}, {}]",
        to_light.x, to_light.y, to_light.z
    );
    let mut renderer = common::renderer(model);
    let shadow = graph(
        &format!(
            r#""scene": (kind: "scene", params: {{ {light} }}), "shadow": (kind: "shadow_map", params: {{ {shadow_params} }})"#
        ),
        r#""scene.position -> shadow.position", "scene.normal -> shadow.normal""#,
        "shadow.shadow",
    );
    let positions = common::scene_only("position", &light);
    let s = renderer.render(&shadow, size, size).expect("render").image;
    let p = renderer
        .render(&positions, size, size)
        .expect("render")
        .image;
    (s, p)
}

/// Convex hull (counter-clockwise) of 2D points: Andrew's monotone chain.
fn convex_hull(mut points: Vec<Vec2>) -> Vec<Vec2> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<Vec2> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

fn inside_convex(hull: &[Vec2], p: Vec2) -> bool {
    (0..hull.len()).all(|i| (hull[(i + 1) % hull.len()] - hull[i]).perp_dot(p - hull[i]) >= 0.0)
}

#[test]
fn cube_shadow_on_a_plane_covers_the_geometric_shadow() {
    // A unit cube resting on a 3×3 ground, lit from 40° above the horizon on the camera's
    // right, so its shadow falls to the left on screen, not hidden behind the cube.
    let to_light = Vec3::new(0.6, 0.7, -0.6);
    let (cube_centre, half) = (Vec3::new(0.4, 0.5, -0.4), 0.5);
    let scene = || {
        common::model(
            vec![
                common::floor(0.0, 1.5, GREY),
                common::cube(cube_centre, half, GREY),
            ],
            None,
        )
    };
    let camera = common::camera(&scene(), CameraMode::Isometric);
    // The shadow on y = 0: the cube's corners projected along the light, and their hull.
    let mut corners = Vec::new();
    for i in 0..8 {
        let c = cube_centre
            + half
                * Vec3::new(
                    [-1.0, 1.0][i & 1],
                    [-1.0, 1.0][(i >> 1) & 1],
                    [-1.0, 1.0][i >> 2],
                );
        let on_ground = c - to_light * (c.y / to_light.y);
        corners.push(Vec2::new(on_ground.x, on_ground.z));
    }
    let hull = convex_hull(corners);
    let size = 128;
    for (resolution, filter) in [(1024, "none"), (1024, "pcf3"), (256, "none"), (256, "pcf5")] {
        let (shadow, positions) = shadow_image(
            scene(),
            to_light,
            &format!("\"filter\": \"{filter}\", \"resolution\": {resolution}"),
            size,
        );
        let world = common::world_positions(&positions, &camera);
        let (mut both, mut either, mut predicted_px) = (0, 0, 0);
        for (i, w) in world.iter().enumerate() {
            let Some(w) = w else { continue };
            if w.y.abs() > 1e-3 {
                continue; // not a ground pixel
            }
            let predicted = inside_convex(&hull, Vec2::new(w.x, w.z));
            let measured = shadow.pixels[i][0] < 0.5;
            predicted_px += usize::from(predicted);
            both += usize::from(predicted && measured);
            either += usize::from(predicted || measured);
        }
        let iou = both as f32 / either as f32;
        println!(
            "{resolution}², {filter}: IoU {iou:.3} over {either} px ({predicted_px} predicted)"
        );
        assert!(
            predicted_px > 300,
            "the shadow is in view: {predicted_px} px"
        );
        // At 128² the shadow (~600 px) has an outline of ~110 px; a 1 px error band all
        // round it (shadow-map texels, PCF blur, the G-buffer's own pixels) would cost
        // ~0.17, so 0.85 leaves room for that worst case yet fails a shifted or
        // mis-scaled shadow (half a cube side off costs more than 0.3).
        assert!(iou >= 0.85, "{resolution}², {filter}: IoU {iou}");
    }
}

/// Fraction of ground pixels in shadow for a lone ground lit at `angle_deg` from its normal.
fn acne_fraction(angle_deg: f32, shadow_params: &str) -> f32 {
    let a = angle_deg.to_radians();
    let to_light = Vec3::new(a.sin(), a.cos(), 0.0);
    let (shadow, positions) = shadow_image(
        common::model(vec![common::floor(0.0, 2.0, GREY)], None),
        to_light,
        shadow_params,
        128,
    );
    let ground: Vec<usize> = (0..positions.pixels.len())
        .filter(|&i| positions.pixels[i][3] > 0.5)
        .collect();
    let shadowed = ground
        .iter()
        .filter(|&&i| shadow.pixels[i][0] < 0.5)
        .count();
    shadowed as f32 / ground.len() as f32
}

#[test]
fn the_papers_bias_removes_acne_at_a_steep_light_and_no_bias_shows_it() {
    for angle in [60.0, 80.0] {
        let with_bias = acne_fraction(angle, "\"filter\": \"none\"");
        let without = acne_fraction(
            angle,
            "\"filter\": \"none\", \"bias_scale\": 0.0, \"bias_min\": 0.0",
        );
        println!(
            "light {angle}° from the normal: acne {:.3}% with the paper's bias, {:.1}% without",
            with_bias * 100.0,
            without * 100.0
        );
        // Nothing is above the ground, so every shadowed pixel is acne.
        assert!(with_bias < 0.005, "{angle}°: {with_bias}");
        // Without bias the stored depth (a texel centre) is behind about half the points
        // of a sloped texel: the test really can see acne.
        assert!(without > 0.2, "{angle}°: {without}");
    }
}

/// Guards the light-map texel a lookup tests (`floor(uv · size)` in
/// `shaders/pointwise/shadow_map.wgsl`): a plate above a floor, its edge exactly on the
/// boundary k between two rows of a 256² light map, casts a shadow edge the floor's
/// pixels sample on both sides. A pixel at uv·size = k ± 0.25 or k ± 0.75 must get the
/// test of texel floor(uv · size) with `filter: none`, and with pcf3 the lit fraction of
/// the 3×3 texels around it: 3/9 or 6/9 (the rows across the edge; the plate is long
/// along it). The IoU and acne tests above do not see which texel a pixel takes:
/// checked with `round` in place of `floor`, which this test fails (a pixel at k − 0.25
/// took the test of texel k).
#[test]
fn a_shadow_lookup_tests_the_texel_its_point_falls_in() {
    use inkgraph::scene::Aabb;
    let (resolution, size) = (256, 192);
    let bounds = Aabb {
        min: Vec3::new(-1.5, 0.0, -1.5),
        max: Vec3::new(1.5, 0.5, 1.5),
    };
    // The light's map as `scene` fits it (orthographic along the light, around the
    // bounding sphere), and where a world point falls in it, in texels.
    let to_light = Vec3::new(-0.5, 1.0, 0.0).normalize();
    let (centre, radius) = (bounds.center(), bounds.radius());
    let light =
        glam::Mat4::orthographic_rh(-radius, radius, -radius, radius, radius * 0.5, radius * 3.5)
            * glam::Mat4::look_at_rh(centre + to_light * 2.0 * radius, centre, Vec3::Y);
    let texel = |p: Vec3| {
        let ndc = light.project_point3(p);
        Vec2::new(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * resolution as f32
    };
    // The plate at height 0.4 over x < edge, the edge on row boundary k (the light's
    // rows run across x; its columns along z).
    let height = 0.4;
    let row = |x: f32| f64::from(texel(Vec3::new(x, height, 0.0)).y);
    let k = row(0.0).round();
    let edge = (k - row(0.0)) / (row(1.0) - row(0.0));
    let edge = edge as f32;
    assert!(
        (row(edge) - k).abs() < 1e-3,
        "the edge is on row boundary {k}"
    );
    let plate = common::quad(
        [
            Vec3::new(-1.2, height, 1.2),
            Vec3::new(edge, height, 1.2),
            Vec3::new(edge, height, -1.2),
            Vec3::new(-1.2, height, -1.2),
        ],
        Vec3::Y,
        GREY,
    );
    // Rows on the plate's side of k are covered by it: their centres are 0.5 from the
    // edge, so the raster covers exactly them.
    let side = (row(edge - 0.5) - k).signum();
    let occluded = |t: f64| (t + 0.5 - k) * side > 0.0;
    let model = || {
        common::model(
            vec![common::floor(0.0, 1.5, GREY), plate.clone()],
            Some(bounds),
        )
    };
    let camera = common::camera(&model(), CameraMode::Isometric);
    // No acne to blur the ninths: the plate is 0.06 deep in front of the floor in light
    // NDC, the floor's own depth varies by under 0.003 over a 3×3 neighbourhood.
    let bias = "\"bias_scale\": 0.0, \"bias_min\": 0.02";
    for filter in ["none", "pcf3"] {
        let (shadow, positions) = shadow_image(
            model(),
            to_light,
            &format!("\"filter\": \"{filter}\", \"resolution\": {resolution}, {bias}"),
            size,
        );
        let world = common::world_positions(&positions, &camera);
        // Floor pixels by where they fall from k: a quarter of a texel either side of
        // k ± 0.25 and k ± 0.75 (off the texel boundaries, by far more than the
        // rounding of positions).
        let mut bins = [0usize; 4];
        for (i, w) in world.iter().enumerate() {
            let Some(w) = w else { continue };
            if w.y.abs() > 1e-3 || w.z.abs() > 1.0 {
                continue; // not the floor along the plate's edge
            }
            let at = f64::from(texel(*w).y) - k;
            let bin = [-0.75, -0.25, 0.25, 0.75]
                .iter()
                .position(|c| (at - c).abs() < 0.2);
            let Some(bin) = bin else { continue };
            bins[bin] += 1;
            let t = (k + at).floor();
            let lit = |t: f64| if occluded(t) { 0.0 } else { 1.0 };
            let expected = match filter {
                "none" => lit(t),
                _ => (lit(t - 1.0) + lit(t) + lit(t + 1.0)) / 3.0,
            };
            let got = f64::from(shadow.pixels[i][0]);
            assert!(
                (got - expected).abs() < 0.5 / 255.0,
                "{filter}: a pixel at k {at:+.3} (texel {t}, k = {k}) is {got}, not {expected}"
            );
        }
        println!("{filter}: pixels at k - 0.75, k - 0.25, k + 0.25, k + 0.75: {bins:?}");
        assert!(bins.iter().all(|&n| n >= 8), "{filter}: {bins:?}");
    }
}

#[test]
fn cel_with_n_diffuse_levels_gives_n_diffuse_values_on_a_sphere() {
    let mut renderer = common::renderer(common::model(
        vec![common::sphere(Vec3::ZERO, 1.0, GREY)],
        None,
    ));
    for n in [1, 3, 5] {
        let g = graph(
            &format!(
                r#""scene": (kind: "scene"), "lighting": (kind: "lighting"), "cel": (kind: "cel_quantize", params: {{ "diffuse_levels": {n} }})"#
            ),
            r#""scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position", "lighting.terms -> cel.terms""#,
            "cel.terms",
        );
        let terms = renderer.render(&g, 96, 96).expect("render").image;
        // Model pixels carry the ambient factor (0.3) in w; the background is all zero.
        let model: Vec<f32> = terms
            .pixels
            .iter()
            .filter(|p| p[3] > 0.1)
            .map(|p| p[0])
            .collect();
        let mut levels: Vec<(f32, usize)> = Vec::new();
        for x in &model {
            // Levels are k/(N-1), exact in f16 for these N: 1e-3 only absorbs printing.
            match levels.iter_mut().find(|(v, _)| (v - x).abs() < 1e-3) {
                Some(level) => level.1 += 1,
                None => levels.push((*x, 1)),
            }
        }
        levels.sort_by(|a, b| a.0.total_cmp(&b.0));
        println!("{n} levels: {levels:?} over {} model pixels", model.len());
        assert_eq!(levels.len(), n, "{n} levels: {levels:?}");
        for (k, (value, count)) in levels.iter().enumerate() {
            let expected = if n == 1 {
                0.0
            } else {
                k as f32 / (n - 1) as f32
            };
            assert!((value - expected).abs() < 1e-3, "level {k} of {n}: {value}");
            assert!(
                *count >= 20,
                "level {k} of {n} covers {count} px: a visible band"
            );
        }
    }
}

/// A square facing the front camera (+Z), textured with a grey ramp over u, and the
/// ramp's upper 16 texels pure white.
fn ramp_card() -> inkgraph::scene::Model {
    let mut m = common::model(
        vec![common::quad(
            [
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, -1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(-1.0, 1.0, 0.0),
            ],
            Vec3::Z,
            [1.0, 1.0, 1.0, 1.0],
        )],
        None,
    );
    // u runs 0.01 → 0.99 across the card, so the repeat sampler never wraps.
    for v in &mut m.vertices {
        v.uv[0] = 0.01 + 0.98 * (v.position[0] * 0.5 + 0.5);
    }
    let texels: Vec<u8> = (0..256u32)
        .flat_map(|i| {
            let g = if i >= 240 { 255 } else { i as u8 };
            [g, g, g, 255]
        })
        .collect();
    m.textures.push(inkgraph::scene::Texture {
        name: "ramp".into(),
        width: 256,
        height: 1,
        rgba8_srgb: texels,
    });
    m.materials[0].texture = Some(0);
    m
}

#[test]
fn scene_without_textures_gives_the_base_colour() {
    let mut renderer = common::renderer(ramp_card());
    // The ramp spans the card's ~40 columns at 64²: one grey per column with textures.
    for (textures, distinct_at_least) in [(true, 30), (false, 1)] {
        let albedo = renderer
            .render(
                &common::scene_only(
                    "albedo",
                    &format!("\"camera\": \"ortho\", \"textures\": {textures}"),
                ),
                64,
                64,
            )
            .expect("render")
            .image;
        let mut values: Vec<f32> = albedo
            .pixels
            .iter()
            .filter(|p| p[3] > 0.5)
            .map(|p| p[0])
            .collect();
        values.sort_by(f32::total_cmp);
        values.dedup();
        assert!(
            values.len() >= distinct_at_least,
            "textures {textures}: {} values",
            values.len()
        );
        if !textures {
            assert_eq!(values, [1.0], "the card's base colour is white");
        }
    }
}

#[test]
fn posterize_sends_each_channel_to_the_nearest_of_n_levels() {
    let mut renderer = common::renderer(ramp_card());
    let size = 64;
    let albedo = renderer
        .render(
            &common::scene_only("albedo", "\"camera\": \"ortho\""),
            size,
            size,
        )
        .expect("render")
        .image;
    // Fused with the scene (the usual case) and in its own generated pass.
    for fuse in [true, false] {
        renderer.set_fuse(fuse);
        let posterized = renderer
            .render(
                &graph(
                    r#""scene": (kind: "scene", params: { "camera": "ortho" }),
                       "poster": (kind: "posterize", params: { "levels": 4 })"#,
                    r#""scene.albedo -> poster.color""#,
                    "poster.color",
                ),
                size,
                size,
            )
            .expect("render")
            .image;
        let mut levels = Vec::new();
        for (before, after) in albedo.pixels.iter().zip(&posterized.pixels) {
            if before[3] < 0.5 {
                continue;
            }
            let nearest = (before[0].clamp(0.0, 1.0) * 3.0).round() / 3.0;
            // Half floats hold k/3 to within 1/2048; an input at a midpoint may go either way.
            let at_midpoint = ((before[0] * 3.0).fract() - 0.5).abs() < 0.01;
            assert!(
                at_midpoint || (after[0] - nearest).abs() < 1e-3,
                "fuse {fuse}: {} went to {}, not {nearest}",
                before[0],
                after[0]
            );
            assert_eq!(after[3], before[3], "alpha passes through");
            levels.push((after[0] * 3.0).round() as u32);
        }
        levels.sort_unstable();
        levels.dedup();
        assert_eq!(
            levels,
            [0, 1, 2, 3],
            "fuse {fuse}: the ramp reaches all 4 levels"
        );
    }
}

#[test]
fn tone_map_sends_the_white_point_to_one_and_keeps_order() {
    let mut renderer = common::renderer(ramp_card());
    // Light straight along the card's normal (n·l = 1), colour W: the base light C is
    // albedo × W, from 0 to exactly W on the white texels. No ambient, specular or rim.
    let scene_params = |w: f32| {
        format!(
            r#""camera": "ortho", "light": "custom", "light_direction": [0.0, 0.0, 1.0], "light_color": [{w}, {w}, {w}]"#
        )
    };
    let lighting = r#""lighting": (kind: "lighting", params: { "ambient": 0.0, "specular_strength": 0.0, "rim_strength": 0.0 })"#;
    let light_links = r#""scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position""#;
    let size = 64;
    for white in [0.5f32, 1.0, 4.0, 16.0] {
        let scene = format!(
            r#""scene": (kind: "scene", params: {{ {} }})"#,
            scene_params(white)
        );
        let albedo = renderer
            .render(
                &common::scene_only("albedo", &scene_params(white)),
                size,
                size,
            )
            .expect("render")
            .image;
        let terms = renderer
            .render(
                &graph(
                    &format!("{scene}, {lighting}"),
                    light_links,
                    "lighting.terms",
                ),
                size,
                size,
            )
            .expect("render")
            .image;
        for mode in ["paper", "extended"] {
            let g = graph(
                &format!(
                    r#"{scene}, {lighting}, "tone": (kind: "tone_map", params: {{ "mode": "{mode}", "white": {white} }})"#
                ),
                &format!(
                    r#"{light_links}, "scene.albedo -> tone.albedo", "lighting.terms -> tone.terms""#
                ),
                "tone.color",
            );
            let out = renderer.render(&g, size, size).expect("render").image;
            let mut samples: Vec<(f32, f32)> = Vec::new();
            let mut at_white = 0;
            for i in 0..out.pixels.len() {
                if albedo.pixels[i][3] < 0.5 {
                    continue;
                }
                let c = albedo.pixels[i][0] * (terms.pixels[i][3] + terms.pixels[i][0] * white);
                let expected = match mode {
                    "paper" => c * (1.0 + white / (white * white)) / (1.0 + c),
                    _ => c * (1.0 + c / (white * white)) / (1.0 + c),
                };
                let got = out.pixels[i][0];
                // The output is f16: half an ulp is 2^-11 relative; 1e-3 covers it twice.
                assert!(
                    (got - expected).abs() <= 1e-3 * expected.max(1.0),
                    "{mode} W {white}: C {c} → {got}, expected {expected}"
                );
                if (c - white).abs() <= 1e-3 * white {
                    at_white += 1;
                    assert!(
                        (got - 1.0).abs() <= 1e-3,
                        "{mode}: W = {white} maps to {got}"
                    );
                }
                samples.push((c, got));
            }
            samples.sort_by(|a, b| a.0.total_cmp(&b.0));
            let inversions = samples
                .windows(2)
                .filter(|w| w[1].1 < w[0].1 - 1e-3)
                .count();
            println!("{mode} W {white}: {} px, {at_white} at the white point, {inversions} order inversions", samples.len());
            assert!(
                at_white >= 16,
                "{mode} W {white}: the white texels are in view ({at_white} px)"
            );
            assert_eq!(
                inversions, 0,
                "{mode} W {white}: a brighter input came out darker"
            );
        }
    }
}

#[test]
fn linear_depth_of_the_zbuffer_matches_the_scenes_view_depth() {
    let mut renderer = common::renderer(common::model(
        vec![
            common::floor(-1.0, 1.5, GREY),
            common::sphere(Vec3::ZERO, 1.0, GREY),
        ],
        None,
    ));
    for camera in ["iso", "perspective"] {
        for reversed in [false, true] {
            let params = format!("\"camera\": \"{camera}\", \"reversed_z\": {reversed}");
            let linear = graph(
                &format!(
                    r#""scene": (kind: "scene", params: {{ {params} }}), "linear": (kind: "linear_depth")"#
                ),
                r#""scene.zbuffer -> linear.zbuffer""#,
                "linear.depth",
            );
            let ours = renderer.render(&linear, 64, 64).expect("render").image;
            let truth = renderer
                .render(&common::scene_only("depth", &params), 64, 64)
                .expect("render")
                .image;
            let raw = renderer
                .render(&common::scene_only("zbuffer", &params), 64, 64)
                .expect("render")
                .image;
            let mut worst = 0.0f32;
            for i in 0..ours.pixels.len() {
                let (z, t) = (ours.pixels[i][0], truth.pixels[i][0]);
                worst = worst.max((z - t).abs() / t);
            }
            // Background: the cleared raw depth (1, or 0 reversed) is the far plane, as
            // the scene's own depth clears to far.
            let background = if reversed { 0.0 } else { 1.0 };
            assert!(
                raw.pixels[0][0] == background,
                "{camera}: raw background {}",
                raw.pixels[0][0]
            );
            println!("{camera}, reversed {reversed}: worst relative error {worst:.2e}");
            // Both are f32 per pixel; the raw depth's rounding (2^-24) grows by at most
            // z²(f − n)/(n f) ≈ 3 here (near/far hug the model), so 1e-5 is ample yet
            // catches any wrong formula (the wrong convention is off by > 10%).
            assert!(worst < 1e-5, "{camera}, reversed {reversed}: {worst}");
        }
    }
}

/// Pixels within `radius` (Chebyshev) of a pixel where `on` holds.
fn near(on: &[bool], size: usize, radius: i32) -> Vec<bool> {
    (0..on.len())
        .map(|i| {
            let (x, y) = ((i % size) as i32, (i / size) as i32);
            (-radius..=radius).any(|dy| {
                (-radius..=radius).any(|dx| {
                    let (qx, qy) = (x + dx, y + dy);
                    (0..size as i32).contains(&qx)
                        && (0..size as i32).contains(&qy)
                        && on[qy as usize * size + qx as usize]
                })
            })
        })
        .collect()
}

/// Where two labellings of neighbouring pixels differ (object boundaries).
fn boundary(labels: &[u8], size: usize) -> Vec<bool> {
    (0..labels.len())
        .map(|i| {
            let (x, y) = (i % size, i / size);
            [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|(dx, dy)| {
                    let (qx, qy) = (x as i32 + dx, y as i32 + dy);
                    (0..size as i32).contains(&qx)
                        && (0..size as i32).contains(&qy)
                        && labels[qy as usize * size + qx as usize] != labels[i]
                })
        })
        .collect()
}

#[test]
fn depth_outlines_mark_a_grazing_plane_where_tangent_outlines_mark_only_true_edges() {
    // The perspective camera looks along -(1,1,1) at the bounds' centre (fixed here to the
    // box [-1, 1]³: eye 5.6 away, near 3.8, far 7.3). A ground 0.8 below the view axis,
    // parallel to it, is seen at 6° (far) to 12° (near) — a floor toward the horizon —
    // and a sphere of radius 0.6 floats above it.
    let back = Vec3::ONE.normalize();
    let right = Vec3::new(1.0, 0.0, -1.0).normalize();
    let up = back.cross(right);
    let origin = -up * 0.8;
    let ground = common::quad(
        [
            origin - right * 3.0 + back * 1.7,
            origin + right * 3.0 + back * 1.7,
            origin + right * 3.0 - back * 1.7,
            origin - right * 3.0 - back * 1.7,
        ],
        up,
        GREY,
    );
    let centre = up * 0.3;
    let bounds = inkgraph::scene::Aabb {
        min: Vec3::splat(-1.0),
        max: Vec3::ONE,
    };
    let scene = || {
        common::model(
            vec![ground.clone(), common::sphere(centre, 0.6, GREY)],
            Some(bounds),
        )
    };
    let size = 128usize;
    let mut renderer = common::renderer(scene());
    // Framed on the fixed bounds alone (sphere framing), as the numbers above assume.
    let camera = common::camera_framed(&scene(), CameraMode::Perspective, Framing::Sphere);
    let scene_params = "\"camera\": \"perspective\", \"framing\": \"sphere\"";
    let positions = renderer
        .render(
            &common::scene_only("position", scene_params),
            size as u32,
            size as u32,
        )
        .expect("render")
        .image;
    // 0 background, 1 ground, 2 sphere, from the world positions.
    let labels: Vec<u8> = common::world_positions(&positions, &camera)
        .iter()
        .map(|w| match w {
            None => 0,
            Some(w) if ((*w - centre).length() - 0.6).abs() < 0.02 => 2,
            Some(_) => 1,
        })
        .collect();
    let edges = boundary(&labels, size);
    let near_edge = near(&edges, size, 2);
    let sphere_rim: Vec<bool> = (0..labels.len())
        .map(|i| edges[i] && labels[i] == 2)
        .collect();
    let ground_inside: Vec<usize> = (0..labels.len())
        .filter(|&i| labels[i] == 1 && !near_edge[i])
        .collect();

    let depth = graph(
        &format!(
            r#""scene": (kind: "scene", params: {{ {scene_params} }}), "linear": (kind: "linear_depth"), "outline": (kind: "outline_depth", params: {{ "threshold": 0.5, "method": "paper" }})"#
        ),
        r#""scene.zbuffer -> linear.zbuffer", "linear.depth -> outline.depth""#,
        "outline.outline",
    );
    // The depth outline's default: the turn of the surface's slope, not its Laplacian.
    let mut angle = depth.clone();
    angle
        .set_param("outline", "method", "angle")
        .expect("method");
    let tangent = graph(
        &format!(
            r#""scene": (kind: "scene", params: {{ {scene_params} }}), "outline": (kind: "outline_tangent", params: {{ "threshold": 0.5 }})"#
        ),
        r#""scene.position -> outline.position", "scene.normal -> outline.normal""#,
        "outline.outline",
    );
    let mut false_edges = Vec::new();
    for (name, g) in [("depth", &depth), ("tangent", &tangent), ("angle", &angle)] {
        let ink: Vec<bool> = renderer
            .render(g, size as u32, size as u32)
            .expect("render")
            .image
            .pixels
            .iter()
            .map(|p| p[0] > 0.5)
            .collect();
        let on_ground = ground_inside.iter().filter(|&&i| ink[i]).count();
        let inked = near(&ink, size, 2);
        let rim_found = sphere_rim
            .iter()
            .enumerate()
            .filter(|(i, r)| **r && inked[*i])
            .count();
        let rim_total = sphere_rim.iter().filter(|r| **r).count();
        let stray = (0..ink.len()).filter(|&i| ink[i] && !near_edge[i]).count();
        println!(
            "{name}: {on_ground} of {} ground-interior px inked, sphere rim {rim_found}/{rim_total} within 2 px of ink, {stray} ink px farther than 2 px from an object boundary",
            ground_inside.len()
        );
        // Every rim pixel of the sphere (against ground or background) has ink within
        // 2 px: both methods draw the silhouette.
        assert_eq!(
            rim_found, rim_total,
            "{name} misses part of the sphere's silhouette"
        );
        false_edges.push((on_ground, stray));
    }
    assert!(
        ground_inside.len() > 1000,
        "the ground fills a good part of the frame"
    );
    // The paper's figs. 7/8, both at the same threshold (0.5 pixel widths): the depth
    // Laplacian fires on the grazing ground (there it is about 2·footprint/tan²(angle)),
    // the tangent planes never do (one plane: every distance is 0 up to rounding).
    assert!(
        false_edges[0].0 as f32 > 0.05 * ground_inside.len() as f32,
        "depth: {:?}",
        false_edges[0]
    );
    assert_eq!(
        false_edges[1],
        (0, 0),
        "tangent planes: no ink away from true edges"
    );
    // The ground turns nowhere: the angle test leaves it as blank as the tangent planes.
    assert_eq!(false_edges[2], (0, 0), "angle: no ink away from true edges");
}

/// A card facing the front camera covering the pixel rectangle [x0, x1] × [y0, y1] of a
/// `size`² frame (pixel centres inside it are covered), with bounds fixed to [-1, 1]³
/// (rendered with `"framing": "sphere"`, which frames the bounds alone).
fn pixel_card(size: u32, (x0, x1): (f32, f32), (y0, y1): (f32, f32)) -> inkgraph::scene::Model {
    let bounds = inkgraph::scene::Aabb {
        min: Vec3::splat(-1.0),
        max: Vec3::ONE,
    };
    let probe = common::model(vec![common::floor(0.0, 1.0, GREY)], Some(bounds));
    let camera = common::camera_framed(&probe, CameraMode::Orthographic, Framing::Sphere);
    let clip_from_world = camera.proj * camera.view;
    let world_from_clip = clip_from_world.inverse();
    let depth = clip_from_world.project_point3(Vec3::ZERO).z;
    let at = |x: f32, y: f32| {
        let ndc = Vec3::new(
            x / size as f32 * 2.0 - 1.0,
            1.0 - y / size as f32 * 2.0,
            depth,
        );
        world_from_clip.project_point3(ndc)
    };
    let card = common::quad(
        [at(x0, y1), at(x1, y1), at(x1, y0), at(x0, y0)],
        Vec3::Z,
        GREY,
    );
    common::model(vec![card], Some(bounds))
}

#[test]
fn each_dilate_pass_widens_a_one_pixel_line_by_two_pixels() {
    let size = 64;
    // Column 31 (centre 31.5) and rows 16..47 (centres 16.5 ..= 47.5).
    let mut renderer = common::renderer(pixel_card(size, (31.2, 31.8), (16.0, 48.0)));
    for passes in 0..=4usize {
        let g = graph(
            &format!(
                r#""scene": (kind: "scene", params: {{ "camera": "ortho", "framing": "sphere" }}), "thick": (kind: "dilate", params: {{ "passes": {passes} }})"#
            ),
            r#""scene.mask -> thick.mask""#,
            "thick.mask",
        );
        let frame = renderer.render(&g, size, size).expect("render");
        let ink = |x: usize, y: usize| frame.image.pixels[y * size as usize + x][0] > 0.5;
        let state = &frame.stats.node("thick").expect("listed").state;
        assert_eq!(*state, if passes == 0 { "bypassed" } else { "ran" });
        // Every row of the line: exactly 1 + 2·passes contiguous columns around 31.
        for y in 16..48 {
            let columns: Vec<usize> = (0..size as usize).filter(|&x| ink(x, y)).collect();
            let expected: Vec<usize> = (31 - passes..=31 + passes).collect();
            assert_eq!(columns, expected, "{passes} passes, row {y}");
        }
        // And it grows by `passes` at both ends.
        let rows: Vec<usize> = (0..size as usize).filter(|&y| ink(31, y)).collect();
        assert_eq!(
            rows,
            (16 - passes..48 + passes).collect::<Vec<_>>(),
            "{passes} passes"
        );
    }
}

#[test]
fn jump_flooding_grows_a_line_like_max_passes_in_log_passes_with_round_caps() {
    let size = 64;
    let mut renderer = common::renderer(pixel_card(size, (31.2, 31.8), (16.0, 48.0)));
    let mut grow_by = |method: &str, grow: usize| {
        let g = graph(
            &format!(
                r#""scene": (kind: "scene", params: {{ "camera": "ortho", "framing": "sphere" }}), "thick": (kind: "dilate", params: {{ "passes": {grow}, "method": "{method}" }})"#
            ),
            r#""scene.mask -> thick.mask""#,
            "thick.mask",
        );
        renderer.render(&g, size, size).expect("render")
    };
    // The frame without the node (0 = bypassed): what the other passes cost.
    let others = grow_by("passes", 0).stats.passes;
    for grow in [1usize, 3, 7] {
        let jfa = grow_by("jump_flood", grow);
        let max = grow_by("passes", grow);
        let at = |f: &inkgraph::runtime::RenderedFrame, x: usize, y: usize| {
            f.image.pixels[y * size as usize + x][0]
        };
        // Along the line: the same 1 + 2·grow full columns as max passes.
        for y in 16..48 {
            let columns: Vec<usize> = (0..size as usize)
                .filter(|&x| at(&jfa, x, y) > 0.99)
                .collect();
            assert_eq!(
                columns,
                (31 - grow..=31 + grow).collect::<Vec<_>>(),
                "grow {grow}, row {y}"
            );
            for x in 0..size as usize {
                assert_eq!(
                    at(&jfa, x, y) > 0.5,
                    at(&max, x, y) > 0.5,
                    "grow {grow} ({x}, {y})"
                );
            }
        }
        // The caps are round: max passes ink the corner `grow` px out diagonally, jump
        // flooding (distance grow·√2 > grow + 1 once grow ≥ 3) does not.
        let corner = (31 + grow, 16 - grow);
        assert!(at(&max, corner.0, corner.1) > 0.5);
        if grow >= 3 {
            assert!(
                at(&jfa, corner.0, corner.1) < 0.01,
                "grow {grow}: round cap"
            );
        }
        // Passes: seed + (⌊log2 grow⌋ + 1) steps + ink, against `grow` max passes.
        let expected = 3 + (grow as f64).log2().floor() as u32;
        assert_eq!(jfa.stats.passes - others, expected, "grow {grow}");
        assert_eq!(max.stats.passes - others, grow as u32, "grow {grow}");
    }
}

/// A graph: lit sphere colour on paper, with the paper node's `params`.
fn paper_graph(paper_params: &str) -> String {
    format!(
        r#"(version: 1, nodes: {{ "scene": (kind: "scene"), "lighting": (kind: "lighting"), "paper": (kind: "paper", params: {{ {paper_params} }}) }},
        links: ["scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position", "lighting.color -> paper.color", "scene.mask -> paper.mask"],
        output: "paper.color")"#
    )
}

/// Renders the paper graph read from a file in `dir` (so relative paths resolve there),
/// with the lit colour and the mask alongside.
fn render_paper(
    dir: &std::path::Path,
    paper_params: &str,
    size: u32,
) -> Result<(Image, Image, Image), inkgraph::runtime::RuntimeError> {
    let file = dir.join("look.ron");
    std::fs::write(&file, paper_graph(paper_params)).expect("write graph");
    let g = inkgraph::graph::load_file(&file, inkgraph::nodes::registry()).expect("graph");
    let mut renderer = common::renderer(common::model(
        vec![common::sphere(Vec3::ZERO, 1.0, GREY)],
        None,
    ));
    let out = renderer.render(&g, size, size)?.image;
    let mut under = g.clone();
    under.output = inkgraph::graph::Endpoint {
        node: "lighting".into(),
        socket: "color".into(),
    };
    let color = renderer.render(&under, size, size)?.image;
    let mask = renderer
        .render(&common::scene_only("mask", ""), size, size)?
        .image;
    Ok((out, color, mask))
}

/// Checks the paper rule against the luminance texture `paper` (`w`×`h`, tiled 1:1).
fn assert_on_paper(
    out: &Image,
    color: &Image,
    mask: &Image,
    paper: &[f32],
    w: usize,
    h: usize,
) -> usize {
    let mut background = 0;
    for y in 0..out.height as usize {
        for x in 0..out.width as usize {
            let i = y * out.width as usize + x;
            let p = paper[(y % h) * w + x % w];
            // Rule: background shows the paper, the model is multiplied by it (opacity 1).
            let expected = if mask.pixels[i][0] > 0.5 {
                color.pixels[i][0] * p
            } else {
                background += 1;
                p
            };
            // The texture is R16Float and the output Rgba16Float: two roundings of 2^-11.
            let got = out.pixels[i][0];
            assert!(
                (got - expected).abs() <= 2e-3 * expected + 1e-4,
                "({x}, {y}): {got} vs {expected}"
            );
        }
    }
    background
}

#[test]
fn at_full_opacity_the_background_is_the_paper_image() {
    let dir = tempfile::tempdir().expect("tempdir");
    // An RGB pattern that is not a multiple of the frame, so tiling is exercised.
    let (w, h) = (37u32, 23u32);
    let img = image::RgbaImage::from_fn(w, h, |x, y| {
        image::Rgba([
            (x * 7 % 256) as u8,
            (y * 11 % 256) as u8,
            ((x + y) * 5 % 256) as u8,
            255,
        ])
    });
    img.save(dir.path().join("paper.png")).expect("write png");
    let luminance = inkgraph::runtime::linear_luminance(&img);
    let (out, color, mask) =
        render_paper(dir.path(), "\"texture\": \"paper.png\"", 64).expect("render");
    let background = assert_on_paper(&out, &color, &mask, &luminance, w as usize, h as usize);
    assert!(background > 1000, "{background} background px compared");

    // The project's reference paper (shipped in assets/): a palette PNG, converted to
    // luminance.
    {
        // Copied beside the graph: a graph reads image files inside its own folder.
        let path = dir.path().join("HR_SketchPaper.png");
        std::fs::copy(common::assets().join("textures/HR_SketchPaper.png"), &path)
            .expect("copy the reference paper");
        let decoded = image::open(&path).expect("decode").to_rgba8();
        let luminance = inkgraph::runtime::linear_luminance(&decoded);
        let params = "\"texture\": \"HR_SketchPaper.png\"";
        let (out, color, mask) = render_paper(dir.path(), params, 64).expect("render");
        assert_on_paper(
            &out,
            &color,
            &mask,
            &luminance,
            decoded.width() as usize,
            decoded.height() as usize,
        );
    }
}

#[test]
fn paper_errors_name_the_node_and_the_file_and_opacity_zero_is_the_identity() {
    let dir = tempfile::tempdir().expect("tempdir");
    let error = render_paper(dir.path(), "\"texture\": \"missing.png\"", 16)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("\"paper\"") && error.contains("texture") && error.contains("missing.png"),
        "{error}"
    );
    std::fs::write(dir.path().join("garbage.png"), b"not an image").expect("write");
    let error = render_paper(dir.path(), "\"texture\": \"garbage.png\"", 16)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("garbage.png") && error.contains("decode"),
        "{error}"
    );

    let g = common::graph(&paper_graph(
        "\"opacity\": 0.0, \"texture\": \"missing.png\"",
    ));
    let mut renderer = common::renderer(common::model(
        vec![common::sphere(Vec3::ZERO, 1.0, GREY)],
        None,
    ));
    let frame = renderer
        .render(&g, 32, 32)
        .expect("a bypassed paper reads no file");
    assert_eq!(frame.stats.node("paper").expect("listed").state, "bypassed");
    let mut under = g.clone();
    under.output.node = "lighting".into();
    let color = renderer.render(&under, 32, 32).expect("render").image;
    assert!(
        frame.image.pixels == color.pixels,
        "opacity 0 passes the colour through"
    );
}

#[test]
fn procedural_paper_is_deterministic_and_tiles_every_512_pixels() {
    let g = common::graph(&paper_graph(""));
    // A cube: its triangles are large on the 24 px high frame, so the pass counts
    // below are those of a covered pass that draws the mesh (`Plan::drawn`).
    let mut renderer = common::renderer(common::model(
        vec![common::cube(Vec3::ZERO, 1.0, GREY)],
        None,
    ));
    let (w, h) = (576usize, 24usize);
    let first = renderer.render(&g, w as u32, h as u32).expect("render");
    let second = renderer.render(&g, w as u32, h as u32).expect("render");
    let third = renderer.render(&g, w as u32, h as u32).expect("render");
    let (a, b) = (first.image, second.image);
    assert!(a.pixels == b.pixels, "the same frame twice");
    assert!(a.pixels == third.image.pixels, "the same frame three times");
    // The grain is static: rendered once, by one pass more in the first frame only,
    // which also draws the camera's depth of the model that later frames keep. (The
    // second frame draws the background it keeps: one pass more that frame.)
    assert_eq!(
        (first.stats.passes, second.stats.passes),
        (third.stats.passes + 2, third.stats.passes + 1),
        "{}, {} then {} passes",
        first.stats.passes,
        second.stats.passes,
        third.stats.passes
    );
    // The sphere sits in the middle; columns 0..64 and 512..576 are background.
    let mut values = Vec::new();
    for y in 0..h {
        for x in 0..64 {
            let (p, q) = (a.pixels[y * w + x][0], a.pixels[y * w + x + 512][0]);
            assert_eq!(p, q, "({x}, {y}) vs ({}, {y})", x + 512);
            values.push(p);
        }
    }
    let mean = values.iter().sum::<f32>() / values.len() as f32;
    let std = (values.iter().map(|v| (v - mean).powi(2)).sum::<f32>() / values.len() as f32).sqrt();
    println!("procedural paper: mean {mean:.3}, std {std:.4}");
    assert!(
        (0.7..0.98).contains(&mean) && std > 0.005,
        "a light paper with visible grain"
    );
}

/// Normalized cross-correlation of `b` against `a` shifted right by `s` pixels, over the
/// pixels inside both regions.
fn correlation(
    a: &[f32],
    b: &[f32],
    inside_a: &[bool],
    inside_b: &[bool],
    size: usize,
    s: i32,
) -> f32 {
    let mut pairs = Vec::new();
    for y in 0..size {
        for x in 0..size {
            let from = x as i32 - s;
            if !(0..size as i32).contains(&from) {
                continue;
            }
            let (i, j) = (y * size + x, y * size + from as usize);
            if inside_b[i] && inside_a[j] {
                pairs.push((a[j], b[i]));
            }
        }
    }
    let n = pairs.len() as f32;
    let (ma, mb) = (
        pairs.iter().map(|p| p.0).sum::<f32>() / n,
        pairs.iter().map(|p| p.1).sum::<f32>() / n,
    );
    let cov: f32 = pairs.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum();
    let va: f32 = pairs.iter().map(|p| (p.0 - ma).powi(2)).sum();
    let vb: f32 = pairs.iter().map(|p| (p.1 - mb).powi(2)).sum();
    cov / (va * vb).sqrt().max(1e-12)
}

/// The best-correlating horizontal shift of `b` against `a` in -20..=30 px, refined to a
/// sub-pixel peak (the parabola through the best score and its neighbours), its score,
/// and the score at shift 0.
fn best_shift(
    a: &[f32],
    b: &[f32],
    inside_a: &[bool],
    inside_b: &[bool],
    size: usize,
) -> (f32, f32, f32) {
    let scores: Vec<(i32, f32)> = (-20..=30)
        .map(|s| (s, correlation(a, b, inside_a, inside_b, size, s)))
        .collect();
    let (k, &(peak, best)) = scores
        .iter()
        .enumerate()
        .max_by(|x, y| x.1 .1.total_cmp(&y.1 .1))
        .expect("scores");
    let (l, r) = (scores[k - 1].1, scores[k + 1].1);
    let still = scores.iter().find(|(s, _)| *s == 0).expect("0 in range").1;
    (
        peak as f32 + 0.5 * (l - r) / (l - 2.0 * best + r),
        best,
        still,
    )
}

#[test]
fn the_hatch_pattern_moves_with_the_models_translation() {
    let size = 128usize;
    let model = || common::model(vec![common::sphere(Vec3::ZERO, 1.0, GREY)], None);
    let mut renderer = common::renderer(model());
    // Wide, widely spaced strokes so the pattern repeats only every 40+ px: a shift of
    // ~12 px cannot be confused with a whole period.
    let hatch = r#""hatch": (kind: "hatch", params: { "shadow_angle": 90.0, "shadow_spacing": 40.0, "shadow_width": 5.0, "sketch_angle": 60.0, "sketch_spacing": 40.0, "sketch_width": 5.0, "sketch_ink": 1.0 })"#;
    let links = r#""scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position", "lighting.terms -> hatch.terms", "scene.depth -> hatch.depth", "scene.mask -> hatch.mask""#;
    let translate = 0.2;
    for camera_name in ["iso", "perspective"] {
        let render = |renderer: &mut inkgraph::runtime::Renderer, x: f32| {
            let params = format!(r#""camera": "{camera_name}", "translate": [{x}, 0.0, 0.0]"#);
            let scene = format!(
                r#""scene": (kind: "scene", params: {{ {params} }}), "lighting": (kind: "lighting")"#
            );
            let ink = renderer
                .render(
                    &graph(&format!("{scene}, {hatch}"), links, "hatch.ink"),
                    size as u32,
                    size as u32,
                )
                .expect("render")
                .image;
            let terms = renderer
                .render(
                    &graph(&format!("{scene}, {hatch}"), links, "lighting.terms"),
                    size as u32,
                    size as u32,
                )
                .expect("render")
                .image;
            let mask = renderer
                .render(
                    &common::scene_only("mask", &params),
                    size as u32,
                    size as u32,
                )
                .expect("render")
                .image;
            let inside: Vec<bool> = mask.pixels.iter().map(|p| p[0] > 0.5).collect();
            // Away from the silhouette (3 px), where strokes are cut by the outline.
            let outside: Vec<bool> = inside.iter().map(|i| !i).collect();
            let rim = near(&outside, size, 3);
            let interior: Vec<bool> = (0..inside.len()).map(|i| inside[i] && !rim[i]).collect();
            let channel = |img: &Image| img.pixels.iter().map(|p| p[0]).collect::<Vec<f32>>();
            (channel(&ink), channel(&terms), interior)
        };
        let (ink_a, light_a, inside_a) = render(&mut renderer, 0.0);
        let (ink_b, light_b, inside_b) = render(&mut renderer, translate);
        // The surface's own motion, seen in its shading (n·l is fixed to the surface under
        // a directional light): in orthographic view exactly the projected offset.
        let (surface, _, _) = best_shift(&light_a, &light_b, &inside_a, &inside_b, size);
        let (strokes, best, still) = best_shift(&ink_a, &ink_b, &inside_a, &inside_b, size);
        println!("{camera_name}: strokes moved {strokes:.2} px, the surface {surface:.2} px; correlation {best:.3} there, {still:.3} unshifted (shower door)");
        if camera_name == "iso" {
            let camera = common::camera(&model(), CameraMode::Isometric);
            let projected =
                translate * model().bounds.radius() * camera.proj.x_axis.x * size as f32 / 2.0;
            assert!(
                (surface - projected).abs() < 0.25,
                "the surface moved {surface}, projected {projected}"
            );
        }
        // Orthographic: a rigid copy, so the peak is sharp and within half a pixel of the
        // surface. Perspective: the shift is exact at each pixel's depth, the nearer parts
        // move more than the farther ones, and the measured peak is an average of both, so
        // a pixel of slack.
        let tolerance = if camera_name == "iso" { 0.5 } else { 1.0 };
        assert!(
            (strokes - surface).abs() < tolerance,
            "{camera_name}: strokes {strokes} px, surface {surface} px"
        );
        assert!(
            best > 0.8 && still < 0.5,
            "{camera_name}: correlation {best} at the shift, {still} unshifted"
        );
    }
}

/// Every node kind in one graph (the sketch look plus the depth outline), scene
/// parameters `scene_params`; `overrides` are `node.param=value` edits.
fn every_node(scene_params: &str, overrides: &[&str]) -> inkgraph::graph::Graph {
    let mut g = graph(
        &format!(
            r#""scene": (kind: "scene", params: {{ {scene_params} }}), "shadow": (kind: "shadow_map"), "lighting": (kind: "lighting"),
            "cel": (kind: "cel_quantize"), "tone": (kind: "tone_map"), "hatch": (kind: "hatch"), "hatch_ink": (kind: "ink"),
            "depth": (kind: "linear_depth"), "depth_outline": (kind: "outline_depth"), "outline": (kind: "outline_tangent"),
            "thicken": (kind: "dilate"), "outline_ink": (kind: "ink"), "depth_ink": (kind: "ink"), "paper": (kind: "paper"), "gamma": (kind: "gamma")"#
        ),
        r#""scene.position -> shadow.position", "scene.normal -> shadow.normal",
        "scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position", "shadow.shadow -> lighting.shadow",
        "lighting.terms -> cel.terms", "scene.albedo -> tone.albedo", "cel.terms -> tone.terms",
        "lighting.terms -> hatch.terms", "scene.depth -> hatch.depth", "scene.mask -> hatch.mask",
        "tone.color -> hatch_ink.color", "hatch.ink -> hatch_ink.mask",
        "scene.zbuffer -> depth.zbuffer", "depth.depth -> depth_outline.depth",
        "scene.position -> outline.position", "scene.normal -> outline.normal", "outline.outline -> thicken.mask",
        "hatch_ink.color -> outline_ink.color", "thicken.mask -> outline_ink.mask",
        "outline_ink.color -> depth_ink.color", "depth_outline.outline -> depth_ink.mask",
        "depth_ink.color -> paper.color", "scene.mask -> paper.mask", "paper.color -> gamma.color""#,
        "gamma.color",
    );
    for o in overrides {
        let (target, value) = o.split_once('=').expect("node.param=value");
        let (node, param) = target.split_once('.').expect("node.param");
        g.set_param(node, param, value)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    g
}

#[test]
fn every_output_stays_finite_at_extreme_parameters_and_scales() {
    let variants: &[(&str, &[&str])] = &[
        ("", &[]),
        ("\"camera\": \"perspective\", \"reversed_z\": true", &["lighting.specular_exponent=0", "cel.diffuse_levels=1", "cel.specular_levels=1", "cel.rim_levels=1"]),
        (
            "\"light\": \"custom\", \"light_direction\": [1.0, 0.0001, 0.0], \"light_color\": [1000.0, 1000.0, 1000.0]",
            &["lighting.specular_exponent=10000", "lighting.specular_strength=10", "lighting.rim_strength=10", "tone.white=0.000001", "tone.mode=extended"],
        ),
        (
            "\"camera\": \"perspective\", \"translate\": [10.0, -10.0, 10.0]",
            &["shadow.bias_scale=0", "shadow.bias_min=0", "shadow.filter=pcf5", "hatch.shadow_spacing=1", "hatch.shadow_width=64", "hatch.wobble=16", "thicken.passes=16", "paper.scale=0.25"],
        ),
    ];
    let scales = [1e-4f32, 1.0, 1e5];
    for scale in scales {
        let model = common::model(
            vec![
                common::floor(0.0, 1.5 * scale, GREY),
                common::sphere(Vec3::new(0.4, 0.6, 0.2) * scale, 0.6 * scale, GREY),
                common::cube(Vec3::new(-0.6, 0.3, -0.5) * scale, 0.3 * scale, GREY),
            ],
            None,
        );
        let mut renderer = common::renderer(model);
        // Every float output of every node, checked on the GPU after its pass.
        renderer.set_check_finite(true);
        for (scene_params, overrides) in variants {
            let g = every_node(scene_params, overrides);
            let roots: Vec<inkgraph::graph::Endpoint> = g
                .nodes
                .values()
                .flat_map(|n| {
                    n.spec.outputs.iter().map(|s| inkgraph::graph::Endpoint {
                        node: n.id.clone(),
                        socket: s.name.to_string(),
                    })
                })
                .collect();
            renderer
                .frame(&g, 40, 40, &roots)
                .unwrap_or_else(|e| panic!("scale {scale}, {scene_params} {overrides:?}: {e}"));
        }
    }
}

#[test]
fn every_preset_stays_finite_on_the_hard_case_scenes() {
    for scale in [1e-4f32, 1e5] {
        for offset in [0.0f32, 1e5] {
            let at = |p: Vec3| (p + Vec3::splat(offset)) * scale;
            let model = common::model(
                vec![
                    common::floor(at(Vec3::ZERO).y, 1.5 * scale, GREY),
                    common::sphere(at(Vec3::new(0.4, 0.6, 0.2)), 0.6 * scale, GREY),
                    common::cube(at(Vec3::new(-0.6, 0.3, -0.5)), 0.3 * scale, GREY),
                ],
                None,
            );
            let mut renderer = common::renderer(model);
            renderer.set_check_finite(true);
            for path in common::preset_files() {
                let g = inkgraph::graph::load_file(&path, inkgraph::nodes::registry())
                    .unwrap_or_else(|e| panic!("{e}"));
                renderer.render(&g, 40, 40).unwrap_or_else(|e| {
                    panic!("{} at scale {scale}, offset {offset}: {e}", path.display())
                });
            }
        }
    }
}

#[test]
fn outline_and_hatch_masks_do_not_depend_on_the_models_scale() {
    let scene = |s: f32| {
        common::model(
            vec![
                common::floor(0.0, 1.5 * s, GREY),
                common::sphere(Vec3::new(0.4, 0.6, 0.2) * s, 0.6 * s, GREY),
                common::cube(Vec3::new(-0.6, 0.3, -0.5) * s, 0.3 * s, GREY),
            ],
            None,
        )
    };
    let size = 96;
    for camera in ["iso", "perspective"] {
        let masks = |s: f32| -> Vec<Vec<f32>> {
            let mut renderer = common::renderer(scene(s));
            let mut g = every_node(&format!("\"camera\": \"{camera}\""), &[]);
            ["depth_outline.outline", "outline.outline", "hatch.ink"]
                .iter()
                .map(|end| {
                    let (node, socket) = end.split_once('.').expect("node.socket");
                    g.output = inkgraph::graph::Endpoint {
                        node: node.into(),
                        socket: socket.into(),
                    };
                    renderer
                        .render(&g, size, size)
                        .expect("render")
                        .image
                        .pixels
                        .iter()
                        .map(|p| p[0])
                        .collect()
                })
                .collect()
        };
        let reference = masks(1.0);
        for s in [1e-3f32, 1e3] {
            for (which, (a, b)) in ["outline_depth", "outline_tangent", "hatch"]
                .iter()
                .zip(reference.iter().zip(masks(s)))
            {
                let differing = a
                    .iter()
                    .zip(&b)
                    .filter(|(x, y)| (**x - **y).abs() > 0.25)
                    .count();
                println!("{camera}, scale {s}: {which} differs on {differing} px");
                // Thresholds are in pixel widths and strokes in pixels, so only rounding
                // differs between scales: a few borderline pixels, never a pattern (0.5%).
                assert!(
                    differing * 200 <= a.len(),
                    "{camera}, scale {s}: {which} differs on {differing} px"
                );
            }
        }
    }
}

#[test]
fn tangent_outlines_on_a_smooth_shaded_low_poly_model_are_lines_not_faces() {
    // An 8 × 5 sphere with smooth normals: its shading normal tilts up to ~22-36° off
    // each facet. Against those normals the paper's test inks whole faces; against the
    // faces' own planes only the creases between facets and the silhouette are ink. A
    // fine threshold (0.25 px) makes the difference plain.
    let model = common::model(
        vec![common::sphere_with(Vec3::ZERO, 1.0, (8, 5), GREY)],
        None,
    );
    let ink_share = |normal: &str| {
        let g = graph(
            r#""scene": (kind: "scene"), "outline": (kind: "outline_tangent", params: {"threshold": 0.25})"#,
            &format!(r#""scene.position -> outline.position", "scene.{normal} -> outline.normal""#),
            "outline.outline",
        );
        let mut mask_graph = g.clone();
        mask_graph.output = inkgraph::graph::Endpoint {
            node: "scene".to_string(),
            socket: "mask".to_string(),
        };
        let ink = common::render(&g, model.clone(), 128).image;
        let mask = common::render(&mask_graph, model.clone(), 128).image;
        let inside = mask.pixels.iter().filter(|p| p[0] > 0.5).count();
        let inked = ink
            .pixels
            .iter()
            .zip(&mask.pixels)
            .filter(|(i, m)| i[0] > 0.5 && m[0] > 0.5)
            .count();
        inked as f64 / inside as f64
    };
    let shading = ink_share("normal");
    let face = ink_share("face_normal");
    // Measured: shading normals ink 34% of the model, face normals 21% (the facet
    // edges, 2 px wide at 128², and the silhouette). Before the distance test was
    // measured against the surface's span at grazing angles, shading normals inked 69%.
    assert!(
        face < 0.3,
        "face normals ink {:.1}% of the model",
        face * 100.0
    );
    assert!(
        shading > 1.4 * face,
        "shading normals {:.1}% vs face normals {:.1}%",
        shading * 100.0,
        face * 100.0
    );
}

#[test]
fn tone_map_brightens_as_the_white_point_shrinks_even_for_tiny_w() {
    // A smaller white point W maps the same light to a brighter value, in both modes,
    // down to the smallest W the range allows (before the fix W = 1e-30 rendered like
    // W = 1: W² underflowed and was floored).
    let mut renderer = common::renderer(ramp_card());
    let scene = r#""scene": (kind: "scene", params: { "camera": "ortho", "light": "custom", "light_direction": [0.0, 0.0, 1.0] })"#;
    let lighting = r#""lighting": (kind: "lighting", params: { "ambient": 0.0, "specular_strength": 0.0, "rim_strength": 0.0 })"#;
    let links = r#""scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position", "scene.albedo -> tone.albedo", "lighting.terms -> tone.terms""#;
    for mode in ["paper", "extended"] {
        let mut previous: Option<(f32, f32)> = None;
        for white in [4.0f32, 1.0, 1e-2, 1e-5, 1e-10, 1e-20, 1e-30, 1e-38] {
            let g = graph(
                &format!(
                    r#"{scene}, {lighting}, "tone": (kind: "tone_map", params: {{ "mode": "{mode}", "white": {white:e} }})"#
                ),
                links,
                "tone.color",
            );
            let out = renderer.render(&g, 32, 32).expect("render").image;
            let lit: Vec<f32> = out
                .pixels
                .iter()
                .filter(|p| p[3] > 0.5 && p[0] > 0.0)
                .map(|p| p[0])
                .collect();
            assert!(!lit.is_empty(), "{mode} W {white:e}: no lit pixel");
            assert!(
                lit.iter().all(|x| x.is_finite()),
                "{mode} W {white:e}: not finite"
            );
            let mean = lit.iter().sum::<f32>() / lit.len() as f32;
            if let Some((w0, m0)) = previous {
                // Never darker; strictly brighter until the factor saturates at the
                // f16 maximum (1/W or C/W² above 65504: W below ~1e-5 on this card).
                assert!(
                    mean >= m0 * (1.0 - 1e-3),
                    "{mode}: W {white:e} gives mean {mean}, W {w0:e} gave {m0}"
                );
                if white >= 1e-2 {
                    assert!(
                        mean > m0 * 1.01,
                        "{mode}: W {white:e} is not brighter than W {w0:e}"
                    );
                }
            }
            previous = Some((white, mean));
        }
    }
}

/// Connected pieces (8-neighbour, `on` pixels) of a `w`×`h` window that touch none of
/// its four edges: a stroke running across the window touches its sides, a broken
/// stroke leaves pieces floating inside.
fn floating_pieces(on: &[bool], w: usize, h: usize) -> usize {
    common::pieces(on, w, h)
        .iter()
        .filter(|p| !p.touches_edge)
        .count()
}

#[test]
fn wobbly_hatch_strokes_stay_continuous() {
    // A card facing the camera, lit from behind: all in shadow, so shadow strokes
    // everywhere. Horizontal strokes wandering by up to `wobble` px must each stay one
    // unbroken line across the card. Before the fix the stroke was picked before its
    // wander was added, which cut strokes wherever they wandered past half a spacing
    // (5 broken pieces at spacing 16, wobble 10).
    let h = 1.0;
    let card = common::quad(
        [
            Vec3::new(-h, -h, 0.0),
            Vec3::new(h, -h, 0.0),
            Vec3::new(h, h, 0.0),
            Vec3::new(-h, h, 0.0),
        ],
        Vec3::Z,
        GREY,
    );
    let mut renderer = common::renderer(common::model(vec![card], None));
    let size = 128usize;
    let scene = r#""scene": (kind: "scene", params: { "camera": "ortho", "light": "custom", "light_direction": [0.0, 0.0, -1.0] }), "lighting": (kind: "lighting")"#;
    let links = r#""scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position", "lighting.terms -> hatch.terms", "scene.depth -> hatch.depth", "scene.mask -> hatch.mask""#;
    for (spacing, wobble) in [(9.0, 3.0), (16.0, 7.0), (16.0, 10.0), (24.0, 14.0)] {
        let hatch = format!(
            r#""hatch": (kind: "hatch", params: {{ "shadow_angle": 0.0, "shadow_spacing": {spacing}, "shadow_width": 1.5, "wobble": {wobble} }})"#
        );
        let ink = renderer
            .render(
                &graph(&format!("{scene}, {hatch}"), links, "hatch.ink"),
                size as u32,
                size as u32,
            )
            .expect("render")
            .image;
        let mask = renderer
            .render(
                &common::scene_only("mask", r#""camera": "ortho""#),
                size as u32,
                size as u32,
            )
            .expect("render")
            .image;
        // The window: the card's covered box, less a margin.
        let inside: Vec<usize> = (0..size * size)
            .filter(|&i| mask.pixels[i][0] > 0.5)
            .collect();
        let (x0, x1) = (
            inside.iter().map(|i| i % size).min().unwrap() + 4,
            inside.iter().map(|i| i % size).max().unwrap() - 4,
        );
        let (y0, y1) = (
            inside.iter().map(|i| i / size).min().unwrap() + 4,
            inside.iter().map(|i| i / size).max().unwrap() - 4,
        );
        let (w, wh) = (x1 - x0 + 1, y1 - y0 + 1);
        let on: Vec<bool> = (0..w * wh)
            .map(|i| ink.pixels[(y0 + i / w) * size + x0 + i % w][0] > 0.5)
            .collect();
        let inked = on.iter().filter(|&&o| o).count();
        assert!(
            inked > w * wh / 20,
            "spacing {spacing} wobble {wobble}: strokes are drawn ({inked} px)"
        );
        let pieces = floating_pieces(&on, w, wh);
        assert_eq!(pieces, 0, "spacing {spacing} wobble {wobble}: {pieces} broken-off stroke pieces in a {w}×{wh} window");
    }
}

#[test]
fn cel_quantize_at_full_light_reaches_the_top_level_and_not_above() {
    // The card faces the light head-on: n·l = 1 exactly, the edge case of
    // min(floor(x·N), N − 1) / (N − 1), which must give 1, never N / (N − 1).
    let mut renderer = common::renderer(ramp_card());
    let scene = r#""scene": (kind: "scene", params: { "camera": "ortho", "light": "custom", "light_direction": [0.0, 0.0, 1.0] })"#;
    let lighting = r#""lighting": (kind: "lighting", params: { "ambient": 0.0, "specular_strength": 0.0, "rim_strength": 0.0 })"#;
    let links = r#""scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position""#;
    let terms = renderer
        .render(
            &graph(&format!("{scene}, {lighting}"), links, "lighting.terms"),
            32,
            32,
        )
        .expect("render")
        .image;
    let full: Vec<usize> = (0..terms.pixels.len())
        .filter(|&i| terms.pixels[i][0] == 1.0)
        .collect();
    assert!(
        full.len() > 100,
        "the card is lit at exactly n·l = 1 ({} px)",
        full.len()
    );
    for levels in [2, 3, 4, 7] {
        let cel =
            format!(r#""cel": (kind: "cel_quantize", params: {{ "diffuse_levels": {levels} }})"#);
        let out = renderer
            .render(
                &graph(
                    &format!("{scene}, {lighting}, {cel}"),
                    &format!(r#"{links}, "lighting.terms -> cel.terms""#),
                    "cel.terms",
                ),
                32,
                32,
            )
            .expect("render")
            .image;
        for &i in &full {
            assert_eq!(
                out.pixels[i][0], 1.0,
                "{levels} levels: n·l = 1 gives {}",
                out.pixels[i][0]
            );
        }
    }
}

#[test]
fn srgb_gamma_follows_the_srgb_formula() {
    // The ramp card's albedo holds linear values from 0 to 1; gamma in srgb mode must
    // encode each with the piecewise sRGB curve (IEC 61966-2-1).
    let mut renderer = common::renderer(ramp_card());
    let scene = r#""scene": (kind: "scene", params: { "camera": "ortho" })"#;
    let albedo = renderer
        .render(
            &common::scene_only("albedo", r#""camera": "ortho""#),
            64,
            64,
        )
        .expect("render")
        .image;
    let srgb = |c: f64| {
        let c = c.clamp(0.0, 1.0);
        if c <= 0.0031308 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
    };
    let encode = graph(
        &format!(r#"{scene}, "gamma": (kind: "gamma", params: {{ "mode": "srgb" }})"#),
        r#""scene.albedo -> gamma.color""#,
        "gamma.color",
    );
    // Fused (the generated pass calls `apply_srgb`) and in gamma's own pass (`fs_srgb`).
    for fuse in [true, false] {
        renderer.set_fuse(fuse);
        let out = renderer.render(&encode, 64, 64).expect("render").image;
        let mut checked = 0;
        let mut below_knee = 0;
        for (a, g) in albedo.pixels.iter().zip(&out.pixels) {
            if a[3] < 0.5 {
                continue;
            }
            let expected = srgb(f64::from(a[0]));
            // The output is f16: half an ulp is 2^-11 relative; 1e-3 covers it twice.
            assert!(
                (f64::from(g[0]) - expected).abs() <= 1e-3 * expected.max(1e-2),
                "fuse {fuse}: linear {} → {}, expected {expected}",
                a[0],
                g[0]
            );
            checked += 1;
            if a[0] <= 0.0031308 {
                below_knee += 1;
            }
        }
        assert!(
            checked > 1000 && below_knee > 0,
            "fuse {fuse}: {checked} px, {below_knee} on the linear segment"
        );
    }
}
