//! Praun et al.'s construction of a tonal art map, and Webb et al.'s threshold texture
//! from the same strokes.
//!
//! Tones are filled from the lightest up and, within a tone, levels from the coarsest
//! down. Each stroke is the best of `candidates` random ones, scored over its level and
//! every finer one by the tone it adds less the ink it lays over ink already there, and
//! is drawn into its level and every finer one; a tone starts as a copy of the lighter
//! tone's images. So the nesting property holds by construction: every stroke of tone t
//! at level l is in every darker tone and every finer level, which is what keeps strokes
//! in place when the tone or the mip level changes under them.

use super::random::SplitMix64;
use std::sync::Arc;

use super::stroke::{Footprint, Stroke, StrokeImage};

/// What shapes a tonal art map; the same value and seed give the same bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct TamParams {
    /// Tone images, lightest first; tone t aims at mean ink (t + 1) / (tones + 1).
    pub tones: u32,
    /// Side of the finest level, texels; a power of two.
    pub size: u32,
    /// Mip levels, each half the side of the next finer one.
    pub levels: u32,
    /// Stroke width, texels, the same on every level.
    pub width: f32,
    /// Stroke length, tile units (a fraction of the tile's side).
    pub length: f32,
    /// Direction of the strokes, degrees counter-clockwise from the tile's x axis.
    pub angle: f32,
    /// Direction of the cross-hatching strokes, degrees.
    pub cross_angle: f32,
    /// First tone whose new strokes cross-hatch (every other stroke takes the cross
    /// direction); `tones` or more: no cross-hatching.
    pub cross_tone: u32,
    /// Random candidates per stroke, the best of which is drawn.
    pub candidates: u32,
    /// Largest random turn of a stroke from its direction, degrees.
    pub jitter: f32,
    /// Seed of the random candidates.
    pub seed: u64,
    /// The stroke drawn: a user's image, or `None` for the built-in tapered line.
    pub stroke: Option<Arc<StrokeImage>>,
}

impl Default for TamParams {
    fn default() -> Self {
        TamParams {
            tones: 6,
            size: 256,
            levels: 4,
            width: 1.5,
            length: 0.3,
            angle: 45.0,
            cross_angle: -45.0,
            cross_tone: 3,
            candidates: 12,
            jitter: 5.0,
            seed: 1,
            stroke: None,
        }
    }
}

/// Parameters no tonal art map can be built from.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TamError {
    /// The finest side is not a power of two (levels halve it exactly).
    #[error("size {0} is not a power of two (levels halve it: 64, 128, 256, ...)")]
    Size(u32),
    /// The coarsest level is too small for a stroke.
    #[error("{levels} levels of a {size}-texel map leave a coarsest level of {coarsest} texels; it must be at least 8 and 4 stroke widths ({width} texels) wide")]
    Levels {
        /// Levels asked for.
        levels: u32,
        /// Finest side.
        size: u32,
        /// The coarsest side those give.
        coarsest: u32,
        /// Stroke width, texels.
        width: f32,
    },
    /// A parameter outside its range.
    #[error("{name} is {value}; expected {expected}")]
    Range {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f32,
        /// What it must be.
        expected: &'static str,
    },
}

impl TamError {
    /// The parameter to blame, by its name in `TamParams` (and in the `tam_hatch` node).
    pub fn parameter(&self) -> &'static str {
        match self {
            TamError::Size(_) => "size",
            TamError::Levels { .. } => "levels",
            TamError::Range { name, .. } => name,
        }
    }
}

impl TamParams {
    /// Every parameter in range, or the first that is not.
    pub fn check(&self) -> Result<(), TamError> {
        let range = |name, value: f32, ok: bool, expected| {
            if ok {
                Ok(())
            } else {
                Err(TamError::Range {
                    name,
                    value,
                    expected,
                })
            }
        };
        range(
            "tones",
            self.tones as f32,
            (1..=16).contains(&self.tones),
            "1 to 16",
        )?;
        range("levels", self.levels as f32, self.levels >= 1, "at least 1")?;
        range(
            "candidates",
            self.candidates as f32,
            (1..=256).contains(&self.candidates),
            "1 to 256",
        )?;
        range(
            "width",
            self.width,
            self.width > 0.0 && self.width.is_finite(),
            "more than 0 texels",
        )?;
        range(
            "length",
            self.length,
            self.length > 0.0 && self.length <= 0.5,
            "in (0, 0.5] of the tile",
        )?;
        for (name, value) in [
            ("angle", self.angle),
            ("cross_angle", self.cross_angle),
            ("jitter", self.jitter),
        ] {
            range(name, value, value.is_finite(), "a finite number of degrees")?;
        }
        if !self.size.is_power_of_two() {
            return Err(TamError::Size(self.size));
        }
        let coarsest = self.size.checked_shr(self.levels - 1).unwrap_or(0);
        if coarsest < 8 || (coarsest as f32) < 4.0 * self.width {
            return Err(TamError::Levels {
                levels: self.levels,
                size: self.size,
                coarsest,
                width: self.width,
            });
        }
        Ok(())
    }
}

