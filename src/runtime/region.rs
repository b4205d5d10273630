//! Where a frame's textures can differ from their value off the model: the rectangle
//! the model covers on screen, grown by the kernels that read it. A neighbourhood kind
//! whose output is 0 wherever its inputs are constant over its kernel
//! ([`NodeKind::reach`]) is drawn only over that rectangle (a scissor) and leaves the
//! rest to its clear, 0: on lavapipe a full-screen pass costs its shader on every
//! pixel, and the Fox's rectangle is about 40% of a 512² frame.

use glam::Vec4;

use crate::graph::Graph;
use crate::plan::Plan;
use crate::scene::Model;

use super::frame::FrameUniforms;
use super::node::NodeKind;
use std::collections::HashMap;

/// A pixel rectangle of the frame, `x0..x1` × `y0..y1`, never empty.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// The region grown by `by` pixels on every side, within a `width`×`height` frame.
    fn grown(self, by: u32, (width, height): (u32, u32)) -> Region {
        Region {
            x0: self.x0.saturating_sub(by),
            y0: self.y0.saturating_sub(by),
            x1: self.x1.saturating_add(by).min(width),
            y1: self.y1.saturating_add(by).min(height),
        }
    }

    /// The smallest region holding both.
    pub fn union(self, other: Region) -> Region {
        Region {
            x0: self.x0.min(other.x0),
            y0: self.y0.min(other.y0),
            x1: self.x1.max(other.x1),
            y1: self.y1.max(other.y1),
        }
    }

    /// The whole of `frame`.
    pub fn whole(frame: &FrameUniforms) -> Region {
        Region {
            x0: 0,
            y0: 0,
            x1: frame.size.x as u32,
            y1: frame.size.y as u32,
        }
    }

    /// `(x, y, width, height)`, as `set_scissor_rect` takes it.
    pub fn scissor(self) -> (u32, u32, u32, u32) {
        (self.x0, self.y0, self.x1 - self.x0, self.y1 - self.y0)
    }
}

/// The pixels the model can cover in `frame`: the bounding rectangle of its projected
/// vertices, one pixel wider on each side for rasterization's rounding. `None` where a
/// vertex is behind the camera's plane (its projection is no bound) or the model is
/// empty or off screen.
pub fn model_region(model: &Model, frame: &FrameUniforms) -> Option<Region> {
    let (width, height) = (frame.size.x, frame.size.y);
    let clip_from_model = frame.clip_from_view * frame.view_from_world * frame.world_from_model;
    let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
    for v in &model.vertices {
        let [x, y, z] = v.position;
        let clip = clip_from_model * Vec4::new(x, y, z, 1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        // NDC to pixels, y down.
        let px = (clip.x / clip.w * 0.5 + 0.5) * width;
        let py = (0.5 - clip.y / clip.w * 0.5) * height;
        lo = [lo[0].min(px), lo[1].min(py)];
        hi = [hi[0].max(px), hi[1].max(py)];
    }
    if !(lo[0] <= hi[0] && lo[1] <= hi[1]) {
        return None;
    }
    let clamp = |v: f32, max: f32| v.clamp(0.0, max) as u32;
    let region = Region {
        x0: clamp(lo[0].floor(), width),
        y0: clamp(lo[1].floor(), height),
        x1: clamp(hi[0].ceil(), width),
        y1: clamp(hi[1].ceil(), height),
    }
    .grown(1, (width as u32, height as u32));
    (region.x0 < region.x1 && region.y0 < region.y1).then_some(region)
}

/// The scissor of each step of `plan`: for a kind with a [`NodeKind::reach`] whose
/// inputs all have regions (outputs of a kind constant off the model,
/// [`NodeKind::constant_off_model`], have the model's; a reaching kind's output has
/// its own), the union of those grown by its reach; `None` (full-screen) for every
/// other step.
pub fn step_regions(
    graph: &Graph,
    plan: &Plan,
    kinds: &HashMap<&str, &'static dyn NodeKind>,
    model: Option<Region>,
    frame: &FrameUniforms,
) -> Vec<Option<Region>> {
    let size = (frame.size.x as u32, frame.size.y as u32);
    let factor = frame.supersample.x.max(1.0) as u32;
    let mut resources: Vec<Option<Region>> = vec![None; plan.resources.len()];
    let mut steps = Vec::with_capacity(plan.steps.len());
    for step in &plan.steps {
        let node = &graph.nodes[&step.node];
        let kind = kinds[step.node.as_str()];
        let region = if kind.constant_off_model() {
            model
        } else {
            kind.reach(&node.params, factor).and_then(|reach| {
                let inputs: Option<Vec<Region>> = step
                    .inputs
                    .iter()
                    .flatten()
                    .map(|rid| resources[*rid])
                    .collect();
                let union = inputs?.into_iter().reduce(Region::union)?;
                Some(union.grown(reach, size))
            })
        };
        for rid in step.outputs.iter().flatten() {
            resources[*rid] = region;
        }
        let reaching = kind.reach(&node.params, factor).is_some();
        steps.push(region.filter(|_| reaching));
    }
    steps
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::uv_sphere;

    #[test]
    fn the_model_region_bounds_its_projection_with_a_pixel_to_spare() {
        // Identity camera: the sphere of radius 0.5 covers NDC [-0.5, 0.5]², pixels
        // 25..75 of a 100² frame.
        let frame = FrameUniforms::empty(100, 100);
        let region = model_region(&uv_sphere(0.5, 32, 16), &frame).expect("on screen");
        assert_eq!(
            region,
            Region {
                x0: 24,
                y0: 24,
                x1: 76,
                y1: 76
            }
        );
        assert_eq!(region.grown(30, (100, 100)).scissor(), (0, 0, 100, 100));
        // A vertex behind the camera bounds nothing.
        let mut behind = frame;
        behind.clip_from_view.w_axis.w = -1.0;
        assert_eq!(model_region(&uv_sphere(0.5, 32, 16), &behind), None);
    }
}
