//! The planner: turns a checked [`Graph`] into a [`Plan`], the list of passes to run and
//! the textures they need, in four named phases (after Granite's and kajiya's render
//! graphs): **filter** (walk back from the output; everything else is culled), **order**
//! (topological), **bypass** (identity and muted nodes pass their input through), **allocate**
//! (one texture per read output, lifetimes, aliasing into pool slots).
//!
//! Invariant: the plan is plain data over resource ids; it imports no wgpu, so it can be
//! tested and inspected without a GPU.

use std::collections::{BTreeMap, BTreeSet};

use crate::graph::{Endpoint, Graph, Node, SocketType};

mod fuse;
mod positions;
pub use fuse::{Fusion, Group, GroupLimits};

/// What happens to a node this frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeState {
    /// Its pass runs.
    Run,
    /// It does not reach the output: it never touches the GPU.
    Culled,
    /// Its parameters make it the identity: its input is passed through.
    Bypassed,
    /// It has no pass, and a node that runs reads its parameters through a parameter
    /// link (a `tam` feeding a live `tam_hatch`, `Graph::with_params_carried`).
    Folded,
}

impl NodeState {
    /// The name used in `--stats-json`.
    pub fn name(self) -> &'static str {
        match self {
            NodeState::Run => "ran",
            NodeState::Culled => "culled",
            NodeState::Bypassed => "bypassed",
            NodeState::Folded => "folded",
        }
    }
}

/// Index into [`Plan::resources`].
pub type ResourceId = usize;

/// The extent of a texture, resolved against the frame size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Extent {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// One texture produced by one output socket.
#[derive(Clone, Debug)]
pub struct Resource {
    /// The socket that writes it.
    pub producer: Endpoint,
    /// What it holds (the runtime picks the format from this).
    pub ty: SocketType,
    /// Its size.
    pub extent: Extent,
    /// Step index that writes it.
    pub first_use: usize,
    /// Last step index that reads it (`steps.len()` for the graph output, read back).
    pub last_use: usize,
    /// The pool slot it lives in; resources with disjoint lifetimes share slots.
    pub slot: usize,
    /// A value of the model's surface that every pass reading it computes itself, by
    /// drawing the model ([`Plan::drawn`]): its producer does not write it, and it has
    /// no texture.
    pub drawn: bool,
}

/// One pass to run.
#[derive(Clone, Debug)]
pub struct Step {
    /// Node id.
    pub node: String,
    /// For each input socket of the kind, in declaration order: the texture it reads.
    pub inputs: Vec<Option<ResourceId>>,
    /// For each output socket, in declaration order: the texture it writes, or `None`
    /// when nothing reads that output (the pass skips that target).
    pub outputs: Vec<Option<ResourceId>>,
}

/// A pool slot: one texture, shared by resources whose lifetimes do not overlap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot {
    /// The type of its first resource (all its resources share one storage class).
    pub ty: SocketType,
    /// Its size.
    pub extent: Extent,
    /// First step that writes it.
    pub first_use: usize,
    /// Last step that reads it: the texture can go back to the pool after this step.
    pub last_use: usize,
}

/// Everything the executor needs for one frame.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Passes in execution order.
    pub steps: Vec<Step>,
    /// State of every node of the graph.
    pub states: BTreeMap<String, NodeState>,
    /// Textures written by the steps.
    pub resources: Vec<Resource>,
    /// Pool slots after aliasing.
    pub slots: Vec<Slot>,
    /// The texture of the first root (the graph's output for [`Plan::build`]).
    pub output: ResourceId,
    /// The texture of each root, in the order asked for.
    pub outputs: Vec<ResourceId>,
    /// Steps that run as one generated pass ([`Plan::fused`]); empty when not fused.
    pub groups: Vec<Group>,
}

/// Why a graph cannot be planned.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlanError {
    /// The frame has no pixels or exceeds what a texture can hold.
    #[error(
        "impossible image size {width}x{height}: width and height must be between 1 and {max}"
    )]
    ImpossibleSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest side the device allows.
        max: u32,
    },
    /// A frame was asked for a socket the graph does not have.
    #[error("no output socket \"{0}\" in the graph")]
    UnknownRoot(String),
    /// A frame was asked for a parameter socket, which carries its node's parameters and
    /// has no image to render (the editor draws it instead: `Renderer::picture`).
    #[error(
        "\"{0}\" carries its node's parameters, not an image: render a socket of a node it feeds"
    )]
    NotAnImage(String),
    /// A frame was asked for no socket at all.
    #[error("nothing to render: no output socket was asked for")]
    NoRoots,
    /// More nodes would run than [`Limits::nodes`] allows.
    #[error(
        "the graph runs {nodes} nodes, over the limit of {limit}; a graph this long is \
         refused before it is rendered (--max-nodes raises the limit)"
    )]
    TooManyNodes {
        /// Nodes the plan runs.
        nodes: usize,
        /// The limit.
        limit: usize,
    },
    /// Its nodes would run more passes than [`Limits::passes`] allows.
    #[error(
        "the graph runs {passes} passes in its {nodes} nodes, over the limit of {limit}; a \
         graph this long is refused before it is rendered (--max-passes raises the limit)"
    )]
    TooManyPasses {
        /// Passes the plan's nodes run.
        passes: u64,
        /// Nodes the plan runs.
        nodes: usize,
        /// The limit.
        limit: u64,
    },
}

