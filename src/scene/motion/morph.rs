//! Morph targets (glTF 2.0 §3.7.2.2): a vertex's position and normal are its own plus
//! each target's displacement times that target's weight. The weights are the mesh
//! instance's: the node's `weights`, else the mesh's, else zeros, replaced by a clip's
//! `weights` channel while it plays. Tangent displacements are not read (the model
//! has no tangents).

use std::collections::HashMap;

use glam::Vec3;
use gltf::accessor::{DataType, Dimensions};

use super::accessors::{read, Budget, Expect, Problem};
use super::lists::Lists;

/// One morph target's displacement of one vertex, scaled by the pose's morph weight
/// `weight`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorphDelta {
    /// Index into the pose's morph weights (one range per mesh instance).
    pub weight: u32,
    /// Position displacement, in the mesh's space.
    pub position: Vec3,
    /// Normal displacement (zero for a mesh drawn with flat normals).
    pub normal: Vec3,
}

/// Where each morphed mesh instance's weights are in a pose's weight list, and their
/// rest values.
#[derive(Clone, Debug, Default)]
pub(crate) struct MorphSlots {
    /// Node → (first weight, count).
    of_node: HashMap<u32, (u32, u32)>,
    rest: Vec<f64>,
}

impl MorphSlots {
    /// Gives the instance on `node` its weights, starting at `rest`; the index of
    /// its first weight.
    pub(crate) fn add(&mut self, node: usize, rest: Vec<f64>) -> u32 {
        let base = self.rest.len() as u32;
        self.of_node.insert(node as u32, (base, rest.len() as u32));
        self.rest.extend(rest);
        base
    }

    /// Every instance's rest weights, the start of every pose.
    pub(crate) fn rest(&self) -> &[f64] {
        &self.rest
    }

    /// Sets `node`'s weights in `weights` (a pose's list) to `values`.
    pub(crate) fn set(&self, node: usize, values: &[f64], weights: &mut [f64]) {
        if let Some(&(base, count)) = self.of_node.get(&(node as u32)) {
            let range = base as usize..(base + count) as usize;
            for (w, &v) in weights[range].iter_mut().zip(values) {
                *w = v;
            }
        }
    }
}

/// How many morph targets `mesh` has: the most any of its primitives has (the spec
/// requires them all to have the same number).
pub(crate) fn target_count(mesh: &gltf::Mesh<'_>) -> usize {
    mesh.primitives()
        .map(|p| p.morph_targets().len())
        .max()
        .unwrap_or(0)
}

/// The rest weights of `mesh`'s instance on `node` (`targets` of them): the node's
/// `weights`, else the mesh's, else zeros; a warning when their count is not the
/// target count (the missing ones are 0, the extra ones ignored) or one is not
/// finite (0 instead).
pub(crate) fn default_weights(
    node: &gltf::Node<'_>,
    mesh: &gltf::Mesh<'_>,
    targets: usize,
) -> (Vec<f64>, Option<String>) {
    let (given, whose) = match (node.weights(), mesh.weights()) {
        (Some(w), _) => (w, "the node's"),
        (None, Some(w)) => (w, "the mesh's"),
        (None, None) => return (vec![0.0; targets], None),
    };
    let mut warning = (given.len() != targets).then(|| {
        format!(
            "{whose} {} morph weights are for {targets} morph targets (missing weights are 0, extra ones ignored)",
            given.len()
        )
    });
    let mut weights = vec![0.0; targets];
    for (w, &g) in weights.iter_mut().zip(given) {
        if g.is_finite() {
            *w = f64::from(g);
        } else {
            warning.get_or_insert_with(|| {
                format!("{whose} morph weights are not all finite (0 instead)")
            });
        }
    }
    (weights, warning)
}

/// The displacements of `prim`'s morph targets for its `vertices` vertices (target
/// `k` scaled by weight `base + k`), normals only `with_normals`; zero displacements
/// are not kept. A target's accessor that cannot be used is a warning, and that
/// target leaves the vertices where they are.
pub(crate) fn read_deltas(
    prim: &gltf::Primitive<'_>,
    buffers: &[gltf::buffer::Data],
    vertices: usize,
    base: u32,
    with_normals: bool,
    budget: &mut Budget,
) -> Result<(Lists<MorphDelta>, Vec<String>), Problem> {
    let mut warnings = Vec::new();
    let mut found: Vec<(u32, MorphDelta)> = Vec::new();
    for (k, target) in prim.morph_targets().enumerate() {
        let mut read_vec3 = |acc: Option<gltf::Accessor<'_>>,
                             name: &str|
         -> Result<Option<Vec<[f32; 3]>>, Problem> {
            let Some(acc) = acc else { return Ok(None) };
            let what = format!("morph target {k}'s {name}");
            let expect = Expect {
                what: &what,
                dimensions: Dimensions::Vec3,
                types: &[DataType::F32],
                count: Some(vertices),
            };
            match read::<[f32; 3]>(&acc, &expect, buffers, budget) {
                Ok(d) if d.iter().flatten().all(|c| c.is_finite()) => Ok(Some(d)),
                Ok(_) => {
                    warnings.push(format!(
                        "{what} has values that are not finite; they are ignored"
                    ));
                    Ok(None)
                }
                Err(Problem::Bad(why)) => {
                    warnings.push(format!("{why}; it is ignored"));
                    Ok(None)
                }
                Err(over) => Err(over),
            }
        };
        let positions = read_vec3(target.positions(), "POSITION")?;
        let normals = if with_normals {
            read_vec3(target.normals(), "NORMAL")?
        } else {
            None
        };
        let at = |d: &Option<Vec<[f32; 3]>>, v: usize| {
            d.as_ref().map_or(Vec3::ZERO, |d| Vec3::from_array(d[v]))
        };
        for v in 0..vertices {
            let delta = MorphDelta {
                weight: base + k as u32,
                position: at(&positions, v),
                normal: at(&normals, v),
            };
            if delta.position != Vec3::ZERO || delta.normal != Vec3::ZERO {
                found.push((v as u32, delta));
            }
        }
    }
    budget.take(
        (found.len() * std::mem::size_of::<MorphDelta>()) as u64,
        || format!("{} morph displacements", found.len()),
    )?;
    found.sort_by_key(|&(v, _)| v);
    let mut lists = Lists::default();
    let mut rest = found.as_slice();
    for v in 0..vertices as u32 {
        let n = rest.iter().take_while(|&&(u, _)| u == v).count();
        lists.push(rest[..n].iter().map(|&(_, d)| d));
        rest = &rest[n..];
    }
    Ok((lists, warnings))
}
