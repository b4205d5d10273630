//! Planning a frame: the graph (scaled for supersampling) becomes a [`Plan`] checked
//! against the limits, positions read as depth where a reader rebuilds them, chains of
//! pointwise nodes fused, values drawn from the mesh where that is cheaper, and the
//! regions neighbourhood passes are cut to; then the frame's memory is checked before
//! anything is allocated.

use std::collections::HashMap;

use crate::graph::{Endpoint, Graph};
use crate::plan::{Fusion, GroupLimits, Plan};
use crate::units::byte_size;

use super::background::off_model;
use super::float_targets::needs_packing;
use super::formats::{format_of, storage_class, texel_bytes};
use super::frame::FrameUniforms;
use super::kind::{KindCatalog, NodeKind};
use super::readback::padded_row_bytes;
use super::region::{model_region, small_triangles, Region};
use super::renderer::Renderer;
use super::retained::hash_of;
use super::supersample;
use super::RuntimeError;

/// The implementation of each node of a graph, by id.
pub type Kinds<'g> = HashMap<&'g str, &'static dyn NodeKind>;

/// A frame ready to encode: its plan, the kinds that run it, its uniforms, and the
/// version (camera, light, size, model) everything kept across frames is keyed by.
pub(super) struct FramePlan<'g> {
    pub(super) plan: Plan,
    pub(super) kinds: Kinds<'g>,
    pub(super) frame: FrameUniforms,
    pub(super) version: u64,
}

impl Renderer {
    /// The graph a supersampled frame runs (`supersample::scaled_graph`: pixel lengths
    /// scaled by the factor), after checking the adapter can hold its k×-sized targets;
    /// `None` at factor 1.
    pub(super) fn supersampled_graph(
        &self,
        graph: &Graph,
        roots: &[Endpoint],
        (width, height): (u32, u32),
    ) -> Result<Option<Graph>, RuntimeError> {
        let factor = self.supersample;
        if factor == 1 {
            return Ok(None);
        }
        let formats = roots.iter().filter_map(|r| {
            let node = graph.nodes.get(&r.node)?;
            let socket = node.spec.outputs.iter().find(|s| s.name == r.socket)?;
            Some(format_of(socket.ty))
        });
        supersample::check(&self.gpu, width, height, factor, formats)?;
        Ok(Some(supersample::scaled_graph(
            graph,
            &resolve_kinds(graph, self.kinds)?,
            factor,
        )))
    }

