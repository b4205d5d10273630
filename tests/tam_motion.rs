//! `tam_hatch`'s `object` projection (issue #33) on a model that deforms: the scene's
//! `rest_position` is the rest pose's model-space position, the same for a surface point
//! in every pose, and strokes placed by it stay on the walking Fox where screen-space
//! ones slide and a map re-seeded every frame flickers.

mod common;

use std::collections::HashMap;

use glam::Vec3;

const SIZE: u32 = 192;

/// `tam_hatch` on the Fox with `params`, its rest input linked: the ink, the rest
/// position and the mask at each pixel.
fn graph(params: &str) -> inkgraph::graph::Graph {
    common::graph(&format!(
        r#"(version: 1, nodes: {{
            "scene": (kind: "scene", params: {{ "light": "custom", "light_direction": [0.3, 0.8, 0.5] }}),
            "lighting": (kind: "lighting"),
            "tam": (kind: "tam_hatch", params: {{ {params} }}),
        }}, links: [
            "scene.albedo -> lighting.albedo", "scene.normal -> lighting.normal", "scene.position -> lighting.position",
            "lighting.terms -> tam.terms", "scene.depth -> tam.depth", "scene.normal -> tam.normal", "scene.mask -> tam.mask",
            "scene.rest_position -> tam.rest",
        ], output: "tam.ink")"#
    ))
}

fn root(node: &str, socket: &str) -> inkgraph::graph::Endpoint {
    inkgraph::graph::Endpoint {
        node: node.into(),
        socket: socket.into(),
    }
}

/// One frame's ink and rest positions (`None` off the model).
struct Frame {
    ink: Vec<f32>,
    rest: Vec<Option<Vec3>>,
}

fn frame(renderer: &mut inkgraph::runtime::Renderer, params: &str) -> Frame {
    let out = common::render_roots(
        renderer,
        &graph(params),
        SIZE,
        &[root("tam", "ink"), root("scene", "rest_position")],
    );
    Frame {
        ink: out[0].iter().map(|p| p[0]).collect(),
        rest: out[1]
            .iter()
            .map(|p| (p[3] > 0.5).then(|| Vec3::new(p[0], p[1], p[2])))
            .collect(),
    }
}

/// Model units between the rest positions of neighbouring covered pixels (the median):
/// how far apart two pixels' points lie on the surface.
fn pixel_spacing(f: &Frame) -> f32 {
    let s = SIZE as usize;
    let mut d: Vec<f32> = (0..s * s - 1)
        .filter(|i| i % s != s - 1)
        .filter_map(|i| Some(f.rest[i]?.distance(f.rest[i + 1]?)))
        .collect();
    d.sort_by(f32::total_cmp);
    d[d.len() / 2]
}

/// Of the surface points seen in two consecutive frames (a pixel of the next frame whose
/// rest position is within `within` of this pixel's: the same point of the surface,
/// wherever the pose put it), the share inked (≥ ½) in both or in neither, and how many.
fn kept_ink(frames: &[Frame], within: f32) -> (f32, usize) {
    let (mut kept, mut seen) = (0usize, 0usize);
    let cell = |p: Vec3| (p / within).floor().as_ivec3();
    for pair in frames.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let mut grid: HashMap<glam::IVec3, Vec<usize>> = HashMap::new();
        for (j, p) in b.rest.iter().enumerate() {
            if let Some(p) = p {
                grid.entry(cell(*p)).or_default().push(j);
            }
        }
        for (i, p) in a.rest.iter().enumerate() {
            let Some(p) = p else { continue };
            let c = cell(*p);
            let mut nearest: Option<(f32, usize)> = None;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        for &j in grid
                            .get(&(c + glam::IVec3::new(dx, dy, dz)))
                            .into_iter()
                            .flatten()
                        {
                            let d = b.rest[j].expect("on the model").distance(*p);
                            if d < within && nearest.is_none_or(|(best, _)| d < best) {
                                nearest = Some((d, j));
                            }
                        }
                    }
                }
            }
            if let Some((_, j)) = nearest {
                seen += 1;
                kept += usize::from((a.ink[i] >= 0.5) == (b.ink[j] >= 0.5));
            }
        }
    }
    (kept as f32 / seen.max(1) as f32, seen)
}

#[test]
fn on_the_walking_fox_object_strokes_stay_on_the_surface() {
    let mut renderer = common::renderer(common::fox());
    renderer
        .set_clip(Some(1), 30.0)
        .expect("the Fox walks (clip 1)");
    let cases = [
        ("screen_shift", r#""projection": "screen_shift""#),
        ("object", r#""projection": "object""#),
        ("re-seeded", r#""projection": "object", "seed": SEED"#),
        // Placed by the posed position: on a rigid model the same as `object`.
        ("triplanar", r#""projection": "triplanar""#),
    ];
    let mut shares = Vec::new();
    for (name, params) in cases {
        // Six frames at 30 per second of the 0.71 s walk cycle, from 0.2 s.
        let frames: Vec<Frame> = (0..6)
            .map(|k| {
                renderer.set_time(0.2 + k as f32 / 30.0);
                frame(
                    &mut renderer,
                    &params.replace("SEED", &(k + 10).to_string()),
                )
            })
            .collect();
        let spacing = pixel_spacing(&frames[0]);
        let (share, seen) = kept_ink(&frames, 0.5 * spacing);
        println!("{name}: {share:.3} of {seen} surface points keep their ink from one frame of the walk to the next ({spacing:.3} model units a pixel)");
        assert!(
            seen > 5 * (SIZE * SIZE / 20) as usize,
            "{name}: the Fox is seen ({seen})"
        );
        shares.push(share);
    }
    assert!(
        shares[1] >= 0.9 && shares[1] > shares[0],
        "object keeps {:.3}, screen_shift {:.3}",
        shares[1],
        shares[0]
    );
    assert!(
        shares[1] > shares[3],
        "object keeps {:.3}, triplanar (the posed position) {:.3}",
        shares[1],
        shares[3]
    );
    assert!(
        shares[2] < shares[1] - 0.1,
        "re-seeded keeps {:.3}, object {:.3}",
        shares[2],
        shares[1]
    );
}
