//! `scene`: the G-buffer pass and the owner of the camera and light (DESIGN: Scene /
//! G-buffer, Camera). Rasterizes the model once into albedo, normal, linear depth,
//! position, coverage, the raw depth-buffer value, the face normal and the material's id,
//! and in a pass of its own the rest pose's model-space position (`scene_rest`); only
//! the targets that live nodes read are rendered. `reversed_z` flips the
//! projection's depth (near = 1, far = 0, depth test `Greater`, cleared to 0), the usual
//! precision trick for perspective.

use glam::{Mat4, Vec3, Vec4};

use crate::graph::{NodeSpec, ParamSet, ParamSpec, ParamType, SocketSpec, SocketType};
use crate::runtime::{
    check_target_limits, color_attachments, color_targets, needs_packing, packed_clear, size_vec,
    uniform_entry, FrameUniforms, KindHints, MeshPipeline, NodeKind, PassContext, PipelineKey,
    PooledTexture, RuntimeError, UniformBytes, Unpack, Variant, MODEL_DEPTH_FORMAT, PACKED_FORMAT,
};
use crate::scene::light::unit_direction;
use crate::scene::{frame_model, key_light, CameraMode, CameraSetup, Framing, LoadOptions, Model};

/// The `scene` kind.
pub struct Scene;

