//! One hatching stroke: a straight, tapered pencil line on the tiling square, and its
//! footprint (texel, coverage) in an image of a given side. The geometry is in tile
//! units, so the same stroke is as long relative to the tile on every level, while its
//! width is in texels of the level drawn into: Praun's rule that keeps the stroke's
//! on-screen width constant as the mip levels cross-fade.

/// A stroke in tile units: `[0, 1)²` wraps around, so every image tiles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    /// Centre, tile units.
    pub centre: [f32; 2],
    /// Direction, radians counter-clockwise from the tile's x axis.
    pub angle: f32,
    /// Length, tile units.
    pub length: f32,
}

/// Texels an image's stroke covers: wrapped indices into a row-major `side × side` image,
/// with the coverage in `(0, 1]`.
pub(super) type Footprint = Vec<(u32, f32)>;

impl Stroke {
    /// The texels this stroke covers in an image of `side²` texels at `width` texels
    /// wide, into `out` (cleared first; reused between candidates to spare allocations).
    ///
    /// Coverage is the anti-aliased distance to the centre line, `h(s) + ½ − distance`
    /// clamped to [0, 1], where the half-width `h(s) = width/2 · √(4s(1 − s))` tapers to a
    /// point at both ends like a pencil lifted at the start and end of a stroke.
    pub(super) fn footprint(&self, side: u32, width: f32, out: &mut Footprint) {
        out.clear();
        let n = side as f32;
        let (sin, cos) = self.angle.sin_cos();
        let length = self.length * n;
        let start = [
            self.centre[0] * n - cos * length * 0.5,
            self.centre[1] * n - sin * length * 0.5,
        ];
        let reach = width * 0.5 + 0.5;
        // March along the stroke's dominant axis: across it, a texel centre within
        // `reach` of the line lies within reach / |cos| (≤ reach·√2) of it.
        let x_major = cos.abs() >= sin.abs();
        let (along, across) = if x_major { (cos, sin) } else { (sin, cos) };
        let (a0, c0) = if x_major {
            (start[0], start[1])
        } else {
            (start[1], start[0])
        };
        let a1 = a0 + along * length;
        let slope = across / along;
        let band = reach / along.abs();
        let from = (a0.min(a1) - reach).floor() as i32;
        let to = (a0.max(a1) + reach).ceil() as i32;
        for a in from..=to {
            let line = c0 + (a as f32 + 0.5 - a0) * slope;
            for c in (line - band - 0.5).floor() as i32..=(line + band - 0.5).ceil() as i32 {
                let (x, y) = if x_major { (a, c) } else { (c, a) };
                let p = [x as f32 + 0.5 - start[0], y as f32 + 0.5 - start[1]];
                let s = ((p[0] * cos + p[1] * sin) / length.max(1e-6)).clamp(0.0, 1.0);
                let d = [p[0] - cos * s * length, p[1] - sin * s * length];
                let squared = d[0] * d[0] + d[1] * d[1];
                if squared >= reach * reach {
                    continue;
                }
                let distance = squared.sqrt();
                let half = width * 0.5 * (4.0 * s * (1.0 - s)).sqrt();
                let coverage = (half + 0.5 - distance).clamp(0.0, 1.0);
                if coverage > 0.0 {
                    let index =
                        y.rem_euclid(side as i32) as u32 * side + x.rem_euclid(side as i32) as u32;
                    out.push((index, coverage));
                }
            }
        }
    }
}
