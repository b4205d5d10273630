//! What a node kind implements to run: [`NodeKind`], the one trait between the runtime
//! and the kinds of `src/nodes/`, and [`KindCatalog`], where the renderer finds them.
//!
//! A node declares; the runtime allocates: a kind's `encode` gets a [`PassContext`] with
//! its input views, its output views, its parameter buffer and scratch textures from the
//! pool. A kind creates only what it keeps across frames (the light's depth map, the
//! antialias coverage, through [`PassContext`]'s caches) and never names another node.

use crate::graph::{NodeSpec, ParamSet};
use crate::scene::Model;

use super::frame::FrameUniforms;
use super::kind_shaders::KindShaders;
use super::pass::{KindShape, PassContext};
use super::pipelines::{check_target_limits, Fullscreen, OwnResource, SamplerSpec};
use super::pool::PooledTexture;
use super::uniform::UniformBytes;
use super::RuntimeError;

/// A node kind's implementation: its declaration, its WGSL, its uniform bytes and how
/// it encodes its pass (by default one full-screen pass over all inputs and outputs).
pub trait NodeKind: Sync {
    /// The declaration (sockets, parameters, docs).
    fn spec(&self) -> &'static NodeSpec;

    /// The WGSL source of its own pass shader, `shaders/<kind>.wgsl`, embedded at build
    /// time. `None` (the default) for a pointwise kind whose pass is the one the runtime
    /// generates from its spec and [`NodeKind::pointwise`] module (`runtime::kind_shaders`);
    /// a kind with entries of its own (a depth pass, a bake) keeps a file.
    fn wgsl(&self) -> Option<&'static str> {
        None
    }

    /// The shader's `Params` uniform for these parameter values: a struct defined with
    /// [`uniform_struct!`](crate::uniform_struct) (named fields, the WGSL members' names
    /// at their offsets, a multiple of 16 bytes), as [`UniformBytes::of`], which carries
    /// its layout for `tests/fusion.rs` to check against the WGSL; [`UniformBytes::none`]
    /// where the shader binds no `params`.
    fn uniform(&self, params: &ParamSet) -> UniformBytes;

    /// A pointwise kind (its output pixel depends only on the same pixel of its inputs)
    /// returns the WGSL of `shaders/pointwise/<kind>.wgsl`: its `Params`, an `Out` struct
    /// with one `vec4<f32>` field per output socket, and
    /// `fn apply(params: Params, pixel: vec2<i32>, <one vec4<f32> per input>) -> Out`.
    /// Its own pass calls `apply`; the runtime may also put a whole chain of such kinds
    /// into one generated pass (`plan::fuse`, `runtime::generate`). Its `encode` must be
    /// the default: one full-screen pass, after [`NodeKind::prepare`] where it has
    /// resources of its own.
    fn pointwise(&self) -> Option<&'static str> {
        None
    }

    /// Which function of the pointwise module a fused pass calls for these parameters,
    /// and which fragment entry its own pass draws: `apply` and `fs_main` unless a
    /// choice selects others (`shadow_map`'s filter: one function per filter, so none
    /// runs another's branch, which a software adapter pays for).
    fn pointwise_entry(&self, _params: &ParamSet) -> PointwiseEntry {
        PointwiseEntry::default()
    }

    /// What the optimiser may assume of the kind ([`KindHints`]): which inputs it is
    /// continuous in, what it is off the model, how far its kernel reaches. Default:
    /// [`KindHints::NONE`], the safe answers.
    fn hints(&self) -> &'static KindHints {
        &KindHints::NONE
    }

    /// Textures and samplers of its own that a pointwise kind's `apply` takes after its
    /// inputs, in this order (textures first): the light's depth map and its comparison
    /// sampler, the paper image. [`NodeKind::prepare`] makes them each frame; its own
    /// pass binds them as group 2, a fused pass in its group 1.
    fn own_resources(&self) -> &'static [OwnResource] {
        &[]
    }

    /// Makes this frame's [`NodeKind::own_resources`], encoding whatever passes they
    /// need first (the depth pass from the light, a one-time bake); the first such pass
    /// opens the step's timing (`ctx.timestamps(true, false)`), the pass that reads them
    /// closes it. `ctx.inputs()` may be neutral textures here (a fused pass reads the real
    /// ones): only the resources may depend on the parameters and the frame.
    fn prepare(&self, _ctx: &mut PassContext<'_>) -> Result<Prepared, RuntimeError> {
        Ok(Prepared::default())
    }

    /// Encodes the node's passes.
    fn encode(&self, ctx: &mut PassContext<'_>) -> Result<(), RuntimeError> {
        let fragment = self.pointwise_entry(&ctx.node().params).fragment;
        if self.own_resources().is_empty() {
            ctx.fullscreen(fragment)
        } else {
            fullscreen_with_own_resources(self, ctx, fragment)
        }
    }

    /// Samplers the kind's shader binds in group 1 after its input textures (binding
    /// `inputs + 1`, then on), in this order; the runtime creates, caches and binds them.
    /// Declaring any makes the kind's filterable inputs bind as filterable textures, so
    /// the shader may `textureSample` them (and gather any input with
    /// [`SamplerSpec::NEAREST_CLAMP`]). Default: none (inputs are `textureLoad`ed).
    fn samplers(&self) -> &'static [SamplerSpec] {
        &[]
    }

    /// Its parameters for a frame rendered at `factor`× the output size in each direction
    /// (supersampling), so the look stays the same in output pixels: lengths in pixels
    /// (widths, spacings, dilation passes) multiplied by `factor`. `None` (the default):
    /// nothing of the kind is measured in pixels.
    fn supersampled(&self, _params: &ParamSet, _factor: u32) -> Option<ParamSet> {
        None
    }

    /// How many passes its [`NodeKind::encode`] runs with these parameters at most,
    /// for the limit a frame's plan is checked against ([`crate::plan::Limits`]).
    /// Default: one.
    fn passes(&self, _params: &ParamSet) -> u64 {
        1
    }

    /// Bytes of the scratch textures its passes borrow at `width`×`height` (depth
    /// attachments, ping-pong targets), for the memory estimate made before a frame;
    /// `written`: for each output socket, in declaration order, whether this frame
    /// writes it (a pass only some outputs need borrows its scratch only for them).
    fn scratch_bytes(
        &self,
        _params: &ParamSet,
        _written: &[bool],
        _width: u32,
        _height: u32,
    ) -> u64 {
        0
    }

    /// For a kind with parameter outputs ([`NodeSpec::param_outputs`]), which has no
    /// pass: what they carry drawn for a person, from these parameters (the editor's
    /// thumbnail and preview of a `tam` node: the map's layers); `images` decodes the
    /// image a `Path` parameter names (`None` where it is empty). `Ok(None)` (the
    /// default): nothing to show.
    fn picture(
        &self,
        _params: &ParamSet,
        _images: &mut ImageLoader<'_>,
    ) -> Result<Option<image::GrayImage>, String> {
        Ok(None)
    }

    /// For the node that owns the camera and light (the scene): this frame's uniforms.
    fn frame_uniforms(
        &self,
        _params: &ParamSet,
        _model: &Model,
        _width: u32,
        _height: u32,
    ) -> Option<Result<FrameUniforms, RuntimeError>> {
        None
    }
}