static SPEC: NodeSpec = NodeSpec {
    kind: "scene",
    doc: "Rasterizes the model into the G-buffer (albedo, normal, linear depth, position, coverage, raw depth buffer, face normal, material id) and sets the camera and the directional light; reversed-Z optional.",
    inputs: &[],
    outputs: &[
        SocketSpec::required("albedo", SocketType::Color, "linear base colour × texture; alpha = coverage"),
        SocketSpec::required("normal", SocketType::Normal, "view-space normal (interpolated vertex normals)"),
        SocketSpec::required("depth", SocketType::Depth, "linear view depth; background = far plane"),
        SocketSpec::required("position", SocketType::Position, "view-space position"),
        SocketSpec::required("mask", SocketType::Mask, "1 where the model covers the pixel"),
        SocketSpec::required(
            "zbuffer",
            SocketType::RawDepth,
            "raw depth-buffer value (position.z, wgpu [0, 1], reversed with reversed_z); background = far",
        ),
        SocketSpec::required(
            "face_normal",
            SocketType::Normal,
            "view-space geometric normal of the triangle (flat, from screen derivatives of the position), turned to the viewer",
        ),
        SocketSpec::required(
            "material",
            SocketType::Material,
            "which material covers the pixel (an id to compare: where it changes, two materials meet); background 0",
        ),
        SocketSpec::required(
            "rest_position",
            SocketType::Position,
            "model-space position in the rest pose (a moving model's points keep theirs as it deforms); w = coverage, background 0; a pass of its own, drawn only when read",
        ),
    ],
    params: &[
        ParamSpec {
            name: "camera",
            ty: ParamType::Choice { default: "iso", options: &["iso", "ortho", "perspective", "file"] },
            doc: "iso: the paper's isometric view; ortho: front view; perspective; file: the model file's first camera",
        },
        ParamSpec {
            name: "rotate",
            ty: ParamType::Vec3 { default: [0.0, 0.0, 0.0], min: -360.0, max: 360.0 },
            doc: "model rotation in degrees, Euler X then Y then Z, about the model's centre",
        },
        ParamSpec { name: "fov", ty: ParamType::float(40.0, 5.0, 120.0), doc: "vertical field of view (degrees) of the perspective camera" },
        ParamSpec {
            name: "framing",
            ty: ParamType::Choice { default: "fit", options: &["fit", "sphere"] },
            doc: "fit: the model's box as projected in this view fills the frame (stills); sphere: its bounding sphere does, the same size as the model turns (turntables)",
        },
        ParamSpec {
            name: "translate",
            ty: ParamType::Vec3 { default: [0.0, 0.0, 0.0], min: -10.0, max: 10.0 },
            doc: "model offset along the camera's right, up and back axes, in model radii; near/far follow the model",
        },
        ParamSpec {
            name: "light",
            ty: ParamType::Choice { default: "auto", options: &["auto", "custom"] },
            doc: "auto: the file's directional light, else a key light 32° above-left of the view axis that turns with the camera; custom: light_direction and light_color",
        },
        ParamSpec {
            name: "light_direction",
            ty: ParamType::Vec3 { default: [-0.4, 0.8, 0.45], min: -1.0, max: 1.0 },
            doc: "world-space direction toward the light (custom light; need not be unit length, must not be zero)",
        },
        ParamSpec {
            name: "light_color",
            ty: ParamType::Vec3 { default: [1.0, 1.0, 1.0], min: 0.0, max: 1000.0 },
            doc: "linear light colour × intensity (custom light)",
        },
        ParamSpec {
            name: "crease_angle",
            ty: ParamType::float(30.0, 0.0, 180.0),
            doc: "OBJ meshes without normals: faces meeting at a larger angle (degrees) are shaded apart, smaller ones smoothly (Blender's auto smooth); read when the model is loaded",
        },
        ParamSpec {
            name: "textures",
            ty: ParamType::Bool { default: true },
            doc: "use the materials' colour textures; false = base colours only (the paper's fig. 11 drops them to show the paper)",
        },
        ParamSpec {
            name: "reversed_z",
            ty: ParamType::Bool { default: false },
            doc: "reversed-Z depth: near plane at depth 1, far at 0, test Greater, clear 0 (changes the zbuffer output only)",
        },
        ParamSpec {
            name: "depth_buffer",
            ty: ParamType::Choice { default: "float32", options: &["float32", "fixed24"] },
            doc: "the depth test's buffer: Depth32Float, or Depth24Plus (24-bit fixed point where the adapter has it): what decides which surface is in front",
        },
        ParamSpec {
            name: "gbuffer_precision",
            ty: ParamType::Choice { default: "full", options: &["full", "half"] },
            doc: "linear depth and positions as 32-bit floats, or rounded to 16-bit floats as a half-float G-buffer would store them (an emulation: the targets stay 32-bit, so it shows the error, not the bandwidth saved; where 32-bit targets are packed, GL, positions are rebuilt from the rounded depth)",
        },
    ],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

static HINTS: KindHints = KindHints {
    // Cleared to 0 where no triangle lands, on every backend (where positions are
    // rebuilt from the depth, GL, the far plane's depth gives 0 too:
    // `shaders/runtime/float_targets.wgsl`). Depth and the raw depth are not: the far
    // plane's values, which change with the camera.
    off_model: &[
        ("albedo", [0.0; 4]),
        ("normal", [0.0; 4]),
        ("position", [0.0; 4]),
        ("mask", [0.0; 4]),
        ("face_normal", [0.0; 4]),
        ("material", [0.0; 4]),
    ],
    // The linear depth is the position's distance along its pixel's view ray.
    depth_of_position: &[("position", "depth")],
    // Zeros off the model, or the far plane's depth.
    constant_off_model: true,
    surface,
    ..KindHints::NONE
};

/// With a 32-bit float depth buffer, the model depth's format: both then find the same front
/// surface. With `fixed24` its own depth test decides, so every value is stored (that
/// test is what the option shows; [`KindHints::surface`]).
fn surface(p: &ParamSet) -> bool {
    depth_format(p) == wgpu::TextureFormat::Depth32Float
}

crate::uniform_struct! {
    /// Mirrors `SurfaceParams` in `shaders/shared/surface.wgsl`, the scene pass's
    /// `params` and a fused pass's that computes G-buffer values from the mesh.
    struct Params {
        /// 1: sample the colour textures.
        textured: f32,
        /// 1: depth and positions rounded to half floats.
        half_precision: f32,
        _pad: [f32; 2],
    }
}

/// The depth attachment format of the G-buffer pass (`depth_buffer`).
fn depth_format(p: &ParamSet) -> wgpu::TextureFormat {
    match p.choice("depth_buffer") {
        "fixed24" => wgpu::TextureFormat::Depth24Plus,
        _ => wgpu::TextureFormat::Depth32Float,
    }
}

/// Its pass shader (entries of its own besides the full-screen pass).
pub(super) const WGSL: &str = include_str!("../../shaders/scene.wgsl");

impl NodeKind for Scene {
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
        // The camera and light are in the frame uniforms, materials in their groups.
        let textured = if p.bool("textures") { 1.0 } else { 0.0 };
        let half_precision = if p.choice("gbuffer_precision") == "half" {
            1.0
        } else {
            0.0
        };
        UniformBytes::of(&Params {
            textured,
            half_precision,
            _pad: [0.0; 2],
        })
    }

    fn scratch_bytes(&self, _p: &ParamSet, written: &[bool], width: u32, height: u32) -> u64 {
        // The G-buffer pass: its Depth32Float attachment, and two packed targets where
        // floats are packed (12 bytes a pixel). The rest position's pass after it, only
        // where it is read: that depth still held as the model depth, a depth of its
        // own and, packed, an Rgba32Uint target (24).
        let per_pixel = if written.get(REST) == Some(&true) {
            24
        } else {
            12
        };
        u64::from(width) * u64::from(height) * per_pixel
    }

    fn frame_uniforms(
        &self,
        p: &ParamSet,
        model: &Model,
        width: u32,
        height: u32,
    ) -> Option<Result<FrameUniforms, RuntimeError>> {
        Some(frame_uniforms(p, model, width, height))
    }

    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        // Every value read is drawn by the passes that read it (`Plan::drawn`): the
        // camera and light are this frame's uniforms already, so no pass is needed.
        let rest = ctx.outputs()[REST];
        let rest_depth = (
            depth_format(&ctx.node().params),
            ctx.node().params.bool("reversed_z"),
        );
        if ctx.outputs()[..REST].iter().all(Option::is_none) {
            return match rest {
                Some(out) => super::scene_rest::encode(ctx, out, rest_depth, (true, true)),
                None => Ok(()),
            };
        }
        let depth = DepthUse::new(ctx);
        let layout = GBufferLayout::new(ctx, depth.reversed, depth.format, depth.on_model_depth());
        check_target_limits(&ctx.node().id, &layout.targets, ctx.gpu())?;
        let (pipeline, params_group) = gbuffer_pipeline(ctx, &layout, &depth)?;
        let scratch = Scratch::acquire(ctx, &layout, &depth);
        let (views, clears) = target_views(
            &ctx.outputs()[..REST],
            &scratch,
            ctx.frame().depth_range.y,
            depth.clear,
        );
        let attachments = load_or_clear(ctx, &views, clears);
        let unpacks = unpacks(&ctx.outputs()[..REST], &scratch);
        let depth_target = wgpu::RenderPassDepthStencilAttachment {
            view: &scratch.depth_view,
            depth_ops: Some(depth.operations()),
            stencil_ops: None,
        };
        let label = ctx.node().id.as_str();
        ctx.draw_model(
            label,
            &pipeline,
            (&attachments, Some(depth_target)),
            (&[(2, &params_group)], Some(1)),
            (true, unpacks.is_empty() && rest.is_none()),
        );
        let count = unpacks.len();
        for (i, (what, packed, out)) in unpacks.into_iter().enumerate() {
            ctx.unpack(what, packed, out, i + 1 == count && rest.is_none())?;
        }
        scratch.release(ctx, depth.shares_model_depth);
        match rest {
            Some(out) => super::scene_rest::encode(ctx, out, rest_depth, (false, true)),
            None => Ok(()),
        }
    }
}

