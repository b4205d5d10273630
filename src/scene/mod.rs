//! TEMPORARY stand-in until the real scene module lands (same API).
use glam::{EulerRot, Mat4, Vec3};
use std::path::Path;

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable, PartialEq)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
}
pub struct Primitive {
    pub first_index: u32,
    pub index_count: u32,
    pub material: u32,
}
pub struct Material {
    pub name: String,
    pub base_color: [f32; 4],
    pub texture: Option<u32>,
}
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub rgba8_srgb: Vec<u8>,
}
pub struct DirectionalLight {
    pub direction: Vec3,
    pub color: Vec3,
}
pub struct FileCamera {
    pub world_from_camera: Mat4,
}
#[derive(Clone, Copy, Debug)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}
impl Aabb {
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    pub fn radius(&self) -> f32 {
        (self.max - self.min).length() * 0.5
    }
}
pub struct Model {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub primitives: Vec<Primitive>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub bounds: Aabb,
    pub lights: Vec<DirectionalLight>,
    pub cameras: Vec<FileCamera>,
    pub warnings: Vec<String>,
}
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{0}")]
    Other(String),
}
pub fn load_model(path: &Path) -> Result<Model, ModelError> {
    Err(ModelError::Other(format!("{}: not yet", path.display())))
}
pub fn default_scene() -> Model {
    let (seg, rings) = (48u32, 24u32);
    let mut vertices = Vec::new();
    for r in 0..=rings {
        for s in 0..=seg {
            let th = std::f32::consts::PI * r as f32 / rings as f32;
            let ph = 2.0 * std::f32::consts::PI * s as f32 / seg as f32;
            let n = Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            vertices.push(Vertex {
                position: n.into(),
                normal: n.into(),
                uv: [s as f32 / seg as f32, r as f32 / rings as f32],
            });
        }
    }
    let mut indices = Vec::new();
    for r in 0..rings {
        for s in 0..seg {
            let a = r * (seg + 1) + s;
            let b = a + seg + 1;
            indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    let n = indices.len() as u32;
    Model {
        name: "sphere".into(),
        vertices,
        indices,
        primitives: vec![Primitive {
            first_index: 0,
            index_count: n,
            material: 0,
        }],
        materials: vec![Material {
            name: "m".into(),
            base_color: [0.8, 0.3, 0.2, 1.0],
            texture: None,
        }],
        textures: vec![],
        bounds: Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        },
        lights: vec![],
        cameras: vec![],
        warnings: vec![],
    }
}
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraMode {
    Isometric,
    Orthographic,
    Perspective,
    File,
}
impl std::str::FromStr for CameraMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "iso" => Ok(Self::Isometric),
            "ortho" => Ok(Self::Orthographic),
            "perspective" => Ok(Self::Perspective),
            "file" => Ok(Self::File),
            _ => Err(format!("bad camera {s}")),
        }
    }
}
pub struct CameraSetup {
    pub mode: CameraMode,
    pub rotate_deg: Vec3,
    pub fov_y_deg: f32,
    pub aspect: f32,
}
pub struct CameraMatrices {
    pub view: Mat4,
    pub proj: Mat4,
    pub model: Mat4,
    pub near: f32,
    pub far: f32,
    pub eye: Vec3,
    pub orthographic: bool,
}
pub fn frame(b: &Aabb, s: &CameraSetup, _c: &[FileCamera]) -> Result<CameraMatrices, ModelError> {
    // Mirrors the real camera framing (iso / front ortho / perspective, the bounding sphere
    // filling 0.9 of the image, near/far hugging the sphere) until it lands.
    let c = b.center();
    let r = b.radius();
    let fit = |depth: f32| {
        let pad = r * 1.01;
        let far = depth + pad;
        ((depth - pad).max(far * 1e-5), far)
    };
    let rot = s.rotate_deg * (std::f32::consts::PI / 180.0);
    let model = Mat4::from_translation(c)
        * Mat4::from_euler(EulerRot::XYZ, rot.x, rot.y, rot.z)
        * Mat4::from_translation(-c);
    let (view, proj, near, far, eye, orthographic) = match s.mode {
        CameraMode::Perspective => {
            let fov = s.fov_y_deg.to_radians();
            let tan_y = (fov * 0.5).tan();
            let distance = r / (0.9 * tan_y.min(tan_y * s.aspect)).atan().sin();
            let eye = c + Vec3::ONE.normalize() * distance;
            let (near, far) = fit(distance);
            let view = Mat4::look_at_rh(eye, c, Vec3::Y);
            let proj = Mat4::perspective_rh(fov, s.aspect, near, far);
            (view, proj, near, far, eye, false)
        }
        mode => {
            let dir = if mode == CameraMode::Orthographic {
                Vec3::Z
            } else {
                Vec3::ONE.normalize()
            };
            let eye = c + dir * 2.0 * r;
            let (near, far) = fit(2.0 * r);
            let half_h = r / 0.9 * (1.0f32).max(1.0 / s.aspect);
            let half_w = half_h * s.aspect;
            let view = Mat4::look_at_rh(eye, c, Vec3::Y);
            let proj = Mat4::orthographic_rh(-half_w, half_w, -half_h, half_h, near, far);
            (view, proj, near, far, eye, true)
        }
    };
    Ok(CameraMatrices {
        view,
        proj,
        model,
        near,
        far,
        eye,
        orthographic,
    })
}
pub fn key_light(_m: &Model) -> DirectionalLight {
    DirectionalLight {
        direction: Vec3::new(0.4, -0.8, -0.45).normalize(),
        color: Vec3::ONE,
    }
}
