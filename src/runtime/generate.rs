//! The WGSL of a fused group ([`crate::plan::Group`]): one full-screen pass that loads
//! every texture the group reads from outside, calls each member's `apply` (imported from
//! `shaders/pointwise/<kind>.wgsl`) in order, passing values between members in
//! registers, and writes the root's read outputs. Members with resources of their own
//! (the light's depth map, the paper) get them as further bindings, made by their
//! `prepare` before the pass.
//!
//! A pass that reads the G-buffer draws the model over the frame's depth of it
//! (`Generated::covered`): `fs_background` is drawn first on every pixel, with the inputs
//! constant off the model folded in (or, where it is one value everywhere, the runtime
//! clears to it instead: `Generated::uniform_background`), then `fs_main` on the
//! model's pixels. Where the plan has drawn G-buffer values (`Plan::drawn`), the pass
//! draws the mesh again and computes them from it (`inkgraph::surface`) rather than
//! loading them; where it loads every value (a model of small triangles: the runtime
//! then takes none out of the G-buffer), one full-screen triangle reaches the model's
//! pixels by their depth (`vs_model_pixels`).
//!
//! A value passed inside the pass keeps the channels and range its texture would, and
//! is rounded as the texture would store it (half floats, 8-bit unorm) where a later
//! threshold could tell (`rounded_values`), so a fused frame computes what the unfused
//! one does: a cel level boundary must not move because a light term skipped its f16
//! rounding. A colour on its way through tone map, ink, paper and gamma is not rounded.
//!
//! The text depends only on the group's structure (member kinds, their wiring, which
//! inputs are open), never on parameter values, which live in one uniform per member:
//! generated modules and pipelines are cached by that text and the target formats, so a
//! slider builds no pipeline.

use std::collections::{HashMap, HashSet};
use std::fmt::Write;

use crate::graph::{Graph, SocketType};
use crate::plan::{Group, Plan, ResourceId, Step};

use super::formats::MODEL_DEPTH_FORMAT;
use super::formats::{format_of, sample_type};
use super::gpu_scene::MeshPipeline;
use super::kind::NodeKind;
use super::pipelines::OwnResource;
use super::pipelines::{
    color_targets, depth_test, fullscreen_render_pipeline, fullscreen_render_pipeline_from,
    fullscreen_render_pipeline_over, uniform_entry, PipelineCache,
};
use super::RuntimeError;

/// Where a bound texture of the generated pass comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Binding {
    /// A resource of the plan, written by an earlier step.
    Resource(ResourceId),
    /// An optional input left open: the neutral 1×1 texture of this type.
    Open(SocketType),
}

/// A group's generated pass.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The WGSL (imports the members' pointwise modules).
    pub wgsl: String,
    /// Node ids of the members, in order: group 1 bindings `0..members.len()` are their
    /// params uniforms.
    pub members: Vec<String>,
    /// The textures bound after the uniforms, in binding order.
    pub textures: Vec<Binding>,
    /// Members with resources of their own ([`NodeKind::own_resources`]), in order: the
    /// pass binds their textures after `textures`, then their samplers, member by member.
    pub preparing: Vec<String>,
    /// The types of those textures, then of those samplers, in binding order.
    pub own: Vec<OwnResource>,
    /// Whether the pass reads inputs constant off the model, and so has `fs_background`
    /// besides `fs_main`, and `vs_model_depth` (with `surface`) or `vs_model_pixels`: the
    /// runtime draws the background full-screen with the constants, then the model's
    /// pixels over it ([`PassContext::draw_cover`](super::PassContext::draw_cover)).
    pub covered: bool,
    /// The node whose drawn values ([`Plan::drawn`]) the pass computes from the mesh:
    /// its params uniform is group 1 binding `members.len()` (the textures follow it),
    /// and the model's materials are group 2, bound per draw.
    pub surface: Option<String>,
    /// With `covered`: whether `fs_background` is one value on every pixel (it reads only
    /// constants and no member uses the pixel's position, [`KindHints::uses_pixel`](crate::runtime::KindHints::uses_pixel)), so
    /// the runtime may clear the targets to it instead of drawing it.
    pub uniform_background: bool,
}

