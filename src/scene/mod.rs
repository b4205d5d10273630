//! The CPU side of a scene: loading models (glTF 2.0, OBJ + MTL), procedural test
//! scenes, camera framing and the key light.
//!
//! Everything the GPU runtime needs comes out as a [`Model`]: one vertex buffer of
//! [`Vertex`], one `u32` index buffer, draw ranges ([`Primitive`]) with
//! [`Material`]s and sRGB [`Texture`]s, bounds, file lights and cameras, and
//! warnings. Positions are stored relative to [`Model::origin`] (computed in
//! `f64`) so far-away or huge models keep `f32` precision. [`frame`] turns the
//! bounds and a [`CameraSetup`] into [`CameraMatrices`] (wgpu conventions), and
//! [`key_light`] picks the [`DirectionalLight`] to shade with.
//!
//! Errors are [`ModelError`]s naming the file and the problem; nothing here panics
//! on user input.
//!
//! Layout: `model` (types), `load` (entry points) → `gltf_loader` (its files in
//! `gltf_files`, each primitive's vertices in `gltf_primitive`, the extensions it knows
//! in `gltf_extensions`, meshopt and quantized data decoded by `gltf_decode` with
//! `gltf_meshopt` and `gltf_dequantize`) / `obj_loader` (its MTL
//! libraries and materials in `mtl`; skins, morph targets and animations in `motion`),
//! `builder` (the shared assembly step with its invariants), `normals` (repair),
//! `texture` (sRGB and image conversion), `procedural`, `camera`, `light`,
//! `error`.

pub mod builder;
pub mod camera;
mod error;
mod facts;
mod gltf_decode;
mod gltf_dequantize;
pub mod gltf_extensions;
mod gltf_files;
mod gltf_loader;
mod gltf_meshopt;
mod gltf_primitive;
pub mod light;
pub mod load;
pub mod model;
pub mod motion;
mod mtl;
pub mod normals;
mod obj_loader;
pub mod procedural;
#[cfg(test)]
mod tests;
pub mod texture;

pub use camera::{frame, frame_model, CameraMatrices, CameraMode, CameraSetup, Framing};
pub use error::ModelError;
pub use facts::{gltf_facts, GltfFacts};
pub use light::key_light;
pub use load::{
    load_model, load_model_from_bytes, load_model_from_bytes_with, load_model_with, LoadOptions,
    DEFAULT_MAX_MODEL_BYTES, MAX_IMAGE_FILE_BYTES,
};
pub use model::{
    Aabb, DirectionalLight, Extent, FileCamera, FileProjection, Material, Model, Primitive,
    Texture, Vertex,
};
pub use motion::{ClipInfo, Motion, Posed, Reach};
