//! Supersampling: a frame rendered at k× the output size in each direction and filtered
//! down at the end, so every pass (G-buffer, shadows, outlines, hatching) sees k² samples
//! per output pixel. The filter is a k×k box: it is exact area coverage (an edge pixel
//! becomes the fraction of its area on each side, a flat region keeps its colour exactly)
//! and never reaches outside the pixel; a tent or Lanczos kernel would trade a little
//! sharpness or ringing around ink lines for smoother diagonals, which an NPR image of
//! hard lines does not want.
//!
//! Looks are written in output pixels, so a kind whose parameters are pixel lengths
//! (stroke spacing and width, dilation passes, paper grain) gives the runtime its values
//! for the k× frame ([`NodeKind::supersampled`](super::NodeKind::supersampled)); kernels
//! whose reach is a line width (the outlines' neighbours, 2 px lines) read
//! `frame.supersample` and step k frame pixels.

use std::collections::HashMap;

use wgpu::util::DeviceExt;

use crate::graph::Graph;

use super::float_targets::needs_packing;
use super::gpu::Gpu;
use super::kind::NodeKind;
use super::pipelines::{
    draw_fullscreen_triangle, fullscreen_render_pipeline, texture_entry, uniform_entry,
    PipelineCache, PipelineKey, Variant,
};
use super::RuntimeError;

/// The largest supersampling factor (16 samples per pixel).
pub const MAX_SUPERSAMPLE: u32 = 4;

const WGSL: &str = include_str!("../../shaders/runtime/supersample.wgsl");
const MODULE: &str = "runtime/supersample";

/// `graph` with every node's parameters as its kind wants them at `factor`× the size.
pub(super) fn scaled_graph(
    graph: &Graph,
    kinds: &HashMap<&str, &'static dyn NodeKind>,
    factor: u32,
) -> Graph {
    let mut scaled = graph.clone();
    for node in scaled.nodes.values_mut() {
        if let Some(params) = kinds[node.id.as_str()].supersampled(&node.params, factor) {
            node.params = params;
        }
    }
    scaled
}

/// Checks that a frame of `width`×`height` can be rendered at `factor`× on `gpu` with
/// roots of these formats, before anything is planned.
pub(super) fn check(
    gpu: &Gpu,
    width: u32,
    height: u32,
    factor: u32,
    formats: impl IntoIterator<Item = wgpu::TextureFormat>,
) -> Result<(), RuntimeError> {
    let side = width.max(height).saturating_mul(factor);
    if side > gpu.max_texture_side {
        return Err(RuntimeError::Memory(format!(
            "supersampling {width}x{height} by {factor} renders {}x{} internally; {} allows \
             textures of at most {} pixels a side. Lower --supersample or --size.",
            width * factor,
            height * factor,
            gpu.describe(),
            gpu.max_texture_side
        )));
    }
    for format in formats {
        if needs_packing(gpu.targets.float32, format) {
            return Err(RuntimeError::Limits {
                node: "supersample".into(),
                message: format!(
                    "{} cannot render to {format:?}, so a {format:?} socket cannot be \
                     filtered down; show a colour or mask socket, or render without \
                     supersampling",
                    gpu.describe()
                ),
            });
        }
    }
    Ok(())
}

/// Records the box filter from `source` (k× the size) into `target`, of `format`.
pub(super) fn downsample(
    gpu: &Gpu,
    pipelines: &mut PipelineCache,
    encoder: &mut wgpu::CommandEncoder,
    (source, target): (&wgpu::TextureView, &wgpu::TextureView),
    format: wgpu::TextureFormat,
    factor: u32,
) -> Result<(), RuntimeError> {
    let device = &gpu.device;
    let layout = pipelines.extra_layout(
        device,
        "supersample.layout",
        &[
            texture_entry(0, wgpu::ShaderStages::FRAGMENT),
            uniform_entry(1, wgpu::ShaderStages::FRAGMENT),
        ],
    );
    let key = PipelineKey {
        kind: MODULE,
        variant: Variant::Own("box filter"),
        targets: vec![Some(format)],
    };
    let pipeline = pipelines.pipeline(key, |cache| {
        let module = cache.module(device, MODULE, WGSL)?;
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(MODULE),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        Ok(fullscreen_render_pipeline(
            device,
            MODULE,
            Some(&pipeline_layout),
            (&module, "fs_main"),
            &[Some(format)],
        ))
    })?;
    let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("supersample.params"),
        contents: bytemuck::bytes_of(&[factor, 0, 0, 0]),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("supersample.bind_group"),
        layout: &layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(source),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: params.as_entire_binding(),
            },
        ],
    });
    draw_fullscreen_triangle(
        encoder,
        "supersample",
        (target, wgpu::Color::TRANSPARENT),
        &pipeline,
        &[&group],
    );
    Ok(())
}