/// A constant `vec4<f32>` in WGSL (exact: `{:?}` writes the shortest round trip).
fn vec4([r, g, b, a]: [f32; 4]) -> String {
    format!("vec4<f32>({r:?}, {g:?}, {b:?}, {a:?})")
}

/// The WGSL storing `v` the way a texture of `format` would, read back as `vec4`.
fn stored(format: wgpu::TextureFormat, v: &str) -> String {
    use wgpu::TextureFormat::*;
    match format {
        Rgba16Float => format!("as_rgba16f({v})"),
        R8Unorm => format!("as_r8unorm({v})"),
        R32Float => format!("as_r32f({v})"),
        _ => v.to_string(),
    }
}

/// [`stored`] without the rounding: the channels a texture of `format` has and the
/// range it clamps to (half floats need no clamp: values are within `HALF_MAX`).
fn unrounded(format: wgpu::TextureFormat, v: &str) -> String {
    use wgpu::TextureFormat::*;
    match format {
        R8Unorm => format!("as_unorm_range({v})"),
        R32Float => format!("as_r32f({v})"),
        _ => v.to_string(),
    }
}

/// The internal values of `steps` (a group's members in order) that are rounded as
/// their textures would store them: those a threshold downstream could tell from the
/// unrounded value, because a member reads them (or a value made from them) through an
/// input that is not continuous (`KindHints::continuous_inputs`: cel levels, hatch and
/// shadow tests). Elsewhere the rounding changes the pass's result by about the half
/// float's 2^-11 at most, far under the 1/255 fused and unfused frames agree within,
/// and costs some 30 instructions a value on every pixel.
fn rounded_values(
    steps: &[Step],
    kind_of: &dyn Fn(&str) -> &'static dyn NodeKind,
) -> HashSet<ResourceId> {
    let mut rounded = HashSet::new();
    for step in steps.iter().rev() {
        let kind = kind_of(&step.node);
        let feeds_a_threshold = step
            .outputs
            .iter()
            .flatten()
            .any(|rid| rounded.contains(rid));
        for (index, rid) in step.inputs.iter().enumerate() {
            if let Some(rid) = rid {
                if feeds_a_threshold || !kind.hints().continuous_in(index) {
                    rounded.insert(*rid);
                }
            }
        }
    }
    rounded
}

const STORAGE_HELPERS: &str = "
// f32 to half float precision, rounding toward zero as lavapipe stores a render target:
// with ties-to-even one cel level flipped at one pixel of 4096 (spot, cel.ron), with
// truncation every preset on every model matched (tests/fusion.rs). An adapter that
// rounds to nearest may see such a flip where a term lies on a level boundary.
// (pack2x16float would need a capability naga does not grant every backend.) Values
// are finite and within HALF_MAX (store_color); below 2^-14 half floats are subnormal,
// multiples of 2^-24.
fn to_f16(x: f32) -> f32 {
    let b = bitcast<u32>(x);
    if ((b >> 23u) & 0xffu) < 113u {
        return trunc(x * 16777216.0) / 16777216.0;
    }
    return bitcast<f32>(b & 0xffffe000u);
}

fn as_rgba16f(v: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(to_f16(v.x), to_f16(v.y), to_f16(v.z), to_f16(v.w));
}

fn as_r8unorm(v: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(round(clamp(v.x, 0.0, 1.0) * 255.0) / 255.0, 0.0, 0.0, 1.0);
}

fn as_r32f(v: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(v.x, 0.0, 0.0, 1.0);
}

fn as_unorm_range(v: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(clamp(v.x, 0.0, 1.0), 0.0, 0.0, 1.0);
}
";

