//! The runtime: executes a plan on wgpu with no window. The CLI, the benchmarks and the
//! editor all render through [`Renderer`]; none has a render path of its own.
//!
//! Invariant: the runtime never imports egui; node kinds reach it only through the
//! [`NodeKind`] trait.

mod display;
mod error;
mod executor;
mod finite;
mod float_targets;
mod formats;
mod frame;
mod generate;
mod gpu;
mod gpu_scene;
mod images;
mod node;
mod pipelines;
mod pool;
mod readback;
mod region;
mod shader;
mod stats;
mod supersample;

pub use display::{read_display, DisplayTexture, DISPLAY_FORMAT};
pub use error::RuntimeError;
pub(crate) use executor::hash_of;
pub use executor::{
    Frame, FrameTexture, RenderedFrame, Renderer, DEFAULT_CACHE_BUDGET, DEFAULT_MEMORY_BUDGET,
};
pub use float_targets::{needs_packing, packed_clear, Unpack, PACKED_FORMAT};
pub use formats::{format_of, storage_class, texel_bytes, texture_2d};
pub use frame::{size_vec, FrameUniforms};
pub use generate::{generate, Binding, Generated};
pub use gpu::{ErrorSink, Gpu, HeadlessDevice, TargetCaps};
pub use gpu_scene::{GpuScene, MeshPipeline};
pub use images::check_paths;
pub use images::{linear_luminance, resolve, ImageCache, ImageTexture};
pub use node::{
    color_attachments, KindCatalog, NodeKind, OwnResource, PassContext, PointwiseEntry, Prepared,
    COVER_DEPTH,
};
pub use pipelines::{
    check_target_limits, color_targets, depth_test, fullscreen_render_pipeline, texture_entry,
    uniform_entry, PipelineCache, PipelineKey, SamplerSpec,
};
pub use readback::Image;
pub use shader::{ShaderComposer, ShaderOverrides, SHARED_MODULES};
pub use stats::{FrameStats, NodeStats};
pub use supersample::MAX_SUPERSAMPLE;
