//! A tonal art map laid out as one 2-D texture, for a shader that reads it with
//! `textureLoad` (every backend, GL's too, binds such a texture): one block per tone
//! and one for the thresholds, each `size` wide and `2 · size` tall with its levels
//! stacked finest first (level m, `size / 2^m` a side, at y = `2 · size · (1 − 2^−m)`),
//! blocks in a grid as square as it can be so the texture stays within the device's
//! largest side.

use super::TonalArtMap;

/// The atlas: `width × height` bytes, row-major, blocks `columns` to a row.
#[derive(Clone, Debug, PartialEq)]
pub struct Atlas {
    /// Texels a row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Blocks a row of blocks.
    pub columns: u32,
    /// The texels, one byte each (ink or threshold, 255 = 1).
    pub bytes: Vec<u8>,
}

/// Blocks a row of the atlas of a map of `tones` tones: the grid whose larger side is
/// the smallest (blocks are twice as tall as wide, so the size does not matter).
pub fn atlas_columns(tones: u32) -> u32 {
    let blocks = tones + 1;
    (1..=blocks)
        .min_by_key(|&c| c.max(blocks.div_ceil(c) * 2))
        .expect("at least one block")
}

impl TonalArtMap {
    /// The map as an [`Atlas`]: blocks `0..tones` the tones, block `tones` the
    /// thresholds.
    pub fn atlas(&self) -> Atlas {
        let size = self.side(self.levels() - 1);
        let blocks = self.tones() + 1;
        let columns = atlas_columns(self.tones());
        let (width, height) = (columns * size, blocks.div_ceil(columns) * 2 * size);
        let mut bytes = vec![0u8; (width * height) as usize];
        for block in 0..blocks {
            let origin = ((block % columns) * size, (block / columns) * 2 * size);
            let mut y = origin.1;
            for m in 0..self.levels() {
                let level = self.levels() - 1 - m;
                let side = self.side(level);
                let image = if block < self.tones() {
                    self.ink(block, level)
                } else {
                    self.threshold(level)
                };
                for (row, texels) in image.chunks_exact(side as usize).enumerate() {
                    let start = ((y + row as u32) * width + origin.0) as usize;
                    bytes[start..start + side as usize].copy_from_slice(texels);
                }
                y += side;
            }
        }
        Atlas {
            width,
            height,
            columns,
            bytes,
        }
    }
}
