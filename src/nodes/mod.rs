//! The node kinds: one file per kind, each with its WGSL under `shaders/<kind>.wgsl`.
//! Adding a technique means adding one file here and one line to [`KINDS`]; nothing else
//! in the runtime changes.

mod gamma;
mod lighting;
mod scene;

use crate::graph::{Catalog, NodeSpec};
use crate::runtime::NodeKind;

/// Every kind this build implements, in the order `inkgraph nodes` lists them.
static KINDS: &[&dyn NodeKind] = &[&scene::Scene, &lighting::Lighting, &gamma::Gamma];

/// The node kinds, as a [`Catalog`] for the graph checker and as implementations for
/// the runtime.
pub struct Registry {
    kinds: &'static [&'static dyn NodeKind],
}

static REGISTRY: Registry = Registry { kinds: KINDS };

/// The registry of this build's node kinds.
pub fn registry() -> &'static Registry {
    &REGISTRY
}

impl Registry {
    /// The implementation of `kind`.
    pub fn implementation(&self, kind: &str) -> Option<&'static dyn NodeKind> {
        self.kinds.iter().copied().find(|k| k.spec().kind == kind)
    }

    /// All declarations, in listing order.
    pub fn specs(&self) -> impl Iterator<Item = &'static NodeSpec> + '_ {
        self.kinds.iter().map(|k| k.spec())
    }

    /// All implementations, in listing order.
    pub fn all(&self) -> &'static [&'static dyn NodeKind] {
        self.kinds
    }
}

impl Catalog for Registry {
    fn spec(&self, kind: &str) -> Option<&'static NodeSpec> {
        self.implementation(kind).map(|k| k.spec())
    }

    fn kinds(&self) -> Vec<&'static str> {
        self.specs().map(|s| s.kind).collect()
    }
}
