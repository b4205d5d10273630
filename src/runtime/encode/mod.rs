//! Encoding a planned frame: a command encoder (submitted once at the end, and once
//! before where a uniform background must be read back), textures from the pool (one-shot
//! mode: the plan's aliased slots) or the retained cache (incremental mode), each step
//! encoded inside its own error scopes (`step.rs`: a node's own passes; `group.rs`: a
//! fused group's generated pass), then submitted, timed and checked.

mod group;
mod step;

use std::collections::{HashMap, HashSet};
use std::time::Instant;

use crate::graph::{Endpoint, Graph, SocketType};
use crate::plan::{Group, Plan, ResourceId, Step};

use super::background::{background_inputs, off_model, Backgrounds};
use super::error::{blame, ErrorScopes};
use super::finite::{can_be_non_finite, FiniteChecks};
use super::formats::format_of;
use super::frame::FrameTexture;
use super::frame::FrameUniforms;
use super::frame_plan::{fusable, step_regions, FramePlan};
use super::kind::Prepared;
use super::pass::{FrameParts, StepTimer};
use super::pool::{PooledTexture, TextureKey};
use super::profile::{frame_stats, take_timer, StepOutcome, Timestamps};
use super::region::Region;
use super::renderer::{Frame, Renderer};
use super::retained::{hash_of, node_key, texture_key};
use super::supersample;
use super::RuntimeError;

/// What one frame holds while it is being encoded.
pub(super) struct FrameState {
    /// One-shot mode: the pool texture behind each plan slot, while it lives.
    pub(super) slots: Vec<Option<PooledTexture>>,
    /// The texture behind each plan resource: its slot, or a retained node output.
    pub(super) textures: Vec<Option<(wgpu::Texture, wgpu::TextureView)>>,
    pub(super) timer: Option<Timestamps>,
    pub(super) encoder: wgpu::CommandEncoder,
    /// Passes encoded, and of those, float-target conversions.
    pub(super) passes: (u32, u32),
    /// The camera's depth of the model, drawn by the first covered pass that needs it
    /// (`PassContext::model_depth`) and tested by every later one.
    pub(super) model_depth: Option<PooledTexture>,
    /// Where each step draws (`runtime::region`); `None`: the whole frame.
    pub(super) regions: Vec<Option<Region>>,
    /// The outputs of uniform backgrounds ([`Generated::uniform_background`]) encoded
    /// this frame, with the value they hold off the model.
    pub(super) cleared: HashMap<ResourceId, wgpu::Color>,
    /// Where the steps that mark their ink ([`KindHints::marks`](crate::runtime::KindHints::marks)) marked it, by output.
    pub(super) marks: HashMap<ResourceId, PooledTexture>,
    /// The resources a fused group's background varies with ([`background_inputs`]):
    /// only for those does a step that can mark its ink mark it.
    pub(super) backdrop_inputs: HashSet<ResourceId>,
}

/// What the step loop of a frame carries from step to step besides the state: the
/// checks of float outputs, what each step did, and each node's cache key.
struct StepLog<'g> {
    finite: Option<FiniteChecks>,
    outcomes: Vec<StepOutcome>,
    keys: HashMap<&'g str, u64>,
}

/// What a step's inputs and a covered pass's backdrop are looked up in while the frame
/// lends its parts to a pass context.
struct Lookups<'a> {
    neutral: &'a HashMap<SocketType, wgpu::TextureView>,
    textures: &'a [Option<(wgpu::Texture, wgpu::TextureView)>],
    marks: &'a HashMap<ResourceId, PooledTexture>,
    backgrounds: &'a Backgrounds,
}

impl Lookups<'_> {
    /// The texture of plan resource `rid`, produced by an earlier step.
    fn texture(&self, rid: ResourceId) -> &wgpu::TextureView {
        produced(self.textures, rid)
    }
}

/// The view of plan resource `rid` in a frame's textures, produced by an earlier step.
fn produced(
    textures: &[Option<(wgpu::Texture, wgpu::TextureView)>],
    rid: ResourceId,
) -> &wgpu::TextureView {
    &textures[rid]
        .as_ref()
        .expect("inputs are produced by earlier steps")
        .1
}

