//! The model in time: glTF skins, morph targets and animations, kept with the
//! [`Model`](crate::scene::Model) as a [`Motion`] that poses it at any time of any
//! clip, in `f64` (the reference the GPU's skinning pass, `runtime/skinning.rs`, is
//! tested against, and what it falls back to), and gives that pass its palette.
//!
//! What a pose is (glTF 2.0 §3.7, §3.11, Appendix C):
//! - every node's local transform is its rest TRS with the clip's animated
//!   translation, rotation and scale in place of the rest ones, and its world transform
//!   its parent's times its local, so a clip that moves a node without a mesh moves
//!   what hangs below it;
//! - a skinned vertex is placed by linear blend skinning over every `JOINTS_n` /
//!   `WEIGHTS_n` set (weights normalised to sum 1), joint matrix
//!   `world(joint) · inverseBindMatrix`; the skinned mesh's own node transform is
//!   ignored, as the spec says; an unskinned vertex follows its node;
//! - morph targets displace positions and normals by the instance's weights (node
//!   `weights`, else mesh `weights`, animated by `weights` channels);
//! - normals are carried by the inverse transpose of the vertex's blended matrix and
//!   renormalised; flat-shaded primitives (no `NORMAL`) take each posed face's normal.
//!
//! With no clip, every node keeps its rest transform: that rest pose is what the
//! loader bakes into `Model::vertices`, so a skinned mesh is drawn as its joints place
//! it at rest (not as its raw bind-pose attributes placed by its node).
//!
//! Time: a clip runs from 0 to [`ClipInfo::duration`], the largest key time of its
//! channels, with the file's key times taken as they are (as three.js does; a clip
//! whose keys start later holds its first values until then). Before a channel's
//! first key it holds its first value, after its last its last: a time past the end
//! is the end.
//!
//! What is checked on load, and what it costs (see each file): broken channels are
//! dropped with a warning naming the animation, channel, node and property
//! (`repair`, `read_clips`), a skin that cannot be used leaves its mesh placed by its
//! node with a warning, bad joints and weights are warned about and left out (`skin`),
//! and everything read is bounded by a budget (`accessors::Budget`).
//!
//! Layout: `nodes` (the hierarchy, rest and posed), `clip` (sampling), `skin`
//! (palette and influences), `morph` (targets and weights), `pose` (evaluation), `reach`
//! (the box a pose can reach, for culling a pose the GPU drew), `load`
//! (the loader's side: [`RigBuilder`](load::RigBuilder)), `read_clips` and `repair`
//! (animations from the file), `accessors` (checked reads and the budget), `lists`.

mod accessors;
mod clip;
mod lists;
pub(crate) mod load;
mod morph;
pub(crate) mod nodes;
mod pose;
mod reach;
mod read_clips;
pub(crate) mod repair;
mod skin;

use glam::{DMat4, DVec3, Mat4, Vec3};

pub use lists::Lists;
pub use morph::MorphDelta;
pub use pose::Bindings;
pub use reach::Reach;
pub use skin::Influence;

use super::model::{Aabb, Extent, Vertex};
use clip::Clip;
use morph::MorphSlots;
use nodes::NodeTree;
use pose::{posed_vertices, PoseState};
use skin::Palette;

/// The most poses [`Motion::clip_bounds`] samples: a longer clip (or a higher frame
/// rate) is sampled at this many evenly spaced times, so a clip of absurd length
/// costs a bounded time.
pub const MAX_BOUNDS_FRAMES: usize = 10_000;

/// The most posed positions [`Motion::clip_extent`] keeps for framing (16 MiB).
pub const MAX_EXTENT_POINTS: usize = 1 << 20;

/// One clip (a glTF animation) as a caller lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipInfo {
    /// The animation's name, or "animation N" for an unnamed one (N its index in the
    /// file).
    pub name: String,
    /// Seconds: the time of the clip's last key. The clip runs from 0.
    pub duration: f32,
}

impl ClipInfo {
    /// The index of the first of `clips` called `name`: how a clip chosen by name (the
    /// command line's `--animation`, the editor's saved clip) is found.
    pub fn index_in(clips: &[ClipInfo], name: &str) -> Option<usize> {
        clips.iter().position(|c| c.name == name)
    }
}

