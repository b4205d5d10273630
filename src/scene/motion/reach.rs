//! Where a pose can reach, without posing a vertex: boxes that hold every triangle of
//! a pose, from the pose's palette and morph weights alone.
//!
//! Why: a pose skinned on the GPU (`runtime/skinning.rs`) never comes back to the
//! CPU, yet the frame's culling (the model's screen region, whether it is in view)
//! must hold what the GPU draws. Linear blend skinning places a vertex at
//! `Σ wᵢ · Mᵢ · p` with weights that are positive and sum to 1: a convex combination of
//! the points `Mᵢ · p`. A triangle's points are convex combinations of its corners, so
//! the whole triangle lies in the hull of `Mᵢ · B` over the palette entries `i` any of
//! its corners follows, where `B` holds its corners' mesh-space positions. Triangles
//! that follow the same entries form a group with one box `B` (a body part: a leg's
//! lower bone and the knee between it and the upper one), and the pose is held by the
//! boxes of `Mᵢ · B` for every group: a union that follows the limbs, where one box
//! round the whole pose took in twice the pixels of a walking Fox (the outline passes
//! are cut to it). A morphed position `p + Σ wₖ · Δₖ` lies within `Σ |wₖ| · |Δₖ|max` of
//! `p`, so each `B` is grown by that for the pose's weights. A pose costs eight
//! corners per entry of a group, not a pass over the vertices.

use std::collections::BTreeMap;

use glam::{Mat4, Vec3};

use super::pose::Bindings;
use crate::scene::model::Aabb;

/// The most groups kept: a model whose triangles follow more distinct sets of palette
/// entries is held by one group of them all (one box round the pose).
const MAX_GROUPS: usize = 4096;

/// Triangles that follow the same palette entries, and the box of their corners.
#[derive(Clone, Debug)]
struct Group {
    /// The palette entries, sorted; empty for corners that follow none (drawn
    /// unmoved but recentred).
    entries: Vec<u32>,
    /// Mesh-space box of the corners.
    local: Aabb,
}

/// The model's groups and each morph weight's largest displacement, found once per
/// model.
#[derive(Clone, Debug, Default)]
pub struct Reach {
    groups: Vec<Group>,
    /// Per morph weight index, the longest position displacement it scales.
    morph_lengths: Vec<f32>,
}

impl Reach {
    /// The reach of the triangles `indices` (three a triangle, into `bindings`' vertices)
    /// over `weight_len` morph weights.
    pub fn of(bindings: &Bindings, indices: &[u32], weight_len: usize) -> Reach {
        let mut by_entries: BTreeMap<Vec<u32>, Aabb> = BTreeMap::new();
        for triangle in indices.chunks_exact(3) {
            let corners: Vec<usize> = triangle
                .iter()
                .map(|&v| v as usize)
                .filter(|&v| v < bindings.len())
                .collect();
            let mut entries: Vec<u32> = corners
                .iter()
                .flat_map(|&v| bindings.influences(v).iter().map(|i| i.matrix))
                .collect();
            entries.sort_unstable();
            entries.dedup();
            // A corner that follows nothing is placed by the recentring alone.
            if corners.iter().any(|&v| bindings.influences(v).is_empty()) {
                entries.push(u32::MAX);
            }
            let Some(local) =
                Aabb::from_points(corners.iter().map(|&v| bindings.local_position(v)))
            else {
                continue;
            };
            by_entries
                .entry(entries)
                .and_modify(|b| *b = b.union(&local))
                .or_insert(local);
        }
        let mut groups: Vec<Group> = by_entries
            .into_iter()
            .map(|(entries, local)| Group { entries, local })
            .collect();
        if groups.len() > MAX_GROUPS {
            let mut all = groups
                .iter()
                .flat_map(|g| g.entries.clone())
                .collect::<Vec<_>>();
            all.sort_unstable();
            all.dedup();
            let local = groups
                .iter()
                .map(|g| g.local)
                .reduce(|a, b| a.union(&b))
                .expect("more than MAX_GROUPS groups");
            groups = vec![Group {
                entries: all,
                local,
            }];
        }
        let mut morph_lengths = vec![0.0f32; weight_len];
        for v in 0..bindings.len() {
            for d in bindings.morph_deltas(v) {
                if let Some(length) = morph_lengths.get_mut(d.weight as usize) {
                    *length = length.max(d.position.length());
                }
            }
        }
        Reach {
            groups,
            morph_lengths,
        }
    }

    /// Boxes whose union holds every triangle of the pose whose palette is `palette`
    /// (the matrices [`super::Motion::joint_matrices`] gives, recentring included:
    /// `recentre` places the corners that follow nothing) and morph weights `weights`:
    /// one a group. Each is grown by a thousandth of the pose's size for the `f32`
    /// rounding of whoever poses the vertices.
    pub fn boxes(&self, palette: &[Mat4], weights: &[f32], recentre: Mat4) -> Vec<Aabb> {
        let morph: f32 = self
            .morph_lengths
            .iter()
            .zip(weights)
            .map(|(length, w)| length * w.abs())
            .sum();
        let matrix = |e: u32| match e {
            u32::MAX => Some(recentre),
            e => palette.get(e as usize).copied(),
        };
        let boxes: Vec<Aabb> = self
            .groups
            .iter()
            .filter_map(|g| {
                let local = Aabb::new(
                    g.local.min - Vec3::splat(morph),
                    g.local.max + Vec3::splat(morph),
                );
                let corners = local.corners();
                Aabb::from_points(
                    g.entries
                        .iter()
                        .filter_map(|&e| matrix(e))
                        .flat_map(|m| corners.map(|c| m.transform_point3(c))),
                )
            })
            .collect();
        let Some(all) = boxes.iter().copied().reduce(|a, b| a.union(&b)) else {
            return boxes;
        };
        let slack = Vec3::splat(all.size().max_element() * 1e-3);
        boxes
            .into_iter()
            .map(|b| Aabb::new(b.min - slack, b.max + slack))
            .collect()
    }
}
