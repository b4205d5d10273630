//! The files a glTF names (external buffers and images), read under the guards every
//! untrusted file gets (`crate::untrusted`): inside the model's folder unless the
//! [`LoadOptions::confinement`] allows more, regular files only, the buffers' declared
//! sizes within [`LoadOptions::max_bytes`] before a byte is read (a meshopt fallback
//! placeholder, which has no data, is not read), images within
//! [`MAX_IMAGE_FILE_BYTES`] and decoded here (PNG, JPEG, WebP; KTX2 is refused with
//! the reason). Kept apart from `gltf_loader.rs`, which turns the document
//! into a model.

use std::path::{Path, PathBuf};

use super::error::ModelError;
use super::gltf_extensions::is_ktx2;
use super::gltf_loader::gltf_error;
use super::gltf_meshopt::is_unread_fallback;
use super::load::{LoadOptions, MAX_IMAGE_FILE_BYTES};
use crate::units::byte_size;
use crate::untrusted::{read_file, read_prefix};

/// Names the buffer that failed to load, for a useful message (external files are
/// read, and explained, by [`read_buffers`] itself).
fn describe_buffer_error(doc: &gltf::Document, base: Option<&Path>, e: &gltf::Error) -> String {
    for buffer in doc.buffers() {
        match buffer.source() {
            gltf::buffer::Source::Uri(uri) if !uri.starts_with("data:") && base.is_none() => {
                return format!(
                    "buffer {} refers to the external file '{uri}', which cannot be resolved when loading from memory",
                    buffer.index()
                );
            }
            gltf::buffer::Source::Bin if e.to_string().contains("binary") => {
                return format!(
                    "buffer {} refers to the GLB's BIN chunk, which is missing",
                    buffer.index()
                );
            }
            _ => {}
        }
    }
    format!("cannot load the buffers: {e}")
}

/// The file an external (not `data:`) URI names, as written (percent-decoded), for
/// [`Confinement::resolve`](crate::untrusted::Confinement::resolve) against the model's folder: relative, or absolute for a
/// `file:` URI; `None` for `data:` URIs and schemes the `gltf` crate refuses itself.
fn external_path(uri: &str) -> Option<PathBuf> {
    if uri.starts_with("data:") {
        return None;
    }
    if let Some(rest) = uri
        .strip_prefix("file://")
        .or_else(|| uri.strip_prefix("file:"))
    {
        return Some(PathBuf::from(percent_decode(rest)));
    }
    if uri.contains(':') {
        return None;
    }
    Some(PathBuf::from(percent_decode(uri)))
}

/// `%20` → ` ` (URIs in glTF are percent-encoded); malformed escapes are kept as
/// written, and bytes that are not UTF-8 are replaced, so any URI decodes.
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The file an external URI of the model names, checked against the model's
/// [`Confinement`](crate::untrusted::Confinement): `None` for data and other URIs the `gltf` crate reads itself.
fn confined_path(
    base: Option<&Path>,
    uri: &str,
    options: &LoadOptions,
    what: &str,
) -> Result<Option<PathBuf>, String> {
    let (Some(dir), Some(written)) = (base, external_path(uri)) else {
        return Ok(None);
    };
    options
        .confinement
        .resolve(dir, &written, "the model's folder")
        .map(Some)
        .map_err(|e| format!("{what} refers to {e}"))
}