/// What [`NodeKind::picture`] decodes a `Path` parameter's image with: the parameter's
/// name to its pixels (`None` where the path is empty), or what is wrong with the file.
pub type ImageLoader<'a> =
    dyn FnMut(&str) -> Result<Option<std::sync::Arc<image::RgbaImage>>, String> + 'a;

/// A frame's [`NodeKind::own_resources`], made by [`NodeKind::prepare`].
#[derive(Default)]
pub struct Prepared {
    /// The textures, in declaration order.
    pub views: Vec<wgpu::TextureView>,
    /// The samplers, in declaration order.
    pub samplers: Vec<wgpu::Sampler>,
    /// Scratch textures behind `views`, given back to the pool once the pass that reads
    /// them is recorded.
    pub scratch: Vec<PooledTexture>,
}

/// A pointwise kind's entry points for some parameter values
/// ([`NodeKind::pointwise_entry`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PointwiseEntry {
    /// The function of its pointwise module a fused pass calls.
    pub apply: &'static str,
    /// The fragment entry of its own pass.
    pub fragment: &'static str,
}

/// The [`PointwiseEntry`] of the module's `apply_<name>` function: its fragment entry is
/// `fs_<name>`, the generated pass's rule (`kind_shaders.rs`), written out at compile time
/// so the two names cannot disagree.
#[macro_export]
macro_rules! pointwise_entry {
    ($name:literal) => {
        $crate::runtime::PointwiseEntry {
            apply: concat!("apply_", $name),
            fragment: concat!("fs_", $name),
        }
    };
}

impl Default for PointwiseEntry {
    fn default() -> Self {
        PointwiseEntry {
            apply: "apply",
            fragment: "fs_main",
        }
    }
}

/// Inputs of a kind, by index ([`KindHints::continuous_inputs`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inputs {
    /// None of them.
    None,
    /// Every one.
    All,
    /// These indices.
    These(&'static [usize]),
}

impl Inputs {
    /// Whether input `index` is one of them.
    pub fn contains(&self, index: usize) -> bool {
        match self {
            Inputs::None => false,
            Inputs::All => true,
            Inputs::These(indices) => indices.contains(&index),
        }
    }
}

