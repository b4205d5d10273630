//! Reading the accessors motion needs (keyframes, joints, weights, inverse bind
//! matrices, morph-target deltas) with the checks that keep the `gltf` crate's reader
//! from panicking or misreading: the element type it will be read as, a buffer view
//! stride no shorter than an element, a non-empty count, and every element present.
//! Each read is charged to the [`Budget`] first, so what a file can make the loader
//! allocate is bounded however its accessors are shared.

use std::collections::HashMap;
use std::hash::Hash;

use gltf::accessor::{DataType, Dimensions};

use super::super::gltf_primitive::accessor_readable;
use crate::units::byte_size;

/// Why motion data was not read: the data is unusable (the caller warns and does
/// without it), or reading it would exceed the [`Budget`] (an error: the file is built
/// to exhaust memory, or needs a larger `--max-memory`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Problem {
    /// What is wrong with the data, as a sentence without the file's name.
    Bad(String),
    /// What would exceed the budget, as a sentence without the file's name.
    OverBudget(String),
}

impl From<String> for Problem {
    fn from(reason: String) -> Self {
        Problem::Bad(reason)
    }
}

/// What `read` gives for `key`, read once: a value or why there is none is kept in
/// `cache` (so data shared by many channels or meshes is read, and warned about,
/// once), while exceeding the budget is never kept: it ends the load.
pub(crate) fn cached<K: Hash + Eq, T: Clone>(
    cache: &mut HashMap<K, Result<T, String>>,
    key: K,
    read: impl FnOnce() -> Result<T, Problem>,
) -> Result<T, Problem> {
    if let Some(known) = cache.get(&key) {
        return known.clone().map_err(Problem::Bad);
    }
    let result = match read() {
        Ok(value) => Ok(value),
        Err(Problem::Bad(why)) => Err(why),
        Err(over) => return Err(over),
    };
    cache.insert(key, result.clone());
    result.map_err(Problem::Bad)
}

/// How many bytes the motion data of one file may take: [`BUDGET_FLOOR`] plus
/// [`BUDGET_PER_FILE_BYTE`] times the file and its buffers, and never more than the
/// model's budget (`--max-memory`). Every value stored comes from the file; sharing
/// an accessor between many channels, morph targets or mesh instances is what could
/// make a small file expand without bound, and this stops it with a clear error while
/// leaving room for real files (a crowd of instanced skinned characters, sparse morph
/// targets).
#[derive(Clone, Debug)]
pub(crate) struct Budget {
    limit: u64,
    used: u64,
}

/// The bytes of motion data any file may take (see [`Budget`]).
pub(crate) const BUDGET_FLOOR: u64 = 256 << 20;

/// The bytes of motion data allowed per byte of the file and its buffers (see
/// [`Budget`]): widening quantized keys to `f32` is 4×, the rest is headroom.
pub(crate) const BUDGET_PER_FILE_BYTE: u64 = 16;

impl Budget {
    /// The budget for a file of `input_bytes` (itself and its buffers) under a
    /// model budget of `max_bytes`.
    pub(crate) fn for_input(input_bytes: u64, max_bytes: u64) -> Budget {
        let limit = BUDGET_FLOOR
            .saturating_add(input_bytes.saturating_mul(BUDGET_PER_FILE_BYTE))
            .min(max_bytes);
        Budget { limit, used: 0 }
    }

    /// Takes `bytes` for `what`; [`Problem::OverBudget`] when the budget would be
    /// exceeded.
    pub(crate) fn take(
        &mut self,
        bytes: u64,
        what: impl FnOnce() -> String,
    ) -> Result<(), Problem> {
        let used = self.used.saturating_add(bytes);
        if used > self.limit {
            return Err(Problem::OverBudget(format!(
                "{} would bring the file's motion data (skins, morph targets, animations) to {}, more than the {} allowed ({BUDGET_PER_FILE_BYTE} bytes per byte of the file and its buffers plus {}, at most the model's budget, --max-memory)",
                what(),
                byte_size(used),
                byte_size(self.limit),
                byte_size(BUDGET_FLOOR)
            )));
        }
        self.used = used;
        Ok(())
    }
}

/// The element an accessor may hold for one use: its dimensions and component types.
pub(crate) struct Expect<'a> {
    /// Names the accessor in messages ("sampler input", "JOINTS_1", …).
    pub(crate) what: &'a str,
    pub(crate) dimensions: Dimensions,
    pub(crate) types: &'a [DataType],
    /// The element count it must have, if one is required.
    pub(crate) count: Option<usize>,
}

