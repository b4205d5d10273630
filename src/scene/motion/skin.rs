//! Linear blend skinning's inputs (glTF 2.0 §3.7.3): the palette of matrices vertices
//! follow, and each vertex's influences read from every `JOINTS_n`/`WEIGHTS_n` set.
//!
//! The palette holds, for each skin used, one matrix per joint,
//! `world(joint) · inverseBindMatrix[j]` (identity where the skin has none), and for
//! each mesh node drawn without a skin its world transform. A vertex's matrix is the
//! weighted sum of its influences' palette matrices, so an unskinned vertex is the
//! one-influence case and a pose is one kind of evaluation whatever the mesh. As the
//! spec says, a skinned mesh's own node transform plays no part: only the joints place
//! it.

use std::collections::HashMap;

use glam::{DMat4, Mat4};
use gltf::accessor::{DataType, Dimensions};
use gltf::Semantic;

use super::accessors::{cached, read, Budget, Expect, Problem};
use super::lists::Lists;

/// One matrix a vertex follows: palette entry `matrix` with `weight` (a vertex's
/// weights sum to 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Influence {
    /// Index into the palette ([`super::Motion::joint_matrices`]).
    pub matrix: u32,
    /// The weight, in (0, 1].
    pub weight: f32,
}

/// One palette matrix: a node's world transform, times an inverse bind matrix for a
/// joint.
#[derive(Clone, Copy, Debug)]
struct Entry {
    node: u32,
    inverse_bind: Option<DMat4>,
}

/// A skin's place in the palette.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct SkinSlot {
    /// The palette index of the skin's joint 0.
    pub(crate) base: u32,
    /// The skin's joint count.
    pub(crate) joints: usize,
}

/// The palette's entries, added as the loader meets mesh nodes and skins.
#[derive(Clone, Debug, Default)]
pub(crate) struct Palette {
    entries: Vec<Entry>,
    of_node: HashMap<u32, u32>,
    /// A skin read once, shared by every mesh it skins; `Err` says why it is unusable.
    of_skin: HashMap<usize, Result<SkinSlot, String>>,
}

impl Palette {
    /// The palette index of `node`'s world transform (added on first use).
    pub(crate) fn node(&mut self, node: usize) -> u32 {
        let next = self.entries.len() as u32;
        *self.of_node.entry(node as u32).or_insert_with(|| {
            self.entries.push(Entry {
                node: node as u32,
                inverse_bind: None,
            });
            next
        })
    }

    /// The palette slot of `skin`'s joints (read on first use). [`Problem::Bad`] says
    /// why the skin cannot be used: no joints, or inverse bind matrices that are too
    /// few or not finite.
    pub(crate) fn skin(
        &mut self,
        skin: &gltf::Skin<'_>,
        buffers: &[gltf::buffer::Data],
        budget: &mut Budget,
    ) -> Result<SkinSlot, Problem> {
        let entries = &mut self.entries;
        cached(&mut self.of_skin, skin.index(), || {
            let joints = read_skin(skin, buffers, budget)?;
            let slot = SkinSlot {
                base: entries.len() as u32,
                joints: joints.len(),
            };
            entries.extend(joints);
            Ok(slot)
        })
    }

    /// The number of entries.
    pub(crate) fn len(&self) -> usize {
        self.entries.len()
    }

    /// The matrices of entries `from..` for the nodes' world transforms `world`.
    pub(crate) fn matrices(&self, world: &[DMat4], from: usize) -> Vec<DMat4> {
        self.entries[from.min(self.entries.len())..]
            .iter()
            .map(|e| match e.inverse_bind {
                Some(ib) => world[e.node as usize] * ib,
                None => world[e.node as usize],
            })
            .collect()
    }
}

/// A skin's palette entries: its joints with their inverse bind matrices (identity
/// where the skin has none); [`Problem::Bad`] when it has no joints, or its matrices
/// are too few or not finite.
fn read_skin(
    skin: &gltf::Skin<'_>,
    buffers: &[gltf::buffer::Data],
    budget: &mut Budget,
) -> Result<Vec<Entry>, Problem> {
    let joints: Vec<u32> = skin.joints().map(|j| j.index() as u32).collect();
    if joints.is_empty() {
        return Err(Problem::Bad("it has no joints".to_owned()));
    }
    let inverse_bind: Vec<DMat4> = match skin.inverse_bind_matrices() {
        None => vec![DMat4::IDENTITY; joints.len()],
        Some(acc) => {
            let expect = Expect {
                what: "its inverseBindMatrices",
                dimensions: Dimensions::Mat4,
                types: &[DataType::F32],
                count: None,
            };
            let m: Vec<[[f32; 4]; 4]> = read(&acc, &expect, buffers, budget)?;
            if m.len() < joints.len() {
                return Err(Problem::Bad(format!(
                    "it has {} inverse bind matrices for {} joints",
                    m.len(),
                    joints.len()
                )));
            }
            let m: Vec<DMat4> = m[..joints.len()]
                .iter()
                .map(|c| Mat4::from_cols_array_2d(c).as_dmat4())
                .collect();
            if let Some(j) = m.iter().position(|m| !m.is_finite()) {
                return Err(Problem::Bad(format!(
                    "its inverse bind matrix {j} is not finite"
                )));
            }
            m
        }
    };
    budget.take((joints.len() * std::mem::size_of::<Entry>()) as u64, || {
        format!("the skin's {} joints", joints.len())
    })?;
    Ok(joints
        .iter()
        .zip(inverse_bind)
        .map(|(&node, m)| Entry {
            node,
            inverse_bind: Some(m),
        })
        .collect())
}

/// One `JOINTS_n`/`WEIGHTS_n` pair as read: four joints and four weights a vertex.
type WeightSet = (Vec<[u16; 4]>, Vec<[f32; 4]>);

