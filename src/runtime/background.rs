//! The pixels of a covered pass off the model: its background. What it depends on
//! ([`background_inputs`]: paper at opacity 1 hides the lines below it there), the key
//! it is the same under ([`background_key`]), and the backgrounds kept between frames
//! ([`Backgrounds`]): one value per target (cleared, not drawn), or textures copied in
//! with only the region where inputs vary drawn again.

use std::collections::{HashMap, HashSet};

use crate::graph::Graph;
use crate::plan::{Group, Plan, ResourceId};

use super::frame::FrameUniforms;
use super::generate::{Binding, Generated};
use super::kind::NodeKind;
use super::pool::{PooledTexture, TextureKey, TexturePool};
use super::region::Region;
use super::retained::hash_of;

/// A covered pass being encoded: its code and group, and the graph, plan and kinds it
/// is of.
pub(super) type CoveredPass<'a> = (
    (&'a Generated, &'a Group),
    &'a Graph,
    &'a Plan,
    &'a HashMap<&'a str, &'static dyn NodeKind>,
);

/// How a covered pass's targets get the pixels off the model, as the renderer decides it
/// ([`Backgrounds::kept`]); `covered::Backdrop` is how the pass then draws it.
pub(super) enum Background {
    /// Cleared to one value each (a uniform background).
    Clear(Vec<wgpu::Color>),
    /// `fs_background` drawn on every pixel.
    Draw,
    /// Copied from the last [`KeptBackground`] (drawn into it first where `fresh`), with
    /// `fs_background` drawn again over `region`, where the `varying` inputs can be
    /// other than 0 this frame; only on the pixels a step marked (`FrameState::marks`)
    /// where one input varies and its producer marked it.
    Kept {
        region: Option<Region>,
        fresh: bool,
        varying: Vec<ResourceId>,
    },
}

/// A covered pass's background with the inputs that vary by region at 0, their value
/// off it, and the key it was drawn for ([`Renderer::background_key`]); `textures` (one
/// per written output) once that key was seen twice.
pub(super) struct KeptBackground {
    key: u64,
    pub(super) textures: Option<Vec<Option<PooledTexture>>>,
}

impl KeptBackground {
    /// Gives its textures back to `pool`.
    fn release(self, pool: &mut TexturePool) {
        for texture in self.textures.into_iter().flatten().flatten() {
            pool.release(texture);
        }
    }
}

/// The value of resource `rid` off the model, where its kind declares one constant there
/// ([`KindHints::off_model`](crate::runtime::KindHints::off_model)) and the frame runs one node of that kind (so its model is
/// the one a covered pass draws).
pub(super) fn off_model(
    graph: &Graph,
    plan: &Plan,
    kinds: &HashMap<&str, &'static dyn NodeKind>,
    rid: ResourceId,
) -> Option<[f32; 4]> {
    let producer = &plan.resources[rid].producer;
    kinds[producer.node.as_str()]
        .hints()
        .off_model(&producer.socket)
        .filter(|_| runs_alone(graph, plan, &producer.node))
}

/// Whether the frame runs no other node of `node`'s kind (a culled copy elsewhere in
/// the graph draws nothing): then a value it has off the model is that of the model
/// the frame's covered pass draws.
pub(super) fn runs_alone(graph: &Graph, plan: &Plan, node: &str) -> bool {
    let kind = graph.nodes[node].spec.kind;
    plan.steps
        .iter()
        .filter(|s| graph.nodes[&s.node].spec.kind == kind)
        .count()
        == 1
}

