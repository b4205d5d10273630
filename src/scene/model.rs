//! The loaded-model data types handed to the GPU side: [`Model`] and its parts.
//!
//! A [`Model`] is plain data, ready to be uploaded: one vertex buffer, one index
//! buffer, and a list of [`Primitive`] draw ranges, each with one [`Material`].
//! Every constructor in this module tree (the glTF and OBJ loaders, the
//! procedural scenes, [`crate::scene::builder::ModelBuilder`]) goes through the
//! same assembly step, so the invariants listed on [`Model`] hold for all of them.

use glam::{DVec3, Mat4, Vec3};

use super::motion::Motion;

/// One vertex as uploaded to the GPU: 32 bytes, no padding.
///
/// Layout (for a `wgpu::VertexBufferLayout`): `position` at byte 0 (`Float32x3`),
/// `normal` at byte 12 (`Float32x3`), `uv` at byte 24 (`Float32x2`), stride
/// [`Vertex::STRIDE`]. `position` is relative to [`Model::origin`]; `normal` is unit
/// length; `uv` follows the glTF/wgpu convention (0,0 = top-left texel of the image),
/// so OBJ `vt` coordinates (origin bottom-left) are flipped on load (`v' = 1 - v`).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable, PartialEq)]
pub struct Vertex {
    /// Position in the recentred model frame (see [`Model::origin`]).
    pub position: [f32; 3],
    /// Unit-length shading normal in the same frame.
    pub normal: [f32; 3],
    /// Texture coordinate, (0,0) = top-left of the image.
    pub uv: [f32; 2],
}

impl Vertex {
    /// Bytes between consecutive vertices, for the vertex buffer layout.
    pub const STRIDE: u64 = std::mem::size_of::<Vertex>() as u64;
    /// Byte offset of [`Vertex::position`].
    pub const POSITION_OFFSET: u64 = std::mem::offset_of!(Vertex, position) as u64;
    /// Byte offset of [`Vertex::normal`].
    pub const NORMAL_OFFSET: u64 = std::mem::offset_of!(Vertex, normal) as u64;
    /// Byte offset of [`Vertex::uv`].
    pub const UV_OFFSET: u64 = std::mem::offset_of!(Vertex, uv) as u64;
}

/// A draw range: `index_count` indices starting at `first_index` in
/// [`Model::indices`], drawn with one material.
///
/// The loaders emit one primitive per used material (in order of first use), so a
/// model needs as many draw calls as it uses materials.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Primitive {
    /// First index of the range in [`Model::indices`].
    pub first_index: u32,
    /// Number of indices (a multiple of 3: triangle list).
    pub index_count: u32,
    /// Index into [`Model::materials`].
    pub material: u32,
}

/// A surface's albedo: a colour times an optional texture.
///
/// The G-buffer albedo is `base_color * texture(uv)` (both linear after the sRGB
/// texture is sampled), which is glTF's rule and also the MTL rule (`Kd` scales
/// `map_Kd`).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The file's material name (or a generated one such as "default").
    pub name: String,
    /// Linear RGBA base colour (glTF `baseColorFactor`; MTL `Kd` linearized from
    /// sRGB with the exact sRGB curve, alpha from `d`).
    pub base_color: [f32; 4],
    /// Index into [`Model::textures`] of the base-colour texture, if any.
    pub texture: Option<u32>,
}

impl Material {
    /// The linear colour of [`Material::default_grey`]: light grey.
    pub const DEFAULT_BASE_COLOR: [f32; 4] = [0.6, 0.6, 0.6, 1.0];

    /// The material used when a file has none (or a face has none): untextured
    /// light grey, so an untextured model still shows its shading.
    pub fn default_grey() -> Material {
        Material {
            name: "default".to_owned(),
            base_color: Self::DEFAULT_BASE_COLOR,
            texture: None,
        }
    }
}

/// A decoded colour texture, ready to upload as `Rgba8UnormSrgb`.
///
/// The bytes stay sRGB-encoded; the GPU's sRGB format linearizes them when the
/// shader samples, so filtering happens in linear space.
#[derive(Clone, PartialEq)]
pub struct Texture {
    /// The image's name (file name, glTF image name or URI).
    pub name: String,
    /// Width in texels (> 0).
    pub width: u32,
    /// Height in texels (> 0).
    pub height: u32,
    /// `width * height * 4` bytes, rows top to bottom, sRGB-encoded RGBA8.
    pub rgba8_srgb: Vec<u8>,
}

impl std::fmt::Debug for Texture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The pixel bytes are left out: they would flood any debug print.
        f.debug_struct("Texture")
            .field("name", &self.name)
            .field("width", &self.width)
            .field("height", &self.height)
            .field("bytes", &self.rgba8_srgb.len())
            .finish()
    }
}

/// A light at infinity (the sun), the light the NPR shading uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Unit vector, world (recentred model) space: the direction the light
    /// *travels*, from the light toward the scene. The shading's `l` is `-direction`.
    pub direction: Vec3,
    /// Linear RGB with the intensity folded in (about 0..3; see
    /// [`crate::scene::light::intensity_from_lux`]).
    pub color: Vec3,
}

/// A projection as stored in the file (glTF camera), before it is fitted to the
/// output image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FileProjection {
    /// glTF `perspective`.
    Perspective {
        /// Vertical field of view, radians.
        yfov_rad: f32,
        /// The file's aspect ratio (width / height), if given.
        aspect: Option<f32>,
        /// Near plane distance (> 0 in a valid file).
        znear: f32,
        /// Far plane distance; `None` means infinite.
        zfar: Option<f32>,
    },
    /// glTF `orthographic`.
    Orthographic {
        /// Half width of the view volume.
        xmag: f32,
        /// Half height of the view volume.
        ymag: f32,
        /// Near plane distance.
        znear: f32,
        /// Far plane distance.
        zfar: f32,
    },
}