/// What went wrong in a primitive's influences, counted over its vertices.
#[derive(Default)]
struct Tally {
    past_joints: usize,
    bad_weights: usize,
    unweighted: usize,
}

/// A primitive's influences from every `JOINTS_n`/`WEIGHTS_n` pair, weights normalised
/// to sum 1, with warnings about what was left out (a set without its pair or of the
/// wrong kind, a joint index past the skin's joints, a negative or NaN weight; a
/// vertex left without weight follows `fallback`, its node, with weight 1).
/// [`Problem::Bad`] when no set can be used.
pub(crate) fn read_influences(
    prim: &gltf::Primitive<'_>,
    buffers: &[gltf::buffer::Data],
    vertices: usize,
    skin: SkinSlot,
    fallback: u32,
    budget: &mut Budget,
) -> Result<(Lists<Influence>, Vec<String>), Problem> {
    let mut warnings = Vec::new();
    let mut sets: Vec<WeightSet> = Vec::new();
    for set in 0u32.. {
        let (joints, weights) = (
            prim.get(&Semantic::Joints(set)),
            prim.get(&Semantic::Weights(set)),
        );
        let (joints, weights) = match (joints, weights) {
            (None, None) => break,
            (Some(j), Some(w)) => (j, w),
            _ => {
                warnings.push(format!(
                    "JOINTS_{set} and WEIGHTS_{set} come in pairs but only one is there; the set is ignored"
                ));
                continue;
            }
        };
        match read_set(set, &joints, &weights, buffers, vertices, budget) {
            Ok(pair) => sets.push(pair),
            Err(Problem::Bad(why)) => warnings.push(format!("{why}; the set is ignored")),
            Err(over) => return Err(over),
        }
    }
    if sets.is_empty() {
        return Err(Problem::Bad(
            "it has no usable JOINTS_0 and WEIGHTS_0".to_owned(),
        ));
    }
    let per_vertex = (sets.len() * 4 * std::mem::size_of::<Influence>()) as u64;
    budget.take(per_vertex * vertices as u64, || {
        format!("the influences of {vertices} vertices")
    })?;
    let mut tally = Tally::default();
    let mut lists = Lists::default();
    let mut one: Vec<(u32, f64)> = Vec::with_capacity(sets.len() * 4);
    for v in 0..vertices {
        one.clear();
        for (joints, weights) in &sets {
            for (&j, &w) in joints[v].iter().zip(&weights[v]) {
                if !w.is_finite() || w < 0.0 {
                    tally.bad_weights += 1;
                } else if w == 0.0 {
                } else if usize::from(j) >= skin.joints {
                    tally.past_joints += 1;
                } else {
                    one.push((skin.base + u32::from(j), f64::from(w)));
                }
            }
        }
        let sum: f64 = one.iter().map(|&(_, w)| w).sum();
        if one.is_empty() || sum <= 0.0 {
            tally.unweighted += 1;
            lists.push([Influence {
                matrix: fallback,
                weight: 1.0,
            }]);
        } else {
            lists.push(one.iter().map(|&(matrix, w)| Influence {
                matrix,
                weight: (w / sum) as f32,
            }));
        }
    }
    warnings.extend(tally.sentences(skin.joints));
    Ok((lists, warnings))
}

impl Tally {
    fn sentences(&self, joints: usize) -> Vec<String> {
        let mut out = Vec::new();
        if self.past_joints > 0 {
            out.push(format!(
                "{} joint influences name a joint past the skin's {joints} joints and are ignored",
                self.past_joints
            ));
        }
        if self.bad_weights > 0 {
            out.push(format!(
                "{} joint weights are negative or not a number and are ignored",
                self.bad_weights
            ));
        }
        if self.unweighted > 0 {
            out.push(format!(
                "{} vertices have no usable joint weight and follow their node unskinned",
                self.unweighted
            ));
        }
        out
    }
}

/// One `JOINTS_n`/`WEIGHTS_n` pair, joints as `u16` and weights as `f32` (the crate's
/// reader normalises unsigned byte and short weights).
fn read_set(
    set: u32,
    joints: &gltf::Accessor<'_>,
    weights: &gltf::Accessor<'_>,
    buffers: &[gltf::buffer::Data],
    vertices: usize,
    budget: &mut Budget,
) -> Result<WeightSet, Problem> {
    let (jname, wname) = (format!("JOINTS_{set}"), format!("WEIGHTS_{set}"));
    let jexpect = Expect {
        what: &jname,
        dimensions: Dimensions::Vec4,
        types: &[DataType::U8, DataType::U16],
        count: Some(vertices),
    };
    let wexpect = Expect {
        what: &wname,
        dimensions: Dimensions::Vec4,
        types: &[DataType::F32, DataType::U8, DataType::U16],
        count: Some(vertices),
    };
    let j: Vec<[u16; 4]> = match joints.data_type() {
        DataType::U8 => read::<[u8; 4]>(joints, &jexpect, buffers, budget)?
            .into_iter()
            .map(|j| j.map(u16::from))
            .collect(),
        _ => read::<[u16; 4]>(joints, &jexpect, buffers, budget)?,
    };
    let w: Vec<[f32; 4]> = match weights.data_type() {
        DataType::U8 => read::<[u8; 4]>(weights, &wexpect, buffers, budget)?
            .into_iter()
            .map(|w| w.map(|c| f32::from(c) / 255.0))
            .collect(),
        DataType::U16 => read::<[u16; 4]>(weights, &wexpect, buffers, budget)?
            .into_iter()
            .map(|w| w.map(|c| f32::from(c) / 65535.0))
            .collect(),
        _ => read::<[f32; 4]>(weights, &wexpect, buffers, budget)?,
    };
    Ok((j, w))
}
