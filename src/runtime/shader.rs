//! WGSL composition: the shared modules under `shaders/shared/` are registered once with
//! naga_oil, and each node's shader `#import`s what it needs. This is the only place that
//! knows about naga_oil (STYLE: keep it behind one `compose` function).

use std::collections::HashMap;

use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderLanguage,
};

use super::RuntimeError;

/// The shared modules, embedded so the binary needs no shader files at run time.
pub const SHARED_MODULES: &[(&str, &str)] = &[
    (
        "shaders/shared/safe.wgsl",
        include_str!("../../shaders/shared/safe.wgsl"),
    ),
    (
        "shaders/shared/frame.wgsl",
        include_str!("../../shaders/shared/frame.wgsl"),
    ),
    (
        "shaders/shared/fullscreen.wgsl",
        include_str!("../../shaders/shared/fullscreen.wgsl"),
    ),
    (
        "shaders/shared/shading.wgsl",
        include_str!("../../shaders/shared/shading.wgsl"),
    ),
    (
        "shaders/shared/noise.wgsl",
        include_str!("../../shaders/shared/noise.wgsl"),
    ),
    (
        "shaders/shared/pack.wgsl",
        include_str!("../../shaders/shared/pack.wgsl"),
    ),
];

/// A composer with every shared module loaded.
pub struct ShaderComposer {
    composer: Composer,
    /// Pointwise kinds whose `apply` module is registered.
    pointwise: std::collections::HashSet<String>,
}

impl ShaderComposer {
    /// Registers the shared modules (in dependency order: later ones may import earlier).
    pub fn new() -> Result<Self, RuntimeError> {
        let mut composer = Composer::default();
        for (path, source) in SHARED_MODULES {
            let added = composer.add_composable_module(ComposableModuleDescriptor {
                source,
                file_path: path,
                language: ShaderLanguage::Wgsl,
                ..Default::default()
            });
            if let Err(e) = added {
                return Err(RuntimeError::Shader {
                    file: path.to_string(),
                    message: e.emit_to_string(&composer),
                });
            }
        }
        Ok(ShaderComposer {
            composer,
            pointwise: Default::default(),
        })
    }

    /// Registers the `apply` module of the pointwise kind `kind`
    /// (`shaders/pointwise/<kind>.wgsl`, import path `inkgraph::pointwise::<kind>`), once:
    /// the kind's own pass and every fused pass that contains it import it.
    pub fn add_pointwise(&mut self, kind: &str, source: &str) -> Result<(), RuntimeError> {
        if self.pointwise.contains(kind) {
            return Ok(());
        }
        let file = format!("shaders/pointwise/{kind}.wgsl");
        let added = self
            .composer
            .add_composable_module(ComposableModuleDescriptor {
                source,
                file_path: &file,
                language: ShaderLanguage::Wgsl,
                ..Default::default()
            });
        if let Err(e) = added {
            return Err(RuntimeError::Shader {
                message: e.emit_to_string(&self.composer),
                file,
            });
        }
        self.pointwise.insert(kind.to_string());
        Ok(())
    }

    /// Composes one node's shader into a naga module ready for wgpu.
    pub fn compose(
        &mut self,
        file: &str,
        source: &str,
    ) -> Result<wgpu::naga::Module, RuntimeError> {
        self.composer
            .make_naga_module(NagaModuleDescriptor {
                source,
                file_path: file,
                shader_defs: HashMap::new(),
                ..Default::default()
            })
            .map_err(|e| RuntimeError::Shader {
                file: file.to_string(),
                message: e.emit_to_string(&self.composer),
            })
    }
}
