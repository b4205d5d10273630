//! The runtime: executes a plan on wgpu with no window. The CLI, the benchmarks and the
//! editor all render through [`Renderer`]; none has a render path of its own.
//!
//! Invariant: the runtime never imports egui; node kinds reach it only through the
//! [`NodeKind`] trait.

mod background;
mod covered;
mod display;
mod encode;
mod error;
mod finite;
mod float_targets;
mod formats;
mod frame;
mod frame_plan;
mod fullscreen;
mod generate;
mod gpu;
mod gpu_scene;
mod images;
mod in_flight;
mod kind;
mod kind_shaders;
mod pass;
mod picture;
mod pipelines;
mod playback;
mod pool;
mod profile;
pub(crate) mod readback;
mod region;
mod renderer;
mod resources;
mod retained;
mod shader;
mod skinning;
mod stats;
mod supersample;
mod uniform;

pub use display::{read_display, DisplayTexture, DISPLAY_FORMAT};
pub use error::RuntimeError;
pub use float_targets::{needs_packing, packed_clear, Unpack, PACKED_FORMAT};
pub use formats::MODEL_DEPTH_FORMAT;
pub use formats::{format_of, storage_class, texel_bytes, texture_2d};
pub use frame::{size_vec, FrameTexture, FrameUniforms};
pub use frame_plan::{fusable, positions_read_as_depth, resolve_kinds, values_drawn, Kinds};
pub use generate::{generate, Binding, Generated};
pub use gpu::{ErrorSink, Gpu, HeadlessDevice, TargetCaps};
pub use gpu_scene::{GpuScene, MeshPipeline};
pub use images::check_paths;
pub use images::{linear_luminance, resolve, ImageCache, ImageTexture};
pub use in_flight::{PendingFrame, RenderedFrame};
pub use kind::{
    kind_shape, shaders_of, IgnoresInput, ImageLoader, Inputs, KindCatalog, KindHints, NodeKind,
    PointwiseEntry, Prepared,
};
pub use kind_shaders::KindShaders;
pub use pass::{color_attachments, KindShape, PassContext};
pub use pipelines::{
    check_target_limits, color_targets, depth_test, draw_fullscreen_triangle,
    fullscreen_render_pipeline, texture_entry, uniform_entry, DepthTest, Fullscreen, OwnResource,
    PipelineCache, PipelineKey, SamplerSpec, Variant,
};
pub use playback::{no_such_clip, Playback, PosedOn};
pub(crate) use pool::PooledTexture;
pub use readback::Image;
pub use renderer::{Frame, Renderer, DEFAULT_MEMORY_BUDGET};
pub(crate) use retained::hash_of;
pub use retained::DEFAULT_CACHE_BUDGET;
pub use shader::{ShaderComposer, ShaderOverrides, SHARED_MODULES};
pub use stats::{FrameStats, NodeStats, StepState};
pub use supersample::MAX_SUPERSAMPLE;
pub use uniform::{Uniform, UniformBytes, UniformField};
