//! Tonal art maps (Praun, Hoppe, Webb and Finkelstein, *Real-Time Hatching*, 2001): a
//! set of hatching images, one per tone and mip level, built on the CPU from a seed, and
//! the threshold texture of Webb et al. (*Fine Tone Control in Hardware Hatching*, 2002)
//! derived from the same strokes. Pure data: no wgpu here; the `tam` node owns its
//! parameters, `tam_hatch` uploads it, and `layers.rs` draws it for a person.

mod atlas;
mod construct;
mod layers;
mod random;
mod stroke;
#[cfg(test)]
mod tests;

pub use atlas::{atlas_columns, Atlas};
pub use construct::{generate, PlacedStroke, TamError, TamParams, TonalArtMap};
pub use stroke::{Stroke, StrokeImage};
