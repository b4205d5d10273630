//! What a frame did, per node: ran, culled, bypassed or cached, with GPU and CPU time,
//! plus the pass count and texture memory. Written by `--stats-json`.

use crate::plan::NodeState;

/// What a node did in a frame: the plan's [`NodeState`] (culled, bypassed, run), and
/// for a node that runs, how: its own pass, fused with others, or not at all (cached).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepState {
    /// Its own passes ran.
    Ran,
    /// It ran in one generated pass with others (see [`NodeStats::group`]).
    Fused,
    /// Its outputs were kept from an earlier frame (incremental mode).
    Cached,
    /// It does not reach the output.
    Culled,
    /// Its parameters make it the identity.
    Bypassed,
    /// It has no pass; a node that runs reads its parameters ([`NodeState::Folded`]).
    Folded,
}

impl StepState {
    /// The name `--stats-json` writes.
    pub fn name(self) -> &'static str {
        match self {
            StepState::Ran => NodeState::Run.name(),
            StepState::Fused => "fused",
            StepState::Cached => "cached",
            StepState::Culled => NodeState::Culled.name(),
            StepState::Bypassed => NodeState::Bypassed.name(),
            StepState::Folded => NodeState::Folded.name(),
        }
    }
}

impl From<NodeState> for StepState {
    fn from(state: NodeState) -> Self {
        match state {
            NodeState::Run => StepState::Ran,
            NodeState::Culled => StepState::Culled,
            NodeState::Bypassed => StepState::Bypassed,
            NodeState::Folded => StepState::Folded,
        }
    }
}

/// A state equals its `--stats-json` name (`state == "cached"`).
impl PartialEq<&str> for StepState {
    fn eq(&self, name: &&str) -> bool {
        self.name() == *name
    }
}

impl std::fmt::Display for StepState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One node's part of a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeStats {
    /// Node id.
    pub id: String,
    /// Kind name.
    pub kind: String,
    /// What it did: ran, fused, cached, culled or bypassed.
    pub state: StepState,
    /// The fused group it ran in (an index into the frame's groups), if any; its
    /// `gpu_ms` is then the whole group's.
    pub group: Option<usize>,
    /// GPU time of its passes (timestamp queries), when the adapter has them.
    pub gpu_ms: Option<f64>,
    /// CPU time spent encoding its passes.
    pub cpu_ms: f64,
    /// The output sockets it wrote (only those some live node reads).
    pub outputs: Vec<String>,
}

/// One frame's statistics.
#[derive(Clone, Debug)]
pub struct FrameStats {
    /// Adapter name.
    pub adapter: String,
    /// Backend name (vulkan, gl, …).
    pub backend: String,
    /// Frame size.
    pub size: [u32; 2],
    /// Every node of the graph: executed ones in execution order, then the others.
    pub nodes: Vec<NodeStats>,
    /// Render and compute passes encoded.
    pub passes: u32,
    /// Of those, passes the adapter needs beyond the plan's: unpacking 32-bit float
    /// targets and separate clears where float targets cannot be rendered (GL); 0 on
    /// Vulkan, Metal and DX12.
    pub conversion_passes: u32,
    /// Most texture bytes on loan from the pool at once.
    pub peak_texture_bytes: u64,
    /// What the frame's textures would take with a fresh texture for every output and
    /// every scratch target (no pool, no aliasing).
    pub naive_texture_bytes: u64,
    /// Wall time from planning to the image being on the CPU.
    pub frame_ms: f64,
}

impl FrameStats {
    /// The JSON document of `--stats-json`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "adapter": self.adapter,
            "backend": self.backend,
            "size": self.size,
            "nodes": self.nodes.iter().map(|n| serde_json::json!({
                "id": n.id,
                "kind": n.kind,
                "state": n.state.name(),
                "group": n.group,
                "gpu_ms": n.gpu_ms,
                "cpu_ms": n.cpu_ms,
                "outputs": n.outputs,
            })).collect::<Vec<_>>(),
            "passes": self.passes,
            "conversion_passes": self.conversion_passes,
            "peak_texture_bytes": self.peak_texture_bytes,
            "naive_texture_bytes": self.naive_texture_bytes,
            "frame_ms": self.frame_ms,
        })
    }

    /// The entry of node `id`.
    pub fn node(&self, id: &str) -> Option<&NodeStats> {
        self.nodes.iter().find(|n| n.id == id)
    }
}