/// A stroke of the map and where it entered: it is in every image of tone ≥ `tone` and
/// level ≥ `level`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedStroke {
    /// The stroke.
    pub stroke: Stroke,
    /// The lightest tone it is in.
    pub tone: u32,
    /// The coarsest level it is in.
    pub level: u32,
}

/// A tonal art map: `tones × levels` ink images (0 = paper, 255 = full ink) and one
/// threshold image per level. Level 0 is the coarsest (`size >> (levels − 1)` texels a
/// side), level `levels − 1` the finest (`size`): the order they are built in.
#[derive(Clone, Debug, PartialEq)]
pub struct TonalArtMap {
    tones: u32,
    levels: u32,
    size: u32,
    width: f32,
    stroke: Option<Arc<StrokeImage>>,
    ink: Vec<Vec<u8>>,
    thresholds: Vec<Vec<u8>>,
    strokes: Vec<PlacedStroke>,
}

impl TonalArtMap {
    /// Tone images.
    pub fn tones(&self) -> u32 {
        self.tones
    }

    /// Mip levels.
    pub fn levels(&self) -> u32 {
        self.levels
    }

    /// Side of level `level`, texels.
    pub fn side(&self, level: u32) -> u32 {
        self.size >> (self.levels - 1 - level)
    }

    /// The mean ink tone `tone` aims at, `(tone + 1) / (tones + 1)`: the tones split
    /// [0, 1] evenly with paper (0) and full ink (1) at the ends.
    pub fn target(&self, tone: u32) -> f32 {
        target(tone, self.tones)
    }

    /// The ink of tone `tone` at level `level`, row-major, `side(level)²` bytes.
    pub fn ink(&self, tone: u32, level: u32) -> &[u8] {
        &self.ink[(tone * self.levels + level) as usize]
    }

    /// Webb's threshold image of level `level`: each texel holds the tone (×255) at which
    /// it first inks (coverage ≥ ½), 255 where it never does. The tone is the share of
    /// the level's texels inked once that texel's stroke is drawn, so the share of
    /// texels whose threshold is at most x is x (to within a stroke): a smoothstep
    /// around the thresholds renders every tone between the images, with the images'
    /// strokes, not only the images' own tones.
    pub fn threshold(&self, level: u32) -> &[u8] {
        &self.thresholds[level as usize]
    }

    /// Every stroke, in the order drawn.
    pub fn strokes(&self) -> &[PlacedStroke] {
        &self.strokes
    }

    /// Stroke width, texels on every level.
    pub fn width(&self) -> f32 {
        self.width
    }

    /// The stroke image drawn, where not the built-in stroke.
    pub fn stroke_image(&self) -> Option<&StrokeImage> {
        self.stroke.as_deref()
    }
}

fn target(tone: u32, tones: u32) -> f32 {
    (tone + 1) as f32 / (tones + 1) as f32
}

/// A value in [0, 1] as a byte, rounded.
pub(super) fn quantized(value: f32) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Builds the tonal art map `params` describe.
pub fn generate(params: &TamParams) -> Result<TonalArtMap, TamError> {
    params.check()?;
    let mut builder = Builder::new(params);
    for tone in 0..params.tones {
        builder.start_tone(tone);
        for level in 0..params.levels {
            builder.fill(tone, level);
        }
    }
    Ok(builder.finish())
}

/// The map while it is drawn: ink in `f32` for the current tone's levels.
struct Builder<'a> {
    params: &'a TamParams,
    /// The finished tones' images, as bytes, `[tone][level]`.
    done: Vec<Vec<Vec<u8>>>,
    /// The current tone's ink per level, and its sum.
    ink: Vec<Vec<f32>>,
    sums: Vec<f64>,
    /// Texels of each level inked (coverage ≥ ½) so far, and those the stroke being
    /// drawn inks first.
    inked: Vec<usize>,
    first_inked: Vec<u32>,
    thresholds: Vec<Vec<u8>>,
    strokes: Vec<PlacedStroke>,
    random: SplitMix64,
    /// The candidate's footprints per level, and the best one's.
    candidate: Vec<Footprint>,
    best: Vec<Footprint>,
}

impl<'a> Builder<'a> {
    fn new(params: &'a TamParams) -> Self {
        let levels = params.levels as usize;
        let sides: Vec<usize> = (0..params.levels)
            .map(|l| (params.size >> (params.levels - 1 - l)) as usize)
            .collect();
        Builder {
            params,
            done: Vec::new(),
            ink: sides.iter().map(|s| vec![0.0; s * s]).collect(),
            sums: vec![0.0; levels],
            inked: vec![0; levels],
            first_inked: Vec::new(),
            thresholds: sides.iter().map(|s| vec![255; s * s]).collect(),
            strokes: Vec::new(),
            random: SplitMix64::new(params.seed),
            candidate: vec![Vec::new(); levels],
            best: vec![Vec::new(); levels],
        }
    }

    fn side(&self, level: u32) -> u32 {
        self.params.size >> (self.params.levels - 1 - level)
    }

    fn area(&self, level: u32) -> f64 {
        let side = self.side(level) as f64;
        side * side
    }