/// Reads every buffer: the GLB's BIN chunk, `data:` URIs, or external files. The
/// buffers' declared sizes and the file's own `file_bytes` together must fit the
/// model's budget ([`LoadOptions::max_bytes`], `--max-memory`) before anything is
/// read; an external
/// file must be a regular file inside the model's folder (unless allowed), and only
/// its declared `byteLength` is read: a shorter file is an error, a longer one a
/// warning (returned with the buffers).
pub(super) fn read_buffers(
    document: &gltf::Document,
    base: Option<&Path>,
    mut blob: Option<Vec<u8>>,
    file_bytes: u64,
    options: &LoadOptions,
    file: &str,
) -> Result<(Vec<gltf::buffer::Data>, Vec<String>), ModelError> {
    // A GLB's BIN chunk is in the file already; every other buffer comes on top.
    let declared: u64 = document
        .buffers()
        .filter(|b| matches!(b.source(), gltf::buffer::Source::Uri(_)))
        .map(|b| b.length() as u64)
        .sum();
    let total = declared.saturating_add(file_bytes);
    if total > options.max_bytes {
        return Err(gltf_error(
            file,
            format!(
                "its buffers declare {} ({} with the file itself), more than the model's budget of {} (--max-memory)",
                byte_size(declared),
                byte_size(total),
                byte_size(options.max_bytes)
            ),
        ));
    }
    let mut buffers = Vec::new();
    let mut warnings = Vec::new();
    for buffer in document.buffers() {
        if is_unread_fallback(&buffer) {
            // Its views are decoded from compressed data (`gltf_meshopt`).
            buffers.push(gltf::buffer::Data(Vec::new()));
            continue;
        }
        let what = format!("buffer {}", buffer.index());
        let length = buffer.length();
        let external = match buffer.source() {
            gltf::buffer::Source::Uri(uri) => confined_path(base, uri, options, &what)
                .map_err(|m| gltf_error(file, m))?
                .map(|path| (path, uri)),
            gltf::buffer::Source::Bin => None,
        };
        let mut data = match external {
            Some((path, uri)) => {
                let (data, size) = read_prefix(&path, length as u64).map_err(|e| {
                    gltf_error(file, format!("{what} refers to '{uri}', which {e}"))
                })?;
                if size < length as u64 {
                    return Err(gltf_error(
                        file,
                        format!(
                            "{what}: '{uri}' has {size} bytes, but the buffer declares {length} (is the file truncated?)"
                        ),
                    ));
                }
                if size > length as u64 {
                    warnings.push(format!(
                        "{what}: '{uri}' has {size} bytes, more than the {length} the buffer declares; only the first {length} are read"
                    ));
                }
                data
            }
            None => {
                gltf::buffer::Data::from_source_and_blob(buffer.source(), base, &mut blob)
                    .map_err(|e| gltf_error(file, describe_buffer_error(document, base, &e)))?
                    .0
            }
        };
        if data.len() < length {
            return Err(gltf_error(
                file,
                format!(
                    "{what} has {} bytes but declares {length} (is the file truncated?)",
                    data.len()
                ),
            ));
        }
        while data.len() % 4 != 0 {
            data.push(0);
        }
        buffers.push(gltf::buffer::Data(data));
    }
    Ok((buffers, warnings))
}

/// Decodes an image to RGBA8 with the `image` crate (PNG, JPEG, WebP): an external
/// file (a regular file inside the model's folder, at most [`MAX_IMAGE_FILE_BYTES`],
/// read here so the same guards apply as to buffers), a `data:` URI or a buffer view.
/// A KTX2 image (`KHR_texture_basisu`) is not decoded: the message says so.
pub(super) fn decode_image(
    image: &gltf::Image<'_>,
    base: Option<&Path>,
    buffers: &[gltf::buffer::Data],
    options: &LoadOptions,
) -> Result<gltf::image::Data, String> {
    if is_ktx2(image) {
        return Err(
            "it is a KTX2 image (KHR_texture_basisu), which inkgraph does not decode, and the texture gives no PNG, JPEG or WebP fallback"
                .to_owned(),
        );
    }
    let (bytes, what) = match image.source() {
        gltf::image::Source::Uri { uri, .. } => {
            match confined_path(base, uri, options, &format!("image {}", image.index()))? {
                Some(path) => (
                    read_file(&path, MAX_IMAGE_FILE_BYTES).map_err(|e| format!("'{uri}' {e}"))?,
                    format!("'{uri}'"),
                ),
                None if uri.starts_with("data:") => {
                    (data_uri_bytes(uri)?, "its data: URI".to_owned())
                }
                // What the crate reads itself: it explains an external file it cannot
                // resolve (from memory).
                None => {
                    return gltf::image::Data::from_source(image.source(), base, buffers)
                        .map_err(|e| e.to_string())
                }
            }
        }
        gltf::image::Source::View { view, .. } => {
            let bytes = buffers
                .get(view.buffer().index())
                .and_then(|d| {
                    d.0.get(view.offset()..view.offset().checked_add(view.length())?)
                })
                .ok_or_else(|| {
                    format!("its bufferView {} lies outside its buffer", view.index())
                })?;
            (bytes.to_vec(), format!("bufferView {}", view.index()))
        }
    };
    let rgba = image::load_from_memory(&bytes)
        .map_err(|e| format!("{what} cannot be decoded: {e}"))?
        .to_rgba8();
    Ok(gltf::image::Data {
        width: rgba.width(),
        height: rgba.height(),
        format: gltf::image::Format::R8G8B8A8,
        pixels: rgba.into_raw(),
    })
}

/// The bytes of a base64 `data:` URI (`data:[type];base64,…`).
fn data_uri_bytes(uri: &str) -> Result<Vec<u8>, String> {
    let (head, payload) = uri
        .split_once(',')
        .ok_or("its data: URI has no ',' before the data")?;
    if !head.ends_with(";base64") {
        return Err("its data: URI is not base64".to_owned());
    }
    base64::decode(payload).map_err(|e| format!("its data: URI is not valid base64: {e}"))
}
