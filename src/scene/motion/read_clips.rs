//! The file's animations read into [`Clip`]s, every channel checked before it is
//! kept.
//!
//! A channel that cannot be played is dropped with a warning naming the animation,
//! the channel, its node and property, and what is wrong; the rest of its clip still
//! plays, and a clip left with no channel is not offered. Problems of this kind:
//! sampler input times that are not finite or not strictly increasing, output values
//! that are not finite (or a rotation of zero length), an output count that does not
//! match the keys (× 3 for cubic splines, × the morph target count for weights),
//! accessors of the wrong type or that cannot be read whole, a `weights` channel on a
//! node without morph targets, and a second channel for the same node and property
//! (the first one is kept). A channel naming a node or sampler that does not exist
//! is dropped earlier, by [`super::repair`]. Only exceeding the [`Budget`] is an
//! error: the file is made to exhaust memory.
//!
//! Each accessor is read and checked once, however many channels share it.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use gltf::accessor::{DataType, Dimensions};

use super::accessors::{cached, components, Budget, Expect, Problem};
use super::clip::{Channel, Clip, Interpolation, Property, Track};
use super::morph::target_count;
use super::nodes::NodeTree;
use super::ClipInfo;

/// A sampler output as read: its components, and the first that is not finite; or
/// why it cannot be used.
type Output = Result<(Arc<[f32]>, Option<usize>), String>;

/// The accessors read so far: sampler inputs (checked times), and outputs by the
/// property they are read for (values, and the first component that is not finite).
struct KeyCache<'a> {
    buffers: &'a [gltf::buffer::Data],
    inputs: HashMap<usize, Result<Arc<[f32]>, String>>,
    outputs: HashMap<(usize, Property), Output>,
}

/// Component types glTF allows for rotation and weight outputs (floats, or
/// normalised integers).
const NORMALIZED_OR_FLOAT: [DataType; 5] = [
    DataType::F32,
    DataType::I8,
    DataType::U8,
    DataType::I16,
    DataType::U16,
];

impl KeyCache<'_> {
    /// The sampler input's times: finite and strictly increasing.
    fn input(
        &mut self,
        acc: &gltf::Accessor<'_>,
        budget: &mut Budget,
    ) -> Result<Arc<[f32]>, Problem> {
        let expect = Expect {
            what: "the sampler input",
            dimensions: Dimensions::Scalar,
            types: &[DataType::F32],
            count: None,
        };
        let buffers = self.buffers;
        cached(&mut self.inputs, acc.index(), || {
            let times = components(acc, &expect, buffers, budget)?;
            check_times(&times)?;
            Ok(Arc::from(times))
        })
    }

    /// The sampler output's components, read as `property` needs them, with the
    /// first that is not finite.
    fn output(
        &mut self,
        acc: &gltf::Accessor<'_>,
        property: Property,
        budget: &mut Budget,
    ) -> Result<(Arc<[f32]>, Option<usize>), Problem> {
        let (dimensions, types): (Dimensions, &[DataType]) = match property {
            Property::Translation | Property::Scale => (Dimensions::Vec3, &[DataType::F32]),
            Property::Rotation => (Dimensions::Vec4, &NORMALIZED_OR_FLOAT),
            Property::Weights => (Dimensions::Scalar, &NORMALIZED_OR_FLOAT),
        };
        let expect = Expect {
            what: "the sampler output",
            dimensions,
            types,
            count: None,
        };
        let buffers = self.buffers;
        cached(&mut self.outputs, (acc.index(), property), || {
            let values = components(acc, &expect, buffers, budget)?;
            let bad = values.iter().position(|v| !v.is_finite());
            Ok((Arc::from(values), bad))
        })
    }
}

/// Why `times` cannot be a sampler input: a time that is not finite, or one not
/// after the one before it.
fn check_times(times: &[f32]) -> Result<(), String> {
    if let Some(k) = times.iter().position(|t| !t.is_finite()) {
        return Err(format!("sampler input time at key {k} is not finite"));
    }
    match times.windows(2).position(|w| w[1] <= w[0]) {
        Some(k) => Err(format!(
            "sampler input times not increasing at key {} ({} after {})",
            k + 1,
            times[k + 1],
            times[k]
        )),
        None => Ok(()),
    }
}

/// How a node is named in messages: its name quoted, else its index.
pub(crate) fn node_label(node: &gltf::Node<'_>) -> String {
    match node.name() {
        Some(name) => format!("node \"{name}\""),
        None => format!("node {}", node.index()),
    }
}