/// The most nodes and passes one frame may run ([`Plan::check_limits`]). A graph file
/// is untrusted input: 2,000 dilate nodes of 16 passes took 24-48 s and 600 MB at 48×48.
/// The presets run at most 12 nodes and 13 passes; the defaults leave room for any look
/// written by hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most nodes that run (culled and bypassed ones do not count).
    pub nodes: usize,
    /// Most passes their kinds say they run, unfused (fusion only merges passes).
    pub passes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            nodes: 1000,
            passes: 4000,
        }
    }
}

impl Plan {
    /// Builds the plan for `graph` at `width`×`height`; `max_side` is the device's
    /// largest texture dimension, and `storage_class` says which socket types can share
    /// a texture (the runtime maps each type to its format; the planner knows none).
    pub fn build(
        graph: &Graph,
        width: u32,
        height: u32,
        max_side: u32,
        storage_class: &dyn Fn(SocketType) -> u32,
    ) -> Result<Plan, PlanError> {
        let roots = [graph.output.clone()];
        Plan::build_for(graph, &roots, width, height, max_side, storage_class)
    }

    /// Refuses a plan that runs more nodes or passes than `limits` allows; `passes`
    /// says how many passes a step's node runs. Called before anything is allocated.
    pub fn check_limits(
        &self,
        limits: Limits,
        passes: &dyn Fn(&Step) -> u64,
    ) -> Result<(), PlanError> {
        let nodes = self.steps.len();
        if nodes > limits.nodes {
            return Err(PlanError::TooManyNodes {
                nodes,
                limit: limits.nodes,
            });
        }
        let total: u64 = self.steps.iter().map(passes).sum();
        if total > limits.passes {
            return Err(PlanError::TooManyPasses {
                passes: total,
                nodes,
                limit: limits.passes,
            });
        }
        Ok(())
    }

    /// Builds the plan that produces every socket of `roots` (the editor's preview and
    /// thumbnails): the union of what they need, each node once.
    pub fn build_for(
        graph: &Graph,
        roots: &[Endpoint],
        width: u32,
        height: u32,
        max_side: u32,
        storage_class: &dyn Fn(SocketType) -> u32,
    ) -> Result<Plan, PlanError> {
        if roots.is_empty() {
            return Err(PlanError::NoRoots);
        }
        if let Some(bad) = roots.iter().find(|r| {
            graph
                .nodes
                .get(&r.node)
                .is_none_or(|n| n.spec.output(&r.socket).is_none())
        }) {
            let carries = graph
                .nodes
                .get(&bad.node)
                .and_then(|n| n.spec.param_output(&bad.socket));
            return Err(match carries {
                Some(_) => PlanError::NotAnImage(bad.to_string()),
                None => PlanError::UnknownRoot(bad.to_string()),
            });
        }
        if width == 0 || height == 0 || width > max_side || height > max_side {
            return Err(PlanError::ImpossibleSize {
                width,
                height,
                max: max_side,
            });
        }
        let frame = Extent { width, height };
        // Filter and bypass until nothing changes: a bypassed node no longer reads its
        // other inputs (an ink node at opacity 0 drops its mask), so their producers may
        // now be unread and must be culled, or they would run a pass with no target.
        // Each round can only shrink the live set, so this ends.
        let mut live = filter(graph, roots);
        let (order, states, aliases) = loop {
            let order = order(graph, &live);
            let (states, aliases) = bypass(graph, &order, &live, roots);
            let still_read = refilter(graph, &states, roots);
            if still_read == live {
                break (order, states, aliases);
            }
            live = still_read;
        };
        let states = folded(graph, states);
        let steps_order: Vec<&String> = order
            .iter()
            .filter(|id| states[*id] == NodeState::Run)
            .collect();
        let (steps, mut resources, outputs) =
            build_steps(graph, &steps_order, &aliases, frame, roots);
        let slots = allocate(&mut resources, storage_class);
        Ok(Plan {
            steps,
            states,
            resources,
            slots,
            output: outputs[0],
            outputs,
            groups: Vec::new(),
        })
    }