/// [`KindHints::ignores_input`]: whether, with these parameters, the outputs do not
/// depend on input `index` where the inputs have the values `known`.
pub type IgnoresInput = fn(params: &ParamSet, index: usize, known: &[Option<[f32; 4]>]) -> bool;

/// What the optimiser may assume of a node kind ([`NodeKind::hints`]): plain data, the
/// kind's declaration of how it treats its inputs and what it makes off the model. A
/// kind declares only what is true of it ([`KindHints::NONE`] for the rest: the safe
/// answers, which make nothing faster and nothing wrong); the parameter-dependent ones
/// are functions of the kind's file.
#[derive(Clone, Copy, Debug)]
pub struct KindHints {
    /// The inputs a pointwise kind's result is a continuous function of (no threshold,
    /// floor or branch on them), so a small change of one (the half float's rounding)
    /// moves the result about as little: a fused pass then passes the value to it
    /// unrounded, unless the result goes on to an input that is not
    /// (`runtime::generate`). Default: none, the safe answer.
    pub continuous_inputs: Inputs,

    /// Whether a pointwise kind's `apply` reads its `pixel` argument (stroke patterns,
    /// tiled paper): then its value off the model differs from pixel to pixel even where
    /// its inputs are constant there. `tests/fusion.rs` checks it against the module.
    /// Default: no.
    pub uses_pixel: bool,

    /// Output sockets with their value on every pixel the model does not cover, where it
    /// is one constant there (the G-buffer's cleared targets; a lookup that shades only
    /// the model's pixels over a clear), so a fused pass can draw those pixels with it
    /// as a constant, which the shader compiler folds, and shade the model's alone
    /// (`Generated::covered`). Default: none.
    pub off_model: &'static [(&'static str, [f32; 4])],

    /// Whether its outputs, with these parameters, are the model's front surface as
    /// `shaders/shared/surface.wgsl` computes it, where the frame's depth of the model
    /// ([`PassContext::model_depth`]) finds it: then a generated pass that draws the
    /// model over that depth computes the ones it reads itself
    /// ([`Plan::drawn`](crate::plan::Plan::drawn)), and the node writes only those other
    /// passes load. Default: no (the scene says yes).
    pub surface: fn(&ParamSet) -> bool,

    /// Output sockets of view-space positions, each with the output of the same node
    /// with their linear view depth (the far plane's off the model), from which
    /// `rebuild::position_from_depth` in shaders/shared/rebuild.wgsl rebuilds the
    /// position at each pixel. Default: none (the scene says `position` → `depth`).
    pub depth_of_position: &'static [(&'static str, &'static str)],

    /// The inputs, positions, that may be read as their producer's
    /// [`KindHints::depth_of_position`] instead, the shader rebuilding each position it
    /// loads ([`PassContext::input_types`] says which it got): the producer then stores
    /// 4 bytes a pixel it often writes anyway, not 16
    /// ([`Plan::positions_from_depth`](crate::plan::Plan::positions_from_depth)).
    /// Default: none.
    pub rebuilds_position: &'static [usize],

    /// Whether a pointwise kind's outputs, with these parameters, do not depend on input
    /// `index` at all where its other inputs have the values `known` (`Some` where one
    /// is a known constant: its value off the model, [`KindHints::off_model`]): paper at
    /// opacity 1 over no coverage shows the paper alone. A fused pass's background (its
    /// pixels off the model) then does not vary with that input where it reaches the
    /// root only through such inputs: its kept background is not drawn again where the
    /// input varies, and the input's producer marks nothing for it
    /// (`Renderer::kept_background`). Default: it depends (the safe answer).
    pub ignores_input: IgnoresInput,

    /// Whether every output is one value on all the pixels the model does not cover (the
    /// G-buffer: zeros, or the far plane's depth), whatever the parameters. Default: no.
    pub constant_off_model: bool,

    /// For a neighbourhood kind whose outputs are 0 wherever its inputs are constant
    /// over its whole kernel: how far (frame pixels, at supersampling `factor`, the
    /// second argument) the kernel reaches with these parameters. The runtime then draws
    /// its passes only over the pixels where the inputs can vary, grown by that
    /// (`runtime::region`), and leaves the rest to the clear, 0. `None` (the default):
    /// drawn full-screen.
    pub reach: fn(&ParamSet, u32) -> Option<u32>,

    /// Whether, with these parameters and [`PassContext::marks`] given, its last pass
    /// also marks there (depth 0 over the clear of 1) every pixel where its one output
    /// can be other than 0. A covered pass whose kept background varies only with that
    /// output then draws it again on those pixels alone, not on the whole region
    /// (`Backdrop::OverMarks`). Default: no.
    pub marks: fn(&ParamSet) -> bool,
}