/// How the G-buffer pass uses its depth attachment this frame.
struct DepthUse {
    /// `reversed_z`.
    reversed: bool,
    /// `depth_buffer`'s format.
    format: wgpu::TextureFormat,
    /// With the model depth's format this pass's depth is the frame's model depth
    /// (`PassContext::model_depth`: the same vertex transform, `inkgraph::surface`,
    /// invariant). One kept from the frame before (same camera, model and size) is
    /// drawn over under `Equal`: each covered pixel shaded once (no overdraw), no
    /// depth cleared or written. Else this pass makes it with the model depth's test and
    /// clear, so the covered passes after it test it and the frame draws no depth
    /// pass of its own.
    shares_model_depth: bool,
    /// The model depth kept from the frame before, where this pass draws over it.
    kept_model_depth: Option<wgpu::TextureView>,
    /// The depth's clear, and the raw depth's: it follows the direction, whatever the
    /// test.
    clear: f32,
    /// The depth test.
    compare: wgpu::CompareFunction,
}

impl DepthUse {
    fn new(ctx: &PassContext<'_>) -> Self {
        let reversed = ctx.node().params.bool("reversed_z");
        let format = depth_format(&ctx.node().params);
        let shares_model_depth = format == MODEL_DEPTH_FORMAT;
        let kept_model_depth = ctx.drawn_model_depth().filter(|_| shares_model_depth);
        let compare = match (kept_model_depth.is_some(), reversed) {
            (true, _) => wgpu::CompareFunction::Equal,
            (false, true) => wgpu::CompareFunction::Greater,
            (false, false) => wgpu::CompareFunction::Less,
        };
        DepthUse {
            reversed,
            format,
            shares_model_depth,
            kept_model_depth,
            clear: if reversed { 0.0 } else { 1.0 },
            compare,
        }
    }

