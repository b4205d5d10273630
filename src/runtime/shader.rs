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
        Ok(ShaderComposer { composer })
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
