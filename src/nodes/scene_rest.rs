//! The scene's `rest_position` output: the model-space position of the rest pose at
//! each covered pixel, for strokes placed on the surface itself (`tam_hatch`'s `object`
//! projection). A pose, written by the CPU or by the GPU's skinning pass, moves only the
//! vertex buffer; the rest positions are a second vertex buffer nothing writes
//! ([`crate::runtime::GpuScene::rest`]), so a point of a walking Fox keeps its value
//! from frame to frame.
//!
//! A pass of its own, drawn only when a live node reads the output: the G-buffer pass
//! already fills the eight colour targets every adapter gives (WebGPU's minimum), so a
//! ninth could not join it. It has its own depth test, with the G-buffer's format,
//! direction and vertex transform (invariant), so it finds the same front surface.
//! Where 32-bit floats cannot be rendered (GL) it writes their bits to an `Rgba32Uint`
//! target and a compute pass unpacks them ([`Unpack::Bits`]): exact on every backend.

use crate::runtime::{
    color_targets, needs_packing, MeshPipeline, PassContext, PipelineKey, RuntimeError, Unpack,
    Variant,
};

/// Pipeline variants by (packed, reversed-Z, 24-bit depth).
const VARIANTS: [[[&str; 2]; 2]; 2] = [
    [
        ["rest", "rest_depth24"],
        ["rest_reversed_z", "rest_reversed_z_depth24"],
    ],
    [
        ["rest_packed", "rest_packed_depth24"],
        ["rest_packed_reversed_z", "rest_packed_reversed_z_depth24"],
    ],
];

/// Draws the rest positions into `out`. `first` / `last`: whether this pass opens and
/// closes the step's GPU timing.
pub(super) fn encode(
    ctx: &mut PassContext<'_>,
    out: &wgpu::TextureView,
    (depth_format, reversed): (wgpu::TextureFormat, bool),
    (first, last): (bool, bool),
) -> Result<(), RuntimeError> {
    let packed = needs_packing(ctx.gpu().targets.float32, wgpu::TextureFormat::Rgba32Float);
    let format = if packed {
        wgpu::TextureFormat::Rgba32Uint
    } else {
        wgpu::TextureFormat::Rgba32Float
    };
    let depth24 = depth_format == wgpu::TextureFormat::Depth24Plus;
    let key = PipelineKey {
        kind: "scene",
        variant: Variant::Own(
            VARIANTS[usize::from(packed)][usize::from(reversed)][usize::from(depth24)],
        ),
        targets: vec![Some(format)],
    };
    let device = &ctx.gpu().device;
    let frame_layout = ctx.frame_group().1;
    let (compare, clear) = if reversed {
        (wgpu::CompareFunction::Greater, 0.0)
    } else {
        (wgpu::CompareFunction::Less, 1.0)
    };
    let fragment = if packed { "fs_rest_bits" } else { "fs_rest" };
    let pipeline = ctx.pipelines().pipeline(key, |cache| {
        let module = cache.module(device, "scene", super::scene::WGSL)?;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene.rest_layout"),
            bind_group_layouts: &[Some(frame_layout)],
            immediate_size: 0,
        });
        let color = color_targets(&[Some(format)]);
        Ok(MeshPipeline {
            label: "scene.rest",
            layout: &layout,
            module: &module,
            vertex_entry: "vs_rest",
            fragment: Some((fragment, &color)),
            depth_format,
            depth_compare: compare,
        }
        .build_reading_rest(device))
    })?;
    let (width, height) = ctx.size();
    let depth = ctx.scratch(depth_format, width, height);
    let bits = packed.then(|| ctx.scratch(format, width, height));
    let target = bits.as_ref().map_or(out, |t| &t.view);
    let attachments = [Some(wgpu::RenderPassColorAttachment {
        view: target,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            store: wgpu::StoreOp::Store,
        },
    })];
    let depth_target = wgpu::RenderPassDepthStencilAttachment {
        view: &depth.view,
        depth_ops: Some(wgpu::Operations {
            load: wgpu::LoadOp::Clear(clear),
            store: wgpu::StoreOp::Discard,
        }),
        stencil_ops: None,
    };
    ctx.draw_model(
        "scene.rest",
        &pipeline,
        (&attachments, Some(depth_target)),
        (&[], None),
        (first, last && bits.is_none()),
    );
    if let Some(bits) = &bits {
        ctx.unpack(Unpack::Bits, &bits.view, out, last)?;
    }
    ctx.release(depth);
    if let Some(bits) = bits {
        ctx.release(bits);
    }
    Ok(())
}
