//! Where a frame's textures can differ from their value off the model: the pixels the
//! model covers on screen, grown by the kernels that read it. A neighbourhood kind
//! whose output is 0 wherever its inputs are constant over its kernel
//! ([`KindHints::reach`](crate::runtime::KindHints::reach)) is drawn only there (a scissor per rectangle) and leaves the
//! rest to its clear, 0: on lavapipe a full-screen pass costs its shader on every
//! pixel. The region is kept per horizontal band of the frame, so a diagonal model is
//! not its whole bounding rectangle: the Fox covers 15% of a 512² frame, its rectangle
//! 37%, its bands 22%.

use glam::{Vec2, Vec3, Vec4};

use crate::scene::{Aabb, Model};

use super::frame::FrameUniforms;

/// A pixel rectangle of the frame, `x0..x1` × `y0..y1`, never empty.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rect {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Rect {
    /// The whole of `frame`.
    pub fn whole(frame: &FrameUniforms) -> Rect {
        Rect {
            x0: 0,
            y0: 0,
            x1: frame.size.x as u32,
            y1: frame.size.y as u32,
        }
    }

    /// `(x, y, width, height)`, as `set_scissor_rect` takes it.
    pub fn scissor(self) -> (u32, u32, u32, u32) {
        (self.x0, self.y0, self.x1 - self.x0, self.y1 - self.y0)
    }
}

/// How many horizontal bands a region is kept in.
const BANDS: usize = 32;

/// Pixels of a frame, kept as the columns `x0..x1` they span in each of [`BANDS`]
/// horizontal bands (`x0 == x1`: none in that band), never empty. Columns are 16-bit:
/// no texture is wider than 16384.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    /// The frame's width and height.
    size: (u32, u32),
    /// Each band's height (the last one's may be less).
    band: u32,
    spans: [(u16, u16); BANDS],
}

impl Region {
    /// No pixel of a `width`×`height` frame.
    fn empty((width, height): (u32, u32)) -> Region {
        Region {
            size: (width, height),
            band: height.div_ceil(BANDS as u32).max(1),
            spans: [(0, 0); BANDS],
        }
    }

    /// Band `b`'s rows `y0..y1`, or `None` below the frame.
    fn rows(&self, b: usize) -> Option<(u32, u32)> {
        let y0 = b as u32 * self.band;
        (y0 < self.size.1).then(|| (y0, (y0 + self.band).min(self.size.1)))
    }

    /// Band `b`'s columns `x0..x1`.
    fn columns(&self, b: usize) -> (u32, u32) {
        let (x0, x1) = self.spans[b];
        (u32::from(x0), u32::from(x1))
    }

    /// Adds the columns `x0..x1` to band `b` (clamped to the frame).
    fn extend(&mut self, b: usize, (x0, x1): (u32, u32)) {
        let column = |x: u32| x.min(self.size.0).min(u32::from(u16::MAX)) as u16;
        let (x0, x1) = (column(x0), column(x1));
        if x0 >= x1 {
            return;
        }
        let span = &mut self.spans[b];
        *span = if span.0 == span.1 {
            (x0, x1)
        } else {
            (span.0.min(x0), span.1.max(x1))
        };
    }

    /// How many pixels it holds.
    pub fn area(&self) -> u64 {
        (0..BANDS)
            .map_while(|b| {
                let (y0, y1) = self.rows(b)?;
                let (x0, x1) = self.columns(b);
                Some(u64::from(x1 - x0) * u64::from(y1 - y0))
            })
            .sum()
    }

    fn is_empty(&self) -> bool {
        self.spans.iter().all(|(x0, x1)| x0 == x1)
    }

    /// The pixels of both.
    pub fn union(self, other: Region) -> Region {
        let mut union = self;
        for b in 0..BANDS {
            union.extend(b, other.columns(b));
        }
        union
    }