/// Writes the pass of `group` of `plan` (a plan of `graph`); `kind_of` gives each
/// member's implementation by node id (its own resources, its `apply` entry), `off_model` the value of a resource on every pixel
/// the model does not cover, where it is one constant there ([`KindHints::off_model`](crate::runtime::KindHints::off_model)).
pub fn generate(
    graph: &Graph,
    plan: &Plan,
    group: &Group,
    kind_of: &dyn Fn(&str) -> &'static dyn NodeKind,
    off_model: &dyn Fn(ResourceId) -> Option<[f32; 4]>,
) -> Generated {
    let steps = &plan.steps[group.members.clone()];
    let members = Members::collect(graph, plan, steps, kind_of);
    let pass = Pass {
        graph,
        plan,
        steps,
        members: &members,
        off_model,
        surface: members
            .drawn
            .first()
            .map(|rid| plan.resources[*rid].producer.node.clone()),
    };
    let mut wgsl = String::new();
    pass.write_header(&mut wgsl);
    pass.write_bindings(&mut wgsl);
    pass.write_targets(&mut wgsl);
    pass.write_fragment(&mut wgsl, "fs_main", false);
    let covered = pass.covered();
    if covered {
        pass.write_fragment(&mut wgsl, "fs_background", true);
        pass.write_model_vertex(&mut wgsl);
    }
    let uniform_background = covered && pass.background_is_uniform();
    let Pass { surface, .. } = pass;
    Generated {
        wgsl,
        members: steps.iter().map(|s| s.node.clone()).collect(),
        textures: members.textures,
        preparing: members.preparing,
        own: members
            .own_textures
            .into_iter()
            .chain(members.own_samplers)
            .collect(),
        covered,
        surface,
        uniform_background,
    }
}

/// What the walk over a group's members gathers: the calls of the fragment entries, and
/// what those calls read, which the pass then declares and loads.
#[derive(Default)]
struct Members {
    /// Each member's `apply` call (`o_<j>`), then its outputs a later member reads, as
    /// values `v_<rid>`: the part `fs_main` and `fs_background` share.
    body: String,
    /// The textures read from outside the group, each bound once (`t_<k>`, `in_<k>`).
    textures: Vec<Binding>,
    /// The members' kinds, each once, in order: their pointwise modules.
    imports: Vec<&'static str>,
    /// Drawn values, computed in `fs_main` from the model's surface at the fragment.
    drawn: Vec<ResourceId>,
    /// The members with resources of their own ([`Generated::preparing`]).
    preparing: Vec<String>,
    /// Whether a member uses the pixel's position ([`NodeKind::uses_pixel`]).
    uses_pixel: bool,
    /// The members' own textures, then their own samplers, in binding order.
    own_textures: Vec<OwnResource>,
    own_samplers: Vec<OwnResource>,
}

impl Members {
    /// Walks `steps` (a group's members in order), writing each member's call.
    fn collect(
        graph: &Graph,
        plan: &Plan,
        steps: &[Step],
        kind_of: &dyn Fn(&str) -> &'static dyn NodeKind,
    ) -> Members {
        // The internal resources, each a value `v_<rid>` of the pass, rounded once as its
        // texture would store it where a later threshold could tell.
        let mut internal: HashMap<ResourceId, String> = HashMap::new();
        let rounded = rounded_values(steps, kind_of);
        let mut members = Members::default();
        for (j, step) in steps.iter().enumerate() {
            let spec = graph.nodes[&step.node].spec;
            if !members.imports.contains(&spec.kind) {
                members.imports.push(spec.kind);
            }
            let mut args = vec![format!("params_{j}"), "p".to_string()];
            for (rid, socket) in step.inputs.iter().zip(spec.inputs) {
                args.push(members.input(plan, &internal, *rid, socket.ty));
            }
            let kind = kind_of(&step.node);
            members.uses_pixel |= kind.hints().uses_pixel;
            members.own_resources(&step.node, kind, &mut args);
            let _ = writeln!(
                members.body,
                "    let o_{j} = {}::{}({});",
                spec.kind,
                kind.pointwise_entry(&graph.nodes[&step.node].params).apply,
                args.join(", ")
            );
            if j + 1 < steps.len() {
                for (rid, socket) in step.outputs.iter().zip(spec.outputs) {
                    if let Some(rid) = rid {
                        let value =
                            passed_on(plan, &rounded, *rid, &format!("o_{j}.{}", socket.name));
                        let _ = writeln!(members.body, "    let v_{rid} = {value};");
                        internal.insert(*rid, format!("v_{rid}"));
                    }
                }
            }
        }
        members
    }