    /// Keeps the lighter tone's images (the current ink) as finished; the new tone
    /// starts from them.
    fn start_tone(&mut self, tone: u32) {
        if tone > 0 {
            self.done.push(
                self.ink
                    .iter()
                    .map(|level| level.iter().map(|&c| quantized(c)).collect())
                    .collect(),
            );
        }
    }

    /// Adds strokes to `level` of `tone` (and every finer level) until its mean ink is as
    /// near its target as a stroke can bring it: a stroke that would overshoot by more
    /// than it falls short is not drawn.
    fn fill(&mut self, tone: u32, level: u32) {
        let goal = target(tone, self.params.tones) as f64;
        // Each drawn stroke adds at least one texel's worth of ink in practice; the bound
        // only ends the loop where a level is saturated.
        let most = self.area(level) as usize;
        for _ in 0..most {
            let mean = self.sums[level as usize] / self.area(level);
            let (stroke, gain) = self.best_candidate(tone, level);
            if gain <= 0.0 || mean + gain - goal > goal - mean {
                break;
            }
            self.draw(tone, level, stroke);
        }
    }

    /// The best of the random candidates, by the tone it adds less the ink it lays over
    /// ink, each level weighed by its area (so every level counts in tone), and the tone
    /// it adds to `level` itself. Its footprints are left in `best`.
    fn best_candidate(&mut self, tone: u32, level: u32) -> (Stroke, f64) {
        let mut best = (f64::NEG_INFINITY, None, 0.0);
        for _ in 0..self.params.candidates {
            let stroke = self.random_stroke(tone);
            let mut score = 0.0;
            let mut gain_here = 0.0;
            for l in level..self.params.levels {
                let side = self.side(l);
                let footprint = &mut self.candidate[l as usize];
                stroke.footprint(
                    side,
                    self.params.width,
                    self.params.stroke.as_deref(),
                    footprint,
                );
                let ink = &self.ink[l as usize];
                let (mut gain, mut overlap) = (0.0f64, 0.0f64);
                for &(index, coverage) in footprint.iter() {
                    let old = ink[index as usize];
                    gain += (coverage - old).max(0.0) as f64;
                    overlap += coverage.min(old) as f64;
                }
                let area = self.area(l);
                score += (gain - overlap) / area;
                if l == level {
                    gain_here = gain / area;
                }
            }
            if score > best.0 {
                best = (score, Some(stroke), gain_here);
                for l in level as usize..self.params.levels as usize {
                    std::mem::swap(&mut self.best[l], &mut self.candidate[l]);
                }
            }
        }
        let stroke = best.1.expect("candidates is at least 1 (TamParams::check)");
        (stroke, best.2)
    }

    /// A random candidate. From `cross_tone` on, strokes alternate between the two
    /// directions, all candidates of a stroke sharing one: were the direction drawn per
    /// candidate, the parallel ones would win (they fit between strokes with less
    /// overlap) and the cross-hatching would hardly show.
    fn random_stroke(&mut self, tone: u32) -> Stroke {
        let p = self.params;
        let cross = tone >= p.cross_tone && self.strokes.len() % 2 == 1;
        let direction = if cross { p.cross_angle } else { p.angle };
        let centre = [self.random.unit(), self.random.unit()];
        let angle = (direction + p.jitter * self.random.signed()).to_radians();
        Stroke {
            centre,
            angle,
            length: p.length,
        }
    }

    /// Draws the best candidate into `level` and every finer level of the current tone,
    /// ink combining by maximum (a pencil darkens a texel at most to its own coverage).
    /// Texels it inks for the first time (coverage ≥ ½) take as their threshold the
    /// share of the level's texels inked once it is drawn.
    fn draw(&mut self, tone: u32, level: u32, stroke: Stroke) {
        for l in level..self.params.levels {
            let area = self.area(l);
            let (ink, sum, inked) = (
                &mut self.ink[l as usize],
                &mut self.sums[l as usize],
                &mut self.inked[l as usize],
            );
            let first = self.first_inked.len();
            for &(index, coverage) in &self.best[l as usize] {
                let old = &mut ink[index as usize];
                if coverage > *old {
                    *sum += (coverage - *old) as f64;
                    if *old < 0.5 && coverage >= 0.5 {
                        self.first_inked.push(index);
                    }
                    *old = coverage;
                }
            }
            *inked += self.first_inked.len() - first;
            let share = quantized((*inked as f64 / area) as f32);
            for index in self.first_inked.drain(first..) {
                self.thresholds[l as usize][index as usize] = share;
            }
        }
        self.strokes.push(PlacedStroke {
            stroke,
            tone,
            level,
        });
    }

    fn finish(mut self) -> TonalArtMap {
        let p = self.params;
        self.start_tone(p.tones);
        TonalArtMap {
            tones: p.tones,
            levels: p.levels,
            size: p.size,
            width: p.width,
            stroke: p.stroke.clone(),
            ink: self.done.into_iter().flatten().collect(),
            thresholds: self.thresholds,
            strokes: self.strokes,
        }
    }
}
