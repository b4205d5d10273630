//! The node hierarchy, evaluated at rest and in any pose: a node's world transform is
//! its parent's world times its own local transform (glTF 2.0 §3.5.2), so a clip that
//! moves a node without a mesh moves everything under it.

use glam::{DMat4, DQuat, DVec3, Mat4};

/// A node's local transform as translation, rotation and scale (what a clip animates),
/// in `f64` so that a pose composes as precisely as the rest transforms do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Trs {
    pub(crate) translation: DVec3,
    /// Unit quaternion.
    pub(crate) rotation: DQuat,
    pub(crate) scale: DVec3,
}

impl Trs {
    /// `T · R · S`, glTF's order.
    pub(crate) fn matrix(&self) -> DMat4 {
        DMat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// Every node of the file with its parent, in an order where parents come first, and
/// the rest (default) transforms.
///
/// The order is the loader's walk: depth first from the scene's roots, children in the
/// file's order, each node once (a node reached again, through a cycle or a second
/// parent, keeps its first parent: the walk counts it in [`NodeTree::revisits`]). The
/// nodes outside the scene follow (joints need not be in it), from the nodes that are
/// nobody's child, then from whatever a cycle left.
#[derive(Clone, Debug)]
pub(crate) struct NodeTree {
    parent: Vec<Option<u32>>,
    order: Vec<u32>,
    /// The first `in_scene` entries of `order` are the scene's nodes.
    in_scene: usize,
    revisits: usize,
    rest_local: Vec<DMat4>,
    rest_trs: Vec<Trs>,
    /// Whether the file gives the node a `matrix` (not animatable by the spec).
    has_matrix: Vec<bool>,
    rest_world: Vec<DMat4>,
}

impl NodeTree {
    /// The tree of `document`'s nodes, walked from `roots` (node indices).
    pub(crate) fn new(document: &gltf::Document, roots: &[usize]) -> NodeTree {
        let nodes: Vec<gltf::Node<'_>> = document.nodes().collect();
        let n = nodes.len();
        let mut tree = NodeTree {
            parent: vec![None; n],
            order: Vec::with_capacity(n),
            in_scene: 0,
            revisits: 0,
            rest_local: Vec::with_capacity(n),
            rest_trs: Vec::with_capacity(n),
            has_matrix: Vec::with_capacity(n),
            rest_world: vec![DMat4::IDENTITY; n],
        };
        for node in &nodes {
            let transform = node.transform();
            tree.has_matrix
                .push(matches!(transform, gltf::scene::Transform::Matrix { .. }));
            tree.rest_local
                .push(Mat4::from_cols_array_2d(&transform.clone().matrix()).as_dmat4());
            let (t, r, s) = transform.decomposed();
            let rotation = glam::Quat::from_array(r).as_dquat();
            tree.rest_trs.push(Trs {
                translation: glam::Vec3::from_array(t).as_dvec3(),
                rotation: super::clip::unit_or(rotation, DQuat::IDENTITY),
                scale: glam::Vec3::from_array(s).as_dvec3(),
            });
        }
        let children: Vec<Vec<u32>> = nodes
            .iter()
            .map(|node| node.children().map(|c| c.index() as u32).collect())
            .collect();
        let mut visited = vec![false; n];
        tree.walk(
            &children,
            roots.iter().map(|&r| r as u32),
            &mut visited,
            true,
        );
        tree.in_scene = tree.order.len();
        let mut is_child = vec![false; n];
        for &c in children.iter().flatten() {
            is_child[c as usize] = true;
        }
        let tops: Vec<u32> = (0..n as u32).filter(|&i| !is_child[i as usize]).collect();
        tree.walk(&children, tops, &mut visited, false);
        tree.walk(&children, 0..n as u32, &mut visited, false);
        tree
    }

    /// Depth first from `roots` over the nodes not yet visited, recording each node's
    /// parent and rest world transform (`count` counts the nodes reached again).
    fn walk(
        &mut self,
        children: &[Vec<u32>],
        roots: impl IntoIterator<Item = u32>,
        visited: &mut [bool],
        count: bool,
    ) {
        let roots: Vec<u32> = roots.into_iter().collect();
        let mut stack: Vec<(u32, Option<u32>)> =
            roots.into_iter().rev().map(|r| (r, None)).collect();
        while let Some((node, parent)) = stack.pop() {
            let i = node as usize;
            match visited.get_mut(i) {
                Some(seen) if !*seen => *seen = true,
                Some(_) if count => {
                    self.revisits += 1;
                    continue;
                }
                _ => continue,
            }
            self.parent[i] = parent;
            self.order.push(node);
            let parent_world = parent.map_or(DMat4::IDENTITY, |p| self.rest_world[p as usize]);
            self.rest_world[i] = parent_world * self.rest_local[i];
            for &c in children[i].iter().rev() {
                stack.push((c, Some(node)));
            }
        }
    }

    /// The scene's nodes, in the order the loader draws them (parents first).
    pub(crate) fn scene_order(&self) -> &[u32] {
        &self.order[..self.in_scene]
    }

    /// How many times the scene's walk reached a node it had visited already.
    pub(crate) fn revisits(&self) -> usize {
        self.revisits
    }

    /// The number of nodes.
    pub(crate) fn len(&self) -> usize {
        self.parent.len()
    }

    /// A node's rest world transform.
    pub(crate) fn rest_world(&self, node: usize) -> DMat4 {
        self.rest_world[node]
    }

    /// Every node's rest world transform.
    pub(crate) fn rest_worlds(&self) -> &[DMat4] {
        &self.rest_world
    }

    /// `node`'s parent, its parent's, and so on up to its root.
    pub(crate) fn ancestors(&self, node: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(self.parent[node], |&p| self.parent[p as usize]).map(|p| p as usize)
    }

    /// Every node's rest local transform, the start of every pose.
    pub(crate) fn rest_local(&self) -> &[DMat4] {
        &self.rest_local
    }

    /// A node's rest transform as TRS: the values a clip's channels replace.
    pub(crate) fn rest_trs(&self, node: usize) -> Trs {
        self.rest_trs[node]
    }

    /// Whether the file gives the node a matrix rather than TRS.
    pub(crate) fn has_matrix(&self, node: usize) -> bool {
        self.has_matrix[node]
    }

    /// Every node's world transform for the local transforms `local` (one per node),
    /// composed parent first exactly as the rest transforms are, so the rest locals
    /// give [`NodeTree::rest_world`] bit for bit.
    pub(crate) fn world(&self, local: &[DMat4]) -> Vec<DMat4> {
        let mut world = vec![DMat4::IDENTITY; self.len()];
        for &node in &self.order {
            let i = node as usize;
            let parent_world = self.parent[i].map_or(DMat4::IDENTITY, |p| world[p as usize]);
            world[i] = parent_world * local[i];
        }
        world
    }
}
