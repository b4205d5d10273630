//! Posing the vertices: each vertex's morphed mesh-space position and normal, carried
//! by the weighted sum of its palette matrices (linear blend skinning; an unskinned
//! vertex has one matrix, its node's), then recentred into the model's frame.
//!
//! Everything is computed in `f64` the way the loader places the rest pose, so the
//! rest pose comes out bit for bit as [`crate::scene::Model::vertices`]. Normals are
//! carried by the inverse transpose of the blended matrix and renormalised; flat-shaded
//! triangles (a primitive without `NORMAL`) take the posed face's normal. A normal that
//! cannot be computed (a singular matrix, a degenerate posed face) keeps the rest
//! normal, and a position out of `f32` range the rest position, so every pose keeps
//! the model's invariants (finite positions, unit normals).

use glam::{DMat3, DMat4, DVec3, Vec3};

use super::lists::Lists;
use super::morph::MorphDelta;
use super::skin::Influence;
use crate::scene::model::Vertex;
use crate::scene::normals::face_unit_normal;

/// What each vertex of a model that moves is made of, in the model's vertex order:
/// its position and normal in its mesh's space (the bind pose, as the file has them),
/// its morph-target displacements and its palette influences. A GPU skinning pass
/// needs exactly these with [`super::Motion::joint_matrices`] and
/// [`super::Motion::morph_weights`].
#[derive(Clone, Debug, Default)]
pub struct Bindings {
    local_position: Vec<Vec3>,
    /// Zero where the vertex is flat-shaded.
    local_normal: Vec<Vec3>,
    flat: Vec<bool>,
    influences: Lists<Influence>,
    morphs: Lists<MorphDelta>,
}

impl Bindings {
    /// Bindings of one primitive's vertices: `normals` `None` for a flat-shaded one.
    pub(crate) fn new(
        positions: Vec<Vec3>,
        normals: Option<Vec<Vec3>>,
        influences: Lists<Influence>,
        morphs: Lists<MorphDelta>,
    ) -> Bindings {
        let n = positions.len();
        let flat = normals.is_none();
        Bindings {
            local_position: positions,
            local_normal: normals.unwrap_or_else(|| vec![Vec3::ZERO; n]),
            flat: vec![flat; n],
            influences,
            morphs,
        }
    }

    /// The number of vertices.
    pub fn len(&self) -> usize {
        self.local_position.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.local_position.is_empty()
    }

    /// Vertex `v`'s position in its mesh's space, before morphing and skinning.
    pub fn local_position(&self, v: usize) -> Vec3 {
        self.local_position[v]
    }

    /// Vertex `v`'s normal in its mesh's space; `None` for a flat-shaded vertex, whose
    /// normal is its posed triangle's.
    pub fn local_normal(&self, v: usize) -> Option<Vec3> {
        (!self.flat[v]).then(|| self.local_normal[v])
    }

    /// The palette matrices vertex `v` follows; the weights sum to 1.
    pub fn influences(&self, v: usize) -> &[Influence] {
        self.influences.get(v)
    }

    /// Vertex `v`'s morph-target displacements (only the non-zero ones).
    pub fn morph_deltas(&self, v: usize) -> &[MorphDelta] {
        self.morphs.get(v)
    }

    /// Whether vertex `v` is flat-shaded.
    pub(crate) fn is_flat(&self, v: usize) -> bool {
        self.flat[v]
    }

    /// Appends `from`'s vertices `sources` (in that order), all of them when `None`.
    pub(crate) fn extend_from(&mut self, from: &Bindings, sources: Option<&[u32]>) {
        let all: Vec<u32>;
        let sources = match sources {
            Some(s) => s,
            None => {
                all = (0..from.len() as u32).collect();
                &all
            }
        };
        let each = || sources.iter().map(|&s| s as usize);
        self.local_position
            .extend(each().map(|s| from.local_position[s]));
        self.local_normal
            .extend(each().map(|s| from.local_normal[s]));
        self.flat.extend(each().map(|s| from.flat[s]));
        self.influences.extend_gathered(&from.influences, each());
        self.morphs.extend_gathered(&from.morphs, each());
    }

    /// The bindings in the builder's final vertex order (vertex `i` is `order[i]`).
    pub(crate) fn reordered(&self, order: &[u32]) -> Bindings {
        let mut out = Bindings::default();
        out.extend_from(self, Some(order));
        out
    }