/// Reads every animation of `document` into a clip (see the module's rules), warnings
/// pushed to `warn`. `original_channels[a][c]` is the file's index of the document's
/// channel `c` of animation `a` (the repair may have dropped some). An error only
/// when the [`Budget`] is exceeded.
pub(crate) fn read_clips(
    document: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    tree: &NodeTree,
    original_channels: &[Vec<usize>],
    budget: &mut Budget,
    warn: &mut dyn FnMut(String),
) -> Result<Vec<(ClipInfo, Clip)>, String> {
    let mut cache = KeyCache {
        buffers,
        inputs: HashMap::new(),
        outputs: HashMap::new(),
    };
    let mut clips = Vec::new();
    for (a, animation) in document.animations().enumerate() {
        let name = animation
            .name()
            .map(str::to_owned)
            .unwrap_or_else(|| format!("animation {a}"));
        let mut channels = Vec::new();
        let mut seen = HashSet::new();
        for (c, channel) in animation.channels().enumerate() {
            let index = original_channels
                .get(a)
                .and_then(|m| m.get(c))
                .copied()
                .unwrap_or(c);
            let target = channel.target();
            let property = match target.property() {
                gltf::animation::Property::Translation => Property::Translation,
                gltf::animation::Property::Rotation => Property::Rotation,
                gltf::animation::Property::Scale => Property::Scale,
                gltf::animation::Property::MorphTargetWeights => Property::Weights,
            };
            let node = target.node();
            let label = format!(
                "animation \"{name}\" channel {index} ({}, {})",
                node_label(&node),
                property.name()
            );
            if !seen.insert((node.index(), property)) {
                warn(format!(
                    "{label}: the animation already has a channel for this node's {}; this one is ignored",
                    property.name()
                ));
                continue;
            }
            if property != Property::Weights && tree.has_matrix(node.index()) {
                warn(format!(
                    "{label}: the node is given by a matrix, which glTF does not animate; its decomposition into translation, rotation and scale is animated instead"
                ));
            }
            match read_channel(&mut cache, &channel, &node, property, budget) {
                Ok(ch) => channels.push(ch),
                Err(Problem::Bad(why)) => warn(format!("{label}: {why}; the channel is ignored")),
                Err(Problem::OverBudget(why)) => {
                    return Err(format!("animation \"{name}\": {why}"))
                }
            }
        }
        if channels.is_empty() {
            warn(format!(
                "animation \"{name}\" has no channel that can be played; it is not offered as a clip"
            ));
            continue;
        }
        let clip = Clip::new(channels);
        clips.push((
            ClipInfo {
                name,
                duration: clip.duration(),
            },
            clip,
        ));
    }
    Ok(clips)
}

/// One channel's track, checked against its target.
fn read_channel(
    cache: &mut KeyCache<'_>,
    channel: &gltf::animation::Channel<'_>,
    node: &gltf::Node<'_>,
    property: Property,
    budget: &mut Budget,
) -> Result<Channel, Problem> {
    let (width, element) = match property {
        Property::Translation | Property::Scale => (3, 3),
        Property::Rotation => (4, 4),
        Property::Weights => {
            let targets = node.mesh().map_or(0, |m| target_count(&m));
            if targets == 0 {
                return Err(Problem::Bad(
                    "the node has no mesh with morph targets".to_owned(),
                ));
            }
            (targets, 1)
        }
    };
    let sampler = channel.sampler();
    let interpolation = match sampler.interpolation() {
        gltf::animation::Interpolation::Step => Interpolation::Step,
        gltf::animation::Interpolation::Linear => Interpolation::Linear,
        gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
    };
    let times = cache.input(&sampler.input(), budget)?;
    let (values, first_bad) = cache.output(&sampler.output(), property, budget)?;
    let per_key = width
        * if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
    let expected = times.len() * per_key;
    if values.len() != expected {
        return Err(Problem::Bad(format!(
            "the sampler output has {} elements for {} keys; {} interpolation needs {} ({} per key)",
            values.len() / element,
            times.len(),
            interpolation.name(),
            expected / element,
            per_key / element
        )));
    }
    if let Some(i) = first_bad {
        return Err(Problem::Bad(format!(
            "the sampler output value at key {} is not finite",
            i / per_key
        )));
    }
    if property == Property::Rotation {
        let value_at = if interpolation == Interpolation::CubicSpline {
            4
        } else {
            0
        };
        let zero = values.chunks_exact(per_key).position(|key| {
            key[value_at..value_at + 4]
                .iter()
                .map(|c| c * c)
                .sum::<f32>()
                < 1e-12
        });
        if let Some(k) = zero {
            return Err(Problem::Bad(format!(
                "the rotation at key {k} has zero length (not a unit quaternion)"
            )));
        }
    }
    Ok(Channel {
        node: node.index() as u32,
        property,
        track: Track::new(
            times,
            values,
            width,
            interpolation,
            property == Property::Rotation,
        ),
    })
}
