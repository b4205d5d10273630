//! Keyframe sampling (glTF 2.0 §3.11 and Appendix C): a [`Track`] is one sampler's
//! keys, a [`Channel`] points one at a node's translation, rotation, scale or morph
//! weights, and a [`Clip`] (one glTF animation) sets every channel's value at a time.
//!
//! Sampling is in `f64` from the file's `f32` keys. Before a channel's first key it
//! holds the first value, after its last key the last (the spec's clamping; no
//! looping here: a caller that wants a loop wraps the time itself).

use std::sync::Arc;

use glam::{DQuat, DVec3};

use super::morph::MorphSlots;
use super::nodes::{NodeTree, Trs};
use super::pose::PoseState;

/// How a sampler interpolates between keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Interpolation {
    /// The value of the key at or before the time.
    Step,
    /// Linear between the keys (rotations: spherical, the shorter way).
    Linear,
    /// Cubic Hermite with in- and out-tangents per key.
    CubicSpline,
}

impl Interpolation {
    /// The glTF name, for messages.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Interpolation::Step => "STEP",
            Interpolation::Linear => "LINEAR",
            Interpolation::CubicSpline => "CUBICSPLINE",
        }
    }
}

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Property {
    Translation,
    Rotation,
    Scale,
    Weights,
}

impl Property {
    /// The glTF name, for messages.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Property::Translation => "translation",
            Property::Rotation => "rotation",
            Property::Scale => "scale",
            Property::Weights => "weights",
        }
    }
}

/// One sampler's keys: times and values, checked on load (times finite and strictly
/// increasing, values finite, as many as the times need).
#[derive(Clone, Debug)]
pub(crate) struct Track {
    times: Arc<[f32]>,
    /// Per key `width` values, or for cubic splines `3 × width`: in-tangent, value,
    /// out-tangent.
    values: Arc<[f32]>,
    width: usize,
    interpolation: Interpolation,
    /// Rotations interpolate linearly by slerp and are normalised.
    rotation: bool,
}

impl Track {
    /// A track over checked keys (see [`super::read_clips`]): `times` not empty,
    /// `values.len() == times.len() × width × (3 for cubic splines, else 1)`.
    pub(crate) fn new(
        times: Arc<[f32]>,
        values: Arc<[f32]>,
        width: usize,
        interpolation: Interpolation,
        rotation: bool,
    ) -> Track {
        Track {
            times,
            values,
            width,
            interpolation,
            rotation,
        }
    }

    /// The time of the last key.
    pub(crate) fn last_time(&self) -> f32 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// Key `k`'s value (not a tangent).
    fn value(&self, k: usize) -> &[f32] {
        let (w, per_key) = (self.width, self.stride());
        let at = k * per_key + if self.cubic() { w } else { 0 };
        &self.values[at..at + w]
    }

    fn cubic(&self) -> bool {
        self.interpolation == Interpolation::CubicSpline
    }

    /// Values per key.
    fn stride(&self) -> usize {
        if self.cubic() {
            3 * self.width
        } else {
            self.width
        }
    }

    /// The value at time `t`, written to `out` (`width` values). Rotations come out
    /// as unit quaternions `[x, y, z, w]`.
    pub(crate) fn sample(&self, t: f64, out: &mut [f64]) {
        let n = self.times.len();
        let first = f64::from(self.times[0]);
        let last = f64::from(self.times[n - 1]);
        let copy = |k: usize, out: &mut [f64]| {
            for (o, &v) in out.iter_mut().zip(self.value(k)) {
                *o = f64::from(v);
            }
        };
        // A NaN time holds the first key too.
        if t.is_nan() || t <= first || n == 1 {
            copy(0, out);
        } else if t >= last {
            copy(n - 1, out);
        } else {
            // t_k <= t < t_{k+1}, k + 1 < n.
            let k = self.times.partition_point(|&x| f64::from(x) <= t) - 1;
            let (t0, t1) = (f64::from(self.times[k]), f64::from(self.times[k + 1]));
            let td = t1 - t0;
            let u = (t - t0) / td;
            match self.interpolation {
                Interpolation::Step => copy(k, out),
                Interpolation::Linear if self.rotation => {
                    let q = slerp(quat(self.value(k)), quat(self.value(k + 1)), u);
                    out.copy_from_slice(&q.to_array());
                }
                Interpolation::Linear => {
                    let (a, b) = (self.value(k), self.value(k + 1));
                    for (i, o) in out.iter_mut().enumerate() {
                        let (a, b) = (f64::from(a[i]), f64::from(b[i]));
                        *o = a + (b - a) * u;
                    }
                }
                Interpolation::CubicSpline => self.hermite(k, td, u, out),
            }
        }
        if self.rotation {
            let q = unit_or(DQuat::from_slice(out), DQuat::IDENTITY);
            out.copy_from_slice(&q.to_array());
        }
    }