    /// The bytes these bindings take (for the budget).
    pub(crate) fn bytes(&self) -> u64 {
        let per_vertex = 2 * std::mem::size_of::<Vec3>()
            + std::mem::size_of::<bool>()
            + 2 * std::mem::size_of::<usize>();
        (self.len() * per_vertex
            + self.influences.item_count() * std::mem::size_of::<Influence>()
            + self.morphs.item_count() * std::mem::size_of::<MorphDelta>()) as u64
    }

    /// Vertex `v` placed: its world position, and its unit world normal (zero for a
    /// flat-shaded vertex or where none can be computed), for the palette matrices
    /// `palette` and morph weights `weights`.
    pub(crate) fn place(&self, v: usize, palette: &[DMat4], weights: &[f64]) -> (DVec3, Vec3) {
        let mut p = self.local_position[v].as_dvec3();
        let mut n = self.local_normal[v].as_dvec3();
        for d in self.morphs.get(v) {
            let w = weights[d.weight as usize];
            if w != 0.0 {
                p += d.position.as_dvec3() * w;
                n += d.normal.as_dvec3() * w;
            }
        }
        let m = blend(self.influences.get(v), palette);
        let position = m.transform_point3(p);
        if self.flat[v] {
            return (position, Vec3::ZERO);
        }
        let normal =
            normal_matrix(&m).map_or(Vec3::ZERO, |nm| (nm * n).normalize_or_zero().as_vec3());
        (position, normal)
    }
}

/// `Σ wᵢ · palette[mᵢ]`; with one influence of weight 1 exactly that matrix.
fn blend(influences: &[Influence], palette: &[DMat4]) -> DMat4 {
    let mut it = influences.iter();
    let Some(first) = it.next() else {
        return DMat4::IDENTITY;
    };
    let mut m = palette[first.matrix as usize] * f64::from(first.weight);
    for i in it {
        m += palette[i.matrix as usize] * f64::from(i.weight);
    }
    m
}

/// The inverse transpose of `m`'s upper 3×3, which carries normals; `None` when it is
/// singular (or not finite).
pub(crate) fn normal_matrix(m: &DMat4) -> Option<DMat3> {
    let m3 = DMat3::from_mat4(*m);
    let det = m3.determinant();
    (det.is_finite() && det.abs() > 1e-300).then(|| m3.inverse().transpose())
}

/// Whether `m` mirrors (its upper 3×3 has a negative determinant): a primitive so
/// placed has its windings reversed.
pub(crate) fn mirrors(m: &DMat4) -> bool {
    normal_matrix(m).is_some() && DMat3::from_mat4(*m).determinant() < 0.0
}

/// The local transforms and morph weights of one pose: the rest values, with a
/// clip's channels applied.
#[derive(Clone, Debug)]
pub(crate) struct PoseState {
    /// One local transform per node.
    pub(crate) local: Vec<DMat4>,
    /// Every morphed mesh instance's weights.
    pub(crate) weights: Vec<f64>,
}

/// The vertices of one pose, recentred on `origin`: `rest` gives the uvs, and the
/// fallbacks for positions and normals that cannot be computed. `flat_triangles`
/// (final numbering and winding) get their posed face normals. Returns how many
/// values fell back.
pub(crate) fn posed_vertices(
    bindings: &Bindings,
    flat_triangles: &[[u32; 3]],
    palette: &[DMat4],
    weights: &[f64],
    origin: DVec3,
    rest: &[Vertex],
    out: &mut Vec<Vertex>,
) -> usize {
    let placed: Vec<(DVec3, Vec3)> = (0..bindings.len())
        .map(|v| bindings.place(v, palette, weights))
        .collect();
    let mut normals: Vec<Vec3> = placed.iter().map(|&(_, n)| n).collect();
    for t in flat_triangles {
        let [a, b, c] = t.map(|i| placed[i as usize].0);
        let n = face_unit_normal(a, b, c);
        for &i in t {
            normals[i as usize] = n;
        }
    }
    out.clear();
    let mut fallbacks = 0;
    out.extend(
        placed
            .iter()
            .zip(normals)
            .zip(rest)
            .map(|((&(p, _), n), r)| {
                let mut position = (p - origin).as_vec3().to_array();
                if !position.iter().all(|c| c.is_finite()) {
                    position = r.position;
                    fallbacks += 1;
                }
                // Normalised again in f32, as the builder does the model's normals.
                let normal = if crate::scene::normals::is_usable_normal(n) {
                    n.normalize().to_array()
                } else {
                    fallbacks += 1;
                    r.normal
                };
                Vertex {
                    position,
                    normal,
                    uv: r.uv,
                }
            }),
    );
    fallbacks
}
