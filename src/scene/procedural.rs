//! Analytic test scenes: [`uv_sphere`], [`plane`], [`cube`], [`torus_knot`], the
//! composition helpers [`SceneBuilder`] / [`merge`], and [`default_scene`], the
//! scene rendered when no model is given.
//!
//! All are deterministic and have exact normals (no computed ones), and go through
//! the same assembly step as loaded files, so they satisfy the [`Model`]
//! invariants. Sizes that are not finite and positive are replaced by 1 and
//! counts are clamped to a sane range, each with a warning, so no argument can
//! make these fail.

use std::f64::consts::{PI, TAU};

use glam::{DMat3, DMat4, DVec3, Vec3};

use super::builder::{MeshPart, ModelBuilder};
use super::model::{Aabb, Material, Model, Primitive, Vertex};

/// Largest segment/ring/side count accepted (keeps a typo from allocating GBs).
pub const MAX_SUBDIVISIONS: u32 = 4096;

fn sane_size(v: f32, what: &str, warnings: &mut Vec<String>) -> f64 {
    if v.is_finite() && v > 0.0 {
        v as f64
    } else {
        warnings.push(format!("{what} {v} is not a positive number; 1 used"));
        1.0
    }
}

fn sane_count(v: u32, min: u32, what: &str, warnings: &mut Vec<String>) -> u32 {
    let c = v.clamp(min, MAX_SUBDIVISIONS);
    if c != v {
        warnings.push(format!("{what} {v} clamped to {c}"));
    }
    c
}

/// Geometry collected before assembly.
#[derive(Default)]
struct Mesh {
    positions: Vec<DVec3>,
    normals: Vec<Vec3>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
}

impl Mesh {
    fn vertex(&mut self, p: DVec3, n: DVec3, uv: [f64; 2]) -> u32 {
        self.positions.push(p);
        self.normals.push(n.normalize_or(DVec3::Z).as_vec3());
        self.uvs.push([uv[0] as f32, uv[1] as f32]);
        (self.positions.len() - 1) as u32
    }

    /// Adds triangle `a b c`, reversed if its winding disagrees with the corners'
    /// normals (so front faces are counter-clockwise seen from outside).
    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        let (pa, pb, pc) = (
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        );
        let face = (pb - pa).cross(pc - pa);
        let n = self.normals[a as usize] + self.normals[b as usize] + self.normals[c as usize];
        if face.dot(n.as_dvec3()) >= 0.0 {
            self.indices.extend_from_slice(&[a, b, c]);
        } else {
            self.indices.extend_from_slice(&[a, c, b]);
        }
    }

    fn into_model(self, name: &str, mut warnings: Vec<String>) -> Model {
        let mut b = ModelBuilder::new(name, name);
        for w in warnings.drain(..) {
            b.warn(w);
        }
        b.add_material(Material::default_grey());
        let added = b.add_mesh(MeshPart {
            label: name,
            material: 0,
            positions: &self.positions,
            normals: Some(&self.normals),
            uvs: Some(&self.uvs),
            indices: Some(&self.indices),
            flip_winding: false,
        });
        finish(added.and_then(|_| b.build()), name)
    }
}

/// Unwraps an assembly result. Procedural inputs are sanitized so it cannot fail;
/// if it ever did, a one-triangle model carrying the error as a warning is
/// returned instead of panicking.
fn finish(result: Result<Model, super::ModelError>, name: &str) -> Model {
    match result {
        Ok(m) => m,
        Err(e) => {
            let v = |p: [f32; 3]| Vertex {
                position: p,
                normal: [0.0, 0.0, 1.0],
                uv: [0.0, 0.0],
            };
            Model {
                name: name.to_owned(),
                vertices: vec![
                    v([-0.5, -0.5, 0.0]),
                    v([0.5, -0.5, 0.0]),
                    v([0.0, 0.5, 0.0]),
                ],
                indices: vec![0, 1, 2],
                primitives: vec![Primitive {
                    first_index: 0,
                    index_count: 3,
                    material: 0,
                }],
                materials: vec![Material::default_grey()],
                textures: Vec::new(),
                bounds: Aabb::new(Vec3::new(-0.5, -0.5, 0.0), Vec3::new(0.5, 0.5, 0.0)),
                origin: DVec3::ZERO,
                lights: Vec::new(),
                cameras: Vec::new(),
                warnings: vec![format!("procedural scene could not be built: {e}")],
                motion: None,
                moving_extent: None,
            }
        }
    }
}

