//! `shadow_map`: dynamic shadows from a directional light (paper §2). The model is drawn
//! again from the light with an orthographic projection fitted to its bounding sphere
//! (`frame.light_clip_from_world`) into a square depth map; then each G-buffer pixel is
//! taken to world space and to the light's clip space, and is shadowed where its light
//! depth minus the bias exceeds the stored depth. The bias grows as the light grazes the
//! surface, against shadow acne: `max(bias_scale · (1 − n·l), bias_min)` (the paper:
//! 0.01 and 0.001), in light NDC depth units (the light volume's depth is 3 model radii,
//! so 0.01 is 0.03 radii). PCF averages the test over 3×3 or 5×5 map texels, or takes one
//! hardware-filtered (bilinear) comparison. The map is read only through a comparison
//! sampler, never `textureLoad`, which GL cannot do on depth textures.

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{
    hash_of, texture_2d, KindHints, MeshPipeline, NodeKind, OwnResource, PassContext, PipelineKey,
    PointwiseEntry, Prepared, RuntimeError, SamplerSpec, UniformBytes, Variant,
};

/// The `shadow_map` kind.
pub struct ShadowMap;

static SPEC: NodeSpec = NodeSpec {
    kind: "shadow_map",
    doc: "Shadow mapping (paper §2): light-view depth with an orthographic projection fitted to the model's bounds, looked up per G-buffer pixel with the paper's slope bias; optional PCF.",
    inputs: &[
        SocketSpec::required("position", SocketType::Position, "view-space position"),
        SocketSpec::required("normal", SocketType::Normal, "view-space normal (for the slope bias)"),
    ],
    outputs: &[SocketSpec::required("shadow", SocketType::ShadowMap, "light visibility: 1 lit, 0 shadowed; background 1")],
    params: &[
        ParamSpec {
            name: "resolution",
            ty: ParamType::Int { default: 1024, min: 256, max: 4096 },
            doc: "side of the light depth map in texels: sharper shadow edges; cost grows with its square (one depth pass)",
        },
        ParamSpec {
            name: "filter",
            ty: ParamType::Choice { default: "pcf3", options: &["none", "pcf3", "pcf5", "bilinear"] },
            doc: "none: one test per pixel (hard, aliased edge); pcf3/pcf5: mean of 3×3 / 5×5 tests (9 / 25 lookups per pixel); bilinear: the hardware's 2×2 filtered comparison (one lookup)",
        },
        ParamSpec {
            name: "bias_scale",
            ty: ParamType::float(0.01, 0.0, 1.0),
            doc: "slope bias: bias = max(bias_scale·(1 − n·l), bias_min), light NDC depth (1 = 3 model radii); the paper: 0.01",
        },
        ParamSpec {
            name: "bias_min",
            ty: ParamType::float(0.001, 0.0, 1.0),
            doc: "least bias (light NDC depth), where the light hits the surface head-on; the paper: 0.001",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    // The lookup returns 1 (lit) off the model: nothing is behind the background.
    off_model: &[("shadow", [1.0; 4])],
    ..KindHints::NONE
};

/// Depth format of the light's map.
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

crate::uniform_struct! {
    /// Mirrors `Params` in `shaders/pointwise/shadow_map.wgsl` (the filter picks the
    /// entry point: `pointwise_entry`).
    struct Params {
        bias_scale: f32,
        bias_min: f32,
        _pad: [f32; 2],
    }
}

/// Its pass shader (entries of its own besides the full-screen pass).
const WGSL: &str = include_str!("../../shaders/shadow_map.wgsl");

impl NodeKind for ShadowMap {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn hints(&self) -> &'static KindHints {
        &HINTS
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(WGSL)
    }

    fn uniform(&self, p: &ParamSet) -> UniformBytes {
        UniformBytes::of(&Params {
            bias_scale: p.f32("bias_scale"),
            bias_min: p.f32("bias_min"),
            _pad: [0.0; 2],
        })
    }

    fn scratch_bytes(&self, p: &ParamSet, _written: &[bool], width: u32, height: u32) -> u64 {
        // The light's Depth32Float map, and the camera's (the pixels the lookup covers).
        let side = u64::from(p.i32("resolution").max(0) as u32);
        side * side * 4 + u64::from(width) * u64::from(height) * 4
    }

    fn pointwise(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/pointwise/shadow_map.wgsl"))
    }

    fn pointwise_entry(&self, p: &ParamSet) -> PointwiseEntry {
        match p.choice("filter") {
            "pcf5" => crate::pointwise_entry!("pcf5"),
            "none" => crate::pointwise_entry!("hard"),
            "bilinear" => crate::pointwise_entry!("bilinear"),
            _ => PointwiseEntry::default(),
        }
    }

    fn own_resources(&self) -> &'static [OwnResource] {
        &[OwnResource::DepthTexture, OwnResource::ComparisonSampler]
    }

    /// The light's depth map and its comparison sampler. The map depends only on the
    /// model, where the light and the model stand, and its size: it is drawn again
    /// only when one of those changed (a key light that turns with the camera does, a
    /// custom light under a turning camera does not), else the last one is reused.
    fn prepare(&self, ctx: &mut PassContext<'_>) -> Result<Prepared, RuntimeError> {
        let side = (ctx.node().params.i32("resolution") as u32).min(ctx.gpu().max_texture_side);
        let key = hash_of(&(
            bytemuck::bytes_of(&ctx.frame().light_clip_from_world),
            bytemuck::bytes_of(&ctx.frame().world_from_model),
            side,
            ctx.scene().version,
        ));
        let depth = match ctx.kept_texture(&ctx.node().id, key) {
            Some(view) => view,
            None => {
                let view = light_depth(ctx, side)?;
                ctx.keep_texture(&ctx.node().id, key, view.clone());
                view
            }
        };
        let filter = if ctx.node().params.choice("filter") == "bilinear" {
            wgpu::FilterMode::Linear
        } else {
            wgpu::FilterMode::Nearest
        };
        // Cached by the pipeline cache: one per filter mode, not one per frame.
        let device = &ctx.gpu().device;
        let sampler = ctx.pipelines().sampler(
            device,
            SamplerSpec {
                filter,
                address: wgpu::AddressMode::ClampToEdge,
                compare: Some(wgpu::CompareFunction::LessEqual),
            },
        );
        Ok(Prepared {
            views: vec![depth],
            samplers: vec![sampler],
            scratch: Vec::new(),
        })
    }
}

