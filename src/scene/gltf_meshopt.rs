//! `EXT_meshopt_compression`: the buffer views a file compresses with meshoptimizer,
//! decoded by meshoptimizer itself (the `meshopt` crate; its decoders are made for
//! untrusted input: a corrupt stream is an error, never a read past it) into one new
//! buffer, with the view pointed at its decoded bytes, so that everything after reads
//! an ordinary glTF. The filters (octahedral normals, quaternion rotations, exponential
//! floats) are undone after decoding, as the extension says.
//!
//! Each view's decoded size (`count × byteStride`, from the file) is charged to the
//! [`Budget`] before anything is allocated. A view that does not decode is an error
//! when its own buffer is the extension's placeholder (`"fallback": true` and no data,
//! never read: [`is_unread_fallback`]); otherwise, in a file that only uses the
//! extension, the view keeps its uncompressed bytes, with a warning.

use gltf::json;
use serde_json::Value;

use super::gltf_decode::Budget;

/// The extension's name, as files give it.
const NAME: &str = "EXT_meshopt_compression";

/// Whether `buffer` is the extension's placeholder: marked `"fallback": true` and with
/// no URI, so it has no data (the compressed views stand for it) and is not read.
pub(super) fn is_unread_fallback(buffer: &gltf::Buffer<'_>) -> bool {
    buffer
        .extension_value(NAME)
        .is_some_and(|e| e["fallback"] == Value::Bool(true))
        && matches!(buffer.source(), gltf::buffer::Source::Bin)
}

/// How the compressed stream encodes the view.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode {
    /// Interleaved vertex attributes (also animation keys).
    Attributes,
    /// A triangle list's indices.
    Triangles,
    /// Any other index sequence.
    Indices,
}

/// The transform applied to the attributes before encoding, undone after decoding.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Filter {
    None,
    Octahedral,
    Quaternion,
    Exponential,
}

/// One view's `EXT_meshopt_compression` object.
#[derive(Debug)]
struct Compressed {
    buffer: usize,
    offset: usize,
    length: usize,
    stride: usize,
    count: usize,
    mode: Mode,
    filter: Filter,
}

/// A non-negative integer field of the extension object.
fn field(object: &Value, name: &str) -> Result<Option<usize>, String> {
    match object.get(name) {
        None => Ok(None),
        Some(v) => v
            .as_u64()
            .and_then(|n| usize::try_from(n).ok())
            .map(Some)
            .ok_or_else(|| format!("its {NAME} {name} is {v}, not a non-negative integer")),
    }
}

/// Reads and checks a view's extension object (the limits are the extension's).
fn compressed(object: &Value) -> Result<Compressed, String> {
    let required =
        |name: &str| field(object, name)?.ok_or_else(|| format!("its {NAME} object has no {name}"));
    let mode = match object.get("mode").and_then(Value::as_str) {
        Some("ATTRIBUTES") => Mode::Attributes,
        Some("TRIANGLES") => Mode::Triangles,
        Some("INDICES") => Mode::Indices,
        other => {
            return Err(format!(
                "its {NAME} mode is {other:?}, not ATTRIBUTES, TRIANGLES or INDICES"
            ))
        }
    };
    let filter = match object.get("filter").and_then(Value::as_str) {
        None | Some("NONE") => Filter::None,
        Some("OCTAHEDRAL") => Filter::Octahedral,
        Some("QUATERNION") => Filter::Quaternion,
        Some("EXPONENTIAL") => Filter::Exponential,
        Some(other) => {
            return Err(format!(
                "its {NAME} filter {other:?} is not one the extension defines"
            ))
        }
    };
    let c = Compressed {
        buffer: required("buffer")?,
        offset: field(object, "byteOffset")?.unwrap_or(0),
        length: required("byteLength")?,
        stride: required("byteStride")?,
        count: required("count")?,
        mode,
        filter,
    };
    let stride_ok = match (c.mode, c.filter) {
        (Mode::Attributes, Filter::None | Filter::Exponential) => {
            c.stride.is_multiple_of(4) && (4..=256).contains(&c.stride)
        }
        (Mode::Attributes, Filter::Octahedral) => c.stride == 4 || c.stride == 8,
        (Mode::Attributes, Filter::Quaternion) => c.stride == 8,
        (_, Filter::None) => c.stride == 2 || c.stride == 4,
        (_, _) => false,
    };
    if !stride_ok {
        return Err(format!(
            "its {NAME} byteStride {} does not fit mode {:?} with filter {:?}",
            c.stride, c.mode, c.filter
        ));
    }
    if c.mode == Mode::Triangles && !c.count.is_multiple_of(3) {
        return Err(format!(
            "its {NAME} TRIANGLES count {} is not a multiple of 3",
            c.count
        ));
    }
    Ok(c)
}

