//! WGSL composition: the shared modules under `shaders/shared/` are registered once with
//! naga_oil, and each node's shader `#import`s what it needs. This is the only place that
//! knows about naga_oil (STYLE: keep it behind one `compose` function).

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue, ShaderLanguage,
};

use super::kind_shaders::{pass_source, KindShaders};
use super::RuntimeError;

/// The shared modules, embedded so the binary needs no shader files at run time.
pub const SHARED_MODULES: &[(&str, &str)] = &[
    (
        "shaders/shared/safe.wgsl",
        include_str!("../../shaders/shared/safe.wgsl"),
    ),
    (
        "shaders/shared/fullscreen.wgsl",
        include_str!("../../shaders/shared/fullscreen.wgsl"),
    ),
    (
        "shaders/shared/frame.wgsl",
        include_str!("../../shaders/shared/frame.wgsl"),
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
    (
        "shaders/shared/rebuild.wgsl",
        include_str!("../../shaders/shared/rebuild.wgsl"),
    ),
    (
        "shaders/shared/surface.wgsl",
        include_str!("../../shaders/shared/surface.wgsl"),
    ),
];

/// WGSL read at run time from a shaders folder (the editor's `--shaders DIR`, for hot
/// reload), keyed by the path the runtime names each file with (`shaders/<kind>.wgsl`,
/// `shaders/shared/…`, `shaders/pointwise/…`, `shaders/runtime/…`): each replaces the
/// embedded text of the same path, so an edited shader takes effect without a build.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ShaderOverrides {
    files: BTreeMap<String, String>,
}

impl ShaderOverrides {
    /// Every `*.wgsl` under `dir` (two folder levels, as `shaders/` has).
    pub fn read_dir(dir: &Path) -> std::io::Result<ShaderOverrides> {
        let mut files = BTreeMap::new();
        read_wgsl(dir, "shaders", 2, &mut files)?;
        Ok(ShaderOverrides { files })
    }

    /// The text of `file`: its override, else `embedded`.
    pub fn source<'a>(&'a self, file: &str, embedded: &'a str) -> &'a str {
        self.files.get(file).map_or(embedded, String::as_str)
    }

    /// The overridden files' paths.
    pub fn paths(&self) -> impl Iterator<Item = &str> {
        self.files.keys().map(String::as_str)
    }
}

/// The largest shader file read from an overrides folder (the largest embedded one is
/// a few tens of KiB).
const MAX_SHADER_FILE_BYTES: u64 = 4 << 20;

fn read_wgsl(
    dir: &Path,
    prefix: &str,
    depth: u32,
    files: &mut BTreeMap<String, String>,
) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        if entry.file_type()?.is_dir() {
            if depth > 0 {
                read_wgsl(&path, &format!("{prefix}/{name}"), depth - 1, files)?;
            }
        } else if name.ends_with(".wgsl") {
            // A FIFO or device named *.wgsl is refused rather than waited on.
            let bytes = crate::untrusted::read_file(&path, MAX_SHADER_FILE_BYTES)
                .map_err(|e| std::io::Error::other(format!("{} {e}", path.display())))?;
            let text = String::from_utf8(bytes).map_err(|_| {
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("{} is not UTF-8 text", path.display()),
                )
            })?;
            files.insert(format!("{prefix}/{name}"), text);
        }
    }
    Ok(())
}

/// A composer with every shared module loaded.
pub struct ShaderComposer {
    composer: Composer,
    overrides: ShaderOverrides,
    /// Pointwise kinds whose `apply` module is registered.
    pointwise: std::collections::HashSet<String>,
    /// Whether shaders are composed with `GATHERS` defined ([`ShaderComposer::set_gathers`]).
    gathers: bool,
}

impl ShaderComposer {
    /// Registers the embedded shared modules (in dependency order: later ones may
    /// import earlier).
    pub fn new() -> Result<Self, RuntimeError> {
        ShaderComposer::with_overrides(ShaderOverrides::default())
    }