/// A UV sphere centred on the origin: `segments` around Y (≥ 3), `rings` from
/// pole to pole (≥ 2). uv = (longitude, latitude) with v = 0 at the north (+Y)
/// pole. Pole triangles that would be degenerate are not emitted.
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Model {
    let mut w = Vec::new();
    let r = sane_size(radius, "sphere radius", &mut w);
    let segments = sane_count(segments, 3, "sphere segments", &mut w);
    let rings = sane_count(rings, 2, "sphere rings", &mut w);
    let mut m = Mesh::default();
    for i in 0..=rings {
        let theta = PI * i as f64 / rings as f64;
        // Exact poles, so the pole vertices share one position bit for bit.
        let (sin_t, cos_t) = match i {
            0 => (0.0, 1.0),
            _ if i == rings => (0.0, -1.0),
            _ => theta.sin_cos(),
        };
        for j in 0..=segments {
            let phi = TAU * j as f64 / segments as f64;
            let n = DVec3::new(sin_t * phi.cos(), cos_t, sin_t * phi.sin());
            m.vertex(
                n * r,
                n,
                [j as f64 / segments as f64, i as f64 / rings as f64],
            );
        }
    }
    for (i, [a, b, c, d]) in grid_cells(rings, segments) {
        if i != 0 {
            m.triangle(a, d, c);
        }
        if i != rings - 1 {
            m.triangle(a, c, b);
        }
    }
    m.into_model("uv_sphere", w)
}

/// The cells of a grid of `rows` × `cols` quads whose `(rows + 1) × (cols + 1)` vertices
/// were emitted row by row: each cell's row and its corners `[a, b, c, d]` (`a` the
/// cell's first vertex, `b` below it in the next row, `c` beside `b`, `d` beside `a`).
fn grid_cells(rows: u32, cols: u32) -> impl Iterator<Item = (u32, [u32; 4])> {
    let row = cols + 1;
    (0..rows).flat_map(move |i| {
        (0..cols).map(move |j| {
            let a = i * row + j;
            (i, [a, a + row, a + row + 1, a + 1])
        })
    })
}

/// A square of side `size` in the XZ plane, centred on the origin, normal +Y.
/// uv (0,0) at (-x, -z).
pub fn plane(size: f32) -> Model {
    let mut w = Vec::new();
    let h = sane_size(size, "plane size", &mut w) * 0.5;
    let mut m = Mesh::default();
    let corners = [
        (-h, -h, [0.0, 0.0]),
        (h, -h, [1.0, 0.0]),
        (h, h, [1.0, 1.0]),
        (-h, h, [0.0, 1.0]),
    ];
    for (x, z, uv) in corners {
        m.vertex(DVec3::new(x, 0.0, z), DVec3::Y, uv);
    }
    m.triangle(0, 3, 2);
    m.triangle(0, 2, 1);
    m.into_model("plane", w)
}

/// An axis-aligned cube of edge `size` centred on the origin, with flat normals:
/// 24 vertices (4 per face), 12 triangles, each face's uvs spanning [0, 1]².
pub fn cube(size: f32) -> Model {
    let mut w = Vec::new();
    let h = sane_size(size, "cube size", &mut w) * 0.5;
    let mut m = Mesh::default();
    // (normal, u axis, v axis) with u × v = normal.
    let faces = [
        (DVec3::X, DVec3::NEG_Z, DVec3::Y),
        (DVec3::NEG_X, DVec3::Z, DVec3::Y),
        (DVec3::Y, DVec3::X, DVec3::NEG_Z),
        (DVec3::NEG_Y, DVec3::X, DVec3::Z),
        (DVec3::Z, DVec3::X, DVec3::Y),
        (DVec3::NEG_Z, DVec3::NEG_X, DVec3::Y),
    ];
    for (n, u, v) in faces {
        let c = n * h;
        let a = m.vertex(c + (-u - v) * h, n, [0.0, 1.0]);
        let b = m.vertex(c + (u - v) * h, n, [1.0, 1.0]);
        let cc = m.vertex(c + (u + v) * h, n, [1.0, 0.0]);
        let d = m.vertex(c + (-u + v) * h, n, [0.0, 0.0]);
        m.triangle(a, b, cc);
        m.triangle(a, cc, d);
    }
    m.into_model("cube", w)
}