/// One vertex of `N` bytes, for meshoptimizer's typed decoder (which takes the
/// vertex size from the type).
#[derive(Clone, Copy)]
struct Vertex<const N: usize>([u8; N]);

impl<const N: usize> Default for Vertex<N> {
    fn default() -> Self {
        Vertex([0; N])
    }
}

fn decode_vertices<const N: usize>(data: &[u8], count: usize) -> meshopt::Result<Vec<u8>> {
    let vertices: Vec<Vertex<N>> = meshopt::decode_vertex_buffer(data, count)?;
    Ok(vertices.iter().flat_map(|v| v.0).collect())
}

/// `decode_vertices::<stride>` for every stride the extension allows (multiples of 4
/// up to 256), checked by [`compressed`].
macro_rules! decode_by_stride {
    ($stride:expr, $data:expr, $count:expr; $($n:literal)*) => {
        match $stride {
            $($n => decode_vertices::<$n>($data, $count),)*
            _ => Err(meshopt::Error::Config(format!("byteStride {}", $stride))),
        }
    };
}

fn decode_attributes(data: &[u8], count: usize, stride: usize) -> meshopt::Result<Vec<u8>> {
    decode_by_stride!(stride, data, count;
        4 8 12 16 20 24 28 32 36 40 44 48 52 56 60 64 68 72 76 80 84 88 92 96 100 104 108 112
        116 120 124 128 132 136 140 144 148 152 156 160 164 168 172 176 180 184 188 192 196
        200 204 208 212 216 220 224 228 232 236 240 244 248 252 256)
}

/// `bytes` as little-endian groups of four components of `SIZE` bytes, filtered in
/// place by `filter` and written back.
fn filter_in_place<C: Copy + Default, const SIZE: usize>(
    bytes: &mut [u8],
    from_le: fn([u8; SIZE]) -> C,
    to_le: fn(C) -> [u8; SIZE],
    filter: fn(&mut [[C; 4]]),
) {
    let mut groups: Vec<[C; 4]> = bytes
        .chunks_exact(4 * SIZE)
        .map(|g| {
            std::array::from_fn(|i| {
                from_le(g[i * SIZE..(i + 1) * SIZE].try_into().expect("SIZE bytes"))
            })
        })
        .collect();
    filter(&mut groups);
    for (out, group) in bytes.chunks_exact_mut(4 * SIZE).zip(&groups) {
        for (i, c) in group.iter().enumerate() {
            out[i * SIZE..(i + 1) * SIZE].copy_from_slice(&to_le(*c));
        }
    }
}

/// Undoes the filter on decoded attributes.
fn unfilter(bytes: &mut [u8], filter: Filter, stride: usize) {
    match (filter, stride) {
        (Filter::None, _) => {}
        (Filter::Octahedral, 4) => filter_in_place(
            bytes,
            i8::from_le_bytes,
            i8::to_le_bytes,
            meshopt::decode_filter_oct::<i8>,
        ),
        (Filter::Octahedral | Filter::Quaternion, _) => filter_in_place(
            bytes,
            i16::from_le_bytes,
            i16::to_le_bytes,
            if filter == Filter::Quaternion {
                meshopt::decode_filter_quat
            } else {
                meshopt::decode_filter_oct::<i16>
            },
        ),
        (Filter::Exponential, _) => {
            // Each 32-bit word is decoded on its own, so any stride is whole words.
            let mut words: Vec<[u32; 1]> = bytes
                .chunks_exact(4)
                .map(|w| [u32::from_le_bytes([w[0], w[1], w[2], w[3]])])
                .collect();
            meshopt::decode_filter_exp(&mut words);
            for (out, w) in bytes.chunks_exact_mut(4).zip(&words) {
                out.copy_from_slice(&w[0].to_le_bytes());
            }
        }
    }
}

