//! Node declarations: what a node kind offers (typed sockets, typed parameters with
//! defaults and valid ranges, a one-line doc each). Plain data so that the graph checker,
//! the planner, the CLI's `nodes` listing and the editor all read the same facts; nothing
//! here knows about wgpu.

use std::fmt;

/// The type carried by a socket. A link is legal only between sockets of the same type.
///
/// Each frame type (all but [`SocketType::TonalArtMap`]) has one texture format at run
/// time (chosen by the runtime, not here), so a node never has to guess how to read its
/// input. [`SocketType::TonalArtMap`] is a parameter socket's
/// ([`NodeSpec::param_inputs`]): it carries its node's parameters, not a texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SocketType {
    /// Linear HDR RGBA colour; alpha is coverage.
    Color,
    /// Linear view-space depth (distance along the view axis), background = far plane.
    Depth,
    /// View-space unit normal in xyz, coverage in w.
    Normal,
    /// View-space position in xyz, coverage in w.
    Position,
    /// Per-pixel light intensities: diffuse cosine, specular, rim, shadow factor.
    LightTerms,
    /// Single-channel coverage or ink (1 = model / line, 0 = empty).
    Mask,
    /// Screen-space light visibility (1 lit, 0 in shadow) looked up in a light-view depth
    /// map: the shadow map's result, read by lighting.
    ShadowMap,
    /// The raw depth-buffer value, as the rasterizer wrote it (`@builtin(position).z`):
    /// wgpu's [0, 1] range, non-linear in perspective, 1 − d with reversed-Z; background =
    /// the cleared value (the far plane). `linear_depth` turns it into a [`SocketType::Depth`].
    RawDepth,
    /// Which material covers the pixel, as an id to compare for equality only: the
    /// material's index modulo 255, plus 1, over 255 (0 = no model).
    Material,
    /// A tonal art map (Praun et al. 2001): the `tam` node's generator parameters,
    /// carried to the node that binds the map. Not frame-sized and not a texture of the
    /// pool: only parameter sockets ([`NodeSpec::param_outputs`]) have this type.
    TonalArtMap,
}

impl SocketType {
    /// Every frame type: the types a texture of the frame carries (all but
    /// [`SocketType::TonalArtMap`]).
    pub const ALL: [SocketType; 9] = [
        SocketType::Color,
        SocketType::Depth,
        SocketType::Normal,
        SocketType::Position,
        SocketType::LightTerms,
        SocketType::Mask,
        SocketType::ShadowMap,
        SocketType::RawDepth,
        SocketType::Material,
    ];

    /// Lower-case name used in messages and docs.
    pub fn name(self) -> &'static str {
        match self {
            SocketType::Color => "Color",
            SocketType::Depth => "Depth",
            SocketType::Normal => "Normal",
            SocketType::Position => "Position",
            SocketType::LightTerms => "LightTerms",
            SocketType::Mask => "Mask",
            SocketType::ShadowMap => "ShadowMap",
            SocketType::RawDepth => "RawDepth",
            SocketType::Material => "Material",
            SocketType::TonalArtMap => "TonalArtMap",
        }
    }

    /// Whether sockets of this type carry their node's parameters rather than a frame
    /// texture ([`NodeSpec::param_inputs`]).
    pub fn carries_params(self) -> bool {
        self == SocketType::TonalArtMap
    }
}

impl fmt::Display for SocketType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One input or output of a node kind.
#[derive(Clone, Copy, Debug)]
pub struct SocketSpec {
    /// Socket name, unique among the kind's inputs (or outputs); used in links.
    pub name: &'static str,
    /// What flows through it.
    pub ty: SocketType,
    /// An input that may stay unconnected (the node then behaves as documented).
    pub optional: bool,
    /// One line for the node listing.
    pub doc: &'static str,
}

impl SocketSpec {
    /// A socket that must be connected when the node is live.
    pub const fn required(name: &'static str, ty: SocketType, doc: &'static str) -> Self {
        SocketSpec {
            name,
            ty,
            optional: false,
            doc,
        }
    }

    /// An input that may be left unconnected.
    pub const fn optional(name: &'static str, ty: SocketType, doc: &'static str) -> Self {
        SocketSpec {
            name,
            ty,
            optional: true,
            doc,
        }
    }
}

/// The type, default and valid range of a parameter.
#[derive(Clone, Copy, Debug)]
pub enum ParamType {
    /// A real number in `[min, max]` (or `(min, max]` when `min_exclusive`).
    Float {
        default: f32,
        min: f32,
        max: f32,
        min_exclusive: bool,
    },
    /// An integer in `[min, max]`.
    Int { default: i32, min: i32, max: i32 },
    /// On or off.
    Bool { default: bool },
    /// One of a fixed list of names.
    Choice {
        default: &'static str,
        options: &'static [&'static str],
    },
    /// Three numbers, each in `[min, max]` (a colour, a direction, Euler angles).
    Vec3 {
        default: [f32; 3],
        min: f32,
        max: f32,
    },
    /// A file path (relative to the graph file); empty means "none, use the built-in".
    Path,
}

impl ParamType {
    /// A float parameter with an inclusive range.
    pub const fn float(default: f32, min: f32, max: f32) -> Self {
        ParamType::Float {
            default,
            min,
            max,
            min_exclusive: false,
        }
    }