    /// Sum of the bytes of every resource if each had its own texture (no aliasing),
    /// given the bytes per texel of each socket type.
    pub fn naive_bytes(&self, texel_bytes: impl Fn(SocketType) -> u64) -> u64 {
        self.resources
            .iter()
            .map(|r| texel_bytes(r.ty) * u64::from(r.extent.width) * u64::from(r.extent.height))
            .sum()
    }

    /// Bytes of the pool's slots (what is really allocated).
    pub fn pooled_bytes(&self, texel_bytes: impl Fn(SocketType) -> u64) -> u64 {
        self.slots
            .iter()
            .map(|s| texel_bytes(s.ty) * u64::from(s.extent.width) * u64::from(s.extent.height))
            .sum()
    }
}

/// Phase 1: the nodes the roots depend on.
fn filter(graph: &Graph, roots: &[Endpoint]) -> BTreeSet<String> {
    graph.live_nodes_from(roots)
}

/// Phase 1 again, after bypass: the nodes still read when every bypassed node reads
/// only the input its output is an alias of. Bypassed nodes on the way stay live (their
/// state says `bypassed`); nodes only they read fall out.
fn refilter(
    graph: &Graph,
    states: &BTreeMap<String, NodeState>,
    roots: &[Endpoint],
) -> BTreeSet<String> {
    let mut live = BTreeSet::new();
    let mut todo: Vec<String> = roots.iter().map(|r| r.node.clone()).collect();
    while let Some(id) = todo.pop() {
        if !graph.nodes.contains_key(&id) || !live.insert(id.clone()) {
            continue;
        }
        if states.get(&id) == Some(&NodeState::Bypassed) {
            // Only the input its output passes through is read (through the next
            // bypassed node too, so chains of bypassed nodes stay live and resolvable).
            if let Some((input, _)) = bypass_rule(graph, &graph.nodes[&id]) {
                todo.extend(graph.source_of(&id, input).map(|e| e.node.clone()));
            }
            continue;
        }
        todo.extend(
            graph
                .links
                .iter()
                .filter(|l| l.to.node == id)
                .map(|l| l.from.node.clone()),
        );
    }
    live
}

/// The (input, output) a node passes through when bypassed: a muted node's (the editor's
/// M) first input of an output's type, or an identity node's by its kind's rule.
fn bypass_rule(graph: &Graph, node: &Node) -> Option<(&'static str, &'static str)> {
    if node.muted {
        node.mute_passthrough(graph)
    } else {
        node.spec.bypass.and_then(|rule| rule(&node.params))
    }
}

/// Phase 3b: the producers of parameter links into a node that runs are `folded`
/// rather than culled (the filter follows frame links only: a parameter link is no
/// texture to order or allocate).
fn folded(graph: &Graph, mut states: BTreeMap<String, NodeState>) -> BTreeMap<String, NodeState> {
    for link in &graph.param_links {
        if states.get(&link.to.node) == Some(&NodeState::Run) {
            states.insert(link.from.node.clone(), NodeState::Folded);
        }
    }
    states
}

/// Phase 2: live nodes in dependency order (Kahn; ties broken by id for determinism).
fn order(graph: &Graph, live: &BTreeSet<String>) -> Vec<String> {
    let mut pending: BTreeMap<&str, usize> = live.iter().map(|id| (id.as_str(), 0)).collect();
    for link in &graph.links {
        if live.contains(&link.from.node) && live.contains(&link.to.node) {
            *pending.get_mut(link.to.node.as_str()).expect("live node") += 1;
        }
    }
    let mut ready: BTreeSet<&str> = pending
        .iter()
        .filter(|(_, n)| **n == 0)
        .map(|(id, _)| *id)
        .collect();
    let mut out = Vec::with_capacity(live.len());
    while let Some(id) = ready.pop_first() {
        out.push(id.to_string());
        for link in graph
            .links
            .iter()
            .filter(|l| l.from.node == id && live.contains(&l.to.node))
        {
            let n = pending.get_mut(link.to.node.as_str()).expect("live node");
            *n -= 1;
            if *n == 0 {
                ready.insert(link.to.node.as_str());
            }
        }
    }
    out
}

