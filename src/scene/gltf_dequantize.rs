//! `KHR_mesh_quantization` (and the core spec's normalized animation keys): every
//! integer accessor that is read as float (vertex attributes but joints, morph-target
//! deltas, animation inputs and outputs) is widened to a float accessor in one new
//! buffer, as the extension defines it: a normalized value `c` becomes
//! `max(c / (2ⁿ⁻¹ − 1), −1)` for a signed and `c / (2ⁿ − 1)` for an unsigned `n`-bit
//! type, any other integer its value. The node transform (or the skin's inverse bind
//! matrices) that carries the quantization's scale and offset is left as it is, so
//! the rest of the loader, and the motion code with its own checked reads, see an
//! ordinary float glTF. Sparse accessors are made dense. Matrices are left alone
//! (glTF's only matrices, inverse bind matrices, are float).
//!
//! Every element is read with bounds checked against its view and buffer (an
//! accessor that does not fit is an error naming it), and the widened size is
//! charged to the [`Budget`] before it is allocated.

use std::collections::BTreeSet;

use gltf::json;
use gltf::json::accessor::{ComponentType, GenericComponentType, Type};
use gltf::json::mesh::Semantic;
use gltf::json::validation::{Checked, USize64};

use super::gltf_decode::Budget;

/// The accessors read as float: every vertex attribute but `JOINTS_n` (indices into
/// the skin, integers by definition), morph-target deltas, and animation keys.
fn float_accessors(root: &json::Root) -> BTreeSet<usize> {
    let mut set = BTreeSet::new();
    for prim in root.meshes.iter().flat_map(|m| &m.primitives) {
        for (semantic, acc) in &prim.attributes {
            if !matches!(semantic, Checked::Valid(Semantic::Joints(_))) {
                set.insert(acc.value());
            }
        }
        for target in prim.targets.iter().flatten() {
            set.extend(
                [&target.positions, &target.normals, &target.tangents]
                    .into_iter()
                    .flatten()
                    .map(|a| a.value()),
            );
        }
    }
    for sampler in root.animations.iter().flat_map(|a| &a.samplers) {
        set.insert(sampler.input.value());
        set.insert(sampler.output.value());
    }
    set
}

/// One component's value as the extension dequantises it.
fn component(bytes: &[u8], kind: ComponentType, normalized: bool) -> f32 {
    let b = |i: usize| bytes[i];
    match (kind, normalized) {
        (ComponentType::I8, false) => b(0) as i8 as f32,
        (ComponentType::I8, true) => (b(0) as i8 as f32 / 127.0).max(-1.0),
        (ComponentType::U8, false) => b(0) as f32,
        (ComponentType::U8, true) => b(0) as f32 / 255.0,
        (ComponentType::I16, false) => i16::from_le_bytes([b(0), b(1)]) as f32,
        (ComponentType::I16, true) => (i16::from_le_bytes([b(0), b(1)]) as f32 / 32767.0).max(-1.0),
        (ComponentType::U16, false) => u16::from_le_bytes([b(0), b(1)]) as f32,
        (ComponentType::U16, true) => u16::from_le_bytes([b(0), b(1)]) as f32 / 65535.0,
        (ComponentType::U32, _) => u32::from_le_bytes([b(0), b(1), b(2), b(3)]) as f32,
        (ComponentType::F32, _) => f32::from_le_bytes([b(0), b(1), b(2), b(3)]),
    }
}

/// `count` elements of `size` bytes, `stride` apart from `start` in a view, checked
/// to lie inside the view and its buffer: the bytes from the first to the last.
fn elements<'b>(
    root: &json::Root,
    buffers: &'b [gltf::buffer::Data],
    view: usize,
    offset: u64,
    (count, size, stride): (u64, u64, Option<u64>),
) -> Result<(&'b [u8], usize), String> {
    let v = root
        .buffer_views
        .get(view)
        .ok_or_else(|| format!("its bufferView {view} does not exist"))?;
    let stride = stride.or(v.byte_stride.map(|s| s.0 as u64)).unwrap_or(size);
    if stride < size {
        return Err(format!(
            "its {size}-byte elements are {stride} bytes apart in bufferView {view}"
        ));
    }
    let span = count
        .checked_sub(1)
        .and_then(|n| n.checked_mul(stride))
        .and_then(|n| n.checked_add(size))
        .unwrap_or(0);
    let view_start = v.byte_offset.map_or(0, |o| o.0);
    let fits = offset
        .checked_add(span)
        .is_some_and(|end| end <= v.byte_length.0);
    let data = buffers
        .get(v.buffer.value())
        .map(|d| d.0.as_slice())
        .unwrap_or_default();
    let start = view_start.saturating_add(offset);
    match (fits, data.get(start as usize..start.saturating_add(span) as usize)) {
        (true, Some(bytes)) => Ok((bytes, stride as usize)),
        _ => Err(format!(
            "its {count} elements of {size} bytes ({stride} apart, from byte {offset}) do not fit in bufferView {view} and its buffer"
        )),
    }
}