    /// Human-readable type name and valid range, e.g. `float in [0, 1]`.
    pub fn describe(&self) -> String {
        match self {
            ParamType::Float {
                min,
                max,
                min_exclusive,
                ..
            } => {
                let open = if *min_exclusive { "(" } else { "[" };
                format!("float in {open}{min}, {max}]")
            }
            ParamType::Int { min, max, .. } => format!("integer in [{min}, {max}]"),
            ParamType::Bool { .. } => "true or false".to_string(),
            ParamType::Choice { options, .. } => format!("one of {}", quoted_list(options)),
            ParamType::Vec3 { min, max, .. } => {
                format!("three floats [x, y, z], each in [{min}, {max}]")
            }
            ParamType::Path => "a file path string (\"\" = built-in)".to_string(),
        }
    }

    /// The default, formatted as it would be written in RON.
    pub fn default_text(&self) -> String {
        match self {
            ParamType::Float { default, .. } => format!("{default:?}"),
            ParamType::Int { default, .. } => default.to_string(),
            ParamType::Bool { default } => default.to_string(),
            ParamType::Choice { default, .. } => format!("\"{default}\""),
            ParamType::Vec3 { default, .. } => {
                format!("[{:?}, {:?}, {:?}]", default[0], default[1], default[2])
            }
            ParamType::Path => "\"\"".to_string(),
        }
    }
}

/// `"a", "b", "c"` for messages.
pub fn quoted_list(items: &[&str]) -> String {
    items
        .iter()
        .map(|s| format!("\"{s}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One parameter of a node kind.
#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    /// Name used in RON and on the command line (`--set node.name=value`).
    pub name: &'static str,
    /// Type, default and range.
    pub ty: ParamType,
    /// One line: what it does and, for accuracy knobs, what it costs.
    pub doc: &'static str,
}

/// Given a node's parameters, the (input, output) sockets to pass through when they make
/// the node the identity, or `None` when the node must run.
pub type BypassRule = fn(&super::ParamSet) -> Option<(&'static str, &'static str)>;

/// Everything a node kind declares, as data.
#[derive(Debug)]
pub struct NodeSpec {
    /// snake_case kind name, also its name in RON and its shader's file stem.
    pub kind: &'static str,
    /// One paragraph: the technique, the paper section or reference.
    pub doc: &'static str,
    /// Inputs in binding order.
    pub inputs: &'static [SocketSpec],
    /// Outputs in render-target order.
    pub outputs: &'static [SocketSpec],
    /// Parameters in uniform order.
    pub params: &'static [ParamSpec],
    /// When the parameters make the node the identity, the (input, output) pair that is
    /// passed through instead of running the pass.
    pub bypass: Option<BypassRule>,
    /// Inputs that take another node's parameters rather than a texture (`tam_hatch`'s
    /// `map`): linked like the others, but the planner gives them no texture and the
    /// runtime binds nothing for them; the node runs with its producer's parameters
    /// beside its own ([`crate::graph::Graph::with_params_carried`]). Apart from
    /// [`NodeSpec::inputs`] so that everything binding textures by input index reads
    /// only those.
    pub param_inputs: &'static [SocketSpec],
    /// Outputs that carry this node's parameters to the nodes they feed (`tam`'s `map`): a
    /// node with no other outputs has no pass (the nodes it feeds do its work).
    pub param_outputs: &'static [SocketSpec],
}

impl NodeSpec {
    /// The input socket with this name.
    pub fn input(&self, name: &str) -> Option<&SocketSpec> {
        self.inputs.iter().find(|s| s.name == name)
    }

    /// The output socket with this name.
    pub fn output(&self, name: &str) -> Option<&SocketSpec> {
        self.outputs.iter().find(|s| s.name == name)
    }

    /// Parameter output socket by name ([`NodeSpec::param_outputs`]).
    pub fn param_output(&self, name: &str) -> Option<&SocketSpec> {
        self.param_outputs.iter().find(|s| s.name == name)
    }

    /// The inputs (`output` false) or outputs as a graph links them and the editor draws
    /// them: the frame sockets in binding order, then the parameter sockets.
    pub fn sockets(&self, output: bool) -> impl Iterator<Item = &'static SocketSpec> {
        let (frame, params) = match output {
            true => (self.outputs, self.param_outputs),
            false => (self.inputs, self.param_inputs),
        };
        frame.iter().chain(params)
    }

    /// The input (`output` false) or output socket with this name, frame or parameter
    /// socket.
    pub fn socket(&self, output: bool, name: &str) -> Option<&'static SocketSpec> {
        self.sockets(output).find(|s| s.name == name)
    }

    /// The parameter with this name.
    pub fn param(&self, name: &str) -> Option<&ParamSpec> {
        self.params.iter().find(|p| p.name == name)
    }
}

/// The set of node kinds a graph may use. The graph layer receives it from the caller
/// (the runtime's registry), so it never depends on node implementations.
pub trait Catalog {
    /// The declaration of `kind`, if it exists.
    fn spec(&self, kind: &str) -> Option<&'static NodeSpec>;
    /// All kind names, for "did you mean" suggestions and listings.
    fn kinds(&self) -> Vec<&'static str>;
    /// Constraints between one node's parameters that a single range cannot say (a
    /// custom light needs a non-zero direction): each `(parameter, what is wrong)`.
    /// Checked with the ranges, so `validate` refuses what the render would refuse.
    fn check_params(&self, kind: &str, params: &super::ParamSet) -> Vec<(&'static str, String)> {
        let _ = (kind, params);
        Vec::new()
    }
}