/// The model drawn from the light into a new `side`² depth map (the step's first pass).
fn light_depth(ctx: &mut PassContext<'_>, side: u32) -> Result<wgpu::TextureView, RuntimeError> {
    let depth_pipeline = depth_pipeline(ctx)?;
    let texture = ctx.gpu().device.create_texture(&texture_2d(
        "shadow_map.light_depth",
        (side, side),
        DEPTH_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
    ));
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    ctx.draw_model_depth(&depth_pipeline, &view, 1.0, true);
    Ok(view)
}

/// The light-view depth-only pipeline (`vs_depth`, no fragment stage), drawn two-sided
/// like the G-buffer so open meshes cast shadows from both sides.
fn depth_pipeline(ctx: &mut PassContext<'_>) -> Result<wgpu::RenderPipeline, RuntimeError> {
    let device = &ctx.gpu().device;
    let frame_layout = ctx.frame_group().1;
    let wgsl = WGSL;
    let key = PipelineKey {
        kind: SPEC.kind,
        variant: Variant::Own("depth"),
        targets: Vec::new(),
    };
    let pointwise = ShadowMap.pointwise().expect("shadow_map is pointwise");
    ctx.pipelines().pipeline(key, |cache| {
        cache.add_pointwise(SPEC.kind, pointwise)?;
        let module = cache.module(device, SPEC.kind, wgsl)?;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow_map.depth_layout"),
            bind_group_layouts: &[Some(frame_layout)],
            immediate_size: 0,
        });
        Ok(MeshPipeline {
            label: "shadow_map.depth_pipeline",
            layout: &layout,
            module: &module,
            vertex_entry: "vs_depth",
            fragment: None,
            depth_format: DEPTH_FORMAT,
            depth_compare: wgpu::CompareFunction::Less,
        }
        .build(device))
    })
}
