//! Where a pose can reach, without posing a vertex: a box that holds every vertex of
//! a pose, from the pose's palette and morph weights alone.
//!
//! Why: a pose skinned on the GPU (`runtime/skinning.rs`) never comes back to the
//! CPU, yet the frame's culling (the model's screen region, whether it is in view)
//! must hold what the GPU draws. Linear blend skinning places a vertex at
//! `Σ wᵢ · Mᵢ · p` with weights that are positive and sum to 1: a convex combination of
//! the points `Mᵢ · p`, so it lies in the box of the union of the boxes `Mᵢ · Bᵢ`, where
//! `Bᵢ` holds the mesh-space positions of every vertex that palette entry `i`
//! influences. A morphed position `p + Σ wₖ · Δₖ` lies within `Σ |wₖ| · |Δₖ|max` of
//! `p`, so each `Bᵢ` is grown by that for the pose's weights. One pose costs eight
//! corners a palette entry (the Fox: 24 entries), not a pass over the vertices.

use glam::{Mat4, Vec3};

use super::pose::Bindings;
use crate::scene::model::Aabb;

/// Each palette entry's mesh-space box and each morph weight's largest displacement,
/// found once per model.
#[derive(Clone, Debug, Default)]
pub struct Reach {
    /// `None` for a palette entry no vertex follows.
    boxes: Vec<Option<Aabb>>,
    /// Per morph weight index, the longest position displacement it scales.
    morph_lengths: Vec<f32>,
    /// The box of the vertices with no influence (drawn unmoved but recentred).
    unbound: Option<Aabb>,
}

impl Reach {
    /// The reach of `bindings`' vertices over a palette of `palette_len` entries and
    /// `weight_len` morph weights.
    pub fn of(bindings: &Bindings, palette_len: usize, weight_len: usize) -> Reach {
        let mut reach = Reach {
            boxes: vec![None; palette_len],
            morph_lengths: vec![0.0; weight_len],
            unbound: None,
        };
        let add = |slot: &mut Option<Aabb>, p: Vec3| {
            *slot = Some(slot.map_or(Aabb::new(p, p), |b| b.union(&Aabb::new(p, p))));
        };
        for v in 0..bindings.len() {
            let p = bindings.local_position(v);
            let influences = bindings.influences(v);
            if influences.is_empty() {
                add(&mut reach.unbound, p);
            }
            for i in influences {
                if let Some(slot) = reach.boxes.get_mut(i.matrix as usize) {
                    add(slot, p);
                }
            }
            for d in bindings.morph_deltas(v) {
                if let Some(length) = reach.morph_lengths.get_mut(d.weight as usize) {
                    *length = length.max(d.position.length());
                }
            }
        }
        reach
    }

    /// A box holding every vertex of the pose whose palette is `palette` (the matrices
    /// [`super::Motion::joint_matrices`] gives, recentring included: `recentre` places
    /// the vertices with no influence) and morph weights `weights`. Grown by a
    /// thousandth of its size for the `f32` rounding of whoever poses the vertices.
    /// `None` when no vertex is bound to anything.
    pub fn bounds(&self, palette: &[Mat4], weights: &[f32], recentre: Mat4) -> Option<Aabb> {
        let morph: f32 = self
            .morph_lengths
            .iter()
            .zip(weights)
            .map(|(length, w)| length * w.abs())
            .sum();
        let grown = |b: &Aabb| Aabb::new(b.min - Vec3::splat(morph), b.max + Vec3::splat(morph));
        let placed = self
            .boxes
            .iter()
            .zip(palette)
            .filter_map(|(b, m)| b.as_ref().map(|b| (grown(b), *m)))
            .chain(self.unbound.as_ref().map(|b| (grown(b), recentre)))
            .filter_map(|(b, m)| Aabb::from_points(b.corners().map(|c| m.transform_point3(c))));
        let all = placed.reduce(|a, b| a.union(&b))?;
        let slack = Vec3::splat(all.size().max_element() * 1e-3);
        Some(Aabb::new(all.min - slack, all.max + slack))
    }
}
