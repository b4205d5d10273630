//! A model that moves: which clip plays and at what time, and who poses it. Poses are
//! skinned on the GPU (`skinning.rs`: a compute pass writes the vertex buffer) where
//! the adapter runs compute passes, else on the CPU, in `f64`, by the model's
//! [`Motion`](crate::scene::Motion) (the formula its tests check in closed form), the
//! posed vertices written over the vertex buffer. The GPU pose agrees with the CPU's to
//! `f32` rounding (tests/motion.rs reads it back). A pose the GPU wrote is never on the
//! CPU: the frame's culling then projects boxes that hold it ([`Playback::pose_boxes`]).
//!
//! What time changes and nothing else re-runs: a new pose bumps the model's version,
//! which is in every node's cache key and in the keys of the kept light map, model
//! depth and silhouette coverage, so the geometry, the shadow map and what depends on
//! them redraw; the paper grain and the pipelines stay. The same time twice is no
//! change.

use crate::scene::{Aabb, Model, Vertex};

use super::gpu_scene::GpuScene;
use super::pipelines::PipelineCache;
use super::skinning::GpuSkin;
use super::{Gpu, RuntimeError};

/// The clip being played and the time shown.
#[derive(Debug, Default)]
pub struct Playback {
    /// The clip (an index into the model's [`Motion::clips`](crate::scene::Motion::clips)),
    /// `None`: the rest pose.
    pub clip: Option<usize>,
    /// The rate the clip is framed at (`Model::moving_extent`).
    pub fps: f32,
    /// Seconds from the clip's start.
    pub time: f32,
    /// Who poses the model, chosen at the first pose.
    poser: Option<Poser>,
}

/// Who poses the model.
enum Poser {
    /// The GPU's skinning pass.
    Gpu(Box<GpuSkin>),
    /// The CPU, because the GPU cannot (why), with the last pose's vertices before they
    /// replace the model's (kept, so a pose a frame allocates nothing).
    Cpu(String, Vec<Vertex>),
}

impl std::fmt::Debug for Poser {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Poser::Gpu(_) => "Gpu",
            Poser::Cpu(..) => "Cpu",
        })
    }
}

/// Where a model's poses are computed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PosedOn {
    /// Nothing posed yet (no clip chosen, or a model without motion).
    Nothing,
    /// The GPU's skinning pass.
    Gpu,
    /// The CPU, and why the GPU does not.
    Cpu(String),
}

/// What posing writes to: the device, its pipelines and the model's buffers.
pub(super) struct PoseTarget<'a> {
    pub(super) gpu: &'a Gpu,
    pub(super) pipelines: &'a mut PipelineCache,
    pub(super) scene: &'a mut GpuScene,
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
        target: PoseTarget<'_>,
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
        if let (None, Some(motion)) = (&self.poser, &model.motion) {
            let skin = GpuSkin::new(target.gpu, target.pipelines, target.scene, model, motion)?;
            self.poser = Some(match skin {
                Ok(skin) => Poser::Gpu(Box::new(skin)),
                Err(why) => Poser::Cpu(why, Vec::new()),
            });
        }
        Ok(match self.pose(target, model) {
            true => Change::Pose,
            false => Change::Framing,
        })
    }

    /// Shows time `seconds` of the clip playing; nothing without one. Returns whether
    /// the vertices changed.
    pub(super) fn seek(&mut self, target: PoseTarget<'_>, model: &mut Model, seconds: f32) -> bool {
        if self.time == seconds || self.clip.is_none() {
            return false;
        }
        self.time = seconds;
        self.pose(target, model)
    }

    /// Where the poses are computed.
    pub fn posed_on(&self) -> PosedOn {
        match &self.poser {
            None => PosedOn::Nothing,
            Some(Poser::Gpu(_)) => PosedOn::Gpu,
            Some(Poser::Cpu(why, _)) => PosedOn::Cpu(why.clone()),
        }
    }

    /// Boxes whose union holds the pose the GPU last wrote, which the model's vertices
    /// are not; `None` where they are the pose drawn.
    pub(super) fn pose_boxes(&self) -> Option<&[Aabb]> {
        match &self.poser {
            Some(Poser::Gpu(skin)) if !skin.boxes().is_empty() => Some(skin.boxes()),
            _ => None,
        }
    }

    /// Poses the vertex buffer as this playback says, with the poser [`Playback::play`]
    /// chose; whether the pose changed.
    fn pose(&mut self, target: PoseTarget<'_>, model: &mut Model) -> bool {
        let Some(motion) = &model.motion else {
            return false;
        };
        match &mut self.poser {
            Some(Poser::Gpu(skin)) => {
                let moved = skin.pose(target.gpu, motion, self.clip, self.time);
                if moved {
                    target.scene.posed();
                }
                moved
            }
            Some(Poser::Cpu(_, posed)) => {
                motion.pose_into(self.clip, self.time, posed);
                let moved = *posed != model.vertices;
                if moved {
                    std::mem::swap(posed, &mut model.vertices);
                    target
                        .scene
                        .write_vertices(&target.gpu.queue, &model.vertices);
                }
                moved
            }
            None => false,
        }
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