    /// Whether the pass draws over a kept model depth.
    fn on_model_depth(&self) -> bool {
        self.kept_model_depth.is_some()
    }

    /// A kept model depth is loaded, else the depth cleared; stored only as the model depth.
    fn operations(&self) -> wgpu::Operations<f32> {
        wgpu::Operations {
            load: if self.on_model_depth() {
                wgpu::LoadOp::Load
            } else {
                wgpu::LoadOp::Clear(self.clear)
            },
            store: if self.shares_model_depth {
                wgpu::StoreOp::Store
            } else {
                wgpu::StoreOp::Discard
            },
        }
    }
}

/// The G-buffer pass's pipeline for `layout` and `depth` (built once per variant), and
/// its params group (group 2).
fn gbuffer_pipeline(
    ctx: &mut PassContext<'_>,
    layout: &GBufferLayout,
    depth: &DepthUse,
) -> Result<(wgpu::RenderPipeline, wgpu::BindGroup), RuntimeError> {
    let targets = layout.targets.clone();
    let key = PipelineKey {
        kind: SPEC.kind,
        variant: Variant::Own(layout.variant),
        targets: targets.clone(),
    };
    let device = &ctx.gpu().device;
    let params_layout = ctx.pipelines().extra_layout(
        device,
        "scene.params_layout",
        &[uniform_entry(0, wgpu::ShaderStages::FRAGMENT)],
    );
    let params = ctx.params_buffer();
    let params_group = ctx.own_bind_group(&params_layout, &[params], &[], &[]);
    let frame_layout = ctx.frame_group().1;
    let material_layout = &ctx.scene().material_layout;
    let wgsl = WGSL;
    let fragment_entry = layout.fragment_entry;
    let (depth_format, compare) = (depth.format, depth.compare);
    let pipeline = ctx.pipelines().pipeline(key, |cache| {
        let module = cache.module(device, SPEC.kind, wgsl)?;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene.layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(material_layout),
                Some(&params_layout),
            ],
            immediate_size: 0,
        });
        let color = color_targets(&targets);
        Ok(MeshPipeline {
            label: "scene.pipeline",
            layout: &layout,
            module: &module,
            vertex_entry: "vs_main",
            fragment: Some((fragment_entry, &color)),
            depth_format,
            depth_compare: compare,
        }
        .build(device))
    })?;
    Ok((pipeline, params_group))
}

/// The textures the G-buffer pass borrows from the pool.
struct Scratch {
    /// Its depth attachment, unless it draws over a kept model depth.
    depth: Option<PooledTexture>,
    /// The depth attachment's view: `depth`'s or the kept model depth's.
    depth_view: wgpu::TextureView,
    /// Packed float targets (adapters without 32-bit float attachments): the linear
    /// depth (also the source of positions) and the raw depth, as bytes.
    packed_depth: Option<PooledTexture>,
    packed_zbuffer: Option<PooledTexture>,
}

impl Scratch {
    fn acquire(ctx: &mut PassContext<'_>, layout: &GBufferLayout, depth: &DepthUse) -> Self {
        let (width, height) = ctx.size();
        let (texture, depth_view) = match depth.kept_model_depth.clone() {
            Some(view) => (None, view),
            None => {
                let texture = ctx.scratch(depth.format, width, height);
                let view = texture.view.clone();
                (Some(texture), view)
            }
        };
        let packed_depth = layout
            .packed_depth
            .then(|| ctx.scratch(PACKED_FORMAT, width, height));
        let packed_zbuffer = layout
            .packed_zbuffer
            .then(|| ctx.scratch(PACKED_FORMAT, width, height));
        Scratch {
            depth: texture,
            depth_view,
            packed_depth,
            packed_zbuffer,
        }
    }