/// A (p, q) torus knot tube in the XY plane (facing +Z), centred on the origin.
///
/// The centre curve (three.js's parametrization, scaled) winds `p` times around
/// the Z axis and `q` times through the torus hole; its farthest point is
/// `radius` from the axis, and its Z extent is ±radius/3. `tube` is the tube's
/// radius, `segments` the samples along the curve (≥ 3), `sides` around the tube
/// (≥ 3). `p` and `q` are clamped to 1..=16.
pub fn torus_knot(p: u32, q: u32, radius: f32, tube: f32, segments: u32, sides: u32) -> Model {
    let mut w = Vec::new();
    let radius = sane_size(radius, "knot radius", &mut w);
    let tube = sane_size(tube, "knot tube radius", &mut w);
    let segments = sane_count(segments, 3, "knot segments", &mut w);
    let sides = sane_count(sides, 3, "knot sides", &mut w);
    let p = p.clamp(1, 16) as f64;
    let q = q.clamp(1, 16) as f64;
    let scale = radius / 1.5;
    let curve = |u: f64| -> DVec3 {
        let cs = (q / p * u).cos();
        DVec3::new(
            scale * (2.0 + cs) * 0.5 * u.cos(),
            scale * (2.0 + cs) * 0.5 * u.sin(),
            scale * (q / p * u).sin() * 0.5,
        )
    };
    let mut m = Mesh::default();
    for i in 0..=segments {
        let u = i as f64 / segments as f64 * p * TAU;
        let p1 = curve(u);
        let p2 = curve(u + 0.01);
        let t = (p2 - p1).normalize_or(DVec3::X);
        let b = t.cross(p2 + p1).normalize_or(DVec3::Z);
        let n = b.cross(t).normalize_or(DVec3::Y);
        for j in 0..=sides {
            let v = j as f64 / sides as f64 * TAU;
            let dir = n * v.cos() + b * v.sin();
            m.vertex(
                p1 + dir * tube,
                dir,
                [i as f64 / segments as f64, j as f64 / sides as f64],
            );
        }
    }
    for (_, [a, b, c, d]) in grid_cells(segments, sides) {
        m.triangle(a, b, d);
        m.triangle(b, c, d);
    }
    m.into_model("torus_knot", w)
}

/// Composes models into one, each placed by a world transform (in `f64`, so
/// offsets like 1e5 stay exact), optionally with its materials replaced by one.
///
/// Materials and textures are concatenated (indices shifted); lights and cameras
/// are carried over, transformed; warnings are carried over prefixed with the
/// part's name.
pub struct SceneBuilder<'a> {
    name: String,
    parts: Vec<(&'a Model, DMat4, Option<Material>)>,
}

impl<'a> SceneBuilder<'a> {
    /// An empty scene called `name`.
    pub fn new(name: impl Into<String>) -> Self {
        SceneBuilder {
            name: name.into(),
            parts: Vec::new(),
        }
    }

    /// Adds `model` placed by `transform` (applied to its world positions,
    /// `origin + position`).
    pub fn add(mut self, model: &'a Model, transform: DMat4) -> Self {
        self.parts.push((model, transform, None));
        self
    }

    /// Adds `model` placed by `transform`, drawn entirely with `material`.
    pub fn add_with_material(
        mut self,
        model: &'a Model,
        transform: DMat4,
        material: Material,
    ) -> Self {
        self.parts.push((model, transform, Some(material)));
        self
    }