/// Decodes one view's stream: `count × stride` bytes.
fn decode(data: &[u8], c: &Compressed) -> Result<Vec<u8>, String> {
    let why = |e: meshopt::Error| {
        format!("meshoptimizer cannot decode it ({e}; is the file truncated or corrupt?)")
    };
    let le = |words: Vec<u32>| words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let le16 = |words: Vec<u16>| words.iter().flat_map(|w| w.to_le_bytes()).collect();
    match (c.mode, c.stride) {
        (Mode::Attributes, _) => {
            let mut bytes = decode_attributes(data, c.count, c.stride).map_err(why)?;
            unfilter(&mut bytes, c.filter, c.stride);
            Ok(bytes)
        }
        (Mode::Triangles, 2) => meshopt::decode_index_buffer::<u16>(data, c.count)
            .map(le16)
            .map_err(why),
        (Mode::Triangles, _) => meshopt::decode_index_buffer::<u32>(data, c.count)
            .map(le)
            .map_err(why),
        (Mode::Indices, 2) => meshopt::decode_index_sequence::<u16>(data, c.count)
            .map(le16)
            .map_err(why),
        (Mode::Indices, _) => meshopt::decode_index_sequence::<u32>(data, c.count)
            .map(le)
            .map_err(why),
    }
}

/// Decodes every compressed view of `root` into one buffer (returned, to be added as
/// buffer `new_buffer`), pointing each view at its bytes there; `None` when the file
/// compresses nothing. `warnings` gets a sentence per view that fell back to its
/// uncompressed bytes.
pub(super) fn decode_views(
    root: &mut json::Root,
    buffers: &[gltf::buffer::Data],
    new_buffer: u32,
    budget: &mut Budget,
    warnings: &mut Vec<String>,
) -> Result<Option<Vec<u8>>, String> {
    let mut out: Vec<u8> = Vec::new();
    let mut any = false;
    for (v, view) in root.buffer_views.iter_mut().enumerate() {
        let Some(object) = view.extensions.as_mut().and_then(|e| e.others.remove(NAME)) else {
            continue;
        };
        let what = format!("bufferView {v}");
        let decoded = compressed(&object).and_then(|c| {
            let size = c
                .count
                .checked_mul(c.stride)
                .ok_or_else(|| format!("its {NAME} count {} overflows", c.count))?;
            budget.charge(size as u64, || format!("decoding {what} ({NAME})"))?;
            let data = buffers
                .get(c.buffer)
                .and_then(|d| d.0.get(c.offset..c.offset.checked_add(c.length)?))
                .ok_or_else(|| {
                    format!(
                        "its {NAME} data (buffer {}, bytes {}..+{}) lies outside the buffer",
                        c.buffer, c.offset, c.length
                    )
                })?;
            decode(data, &c)
        });
        match decoded {
            Ok(bytes) => {
                // Views start 4-byte aligned, as glTF asks of vertex data.
                out.resize(out.len().next_multiple_of(4), 0);
                any = true;
                view.buffer = json::Index::new(new_buffer);
                view.byte_offset = Some(json::validation::USize64(out.len() as u64));
                view.byte_length = json::validation::USize64(bytes.len() as u64);
                out.extend_from_slice(&bytes);
            }
            Err(e) => {
                let fallback = buffers
                    .get(view.buffer.value())
                    .is_some_and(|d| !d.0.is_empty());
                if !fallback {
                    return Err(format!("{what}: {e}"));
                }
                warnings.push(format!(
                    "{what}: {e}; its uncompressed copy in buffer {} is used",
                    view.buffer.value()
                ));
            }
        }
    }
    Ok(any.then_some(out))
}