    /// The argument for an input reading `rid` (`None`: open, of type `ty`): a value of
    /// an earlier member, a drawn value (`s_<rid>`), or a loaded texture (`t_<k>`). A
    /// resource is bound once however many members read it; each open input gets its
    /// own neutral texture.
    fn input(
        &mut self,
        plan: &Plan,
        internal: &HashMap<ResourceId, String>,
        rid: Option<ResourceId>,
        ty: SocketType,
    ) -> String {
        match rid.and_then(|rid| internal.get(&rid)) {
            Some(value) => value.clone(),
            None if rid.is_some_and(|rid| plan.resources[rid].drawn) => {
                let rid = rid.expect("drawn");
                if !self.drawn.contains(&rid) {
                    self.drawn.push(rid);
                }
                format!("s_{rid}")
            }
            None => {
                let binding = match rid {
                    Some(rid) => Binding::Resource(rid),
                    None => Binding::Open(ty),
                };
                let k = match self.textures.iter().position(|b| *b == binding) {
                    Some(k) if matches!(binding, Binding::Resource(_)) => k,
                    _ => {
                        self.textures.push(binding);
                        self.textures.len() - 1
                    }
                };
                format!("t_{k}")
            }
        }
    }

    /// Adds the own resources of member `node` (of `kind`) to its call's `args`, and to
    /// the pass's own bindings.
    fn own_resources(&mut self, node: &str, kind: &dyn NodeKind, args: &mut Vec<String>) {
        let resources = kind.own_resources();
        if !resources.is_empty() {
            self.preparing.push(node.to_string());
        }
        for resource in resources {
            if resource.is_sampler() {
                args.push(format!("own_sampler_{}", self.own_samplers.len()));
                self.own_samplers.push(*resource);
            } else {
                args.push(format!("own_{}", self.own_textures.len()));
                self.own_textures.push(*resource);
            }
        }
    }
}

/// The WGSL of a member's output `value` (of resource `rid`) passed to a later member:
/// rounded as its texture would store it where a threshold could tell (`rounded`),
/// else only cut to its channels and range.
fn passed_on(plan: &Plan, rounded: &HashSet<ResourceId>, rid: ResourceId, value: &str) -> String {
    let format = format_of(plan.resources[rid].ty);
    if rounded.contains(&rid) {
        stored(format, value)
    } else {
        unrounded(format, value)
    }
}

/// A group's pass being written, from what [`Members::collect`] gathered.
struct Pass<'a> {
    graph: &'a Graph,
    plan: &'a Plan,
    steps: &'a [Step],
    members: &'a Members,
    off_model: &'a dyn Fn(ResourceId) -> Option<[f32; 4]>,
    /// [`Generated::surface`].
    surface: Option<String>,
}