/// The vertices of one pose.
#[derive(Clone, Debug)]
pub struct Posed {
    /// Same order and layout as [`Model::vertices`](crate::scene::Model::vertices),
    /// in the same recentred frame; positions finite, normals unit length.
    pub vertices: Vec<Vertex>,
    /// Their bounds.
    pub bounds: Aabb,
}

/// A model's skins, morph targets and clips: poses it at any time. Present on a
/// [`Model`](crate::scene::Model) (its `motion`) when the file has at least one clip
/// that can be played.
#[derive(Clone, Debug)]
pub struct Motion {
    tree: NodeTree,
    palette: Palette,
    slots: MorphSlots,
    bindings: Bindings,
    /// Flat-shaded triangles, final numbering and winding.
    flat_triangles: Vec<[u32; 3]>,
    clips: Vec<Clip>,
    infos: Vec<ClipInfo>,
    /// The rest pose, as the model has it: uvs, and fallbacks.
    rest: Vec<Vertex>,
    origin: DVec3,
}

impl Motion {
    /// The clips, in the file's order (indices for [`Motion::pose`]).
    pub fn clips(&self) -> &[ClipInfo] {
        &self.infos
    }

    /// The index of the first clip called `name`.
    pub fn clip_named(&self, name: &str) -> Option<usize> {
        ClipInfo::index_in(&self.infos, name)
    }

    /// The local transforms and morph weights at time `t` (seconds) of `clip`; the
    /// rest pose for `None` or an index past the clips.
    fn state(&self, clip: Option<usize>, t: f32) -> PoseState {
        let mut state = PoseState {
            local: self.tree.rest_local().to_vec(),
            weights: self.slots.rest().to_vec(),
        };
        if let Some(clip) = clip.and_then(|c| self.clips.get(c)) {
            clip.apply(f64::from(t), &self.tree, &self.slots, &mut state);
        }
        state
    }

    /// The world-space palette of a pose (`f64`).
    fn palette_of(&self, state: &PoseState) -> Vec<DMat4> {
        self.palette.matrices(&self.tree.world(&state.local), 0)
    }

    /// The model posed at time `t` (seconds) of `clip` (`None`: the rest pose, which
    /// is `Model::vertices`). Times before 0 or past the clip's duration hold the
    /// first or last values.
    pub fn pose(&self, clip: Option<usize>, t: f32) -> Posed {
        let mut vertices = Vec::with_capacity(self.rest.len());
        self.pose_into(clip, t, &mut vertices);
        let bounds = bounds_of(&vertices);
        Posed { vertices, bounds }
    }

    /// [`Motion::pose`] into `out` (cleared first), reusing its allocation from frame
    /// to frame.
    pub fn pose_into(&self, clip: Option<usize>, t: f32, out: &mut Vec<Vertex>) {
        let state = self.state(clip, t);
        let palette = self.palette_of(&state);
        posed_vertices(
            &self.bindings,
            &self.flat_triangles,
            &palette,
            &state.weights,
            self.origin,
            &self.rest,
            out,
        );
    }

    /// What the GPU's skinning pass uploads for this pose, from one evaluation of the
    /// node tree: the palette, one matrix per palette entry ([`Influence::matrix`])
    /// already carrying the recentring, so a vertex's position is
    /// `Σ wᵢ · M[mᵢ] · (local + Σ morph weight · delta)` in the model's recentred frame;
    /// and every morphed mesh instance's weights ([`MorphDelta::weight`] indexes them).
    pub fn palette_and_weights(&self, clip: Option<usize>, t: f32) -> (Vec<Mat4>, Vec<f32>) {
        let state = self.state(clip, t);
        let recentre = DMat4::from_translation(-self.origin);
        let palette = self
            .palette_of(&state)
            .into_iter()
            .map(|m| (recentre * m).as_mat4())
            .collect();
        let weights = state.weights.iter().map(|&w| w as f32).collect();
        (palette, weights)
    }

