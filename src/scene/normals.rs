//! Mesh repair: dropping degenerate triangles and computing vertex normals: smooth
//! (repairing a file's broken normals), flat (glTF without `NORMAL`, as its spec
//! requires) and smooth within a crease angle (OBJ without `vn`).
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

/// The crease angle used for OBJ files without normals: faces meeting at a sharper
/// angle are shaded apart (Blender's auto-smooth default is 30° as well). A cube gets
/// flat faces, a finely tessellated sphere stays smooth.
pub const DEFAULT_CREASE_DEGREES: f64 = 30.0;

/// A triangle list whose vertices were split so each corner can have its own normal:
/// vertex `i` of the result is a copy of the input vertex `source[i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitMesh {
    /// For each output vertex, the input vertex it copies (positions, uvs).
    pub source: Vec<u32>,
    /// One unit normal per output vertex (zero for corners of degenerate triangles,
    /// which the builder drops).
    pub normals: Vec<Vec3>,
    /// The triangle list over the output vertices.
    pub indices: Vec<u32>,
}

impl SplitMesh {
    /// Per-vertex data of the input (positions, uvs) for the output vertices.
    /// `data` must have one entry per input vertex.
    pub fn gather<T: Copy>(&self, data: &[T]) -> Vec<T> {
        self.source.iter().map(|&s| data[s as usize]).collect()
    }
}

/// The unnormalized face normal `(b-a)×(c-a)` of each triangle (`None` when it is
/// degenerate or refers to a missing vertex).
fn face_normals(positions: &[DVec3], indices: &[u32]) -> Vec<Option<DVec3>> {
    indices
        .chunks_exact(3)
        .map(|t| {
            let tri = [t[0], t[1], t[2]];
            if is_degenerate_triangle(positions, tri) {
                return None;
            }
            let [a, b, c] = tri.map(|i| positions[i as usize]);
            let face = (b - a).cross(c - a);
            face.is_finite().then_some(face)
        })
        .collect()
}

/// The unit normal of the triangle `a b c` (counter-clockwise front), the same value
/// [`flat_normals`] gives its corners; zero when it is degenerate. A posed flat-shaded
/// mesh recomputes its faces with it, so its rest pose equals the loaded one bit for bit.
pub fn face_unit_normal(a: DVec3, b: DVec3, c: DVec3) -> Vec3 {
    if is_degenerate(a, b, c) {
        return Vec3::ZERO;
    }
    let face = (b - a).cross(c - a);
    if face.is_finite() {
        unit(face)
    } else {
        Vec3::ZERO
    }
}

/// Unit-length `f32` form of `n`, or zero when it has no direction.
fn unit(n: DVec3) -> Vec3 {
    let len = n.length();
    if len.is_finite() && len > 0.0 {
        let u = (n / len).as_vec3();
        if is_usable_normal(u) {
            return u.normalize();
        }
    }
    Vec3::ZERO
}

/// Collects per-corner normals into a [`SplitMesh`]; with `share_equal`, corners of the
/// same input vertex whose normals are bit-identical share an output vertex (coplanar
/// neighbours), without it every corner has its own (a mesh that moves: its faces are
/// coplanar only at rest).
fn split(indices: &[u32], share_equal: bool, corner_normal: impl Fn(usize) -> Vec3) -> SplitMesh {
    let mut slot: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    let mut out = SplitMesh {
        source: Vec::new(),
        normals: Vec::new(),
        indices: Vec::with_capacity(indices.len() / 3 * 3),
    };
    for (corner, &v) in indices.iter().enumerate().take(indices.len() / 3 * 3) {
        let n = corner_normal(corner);
        let next = out.source.len() as u32;
        let i = if share_equal {
            *slot
                .entry((v, n.to_array().map(f32::to_bits)))
                .or_insert(next)
        } else {
            next
        };
        if i == next {
            out.source.push(v);
            out.normals.push(n);
        }
        out.indices.push(i);
    }
    out
}

/// Flat normals: every triangle gets its own face normal on all three corners, the
/// vertices being split where faces meet. glTF 2.0 requires this for primitives
/// without `NORMAL` ("client implementations MUST calculate flat normals").
/// `flip_winding` negates the normals, for triangles whose winding the builder will
/// reverse (mirroring transforms), so the normal still points out of the front face.
/// `share_equal`: see [`split`] (false for a mesh that moves, whose faces are
/// recomputed per pose by [`face_unit_normal`]).
pub fn flat_normals(
    positions: &[DVec3],
    indices: &[u32],
    flip_winding: bool,
    share_equal: bool,
) -> SplitMesh {
    let faces = face_normals(positions, indices);
    let sign = if flip_winding { -1.0 } else { 1.0 };
    split(indices, share_equal, |corner| {
        faces[corner / 3].map_or(Vec3::ZERO, |f| unit(f * sign))
    })
}

