//! GLB files taken apart and put together, for tests that rewrite a fixture's JSON.

use serde_json::Value;

/// A GLB's JSON and BIN chunks.
pub fn split_glb(glb: &[u8]) -> (Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let json = serde_json::from_slice(&glb[20..20 + json_len]).expect("GLB JSON");
    let bin_at = 20 + json_len;
    let bin = glb[bin_at + 8..bin_at + 8 + word(bin_at)].to_vec();
    (json, bin)
}

/// A GLB of `json` and `bin`.
pub fn join_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(json).unwrap();
    text.resize(text.len().next_multiple_of(4), b' ');
    let mut bin = bin.to_vec();
    bin.resize(bin.len().next_multiple_of(4), 0);
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// The GLB `glb` as a `.gltf` text with its BIN chunk as a base64 data: URI, so that
/// a mutation of its JSON cannot break the GLB's chunk lengths.
pub fn embedded_gltf(glb: &[u8]) -> Vec<u8> {
    let (mut json, bin) = split_glb(glb);
    json["buffers"][0]["uri"] = Value::String(format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(&bin)
    ));
    serde_json::to_vec(&json).expect("JSON")
}
