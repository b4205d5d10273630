//! Pass fusion: pointwise nodes (the output pixel depends only on the same pixel of the
//! inputs) whose intermediate textures nobody else reads run as one generated pass
//! (`runtime::generate`). On a software adapter and on tiled GPUs alike the cost of a
//! per-pixel node is the pass (a full-screen write and read of its texture), not its few
//! ALU operations; a group of them costs one pass.
//!
//! A group is an in-tree of pointwise steps ([`Fusion::InTrees`]): every member but the
//! last (the *root*) has all its read outputs read by exactly one other member and by
//! nothing else (no other step, no root of the frame). A node read by a neighbourhood
//! kind (outlines, dilate, fxaa) or by the frame therefore ends a group; a chain is the
//! common case. With [`Fusion::Shared`] a member may be read by several members of its
//! group (sketch's light terms, read by cel and hatch, stay in registers). The members
//! are moved next to each other, at the root's place (valid: the members' only readers
//! are inside the group, and everything they read came before), and lifetimes are
//! recomputed as if the group were one step at the root's index, so no texture the
//! group reads is aliased with one it writes. The intermediate textures get no slot.
//!
//! Why both: a group re-runs whole when one member's key changes. Where frames keep
//! node outputs (the editor), a shared node makes a late slider re-run the whole look,
//! the shadow lookup included (`bench --preview` when every frame shared: 3 passes and
//! 0.64 of a full frame, against 1 pass and 0.1), so incremental frames fuse in-trees
//! and a node read twice roots its own group. A one-shot frame keeps nothing, and the
//! shared group saves a pass (the light terms' write and two reads). (A first version
//! of shared groups crashed lavapipe, Mesa 22.3.6, on its queue thread with hatch's
//! earlier two-stroke form; the single-stroke form runs on both backends.)
//!
//! Plain data, like the rest of the planner: the runtime says which nodes are pointwise.

use std::collections::BTreeSet;

use crate::graph::SocketType;

use super::{allocate, Plan, ResourceId};

/// Which groups [`Plan::fused`] forms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fusion {
    /// In-trees: every member but the root read by one other member. A frame that
    /// keeps node outputs (the editor's incremental frames) re-runs a group whole when
    /// one member changes, so a late slider re-runs a short chain.
    InTrees,
    /// Members may be read by several members of their group: one pass fewer where a
    /// value feeds two branches (sketch's light terms, read by cel and hatch), for
    /// frames that keep nothing (one-shot renders, `bench --speed`).
    Shared,
}

/// How large a group may grow: its generated pass binds one uniform per member and one
/// texture per resource it reads from outside (or open input), and an adapter allows
/// only so many of each in one shader stage (a 200-node chain of `gamma` nodes would
/// bind 200 uniforms). A step that would take its readers' group past either starts a
/// group of its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GroupLimits {
    /// Most members.
    pub members: usize,
    /// Most textures bound for the members' inputs.
    pub textures: usize,
}

impl GroupLimits {
    /// The limits of a stage that allows `uniform_buffers` uniform buffers and
    /// `sampled_textures` textures, less what a generated pass binds besides its members'
    /// parameters and inputs: the frame's uniforms, the surface's parameters and the
    /// model's material (one uniform each), and the material's texture and up to three
    /// textures of the members' own (the light's depth map).
    pub fn of_stage(uniform_buffers: u32, sampled_textures: u32) -> GroupLimits {
        GroupLimits {
            members: (uniform_buffers as usize).saturating_sub(3).max(1),
            textures: (sampled_textures as usize).saturating_sub(4).max(1),
        }
    }

    /// WebGPU's default limits (12 uniform buffers and 16 sampled textures a stage).
    pub fn webgpu_default() -> GroupLimits {
        GroupLimits::of_stage(12, 16)
    }
}

/// Steps of a plan that run as one pass.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Group {
    /// The members: contiguous indices into [`Plan::steps`], in dependency order. The
    /// last is the root, the only member whose outputs are read outside the group.
    pub members: std::ops::Range<usize>,
}

