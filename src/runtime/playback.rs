//! A model that moves: which clip plays and at what time. Posing is done on the CPU, in
//! `f64`, by the model's [`Motion`](crate::scene::Motion) (the formula its tests check
//! in closed form), and the posed vertices are written over the model's vertex buffer:
//! the frame's culling (the model's screen region, whether it is in view, whether its
//! triangles are small) projects the posed triangles on the CPU every frame anyway, so
//! a GPU skinning pass would be a second copy of the same formula whose result the CPU
//! still needs. A pose costs one evaluation of the node tree and one pass over the
//! vertices (the Fox: 1 728 vertices, 24 joints).
//!
//! What time changes and nothing else re-runs: a new pose bumps the model's version,
//! which is in every node's cache key and in the keys of the kept light map, model
//! depth and silhouette coverage, so the geometry, the shadow map and what depends on
//! them redraw; the paper grain and the pipelines stay. The same time twice is no
//! change.

use crate::scene::{Model, Vertex};

use super::RuntimeError;

/// The clip being played and the time shown.
#[derive(Clone, Debug, Default)]
pub struct Playback {
    /// The clip (an index into the model's [`Motion::clips`](crate::scene::Motion::clips)),
    /// `None`: the rest pose.
    pub clip: Option<usize>,
    /// The rate the clip is framed at (`Model::moving_extent`).
    pub fps: f32,
    /// Seconds from the clip's start.
    pub time: f32,
    /// The last pose's vertices before they replace the model's (kept, so a pose a frame
    /// allocates nothing).
    posed: Vec<Vertex>,
}

/// What [`Playback::play`] changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Change {
    /// Nothing: the clip and rate were playing already.
    None,
    /// The framing, not the vertices (the first pose is the one shown).
    Framing,
    /// The framing and the vertices.
    Pose,
}

impl Playback {
    /// Plays `clip` of `model`'s motion (`None`: the rest pose) from time 0, framing
    /// every pose of it sampled at `fps` (`Model::moving_extent`, computed once here);
    /// the clip and rate already playing keep their time. A model without motion, or a
    /// clip past its clips, is an error naming the clips there are.
    pub(super) fn play(
        &mut self,
        model: &mut Model,
        clip: Option<usize>,
        fps: f32,
    ) -> Result<Change, RuntimeError> {
        if clip == self.clip && (clip.is_none() || fps == self.fps) {
            return Ok(Change::None);
        }
        if let Some(index) = clip {
            let clips = model.motion.as_ref().map(|m| m.clips()).unwrap_or_default();
            if index >= clips.len() {
                return Err(RuntimeError::Setting(no_such_clip(
                    &model.name,
                    &index.to_string(),
                    clips,
                )));
            }
        }
        model.moving_extent = match (&model.motion, clip) {
            (Some(motion), Some(_)) => Some(motion.clip_extent(clip, fps)),
            _ => None,
        };
        (self.clip, self.fps, self.time) = (clip, fps, 0.0);
        Ok(match self.pose(model) {
            true => Change::Pose,
            false => Change::Framing,
        })
    }

    /// Shows time `seconds` of the clip playing; nothing without one. Returns whether
    /// the vertices changed.
    pub(super) fn seek(&mut self, model: &mut Model, seconds: f32) -> bool {
        if self.time == seconds || self.clip.is_none() {
            return false;
        }
        self.time = seconds;
        self.pose(model)
    }

    /// Poses `model`'s vertices as this playback says; whether they changed.
    fn pose(&mut self, model: &mut Model) -> bool {
        let Some(motion) = &model.motion else {
            return false;
        };
        motion.pose_into(self.clip, self.time, &mut self.posed);
        if self.posed == model.vertices {
            return false;
        }
        std::mem::swap(&mut self.posed, &mut model.vertices);
        true
    }
}

/// The error for a clip `asked` that `model` does not have, listing those it has.
pub fn no_such_clip(model: &str, asked: &str, clips: &[crate::scene::ClipInfo]) -> String {
    if clips.is_empty() {
        return format!("{model} has no animation clips, so there is no clip {asked} to play");
    }
    let names: Vec<String> = clips
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{i}: \"{}\" ({:.2} s)", c.name, c.duration))
        .collect();
    format!(
        "{model} has no clip {asked}; its clips are {}",
        names.join(", ")
    )
}
