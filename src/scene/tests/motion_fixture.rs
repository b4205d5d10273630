//! glTF files built in code for the motion tests: binary data appended to one
//! embedded (base64) buffer, accessors over it, and the JSON around them, so each test
//! states its rig and keys in a few lines and knows the motion in closed form.

use glam::{Mat4, Vec3};
use serde_json::{json, Value};

use super::bad_models::base64_encode;
use crate::scene::{
    load_model_from_bytes, load_model_from_bytes_with, LoadOptions, Model, ModelError,
};

/// A document under construction: its buffer's bytes, buffer views and accessors.
#[derive(Default)]
pub(super) struct Doc {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

/// Elements per accessor type.
fn width(ty: &str) -> usize {
    match ty {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        "MAT4" => 16,
        other => panic!("accessor type {other}"),
    }
}

impl Doc {
    /// A buffer view over `bytes` (4-byte aligned).
    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(json!({
            "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()
        }));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    fn accessor(
        &mut self,
        bytes: &[u8],
        component: u32,
        ty: &str,
        count: usize,
        extra: Value,
    ) -> usize {
        let view = self.view(bytes);
        let mut acc = json!({
            "bufferView": view, "componentType": component, "count": count, "type": ty
        });
        if let (Some(acc), Some(extra)) = (acc.as_object_mut(), extra.as_object()) {
            acc.extend(extra.clone());
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    /// A float accessor of type `ty` (VEC3 ones get the `min`/`max` POSITION needs).
    pub(super) fn floats(&mut self, data: &[f32], ty: &str) -> usize {
        let count = data.len() / width(ty);
        let extra = if ty == "VEC3" && count > 0 {
            let points = data.chunks_exact(3).map(Vec3::from_slice);
            let lo = points.clone().fold(Vec3::INFINITY, Vec3::min);
            let hi = points.fold(Vec3::NEG_INFINITY, Vec3::max);
            json!({"min": lo.to_array(), "max": hi.to_array()})
        } else {
            json!({})
        };
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        self.accessor(&bytes, 5126, ty, count, extra)
    }

    /// An unsigned byte accessor.
    pub(super) fn bytes(&mut self, data: &[u8], ty: &str, normalized: bool) -> usize {
        let count = data.len() / width(ty);
        self.accessor(data, 5121, ty, count, json!({"normalized": normalized}))
    }

    /// An unsigned short accessor.
    pub(super) fn shorts(&mut self, data: &[u16], ty: &str, normalized: bool) -> usize {
        let count = data.len() / width(ty);
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        self.accessor(&bytes, 5123, ty, count, json!({"normalized": normalized}))
    }

    /// A float SCALAR accessor of `count` zeros but one, all from a sparse
    /// substitution (a few bytes of file, whatever the count).
    pub(super) fn sparse_scalars(&mut self, count: u64) -> usize {
        let indices = self.view(&0u32.to_le_bytes());
        let values = self.view(&1f32.to_le_bytes());
        self.accessors.push(json!({
            "componentType": 5126, "count": count, "type": "SCALAR",
            "sparse": {
                "count": 1,
                "indices": {"bufferView": indices, "componentType": 5125},
                "values": {"bufferView": values}
            }
        }));
        self.accessors.len() - 1
    }

    /// The file: `root` (nodes, meshes, scenes, …) with the asset, buffer, views and
    /// accessors added.
    pub(super) fn gltf(&self, mut root: Value) -> String {
        let o = root.as_object_mut().expect("an object");
        o.insert("asset".into(), json!({"version": "2.0"}));
        o.insert(
            "buffers".into(),
            json!([{
                "byteLength": self.bin.len(),
                "uri": format!("data:application/octet-stream;base64,{}", base64_encode(&self.bin))
            }]),
        );
        o.insert("bufferViews".into(), Value::Array(self.views.clone()));
        o.insert("accessors".into(), Value::Array(self.accessors.clone()));
        root.to_string()
    }

    /// The file loaded as `name.gltf`.
    pub(super) fn load(&self, root: Value) -> Result<Model, ModelError> {
        load_model_from_bytes(self.gltf(root).as_bytes(), "rig.gltf")
    }

    /// [`Doc::load`] with `options`.
    pub(super) fn load_with(
        &self,
        root: Value,
        options: &LoadOptions,
    ) -> Result<Model, ModelError> {
        load_model_from_bytes_with(self.gltf(root).as_bytes(), "rig.gltf", options)
    }
}

/// `m`'s 16 floats, column-major as glTF stores matrices.
pub(super) fn mat(m: Mat4) -> Vec<f32> {
    m.to_cols_array().to_vec()
}

/// A bar along +Y from 0 to 2, 0.2 wide, facing +Z: rows at y = 0, 0.5, 1, 1.5, 2,
/// two vertices each, with normals.
pub(super) struct Bar {
    pub(super) positions: Vec<f32>,
    pub(super) normals: Vec<f32>,
    pub(super) indices: Vec<u16>,
}

pub(super) fn bar() -> Bar {
    let mut positions = Vec::new();
    for row in 0..5 {
        let y = row as f32 * 0.5;
        positions.extend([-0.1, y, 0.0, 0.1, y, 0.0]);
    }
    let normals = [0.0, 0.0, 1.0].repeat(10);
    let mut indices = Vec::new();
    for r in 0..4u16 {
        let (a, b, c, d) = (2 * r, 2 * r + 1, 2 * r + 3, 2 * r + 2);
        indices.extend([a, b, c, a, c, d]);
    }
    Bar {
        positions,
        normals,
        indices,
    }
}

/// The two-bone bar of the closed-form tests: bone 0 at the origin, bone 1 its child
/// at y = 1; the bar's rows below y = 1 follow bone 0, above it bone 1, and the row
/// at y = 1 both equally (written as 0.25 + 0.25, so normalising matters). The mesh
/// node is translated by 100 along X, which the spec says skinning ignores.
/// `animations(doc)` gives the file's animations.
pub(super) fn two_bone_bar(animations: impl FnOnce(&mut Doc) -> Value) -> (Doc, Value) {
    let mut doc = Doc::default();
    let bar = bar();
    let pos = doc.floats(&bar.positions, "VEC3");
    let nrm = doc.floats(&bar.normals, "VEC3");
    let idx = doc.shorts(&bar.indices, "SCALAR", false);
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    for row in 0..5 {
        let w = match row {
            0 | 1 => [1.0, 0.0],
            2 => [0.25, 0.25],
            _ => [0.0, 1.0],
        };
        for _ in 0..2 {
            joints.extend([0u16, 1, 0, 0]);
            weights.extend([w[0], w[1], 0.0, 0.0]);
        }
    }
    let j = doc.shorts(&joints, "VEC4", false);
    let w = doc.floats(&weights, "VEC4");
    let ibm = [mat(Mat4::IDENTITY), mat(Mat4::from_translation(-Vec3::Y))].concat();
    let ibm = doc.floats(&ibm, "MAT4");
    let animations = animations(&mut doc);
    let root = json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 2]}],
        "nodes": [
            {"name": "bone0", "children": [1]},
            {"name": "bone1", "translation": [0.0, 1.0, 0.0]},
            {"name": "bar", "mesh": 0, "skin": 0, "translation": [100.0, 0.0, 0.0]}
        ],
        "meshes": [{"name": "bar", "primitives": [{
            "attributes": {"POSITION": pos, "NORMAL": nrm, "JOINTS_0": j, "WEIGHTS_0": w},
            "indices": idx
        }]}],
        "skins": [{"joints": [0, 1], "inverseBindMatrices": ibm}],
        "animations": animations
    });
    (doc, root)
}

