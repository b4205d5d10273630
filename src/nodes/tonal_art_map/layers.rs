//! A tonal art map's layers as one picture a person reads: tones lightest to darkest
//! from left to right, mip levels finest at the top, each at its own size, ink dark on
//! white, 8 texels apart. The README's `docs/images/tam_layers.png` (drawn by
//! `tests/tam.rs`) and the editor's thumbnail and preview of a `tam` node are this.

use super::TonalArtMap;

/// Texels of white between two layers.
const GAP: u32 = 8;

impl TonalArtMap {
    /// The layers picture (see the module doc): `tones × (finest side + 8) − 8` wide.
    pub fn layers_image(&self) -> image::GrayImage {
        let finest = self.side(self.levels() - 1);
        let width = self.tones() * (finest + GAP) - GAP;
        let height = (0..self.levels()).map(|l| self.side(l) + GAP).sum::<u32>() - GAP;
        let mut drawn = image::GrayImage::from_pixel(width, height, image::Luma([255]));
        for tone in 0..self.tones() {
            let mut top = 0;
            for level in (0..self.levels()).rev() {
                let side = self.side(level);
                for (i, ink) in self.ink(tone, level).iter().enumerate() {
                    let (x, y) = (i as u32 % side, i as u32 / side);
                    drawn.put_pixel(tone * (finest + GAP) + x, top + y, image::Luma([255 - ink]));
                }
                top += side + GAP;
            }
        }
        drawn
    }
}