/// A camera found in the file, placed in the model's recentred frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FileCamera {
    /// The camera node's world transform with [`Model::origin`] subtracted:
    /// the camera looks along its local -Z with +Y up (glTF convention).
    pub world_from_camera: Mat4,
    /// The file's projection.
    pub projection: FileProjection,
}

/// An axis-aligned box, used for framing the camera and fitting shadow maps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// A box from two corners, in any order (each axis is sorted).
    pub fn new(a: Vec3, b: Vec3) -> Aabb {
        Aabb {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// The eight corners (bit 0 of the index picks max x, bit 1 max y, bit 2 max z).
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }

    /// The smallest box holding all `points`; `None` when there are none (an empty
    /// box has no centre or radius to frame). Non-finite points are skipped.
    pub fn from_points<I: IntoIterator<Item = Vec3>>(points: I) -> Option<Aabb> {
        let mut acc: Option<Aabb> = None;
        for p in points.into_iter().filter(|p| p.is_finite()) {
            acc = Some(match acc {
                None => Aabb { min: p, max: p },
                Some(b) => Aabb {
                    min: b.min.min(p),
                    max: b.max.max(p),
                },
            });
        }
        acc
    }

    /// The box's centre, the pivot for model rotation and the camera's target.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Half the diagonal: the radius of the bounding sphere around [`Aabb::center`].
    pub fn radius(&self) -> f32 {
        (self.max - self.min).length() * 0.5
    }

    /// Edge lengths along X, Y and Z.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// The smallest box holding both boxes.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
}

/// A loaded (or generated) model: geometry, materials, textures, lights and
/// cameras, all in one recentred frame.
///
/// Invariants, established by the assembly step every constructor uses:
/// - every entry of `indices` is `< vertices.len()`; `indices.len()` is a multiple
///   of 3 (triangle list) and there is at least one triangle; every vertex is
///   used by some triangle (unused ones are removed, so vertices are renumbered
///   in order of first use);
/// - no triangle is degenerate (zero area or a repeated index): those are dropped
///   on load and counted in one warning;
/// - `primitives` cover `indices` contiguously, in order, one per used material;
///   every `primitive.material < materials.len()`, and `materials` is never
///   empty (a default light-grey material is added when the file has none);
/// - every `material.texture` is `< textures.len()`;
/// - all positions, normals and uvs are finite, and every normal is unit length
///   (computed when the file has none or has invalid ones);
/// - **recentring**: positions are accumulated in `f64`; the stored `f32`
///   positions are relative to `origin` (the `f64` centre of the model's bounds),
///   so a model far from the world origin (say 1e5 units) keeps full `f32`
///   precision. `bounds` is in this recentred frame (its centre is ~0), and file
///   cameras and lights are transformed into the same frame. The world position
///   of a vertex is `origin + position`.
#[derive(Clone, Debug)]
pub struct Model {
    /// A display name (the file stem, or the procedural scene's name).
    pub name: String,
    /// The vertex buffer.
    pub vertices: Vec<Vertex>,
    /// The index buffer (triangle list, counter-clockwise front faces).
    pub indices: Vec<u32>,
    /// Draw ranges, one per used material.
    pub primitives: Vec<Primitive>,
    /// Materials referenced by `primitives` (never empty).
    pub materials: Vec<Material>,
    /// Textures referenced by `materials`.
    pub textures: Vec<Texture>,
    /// Bounds of the vertex positions, in the recentred frame.
    pub bounds: Aabb,
    /// World-space position of the recentred frame's origin.
    pub origin: DVec3,
    /// The file's directional lights (KHR_lights_punctual), recentred frame.
    pub lights: Vec<DirectionalLight>,
    /// The file's cameras, recentred frame.
    pub cameras: Vec<FileCamera>,
    /// Problems that did not stop loading (missing MTL or texture, skipped
    /// primitives, dropped degenerate triangles, …), one sentence each.
    pub warnings: Vec<String>,
    /// The file's clips, with what poses the vertices in them (skins, morph
    /// targets, the node hierarchy); `None` for a model that does not move (no clip
    /// that can be played). `vertices` are its rest pose, or the pose being shown.
    pub motion: Option<Motion>,
    /// While a clip plays, what the camera frames in place of the vertices: every pose
    /// of the clip ([`Motion::clip_extent`]), so a moving character does not make the
    /// camera breathe. `None` for a still model.
    pub moving_extent: Option<Extent>,
}

/// The extent of a model over a clip: its bounds, and the posed vertex positions a
/// `fit` framing projects (recentred frame).
#[derive(Clone, Debug, PartialEq)]
pub struct Extent {
    /// The box holding every pose.
    pub bounds: Aabb,
    /// Positions of the sampled poses (at most [`crate::scene::motion::MAX_EXTENT_POINTS`]).
    pub points: Vec<Vec3>,
}

impl Model {
    /// Number of triangles drawn.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The bounds the camera and the light frame: the clip's extent while one plays,
    /// else the vertices' bounds.
    pub fn framed_bounds(&self) -> &Aabb {
        self.moving_extent
            .as_ref()
            .map_or(&self.bounds, |extent| &extent.bounds)
    }
}