    /// Gives the depth to the frame as its model depth where it `shares_model_depth`, and the rest
    /// back to the pool.
    fn release(self, ctx: &mut PassContext<'_>, shares_model_depth: bool) {
        let depth = match self.depth {
            Some(depth) if shares_model_depth => {
                ctx.set_model_depth(depth);
                None
            }
            depth => depth,
        };
        for t in [depth, self.packed_depth, self.packed_zbuffer]
            .into_iter()
            .flatten()
        {
            ctx.release(t);
        }
    }
}

/// The pass's colour targets, one per output (the packed textures in place of the
/// depth and raw depth where they are packed; positions are then unpacked from the
/// depth), and each one's clear: 0, or the far plane's depth and the raw depth's clear
/// `clear_depth`.
fn target_views<'v>(
    outputs: &[Option<&'v wgpu::TextureView>],
    scratch: &'v Scratch,
    far: f32,
    clear_depth: f32,
) -> (Vec<Option<&'v wgpu::TextureView>>, [wgpu::Color; 8]) {
    let mut clears = [
        wgpu::Color::TRANSPARENT,
        wgpu::Color::TRANSPARENT,
        solid(far),
        wgpu::Color::TRANSPARENT,
        wgpu::Color::TRANSPARENT,
        solid(clear_depth),
        wgpu::Color::TRANSPARENT,
        wgpu::Color::TRANSPARENT,
    ];
    let mut views = outputs.to_vec();
    if let Some(t) = &scratch.packed_depth {
        views[DEPTH] = Some(&t.view);
        views[POSITION] = None;
        clears[DEPTH] = packed_clear(far);
    }
    if let Some(t) = &scratch.packed_zbuffer {
        views[ZBUFFER] = Some(&t.view);
        clears[ZBUFFER] = packed_clear(clear_depth);
    }
    (views, clears)
}

/// The colour attachments of `views`, cleared to `clears` by the pass, or loaded where
/// they are cleared before it.
fn load_or_clear<'v>(
    ctx: &mut PassContext<'_>,
    views: &[Option<&'v wgpu::TextureView>],
    clears: [wgpu::Color; 8],
) -> Vec<Option<wgpu::RenderPassColorAttachment<'v>>> {
    // wgpu 30's GL backend sends each clear to the wrong draw buffer when the
    // attachment list has holes (it counts only the present ones), so there the
    // targets are cleared one pass each and the G-buffer pass loads them.
    let last = views.iter().rposition(Option::is_some).unwrap_or(0);
    let holes = views[..last].iter().any(Option::is_none);
    let separate_clears = holes && ctx.gpu().info.backend == wgpu::Backend::Gl;
    if separate_clears {
        for (view, clear) in views.iter().zip(clears) {
            if let Some(view) = view {
                ctx.clear_target(view, clear);
            }
        }
    }
    color_attachments(
        views,
        clears.iter().map(|clear| {
            if separate_clears {
                wgpu::LoadOp::Load
            } else {
                wgpu::LoadOp::Clear(*clear)
            }
        }),
    )
}

/// The conversions after the pass from its packed targets to the read outputs (the
/// linear depth, positions rebuilt from it, the raw depth), in order.
fn unpacks<'v>(
    outputs: &[Option<&'v wgpu::TextureView>],
    scratch: &'v Scratch,
) -> Vec<(Unpack, &'v wgpu::TextureView, &'v wgpu::TextureView)> {
    let mut unpacks = Vec::new();
    if let Some(t) = &scratch.packed_depth {
        if let Some(out) = outputs[DEPTH] {
            unpacks.push((Unpack::R32, &t.view, out));
        }
        if let Some(out) = outputs[POSITION] {
            unpacks.push((Unpack::PositionFromDepth, &t.view, out));
        }
    }
    if let (Some(t), Some(out)) = (&scratch.packed_zbuffer, outputs[ZBUFFER]) {
        unpacks.push((Unpack::R32, &t.view, out));
    }
    unpacks
}

/// Output indices of the albedo and of the G-buffer targets that may be packed.
const ALBEDO: usize = 0;
const DEPTH: usize = 2;
const POSITION: usize = 3;
const ZBUFFER: usize = 5;
/// The rest position, drawn apart (`scene_rest`): the outputs before it are the
/// G-buffer pass's targets.
const REST: usize = 8;

/// A clear colour of one value in the red channel.
fn solid(value: f32) -> wgpu::Color {
    wgpu::Color {
        r: f64::from(value),
        g: 0.0,
        b: 0.0,
        a: 1.0,
    }
}