    /// The one rectangle around the region (never empty, so there is one). A draw that
    /// something else already confines to the region's pixels (a depth test against
    /// marks made inside it) is scissored to this rather than drawn once per band: on
    /// lavapipe each draw costs some 40 000 instructions of setup, more than testing the
    /// marks of the pixels between the bands.
    pub fn bounds(&self) -> Rect {
        let rects = self.rects();
        rects.iter().fold(rects[0], |b, r| Rect {
            x0: b.x0.min(r.x0),
            y0: b.y0.min(r.y0),
            x1: b.x1.max(r.x1),
            y1: b.y1.max(r.y1),
        })
    }

    /// The region as rectangles, one per run of bands with the same columns.
    pub fn rects(&self) -> Vec<Rect> {
        let mut rects: Vec<Rect> = Vec::new();
        for b in 0..BANDS {
            let (Some((y0, y1)), (x0, x1)) = (self.rows(b), self.columns(b)) else {
                break;
            };
            if x0 == x1 {
                continue;
            }
            match rects.last_mut() {
                Some(last) if last.y1 == y0 && (last.x0, last.x1) == (x0, x1) => last.y1 = y1,
                _ => rects.push(Rect { x0, y0, x1, y1 }),
            }
        }
        rects
    }
}

/// What the frame's culling projects: the model's own triangles, or, for a pose the
/// GPU skinned (which the CPU never holds), the twelve triangles of each of the boxes
/// whose union holds it (`runtime::skinning`).
#[derive(Clone, Copy, Debug)]
pub enum Shape<'a> {
    /// The model's vertices and triangles.
    Mesh(&'a Model),
    /// Boxes in the model's frame.
    Boxes(&'a [Aabb]),
}

/// A box's faces as triangles over [`Aabb::corners`]' numbering.
const BOX_TRIANGLES: [u32; 36] = [
    0, 2, 1, 1, 2, 3, // -z
    4, 5, 6, 5, 7, 6, // +z
    0, 1, 4, 1, 5, 4, // -y
    2, 6, 3, 3, 6, 7, // +y
    0, 4, 2, 2, 4, 6, // -x
    1, 3, 5, 3, 7, 5, // +x
];

impl Shape<'_> {
    /// Each vertex in clip space, as `to` makes it.
    fn project<T>(&self, frame: &FrameUniforms, mut to: impl FnMut(Vec4) -> T) -> Vec<T> {
        let clip_from_model = frame.clip_from_view * frame.view_from_world * frame.world_from_model;
        let mut clip = |p: Vec3| to(clip_from_model * p.extend(1.0));
        match self {
            Shape::Mesh(model) => model
                .vertices
                .iter()
                .map(|v| clip(Vec3::from_array(v.position)))
                .collect(),
            Shape::Boxes(boxes) => boxes.iter().flat_map(|b| b.corners()).map(clip).collect(),
        }
    }

    /// The triangles, three vertex indices each.
    fn indices(&self) -> std::borrow::Cow<'_, [u32]> {
        match self {
            Shape::Mesh(model) => (&model.indices[..]).into(),
            Shape::Boxes(boxes) => (0..boxes.len() as u32)
                .flat_map(|k| BOX_TRIANGLES.map(|i| 8 * k + i))
                .collect::<Vec<u32>>()
                .into(),
        }
    }
}

