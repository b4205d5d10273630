//! The glTF data inkgraph decodes itself once the buffers are read: meshopt-compressed
//! buffer views (`gltf_meshopt`), then quantized accessors (`gltf_dequantize`), each
//! into a new buffer appended to the file's, with the document rewritten to point at
//! it. What comes out is an ordinary float glTF, so the loader, the `gltf` crate's
//! reader and the motion code need to know nothing of either extension.
//!
//! All that decoding allocates is charged to one [`Budget`]: the model's
//! `--max-memory` less the file and its buffers, checked before each allocation from
//! sizes the file declares, so a small file cannot make the loader allocate without
//! bound.

use gltf::json;

use super::gltf_dequantize::dequantize;
use super::gltf_meshopt::decode_views;
use crate::units::byte_size;

/// What decoding may still allocate (see the module's doc).
#[derive(Debug)]
pub(super) struct Budget {
    left: u64,
    limit: u64,
}

impl Budget {
    /// The room left under `max_bytes` once `used` bytes (the file and its buffers)
    /// are in memory.
    pub(super) fn new(max_bytes: u64, used: u64) -> Budget {
        Budget {
            left: max_bytes.saturating_sub(used),
            limit: max_bytes,
        }
    }

    /// Takes `bytes` from the budget, or says that `what` would exceed it.
    pub(super) fn charge(
        &mut self,
        bytes: u64,
        what: impl FnOnce() -> String,
    ) -> Result<(), String> {
        if bytes > self.left {
            return Err(format!(
                "{} would take {}, past what is left of the model's budget of {} (--max-memory)",
                what(),
                byte_size(bytes),
                byte_size(self.limit)
            ));
        }
        self.left -= bytes;
        Ok(())
    }
}

/// A document and its buffers, decoded: the same document when it had nothing to
/// decode.
pub(super) struct Decoded {
    pub(super) document: gltf::Document,
    pub(super) buffers: Vec<gltf::buffer::Data>,
    /// One sentence per compressed view that fell back to its uncompressed copy.
    pub(super) warnings: Vec<String>,
}

/// Decodes what `document` compresses or quantizes (see the module's doc); an error
/// names the view or accessor that cannot be decoded, or what would exceed the
/// budget. `file_bytes` is the size of the file itself.
pub(super) fn decode(
    document: gltf::Document,
    mut buffers: Vec<gltf::buffer::Data>,
    file_bytes: u64,
    max_bytes: u64,
) -> Result<Decoded, String> {
    let used = buffers.iter().map(|d| d.0.len() as u64).sum::<u64>() + file_bytes;
    let mut budget = Budget::new(max_bytes, used);
    let mut root = document.into_json();
    let mut warnings = Vec::new();
    let next = root.buffers.len() as u32;
    if let Some(bytes) = decode_views(&mut root, &buffers, next, &mut budget, &mut warnings)? {
        add_buffer(&mut root, &mut buffers, bytes);
    }
    let next = root.buffers.len() as u32;
    if let Some(bytes) = dequantize(&mut root, &buffers, next, &mut budget)? {
        add_buffer(&mut root, &mut buffers, bytes);
    }
    Ok(Decoded {
        document: gltf::Document::from_json_without_validation(root),
        buffers,
        warnings,
    })
}

/// Appends a decoded buffer (no URI: it is never read from anywhere) to the document
/// and to the buffers, padded to 4 bytes as the loader pads the file's.
fn add_buffer(root: &mut json::Root, buffers: &mut Vec<gltf::buffer::Data>, mut bytes: Vec<u8>) {
    root.buffers.push(json::Buffer {
        byte_length: json::validation::USize64(bytes.len() as u64),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    bytes.resize(bytes.len().next_multiple_of(4), 0);
    buffers.push(gltf::buffer::Data(bytes));
}
