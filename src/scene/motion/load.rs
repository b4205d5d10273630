//! The loader's side of motion: [`RigBuilder`] places every mesh instance's
//! primitives at rest (by its node, or by its skin's joints, with its morph targets'
//! default weights) for the builder, keeps what each vertex needs to be posed again,
//! and hands the finished [`Motion`] to the model.
//!
//! What is an error and what a warning: exceeding the motion [`Budget`] is an error
//! (the file is made to exhaust memory, or needs a larger `--max-memory`); everything
//! else costs only what is broken, with a warning: a skin that cannot be used
//! (no joints, too few or non-finite inverse bind matrices) or a skinned primitive
//! without usable `JOINTS_0`/`WEIGHTS_0` is drawn unskinned, placed by its node; a
//! morph target accessor that cannot be read is left out; a broken channel is dropped
//! ([`super::read_clips`]).

use glam::{DMat4, DVec3};

use super::super::builder::ModelBuilder;
use super::super::error::ModelError;
use super::super::gltf_loader::gltf_error;
use super::super::gltf_primitive::{
    with_flat_normals_if_missing, LocalGeometry, PrimitiveGeometry,
};
use super::super::model::Model;
use super::accessors::{Budget, Problem};
use super::clip::Clip;
use super::lists::Lists;
use super::morph::{default_weights, read_deltas, target_count, MorphSlots};
use super::nodes::NodeTree;
use super::pose::{mirrors, normal_matrix, Bindings};
use super::read_clips::{node_label, read_clips};
use super::skin::{read_influences, Influence, Palette, SkinSlot};
use super::{ClipInfo, Motion};

/// How one mesh instance's primitives are placed.
pub(in crate::scene) struct Instance {
    /// The palette entry of the instance's node.
    node_entry: u32,
    /// Its skin, when it has one that can be used.
    skin: Option<SkinSlot>,
    /// Its first morph weight, when its mesh has morph targets.
    morph_base: Option<u32>,
    /// Whether its windings are reversed: the node's world transform mirrors (for
    /// a skinned mesh too, as the spec says).
    mirrored: bool,
    /// How the node is named in messages.
    label: String,
}

impl Instance {
    /// Whether the instance's windings are reversed (its node's world transform
    /// mirrors).
    pub(in crate::scene) fn mirrored(&self) -> bool {
        self.mirrored
    }
}

/// Collects, while the loader walks the nodes, what the model needs to be posed.
pub(in crate::scene) struct RigBuilder<'a> {
    file: &'a str,
    buffers: &'a [gltf::buffer::Data],
    tree: NodeTree,
    palette: Palette,
    /// The palette at rest, entry by entry as entries are added.
    rest_palette: Vec<DMat4>,
    slots: MorphSlots,
    /// Every vertex given to the builder so far, in its order (only when the model
    /// has clips: otherwise nothing is posed again).
    bindings: Bindings,
    clips: Vec<(ClipInfo, Clip)>,
    budget: Budget,
}

impl<'a> RigBuilder<'a> {
    /// A builder for `document`, whose scene is walked from `roots`. `input_bytes`
    /// (the file and its buffers) and `max_bytes` (the model's budget) set the motion
    /// budget.
    pub(in crate::scene) fn new(
        document: &gltf::Document,
        roots: &[usize],
        buffers: &'a [gltf::buffer::Data],
        file: &'a str,
        input_bytes: u64,
        max_bytes: u64,
    ) -> Self {
        RigBuilder {
            file,
            buffers,
            tree: NodeTree::new(document, roots),
            palette: Palette::default(),
            rest_palette: Vec::new(),
            slots: MorphSlots::default(),
            bindings: Bindings::default(),
            clips: Vec::new(),
            budget: Budget::for_input(input_bytes, max_bytes),
        }
    }

    /// The node hierarchy the loader walks.
    pub(in crate::scene) fn tree(&self) -> &NodeTree {
        &self.tree
    }

    /// Whether the model moves (has a clip): then its vertices are kept to be posed,
    /// and flat-shaded faces are never merged.
    fn moves(&self) -> bool {
        !self.clips.is_empty()
    }

