//! Mesh repair: dropping degenerate triangles and computing smooth vertex normals.
//!
//! Used by the assembly step ([`crate::scene::builder::ModelBuilder::build`]) on
//! every model, so no loader needs its own version. Everything is computed in
//! `f64` on world-space positions (before recentring) and never produces NaN.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

/// The normal given to a vertex none of whose triangles has an area (it is only
/// used by dropped triangles, or by none at all).
pub const FALLBACK_NORMAL: Vec3 = Vec3::Z;

/// A triangle whose doubled area `|(b-a)×(c-a)|` is below this fraction of its
/// longest edge squared counts as degenerate: at that point its corners cannot be
/// told apart in `f32`, so its normal would be noise.
pub const DEGENERATE_RELATIVE_AREA: f64 = 1e-14;

/// True when `n` can be used as a shading normal as it is (after normalizing):
/// finite and not (nearly) zero length.
pub fn is_usable_normal(n: Vec3) -> bool {
    n.is_finite() && n.length_squared() > 1e-12
}

/// Whether the triangle `a b c` has no usable area (zero, relative to its size, or
/// not computable).
pub fn is_degenerate(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let cross = (b - a).cross(c - a);
    let area2 = cross.length_squared();
    let longest = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    if !area2.is_finite() || !longest.is_finite() {
        return true;
    }
    // Compare squared quantities: |cross|² <= k² · longest⁴.
    area2 <= DEGENERATE_RELATIVE_AREA * DEGENERATE_RELATIVE_AREA * longest * longest || area2 == 0.0
}

/// Whether the index triple `tri` cannot be drawn meaningfully: it repeats an
/// index, refers to a missing vertex, or has no area ([`is_degenerate`]).
pub fn is_degenerate_triangle(positions: &[DVec3], tri: [u32; 3]) -> bool {
    let [i0, i1, i2] = tri;
    if i0 == i1 || i1 == i2 || i0 == i2 {
        return true;
    }
    match (
        positions.get(i0 as usize),
        positions.get(i1 as usize),
        positions.get(i2 as usize),
    ) {
        (Some(&a), Some(&b), Some(&c)) => is_degenerate(a, b, c),
        _ => true,
    }
}

/// Removes triangles (index triples) that repeat an index, refer to a missing
/// vertex, or have no area; returns how many were removed. A trailing partial
/// triangle (fewer than 3 indices) is removed too and counted as one.
pub fn drop_degenerate_triangles(positions: &[DVec3], indices: &mut Vec<u32>) -> usize {
    let mut dropped = 0;
    let mut kept = Vec::with_capacity(indices.len());
    let mut chunks = indices.chunks_exact(3);
    for tri in &mut chunks {
        if is_degenerate_triangle(positions, [tri[0], tri[1], tri[2]]) {
            dropped += 1;
        } else {
            kept.extend_from_slice(tri);
        }
    }
    if !chunks.remainder().is_empty() {
        dropped += 1;
    }
    *indices = kept;
    dropped
}

/// A hashable key for "the same position": the exact bit pattern, with -0.0 read
/// as 0.0.
fn position_key(p: DVec3) -> [u64; 3] {
    let bits = |v: f64| if v == 0.0 { 0u64 } else { v.to_bits() };
    [bits(p.x), bits(p.y), bits(p.z)]
}