impl Pass<'_> {
    /// The root: the last member, whose read outputs are the pass's targets.
    fn root(&self) -> &Step {
        self.steps.last().expect("a group has members")
    }

    /// The group 1 uniforms: each member's params, then the surface's.
    fn uniforms(&self) -> usize {
        self.steps.len() + usize::from(self.surface.is_some())
    }

    /// The value of a bound texture on every pixel off the model, where it is a
    /// constant there (the G-buffer's zeros): a pass reading one draws the model over a
    /// background entry that has it as a constant, which the shader compiler folds.
    fn constant(&self, binding: &Binding) -> Option<[f32; 4]> {
        match binding {
            Binding::Resource(rid) => (self.off_model)(*rid),
            Binding::Open(_) => None,
        }
    }

    /// [`Generated::covered`].
    fn covered(&self) -> bool {
        let textures = &self.members.textures;
        textures.iter().any(|b| self.constant(b).is_some()) || !self.members.drawn.is_empty()
    }

    /// [`Generated::uniform_background`], given `covered`.
    fn background_is_uniform(&self) -> bool {
        !self.members.uses_pixel
            && self
                .members
                .textures
                .iter()
                .all(|b| matches!(b, Binding::Open(_)) || self.constant(b).is_some())
    }

    /// The imports (the members' modules) and the storage helpers.
    fn write_header(&self, wgsl: &mut String) {
        wgsl.push_str(
            "// Generated by inkgraph (runtime::generate): one fused pass of pointwise nodes.\n\
             #import inkgraph::frame::model_pixels_vertex\n\
             #import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped}\n",
        );
        if self.surface.is_some() {
            wgsl.push_str("#import inkgraph::surface\n");
        }
        for kind in &self.members.imports {
            let _ = writeln!(wgsl, "#import inkgraph::pointwise::{kind}");
        }
        wgsl.push_str(STORAGE_HELPERS);
        wgsl.push('\n');
    }

    /// Group 1, in the order [`Generated`] documents: the members' params, the
    /// surface's, the textures read from outside, the own textures, the own samplers.
    fn write_bindings(&self, wgsl: &mut String) {
        for (j, step) in self.steps.iter().enumerate() {
            let kind = self.graph.nodes[&step.node].spec.kind;
            let _ = writeln!(
                wgsl,
                "@group(1) @binding({j}) var<uniform> params_{j}: {kind}::Params;"
            );
        }
        if self.surface.is_some() {
            let _ = writeln!(
                wgsl,
                "{SURFACE_BINDINGS}@group(1) @binding({}) var<uniform> surface_params: surface::SurfaceParams;",
                self.steps.len()
            );
        }
        let uniforms = self.uniforms();
        for (k, _) in self.members.textures.iter().enumerate() {
            let _ = writeln!(
                wgsl,
                "@group(1) @binding({}) var in_{k}: texture_2d<f32>;",
                uniforms + k
            );
        }
        let first_own = uniforms + self.members.textures.len();
        let own_textures = &self.members.own_textures;
        for (i, resource) in own_textures.iter().enumerate() {
            let _ = writeln!(
                wgsl,
                "@group(1) @binding({}) var own_{i}: {};",
                first_own + i,
                resource.wgsl_type()
            );
        }
        for (i, resource) in self.members.own_samplers.iter().enumerate() {
            let _ = writeln!(
                wgsl,
                "@group(1) @binding({}) var own_sampler_{i}: {};",
                first_own + own_textures.len() + i,
                resource.wgsl_type()
            );
        }
    }

    /// The full-screen vertex entry and `Targets`, a field for each read output of the
    /// root at its location.
    fn write_targets(&self, wgsl: &mut String) {
        wgsl.push_str(
            "\n@vertex\nfn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {\n    \
             return fullscreen_vertex(index);\n}\n\nstruct Targets {\n",
        );
        let root = self.root();
        let root_spec = self.graph.nodes[&root.node].spec;
        for (n, (rid, socket)) in root.outputs.iter().zip(root_spec.outputs).enumerate() {
            if rid.is_some() {
                let _ = writeln!(wgsl, "    @location({n}) {}: vec4<f32>,", socket.name);
            }
        }
        wgsl.push('}');
        wgsl.push('\n');
    }

    /// The fragment entry `entry`: the model's pixels (`fs_main`), or with
    /// `off_model_pass` the background (`fs_background`), where the drawn values and the
    /// textures constant off the model are those constants.
    fn write_fragment(&self, wgsl: &mut String, entry: &str, off_model_pass: bool) {
        let vertex = if self.surface.is_some() && !off_model_pass {
            "surface::SurfaceVertex"
        } else {
            "FullscreenVertex"
        };
        let _ = writeln!(
            wgsl,
            "\n@fragment\nfn {entry}(in: {vertex}) -> Targets {{\n    let p = pixel_of(in.clip);"
        );
        self.write_drawn_values(wgsl, off_model_pass);
        for (k, binding) in self.members.textures.iter().enumerate() {
            // An open input is a 1×1 texture: the clamped load reads its one texel.
            let load = match (binding, self.constant(binding)) {
                (_, Some(value)) if off_model_pass => vec4(value),
                (Binding::Resource(_), _) => format!("textureLoad(in_{k}, p, 0)"),
                (Binding::Open(_), _) => format!("load_clamped(in_{k}, p)"),
            };
            let _ = writeln!(wgsl, "    let t_{k} = {load};");
        }
        wgsl.push_str(&self.members.body);
        wgsl.push_str("    var targets: Targets;\n");
        let root = self.root();
        let root_spec = self.graph.nodes[&root.node].spec;
        let last = self.steps.len() - 1;
        for (rid, socket) in root.outputs.iter().zip(root_spec.outputs) {
            if rid.is_some() {
                let _ = writeln!(wgsl, "    targets.{0} = o_{last}.{0};", socket.name);
            }
        }
        wgsl.push_str("    return targets;\n}\n");
    }

    /// The drawn values `s_<rid>`: computed from the model's surface at the fragment,
    /// stored as their textures would be, or off the model their constants.
    fn write_drawn_values(&self, wgsl: &mut String, off_model_pass: bool) {
        let drawn = &self.members.drawn;
        if !drawn.is_empty() && !off_model_pass {
            let drawn_albedo = drawn
                .iter()
                .any(|rid| self.plan.resources[*rid].producer.socket == TEXTURED_VALUE);
            // Sampled before any branch (textureSample needs uniform control flow), and
            // only for the albedo: the shader compiler keeps an unused sample.
            let texel = match drawn_albedo {
                true => "textureSample(base_texture, base_sampler, in.uv)",
                false => "vec4<f32>(1.0)",
            };
            let _ = writeln!(
                wgsl,
                "    let texel = {texel};\n    \
                 let front = surface::surface(in, material.base_color, material.id.x, texel, surface_params);"
            );
        }
        for rid in drawn {
            let value = if off_model_pass {
                vec4((self.off_model)(*rid).expect("a drawn value has one off the model"))
            } else {
                let resource = &self.plan.resources[*rid];
                stored(
                    format_of(resource.ty),
                    &format!("front.{}", resource.producer.socket),
                )
            };
            let _ = writeln!(wgsl, "    let s_{rid} = {value};");
        }
    }

    /// The vertex entry of the model's pixels in a covered pass: the mesh again where
    /// the pass computes drawn values, else one full-screen triangle tested against the
    /// frame's depth of the model.
    fn write_model_vertex(&self, wgsl: &mut String) {
        wgsl.push_str(if self.surface.is_some() {
            "\n@vertex\nfn vs_model_depth(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>, \
             @location(2) uv: vec2<f32>) -> surface::SurfaceVertex {\n    \
             return surface::surface_vertex(position, normal, uv);\n}\n"
        } else {
            "\n@vertex\nfn vs_model_pixels(@builtin(vertex_index) index: u32) -> FullscreenVertex {\n    \
             return model_pixels_vertex(index);\n}\n"
        });
    }
}