impl KindHints {
    /// The safe answers: nothing continuous, nothing constant off the model, nothing
    /// rebuilt, every input read, drawn full-screen, nothing marked.
    pub const NONE: KindHints = KindHints {
        continuous_inputs: Inputs::None,
        uses_pixel: false,
        off_model: &[],
        surface: |_| false,
        depth_of_position: &[],
        rebuilds_position: &[],
        ignores_input: |_, _, _| false,
        constant_off_model: false,
        reach: |_, _| None,
        marks: |_| false,
    };

    /// Whether the result is continuous in input `index` ([`KindHints::continuous_inputs`]).
    pub fn continuous_in(&self, index: usize) -> bool {
        self.continuous_inputs.contains(index)
    }

    /// The value of output `socket` off the model, where it is one constant there
    /// ([`KindHints::off_model`]).
    pub fn off_model(&self, socket: &str) -> Option<[f32; 4]> {
        self.off_model
            .iter()
            .find(|(s, _)| *s == socket)
            .map(|(_, value)| *value)
    }

    /// The output with the linear depth of position output `socket`
    /// ([`KindHints::depth_of_position`]).
    pub fn depth_of_position(&self, socket: &str) -> Option<&'static str> {
        self.depth_of_position
            .iter()
            .find(|(s, _)| *s == socket)
            .map(|(_, depth)| *depth)
    }

    /// Whether input `index` may be read as its producer's depth
    /// ([`KindHints::rebuilds_position`]).
    pub fn rebuilds_position(&self, index: usize) -> bool {
        self.rebuilds_position.contains(&index)
    }

    /// [`KindHints::surface`] for these parameters.
    pub fn surface(&self, params: &ParamSet) -> bool {
        (self.surface)(params)
    }

    /// [`KindHints::ignores_input`] for these parameters, input and known inputs.
    pub fn ignores_input(
        &self,
        params: &ParamSet,
        index: usize,
        known: &[Option<[f32; 4]>],
    ) -> bool {
        (self.ignores_input)(params, index, known)
    }

    /// [`KindHints::reach`] for these parameters at supersampling `factor`.
    pub fn reach(&self, params: &ParamSet, factor: u32) -> Option<u32> {
        (self.reach)(params, factor)
    }

    /// [`KindHints::marks`] for these parameters.
    pub fn marks(&self, params: &ParamSet) -> bool {
        (self.marks)(params)
    }
}

/// Where the renderer finds the implementation of a kind: the node registry, or a test's
/// own set. Passed in, so the runtime depends on no particular list of kinds.
pub trait KindCatalog: Sync {
    /// The implementation of `kind`, if this catalog has it.
    fn implementation(&self, kind: &str) -> Option<&'static dyn NodeKind>;
}

/// A pointwise kind's own pass with resources of its own: [`NodeKind::prepare`], then
/// one full-screen pass of fragment entry `fragment` with them bound
/// as group 2. Here, not on [`PassContext`], because it calls back into the kind.
fn fullscreen_with_own_resources<K: NodeKind + ?Sized>(
    kind: &K,
    ctx: &mut PassContext<'_>,
    fragment: &'static str,
) -> Result<(), RuntimeError> {
    let passes_before = ctx.passes_so_far();
    let prepared = kind.prepare(ctx)?;
    let layout = ctx.own_resources_layout();
    let views: Vec<&wgpu::TextureView> = prepared.views.iter().collect();
    let own_group = ctx.own_bind_group(&layout, &[], &views, &prepared.samplers);
    let targets = ctx.output_formats();
    check_target_limits(&ctx.node().id, &targets, ctx.gpu())?;
    let pipeline =
        ctx.fullscreen_pipeline(Fullscreen::fragment(fragment), targets, Some(&layout))?;
    let inputs = ctx.inputs().to_vec();
    let node_group = ctx.node_bind_group(&inputs);
    let outputs = ctx.outputs().to_vec();
    let first = ctx.passes_so_far() == passes_before;
    ctx.draw_fullscreen_with(
        &pipeline,
        &[&node_group, &own_group],
        &outputs,
        (first, true),
    );
    prepared.scratch.into_iter().for_each(|t| ctx.release(t));
    Ok(())
}

/// What the runtime builds and binds a kind's own passes from, taken from the kind once
/// per step ([`PassContext::kind`]): plain data, so the pass context needs nothing of
/// the trait.
pub fn kind_shape(kind: &dyn NodeKind) -> KindShape {
    KindShape {
        shaders: shaders_of(kind),
        samplers: kind.samplers(),
        own_resources: kind.own_resources(),
    }
}

/// A kind's shaders as the composer takes them (its pass shader, its pointwise module).
pub fn shaders_of(kind: &dyn NodeKind) -> KindShaders {
    KindShaders {
        spec: kind.spec(),
        pass: kind.wgsl(),
        pointwise: kind.pointwise(),
        own: kind.own_resources(),
    }
}