/// The pixels the model can cover in `frame`, grown by `grow` pixels on every side: in
/// each band, the columns its projected triangles span within the band's rows and
/// `grow` rows beyond, `grow` columns more on each side and one pixel more for
/// rasterization's rounding. Grown from the triangles, not band by band (a band grown
/// by merging its neighbours' columns takes in their whole width: sketch.ron's thicken,
/// two pixels out, drew 80 672 pixels of the Fox at 512² that way). `None` where a
/// vertex is behind the camera's plane (its projection is no bound) or the model is
/// empty or off screen.
pub fn model_region(shape: Shape<'_>, frame: &FrameUniforms, grow: u32) -> Option<Region> {
    let (width, height) = (frame.size.x, frame.size.y);
    let mut behind = false;
    let pixels = shape.project(frame, |clip| {
        behind |= clip.w <= 1e-6;
        // NDC to pixels, y down.
        Vec2::new(
            (clip.x / clip.w * 0.5 + 0.5) * width,
            (0.5 - clip.y / clip.w * 0.5) * height,
        )
    });
    if behind {
        return None;
    }
    let margin = 1.0 + grow as f32;
    let mut region = Region::empty((width as u32, height as u32));
    for triangle in shape.indices().chunks_exact(3) {
        let corners = [0, 1, 2].map(|k| pixels[triangle[k] as usize]);
        let (top, bottom) = corners
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), c| {
                (lo.min(c.y), hi.max(c.y))
            });
        if !(top.is_finite() && bottom.is_finite())
            || bottom + margin < 0.0
            || top - margin > height
        {
            continue;
        }
        let first = ((top - margin).max(0.0) / region.band as f32) as usize;
        for b in first..BANDS {
            let Some((y0, y1)) = region.rows(b) else {
                break;
            };
            if y0 as f32 > bottom + margin {
                break;
            }
            // The triangle's columns between the band's edges and `margin` rows beyond.
            if let Some((left, right)) =
                columns_between(&corners, y0 as f32 - margin, y1 as f32 + margin)
            {
                let clamp = |v: f32| v.clamp(0.0, width) as u32;
                region.extend(
                    b,
                    (clamp(left.floor() - margin), clamp(right.ceil() + margin)),
                );
            }
        }
    }
    (!region.is_empty()).then_some(region)
}

/// Whether some triangle of the model can show in `frame`: one not wholly beyond one
/// plane of the view volume (left, right, top, bottom, near or far, in clip space, so a
/// vertex behind the camera needs no projection). A model moved out of the frame by an
/// in-range camera or translation renders the background alone, and the caller can
/// say so. Conservative: a triangle across a corner of the volume counts as showing.
pub fn in_view(shape: Shape<'_>, frame: &FrameUniforms) -> bool {
    let clip = shape.project(frame, |c| c);
    // Each plane as the signed distance that is negative beyond it (depth from 0 to w).
    let planes: [fn(Vec4) -> f32; 6] = [
        |c| c.w + c.x,
        |c| c.w - c.x,
        |c| c.w + c.y,
        |c| c.w - c.y,
        |c| c.z,
        |c| c.w - c.z,
    ];
    shape.indices().chunks_exact(3).any(|triangle| {
        let corners = [0, 1, 2].map(|k| clip[triangle[k] as usize]);
        !planes
            .iter()
            .any(|plane| corners.iter().all(|&c| plane(c) < 0.0))
    })
}

/// Below this many pixels of the model's region per triangle, the G-buffer values a
/// covered pass reads are loaded from the scene's targets rather than drawn. Drawing
/// them draws the mesh again, and lavapipe shades each triangle's 4×4 blocks on their
/// own: at 512² a model pixel of sketch.ron's last pass cost about the same on the Fox
/// (95 pixels a triangle) as on a 12-triangle cube, 2.3-2.6× that on the teapot and
/// spot (9-10) and 5× on the 70k-triangle bunny (0.9). Loading costs the scene 25-33
/// bytes a pixel more: at 10 and less it was faster (sketch, hatch and paper 0.8-0.9×
/// on the teapot and spot, 0.5× on the bunny), at 39 (the spider) no clear gain.
const DRAWN_PIXELS_PER_TRIANGLE: u64 = 16;

/// The same where drawing the values saves the scene its pass (it writes nothing
/// else: cel.ron, realistic.ron): loading them then adds that pass, which paid off
/// only on the bunny (0.7-0.9×), not at 6-10 pixels a triangle (1.0-1.3×).
const PASS_PIXELS_PER_TRIANGLE: u64 = 2;

/// Whether `model`'s triangles are small on screen, fewer than
/// [`DRAWN_PIXELS_PER_TRIANGLE`] (or, where drawn values would save the scene its pass,
/// `skips_a_pass`, [`PASS_PIXELS_PER_TRIANGLE`]) pixels of its `region` each, the whole
/// `frame` where it has none: then its covered passes should load the G-buffer, not
/// draw it.
pub fn small_triangles(
    model: &Model,
    region: Option<Region>,
    frame: &FrameUniforms,
    skips_a_pass: bool,
) -> bool {
    let pixels = region.map_or((frame.size.x * frame.size.y) as u64, |r| r.area());
    let triangles = (model.indices.len() / 3) as u64;
    let least = if skips_a_pass {
        PASS_PIXELS_PER_TRIANGLE
    } else {
        DRAWN_PIXELS_PER_TRIANGLE
    };
    pixels < least * triangles
}

