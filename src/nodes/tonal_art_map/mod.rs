//! Tonal art maps (Praun, Hoppe, Webb and Finkelstein, *Real-Time Hatching*, 2001): a
//! set of hatching images, one per tone and mip level, built on the CPU from a seed, and
//! the threshold texture of Webb et al. (*Fine Tone Control in Hardware Hatching*, 2002)
//! derived from the same strokes. Pure data: no wgpu here; the `tam_hatch` node uploads it.

mod atlas;
mod construct;
mod random;
mod stroke;
#[cfg(test)]
mod tests;

pub use atlas::{atlas_columns, Atlas};
pub use construct::{generate, PlacedStroke, TamError, TamParams, TonalArtMap};
pub use stroke::{Stroke, StrokeImage};
