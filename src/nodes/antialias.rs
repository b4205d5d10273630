//! `antialias`: smooth silhouettes from the scene's own geometry. The model is drawn once
//! more, into a 4× multisampled one-channel target that the hardware resolves to the
//! fraction of each pixel's area the model covers, and once more at one sample a pixel,
//! which is the G-buffer's own sample at the pixel's centre (the same invariant
//! transform, the same rasterization): 5 samples a pixel, and which side of the
//! silhouette the pixel's colour shows. Each pixel the silhouette crosses
//! then becomes that mix of the colour on its two sides: its own, and the nearest
//! neighbour's across the silhouette (the background's or the model's, as a 4× MSAA
//! resolve would give it).
//!
//! Why geometric coverage and not a filter on the finished image: FXAA's and SMAA's edge
//! tests read contrast, and a saturated model against a grey of the same luma (a yellow
//! duck, luma 205, on the default background, 201) has none, so its silhouette stays
//! jagged (measured: a third of its edge pixels blended, against 0.7-0.8 with MSAA); and
//! supersampling every pass costs k² the frame. Coverage costs one depth-less draw of the
//! mesh and one full-screen pass, knows nothing of colours, and blurs nothing inside
//! the model: the line work and the hatching stay as sharp as they were drawn. What it
//! does not smooth is an edge that is not the model's outline (an ink line inside it):
//! those are the line kinds' own to draw smoothly.
//!
//! Cost: the coverage, and a depth target that marks the pixels it is fractional on, are
//! kept from frame to frame like the shadow map (they depend on the camera, the model
//! and the size only) and drawn again when one of those changes. Each frame copies the
//! colour through and shades the marked pixels alone (a depth test against the marks):
//! a full-screen pass of neighbour search would cost about a plain frame's half on a
//! CPU adapter, the copy and the edge pixels a small part of that.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{
    format_of, hash_of, texture_2d, DepthTest, Fullscreen, GpuScene, NodeKind, OwnResource,
    PassContext, PipelineKey, RuntimeError, UniformBytes, Variant, MODEL_DEPTH_FORMAT,
};

/// The `antialias` kind.
pub struct Antialias;

static SPEC: NodeSpec = NodeSpec {
    kind: "antialias",
    doc: "Silhouette anti-aliasing from geometric coverage: the model drawn again at 4× MSAA gives each pixel the fraction of it the model covers, and edge pixels mix the colours on both sides by it; nothing inside the model is blurred.",
    inputs: &[SocketSpec::required("color", SocketType::Color, "the finished colour (any encoding)")],
    outputs: &[SocketSpec::required("color", SocketType::Color, "the colour with the model's silhouette blended")],
    params: &[ParamSpec {
        name: "mode",
        ty: ParamType::Choice { default: "coverage", options: &["coverage", "off"] },
        doc: "coverage: blend silhouette pixels by the model's 4× MSAA coverage (one extra draw of the mesh, one full-screen pass); off: pass the colour through (bypassed)",
    }],
    bypass: Some(|p| (p.choice("mode") == "off").then_some(("color", "color"))),
    param_inputs: &[],
    param_outputs: &[],
};

/// Samples per pixel of the coverage draw: 4 is the count every WebGPU adapter
/// multisamples an `R8Unorm` target at.
const SAMPLES: u32 = 4;

/// The coverage target's format (resolvable everywhere).
const COVERAGE: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