    /// The palette of [`Motion::palette_and_weights`].
    pub fn joint_matrices(&self, clip: Option<usize>, t: f32) -> Vec<Mat4> {
        self.palette_and_weights(clip, t).0
    }

    /// The morph weights of [`Motion::palette_and_weights`].
    pub fn morph_weights(&self, clip: Option<usize>, t: f32) -> Vec<f32> {
        self.palette_and_weights(clip, t).1
    }

    /// Each vertex's mesh-space data, influences and morph displacements.
    pub fn bindings(&self) -> &Bindings {
        &self.bindings
    }

    /// The flat-shaded triangles (final numbering): a posed one takes its face's
    /// normal, at each of its three vertices (which no other triangle shares).
    pub fn flat_triangles(&self) -> &[[u32; 3]] {
        &self.flat_triangles
    }

    /// The recentring of the model's frame ([`crate::scene::Model::origin`]), which the
    /// palette carries: where a vertex that follows no palette entry is drawn.
    pub fn recentre(&self) -> Mat4 {
        DMat4::from_translation(-self.origin).as_mat4()
    }

    /// Where the triangles `indices` (the model's) and each morph weight can reach:
    /// boxes that hold a pose without posing it ([`Reach::boxes`]).
    pub fn reach(&self, indices: &[u32]) -> Reach {
        Reach::of(&self.bindings, indices, self.slots.rest().len())
    }

    /// The box holding every pose of `clip` sampled at `fps` frames a second, from 0
    /// to its duration (both included): for framing a moving model once. More than
    /// [`MAX_BOUNDS_FRAMES`] frames are sampled at that many even steps; an `fps` that
    /// is not a positive number samples only the start and the end. `None` (or an
    /// index past the clips) gives the rest pose's bounds.
    pub fn clip_bounds(&self, clip: Option<usize>, fps: f32) -> Aabb {
        self.clip_extent(clip, fps).bounds
    }

    /// [`Motion::clip_bounds`] with the posed positions a `fit` framing projects: every
    /// sampled pose's vertices while they number at most [`MAX_EXTENT_POINTS`] in all,
    /// else those of evenly spaced poses (the bounds still hold every pose).
    pub fn clip_extent(&self, clip: Option<usize>, fps: f32) -> Extent {
        let rest_points = || self.rest.iter().map(|v| Vec3::from_array(v.position));
        let Some(info) = clip.and_then(|c| self.infos.get(c)) else {
            return Extent {
                bounds: bounds_of(&self.rest),
                points: rest_points().collect(),
            };
        };
        let duration = f64::from(info.duration);
        let fps = f64::from(fps);
        let steps = if fps > 0.0 && fps.is_finite() {
            (duration * fps)
                .ceil()
                .min(MAX_BOUNDS_FRAMES as f64 - 1.0)
                .max(1.0) as usize
        } else {
            1
        };
        let exact = fps > 0.0 && fps.is_finite() && (duration * fps).ceil() <= steps as f64;
        let kept_every = ((steps + 1) * self.rest.len())
            .div_ceil(MAX_EXTENT_POINTS)
            .max(1);
        let mut vertices = Vec::with_capacity(self.rest.len());
        let mut bounds: Option<Aabb> = None;
        let mut points = Vec::new();
        for i in 0..=steps {
            let t = if exact {
                (i as f64 / fps).min(duration)
            } else {
                duration * i as f64 / steps as f64
            };
            self.pose_into(clip, t as f32, &mut vertices);
            let b = bounds_of(&vertices);
            bounds = Some(bounds.map_or(b, |a| a.union(&b)));
            if i % kept_every == 0 || i == steps {
                points.extend(vertices.iter().map(|v| Vec3::from_array(v.position)));
            }
        }
        Extent {
            bounds: bounds.unwrap_or_else(|| bounds_of(&self.rest)),
            points,
        }
    }
}

fn bounds_of(vertices: &[Vertex]) -> Aabb {
    Aabb::from_points(vertices.iter().map(|v| glam::Vec3::from_array(v.position)))
        .unwrap_or(Aabb::new(glam::Vec3::ZERO, glam::Vec3::ZERO))
}