/// The G-buffer pass's targets this frame: the read outputs, with 32-bit float ones
/// packed where the adapter cannot render them (see `runtime::float_targets`).
struct GBufferLayout {
    /// Pipeline variant (reversed-Z, packing, depth format, over a kept model depth).
    variant: &'static str,
    /// `fs_main`, or `fs_packed` which writes depth and raw depth as bytes; each with
    /// `_geometry` where the albedo is not written: the colour texture is not sampled.
    fragment_entry: &'static str,
    /// One format per output location (`None`: not written).
    targets: Vec<Option<wgpu::TextureFormat>>,
    /// Linear depth is rendered packed (for the depth output and/or positions).
    packed_depth: bool,
    /// The raw depth is rendered packed.
    packed_zbuffer: bool,
}

/// Pipeline variants by (packed, reversed-Z, 24-bit depth); over a kept model depth, by packed
/// alone (`Equal` whatever the depth's direction).
const VARIANTS: [[[&str; 2]; 2]; 2] = [
    [["", "depth24"], ["reversed_z", "reversed_z_depth24"]],
    [
        ["packed", "packed_depth24"],
        ["packed_reversed_z", "packed_reversed_z_depth24"],
    ],
];

impl GBufferLayout {
    fn new(
        ctx: &PassContext<'_>,
        reversed: bool,
        depth: wgpu::TextureFormat,
        on_model_depth: bool,
    ) -> Self {
        let mut targets = ctx.output_formats();
        targets.truncate(REST);
        let pack = targets
            .iter()
            .flatten()
            .any(|f| needs_packing(ctx.gpu().targets.float32, *f));
        let depth24 = depth == wgpu::TextureFormat::Depth24Plus;
        let textured = targets[ALBEDO].is_some();
        let variant = if on_model_depth {
            ["on_model_depth", "packed_on_model_depth"][usize::from(pack)]
        } else {
            VARIANTS[usize::from(pack)][usize::from(reversed)][usize::from(depth24)]
        };
        if !pack {
            return GBufferLayout {
                variant,
                fragment_entry: if textured { "fs_main" } else { "fs_geometry" },
                targets,
                packed_depth: false,
                packed_zbuffer: false,
            };
        }
        let packed_depth = targets[DEPTH].is_some() || targets[POSITION].is_some();
        let packed_zbuffer = targets[ZBUFFER].is_some();
        targets[DEPTH] = packed_depth.then_some(PACKED_FORMAT);
        targets[POSITION] = None;
        targets[ZBUFFER] = packed_zbuffer.then_some(PACKED_FORMAT);
        GBufferLayout {
            variant,
            fragment_entry: if textured {
                "fs_packed"
            } else {
                "fs_packed_geometry"
            },
            targets,
            packed_depth,
            packed_zbuffer,
        }
    }
}

/// How to load a model for `graph`: the scene node's `crease_angle` (the default when
/// the graph has no scene node). Normals are computed on load, so a change needs a
/// reload.
pub fn load_options(graph: &crate::graph::Graph) -> LoadOptions {
    let mut options = LoadOptions::default();
    if let Some(scene) = graph.nodes.values().find(|n| n.spec.kind == SPEC.kind) {
        options.crease_angle_degrees = f64::from(scene.params.f32("crease_angle"));
    }
    options
}