    /// Plans a `width`×`height` frame (already the supersampled size) of `graph`
    /// producing `roots`: see the module doc. The scene's frame uniforms are found
    /// before fusion, which moves or empties steps but never adds or removes one.
    pub(super) fn plan_frame<'g>(
        &mut self,
        graph: &'g Graph,
        roots: &[Endpoint],
        (width, height): (u32, u32),
    ) -> Result<FramePlan<'g>, RuntimeError> {
        let plan = Plan::build_for(
            graph,
            roots,
            width,
            height,
            self.gpu.max_texture_side,
            &storage_class,
        )?;
        let kinds = resolve_kinds(graph, self.kinds)?;
        plan.check_limits(self.limits, &|step| {
            kinds[step.node.as_str()].passes(&graph.nodes[&step.node].params)
        })?;
        let plan = positions_read_as_depth(graph, plan, &kinds);
        let mut frame = self.frame_uniforms(graph, &plan, &kinds, width, height)?;
        frame.supersample.x = self.supersample as f32;
        let version = hash_of(&(bytemuck::bytes_of(&frame), self.model_version));
        let plan = if self.fuse {
            self.fused_plan(graph, plan, &kinds, (&frame, version))
        } else {
            plan
        };
        self.check_memory(graph, &plan, &kinds)?;
        Ok(FramePlan {
            plan,
            kinds,
            frame,
            version,
        })
    }

    /// The plan with fusion: chains of pointwise nodes in one generated pass each, and
    /// the values the mesh gives drawn in them, unless the model's triangles are so
    /// small that loading the G-buffer is cheaper (`region::small_triangles`, which
    /// also needs the model's region). Without fusion every pass is full-screen, the
    /// plain path fused frames are tested against.
    fn fused_plan(
        &mut self,
        graph: &Graph,
        plan: Plan,
        kinds: &Kinds<'_>,
        (frame, version): (&FrameUniforms, u64),
    ) -> Plan {
        let float32 = self.gpu.targets.float32;
        let fusable = |id: &str| fusable(graph, kinds, float32, id);
        // Incremental frames re-run a group whole: in-trees keep a late slider short.
        let fusion = if self.incremental {
            Fusion::InTrees
        } else {
            Fusion::Shared
        };
        let stage = self.gpu.device.limits();
        let limits = GroupLimits::of_stage(
            stage.max_uniform_buffers_per_shader_stage,
            stage.max_sampled_textures_per_shader_stage,
        );
        let plan = plan.fused(&fusable, (fusion, limits), &storage_class);
        if self.model_regions.0 != version {
            self.model_regions = (version, HashMap::new());
        }
        let model = self.model_region(frame, 0);
        let drawn = values_drawn(graph, plan.clone(), kinds, float32);
        // Drawing every value a producer writes skips its pass (cel.ron's scene).
        let skips_a_pass = plan.steps.iter().zip(&drawn.steps).any(|(before, after)| {
            before.outputs.iter().any(Option::is_some) && after.outputs.iter().all(Option::is_none)
        });
        if small_triangles(&self.model, model, frame, skips_a_pass) {
            plan
        } else {
            drawn
        }
    }

    /// The model's region in `frame` grown by `grow` pixels, found once a frame version.
    pub(super) fn model_region(&mut self, frame: &FrameUniforms, grow: u32) -> Option<Region> {
        if let Some(&region) = self.model_regions.1.get(&grow) {
            return region;
        }
        let region = model_region(self.culled_shape(), frame, grow);
        self.model_regions.1.insert(grow, region);
        region
    }

    /// Refuses a frame whose textures and readback would exceed the memory budget or
    /// the adapter's largest buffer, before anything is allocated: at 16384² a look
    /// needs gigabytes, and running out mid-frame aborts the process.
    fn check_memory(
        &self,
        graph: &Graph,
        plan: &Plan,
        kinds: &Kinds<'_>,
    ) -> Result<(), RuntimeError> {
        let output = &plan.resources[plan.output];
        let (width, height) = (output.extent.width, output.extent.height);
        let textures = if self.incremental {
            plan.naive_bytes(texel_bytes)
        } else {
            plan.pooled_bytes(texel_bytes)
        };
        let scratch: u64 = plan
            .steps
            .iter()
            .map(|s| {
                let written: Vec<bool> = s.outputs.iter().map(Option::is_some).collect();
                kinds[s.node.as_str()].scratch_bytes(
                    &graph.nodes[&s.node].params,
                    &written,
                    width,
                    height,
                )
            })
            .max()
            .unwrap_or(0);
        // What is read back is the image at the output size: a supersampled frame's
        // output is filtered down first.
        let factor = self.supersample;
        let (out_width, out_height) = (width / factor, height / factor);
        let pixels = u64::from(out_width) * u64::from(out_height);
        let buffer = u64::from(padded_row_bytes(out_width, output.ty)) * u64::from(out_height);
        // A frame job has two frames on their way back (`in_flight.rs`): two copy
        // buffers, the image decoded from one (8-bit straight from the copy in a frame
        // job, but f32 RGBA for depth and positions and in `Renderer::render`: the 16
        // counts the larger) and its 8-bit form, and the 8-bit image of the frame
        // before with its PNG (at most about as large).
        let readback = 2 * buffer + pixels * (16 + 3 + 3 + 3);
        let total = textures + scratch + readback;
        let image = match factor {
            1 => format!("a {width}x{height} frame of this graph"),
            k => format!(
                "a {out_width}x{out_height} frame of this graph supersampled {k}× (rendered \
                 at {width}x{height})"
            ),
        };
        // The budget first: it is the user's own limit, and the one to raise.
        if total > self.memory_budget {
            return Err(RuntimeError::Memory(format!(
                "{image} needs about {} ({} of textures, {} of scratch \
                 targets, {} to read the image back), over the memory budget of {}. Render \
                 a smaller --size{} or raise --max-memory.",
                byte_size(total),
                byte_size(textures),
                byte_size(scratch),
                byte_size(readback),
                byte_size(self.memory_budget),
                if factor > 1 {
                    ", a lower --supersample"
                } else {
                    ""
                },
            )));
        }
        if buffer > self.gpu.max_buffer_size {
            // Sizes that round alike (2147483648 bytes against at most 2147483647 read
            // "2.00 GiB … at most 2.00 GiB") are given in bytes.
            let (needed, allowed) = match (byte_size(buffer), byte_size(self.gpu.max_buffer_size)) {
                (a, b) if a == b => (
                    format!("{buffer} bytes"),
                    format!("{} bytes", self.gpu.max_buffer_size),
                ),
                sizes => sizes,
            };
            return Err(RuntimeError::Memory(format!(
                "a {out_width}x{out_height} image needs a {needed} readback buffer; {} allows \
                 at most {allowed} in one buffer. Render a smaller --size.",
                self.gpu.describe(),
            )));
        }
        Ok(())
    }

    /// The frame uniforms from the live scene node (exactly one may feed the output).
    fn frame_uniforms(
        &self,
        graph: &Graph,
        plan: &Plan,
        kinds: &Kinds<'_>,
        width: u32,
        height: u32,
    ) -> Result<FrameUniforms, RuntimeError> {
        let mut found = Vec::new();
        for step in &plan.steps {
            let node = &graph.nodes[&step.node];
            if let Some(frame) =
                kinds[step.node.as_str()].frame_uniforms(&node.params, &self.model, width, height)
            {
                found.push((step.node.clone(), frame?));
            }
        }
        match found.len() {
            0 => Ok(FrameUniforms::empty(width, height)),
            1 => Ok(found.remove(0).1),
            _ => Err(RuntimeError::Graph(format!(
                "the output depends on {} scene nodes ({}); a graph renders one scene",
                found.len(),
                found
                    .iter()
                    .map(|(id, _)| id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }
    }
}

/// The plan with each position input a kind rebuilds
/// ([`KindHints::rebuilds_position`](super::KindHints::rebuilds_position)) reading its
/// producer's depth instead ([`Plan::positions_from_depth`]), as every frame plans it
/// before fusion. Public so tests plan as the runtime does.
pub fn positions_read_as_depth(graph: &Graph, plan: Plan, kinds: &Kinds<'_>) -> Plan {
    plan.positions_from_depth(
        graph,
        &|node, input| kinds[node].hints().rebuilds_position(input),
        &|position| {
            let socket = kinds[position.node.as_str()]
                .hints()
                .depth_of_position(&position.socket)?;
            Some(Endpoint {
                node: position.node.clone(),
                socket: socket.to_string(),
            })
        },
        &storage_class,
    )
}

/// The (fused) plan with the values a surface kind's producer has on the model, and one
/// value off it, drawn from the mesh by the generated passes that read them instead of
/// stored ([`Plan::drawn`]); the runtime takes it unless the model's triangles are small.
/// `float32`: the adapter renders 32-bit floats (else outputs that need packing stay
/// out of fused passes). Public so tests plan as the runtime does.
pub fn values_drawn(graph: &Graph, plan: Plan, kinds: &Kinds<'_>, float32: bool) -> Plan {
    let surface: Vec<bool> = (0..plan.resources.len())
        .map(|rid| {
            let producer = &graph.nodes[&plan.resources[rid].producer.node];
            kinds[producer.id.as_str()]
                .hints()
                .surface(&producer.params)
                && off_model(graph, &plan, kinds, rid).is_some()
        })
        .collect();
    plan.drawn(
        &|rid| surface[rid],
        &|id| fusable(graph, kinds, float32, id),
        &storage_class,
    )
}

/// Whether node `id` may run in a fused pass: a pointwise kind whose outputs need no
/// packing (GL's 32-bit floats keep their own pass).
pub fn fusable(graph: &Graph, kinds: &Kinds<'_>, float32: bool, id: &str) -> bool {
    kinds[id].pointwise().is_some()
        && graph.nodes[id]
            .spec
            .outputs
            .iter()
            .all(|o| !needs_packing(float32, format_of(o.ty)))
}

/// The scissor of each step of `plan`: for a kind with a [`KindHints::reach`](crate::runtime::KindHints::reach) whose
/// inputs all have regions (outputs of a kind constant off the model,
/// [`KindHints::constant_off_model`](crate::runtime::KindHints::constant_off_model), have the model's; a reaching kind's output has
/// its own), the model's region grown by the farthest of theirs plus its reach (every
/// region is the model's grown by some distance; `model_region` gives it for a
/// distance); `None` (full-screen) for every other step.
pub(super) fn step_regions(
    graph: &Graph,
    plan: &Plan,
    kinds: &Kinds<'_>,
    model_region: &mut dyn FnMut(u32) -> Option<Region>,
    frame: &FrameUniforms,
) -> Vec<Option<Region>> {
    let factor = frame.supersample.x.max(1.0) as u32;
    // How far beyond the model's pixels each resource can differ from its value off it.
    let mut distances: Vec<Option<u32>> = vec![None; plan.resources.len()];
    let mut steps = Vec::with_capacity(plan.steps.len());
    for step in &plan.steps {
        let node = &graph.nodes[&step.node];
        let kind = kinds[step.node.as_str()];
        let hints = kind.hints();
        let reach = hints.reach(&node.params, factor);
        let distance = if hints.constant_off_model {
            Some(0)
        } else {
            reach.and_then(|reach| {
                let inputs: Option<Vec<u32>> = step
                    .inputs
                    .iter()
                    .flatten()
                    .map(|rid| distances[*rid])
                    .collect();
                Some(inputs?.into_iter().max()? + reach)
            })
        };
        for rid in step.outputs.iter().flatten() {
            distances[*rid] = distance;
        }
        steps.push(
            distance
                .filter(|_| reach.is_some())
                .and_then(&mut *model_region),
        );
    }
    steps
}

/// The implementation of every node kind in the graph.
pub fn resolve_kinds<'g>(
    graph: &'g Graph,
    catalog: &dyn KindCatalog,
) -> Result<HashMap<&'g str, &'static dyn NodeKind>, RuntimeError> {
    graph
        .nodes
        .values()
        .map(|n| {
            catalog
                .implementation(n.spec.kind)
                .map(|k| (n.id.as_str(), k))
                .ok_or_else(|| RuntimeError::UnknownKind {
                    node: n.id.clone(),
                    kind: n.spec.kind.to_string(),
                })
        })
        .collect()
}
