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
//! that follow the same entries and lie in the same cell of a grid over the mesh form a
//! group with one box `B` (a part of a limb), and the pose is held by the boxes of
//! `Mᵢ · B` for every group: a union that follows the body, where one box round the
//! whole pose took in twice the pixels of a walking Fox (the outline passes are cut to
//! it). A morphed position `p + Σ wₖ · Δₖ` lies within `Σ |wₖ| · |Δₖ|max` of
//! `p`, so each `B` is grown by that for the pose's weights. A pose costs eight
//! corners per entry of a group, not a pass over the vertices.

use std::collections::BTreeMap;

use glam::{Mat4, Vec3};

use super::pose::Bindings;
use crate::scene::model::Aabb;

/// The most groups kept: past it the grid is coarsened, and a model whose triangles
/// follow more distinct sets of palette entries than this is held by one group of them
/// all (one box round the pose).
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
        // Each triangle: the entries its corners follow and its corners' box.
        let triangles: Vec<(Vec<u32>, Aabb)> = indices
            .chunks_exact(3)
            .filter_map(|triangle| {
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
                let local = Aabb::from_points(corners.iter().map(|&v| bindings.local_position(v)))?;
                Some((entries, local))
            })
            .collect();
        // Finest grid first: a group is also split by where its triangles lie in the
        // mesh (cells of an eighth of the model), so a bone that carries a whole body
        // gives a box per part of it, not one round it.
        let groups = [8u32, 4, 2, 1]
            .into_iter()
            .map(|cells| grouped(&triangles, cells))
            .find(|g| g.len() <= MAX_GROUPS)
            .unwrap_or_else(|| vec![one_group(&triangles)]);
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

/// `triangles` grouped by the entries they follow and the cell of a `cells`³ grid over
/// their box that their centre lies in.
fn grouped(triangles: &[(Vec<u32>, Aabb)], cells: u32) -> Vec<Group> {
    let Some(all) = triangles.iter().map(|(_, b)| *b).reduce(|a, b| a.union(&b)) else {
        return Vec::new();
    };
    let cell = (all.size() / cells as f32).max(Vec3::splat(f32::MIN_POSITIVE));
    let mut by_key: BTreeMap<(Vec<u32>, [u32; 3]), Aabb> = BTreeMap::new();
    for (entries, local) in triangles {
        let centre = (local.min + local.max) * 0.5;
        let at = ((centre - all.min) / cell)
            .floor()
            .clamp(Vec3::ZERO, Vec3::splat(cells as f32 - 1.0))
            .to_array()
            .map(|c| c as u32);
        by_key
            .entry((entries.clone(), at))
            .and_modify(|b| *b = b.union(local))
            .or_insert(*local);
    }
    by_key
        .into_iter()
        .map(|((entries, _), local)| Group { entries, local })
        .collect()
}

/// One group of every triangle: the box round the whole pose.
fn one_group(triangles: &[(Vec<u32>, Aabb)]) -> Group {
    let mut entries: Vec<u32> = triangles.iter().flat_map(|(e, _)| e.clone()).collect();
    entries.sort_unstable();
    entries.dedup();
    let local = triangles
        .iter()
        .map(|(_, b)| *b)
        .reduce(|a, b| a.union(&b))
        .unwrap_or(Aabb::new(Vec3::ZERO, Vec3::ZERO));
    Group { entries, local }
}