    /// Reads the document's animations into clips (before the walk: whether there
    /// are any decides what the walk keeps). `original_channels` as
    /// [`super::repair::Parsed`] gives it.
    pub(in crate::scene) fn read_clips(
        &mut self,
        b: &mut ModelBuilder,
        document: &gltf::Document,
        original_channels: &[Vec<usize>],
    ) -> Result<(), ModelError> {
        let mut warn = |w: String| b.warn(w);
        self.clips = read_clips(
            document,
            self.buffers,
            &self.tree,
            original_channels,
            &mut self.budget,
            &mut warn,
        )
        .map_err(|why| gltf_error(self.file, why))?;
        self.warn_about_cameras_and_lights(b, document);
        Ok(())
    }

    /// Cameras and lights are placed once, at rest: a warning for each clip that
    /// would move some (their node, or a node above it).
    fn warn_about_cameras_and_lights(&self, b: &mut ModelBuilder, document: &gltf::Document) {
        let holders: Vec<usize> = document
            .nodes()
            .filter(|n| n.camera().is_some() || n.light().is_some())
            .map(|n| n.index())
            .collect();
        for (info, clip) in &self.clips {
            let moved = holders
                .iter()
                .filter(|&&h| {
                    std::iter::once(h)
                        .chain(self.tree.ancestors(h))
                        .any(|n| clip.moves(n))
                })
                .count();
            if moved > 0 {
                b.warn(format!(
                    "animation \"{}\" moves {moved} cameras or lights; they stay where they are at rest (only the model's geometry is posed)",
                    info.name
                ));
            }
        }
    }

    fn over_budget(&self, problem: Problem, what: &str) -> Result<String, ModelError> {
        match problem {
            Problem::Bad(why) => Ok(why),
            Problem::OverBudget(why) => Err(gltf_error(self.file, format!("{what}: {why}"))),
        }
    }

    /// The palette entry of `node`, its rest matrix added with it.
    fn node_entry(&mut self, node: usize) -> u32 {
        let entry = self.palette.node(node);
        self.extend_rest_palette();
        entry
    }

    fn extend_rest_palette(&mut self) {
        let from = self.rest_palette.len();
        if from < self.palette.len() {
            let rest = self.palette.matrices(self.tree.rest_worlds(), from);
            self.rest_palette.extend(rest);
        }
    }

    /// Sets up the instance of `mesh` on `node`: its palette entries (the node's,
    /// and its skin's joints) and its morph weights.
    pub(in crate::scene) fn instance(
        &mut self,
        b: &mut ModelBuilder,
        node: &gltf::Node<'_>,
        mesh: &gltf::Mesh<'_>,
    ) -> Result<Instance, ModelError> {
        let label = node_label(node);
        let node_entry = self.node_entry(node.index());
        let skin = match node.skin() {
            None => None,
            Some(skin) => match self.palette.skin(&skin, self.buffers, &mut self.budget) {
                Ok(slot) => Some(slot),
                Err(problem) => {
                    let why = self.over_budget(problem, &label)?;
                    b.warn(format!(
                        "{label}: its skin {} cannot be used ({why}); its mesh is drawn unskinned, placed by the node",
                        skin.name().map_or_else(|| skin.index().to_string(), |n| format!("\"{n}\""))
                    ));
                    None
                }
            },
        };
        self.extend_rest_palette();
        let targets = target_count(mesh);
        let morph_base = (targets > 0).then(|| {
            let (weights, warning) = default_weights(node, mesh, targets);
            if let Some(w) = warning {
                b.warn(format!("{label}: {w}"));
            }
            self.slots.add(node.index(), weights)
        });
        Ok(Instance {
            node_entry,
            skin,
            morph_base,
            mirrored: mirrors(&self.tree.rest_world(node.index())),
            label,
        })
    }