    /// Assembles the scene. An empty builder gives the fallback one-triangle
    /// model with a warning (never a panic).
    pub fn build(self) -> Model {
        let mut b = ModelBuilder::new(self.name.clone(), self.name.clone());
        let mut result = Ok(());
        for (model, transform, material) in &self.parts {
            for w in &model.warnings {
                b.warn(format!("{}: {w}", model.name));
            }
            let world = *transform * DMat4::from_translation(model.origin);
            let m3 = DMat3::from_mat4(world);
            let det = m3.determinant();
            let normal_matrix = (det.is_finite() && det != 0.0).then(|| m3.inverse().transpose());
            // Materials of this part.
            let material_map: Vec<u32> = match material {
                Some(mat) => {
                    let mut mat = mat.clone();
                    mat.texture = None;
                    let i = b.add_material(mat);
                    vec![i; model.materials.len().max(1)]
                }
                None => {
                    let tex_base = b.texture_count() as u32;
                    for t in &model.textures {
                        b.add_texture(t.clone());
                    }
                    model
                        .materials
                        .iter()
                        .map(|mat| {
                            let mut mat = mat.clone();
                            mat.texture = mat.texture.map(|t| t + tex_base);
                            b.add_material(mat)
                        })
                        .collect()
                }
            };
            let positions: Vec<DVec3> = model
                .vertices
                .iter()
                .map(|v| world.transform_point3(Vec3::from_array(v.position).as_dvec3()))
                .collect();
            let normals: Vec<Vec3> = model
                .vertices
                .iter()
                .map(|v| match normal_matrix {
                    Some(nm) => (nm * Vec3::from_array(v.normal).as_dvec3())
                        .normalize_or_zero()
                        .as_vec3(),
                    None => Vec3::ZERO,
                })
                .collect();
            let uvs: Vec<[f32; 2]> = model.vertices.iter().map(|v| v.uv).collect();
            for prim in &model.primitives {
                let start = prim.first_index as usize;
                let end = (start + prim.index_count as usize).min(model.indices.len());
                let Some(range) = model.indices.get(start..end) else {
                    continue;
                };
                // Compact the part's vertices to the ones this primitive uses.
                let mut remap = std::collections::HashMap::new();
                let (mut p, mut n, mut t, mut idx) =
                    (Vec::new(), Vec::new(), Vec::new(), Vec::new());
                for &i in range {
                    let i = i as usize;
                    if i >= positions.len() {
                        continue;
                    }
                    let local = *remap.entry(i).or_insert_with(|| {
                        p.push(positions[i]);
                        n.push(normals[i]);
                        t.push(uvs[i]);
                        (p.len() - 1) as u32
                    });
                    idx.push(local);
                }
                let material = material_map
                    .get(prim.material as usize)
                    .copied()
                    .unwrap_or(0);
                let label = format!("{} primitive", model.name);
                let added = b.add_mesh(MeshPart {
                    label: &label,
                    material,
                    positions: &p,
                    normals: Some(&n),
                    uvs: Some(&t),
                    indices: Some(&idx),
                    flip_winding: det < 0.0,
                });
                if result.is_ok() {
                    result = added;
                }
            }
            for l in &model.lights {
                b.add_light(transform.transform_vector3(l.direction.as_dvec3()), l.color);
            }
            for c in &model.cameras {
                b.add_camera(world * c.world_from_camera.as_dmat4(), c.projection);
            }
        }
        let name = self.name;
        finish(result.and_then(|_| b.build()), &name)
    }
}

/// [`SceneBuilder`] in one call: `models[i]` placed by `transforms[i]` (identity
/// where `transforms` is shorter).
pub fn merge(name: &str, models: &[Model], transforms: &[DMat4]) -> Model {
    let mut s = SceneBuilder::new(name);
    for (i, m) in models.iter().enumerate() {
        s = s.add(m, transforms.get(i).copied().unwrap_or(DMat4::IDENTITY));
    }
    s.build()
}

/// Linear base colour of the default scene's ground.
pub const GROUND_COLOR: [f32; 4] = [0.5, 0.48, 0.43, 1.0];
/// Linear base colour of the default scene's knot.
pub const KNOT_COLOR: [f32; 4] = [0.85, 0.32, 0.12, 1.0];
/// Linear base colour of the default scene's sphere.
pub const SPHERE_COLOR: [f32; 4] = [0.18, 0.38, 0.85, 1.0];

