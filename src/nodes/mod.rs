//! The node kinds: one file per kind, each with its WGSL: its pass under
//! `shaders/<kind>.wgsl`, or, for a pointwise kind, its `apply` functions under
//! `shaders/pointwise/<kind>.wgsl` (the runtime generates its pass), or both; a kind
//! whose outputs are all parameter sockets (`tam`) has no pass and no WGSL. Adding a
//! technique means adding its file here, its WGSL, and one line to `KINDS`; nothing
//! else in the runtime changes.

mod antialias;
mod cel_quantize;
mod constraints;
mod dilate;
mod fxaa;
mod gamma;
mod hatch;
mod ink;
mod lighting;
mod linear_depth;
mod outline_depth;
mod outline_tangent;
mod paper;
mod posterize;
mod scene;
mod scene_rest;
mod shadow_map;
mod tam;
mod tam_hatch;
pub mod tonal_art_map;
mod tone_map;

pub use linear_depth::{linearize, DepthConvention};
pub use scene::load_options;
pub use tam::{generator_params, tam_params};

use crate::graph::{Catalog, NodeSpec, ParamSet};
use crate::runtime::{KindCatalog, NodeKind};

/// Every kind this build implements, in the order `inkgraph nodes` lists them.
/// The order follows the paper's pipeline: G-buffer, shadows, light, cel, tone, gamma
/// (and colour after it), depth, outlines, paper, pencil, compositing.
static KINDS: &[&dyn NodeKind] = &[
    &scene::Scene,
    &shadow_map::ShadowMap,
    &lighting::Lighting,
    &cel_quantize::CelQuantize,
    &tone_map::ToneMap,
    &gamma::Gamma,
    &posterize::Posterize,
    &fxaa::Fxaa,
    &antialias::Antialias,
    &linear_depth::LinearDepth,
    &outline_depth::OutlineDepth,
    &outline_tangent::OutlineTangent,
    &dilate::Dilate,
    &paper::Paper,
    &hatch::Hatch,
    &tam::Tam,
    &tam_hatch::TamHatch,
    &ink::Ink,
];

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

impl KindCatalog for Registry {
    fn implementation(&self, kind: &str) -> Option<&'static dyn NodeKind> {
        Registry::implementation(self, kind)
    }
}

impl Catalog for Registry {
    fn spec(&self, kind: &str) -> Option<&'static NodeSpec> {
        self.implementation(kind).map(|k| k.spec())
    }

    fn kinds(&self) -> Vec<&'static str> {
        self.specs().map(|s| s.kind).collect()
    }

    fn check_params(&self, kind: &str, params: &ParamSet) -> Vec<(&'static str, String)> {
        constraints::check(kind, params)
    }
}