impl Expect<'_> {
    /// Why `acc` cannot be read for this use, or `Ok`.
    pub(crate) fn check(&self, acc: &gltf::Accessor<'_>) -> Result<(), String> {
        let what = self.what;
        if acc.dimensions() != self.dimensions || !self.types.contains(&acc.data_type()) {
            return Err(format!(
                "{what} is a {:?} accessor of {:?}; glTF requires {:?} of {}",
                acc.dimensions(),
                acc.data_type(),
                self.dimensions,
                self.types
                    .iter()
                    .map(|t| format!("{t:?}"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            ));
        }
        if !accessor_readable(acc) {
            return Err(format!("{what} is empty"));
        }
        if let Some(stride) = acc
            .view()
            .and_then(|v| v.stride())
            .filter(|&s| s < acc.size())
        {
            return Err(format!(
                "{what} has {}-byte elements but its buffer view's byteStride is {stride}",
                acc.size()
            ));
        }
        match self.count {
            Some(n) if acc.count() != n => Err(format!(
                "{what} has {} elements for {n} vertices",
                acc.count()
            )),
            _ => Ok(()),
        }
    }
}

/// Reads every element of `acc` as `T` (checked with [`Expect::check`] first, and
/// `acc.count() × size_of::<T>()` taken from `budget`): [`Problem::Bad`] when the
/// data is not all there.
pub(crate) fn read<T: gltf::accessor::Item + Copy>(
    acc: &gltf::Accessor<'_>,
    expect: &Expect<'_>,
    buffers: &[gltf::buffer::Data],
    budget: &mut Budget,
) -> Result<Vec<T>, Problem> {
    expect.check(acc)?;
    let bytes = (acc.count() as u64).saturating_mul(std::mem::size_of::<T>() as u64);
    budget.take(bytes, || {
        format!("reading {} ({} elements)", expect.what, acc.count())
    })?;
    let get = |b: gltf::Buffer<'_>| buffers.get(b.index()).map(|d| d.0.as_slice());
    let values: Vec<T> = gltf::accessor::Iter::<T>::new(acc.clone(), get)
        .map(|it| it.collect())
        .unwrap_or_default();
    if values.len() != acc.count() {
        return Err(Problem::Bad(format!(
            "{}'s data cannot be read whole ({} of its {} elements: no buffer view, or it lies outside its buffer)",
            expect.what,
            values.len(),
            acc.count()
        )));
    }
    Ok(values)
}

/// Every component of `acc` as `f32`, element after element: float components as
/// they are, normalised integers by the spec's rules (`c / 127` for bytes, at least
/// -1, `c / 255` for unsigned bytes, and likewise for shorts). For keyframe outputs:
/// scalars, VEC3 or VEC4 (what `expect` allows).
pub(crate) fn components(
    acc: &gltf::Accessor<'_>,
    expect: &Expect<'_>,
    buffers: &[gltf::buffer::Data],
    budget: &mut Budget,
) -> Result<Vec<f32>, Problem> {
    use DataType::{F32, I16, I8, U16, U8};
    use Dimensions::{Scalar, Vec3, Vec4};
    fn flat<T: Copy, const N: usize>(v: Vec<[T; N]>, f: impl Fn(T) -> f32) -> Vec<f32> {
        v.into_iter().flat_map(|e| e.map(&f)).collect()
    }
    let snorm8 = |c: i8| (f32::from(c) / 127.0).max(-1.0);
    let unorm8 = |c: u8| f32::from(c) / 255.0;
    let snorm16 = |c: i16| (f32::from(c) / 32767.0).max(-1.0);
    let unorm16 = |c: u16| f32::from(c) / 65535.0;
    Ok(match (acc.dimensions(), acc.data_type()) {
        (Scalar, F32) => read::<f32>(acc, expect, buffers, budget)?,
        (Scalar, I8) => read::<i8>(acc, expect, buffers, budget)?
            .into_iter()
            .map(snorm8)
            .collect(),
        (Scalar, U8) => read::<u8>(acc, expect, buffers, budget)?
            .into_iter()
            .map(unorm8)
            .collect(),
        (Scalar, I16) => read::<i16>(acc, expect, buffers, budget)?
            .into_iter()
            .map(snorm16)
            .collect(),
        (Scalar, U16) => read::<u16>(acc, expect, buffers, budget)?
            .into_iter()
            .map(unorm16)
            .collect(),
        (Vec3, F32) => flat(read::<[f32; 3]>(acc, expect, buffers, budget)?, |c| c),
        (Vec4, F32) => flat(read::<[f32; 4]>(acc, expect, buffers, budget)?, |c| c),
        (Vec4, I8) => flat(read::<[i8; 4]>(acc, expect, buffers, budget)?, snorm8),
        (Vec4, U8) => flat(read::<[u8; 4]>(acc, expect, buffers, budget)?, unorm8),
        (Vec4, I16) => flat(read::<[i16; 4]>(acc, expect, buffers, budget)?, snorm16),
        (Vec4, U16) => flat(read::<[u16; 4]>(acc, expect, buffers, budget)?, unorm16),
        _ => {
            return Err(expect
                .check(acc)
                .err()
                .unwrap_or_else(|| format!("{} cannot be read", expect.what))
                .into())
        }
    })
}