/// Smooth normals within a crease angle: a corner's normal is the area-weighted sum of
/// the faces around its position (vertices with the same position are welded, as in
/// [`smooth_normals`]) that lie within `crease_degrees` of the corner's own face, so
/// faces meeting at a sharper angle keep separate normals (the edge is split). Close
/// to Blender's auto smooth, which splits at the sharp edges themselves: the two
/// differ only where a fan around a vertex bends gradually by more than the angle.
/// 0° gives flat shading except across coplanar faces, 180° is [`smooth_normals`].
pub fn crease_normals(
    positions: &[DVec3],
    indices: &[u32],
    crease_degrees: f64,
    flip_winding: bool,
) -> SplitMesh {
    let faces = face_normals(positions, indices);
    let units: Vec<Option<DVec3>> = faces
        .iter()
        .map(|f| f.and_then(DVec3::try_normalize))
        .collect();
    let mut slot_of_key: HashMap<[u64; 3], usize> = HashMap::new();
    let slot: Vec<usize> = positions
        .iter()
        .map(|&p| {
            let next = slot_of_key.len();
            *slot_of_key.entry(position_key(p)).or_insert(next)
        })
        .collect();
    let mut around: Vec<Vec<usize>> = vec![Vec::new(); slot_of_key.len()];
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        if faces[t].is_some() {
            for &v in tri {
                around[slot[v as usize]].push(t);
            }
        }
    }
    // A small tolerance so that exactly coplanar faces count as within 0°.
    let cos_limit = crease_degrees.clamp(0.0, 180.0).to_radians().cos() - 1e-9;
    let sign = if flip_winding { -1.0 } else { 1.0 };
    split(indices, true, |corner| {
        let t = corner / 3;
        let (Some(own), Some(v)) = (units[t], indices.get(corner)) else {
            return Vec3::ZERO;
        };
        let Some(s) = slot.get(*v as usize) else {
            return Vec3::ZERO;
        };
        let sum: DVec3 = around[*s]
            .iter()
            .filter(|&&u| units[u].is_some_and(|n| n.dot(own) >= cos_limit))
            .filter_map(|&u| faces[u])
            .sum();
        unit(sum * sign)
    })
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

    /// A unit cube as 8 shared corners and 12 triangles, wound outwards.
    fn cube() -> (Vec<DVec3>, Vec<u32>) {
        let p: Vec<DVec3> = (0..8)
            .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        #[rustfmt::skip]
        let idx = vec![
            0, 2, 1, 1, 2, 3, // z = 0
            4, 5, 6, 5, 7, 6, // z = 1
            0, 1, 4, 1, 5, 4, // y = 0
            2, 6, 3, 3, 6, 7, // y = 1
            0, 4, 2, 2, 4, 6, // x = 0
            1, 3, 5, 3, 7, 5, // x = 1
        ];
        (p, idx)
    }

    fn face_normal_of(p: &[DVec3], m: &SplitMesh, t: usize) -> DVec3 {
        let [a, b, c] = [0, 1, 2].map(|k| p[m.source[m.indices[3 * t + k] as usize] as usize]);
        (b - a).cross(c - a).normalize()
    }

    #[test]
    fn crease_angle_splits_a_cube_into_flat_faces() {
        let (p, idx) = cube();
        let m = crease_normals(&p, &idx, DEFAULT_CREASE_DEGREES, false);
        // 6 faces × 4 corners.
        assert_eq!(m.source.len(), 24);
        for t in 0..12 {
            let face = face_normal_of(&p, &m, t).as_vec3();
            for k in 0..3 {
                let n = m.normals[m.indices[3 * t + k] as usize];
                assert!(
                    n.abs_diff_eq(face, 1e-6),
                    "triangle {t}: {n} vs face {face}"
                );
            }
        }
        // Past 90° the cube is smooth again: one normal per corner, pointing out of
        // it (area-weighted, so not exactly the diagonal: faces split differently).
        let smooth = crease_normals(&p, &idx, 100.0, false);
        assert_eq!(smooth.source.len(), 8);
        for (i, n) in smooth.normals.iter().enumerate() {
            let out = (p[smooth.source[i] as usize] - DVec3::splat(0.5)).normalize();
            assert!(
                n.dot(out.as_vec3()) > 0.9 && (n.length() - 1.0).abs() < 1e-6,
                "{n}"
            );
        }
    }

    #[test]
    fn crease_angle_keeps_a_gentle_fold_smooth() {
        // Two triangles folded by 10°: within 30°, the shared edge has one normal.
        let a = 10f64.to_radians();
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(a.cos(), 0.0, a.sin()),
        ];
        let m = crease_normals(&p, &[0, 1, 2, 0, 3, 1], DEFAULT_CREASE_DEGREES, false);
        assert_eq!(m.source.len(), 4);
        let sharp = crease_normals(&p, &[0, 1, 2, 0, 3, 1], 5.0, false);
        assert_eq!(sharp.source.len(), 6);
    }

    #[test]
    fn flat_normals_unweld_every_face_and_follow_the_winding() {
        let (p, idx) = cube();
        let m = flat_normals(&p, &idx, false, true);
        for t in 0..12 {
            let face = face_normal_of(&p, &m, t).as_vec3();
            for k in 0..3 {
                assert!(m.normals[m.indices[3 * t + k] as usize].abs_diff_eq(face, 1e-6));
            }
        }
        let flipped = flat_normals(&p, &idx, true, true);
        assert!(flipped.normals[0].abs_diff_eq(-m.normals[0], 1e-6));
    }
}
