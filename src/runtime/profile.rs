//! What a frame cost: GPU timestamps per step where the adapter has them (a begin and
//! an end query each, resolved and read back with the frame), and the frame's
//! statistics ([`FrameStats`]: each node's state and times, passes, texture memory).

use std::time::Instant;

use crate::graph::Graph;
use crate::plan::{NodeState, Plan, Step};

use super::formats::texel_bytes;
use super::gpu::Gpu;
use super::readback::map_read;
use super::stats::{FrameStats, NodeStats, StepState};
use super::RuntimeError;

/// What happened to one step this frame.
pub(super) struct StepOutcome {
    pub(super) cached: bool,
    /// It recorded a pass (a scene whose values are all drawn records none).
    pub(super) drew: bool,
    pub(super) cpu_ms: f64,
    /// The fused group the step ran in.
    pub(super) group: Option<usize>,
}

/// Begin/end timestamps for every step of a frame.
pub(super) struct Timestamps {
    pub(super) queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    count: u32,
}

impl Timestamps {
    /// Queries needed for `steps` steps (a begin and an end each).
    pub(super) fn count_for(steps: u32) -> u32 {
        (steps * 2).max(2)
    }

    pub(super) fn new(device: &wgpu::Device, steps: u32) -> Self {
        let count = Self::count_for(steps);
        let bytes = u64::from(count) * 8;
        Timestamps {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("frame.timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame.timestamps.resolve"),
                size: bytes,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            read: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame.timestamps.read"),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            count,
        }
    }

    pub(super) fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..self.count, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, u64::from(self.count) * 8);
    }

    /// Milliseconds per step (begin to end query).
    pub(super) fn read(&self, gpu: &Gpu) -> Result<Vec<Option<f64>>, RuntimeError> {
        let bytes = map_read(&gpu.device, &self.read)?;
        let ticks: Vec<u64> = bytes
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        let period = f64::from(gpu.queue.get_timestamp_period());
        Ok(ticks
            .chunks_exact(2)
            .map(|pair| (pair[1] > pair[0]).then(|| (pair[1] - pair[0]) as f64 * period / 1e6))
            .collect())
    }
}

/// The query set of a frame of `steps` steps when it is profiled: `kept` (query sets
/// are kept between frames of the same shape) or a new one.
pub(super) fn take_timer(
    kept: &mut Option<Timestamps>,
    gpu: &Gpu,
    profile: bool,
    steps: u32,
) -> Option<Timestamps> {
    (gpu.timestamps && profile).then(|| match kept.take() {
        Some(t) if t.count == Timestamps::count_for(steps) => t,
        _ => Timestamps::new(&gpu.device, steps),
    })
}

/// The frame's statistics: each step's state and times, then the nodes that did not
/// run (culled, bypassed), with the frame's passes and texture memory.
#[allow(clippy::too_many_arguments)]
pub(super) fn frame_stats(
    (gpu, scratch_bytes): (&Gpu, u64),
    graph: &Graph,
    plan: &Plan,
    gpu_ms: &[Option<f64>],
    outcomes: &[StepOutcome],
    (passes, conversion_passes): (u32, u32),
    peak: u64,
    started: Instant,
) -> FrameStats {
    let mut nodes: Vec<NodeStats> = plan
        .steps
        .iter()
        .enumerate()
        .map(|(i, step)| {
            let group = outcomes[i].group;
            // A group's time is measured at its root; its other members write nothing.
            let (timed, outputs) = match group.map(|g| &plan.groups[g]) {
                Some(g) if i != g.root() => (g.root(), Vec::new()),
                _ => (i, written_outputs(graph, step)),
            };
            NodeStats {
                id: step.node.clone(),
                kind: graph.nodes[&step.node].spec.kind.to_string(),
                state: if outcomes[i].cached {
                    StepState::Cached
                } else if group.is_some() {
                    StepState::Fused
                } else {
                    StepState::Ran
                },
                group,
                gpu_ms: if outcomes[i].cached || !outcomes[timed].drew {
                    None
                } else {
                    gpu_ms[timed]
                },
                outputs,
                cpu_ms: outcomes[i].cpu_ms,
            }
        })
        .collect();
    nodes.extend(
        plan.states
            .iter()
            .filter(|(_, s)| **s != NodeState::Run)
            .map(|(id, state)| NodeStats {
                id: id.clone(),
                kind: graph.nodes[id].spec.kind.to_string(),
                state: (*state).into(),
                group: None,
                gpu_ms: None,
                cpu_ms: 0.0,
                outputs: Vec::new(),
            }),
    );
    FrameStats {
        adapter: gpu.info.name.clone(),
        backend: gpu.info.backend.to_string(),
        size: [
            plan.resources[plan.output].extent.width,
            plan.resources[plan.output].extent.height,
        ],
        nodes,
        passes,
        conversion_passes,
        peak_texture_bytes: peak,
        naive_texture_bytes: plan.naive_bytes(texel_bytes) + scratch_bytes,
        frame_ms: started.elapsed().as_secs_f64() * 1e3,
    }
}

/// Names of the output sockets a step writes (those somebody reads).
fn written_outputs(graph: &Graph, step: &Step) -> Vec<String> {
    let spec = graph.nodes[&step.node].spec;
    spec.outputs
        .iter()
        .zip(&step.outputs)
        .filter(|(_, rid)| rid.is_some())
        .map(|(s, _)| s.name.to_string())
        .collect()
}