/// The resources what `group`'s pass writes off the model (its background) depends on:
/// those a member reads, itself or through a value made from it, through an input it
/// does not ignore there ([`KindHints::ignores_input`](crate::runtime::KindHints::ignores_input), given the inputs constant off the
/// model), on a path to the root's outputs. Paper at opacity 1 hides the lines below it
/// off the model, so sketch.ron's background does not vary with them.
pub(super) fn background_inputs(
    graph: &Graph,
    plan: &Plan,
    kinds: &HashMap<&str, &'static dyn NodeKind>,
    group: &Group,
) -> HashSet<ResourceId> {
    // For each value made in the pass, the resources read from outside it depends on.
    let mut sources: HashMap<ResourceId, HashSet<ResourceId>> = HashMap::new();
    for step in &plan.steps[group.members.clone()] {
        let kind = kinds[step.node.as_str()];
        let params = &graph.nodes[&step.node].params;
        let known: Vec<Option<[f32; 4]>> = step
            .inputs
            .iter()
            .map(|input| input.and_then(|r| off_model(graph, plan, kinds, r)))
            .collect();
        let mut depends = HashSet::new();
        for (index, input) in step.inputs.iter().enumerate() {
            let Some(rid) = input else { continue };
            if kind.hints().ignores_input(params, index, &known) {
                continue;
            }
            match sources.get(rid) {
                Some(made_from) => depends.extend(made_from.iter().copied()),
                None => {
                    depends.insert(*rid);
                }
            }
        }
        for rid in step.outputs.iter().flatten() {
            sources.insert(*rid, depends.clone());
        }
    }
    let root = &plan.steps[group.members.end - 1];
    root.outputs
        .iter()
        .flatten()
        .filter_map(|rid| sources.get(rid))
        .flatten()
        .copied()
        .collect()
}

/// How many uniform backgrounds [`Renderer`] keeps before it forgets them all (a
/// turntable makes a new one each frame).
const BACKGROUNDS_KEPT: usize = 64;

/// How many backgrounds that vary by pixel [`Renderer`] keeps (seen once, or drawn):
/// a few graphs or previews side by side; each drawn one holds a frame-sized texture
/// per output.
const KEPT_BACKGROUNDS: usize = 8;

/// The backgrounds of covered passes the renderer keeps between frames.
#[derive(Default)]
pub(super) struct Backgrounds {
    /// Uniform backgrounds ([`Generated::uniform_background`]) by the pass's cache key
    /// and targets: the colours its targets are cleared to.
    pub(super) uniform: HashMap<(u64, Vec<Option<wgpu::TextureFormat>>), Vec<wgpu::Color>>,
    /// Backgrounds that vary by pixel: the part off the region where the pass's inputs
    /// vary ([`KeptBackground`]), the most recently used [`KEPT_BACKGROUNDS`], last.
    pub(super) kept: Vec<KeptBackground>,
}

impl Backgrounds {
    /// Remembers a uniform background's values (forgetting all at [`BACKGROUNDS_KEPT`]:
    /// a turntable makes a new one each frame).
    pub(super) fn remember_uniform(
        &mut self,
        key: (u64, Vec<Option<wgpu::TextureFormat>>),
        clears: Vec<wgpu::Color>,
    ) {
        if self.uniform.len() >= BACKGROUNDS_KEPT {
            self.uniform.clear();
        }
        self.uniform.insert(key, clears);
    }

    /// Forgets every background (the shaders that drew them changed).
    pub(super) fn forget(&mut self, pool: &mut TexturePool) {
        self.uniform.clear();
        for kept in self.kept.drain(..) {
            kept.release(pool);
        }
    }

    /// How a covered pass whose background varies by pixel gets it: drawn on every
    /// pixel (`Background::Draw`), or, where it is known to stay, kept. Off the region
    /// where its inputs can vary this frame (`runtime::region`: outlines, thickened
    /// lines), the background depends only on what [`background_key`] hashes: the
    /// pass's code, its members' parameters, the frame's uniforms and the model, which
    /// inputs vary by region (bound to zeros: not the regions themselves, so a thicker
    /// line or an outline slider keeps it), and the values its other inputs have off
    /// the model. Kept the second time a frame has
    /// the same key (so a turntable, whose camera moves every frame, draws no more than
    /// before): that frame draws it whole into textures of its own, with the varying
    /// inputs bound to zeros, and every frame of that key copies them in and draws
    /// again only the region, or the pixels of it a step marked.
    pub(super) fn kept(
        &mut self,
        (pool, device): (&mut TexturePool, &wgpu::Device),
        keyed: impl FnOnce() -> Option<(u64, Option<Region>, Vec<ResourceId>)>,
        written: &[Option<wgpu::TextureView>],
    ) -> Background {
        let copyable = written
            .iter()
            .flatten()
            .all(|v| v.texture().usage().contains(wgpu::TextureUsages::COPY_DST));
        let Some((key, region, varying)) = copyable.then(keyed).flatten() else {
            return Background::Draw;
        };
        // Most recently used last.
        let seen = self.kept.iter().position(|k| k.key == key);
        let mut kept = match seen {
            Some(at) => self.kept.remove(at),
            None => KeptBackground {
                key,
                textures: None,
            },
        };
        let background = match (seen, &kept.textures) {
            (Some(_), Some(_)) => Background::Kept {
                region,
                fresh: false,
                varying,
            },
            (Some(_), None) => {
                kept.textures = Some(
                    written
                        .iter()
                        .map(|view| {
                            view.as_ref().map(|v| {
                                let t = v.texture();
                                pool.acquire(
                                    device,
                                    TextureKey {
                                        format: t.format(),
                                        width: t.width(),
                                        height: t.height(),
                                    },
                                )
                            })
                        })
                        .collect(),
                );
                Background::Kept {
                    region,
                    fresh: true,
                    varying,
                }
            }
            (None, _) => Background::Draw,
        };
        self.kept.push(kept);
        if self.kept.len() > KEPT_BACKGROUNDS {
            self.kept.remove(0).release(pool);
        }
        background
    }
}

