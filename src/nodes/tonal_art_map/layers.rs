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
        let texels: &mut [u8] = &mut drawn;
        for tone in 0..self.tones() {
            let mut top = 0;
            for level in (0..self.levels()).rev() {
                let side = self.side(level) as usize;
                let left = (tone * (finest + GAP)) as usize;
                for (y, inks) in self.ink(tone, level).chunks_exact(side).enumerate() {
                    let start = (top + y) * width as usize + left;
                    for (texel, ink) in texels[start..start + side].iter_mut().zip(inks) {
                        *texel = 255 - ink;
                    }
                }
                top += side + GAP as usize;
            }
        }
        drawn
    }
}