impl Renderer {
    /// The frame's share of a pass context for step `index` (`timed`: it may open or
    /// close the step's timing, which the step's first and last passes do), and what
    /// its inputs are looked up in.
    fn frame_parts<'a>(
        &'a mut self,
        state: &'a mut FrameState,
        frame: &'a FrameUniforms,
        (index, timed): (usize, bool),
    ) -> (FrameParts<'a>, Lookups<'a>) {
        let (passes, conversion_passes) = &mut state.passes;
        (
            FrameParts {
                gpu: &self.gpu,
                encoder: &mut state.encoder,
                frame_bind_group: &self.frame_bind_group,
                frame_layout: &self.frame_layout,
                frame,
                scene: &self.scene,
                pipelines: &mut self.pipelines,
                pool: &mut self.pool,
                images: &mut self.images,
                passes,
                conversion_passes,
                model_depth: &mut state.model_depth,
                timer: state.timer.as_ref().filter(|_| timed).map(|t| StepTimer {
                    queries: &t.queries,
                    begin: index as u32 * 2,
                }),
            },
            Lookups {
                neutral: &self.neutral,
                textures: &state.textures,
                marks: &state.marks,
                backgrounds: &self.backgrounds,
            },
        )
    }

    /// Encodes, submits and times a planned frame of `graph` producing `roots` at the
    /// output size `out` (the plan's divided by the supersampling factor), started at
    /// `started`; returns the roots' textures and the frame's statistics.
    pub(super) fn encode_frame(
        &mut self,
        graph: &Graph,
        roots: &[Endpoint],
        planned: FramePlan<'_>,
        out: (u32, u32),
        started: Instant,
    ) -> Result<Frame, RuntimeError> {
        self.frame_buffer
            .write(&self.gpu.queue, bytemuck::bytes_of(&planned.frame));
        if let Some(reason) = self.gpu.errors.lost() {
            return Err(RuntimeError::DeviceLost(reason));
        }
        self.retained.next_frame();
        // Errors of the frame as a whole (recording, submission) are caught here; those
        // of a node's pipelines and passes by the node's own scopes (`encode_step`).
        let frame_scope = ErrorScopes::push(&self.gpu.device);
        self.pool.reset_peak();
        let mut state = self.begin_frame(graph, &planned);
        let plan = &planned.plan;
        let mut log = StepLog {
            finite: self.check_finite.then(|| {
                let checks = plan
                    .resources
                    .iter()
                    .filter(|r| can_be_non_finite(r.ty))
                    .count();
                FiniteChecks::new(&self.gpu.device, checks)
            }),
            outcomes: Vec::with_capacity(plan.steps.len()),
            keys: HashMap::new(),
        };
        for index in 0..plan.steps.len() {
            if let Err(e) = self.run_step(index, graph, &planned, &mut state, &mut log) {
                // Nothing of this frame is submitted: forget what was claimed for it.
                let _ = frame_scope.pop();
                self.abandon(state);
                return Err(e);
            }
        }
        let mut outputs: Vec<FrameTexture> = plan
            .outputs
            .iter()
            .zip(roots)
            .map(|(rid, root)| {
                let (texture, view) = state.textures[*rid].clone().expect("roots are produced");
                FrameTexture {
                    socket: root.clone(),
                    ty: plan.resources[*rid].ty,
                    texture,
                    view,
                }
            })
            .collect();
        if self.supersample > 1 {
            if let Err(e) = self.filter_down(&mut outputs, out, &mut state) {
                let _ = frame_scope.pop();
                self.abandon(state);
                return Err(e);
            }
        }
        let mut stats = self.finish_frame((graph, &planned), state, log, frame_scope, started)?;
        stats.size = [out.0, out.1];
        Ok(Frame { outputs, stats })
    }

    /// A frame's state before its first step: fresh slots, the query set, the encoder,
    /// the model depth kept from the last frame where camera, model and size are the same,
    /// and where each step draws.
    fn begin_frame(&mut self, graph: &Graph, planned: &FramePlan<'_>) -> FrameState {
        let (plan, kinds) = (&planned.plan, &planned.kinds);
        let mut state = FrameState {
            slots: plan.slots.iter().map(|_| None).collect(),
            textures: vec![None; plan.resources.len()],
            timer: take_timer(
                &mut self.timestamps,
                &self.gpu,
                self.profile,
                plan.steps.len() as u32,
            ),
            encoder: self
                .gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("frame.encoder"),
                }),
            passes: (0, 0),
            model_depth: match self.kept_model_depth.take() {
                Some((version, depth)) if version == planned.version => Some(depth),
                Some((_, stale)) => {
                    self.pool.release(stale);
                    None
                }
                None => None,
            },
            regions: Vec::new(),
            cleared: HashMap::new(),
            marks: HashMap::new(),
            backdrop_inputs: plan
                .groups
                .iter()
                .flat_map(|group| background_inputs(graph, plan, kinds, group))
                .collect(),
        };
        state.regions = if self.fuse {
            let frame = &planned.frame;
            step_regions(
                graph,
                plan,
                kinds,
                &mut |grow| self.model_region(frame, grow),
                frame,
            )
        } else {
            vec![None; plan.steps.len()]
        };
        state
    }

    /// Step `index`: its cache key; reused where incremental mode kept its outputs
    /// under it, else encoded (a fused group at its root, a pointwise node that reads
    /// values constant off the model as a covered pass of its own, any other node by
    /// its kind) and its outputs checked where asked.
    fn run_step<'g>(
        &mut self,
        index: usize,
        graph: &'g Graph,
        planned: &FramePlan<'_>,
        state: &mut FrameState,
        log: &mut StepLog<'g>,
    ) -> Result<(), RuntimeError> {
        let (plan, kinds, frame) = (&planned.plan, &planned.kinds, &planned.frame);
        let step_started = Instant::now();
        let step = &plan.steps[index];
        let node = &graph.nodes[&step.node];
        let kind = kinds[step.node.as_str()];
        let uniform = kind.uniform(&node.params);
        let key = node_key(
            node,
            graph.base_dir.as_deref(),
            &uniform,
            planned.version,
            step,
            plan,
            &log.keys,
        );
        log.keys.insert(node.id.as_str(), key);
        let group = plan.group_of(index);
        // A fused group runs at its root, under the hash of its members' keys.
        let key = match group.map(|g| &plan.groups[g]) {
            Some(g) if index != g.root() => {
                self.drop_cache(|id| id == step.node);
                log.outcomes.push(StepOutcome {
                    cached: false,
                    drew: false,
                    cpu_ms: step_started.elapsed().as_secs_f64() * 1e3,
                    group,
                });
                return Ok(());
            }
            Some(g) => hash_of(
                &g.members
                    .clone()
                    .map(|i| log.keys[plan.steps[i].node.as_str()])
                    .collect::<Vec<u64>>(),
            ),
            None => key,
        };
        let cached = self.incremental && self.retained.reuse(step, key, &mut state.textures);
        let passes_before = state.passes.0;
        if let Some(g) = group {
            for outcome in &mut log.outcomes[plan.groups[g].members.start..] {
                outcome.cached = cached;
            }
        }
        if !cached {
            let written = if self.incremental {
                self.retained.claim(
                    (&mut self.pool, &self.gpu.device),
                    (step, node),
                    plan,
                    key,
                    &mut state.textures,
                )
            } else {
                self.claim_slots(index, step, plan, state)
            };
            // A pointwise node alone that reads values constant off the model runs
            // as a generated pass too, to shade the model's pixels only.
            let alone = Group {
                members: index..index + 1,
            };
            let covered = self.fuse
                && fusable(graph, kinds, self.gpu.targets.float32, &step.node)
                && step
                    .inputs
                    .iter()
                    .flatten()
                    .any(|rid| off_model(graph, plan, kinds, *rid).is_some());
            let encoded = match group {
                Some(g) => self.encode_group(
                    (index, &plan.groups[g], key),
                    (graph, plan, kinds),
                    frame,
                    &written,
                    state,
                ),
                None if covered => self.encode_group(
                    (index, &alone, key),
                    (graph, plan, kinds),
                    frame,
                    &written,
                    state,
                ),
                None => self.encode_step(
                    (plan, index, state.regions[index]),
                    (node, kind),
                    &uniform,
                    frame,
                    graph.base_dir.as_deref(),
                    &written,
                    state,
                ),
            };
            let checked = match (&mut log.finite, &encoded) {
                (Some(checks), Ok(())) => self.check_outputs(checks, step, plan, state),
                _ => Ok(()),
            };
            encoded.and(checked)?;
            self.release_slots_after(index, plan, &mut state.slots);
        }
        log.outcomes.push(StepOutcome {
            cached,
            drew: state.passes.0 > passes_before,
            cpu_ms: step_started.elapsed().as_secs_f64() * 1e3,
            group,
        });
        Ok(())
    }

    /// Submits the frame, keeps its model depth, gives its slots back, and waits for its
    /// timings (a profiled frame waits for the GPU here: its time is to completion, as
    /// a peer's gl.finish(); one without queries returns once submitted); then the
    /// float checks, eviction and the statistics.
    fn finish_frame(
        &mut self,
        (graph, planned): (&Graph, &FramePlan<'_>),
        mut state: FrameState,
        log: StepLog<'_>,
        frame_scope: ErrorScopes,
        started: Instant,
    ) -> Result<super::FrameStats, RuntimeError> {
        let plan = &planned.plan;
        if let Some(t) = &state.timer {
            t.resolve(&mut state.encoder);
        }
        self.gpu.queue.submit([state.encoder.finish()]);
        self.pipelines.end_frame();
        self.kept_model_depth = state.model_depth.map(|depth| (planned.version, depth));
        state
            .slots
            .into_iter()
            .flatten()
            .chain(state.marks.into_values())
            .for_each(|t| self.pool.release(t));
        if let Some(message) = frame_scope.pop() {
            self.drop_cache(|_| true);
            return Err(blame(message, plan));
        }
        let gpu_ms = match &state.timer {
            Some(t) => t.read(&self.gpu),
            None => Ok(vec![None; plan.steps.len()]),
        };
        self.check_device(plan)?;
        let gpu_ms = gpu_ms?;
        if let Some(checks) = log.finite {
            checks.verify(&self.gpu.device, &self.gpu.queue)?;
        }
        // An unprofiled frame took none: the query set stays for the next profiled one.
        if let Some(timer) = state.timer {
            self.timestamps = Some(timer);
        }
        self.retained.evict(&mut self.pool);
        let peak = self.pool.peak_bytes();
        Ok(frame_stats(
            (&self.gpu, self.pool.scratch_bytes()),
            graph,
            plan,
            &gpu_ms,
            &log.outcomes,
            state.passes,
            peak,
            started,
        ))
    }
    /// Supersampling: replaces each k×-sized output by its box-filtered copy at the
    /// output size, kept until the next frame.
    fn filter_down(
        &mut self,
        outputs: &mut [FrameTexture],
        (width, height): (u32, u32),
        state: &mut FrameState,
    ) -> Result<(), RuntimeError> {
        for output in outputs {
            let format = format_of(output.ty);
            let small = self.pool.acquire(
                &self.gpu.device,
                TextureKey {
                    format,
                    width,
                    height,
                },
            );
            supersample::downsample(
                &self.gpu,
                &mut self.pipelines,
                &mut state.encoder,
                (&output.view, &small.view),
                format,
                self.supersample,
            )?;
            state.passes.0 += 1;
            output.texture = small.texture.clone();
            output.view = small.view.clone();
            self.downsampled.push(small);
        }
        Ok(())
    }

    /// One-shot mode: pool slots taken at their first write; returns the views the pass
    /// writes, per output socket.
    fn claim_slots(
        &mut self,
        index: usize,
        step: &Step,
        plan: &Plan,
        state: &mut FrameState,
    ) -> Vec<Option<wgpu::TextureView>> {
        for (slot, texture) in plan
            .slots
            .iter()
            .zip(state.slots.iter_mut())
            .filter(|(s, _)| s.first_use == index)
        {
            *texture = Some(
                self.pool
                    .acquire(&self.gpu.device, texture_key(slot.ty, slot.extent)),
            );
        }
        step.outputs
            .iter()
            .map(|rid| {
                rid.map(|rid| {
                    let t = state.slots[plan.resources[rid].slot]
                        .as_ref()
                        .expect("slot acquired at its first use");
                    state.textures[rid] = Some((t.texture.clone(), t.view.clone()));
                    t.view.clone()
                })
            })
            .collect()
    }

    /// One-shot mode: slots whose last reader was step `index` go back to the pool.
    fn release_slots_after(
        &mut self,
        index: usize,
        plan: &Plan,
        slots: &mut [Option<PooledTexture>],
    ) {
        for (slot, texture) in plan.slots.iter().zip(slots.iter_mut()) {
            if slot.last_use == index {
                if let Some(t) = texture.take() {
                    self.pool.release(t);
                }
            }
        }
    }

    /// A frame-sized texture for each of `rids`, of its format, to be cleared to 0: what
    /// a region-drawn step's output holds off its region.
    pub(super) fn zeros(
        &mut self,
        rids: &[ResourceId],
        plan: &Plan,
        frame: &FrameUniforms,
    ) -> HashMap<ResourceId, PooledTexture> {
        rids.iter()
            .map(|rid| {
                let key = TextureKey {
                    format: format_of(plan.resources[*rid].ty),
                    width: frame.size.x as u32,
                    height: frame.size.y as u32,
                };
                (*rid, self.pool.acquire(&self.gpu.device, key))
            })
            .collect()
    }

    /// Returns the scratch textures of members' `prepare` to the pool.
    pub(super) fn release_prepared(&mut self, prepared: Vec<Prepared>) {
        for texture in prepared.into_iter().flat_map(|p| p.scratch) {
            self.pool.release(texture);
        }
    }

    /// Gives back what a frame that failed had claimed.
    fn abandon(&mut self, state: FrameState) {
        self.drop_cache(|_| true);
        state
            .slots
            .into_iter()
            .flatten()
            .chain(state.model_depth)
            .chain(state.marks.into_values())
            .for_each(|t| self.pool.release(t));
    }

    /// Errors wgpu reported outside the scopes (e.g. while waiting) and device loss.
    fn check_device(&mut self, plan: &Plan) -> Result<(), RuntimeError> {
        if let Some(message) = self.gpu.errors.take().into_iter().next() {
            self.drop_cache(|_| true);
            return Err(blame(message, plan));
        }
        if let Some(reason) = self.gpu.errors.lost() {
            self.drop_cache(|_| true);
            return Err(RuntimeError::DeviceLost(reason));
        }
        Ok(())
    }
}