/// The key of a covered pass's background drawn with the inputs that vary by region
/// bound to zeros (which inputs they are is part of it, not their region), with
/// that region (the union of the regions of the steps that made them,
/// `runtime::region`: 0 outside it; `None`, no input varies by region) and those
/// inputs. Inputs the background does not depend on ([`background_inputs`]) count
/// for nothing. `None` unless every other input it loads is known off the model: a constant
/// ([`KindHints::off_model`](crate::runtime::KindHints::off_model), in the code), one value of a producer that has one off
/// the model ([`KindHints::constant_off_model`](crate::runtime::KindHints::constant_off_model), from its parameters and the frame),
/// or a uniform background encoded this frame (its value).
pub(super) fn background_key(
    ((generated, group), graph, plan, kinds): CoveredPass<'_>,
    (frame, model_version): (&FrameUniforms, u64),
    (regions, cleared): (&[Option<Region>], &HashMap<ResourceId, wgpu::Color>),
    written: &[Option<wgpu::TextureView>],
) -> Option<(u64, Option<Region>, Vec<ResourceId>)> {
    let reads = background_inputs(graph, plan, kinds, group);
    let mut region: Option<Region> = None;
    let mut varying = Vec::new();
    let mut inputs = Vec::new();
    let mut constants = Vec::new();
    for binding in &generated.textures {
        let Binding::Resource(rid) = binding else {
            continue;
        };
        // Constant off the model (folded into the code), or not read there.
        if off_model(graph, plan, kinds, *rid).is_some() || !reads.contains(rid) {
            continue;
        }
        let producer = &plan.resources[*rid].producer.node;
        let kind = kinds[producer.as_str()];
        let params = &graph.nodes[producer].params;
        let step = plan.steps.iter().position(|s| &s.node == producer)?;
        if let Some(drawn) = regions[step] {
            region = Some(region.map_or(drawn, |r| r.union(drawn)));
            varying.push(*rid);
        } else if let Some(c) = cleared.get(rid) {
            inputs.push([c.r, c.g, c.b, c.a].map(f64::to_bits));
        } else if runs_alone(graph, plan, producer) && kind.hints().constant_off_model {
            constants.push((format!("{params:?}"), kind.uniform(params).into_bytes()));
        } else {
            return None;
        }
    }
    let params: Vec<(String, Vec<u8>)> = generated
        .members
        .iter()
        .chain(&generated.surface)
        .map(|id| {
            let node = &graph.nodes[id];
            (
                format!("{:?}", node.params),
                kinds[id.as_str()].uniform(&node.params).into_bytes(),
            )
        })
        .collect();
    let sizes: Vec<Option<(wgpu::TextureFormat, u32, u32)>> = written
        .iter()
        .map(|v| {
            v.as_ref().map(|v| {
                (
                    v.texture().format(),
                    v.texture().width(),
                    v.texture().height(),
                )
            })
        })
        .collect();
    let key = hash_of(&(
        &generated.wgsl,
        params,
        graph.base_dir.as_deref(),
        bytemuck::bytes_of(frame),
        model_version,
        inputs,
        constants,
        &varying,
        sizes,
    ));
    Some((key, region, varying))
}