/// Smooth, area-weighted vertex normals for a triangle list.
///
/// Vertices with bit-identical positions are welded first, so a mesh stored as
/// separate triangles (non-indexed glTF such as the Fox) or split at UV seams (OBJ
/// with `vt`) still gets smooth normals instead of faceted ones or seams. Each
/// triangle adds its unnormalized face normal `(b-a)×(c-a)` (length = twice its
/// area) to its corners. Degenerate triangles add nothing; a vertex with no area
/// around it gets [`FALLBACK_NORMAL`]. The result is unit length and finite for
/// every vertex. Indices out of range are ignored.
pub fn smooth_normals(positions: &[DVec3], indices: &[u32]) -> Vec<Vec3> {
    // Weld: map each vertex to a representative slot.
    let mut slot_of_key: HashMap<[u64; 3], usize> = HashMap::with_capacity(positions.len());
    let slot: Vec<usize> = positions
        .iter()
        .map(|&p| {
            let next = slot_of_key.len();
            *slot_of_key.entry(position_key(p)).or_insert(next)
        })
        .collect();
    let mut sums = vec![DVec3::ZERO; slot_of_key.len()];
    for tri in indices.chunks_exact(3) {
        let idx = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        if idx.iter().any(|&i| i >= positions.len()) {
            continue;
        }
        let (a, b, c) = (positions[idx[0]], positions[idx[1]], positions[idx[2]]);
        if is_degenerate(a, b, c) {
            continue;
        }
        let face = (b - a).cross(c - a);
        if !face.is_finite() {
            continue;
        }
        for &i in &idx {
            sums[slot[i]] += face;
        }
    }
    slot.iter()
        .map(|&s| {
            let n = sums[s];
            let len = n.length();
            if len.is_finite() && len > 0.0 {
                let unit = (n / len).as_vec3();
                if is_usable_normal(unit) {
                    return unit.normalize();
                }
            }
            FALLBACK_NORMAL
        })
        .collect()
}

/// Makes every normal in `normals` usable: normalizes the good ones and replaces
/// missing (zero), too short or non-finite ones by the smooth normal of
/// [`smooth_normals`]. Returns how many were replaced. `normals` shorter than
/// `positions` is extended (those count as replaced).
pub fn repair_normals(positions: &[DVec3], indices: &[u32], normals: &mut Vec<Vec3>) -> usize {
    normals.resize(positions.len(), Vec3::ZERO);
    normals.truncate(positions.len());
    let bad = normals.iter().filter(|&&n| !is_usable_normal(n)).count();
    if bad > 0 {
        let smooth = smooth_normals(positions, indices);
        for (n, s) in normals.iter_mut().zip(smooth) {
            if !is_usable_normal(*n) {
                *n = s;
            }
        }
    }
    for n in normals.iter_mut() {
        *n = n.normalize_or(FALLBACK_NORMAL);
    }
    bad
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_index_and_collinear_triangles_are_dropped() {
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
        ];
        let mut idx = vec![0, 1, 2, 0, 0, 1, 0, 1, 3, 0, 1];
        let dropped = drop_degenerate_triangles(&p, &mut idx);
        assert_eq!(dropped, 3); // repeated, collinear, trailing partial
        assert_eq!(idx, vec![0, 1, 2]);
    }

    #[test]
    fn degenerate_test_is_scale_independent() {
        for s in [1e-6, 1.0, 1e6] {
            let a = DVec3::ZERO;
            let b = DVec3::new(s, 0.0, 0.0);
            let c = DVec3::new(0.0, s, 0.0);
            assert!(!is_degenerate(a, b, c), "scale {s}");
            assert!(is_degenerate(a, b, b * 0.5), "scale {s}");
        }
    }

    #[test]
    fn welded_non_indexed_quad_gets_one_smooth_normal_per_position() {
        // Two triangles of a folded quad stored without sharing: the shared edge's
        // corners must get the same (averaged) normal.
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let n = smooth_normals(&p, &[0, 1, 2, 3, 4, 5]);
        assert_eq!(n[1], n[3]);
        assert_eq!(n[2], n[5]);
        assert!(n[0].abs_diff_eq(Vec3::Z, 1e-6));
        for v in n {
            assert!((v.length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn vertex_only_in_degenerate_triangles_gets_fallback_normal() {
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(5.0, 5.0, 5.0),
        ];
        let n = smooth_normals(&p, &[0, 1, 2, 3, 3, 3]);
        assert_eq!(n[3], FALLBACK_NORMAL);
        assert!(n[0].abs_diff_eq(-Vec3::Y, 1e-6));
    }

    #[test]
    fn repair_keeps_good_normals_and_replaces_nan_and_zero() {
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let mut n = vec![Vec3::new(0.0, 0.0, 2.0), Vec3::NAN, Vec3::ZERO];
        let replaced = repair_normals(&p, &[0, 1, 2], &mut n);
        assert_eq!(replaced, 2);
        for v in &n {
            assert!(v.abs_diff_eq(Vec3::Z, 1e-6), "{v}");
        }
    }
}
