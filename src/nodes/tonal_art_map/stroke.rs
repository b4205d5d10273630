//! One hatching stroke: a straight, tapered pencil line on the tiling square, and its
//! footprint (texel, coverage) in an image of a given side. The geometry is in tile
//! units, so the same stroke is as long relative to the tile on every level, while its
//! width is in texels of the level drawn into: Praun's rule that keeps the stroke's
//! on-screen width constant as the mip levels cross-fade. A user's stroke image
//! ([`StrokeImage`]) replaces the built-in tapered line: stretched along the stroke's
//! length and across its width.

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

/// A stroke drawn from an image (Praun et al. scan theirs): its darkness, 0 = paper,
/// 1 = full ink, row-major, x along the stroke (its start at the left), y across it.
#[derive(Clone, PartialEq)]
pub struct StrokeImage {
    width: u32,
    height: u32,
    darkness: Vec<f32>,
    /// FNV-1a over the darkness: what a map made from it is kept by.
    hash: u64,
}

impl std::fmt::Debug for StrokeImage {
    /// Its size and hash, not its pixels: a map is kept by its parameters' debug text.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "StrokeImage({}×{} #{:016x})",
            self.width, self.height, self.hash
        )
    }
}

impl StrokeImage {
    /// A stroke image of `width × height` darkness values in [0, 1]; `Err` says why
    /// none can be drawn (no pixels, no ink).
    pub fn new(width: u32, height: u32, darkness: Vec<f32>) -> Result<StrokeImage, String> {
        if width == 0 || height == 0 || darkness.len() != width as usize * height as usize {
            return Err(format!("a {width}×{height} image has no pixels to draw"));
        }
        if darkness.iter().all(|&d| d <= 0.0) {
            return Err(format!(
                "the {width}×{height} image has no ink: every pixel is white or transparent (a stroke is dark on white or on transparency)"
            ));
        }
        let hash = darkness.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, d| {
            (h ^ u64::from(d.to_bits())).wrapping_mul(0x0100_0000_01b3)
        });
        Ok(StrokeImage {
            width,
            height,
            darkness,
            hash,
        })
    }

    /// The darkness at (`s` along, `t` across), both in [0, 1] over the image, bilinear
    /// between pixel centres; 0 outside.
    fn at(&self, s: f32, t: f32) -> f32 {
        if !(0.0..=1.0).contains(&s) || !(0.0..=1.0).contains(&t) {
            return 0.0;
        }
        let (w, h) = (self.width as f32, self.height as f32);
        let x = (s * w - 0.5).clamp(0.0, w - 1.0);
        let y = (t * h - 0.5).clamp(0.0, h - 1.0);
        let (x0, y0) = (x.floor() as u32, y.floor() as u32);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let d = |x: u32, y: u32| self.darkness[y as usize * self.width as usize + x as usize];
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let top = d(x0, y0) + (d(x1, y0) - d(x0, y0)) * fx;
        let bottom = d(x0, y1) + (d(x1, y1) - d(x0, y1)) * fx;
        top + (bottom - top) * fy
    }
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
    /// point at both ends like a pencil lifted at the start and end of a stroke; with an
    /// `image`, the image's darkness over the stroke's length and `width`.
    pub(super) fn footprint(
        &self,
        side: u32,
        width: f32,
        image: Option<&StrokeImage>,
        out: &mut Footprint,
    ) {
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
                let along = (p[0] * cos + p[1] * sin) / length.max(1e-6);
                let s = along.clamp(0.0, 1.0);
                let d = [p[0] - cos * s * length, p[1] - sin * s * length];
                let squared = d[0] * d[0] + d[1] * d[1];
                if squared >= reach * reach {
                    continue;
                }
                let distance = squared.sqrt();
                let half = width * 0.5 * (4.0 * s * (1.0 - s)).sqrt();
                let coverage = match image {
                    None => (half + 0.5 - distance).clamp(0.0, 1.0),
                    Some(image) => image.at(along, (p[1] * cos - p[0] * sin) / width + 0.5),
                };
                if coverage > 0.0 {
                    let index =
                        y.rem_euclid(side as i32) as u32 * side + x.rem_euclid(side as i32) as u32;
                    out.push((index, coverage));
                }
            }
        }
    }
}
