//! Parsing with the `gltf` crate's validation split in two: what is wrong in an
//! animation costs that animation's broken channels (dropped, with a warning each),
//! anything else fails the file as before.
//!
//! The crate validates the whole document at once, so one sampler naming a missing
//! accessor would make an otherwise good model unloadable; and it does not check a
//! channel's target at all (its `Target::node` and `Target::property` then panic). Here
//! the document is parsed without validation, validated, and every channel whose
//! sampler is broken, whose sampler index is out of range, whose target node does not
//! exist or whose target path is not one glTF 2.0 animates is removed (its sampler
//! too, when broken) before the document is used. The file's channel numbers are kept
//! for the messages that come later.

use std::collections::HashMap;

use gltf::json;
use gltf::json::validation::{Checked, Validate};

/// A parsed, valid document, with what the repair dropped.
pub(crate) struct Parsed {
    pub(crate) document: gltf::Document,
    /// The GLB's BIN chunk, if any.
    pub(crate) blob: Option<Vec<u8>>,
    /// One sentence per dropped channel.
    pub(crate) warnings: Vec<String>,
    /// `original_channels[a][c]`: the file's index of the document's channel `c` of
    /// animation `a`.
    pub(crate) original_channels: Vec<Vec<usize>>,
}

/// Validates a document parsed without validation (by the caller, who may have
/// rewritten what it decodes itself: `gltf_extensions`), with its GLB's BIN chunk; the
/// crate's error for what is invalid outside the animations.
pub(crate) fn parse(mut root: json::Root, blob: Option<Vec<u8>>) -> Result<Parsed, gltf::Error> {
    let errors = validation_errors(&root);
    if errors
        .iter()
        .any(|(path, _)| animation_of(path.as_str()).is_none())
    {
        return Err(gltf::Error::Validation(errors));
    }
    let mut warnings = Vec::new();
    let original_channels = drop_broken_channels(&mut root, &errors, &mut warnings);
    let errors = validation_errors(&root);
    if !errors.is_empty() {
        return Err(gltf::Error::Validation(errors));
    }
    Ok(Parsed {
        document: gltf::Document::from_json_without_validation(root),
        blob,
        warnings,
        original_channels,
    })
}

fn validation_errors(root: &json::Root) -> Vec<(json::Path, json::validation::Error)> {
    let mut errors = Vec::new();
    root.validate(root, json::Path::new, &mut |path, error| {
        errors.push((path(), error))
    });
    errors
}

/// Where in an animation a validation path is: `(animation, Some(("samplers" or
/// "channels", index)))`, or `(animation, None)` for the animation itself; `None` for
/// a path outside the animations.
fn animation_of(path: &str) -> Option<(usize, Option<(&str, usize)>)> {
    let rest = path.strip_prefix("animations[")?;
    let close = rest.find(']')?;
    let animation = rest[..close].parse().ok()?;
    let rest = &rest[close + 1..];
    let item = ["samplers", "channels"].into_iter().find_map(|list| {
        let tail = rest
            .strip_prefix('.')?
            .strip_prefix(list)?
            .strip_prefix('[')?;
        let close = tail.find(']')?;
        Some((list, tail[..close].parse().ok()?))
    });
    Some((animation, item))
}

/// Removes the broken channels and samplers of every animation, with a warning per
/// channel; the file's index of every channel kept.
fn drop_broken_channels(
    root: &mut json::Root,
    errors: &[(json::Path, json::validation::Error)],
    warnings: &mut Vec<String>,
) -> Vec<Vec<usize>> {
    let node_count = root.nodes.len();
    let mut original = Vec::with_capacity(root.animations.len());
    for (a, animation) in root.animations.iter_mut().enumerate() {
        let name = animation
            .name
            .clone()
            .unwrap_or_else(|| format!("animation {a}"));
        let mut bad_samplers: HashMap<usize, String> = HashMap::new();
        let mut bad_channels: HashMap<usize, String> = HashMap::new();
        let mut whole: Option<String> = None;
        for (path, error) in errors {
            let what = format!("{path}: {error}");
            match animation_of(path.as_str()) {
                Some((i, Some(("samplers", s)))) if i == a => {
                    bad_samplers.entry(s).or_insert(what);
                }
                Some((i, Some((_, c)))) if i == a => {
                    bad_channels.entry(c).or_insert(what);
                }
                Some((i, None)) if i == a => {
                    whole.get_or_insert(what);
                }
                _ => {}
            }
        }
        let samplers = animation.samplers.len();
        let mut kept = Vec::new();
        let mut channels = Vec::new();
        for (c, channel) in std::mem::take(&mut animation.channels)
            .into_iter()
            .enumerate()
        {
            let s = channel.sampler.value();
            let node = channel.target.node.value();
            let why = if s >= samplers {
                Some(format!(
                    "its sampler {s} does not exist (the animation has {samplers})"
                ))
            } else if let Some(why) = whole.as_ref().or(bad_channels.get(&c)) {
                Some(format!("it is invalid ({why})"))
            } else if let Some(why) = bad_samplers.get(&s) {
                Some(format!("its sampler {s} is invalid ({why})"))
            } else if node >= node_count {
                Some(format!(
                    "its target node {node} does not exist (the file has {node_count} nodes)"
                ))
            } else if matches!(channel.target.path, Checked::Invalid) {
                Some(
                    "its target path is not one glTF 2.0 animates (translation, rotation, scale, weights)"
                        .to_owned(),
                )
            } else {
                None
            };
            match why {
                Some(why) => warnings.push(format!(
                    "animation \"{name}\" channel {c}: {why}; the channel is ignored"
                )),
                None => {
                    kept.push(c);
                    channels.push(channel);
                }
            }
        }
        // Broken samplers go too, the kept channels renumbered to the ones left.
        let mut new_index = vec![None; samplers];
        let mut next = 0u32;
        for (s, slot) in new_index.iter_mut().enumerate() {
            if !bad_samplers.contains_key(&s) && whole.is_none() {
                *slot = Some(next);
                next += 1;
            }
        }
        let mut s = 0;
        animation.samplers.retain(|_| {
            s += 1;
            new_index[s - 1].is_some()
        });
        for channel in &mut channels {
            if let Some(n) = new_index[channel.sampler.value()] {
                channel.sampler = json::Index::new(n);
            }
        }
        animation.channels = channels;
        original.push(kept);
    }
    original
}