/// The accessor's values widened to float, `count × components`, sparse
/// substitutions applied.
fn widen(
    root: &json::Root,
    buffers: &[gltf::buffer::Data],
    acc: &json::Accessor,
    (kind, n): (ComponentType, usize),
) -> Result<Vec<f32>, String> {
    let size = n * kind.size();
    let count = acc.count.0;
    let mut values = vec![0f32; count as usize * n];
    let read_into = |values: &mut [f32], bytes: &[u8], stride: usize| {
        for (out, element) in values.chunks_exact_mut(n).zip(bytes.chunks(stride)) {
            for (c, v) in out.iter_mut().enumerate() {
                *v = component(&element[c * kind.size()..], kind, acc.normalized);
            }
        }
    };
    if let Some(view) = acc.buffer_view {
        let offset = acc.byte_offset.map_or(0, |o| o.0);
        let (bytes, stride) = elements(
            root,
            buffers,
            view.value(),
            offset,
            (count, size as u64, None),
        )?;
        read_into(&mut values, bytes, stride);
    }
    if let Some(sparse) = &acc.sparse {
        let k = sparse.count.0;
        let Checked::Valid(json::accessor::IndexComponentType(index_kind)) =
            sparse.indices.component_type
        else {
            return Err("its sparse indices have no valid component type".to_owned());
        };
        let (indices, _) = elements(
            root,
            buffers,
            sparse.indices.buffer_view.value(),
            sparse.indices.byte_offset.0,
            (k, index_kind.size() as u64, Some(index_kind.size() as u64)),
        )
        .map_err(|e| format!("sparse indices: {e}"))?;
        let (subs, _) = elements(
            root,
            buffers,
            sparse.values.buffer_view.value(),
            sparse.values.byte_offset.0,
            (k, size as u64, Some(size as u64)),
        )
        .map_err(|e| format!("sparse values: {e}"))?;
        let mut sub = vec![0f32; n];
        for (i, raw) in indices.chunks_exact(index_kind.size()).enumerate() {
            let at = component(raw, index_kind, false) as u64;
            if at >= count {
                return Err(format!("sparse index {at} is past its {count} elements"));
            }
            read_into(&mut sub, &subs[i * size..(i + 1) * size], size);
            values[at as usize * n..(at as usize + 1) * n].copy_from_slice(&sub);
        }
    }
    Ok(values)
}

/// Per-component minimum and maximum of `values`, as JSON.
fn bounds(values: &[f32], n: usize) -> (serde_json::Value, serde_json::Value) {
    let mut lo = vec![f32::INFINITY; n];
    let mut hi = vec![f32::NEG_INFINITY; n];
    for element in values.chunks_exact(n) {
        for (c, &v) in element.iter().enumerate() {
            lo[c] = lo[c].min(v);
            hi[c] = hi[c].max(v);
        }
    }
    (serde_json::json!(lo), serde_json::json!(hi))
}

/// Widens every integer accessor read as float (see the module's doc) into one
/// buffer (returned, to be added as buffer `new_buffer`), each accessor pointed at a
/// new view of it; `None` when there is none.
pub(super) fn dequantize(
    root: &mut json::Root,
    buffers: &[gltf::buffer::Data],
    new_buffer: u32,
    budget: &mut Budget,
) -> Result<Option<Vec<u8>>, String> {
    let mut out: Vec<u8> = Vec::new();
    let mut any = false;
    for a in float_accessors(root) {
        let Some(acc) = root.accessors.get(a) else {
            continue;
        };
        let (Checked::Valid(GenericComponentType(kind)), Checked::Valid(ty)) =
            (acc.component_type, acc.type_)
        else {
            continue;
        };
        if kind == ComponentType::F32
            || matches!(ty, Type::Mat2 | Type::Mat3 | Type::Mat4)
            || acc.count.0 == 0
        {
            continue;
        }
        let n = ty.multiplicity();
        let bytes = acc.count.0.saturating_mul(n as u64 * 4);
        budget.charge(bytes, || {
            format!("dequantising accessor {a} (KHR_mesh_quantization)")
        })?;
        let values =
            widen(root, buffers, acc, (kind, n)).map_err(|e| format!("accessor {a}: {e}"))?;
        let bounds = (acc.min.is_some() || acc.max.is_some()).then(|| bounds(&values, n));
        let view = json::buffer::View {
            buffer: json::Index::new(new_buffer),
            byte_length: USize64(bytes),
            byte_offset: Some(USize64(out.len() as u64)),
            byte_stride: None,
            name: None,
            target: None,
            extensions: None,
            extras: Default::default(),
        };
        out.extend(values.iter().flat_map(|v| v.to_le_bytes()));
        any = true;
        root.buffer_views.push(view);
        let view = json::Index::new(root.buffer_views.len() as u32 - 1);
        let acc = &mut root.accessors[a];
        acc.buffer_view = Some(view);
        acc.byte_offset = None;
        acc.component_type = Checked::Valid(GenericComponentType(ComponentType::F32));
        acc.normalized = false;
        acc.sparse = None;
        if let Some((lo, hi)) = bounds {
            acc.min = Some(lo);
            acc.max = Some(hi);
        }
    }
    Ok(any.then_some(out))
}
