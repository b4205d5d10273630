//! The graph file as it is saved: RON, versioned, diff-friendly. These are the only types
//! in the crate that derive serde; everything else works on the checked [`super::Graph`].
//!
//! Maps are `BTreeMap`s so keys are always written in the same (sorted) order, and a
//! save → load → save is byte-identical.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The format version this build writes. Version 2 added the per-node `muted` flag,
/// version 3 the editor's `collapsed` and `thumbnail_hidden` flags; older files are read
/// as they are (no node muted, collapsed or without its thumbnail). Version 4 moved the
/// tonal art map's generator parameters from `tam_hatch` to a `tam` node linked to its
/// `map` input: an older file's `tam_hatch` is given one ([`GraphDocument::migrate`],
/// which [`super::check`] applies, so every version from [`OLDEST_VERSION`] renders as
/// it did), and a checked graph is always saved as this version.
pub const FORMAT_VERSION: u32 = 4;

/// The parameters of a version-3 `tam_hatch` that version 4 moved to its `tam` node: the
/// generator's. Written out, since an old file's meaning never changes (the `tam`
/// kind's own list may grow).
const TAM_MOVED: [&str; 12] = [
    "tones",
    "size",
    "levels",
    "width",
    "length",
    "angle",
    "cross_angle",
    "cross_tone",
    "candidates",
    "jitter",
    "seed",
    "stroke",
];

/// A `tam_hatch` of an older file that [`GraphDocument::migrate`] gives a `tam` node.
struct TamMigration {
    /// The `tam_hatch` node.
    node: String,
    /// The new `tam` node's id.
    map: String,
    /// The parameters moved to it, as written.
    moved: Vec<String>,
}

/// The oldest format version this build still reads.
pub const OLDEST_VERSION: u32 = 1;

/// A whole graph file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraphDocument {
    /// File format version, [`OLDEST_VERSION`] to [`FORMAT_VERSION`].
    pub version: u32,
    /// Name and description shown in the editor and the gallery.
    #[serde(default)]
    pub meta: Meta,
    /// Node instances by id. Ids are stable names (`"outline"`), never indices. An id
    /// written twice is an error (a plain map would keep the last one silently).
    #[serde(deserialize_with = "unique_keys")]
    pub nodes: BTreeMap<String, NodeDocument>,
    /// Links written `"from_node.socket -> to_node.socket"`.
    #[serde(default)]
    pub links: Vec<String>,
    /// The socket whose texture is the image, written `"node.socket"`.
    pub output: String,
}

/// Reads a map, refusing a key written twice. The error is raised right after the
/// second key is read, so the parser's position (the line:column of the message) points
/// at the duplicate.
fn unique_keys<'de, D, V>(deserializer: D) -> Result<BTreeMap<String, V>, D::Error>
where
    D: serde::Deserializer<'de>,
    V: Deserialize<'de>,
{
    struct Unique<V>(std::marker::PhantomData<V>);
    impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Unique<V> {
        type Value = BTreeMap<String, V>;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a map of node ids to nodes")
        }

        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some(key) = map.next_key::<String>()? {
                if out.contains_key(&key) {
                    return Err(serde::de::Error::custom(format!(
                        "duplicate node id \"{key}\": each node needs its own id"
                    )));
                }
                let value = map.next_value()?;
                out.insert(key, value);
            }
            Ok(out)
        }
    }
    deserializer.deserialize_map(Unique(std::marker::PhantomData))
}

/// Graph metadata.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// Short display name.
    #[serde(default)]
    pub name: String,
    /// What the look is for.
    #[serde(default)]
    pub description: String,
}

/// One node instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeDocument {
    /// The node kind (snake_case), e.g. `"lighting"`.
    pub kind: String,
    /// Editor position of the node's top-left corner.
    #[serde(default)]
    pub pos: (f32, f32),
    /// Parameter values that differ from (or restate) the kind's defaults.
    #[serde(default)]
    pub params: BTreeMap<String, ParamValue>,
    /// Muted in the editor: bypassed, its first input of the output's type passed
    /// through (version 2). Written only when set, so unmuted nodes look as in version 1.
    #[serde(default, skip_serializing_if = "is_false")]
    pub muted: bool,
    /// Collapsed in the editor: drawn as its title alone, its wires kept (version 3).
    /// Only the editor reads it; written only when set, as `muted` is.
    #[serde(default, skip_serializing_if = "is_false")]
    pub collapsed: bool,
    /// Its thumbnail turned off in the editor, which then does not render it (version
    /// 3). Only the editor reads it; written only when set, as `muted` is.
    #[serde(default, skip_serializing_if = "is_false")]
    pub thumbnail_hidden: bool,
}