/// The least and greatest x of the part of triangle `corners` between rows `y0` and
/// `y1`: its corners there and where its edges cross them; `None` if it has none.
fn columns_between(corners: &[Vec2; 3], y0: f32, y1: f32) -> Option<(f32, f32)> {
    let mut range: Option<(f32, f32)> = None;
    let mut add = |x: f32| {
        range = Some(range.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))));
    };
    for (k, a) in corners.iter().enumerate() {
        if (y0..=y1).contains(&a.y) {
            add(a.x);
        }
        let b = corners[(k + 1) % 3];
        for y in [y0, y1] {
            if (a.y - y) * (b.y - y) < 0.0 {
                add(a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y));
            }
        }
    }
    range
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::uv_sphere;

    fn area(rects: &[Rect]) -> u32 {
        rects.iter().map(|r| (r.x1 - r.x0) * (r.y1 - r.y0)).sum()
    }

    #[test]
    fn the_model_region_holds_its_projection_band_by_band_with_a_pixel_to_spare() {
        // Identity camera: the sphere of radius 0.5 covers the disc of radius 25 around
        // the centre of a 100² frame, in bands of 4 rows.
        let frame = FrameUniforms::empty(100, 100);
        let sphere = uv_sphere(0.5, 32, 16);
        let region = model_region(Shape::Mesh(&sphere), &frame, 0).expect("on screen");
        let rects = region.rects();
        let inside = |x: u32, y: u32| {
            rects
                .iter()
                .any(|r| (r.x0..r.x1).contains(&x) && (r.y0..r.y1).contains(&y))
        };
        for (x, y) in (0..100).flat_map(|y| (0..100).map(move |x| (x, y))) {
            let (dx, dy) = (x as f32 + 0.5 - 50.0, y as f32 + 0.5 - 50.0);
            if dx * dx + dy * dy < 25.0 * 25.0 {
                assert!(inside(x, y), "({x}, {y}) of the disc is outside {rects:?}");
            }
        }
        // Its rectangle, 24..76 square, is 2704 pixels; the bands follow the disc
        // (1963 pixels) to within their rows and the pixel to spare (which takes in the
        // band 76..80 under the disc's last row).
        assert_eq!(
            region.bounds(),
            Rect {
                x0: 24,
                y0: 24,
                x1: 76,
                y1: 80
            }
        );
        assert!(area(&rects) < 2400, "{} pixels", area(&rects));
        // Bands do not overlap: no pixel is drawn twice.
        for (k, a) in rects.iter().enumerate() {
            for b in &rects[k + 1..] {
                assert!(a.y1 <= b.y0 || b.y1 <= a.y0, "{a:?} overlaps {b:?}");
            }
        }
        // Grown by 3, it holds every pixel within 3 of the disc, and none farther than
        // that, the pixel to spare and a band's 4 rows (with 2 more for the pixels'
        // centres and the triangles' chords): not the neighbouring bands' whole width.
        let grown = model_region(Shape::Mesh(&sphere), &frame, 3)
            .expect("on screen")
            .rects();
        let within = |x: u32, y: u32, by: f32| {
            let (dx, dy) = (x as f32 + 0.5 - 50.0, y as f32 + 0.5 - 50.0);
            (dx.abs() - by).max(0.0).powi(2) + (dy.abs() - by).max(0.0).powi(2) < 25.0 * 25.0
        };
        for (x, y) in (0..100).flat_map(|y| (0..100).map(move |x| (x, y))) {
            let held = grown
                .iter()
                .any(|r| (r.x0..r.x1).contains(&x) && (r.y0..r.y1).contains(&y));
            if within(x, y, 3.0) {
                assert!(held, "({x}, {y}) within 3 of the disc is outside {grown:?}");
            }
            if held {
                assert!(
                    within(x, y, 3.0 + 1.0 + 4.0 + 2.0),
                    "({x}, {y}) in {grown:?}"
                );
            }
        }
        assert_eq!(
            model_region(Shape::Mesh(&sphere), &frame, 30)
                .expect("on screen")
                .rects(),
            [Rect::whole(&frame)]
        );
        // A vertex behind the camera bounds nothing.
        let mut behind = frame;
        behind.clip_from_view.w_axis.w = -1.0;
        assert_eq!(model_region(Shape::Mesh(&sphere), &behind, 0), None);
    }

    /// Fails unless every pixel of `inner` is in `outer`.
    fn assert_holds(outer: &Region, inner: &Region, what: &str) {
        for r in inner.rects() {
            for (x, y) in (r.y0..r.y1).flat_map(|y| (r.x0..r.x1).map(move |x| (x, y))) {
                let inside = outer
                    .rects()
                    .iter()
                    .any(|b| (b.x0..b.x1).contains(&x) && (b.y0..b.y1).contains(&y));
                assert!(inside, "({x}, {y}) is outside the region of {what}");
            }
        }
    }

    #[test]
    fn a_box_covers_what_it_holds_and_no_more_than_its_square() {
        // The sphere's box, seen head-on: its region holds the sphere's, and is the
        // box's 50² square (24..76 with the pixel to spare), not the whole frame.
        let frame = FrameUniforms::empty(100, 100);
        let sphere = uv_sphere(0.5, 32, 16);
        let held = Shape::Boxes(std::slice::from_ref(&sphere.bounds));
        let boxed = model_region(held, &frame, 0).expect("on screen");
        let mesh = model_region(Shape::Mesh(&sphere), &frame, 0).expect("on screen");
        assert_holds(&boxed, &mesh, "the sphere's box");
        assert_eq!(
            boxed.bounds(),
            Rect {
                x0: 24,
                y0: 24,
                x1: 76,
                y1: 80
            }
        );
        assert!(in_view(held, &frame));
        // Moved out of the frame, neither is in view.
        let mut away = frame;
        away.world_from_model.w_axis.x = 5.0;
        assert!(!in_view(held, &away));
        assert!(!in_view(Shape::Mesh(&sphere), &away));
    }

    #[test]
    fn a_walking_fox_is_culled_by_its_body_parts_not_one_box() {
        // The Fox at Walk 0.4 s seen from the side: the region of the boxes that hold
        // the pose (what a GPU pose is culled by) holds the posed mesh's and stays
        // within 1.35 times its pixels (1.26); one box round the pose took 1.58.
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/Fox.glb");
        let fox = crate::scene::load_model(&path).expect("assets/Fox.glb");
        let motion = fox.motion.as_ref().expect("the Fox moves");
        let walk = motion.clip_named("Walk").expect("Walk");
        let mut posed = fox.clone();
        posed.vertices = motion.pose(Some(walk), 0.4).vertices;
        let mut frame = FrameUniforms::empty(200, 200);
        frame.world_from_model =
            glam::Mat4::from_rotation_y(1.2) * glam::Mat4::from_scale(Vec3::splat(1.0 / 170.0));
        let boxes = motion.reach(&fox.indices).boxes(
            &motion.joint_matrices(Some(walk), 0.4),
            &motion.morph_weights(Some(walk), 0.4),
            motion.recentre(),
        );
        let mesh = model_region(Shape::Mesh(&posed), &frame, 0).expect("on screen");
        let parts = model_region(Shape::Boxes(&boxes), &frame, 0).expect("on screen");
        let pose = [
            Aabb::from_points(posed.vertices.iter().map(|v| Vec3::from_array(v.position)))
                .expect("vertices"),
        ];
        let one = model_region(Shape::Boxes(&pose), &frame, 0).expect("on screen");
        assert_holds(&parts, &mesh, "the posed Fox's parts");
        let (m, p, o) = (mesh.area() as f64, parts.area() as f64, one.area() as f64);
        assert!(
            p <= 1.35 * m,
            "the parts' region is {p} pixels for a mesh of {m}"
        );
        assert!(o > p, "one box ({o}) is no larger than the parts ({p})");
    }
}