/// One animation of one channel: `node`'s `path` sampled from `input` to `output`.
pub(super) fn one_channel(
    name: &str,
    node: usize,
    path: &str,
    input: usize,
    output: usize,
    interpolation: &str,
) -> Value {
    json!([{
        "name": name,
        "samplers": [{"input": input, "output": output, "interpolation": interpolation}],
        "channels": [{"sampler": 0, "target": {"node": node, "path": path}}]
    }])
}

/// Bone 1 of [`two_bone_bar`] turning about Z from 0° to 180°, LINEAR over 1 s.
pub(super) fn bend(doc: &mut Doc) -> Value {
    let t = doc.floats(&[0.0, 1.0], "SCALAR");
    let r = doc.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0], "VEC4");
    one_channel("Bend", 1, "rotation", t, r, "LINEAR")
}

/// A triangle (with `NORMAL`) on node 1, a child of node 0 that has no mesh; the
/// triangle has one morph target moving its first corner by +Z. `extra` is merged
/// into the JSON root (animations, weights, …); `animations(doc)` gives the file's
/// animations.
pub(super) fn triangle_under_pivot(animations: impl FnOnce(&mut Doc) -> Value) -> (Doc, Value) {
    let mut doc = Doc::default();
    let pos = doc.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3");
    let nrm = doc.floats(&[0.0, 0.0, 1.0].repeat(3), "VEC3");
    let delta = doc.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "VEC3");
    let animations = animations(&mut doc);
    let root = json!({
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"name": "pivot", "children": [1]},
            {"name": "triangle", "mesh": 0}
        ],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": pos, "NORMAL": nrm},
            "targets": [{"POSITION": delta}]
        }], "weights": [0.0]}],
        "animations": animations
    });
    (doc, root)
}

/// Vertex `i`'s position in world space (the model's origin added back).
pub(super) fn world(model: &Model, vertices: &[crate::scene::Vertex], i: usize) -> Vec3 {
    (Vec3::from_array(vertices[i].position).as_dvec3() + model.origin).as_vec3()
}