/// Its pass shader (entries of its own besides the full-screen pass).
const WGSL: &str = include_str!("../../shaders/antialias.wgsl");

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/antialias.wgsl`: nothing to set (the mode bypasses
    /// the node), but a uniform binding is 16 bytes at least.
    struct Params {
        _pad: [f32; 4],
    }
}

impl NodeKind for Antialias {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(WGSL)
    }

    fn uniform(&self, _p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params { _pad: [0.0; 4] })
    }

    fn own_resources(&self) -> &'static [OwnResource] {
        &[OwnResource::Texture, OwnResource::Texture]
    }

    fn scratch_bytes(&self, _p: &ParamSet, _written: &[bool], width: u32, height: u32) -> u64 {
        // The multisampled target, its resolve and the centre sample (a byte a sample),
        // and the marks' 32-bit depth.
        u64::from(width) * u64::from(height) * u64::from(SAMPLES + 2 + 4)
    }

    /// The kept coverage and marks (drawn first where stale), the colour copied through,
    /// then the marked pixels shaded over it.
    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        let Some(output) = ctx.outputs()[0].cloned() else {
            return Ok(());
        };
        let (width, height) = ctx.size();
        let own_layout = ctx.own_resources_layout();
        let inputs = ctx.inputs().to_vec();
        let node_group = ctx.node_bind_group(&inputs);
        let passes_before = ctx.passes_so_far();
        let kept = kept_coverage(ctx, (width, height), &own_layout, &node_group)?;
        ctx.encoder().copy_texture_to_texture(
            inputs[0].texture().as_image_copy(),
            output.texture().as_image_copy(),
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        let own_group = ctx.own_bind_group(&own_layout, &[], &[&kept.coverage, &kept.centre], &[]);
        let blend = ctx.fullscreen_pipeline(
            Fullscreen::MAIN.from_vertex("vs_marked").over(DepthTest {
                write: false,
                compare: wgpu::CompareFunction::Greater,
            }),
            vec![Some(format_of(SocketType::Color))],
            Some(&own_layout),
        )?;
        let first = ctx.passes_so_far() == passes_before;
        let mut pass = ctx.begin_covered(
            &[Some(&output)],
            vec![wgpu::LoadOp::Load],
            &kept.marks,
            (first, true),
        );
        ctx.bind_covered(&mut pass, &[&node_group, &own_group], false);
        pass.set_pipeline(&blend);
        pass.draw(0..3, 0..1);
        drop(pass);
        ctx.count_pass();
        Ok(())
    }

    /// The two coverage draws and the marking (on a stale frame), then the blend.
    fn passes(&self, _p: &ParamSet) -> u64 {
        4
    }
}

/// What the node keeps between frames: the same for the same camera, model and size.
struct Kept {
    /// The 4 samples' mean.
    coverage: wgpu::TextureView,
    /// The centre sample (1 where the G-buffer covers the pixel).
    centre: wgpu::TextureView,
    /// Depth 0 where the 5 samples disagree, 1 elsewhere.
    marks: wgpu::TextureView,
}

/// The kept textures, drawn anew (opening the step's timing) when the camera, the
/// model or the size changed.
fn kept_coverage(
    ctx: &mut PassContext<'_>,
    (width, height): (u32, u32),
    own_layout: &wgpu::BindGroupLayout,
    node_group: &wgpu::BindGroup,
) -> Result<Kept, RuntimeError> {
    let key = hash_of(&(
        bytemuck::bytes_of(&ctx.frame().clip_from_view),
        bytemuck::bytes_of(&ctx.frame().view_from_world),
        bytemuck::bytes_of(&ctx.frame().world_from_model),
        (width, height),
        ctx.scene().version,
    ));
    let names = ["coverage", "centre", "marks"].map(|what| format!("{}/{what}", ctx.node().id));
    if let [Some(coverage), Some(centre), Some(marks)] =
        names.each_ref().map(|name| ctx.kept_texture(name, key))
    {
        return Ok(Kept {
            coverage,
            centre,
            marks,
        });
    }
    let coverage = draw_coverage(ctx, (width, height), SAMPLES, true)?;
    let centre = draw_coverage(ctx, (width, height), 1, false)?;
    let marks = ctx
        .gpu()
        .device
        .create_texture(&texture_2d(
            "antialias.marks",
            (width, height),
            MODEL_DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        ))
        .create_view(&wgpu::TextureViewDescriptor::default());
    let mark = ctx.fullscreen_pipeline(
        Fullscreen::fragment("fs_mark").over(DepthTest::MARK),
        Vec::new(),
        Some(own_layout),
    )?;
    let own_group = ctx.own_bind_group(own_layout, &[], &[&coverage, &centre], &[]);
    let (frame_group, _) = ctx.frame_group();
    let mut pass = ctx
        .encoder()
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("antialias.marks"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &marks,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
    pass.set_pipeline(&mark);
    pass.set_bind_group(0, frame_group, &[]);
    pass.set_bind_group(1, node_group, &[]);
    pass.set_bind_group(2, &own_group, &[]);
    pass.draw(0..3, 0..1);
    drop(pass);
    ctx.count_pass();
    let kept = Kept {
        coverage,
        centre,
        marks,
    };
    for (name, view) in names
        .iter()
        .zip([&kept.coverage, &kept.centre, &kept.marks])
    {
        ctx.keep_texture(name, key, view.clone());
    }
    Ok(kept)
}

/// The model's coverage of each pixel at `samples` samples: every triangle drawn (no
/// depth test: the union of the model's triangles is what covers a pixel) as 1, then at
/// more than one sample resolved to their mean. `first` opens the step's timing.
fn draw_coverage(
    ctx: &mut PassContext<'_>,
    (width, height): (u32, u32),
    samples: u32,
    first: bool,
) -> Result<wgpu::TextureView, RuntimeError> {
    let pipeline = coverage_pipeline(ctx, samples)?;
    let device = &ctx.gpu().device;
    let target = |label, samples, usage| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                sample_count: samples,
                ..texture_2d(label, (width, height), COVERAGE, usage)
            })
            .create_view(&wgpu::TextureViewDescriptor::default())
    };
    let readable = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
    let (drawn, resolved) = if samples > 1 {
        let drawn = target(
            "antialias.samples",
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        (drawn, Some(target("antialias.coverage", 1, readable)))
    } else {
        (target("antialias.centre", 1, readable), None)
    };
    let color = [Some(wgpu::RenderPassColorAttachment {
        view: &drawn,
        depth_slice: None,
        resolve_target: resolved.as_ref(),
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            store: if resolved.is_some() {
                wgpu::StoreOp::Discard
            } else {
                wgpu::StoreOp::Store
            },
        },
    })];
    ctx.draw_model(
        "antialias.coverage",
        &pipeline,
        (&color, None),
        (&[], None),
        (first, false),
    );
    Ok(resolved.unwrap_or(drawn))
}

/// The coverage draw's pipeline at `samples` a pixel: the model depth's vertex transform (the
/// G-buffer's, invariant), a fragment that writes 1, two-sided like the G-buffer.
fn coverage_pipeline(
    ctx: &mut PassContext<'_>,
    samples: u32,
) -> Result<wgpu::RenderPipeline, RuntimeError> {
    let device = &ctx.gpu().device;
    let frame_layout = ctx.frame_group().1;
    let wgsl = WGSL;
    let key = PipelineKey {
        kind: SPEC.kind,
        variant: Variant::Own(if samples > 1 { "coverage" } else { "centre" }),
        targets: vec![Some(COVERAGE)],
    };
    ctx.pipelines().pipeline(key, |cache| {
        let module = cache.module(device, SPEC.kind, wgsl)?;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("antialias.coverage_layout"),
            bind_group_layouts: &[Some(frame_layout)],
            immediate_size: 0,
        });
        Ok(
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("antialias.coverage_pipeline"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_coverage"),
                    compilation_options: Default::default(),
                    buffers: &[Some(GpuScene::vertex_layout())],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: None,
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_coverage"),
                    compilation_options: Default::default(),
                    targets: &[Some(COVERAGE.into())],
                }),
                multiview_mask: None,
                cache: None,
            }),
        )
    })
}