/// The scene rendered when no model is given: an upright (2,3) torus knot
/// (orange) and a sphere (blue) standing on a square ground plane (warm grey), so
/// curvature, self-occlusion, contact shadows, silhouettes and three materials
/// are all on show. About 14.5k triangles; deterministic; Y up; the ground at y = 0.
pub fn default_scene() -> Model {
    let ground = plane(4.0);
    let knot = torus_knot(2, 3, 1.0, 0.25, 256, 24);
    let sphere = uv_sphere(0.7, 48, 24);
    let mat = |name: &str, base_color: [f32; 4]| Material {
        name: name.to_owned(),
        base_color,
        texture: None,
    };
    // The knot's lowest surface point is y = -(radius + tube) = -1.25 at most.
    SceneBuilder::new("default_scene")
        .add_with_material(&ground, DMat4::IDENTITY, mat("ground", GROUND_COLOR))
        .add_with_material(
            &knot,
            DMat4::from_translation(DVec3::new(-0.6, 1.25, -0.3)),
            mat("knot", KNOT_COLOR),
        )
        .add_with_material(
            &sphere,
            DMat4::from_translation(DVec3::new(1.2, 0.7, 0.9)),
            mat("sphere", SPHERE_COLOR),
        )
        .build()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle's winding agrees with its corners' normals (CCW from outside).
    fn assert_winding_matches_normals(m: &Model) {
        for t in m.indices.chunks_exact(3) {
            let p: Vec<Vec3> = t
                .iter()
                .map(|&i| Vec3::from_array(m.vertices[i as usize].position))
                .collect();
            let n: Vec3 = t
                .iter()
                .map(|&i| Vec3::from_array(m.vertices[i as usize].normal))
                .sum();
            let face = (p[1] - p[0]).cross(p[2] - p[0]);
            assert!(
                face.dot(n) > 0.0,
                "{}: triangle {t:?} winds against its normals",
                m.name
            );
        }
    }

    #[test]
    fn shapes_have_expected_counts_and_consistent_winding() {
        let c = cube(2.0);
        assert_eq!((c.vertices.len(), c.triangle_count()), (24, 12));
        let s = uv_sphere(1.0, 16, 8);
        assert_eq!(s.triangle_count(), 16 * 8 * 2 - 2 * 16);
        let p = plane(3.0);
        assert_eq!(p.triangle_count(), 2);
        let k = torus_knot(2, 3, 1.0, 0.2, 64, 8);
        assert_eq!(k.triangle_count(), 64 * 8 * 2);
        for m in [&c, &s, &p, &k] {
            assert!(m.warnings.is_empty(), "{}: {:?}", m.name, m.warnings);
            assert_winding_matches_normals(m);
        }
        assert!(p.vertices.iter().all(|v| v.normal == [0.0, 1.0, 0.0]));
        assert!((c.bounds.size() - Vec3::splat(2.0)).length() < 1e-6);
    }

    #[test]
    fn bad_arguments_give_a_model_and_a_warning() {
        let s = uv_sphere(f32::NAN, 0, 1_000_000);
        assert!(s.triangle_count() > 0);
        assert_eq!(s.warnings.len(), 3, "{:?}", s.warnings);
        let c = cube(-1.0);
        assert!((c.bounds.size() - Vec3::ONE).length() < 1e-6);
    }

    #[test]
    fn default_scene_is_deterministic_with_three_materials_on_the_ground() {
        let a = default_scene();
        let b = default_scene();
        assert_eq!(a.vertices, b.vertices);
        assert_eq!(a.indices, b.indices);
        assert_eq!(a.materials.len(), 3);
        assert_eq!(a.primitives.len(), 3);
        assert!(a.warnings.is_empty(), "{:?}", a.warnings);
        // Nothing below the ground (world y = origin.y + position.y >= 0).
        let lowest = a
            .vertices
            .iter()
            .map(|v| a.origin.y + v.position[1] as f64)
            .fold(f64::MAX, f64::min);
        assert!(lowest.abs() < 1e-5, "{lowest}");
        assert_winding_matches_normals(&a);
    }

    #[test]
    fn merge_places_parts_and_mirroring_keeps_winding() {
        let c = cube(1.0);
        let m = merge(
            "two cubes",
            &[c.clone(), c],
            &[
                DMat4::from_translation(DVec3::X * 5.0),
                DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0)),
            ],
        );
        assert_eq!(m.triangle_count(), 24);
        assert_eq!(m.materials.len(), 2);
        assert!((m.bounds.size() - Vec3::new(6.0, 1.0, 1.0)).length() < 1e-5);
        assert_winding_matches_normals(&m);
    }

    #[test]
    fn merge_keeps_each_parts_textures() {
        use super::super::model::Texture;
        let mut b = ModelBuilder::new("textured", "textured");
        for k in 0..2u8 {
            let t = b.add_texture(Texture {
                name: format!("t{k}"),
                width: 1,
                height: 1,
                rgba8_srgb: vec![k, k, k, 255],
            });
            let m = b.add_material(Material {
                name: format!("m{k}"),
                base_color: [1.0; 4],
                texture: Some(t),
            });
            let p = [DVec3::ZERO, DVec3::X, DVec3::Y + DVec3::Z * k as f64];
            b.add_mesh(MeshPart {
                label: "tri",
                material: m,
                positions: &p,
                normals: None,
                uvs: None,
                indices: None,
                flip_winding: false,
            })
            .unwrap();
        }
        let part = b.build().unwrap();
        let merged = merge(
            "two",
            &[part.clone(), part],
            &[DMat4::IDENTITY, DMat4::from_translation(DVec3::X * 3.0)],
        );
        assert_eq!(merged.textures.len(), 4);
        assert_eq!(merged.materials.len(), 4);
        let used: Vec<u8> = merged
            .materials
            .iter()
            .map(|m| merged.textures[m.texture.unwrap() as usize].rgba8_srgb[0])
            .collect();
        assert_eq!(used, [0, 1, 0, 1]);
    }
}