/// A flag that only changes how the editor draws a node, never what it renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewFlag {
    /// [`NodeDocument::collapsed`].
    Collapsed,
    /// [`NodeDocument::thumbnail_hidden`].
    ThumbnailHidden,
}

impl ViewFlag {
    /// The flag's field in `node`.
    pub fn of(self, node: &mut NodeDocument) -> &mut bool {
        match self {
            ViewFlag::Collapsed => &mut node.collapsed,
            ViewFlag::ThumbnailHidden => &mut node.thumbnail_hidden,
        }
    }
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// A parameter value as written in the file; its meaning is checked against the kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// `true` / `false`.
    Bool(bool),
    /// A number written without a fraction, e.g. `3`.
    Int(i64),
    /// A number with a fraction, e.g. `0.5`.
    Float(f64),
    /// A choice name or a path, e.g. `"pcf3"`.
    Text(String),
    /// A vector, e.g. `[0.0, 1.0, 0.5]`.
    List(Vec<f64>),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Int(i) => write!(f, "{i}"),
            ParamValue::Float(x) => write!(f, "{x:?}"),
            ParamValue::Text(s) => write!(f, "\"{s}\""),
            ParamValue::List(v) => {
                let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
                write!(f, "[{}]", items.join(", "))
            }
        }
    }
}

/// The parser's message with the Rust type names a user never wrote replaced by what
/// they are: "Expected struct `GraphDocument` but found `Foo`" → "Expected a graph but
/// found `Foo`".
fn plain_names(message: &str) -> String {
    [
        ("struct `GraphDocument`", "a graph"),
        ("`GraphDocument`", "a graph"),
        ("struct `NodeDocument`", "a node"),
        ("`NodeDocument`", "a node"),
        ("struct `Meta`", "the meta block"),
        ("`Meta`", "the meta block"),
        ("`ParamValue`", "a parameter value"),
    ]
    .iter()
    .fold(message.to_string(), |text, (from, to)| {
        text.replace(from, to)
    })
}

/// The parser's error as a graph's author reads it: ron's advice to its own callers
/// (raise `recursion_limit`, use a raw identifier) and serde's untagged-enum text say
/// nothing to someone writing a graph, so those are replaced by what the file needs.
fn plain_message(code: &ron::Error) -> String {
    match code {
        ron::Error::ExceededRecursionLimit => {
            format!("brackets nested too deeply: a graph nests at most {RECURSION_LIMIT} levels")
        }
        ron::Error::SuggestRawIdentifier(name) => format!(
            "`{name}` is not a name: names use letters, digits and `_`, and text is \
             written in quotes (\"{name}\")"
        ),
        ron::Error::Message(text) if text.contains("untagged enum ParamValue") => {
            "expected a parameter value: true or false, a number, \"text\" or a list of \
             numbers such as [0.0, 1.0, 0.5]"
                .to_string()
        }
        other => plain_names(&other.to_string()),
    }
}

/// How deeply brackets may nest (ron's default, stated here so the message can say
/// it): a graph needs four levels, and deeper input only costs stack.
const RECURSION_LIMIT: usize = 128;

/// A syntax error with its 1-based position.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntaxError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What the parser expected.
    pub message: String,
}

impl GraphDocument {
    /// Parses RON text. Only syntax and shape are checked here; meaning is checked by
    /// [`super::check`].
    pub fn from_ron(text: &str) -> Result<Self, SyntaxError> {
        ron::Options::default()
            .with_recursion_limit(RECURSION_LIMIT)
            .from_str(text)
            .map_err(|e: ron::error::SpannedError| SyntaxError {
                line: e.span.start.line,
                column: e.span.start.col,
                message: plain_message(&e.code),
            })
    }