    /// glTF 2.0 Appendix C between keys `k` and `k + 1`, `td` apart, at `u` in [0, 1):
    /// `(2u³−3u²+1)·v_k + td(u³−2u²+u)·b_k + (−2u³+3u²)·v_{k+1} + td(u³−u²)·a_{k+1}`,
    /// with `b_k` key k's out-tangent and `a_{k+1}` key k+1's in-tangent.
    fn hermite(&self, k: usize, td: f64, u: f64, out: &mut [f64]) {
        let w = self.width;
        let key = |k: usize, part: usize| {
            let at = k * 3 * w + part * w;
            &self.values[at..at + w]
        };
        let (v0, b0, v1, a1) = (key(k, 1), key(k, 2), key(k + 1, 1), key(k + 1, 0));
        let (u2, u3) = (u * u, u * u * u);
        let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
        let h10 = u3 - 2.0 * u2 + u;
        let h01 = -2.0 * u3 + 3.0 * u2;
        let h11 = u3 - u2;
        for (i, o) in out.iter_mut().enumerate() {
            *o = h00 * f64::from(v0[i])
                + td * h10 * f64::from(b0[i])
                + h01 * f64::from(v1[i])
                + td * h11 * f64::from(a1[i]);
        }
    }
}

/// `q` scaled to unit length, or `fallback` when it has none.
pub(crate) fn unit_or(q: DQuat, fallback: DQuat) -> DQuat {
    glam::DVec4::from(q)
        .try_normalize()
        .map_or(fallback, DQuat::from_vec4)
}

fn quat(v: &[f32]) -> DQuat {
    DQuat::from_xyzw(v[0].into(), v[1].into(), v[2].into(), v[3].into())
}

/// Spherical interpolation from `a` to `b` the shorter way (`b` negated when the
/// two are more than 180° apart), as three.js's `slerpFlat` does: exact angles
/// (`atan2`, not an approximated `acos`), a normalised lerp where they nearly agree.
pub(crate) fn slerp(a: DQuat, b: DQuat, u: f64) -> DQuat {
    let cos = a.dot(b);
    let (b, cos) = if cos < 0.0 { (-b, -cos) } else { (b, cos) };
    let sin_sq = 1.0 - cos * cos;
    if sin_sq <= f64::EPSILON {
        return unit_or(a * (1.0 - u) + b * u, a);
    }
    let sin = sin_sq.sqrt();
    let angle = sin.atan2(cos);
    let s = ((1.0 - u) * angle).sin() / sin;
    let t = (u * angle).sin() / sin;
    a * s + b * t
}

/// One animated property of one node.
#[derive(Clone, Debug)]
pub(crate) struct Channel {
    pub(crate) node: u32,
    pub(crate) property: Property,
    pub(crate) track: Track,
}

/// One glTF animation: its channels, sorted by node so a node's translation, rotation
/// and scale are gathered into one local transform.
#[derive(Clone, Debug)]
pub(crate) struct Clip {
    channels: Vec<Channel>,
}

impl Clip {
    /// A clip of `channels` (at most one per node and property; see
    /// [`super::read_clips`]).
    pub(crate) fn new(mut channels: Vec<Channel>) -> Clip {
        channels.sort_by_key(|c| c.node);
        Clip { channels }
    }

    /// The time of the clip's last key: its duration, the clip running from 0.
    pub(crate) fn duration(&self) -> f32 {
        self.channels
            .iter()
            .map(|c| c.track.last_time())
            .fold(0.0, f32::max)
    }

    /// Whether the clip moves `node` (animates its translation, rotation or scale).
    pub(crate) fn moves(&self, node: usize) -> bool {
        self.channels
            .iter()
            .any(|c| c.node as usize == node && c.property != Property::Weights)
    }

    /// Sets the animated nodes' local transforms and morph weights in `state` to their
    /// values at time `t`; what the clip does not animate keeps its value.
    pub(crate) fn apply(&self, t: f64, tree: &NodeTree, slots: &MorphSlots, state: &mut PoseState) {
        let mut weights = Vec::new();
        for group in self.channels.chunk_by(|a, b| a.node == b.node) {
            let node = group[0].node as usize;
            let mut trs: Option<Trs> = None;
            for channel in group {
                if channel.property == Property::Weights {
                    weights.resize(channel.track.width, 0.0);
                    channel.track.sample(t, &mut weights);
                    slots.set(node, &weights, &mut state.weights);
                    continue;
                }
                let value = trs.get_or_insert_with(|| tree.rest_trs(node));
                let mut v = [0.0; 4];
                let out = &mut v[..channel.track.width];
                channel.track.sample(t, out);
                match channel.property {
                    Property::Translation => value.translation = DVec3::from_slice(out),
                    Property::Rotation => value.rotation = DQuat::from_slice(out),
                    Property::Scale => value.scale = DVec3::from_slice(out),
                    Property::Weights => {}
                }
            }
            if let Some(trs) = trs {
                state.local[node] = trs.matrix();
            }
        }
    }
}
