//! What incremental mode keeps between frames: each node's outputs under the key they
//! were made from ([`node_key`]), so a frame re-runs only the nodes whose key changed (a
//! slider re-runs its node and those below it), within a byte budget, least recently
//! used out first.

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::path::Path;

use crate::graph::{Node, SocketType};
use crate::plan::{Extent, Plan, Step};

use super::formats::format_of;
use super::pool::{PooledTexture, TextureKey, TexturePool};

/// The default bytes of retained node outputs in incremental mode.
pub const DEFAULT_CACHE_BUDGET: u64 = 1 << 30;

/// A node's outputs kept between frames with the key they were made from.
pub(super) struct CachedNode {
    key: u64,
    /// One per output socket; `None` where it was not made.
    outputs: Vec<Option<PooledTexture>>,
    /// The frame that last used it (for LRU eviction).
    last_used: u64,
}

/// A node's cache key: its kind, parameter values and uniform bytes, the frame (camera,
/// light, size) and model versions, and the keys of the nodes that produced its inputs.
/// Which of its outputs are read is not part of it: a retained entry serves any frame
/// whose reads it holds. Equal keys mean equal outputs. The parameter values count,
/// not only the uniform: some shape the passes without reaching the shader (dilation
/// passes, shadow-map resolution, a paper texture's path and the graph's directory).
pub(super) fn node_key(
    node: &Node,
    base_dir: Option<&Path>,
    uniform: &[u8],
    frame_version: u64,
    step: &Step,
    plan: &Plan,
    keys: &HashMap<&str, u64>,
) -> u64 {
    let inputs: Vec<Option<(u64, &str)>> = step
        .inputs
        .iter()
        .map(|rid| {
            rid.map(|rid| {
                let producer = &plan.resources[rid].producer;
                (keys[producer.node.as_str()], producer.socket.as_str())
            })
        })
        .collect();
    // f32 Debug output is exact (shortest round-trip), so equal text means equal values.
    let params = format!("{:?}", node.params);
    hash_of(&(
        node.spec.kind,
        params,
        base_dir,
        uniform,
        frame_version,
        inputs,
    ))
}

/// The hash the runtime keys what it caches by (within one run: `DefaultHasher`).
pub(crate) fn hash_of(value: &impl Hash) -> u64 {
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    value.hash(&mut hasher);
    hasher.finish()
}

pub(super) fn texture_key(ty: SocketType, extent: Extent) -> TextureKey {
    TextureKey {
        format: format_of(ty),
        width: extent.width,
        height: extent.height,
    }
}

/// Retained node outputs by node id, with the frame clock their use is measured by.
pub(super) struct Retained {
    entries: HashMap<String, CachedNode>,
    /// Frames rendered so far (the clock of LRU eviction).
    frame: u64,
    /// Bytes of retained outputs incremental mode may keep.
    pub(super) budget: u64,
}

/// The textures behind a frame's plan resources, as the steps fill them in.
pub(super) type ResourceTextures = [Option<(wgpu::Texture, wgpu::TextureView)>];

impl Retained {
    pub(super) fn new() -> Self {
        Retained {
            entries: HashMap::new(),
            frame: 0,
            budget: DEFAULT_CACHE_BUDGET,
        }
    }

    /// Starts a frame: entries used from now on are this frame's.
    pub(super) fn next_frame(&mut self) {
        self.frame += 1;
    }

    /// Bytes of node outputs retained.
    pub(super) fn bytes(&self) -> u64 {
        self.entries
            .values()
            .flat_map(|c| c.outputs.iter().flatten())
            .map(|t| t.key.bytes())
            .sum()
    }

    /// The step's outputs from its retained entry, when the entry's key matches and it
    /// holds every output this frame reads.
    pub(super) fn reuse(&mut self, step: &Step, key: u64, textures: &mut ResourceTextures) -> bool {
        let frame = self.frame;
        let Some(cached) = self.entries.get_mut(&step.node).filter(|c| {
            c.key == key
                && step
                    .outputs
                    .iter()
                    .zip(&c.outputs)
                    .all(|(wanted, held)| wanted.is_none() || held.is_some())
        }) else {
            return false;
        };
        cached.last_used = frame;
        for (rid, texture) in step.outputs.iter().zip(&cached.outputs) {
            if let (Some(rid), Some(t)) = (rid, texture) {
                textures[*rid] = Some((t.texture.clone(), t.view.clone()));
            }
        }
        true
    }

    /// Fresh textures from `pool` for the step's outputs, retained under `key`.
    /// Outputs the old entry held under the same key are made again too, so switching
    /// the preview between two sockets of one node re-runs it at most once. Returns the
    /// views the pass writes, per output socket.
    pub(super) fn claim(
        &mut self,
        (pool, device): (&mut TexturePool, &wgpu::Device),
        (step, node): (&Step, &Node),
        plan: &Plan,
        key: u64,
        textures: &mut ResourceTextures,
    ) -> Vec<Option<wgpu::TextureView>> {
        let held: Vec<bool> = match self.entries.get(&step.node) {
            Some(c) if c.key == key => c.outputs.iter().map(Option::is_some).collect(),
            _ => vec![false; step.outputs.len()],
        };
        self.drop_where(pool, |id| id == step.node);
        let extent = plan.resources[plan.output].extent;
        let outputs: Vec<Option<PooledTexture>> = step
            .outputs
            .iter()
            .zip(&held)
            .zip(node.spec.outputs)
            .map(|((rid, held), socket)| {
                (rid.is_some() || *held)
                    .then(|| pool.acquire(device, texture_key(socket.ty, extent)))
            })
            .collect();
        for (rid, texture) in step.outputs.iter().zip(&outputs) {
            if let (Some(rid), Some(t)) = (rid, texture) {
                textures[*rid] = Some((t.texture.clone(), t.view.clone()));
            }
        }
        let views = outputs
            .iter()
            .map(|t| t.as_ref().map(|t| t.view.clone()))
            .collect();
        self.entries.insert(
            step.node.clone(),
            CachedNode {
                key,
                outputs,
                last_used: self.frame,
            },
        );
        views
    }

    /// Releases least recently used retained outputs beyond the budget; entries of the
    /// last frame stay.
    pub(super) fn evict(&mut self, pool: &mut TexturePool) {
        while self.bytes() > self.budget {
            let oldest = self
                .entries
                .iter()
                .filter(|(_, c)| c.last_used < self.frame)
                .min_by_key(|(_, c)| c.last_used)
                .map(|(id, _)| id.clone());
            match oldest {
                Some(id) => self.drop_where(pool, |other| other == id),
                None => break,
            }
        }
    }

    /// Releases the retained outputs of the nodes `which` selects.
    pub(super) fn drop_where(&mut self, pool: &mut TexturePool, which: impl Fn(&str) -> bool) {
        let ids: Vec<String> = self
            .entries
            .keys()
            .filter(|id| which(id))
            .cloned()
            .collect();
        for id in ids {
            if let Some(entry) = self.entries.remove(&id) {
                entry
                    .outputs
                    .into_iter()
                    .flatten()
                    .for_each(|t| pool.release(t));
            }
        }
    }
}