    /// Brings a document of an older version up to [`FORMAT_VERSION`], as the editor
    /// does on open and [`super::check`] before it checks. Versions 2 and 3 only add
    /// the `muted`, `collapsed` and `thumbnail_hidden` flags (absent = not set); version
    /// 4 gives each `tam_hatch` a `tam` node, `<id>_map`, with the generator's parameters
    /// it held, linked to its `map` input ([`GraphDocument::migration_notes`] says
    /// which), so an older file means the same in version 4. An unknown version is left
    /// for [`super::check`] to report.
    pub fn migrate(mut self) -> Self {
        if !(OLDEST_VERSION..FORMAT_VERSION).contains(&self.version) {
            return self;
        }
        for TamMigration { node, map, moved } in self.tam_migrations() {
            let Some(hatch) = self.nodes.get_mut(&node) else {
                continue;
            };
            let params = moved
                .iter()
                .filter_map(|name| hatch.params.remove_entry(name))
                .collect();
            let pos = (hatch.pos.0 - 220.0, hatch.pos.1 + 200.0);
            self.nodes.insert(
                map.clone(),
                NodeDocument {
                    kind: "tam".to_string(),
                    pos,
                    params,
                    muted: false,
                    collapsed: false,
                    thumbnail_hidden: false,
                },
            );
            self.links.push(format!("{map}.map -> {node}.map"));
        }
        self.version = FORMAT_VERSION;
        self
    }

    /// What [`GraphDocument::migrate`] changes in this document beyond its version, one
    /// line each, for a reader to warn of (the file on disk keeps its old form until it
    /// is saved).
    pub fn migration_notes(&self) -> Vec<String> {
        if !(OLDEST_VERSION..FORMAT_VERSION).contains(&self.version) {
            return Vec::new();
        }
        self.tam_migrations()
            .into_iter()
            .map(|TamMigration { node, map, moved }| {
                let what = match moved.is_empty() {
                    true => "with the default map".to_string(),
                    false => format!("with its parameters {}", moved.join(", ")),
                };
                format!(
                    "node \"{node}\": the file is format version {}, and version \
                     {FORMAT_VERSION} moved tam_hatch's tonal art map to a `tam` node: read \
                     as a new node \"{map}\" {what}, linked to \"{node}.map\" (save the file \
                     to keep it so)",
                    self.version
                )
            })
            .collect()
    }

    /// The nodes [`GraphDocument::migrate`] adds, each with the node it was written in
    /// (its parameters were that node's): `(new id, written id)`.
    pub(super) fn migration_sources(&self) -> Vec<(String, String)> {
        if !(OLDEST_VERSION..FORMAT_VERSION).contains(&self.version) {
            return Vec::new();
        }
        self.tam_migrations()
            .into_iter()
            .map(|m| (m.map, m.node))
            .collect()
    }

    /// The `tam_hatch` nodes of an older version's document that lack a `map` link, each
    /// with a free id for its `tam` node and the parameters that move.
    fn tam_migrations(&self) -> Vec<TamMigration> {
        let mut taken: std::collections::BTreeSet<String> = self.nodes.keys().cloned().collect();
        let mut out = Vec::new();
        for (id, node) in self.nodes.iter().filter(|(_, n)| n.kind == "tam_hatch") {
            let linked = self
                .links
                .iter()
                .filter_map(|l| l.split_once("->"))
                .any(|(_, to)| to.trim() == format!("{id}.map"));
            if linked {
                continue;
            }
            let map = (1..)
                .map(|n| match n {
                    1 => format!("{id}_map"),
                    n => format!("{id}_map{n}"),
                })
                .find(|candidate| !taken.contains(candidate))
                .expect("some suffix is free");
            taken.insert(map.clone());
            let moved = TAM_MOVED
                .iter()
                .filter(|name| node.params.contains_key(**name))
                .map(|name| name.to_string())
                .collect();
            out.push(TamMigration {
                node: id.clone(),
                map,
                moved,
            });
        }
        out
    }

    /// Writes the canonical RON form (4-space indent, sorted keys, trailing newline).
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .indentor("    ".to_string())
            .struct_names(false)
            .separate_tuple_members(false)
            .enumerate_arrays(false)
            .escape_strings(false);
        let mut text = ron::ser::to_string_pretty(self, config)
            .expect("a GraphDocument always serialises: it holds only strings, numbers and maps");
        text.push('\n');
        text
    }
}