/// The one drawn value (a field of `inkgraph::surface`'s `Surface`, as the drawn values'
/// sockets are) made from the model's colour texture: a pass drawing none of it samples
/// no texture.
const TEXTURED_VALUE: &str = "albedo";

/// The declarations a pass computing drawn values needs: the model's material (group 2,
/// `GpuScene::material_layout`, as the scene pass binds it per draw); the scene's
/// params are `inkgraph::surface`'s `SurfaceParams`, as the scene pass binds them.
const SURFACE_BINDINGS: &str = "
struct Material {
    base_color: vec4<f32>,
    id: vec4<f32>,
}

@group(2) @binding(0) var<uniform> material: Material;
@group(2) @binding(1) var base_texture: texture_2d<f32>;
@group(2) @binding(2) var base_sampler: sampler;
";

/// Generated pipelines and their group-1 layouts, by WGSL text and target formats.
#[derive(Default)]
pub struct FusedPipelines {
    pipelines: HashMap<FusedKey, FusedPass>,
}

#[derive(Clone, PartialEq, Eq, Hash)]
struct FusedKey {
    wgsl: String,
    targets: Vec<Option<wgpu::TextureFormat>>,
}

/// The pipelines of one generated pass.
#[derive(Clone)]
pub struct FusedPass {
    /// Its group 1.
    pub layout: wgpu::BindGroupLayout,
    /// `fs_main`: full-screen, or, with `covered`, on the model's pixels only: the model
    /// drawn under an `Equal` test where the pass computes drawn values from the mesh,
    /// else one full-screen triangle at the cleared depth under a `NotEqual` test.
    pub main: wgpu::RenderPipeline,
    /// With [`Generated::covered`]: the full-screen `fs_background` drawn before the model.
    pub background: Option<wgpu::RenderPipeline>,
    /// The same under an `Equal` test, drawn where a step marked its ink
    /// (`Backdrop::OverMarks`).
    pub background_marked: Option<wgpu::RenderPipeline>,
}