/// Camera, model transform and light for this frame, from the node's parameters.
fn frame_uniforms(
    p: &ParamSet,
    model: &Model,
    width: u32,
    height: u32,
) -> Result<FrameUniforms, RuntimeError> {
    let mode: CameraMode = p.choice("camera").parse()?;
    let framing: Framing = p.choice("framing").parse()?;
    let [tx, ty, tz] = p.vec3("translate");
    let setup = CameraSetup {
        mode,
        rotate_deg: Vec3::from(p.vec3("rotate")),
        fov_y_deg: p.f32("fov"),
        aspect: width as f32 / height as f32,
        framing,
        translate: Vec3::new(tx, ty, tz),
    };
    // The camera places the offset model too (in radii along its axes), so near/far
    // follow it.
    let camera = frame_model(model, &setup)?;
    let radius = model.framed_bounds().radius().max(f32::MIN_POSITIVE);
    let world_from_model = camera.model;

    let (to_light, light_color) = match p.choice("light") {
        "custom" => {
            let d = unit_direction(p.vec3("light_direction").into()).ok_or_else(|| {
                RuntimeError::Graph(
                    "scene.light_direction must not be [0, 0, 0] with light: \"custom\""
                        .to_string(),
                )
            })?;
            (d, Vec3::from(p.vec3("light_color")))
        }
        _ => {
            let light = key_light(model, camera.view);
            (-light.direction.normalize_or(Vec3::NEG_Y), light.color)
        }
    };

    // Shadow camera: orthographic along the light, fitted to the bounding sphere.
    let centre = world_from_model.transform_point3(model.framed_bounds().center());
    let up = if to_light.y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let light_view = Mat4::look_at_rh(centre + to_light * 2.0 * radius, centre, up);
    let light_proj =
        Mat4::orthographic_rh(-radius, radius, -radius, radius, radius * 0.5, radius * 3.5);

    let reversed = p.bool("reversed_z");
    let clip_from_view = if reversed {
        reversed_z(camera.proj, camera.near, camera.far, camera.orthographic)
    } else {
        camera.proj
    };

    let light_dir_view = (camera.view * to_light.extend(0.0))
        .truncate()
        .normalize_or(Vec3::Z);
    Ok(FrameUniforms {
        view_from_world: camera.view,
        clip_from_view,
        view_from_clip: clip_from_view.inverse(),
        world_from_model,
        light_clip_from_world: light_proj * light_view,
        // In f64: the view's inverse composed without a second rounding of each factor.
        light_clip_from_view: (light_proj.as_dmat4()
            * light_view.as_dmat4()
            * camera.view.as_dmat4().inverse())
        .as_mat4(),
        light_dir_view: light_dir_view.extend(0.0),
        light_color: light_color.extend(1.0),
        size: size_vec(width, height),
        depth_range: Vec4::new(
            camera.near,
            camera.far,
            if camera.orthographic { 1.0 } else { 0.0 },
            if reversed { 1.0 } else { 0.0 },
        ),
        translation: Vec4::new(tx * radius, ty * radius, tz * radius, 0.0),
        supersample: Vec4::X,
    })
}

/// The projection `proj` (near `n`, far `f`, wgpu depth) with reversed depth: d' = 1 − d,
/// near → 1, far → 0. Only the depth row changes, and it is rebuilt from n and f in f64
/// rather than as `w − z` in f32, which would cancel away n/(f − n) when f/n is large —
/// the very precision reversed-Z is for. The result equals glam's projection with near
/// and far swapped.
pub fn reversed_z(proj: Mat4, near: f32, far: f32, orthographic: bool) -> Mat4 {
    let (n, f) = (f64::from(near), f64::from(far));
    // z_clip = a · z_view + b · w_view (the view looks along -z).
    let (a, b) = if orthographic {
        (1.0 / (f - n), f / (f - n))
    } else {
        (n / (f - n), n * f / (f - n))
    };
    let mut reversed = proj;
    reversed.z_axis.z = a as f32;
    reversed.w_axis.z = b as f32;
    reversed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reversed_z_is_the_projection_with_near_and_far_swapped() {
        for (n, f) in [(0.5f32, 4.0f32), (1.0, 1e6)] {
            let cases = [
                (
                    Mat4::perspective_rh(0.7, 1.3, n, f),
                    Mat4::perspective_rh(0.7, 1.3, f, n),
                    false,
                ),
                (
                    Mat4::orthographic_rh(-2.0, 2.0, -1.0, 1.0, n, f),
                    Mat4::orthographic_rh(-2.0, 2.0, -1.0, 1.0, f, n),
                    true,
                ),
            ];
            for (proj, swapped, orthographic) in cases {
                let ours = reversed_z(proj, n, f, orthographic);
                let close = ours
                    .to_cols_array()
                    .iter()
                    .zip(swapped.to_cols_array())
                    .all(|(x, y)| (x - y).abs() <= 1e-6 * y.abs().max(1.0));
                assert!(close, "{ours} vs {swapped}");
                for z in [n, (n * f).sqrt(), f] {
                    let clip = ours * Vec4::new(0.0, 0.0, -z, 1.0);
                    let d = clip.z / clip.w;
                    let expected = if z == n {
                        1.0
                    } else if z == f {
                        0.0
                    } else {
                        d
                    };
                    assert!((d - expected).abs() < 1e-6, "n {n} f {f} z {z}: {d}");
                }
            }
        }
    }
}