    /// The same, each shader read from `overrides` where it has the file.
    pub fn with_overrides(overrides: ShaderOverrides) -> Result<Self, RuntimeError> {
        let mut composer = Composer::default();
        for (path, source) in SHARED_MODULES {
            let added = composer.add_composable_module(ComposableModuleDescriptor {
                source: overrides.source(path, source),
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
            overrides,
            pointwise: Default::default(),
            gathers: false,
        })
    }

    /// Whether the shaders composed from now on define `GATHERS`, under which kinds
    /// declare their `*_gathered` entry points and import the gathers of
    /// `shaders/shared/fullscreen.wgsl`: for adapters that gather (`Gpu::gathers`) only,
    /// since GLSL ES 3.0 has no `textureGather` and its compiler refuses a shader that
    /// calls it anywhere, used or not. Default: no.
    pub fn set_gathers(&mut self, gathers: bool) {
        self.gathers = gathers;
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
                source: self.overrides.source(&file, source),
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

    /// Composes one node's shader (`file`'s override, else `source`) into a naga module
    /// ready for wgpu.
    pub fn compose(
        &mut self,
        file: &str,
        source: &str,
    ) -> Result<wgpu::naga::Module, RuntimeError> {
        self.composer
            .make_naga_module(NagaModuleDescriptor {
                source: self.overrides.source(file, source),
                file_path: file,
                shader_defs: match self.gathers {
                    true => HashMap::from([("GATHERS".to_string(), ShaderDefValue::Bool(true))]),
                    false => HashMap::new(),
                },
                ..Default::default()
            })
            .map_err(|e| RuntimeError::Shader {
                file: file.to_string(),
                message: e.emit_to_string(&self.composer),
            })
    }

    /// `kind`'s pass shader (`shaders/<kind>.wgsl`, its override if any) composed as the
    /// runtime builds it, the kind's pointwise module registered first: (file, module).
    pub fn compose_kind(
        &mut self,
        kind: &KindShaders,
    ) -> Result<(String, wgpu::naga::Module), RuntimeError> {
        let name = kind.spec.kind;
        if let Some(apply) = kind.pointwise {
            self.add_pointwise(name, apply)?;
        }
        let file = format!("shaders/{name}.wgsl");
        let module = self.compose(&file, &pass_source(kind))?;
        Ok((file, module))
    }

    /// The overrides this composer reads.
    pub fn overrides(&self) -> &ShaderOverrides {
        &self.overrides
    }

    /// Composes and validates every overridden pass shader (a kind's pass, a pointwise
    /// module through its kind's pass, a runtime shader), so a broken file is refused
    /// before any pipeline is replaced. Errors name the file and line. A kind's pass
    /// must also keep every entry point of the embedded one, since the kind builds its
    /// pipelines from those names: a copy of `shaders/` from an older version lacks the
    /// newer ones (the `*_gathered` entries), and would otherwise be taken and fail at
    /// the first frame.
    pub fn check_overrides(
        &mut self,
        kinds: &dyn Fn(&str) -> Option<KindShaders>,
    ) -> Result<(), RuntimeError> {
        let paths: Vec<String> = self.overrides.paths().map(str::to_string).collect();
        let mut embedded_composer: Option<ShaderComposer> = None;
        // A kind's pass and its pointwise module lead to the same composition: once.
        let mut checked = std::collections::HashSet::new();
        for path in paths {
            let Some(name) = path
                .strip_prefix("shaders/")
                .and_then(|p| p.strip_suffix(".wgsl"))
            else {
                continue;
            };
            let name = name.strip_prefix("pointwise/").unwrap_or(name);
            if !checked.insert(name.to_string()) {
                continue;
            }
            let kind = kinds(name);
            let (file, embedded, module) = match &kind {
                Some(kind) => {
                    let (file, module) = self.compose_kind(kind)?;
                    (file, pass_source(kind), module)
                }
                // Runtime shaders have no embedded text here: their override is all.
                None if name.starts_with("runtime/") => {
                    let module = self.compose(&path, "")?;
                    (path.clone(), "".into(), module)
                }
                // Shared modules were composed by `new`; other files are not shaders
                // the runtime builds.
                None => continue,
            };
            wgpu::naga::valid::Validator::new(
                wgpu::naga::valid::ValidationFlags::all(),
                wgpu::naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .map_err(|e| RuntimeError::Shader {
                file: file.clone(),
                message: e.emit_to_string(self.overrides.source(&file, &embedded)),
            })?;
            // The entry points a kind builds from, where its pass itself is overridden.
            let Some(kind) = kind.filter(|_| self.overrides.paths().any(|p| p == file)) else {
                continue;
            };
            let reference = match &mut embedded_composer {
                Some(composer) => composer,
                None => embedded_composer.insert({
                    let mut composer = ShaderComposer::new()?;
                    composer.set_gathers(self.gathers);
                    composer
                }),
            };
            let missing: Vec<String> = reference
                .compose_kind(&kind)?
                .1
                .entry_points
                .iter()
                .filter(|e| {
                    !module
                        .entry_points
                        .iter()
                        .any(|m| m.name == e.name && m.stage == e.stage)
                })
                .map(|e| format!("`{}` ({})", e.name, format!("{:?}", e.stage).to_lowercase()))
                .collect();
            if !missing.is_empty() {
                return Err(RuntimeError::Shader {
                    message: format!(
                        "has no entry point {}, which this version of inkgraph builds its pipelines from; \
                         the file may be a copy from an older version: start again from this version's {file}",
                        missing.join(", ")
                    ),
                    file,
                });
            }
        }
        Ok(())
    }
}
