//! The per-frame uniforms shared by every pass (group 0), mirrored in
//! `shaders/shared/frame.wgsl`, and a frame's socket textures as the renderer hands them
//! out.

use glam::{Mat4, Vec4};

use crate::graph::{Endpoint, SocketType};

/// Uniform block of `inkgraph::frame::Frame`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameUniforms {
    /// World → view.
    pub view_from_world: Mat4,
    /// View → clip (wgpu depth range [0, 1]).
    pub clip_from_view: Mat4,
    /// Clip → view.
    pub view_from_clip: Mat4,
    /// Model → world: the Euler rotation about the bounds centre and the translation.
    pub world_from_model: Mat4,
    /// World → light clip space, for the shadow map.
    pub light_clip_from_world: Mat4,
    /// View → light clip space: the shadow lookup's one transform per pixel, composed
    /// here once a frame rather than as two in the shader on every pixel.
    pub light_clip_from_view: Mat4,
    /// Unit vector toward the light, view space.
    pub light_dir_view: Vec4,
    /// Linear light colour.
    pub light_color: Vec4,
    /// width, height, 1/width, 1/height.
    pub size: Vec4,
    /// near, far, orthographic flag, reversed-Z flag.
    pub depth_range: Vec4,
    /// The model's translation in view space (xy).
    pub translation: Vec4,
    /// x: frame pixels per output pixel (the supersampling factor, 1 without), yzw unused:
    /// kernels whose reach is a line width (outline neighbours) step this far.
    pub supersample: Vec4,
}

impl FrameUniforms {
    /// Uniforms for a graph without a scene: identity camera, frame size only.
    pub fn empty(width: u32, height: u32) -> Self {
        FrameUniforms {
            view_from_world: Mat4::IDENTITY,
            clip_from_view: Mat4::IDENTITY,
            view_from_clip: Mat4::IDENTITY,
            world_from_model: Mat4::IDENTITY,
            light_clip_from_world: Mat4::IDENTITY,
            light_clip_from_view: Mat4::IDENTITY,
            light_dir_view: Vec4::Z,
            light_color: Vec4::ONE,
            size: size_vec(width, height),
            depth_range: Vec4::new(0.1, 10.0, 1.0, 0.0),
            translation: Vec4::ZERO,
            supersample: Vec4::X,
        }
    }
}

/// width, height, 1/width, 1/height.
pub fn size_vec(width: u32, height: u32) -> Vec4 {
    Vec4::new(
        width as f32,
        height as f32,
        1.0 / width as f32,
        1.0 / height as f32,
    )
}

/// A socket's texture of a frame, on the GPU.
#[derive(Clone, Debug)]
pub struct FrameTexture {
    /// The socket it holds.
    pub socket: Endpoint,
    /// What it holds (decides its format and how it is shown).
    pub ty: SocketType,
    /// The texture.
    pub texture: wgpu::Texture,
    /// Its default view (for binding, e.g. as an egui native texture).
    pub view: wgpu::TextureView,
}