    /// One primitive of `instance` placed at rest, flat normals made where it has
    /// none: the builder's input. What is needed to pose its vertices is kept.
    pub(in crate::scene) fn place(
        &mut self,
        b: &mut ModelBuilder,
        instance: &Instance,
        prim: &gltf::Primitive<'_>,
        local: LocalGeometry,
        label: &str,
    ) -> Result<PrimitiveGeometry, ModelError> {
        let n = local.positions.len();
        let influences = self.influences(b, instance, prim, n, label)?;
        // A singular placement carries no normals: flat ones are made instead.
        let rigid_singular = instance.skin.is_none()
            && normal_matrix(&self.rest_palette[instance.node_entry as usize]).is_none();
        let normals = local.normals.filter(|_| !rigid_singular);
        let morphs = match instance.morph_base {
            None => empty_lists(n),
            Some(base) => {
                match read_deltas(
                    prim,
                    self.buffers,
                    n,
                    base,
                    normals.is_some(),
                    &mut self.budget,
                ) {
                    Ok((lists, warnings)) => {
                        for w in warnings {
                            b.warn(format!("{label}: {w}"));
                        }
                        lists
                    }
                    Err(problem) => {
                        self.over_budget(problem, label)?;
                        empty_lists(n)
                    }
                }
            }
        };
        let flat = normals.is_none();
        let bindings = Bindings::new(local.positions, normals, influences, morphs);
        let placed: Vec<(DVec3, glam::Vec3)> = (0..n)
            .map(|v| bindings.place(v, &self.rest_palette, self.slots.rest()))
            .collect();
        let geometry = PrimitiveGeometry {
            positions: placed.iter().map(|&(p, _)| p).collect(),
            normals: (!flat).then(|| placed.iter().map(|&(_, n)| n).collect()),
            uvs: local.uvs,
            indices: local.indices,
            source: None,
        };
        let geometry = with_flat_normals_if_missing(geometry, instance.mirrored, !self.moves());
        if self.moves() {
            let before = self.bindings.bytes();
            self.bindings
                .extend_from(&bindings, geometry.source.as_deref());
            let kept = geometry.positions.len();
            if let Err(p) = self.budget.take(self.bindings.bytes() - before, || {
                format!("keeping its {kept} vertices to pose")
            }) {
                self.over_budget(p, label)?;
            }
        }
        Ok(geometry)
    }

    /// The primitive's influences: its skin's, or its node's alone (unskinned, or
    /// a skinned primitive without usable joints and weights, with a warning).
    fn influences(
        &mut self,
        b: &mut ModelBuilder,
        instance: &Instance,
        prim: &gltf::Primitive<'_>,
        n: usize,
        label: &str,
    ) -> Result<Lists<Influence>, ModelError> {
        let rigid = || {
            let mut lists = Lists::default();
            for _ in 0..n {
                lists.push([Influence {
                    matrix: instance.node_entry,
                    weight: 1.0,
                }]);
            }
            lists
        };
        let Some(skin) = instance.skin else {
            return Ok(rigid());
        };
        match read_influences(
            prim,
            self.buffers,
            n,
            skin,
            instance.node_entry,
            &mut self.budget,
        ) {
            Ok((lists, warnings)) => {
                for w in warnings {
                    b.warn(format!("{label}: {w}"));
                }
                Ok(lists)
            }
            Err(problem) => {
                let why = self.over_budget(problem, label)?;
                b.warn(format!(
                    "{label}: its node {} is skinned but {why}; drawn unskinned, placed by the node",
                    instance.label
                ));
                Ok(rigid())
            }
        }
    }

    /// Gives `model` its [`Motion`] when the file has a clip: the kept vertices in
    /// the builder's final order (`order[i]`: the vertex given that became vertex
    /// `i`).
    pub(in crate::scene) fn finish(self, model: &mut Model, order: &[u32]) {
        if self.clips.is_empty() {
            return;
        }
        let bindings = self.bindings.reordered(order);
        let flat_triangles = model
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .filter(|t| t.iter().all(|&i| bindings.is_flat(i as usize)))
            .collect();
        let (infos, clips) = self.clips.into_iter().unzip();
        model.motion = Some(Motion {
            tree: self.tree,
            palette: self.palette,
            slots: self.slots,
            bindings,
            flat_triangles,
            clips,
            infos,
            rest: model.vertices.clone(),
            origin: model.origin,
        });
    }
}

/// `n` empty lists.
fn empty_lists<T: Copy>(n: usize) -> Lists<T> {
    let mut lists = Lists::default();
    for _ in 0..n {
        lists.push([]);
    }
    lists
}