/// Phase 3: which live nodes are the identity, and where their output really comes from.
fn bypass(
    graph: &Graph,
    order: &[String],
    live: &BTreeSet<String>,
    roots: &[Endpoint],
) -> (BTreeMap<String, NodeState>, BTreeMap<Endpoint, Endpoint>) {
    let mut states: BTreeMap<String, NodeState> = graph
        .nodes
        .keys()
        .map(|id| {
            (
                id.clone(),
                if live.contains(id) {
                    NodeState::Run
                } else {
                    NodeState::Culled
                },
            )
        })
        .collect();
    let mut aliases: BTreeMap<Endpoint, Endpoint> = BTreeMap::new();
    for id in order {
        let node = &graph.nodes[id];
        let Some((input, output)) = bypass_rule(graph, node) else {
            continue;
        };
        let Some(source) = graph.source_of(id, input) else {
            continue;
        };
        let other_output_read = graph
            .links
            .iter()
            .any(|l| &l.from.node == id && l.from.socket != output && live.contains(&l.to.node));
        let is_graph_output_elsewhere = roots.iter().any(|r| r.node == *id && r.socket != output);
        if other_output_read || is_graph_output_elsewhere {
            continue;
        }
        let resolved = aliases
            .get(source)
            .cloned()
            .unwrap_or_else(|| source.clone());
        aliases.insert(
            Endpoint {
                node: id.clone(),
                socket: output.to_string(),
            },
            resolved,
        );
        states.insert(id.clone(), NodeState::Bypassed);
    }
    (states, aliases)
}

/// Phase 4a: one resource per output socket that somebody reads, with its lifetime.
fn build_steps(
    graph: &Graph,
    order: &[&String],
    aliases: &BTreeMap<Endpoint, Endpoint>,
    frame: Extent,
    roots: &[Endpoint],
) -> (Vec<Step>, Vec<Resource>, Vec<ResourceId>) {
    let resolve = |e: &Endpoint| aliases.get(e).cloned().unwrap_or_else(|| e.clone());
    let step_of: BTreeMap<&str, usize> = order
        .iter()
        .enumerate()
        .map(|(i, id)| (id.as_str(), i))
        .collect();
    let roots: Vec<Endpoint> = roots.iter().map(resolve).collect();

    // Which producer sockets are read, and by which step last.
    let mut last_read: BTreeMap<Endpoint, usize> = BTreeMap::new();
    for link in &graph.links {
        if let Some(&reader) = step_of.get(link.to.node.as_str()) {
            let source = resolve(&link.from);
            let entry = last_read.entry(source).or_insert(reader);
            *entry = (*entry).max(reader);
        }
    }
    for root in &roots {
        last_read.insert(root.clone(), order.len());
    }

    let mut resources = Vec::new();
    let mut by_endpoint: BTreeMap<Endpoint, ResourceId> = BTreeMap::new();
    let mut steps = Vec::with_capacity(order.len());
    for (index, id) in order.iter().enumerate() {
        let node = &graph.nodes[id.as_str()];
        let extent = frame;
        let outputs = node
            .spec
            .outputs
            .iter()
            .map(|socket| {
                let end = Endpoint {
                    node: id.to_string(),
                    socket: socket.name.to_string(),
                };
                let last = *last_read.get(&end)?;
                let rid = resources.len();
                resources.push(Resource {
                    producer: end.clone(),
                    ty: socket.ty,
                    extent,
                    first_use: index,
                    last_use: last,
                    slot: 0,
                    drawn: false,
                });
                by_endpoint.insert(end, rid);
                Some(rid)
            })
            .collect();
        let inputs = node
            .spec
            .inputs
            .iter()
            .map(|socket| {
                graph
                    .source_of(id, socket.name)
                    .and_then(|src| by_endpoint.get(&resolve(src)).copied())
            })
            .collect();
        steps.push(Step {
            node: id.to_string(),
            inputs,
            outputs,
        });
    }
    let outputs = roots.iter().map(|r| by_endpoint[r]).collect();
    (steps, resources, outputs)
}

/// Phase 4b: aliasing. A slot is reused by a resource of the same type and extent once
/// the slot's previous resource has had its last read (strictly before the new write:
/// a pass never reads and writes the same texture).
///
/// Types of the same storage class (one texture format) share slots: a normal buffer
/// can hold a colour once the normals are no longer read.
fn allocate(resources: &mut [Resource], storage_class: &dyn Fn(SocketType) -> u32) -> Vec<Slot> {
    let mut slots: Vec<Slot> = Vec::new();
    for r in resources.iter_mut() {
        let class = storage_class(r.ty);
        let free = slots.iter().position(|s| {
            storage_class(s.ty) == class && s.extent == r.extent && s.last_use < r.first_use
        });
        let slot = free.unwrap_or_else(|| {
            slots.push(Slot {
                ty: r.ty,
                extent: r.extent,
                first_use: r.first_use,
                last_use: 0,
            });
            slots.len() - 1
        });
        slots[slot].last_use = r.last_use;
        r.slot = slot;
    }
    slots
}