impl FusedPipelines {
    /// The pipelines of `generated` for `targets`, built (and counted in
    /// [`PipelineCache::built`]) the first time this structure is seen.
    #[allow(clippy::too_many_arguments)]
    pub fn pipeline(
        &mut self,
        cache: &mut PipelineCache,
        device: &wgpu::Device,
        (frame_layout, material_layout): (&wgpu::BindGroupLayout, &wgpu::BindGroupLayout),
        generated: &Generated,
        members: &[&'static dyn NodeKind],
        texture_types: &[SocketType],
        targets: Vec<Option<wgpu::TextureFormat>>,
    ) -> Result<FusedPass, RuntimeError> {
        let key = FusedKey {
            wgsl: generated.wgsl.clone(),
            targets,
        };
        if let Some(found) = self.pipelines.get(&key) {
            return Ok(found.clone());
        }
        for kind in members {
            if let Some(source) = kind.pointwise() {
                cache.add_pointwise(kind.spec().kind, source)?;
            }
        }
        let label = generated.members.join("+");
        let module = cache.compose_uncached(device, &format!("fused:{label}"), &generated.wgsl)?;
        let uniforms = members.len() + usize::from(generated.surface.is_some());
        let mut entries: Vec<wgpu::BindGroupLayoutEntry> = (0..uniforms)
            .map(|j| uniform_entry(j as u32, wgpu::ShaderStages::FRAGMENT))
            .collect();
        entries.extend(texture_types.iter().enumerate().map(|(k, ty)| {
            wgpu::BindGroupLayoutEntry {
                binding: (uniforms + k) as u32,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: sample_type(*ty),
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }
        }));
        let first_own = entries.len();
        entries.extend(
            generated
                .own
                .iter()
                .enumerate()
                .map(|(i, r)| r.layout_entry((first_own + i) as u32)),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(&label),
            entries: &entries,
        });
        let mut groups = vec![Some(frame_layout), Some(&layout)];
        if generated.surface.is_some() {
            groups.push(Some(material_layout));
        }
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(&label),
            bind_group_layouts: &groups,
            immediate_size: 0,
        });
        let pass = if generated.covered {
            let color = color_targets(&key.targets);
            // Drawn values need the mesh's interpolants; a pass loading every value
            // reaches the model's pixels with one triangle (`model_pixels_vertex`).
            let main = if generated.surface.is_some() {
                MeshPipeline {
                    label: &label,
                    layout: &pipeline_layout,
                    module: &module,
                    vertex_entry: "vs_model_depth",
                    fragment: Some(("fs_main", &color)),
                    depth_format: MODEL_DEPTH_FORMAT,
                    depth_compare: wgpu::CompareFunction::Equal,
                }
                .build(device)
            } else {
                fullscreen_render_pipeline_from(
                    device,
                    &label,
                    Some(&pipeline_layout),
                    (&module, "vs_model_pixels", "fs_main"),
                    &key.targets,
                    Some(depth_test(false, wgpu::CompareFunction::NotEqual)),
                )
            };
            FusedPass {
                layout,
                main,
                background: Some(fullscreen_render_pipeline_over(
                    device,
                    &label,
                    Some(&pipeline_layout),
                    (&module, "fs_background"),
                    &key.targets,
                    Some(depth_test(false, wgpu::CompareFunction::Always)),
                )),
                background_marked: Some(fullscreen_render_pipeline_over(
                    device,
                    &label,
                    Some(&pipeline_layout),
                    (&module, "fs_background"),
                    &key.targets,
                    Some(depth_test(false, wgpu::CompareFunction::Equal)),
                )),
            }
        } else {
            FusedPass {
                layout,
                main: fullscreen_render_pipeline(
                    device,
                    &label,
                    Some(&pipeline_layout),
                    (&module, "fs_main"),
                    &key.targets,
                ),
                background: None,
                background_marked: None,
            }
        };
        cache.built += 1;
        self.pipelines.insert(key, pass.clone());
        Ok(pass)
    }
}