impl Group {
    /// Index of the root step (the one whose outputs the pass writes).
    pub fn root(&self) -> usize {
        self.members.end - 1
    }
}

impl Plan {
    /// The plan with its fusable pointwise steps grouped ([`Plan::groups`]); `pointwise`
    /// says, by node id, which nodes may be fused, and no group passes `limits`. Groups
    /// of one node are not groups.
    pub fn fused(
        mut self,
        pointwise: &dyn Fn(&str) -> bool,
        (fusion, limits): (Fusion, GroupLimits),
        storage_class: &dyn Fn(SocketType) -> u32,
    ) -> Plan {
        let n = self.steps.len();
        // Readers of every resource (step indices); roots are read by "the frame".
        let mut readers: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); self.resources.len()];
        for (i, step) in self.steps.iter().enumerate() {
            for rid in step.inputs.iter().flatten() {
                readers[*rid].insert(i);
            }
        }
        let is_root: Vec<bool> = (0..self.resources.len())
            .map(|rid| self.outputs.contains(&rid))
            .collect();
        // The root of the group each step joins: its readers' (they come later, so
        // theirs is known), where every read output is read by pointwise steps of one
        // group only, and by one step where `fusion` asks for in-trees.
        let mut roots: Vec<usize> = (0..n).collect();
        // Each root's members so far and the textures its pass reads: resources from
        // outside the group (a member's output read by a later member is in registers)
        // and open inputs.
        let mut members = vec![1usize; n];
        let mut textures: Vec<(BTreeSet<ResourceId>, usize)> = self
            .steps
            .iter()
            .map(|s| {
                let open = s.inputs.iter().filter(|i| i.is_none()).count();
                (s.inputs.iter().flatten().copied().collect(), open)
            })
            .collect();
        for i in (0..n).rev() {
            let step = &self.steps[i];
            if !pointwise(&step.node) {
                continue;
            }
            let mut read: Vec<ResourceId> = step.outputs.iter().flatten().copied().collect();
            read.retain(|rid| !readers[*rid].is_empty() || is_root[*rid]);
            if read.is_empty() || read.iter().any(|rid| is_root[*rid]) {
                continue;
            }
            let all: BTreeSet<usize> = read.iter().flat_map(|r| readers[*r].clone()).collect();
            if !all.iter().all(|r| pointwise(&self.steps[*r].node))
                || (fusion == Fusion::InTrees && all.len() > 1)
            {
                continue;
            }
            let targets: BTreeSet<usize> = all.iter().map(|r| roots[*r]).collect();
            let (1, Some(&root)) = (targets.len(), targets.first()) else {
                continue;
            };
            let mut read = textures[root].0.clone();
            for rid in step.outputs.iter().flatten() {
                read.remove(rid);
            }
            read.extend(textures[i].0.iter().copied());
            let open = textures[root].1 + textures[i].1;
            if members[root] < limits.members && read.len() + open <= limits.textures {
                roots[i] = root;
                members[root] += 1;
                textures[root] = (read, open);
            }
        }
        let size = |r: usize| roots.iter().filter(|x| **x == r).count();

        // New order: members of a group of two or more move to their root's place.
        let mut order = Vec::with_capacity(n);
        let mut groups = Vec::new();
        for i in 0..n {
            let root = roots[i];
            if size(root) < 2 {
                order.push(i);
            } else if root == i {
                let start = order.len();
                order.extend((0..n).filter(|j| roots[*j] == root));
                groups.push(Group {
                    members: start..order.len(),
                });
            }
        }
        let steps: Vec<_> = order.iter().map(|old| self.steps[*old].clone()).collect();
        self.steps = steps;
        self.groups = groups;
        self.allocate_textures(storage_class);
        self
    }

    /// The fused plan with the values of the model's surface (the G-buffer's) that only
    /// fused or covered passes read taken out of textures: `surface` says which
    /// resources a pass drawing the model can compute itself (the scene's outputs with
    /// one value off the model), `pointwise` which nodes run in generated passes (the
    /// ones [`Plan::fused`] was given). A pass reading such a value draws the model
    /// over the frame's depth of it, so it computes the value there from the mesh, for
    /// less than loading it: the producer no longer writes that target, and when it
    /// writes none its pass is skipped (cel.ron's G-buffer). A value any other pass
    /// reads (an outline's kernel), or the frame returns, stays a texture.
    pub fn drawn(
        mut self,
        surface: &dyn Fn(ResourceId) -> bool,
        pointwise: &dyn Fn(&str) -> bool,
        storage_class: &dyn Fn(SocketType) -> u32,
    ) -> Plan {
        let drawn: BTreeSet<ResourceId> = (0..self.resources.len())
            .filter(|rid| surface(*rid) && !self.outputs.contains(rid))
            .filter(|rid| {
                let mut readers = self
                    .steps
                    .iter()
                    .filter(|s| s.inputs.contains(&Some(*rid)))
                    .peekable();
                readers.peek().is_some() && readers.all(|s| pointwise(&s.node))
            })
            .collect();
        if drawn.is_empty() {
            return self;
        }
        for step in &mut self.steps {
            for output in &mut step.outputs {
                if output.is_some_and(|rid| drawn.contains(&rid)) {
                    *output = None;
                }
            }
        }
        for rid in drawn {
            self.resources[rid].drawn = true;
        }
        self.allocate_textures(storage_class);
        self
    }

    /// Lifetimes and pool slots of the resources that are textures: not those kept in
    /// registers inside a group, nor drawn ones. A member's reads and writes count at
    /// its group's root, so no texture a group reads is aliased with one it writes.
    pub(super) fn allocate_textures(&mut self, storage_class: &dyn Fn(SocketType) -> u32) {
        let n = self.steps.len();
        // Where a step's reads and writes happen: its group's root, or itself.
        let mut effective: Vec<usize> = (0..n).collect();
        for g in &self.groups {
            for i in g.members.clone() {
                effective[i] = g.root();
            }
        }
        let steps = &self.steps;
        let internal: BTreeSet<ResourceId> = self
            .groups
            .iter()
            .flat_map(|g| g.members.start..g.root())
            .flat_map(|i| steps[i].outputs.iter().flatten().copied())
            .chain((0..self.resources.len()).filter(|rid| self.resources[*rid].drawn))
            .collect();
        for r in self.resources.iter_mut() {
            r.first_use = n;
            r.last_use = 0;
        }
        for (i, step) in steps.iter().enumerate() {
            for rid in step.outputs.iter().flatten() {
                self.resources[*rid].first_use = effective[i];
            }
            for rid in step.inputs.iter().flatten() {
                let r = &mut self.resources[*rid];
                r.last_use = r.last_use.max(effective[i]);
            }
        }
        for rid in &self.outputs {
            self.resources[*rid].last_use = n;
        }
        // Allocate what is really written, in order of first write.
        let mut written: Vec<ResourceId> = (0..self.resources.len())
            .filter(|rid| !internal.contains(rid))
            .collect();
        written.sort_by_key(|rid| self.resources[*rid].first_use);
        let mut allocated: Vec<_> = written.iter().map(|r| self.resources[*r].clone()).collect();
        self.slots = allocate(&mut allocated, storage_class);
        for (rid, r) in written.iter().zip(allocated) {
            self.resources[*rid].slot = r.slot;
        }
        for rid in &internal {
            // Never read through a slot: a pass keeps it in registers, or draws it.
            self.resources[*rid].slot = usize::MAX;
        }
    }

    /// The group step `index` belongs to, if it was fused.
    pub fn group_of(&self, index: usize) -> Option<usize> {
        self.groups.iter().position(|g| g.members.contains(&index))
    }

    /// Whether resource `rid` has no texture: it lives only inside a fused pass, or is
    /// drawn ([`Plan::drawn`]).
    pub fn is_internal(&self, rid: ResourceId) -> bool {
        self.resources[rid].slot == usize::MAX
    }
}
