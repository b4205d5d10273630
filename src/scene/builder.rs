//! The one assembly step from loose mesh data to a valid [`Model`]:
//! [`ModelBuilder`].
//!
//! Loaders and procedural scenes add mesh parts with world-space `f64` positions;
//! [`ModelBuilder::build`] then validates, drops degenerate triangles, repairs
//! normals, groups triangles by material, and recentres everything on the `f64`
//! centre of the bounds. Because every constructor ends here, the invariants
//! documented on [`Model`] hold whatever the source.

use glam::{DMat4, DVec3, Mat4, Vec3};

use super::error::ModelError;
use super::model::{
    Aabb, DirectionalLight, FileCamera, FileProjection, Material, Model, Primitive, Texture, Vertex,
};
use super::normals;

/// The smallest bounding radius a model may have. Below it the `f32` bounds
/// underflow (the squared extent at radius 1e-24 is below the smallest `f32`), the
/// frame degenerates and the image comes out empty. Measured on the default scene
/// (lavapipe, 64²): radius 3e-20 renders identically to radius 3, 3e-22 within 0.1%
/// of pixels, 3e-24 is empty.
pub const MIN_RADIUS: f64 = 1e-20;

/// The largest bounding radius a model may have: above it the `f32` extent overflows
/// (measured: radius 3e18 renders identically to radius 3; scale 1e19 gives infinite
/// bounds).
pub const MAX_RADIUS: f64 = 1e18;

/// The largest coordinate a position may have, after its transforms: the largest
/// `f32`, what the GPU's vertices are. Beyond it (or NaN, which a transform that
/// overflows `f32` makes) the position is out of range: an OBJ `v 1e39 0 0` was
/// reported as degenerate triangles, a glTF node translation of 1e308 as NaN
/// positions. (Models smaller than that but over [`MAX_RADIUS`] are refused by size.)
pub const MAX_COORDINATE: f64 = f32::MAX as f64;

/// One mesh part to add: a triangle list with one material.
#[derive(Clone, Copy, Debug)]
pub struct MeshPart<'a> {
    /// Names the part in error messages ("mesh 'Body' primitive 0", "object 'Kopf'").
    pub label: &'a str,
    /// Index into the builder's materials (checked in [`ModelBuilder::build`]).
    pub material: u32,
    /// World-space positions.
    pub positions: &'a [DVec3],
    /// Per-vertex normals (world space); `None`, zero or non-finite entries are
    /// computed. Ignored (with a warning) when its length differs from `positions`.
    pub normals: Option<&'a [Vec3]>,
    /// Per-vertex uvs, (0,0) = top-left; `None` → (0,0). Ignored (with a warning)
    /// when its length differs from `positions`.
    pub uvs: Option<&'a [[f32; 2]]>,
    /// Triangle-list indices into this part's `positions`; `None` means
    /// non-indexed (0, 1, 2, …).
    pub indices: Option<&'a [u32]>,
    /// Reverse each triangle's winding (for mirroring transforms, det < 0).
    pub flip_winding: bool,
}

/// Collects mesh parts, materials, textures, lights and cameras, then assembles a
/// [`Model`]. All inputs are in world space; recentring happens in `build`.
#[derive(Debug)]
pub struct ModelBuilder {
    name: String,
    file: String,
    positions: Vec<DVec3>,
    normals: Vec<Vec3>,
    uvs: Vec<[f32; 2]>,
    /// Triangles as (material, [i0, i1, i2]) with global vertex indices.
    triangles: Vec<(u32, [u32; 3])>,
    partial_triangles: usize,
    materials: Vec<Material>,
    textures: Vec<Texture>,
    lights: Vec<(DVec3, Vec3)>,
    cameras: Vec<(DMat4, FileProjection)>,
    warnings: Vec<String>,
}

impl ModelBuilder {
    /// Starts an empty model called `name`; `file` names the source in error
    /// messages and warnings (a path, or the procedural scene's name).
    pub fn new(name: impl Into<String>, file: impl Into<String>) -> ModelBuilder {
        ModelBuilder {
            name: name.into(),
            file: file.into(),
            positions: Vec::new(),
            normals: Vec::new(),
            uvs: Vec::new(),
            triangles: Vec::new(),
            partial_triangles: 0,
            materials: Vec::new(),
            textures: Vec::new(),
            lights: Vec::new(),
            cameras: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// The source name used in messages.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// Adds a material and returns its index.
    pub fn add_material(&mut self, material: Material) -> u32 {
        self.materials.push(material);
        (self.materials.len() - 1) as u32
    }

    /// Number of materials added so far.
    pub fn material_count(&self) -> usize {
        self.materials.len()
    }

    /// Number of textures added so far.
    pub fn texture_count(&self) -> usize {
        self.textures.len()
    }

    /// Adds a texture and returns its index.
    pub fn add_texture(&mut self, texture: Texture) -> u32 {
        self.textures.push(texture);
        (self.textures.len() - 1) as u32
    }

    /// Adds a directional light: `direction` (world space, the way the light
    /// travels; normalized here, dropped with a warning if zero or non-finite) and
    /// linear `color` with the intensity folded in.
    pub fn add_light(&mut self, direction: DVec3, color: Vec3) {
        match direction.try_normalize() {
            Some(d) if color.is_finite() => self.lights.push((d, color.max(Vec3::ZERO))),
            _ => self.warn(format!(
                "a directional light with direction {direction} and colour {color} is invalid and was ignored"
            )),
        }
    }

    /// Adds a camera placed by `world_from_camera` (world space, looking along its
    /// local -Z). Dropped with a warning when the transform is not finite.
    pub fn add_camera(&mut self, world_from_camera: DMat4, projection: FileProjection) {
        if world_from_camera.is_finite() {
            self.cameras.push((world_from_camera, projection));
        } else {
            self.warn("a camera with a non-finite transform was ignored".to_owned());
        }
    }

    /// The warnings recorded so far.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Records a problem that does not stop loading, in [`Model::warnings`]; the caller
    /// shows them (the command line prints each once). Only a debug log here, so they
    /// are not printed twice.
    pub fn warn(&mut self, message: String) {
        log::debug!("{}: {}", self.file, message);
        self.warnings.push(message);
    }

    /// Adds one triangle-list part.
    ///
    /// Errors when a position is not finite or beyond [`MAX_COORDINATE`], an index is out of range for the
    /// part, or the model would exceed `u32` indices. A non-indexed part whose
    /// vertex count is not a multiple of 3, or an index list whose length is not,
    /// loses the trailing partial triangle (counted with the degenerate ones).
    pub fn add_mesh(&mut self, part: MeshPart<'_>) -> Result<(), ModelError> {
        let n = part.positions.len();
        if let Some((vertex, p)) = part
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.is_finite() || p.abs().max_element() > MAX_COORDINATE)
        {
            return Err(ModelError::PositionOutOfRange {
                file: self.file.clone(),
                part: part.label.to_owned(),
                vertex,
                value: format!("({:?}, {:?}, {:?})", p.x, p.y, p.z),
                max: MAX_COORDINATE,
            });
        }
        let base = self.positions.len();
        if base + n > u32::MAX as usize {
            return Err(ModelError::TooLarge {
                file: self.file.clone(),
                count: base + n,
                limit: u32::MAX as u64,
            });
        }
        let out_of_range = part
            .indices
            .and_then(|ix| ix.iter().find(|&&i| i as usize >= n));
        if let Some(&bad) = out_of_range {
            return Err(ModelError::IndexOutOfRange {
                file: self.file.clone(),
                part: part.label.to_owned(),
                index: bad as u64,
                vertex_count: n,
            });
        }

        self.positions.extend_from_slice(part.positions);
        match part.normals {
            Some(ns) if ns.len() == n => self.normals.extend_from_slice(ns),
            Some(ns) => {
                self.warn(format!(
                    "{}: {} normals for {} vertices; normals computed instead",
                    part.label,
                    ns.len(),
                    n
                ));
                self.normals.resize(base + n, Vec3::ZERO);
            }
            None => self.normals.resize(base + n, Vec3::ZERO),
        }
        match part.uvs {
            Some(uv) if uv.len() == n => self.uvs.extend_from_slice(uv),
            Some(uv) => {
                self.warn(format!(
                    "{}: {} texture coordinates for {} vertices; uvs set to (0,0)",
                    part.label,
                    uv.len(),
                    n
                ));
                self.uvs.resize(base + n, [0.0, 0.0]);
            }
            None => self.uvs.resize(base + n, [0.0, 0.0]),
        }

        let base = base as u32;
        let mut push = |t: [u32; 3]| {
            let t = if part.flip_winding {
                [t[0], t[2], t[1]]
            } else {
                t
            };
            self.triangles
                .push((part.material, [base + t[0], base + t[1], base + t[2]]));
        };
        match part.indices {
            Some(indices) => {
                let chunks = indices.chunks_exact(3);
                if !chunks.remainder().is_empty() {
                    self.partial_triangles += 1;
                }
                for t in chunks {
                    push([t[0], t[1], t[2]]);
                }
            }
            None => {
                for t in 0..(n / 3) as u32 {
                    push([3 * t, 3 * t + 1, 3 * t + 2]);
                }
                if !n.is_multiple_of(3) {
                    self.partial_triangles += 1;
                }
            }
        }
        Ok(())
    }

    /// Assembles the [`Model`], establishing its invariants (see [`Model`]).
    ///
    /// Errors only when no drawable triangle is left. Recoverable repairs are
    /// reported in `Model::warnings`: dropped degenerate triangles (one warning
    /// with the count), replaced invalid normals (when the file had some), non-finite
    /// uvs set to 0, materials or textures out of range.
    pub fn build(self) -> Result<Model, ModelError> {
        self.build_with_order().map(|(model, _)| model)
    }

    /// [`ModelBuilder::build`], with where each vertex came from: vertex `i` of the
    /// model is vertex `order[i]` as it was added (the loader renumbers what it keeps
    /// per vertex, such as a skinned mesh's joints, the same way).
    pub(crate) fn build_with_order(mut self) -> Result<(Model, Vec<u32>), ModelError> {
        self.repair_material_refs();
        self.repair_materials();
        let triangles = self.drop_degenerate_triangles()?;
        let (mut indices, primitives) = self.group_by_material(&triangles)?;
        let order = self.drop_unused_vertices(&mut indices);
        let vertex_normals = self.repair_normals(&indices);
        self.repair_uvs();
        let model = self.recentred(indices, primitives, vertex_normals)?;
        Ok((model, order))
    }

    /// Makes every triangle's material valid: a model without materials gets the
    /// default grey one, and triangles referring past the materials use it (added
    /// then, if need be), with a warning counting them.
    fn repair_material_refs(&mut self) {
        let mut default_material: Option<u32> = None;
        if self.materials.is_empty() {
            default_material = Some(self.add_material(Material::default_grey()));
        }
        let material_count = self.materials.len() as u32;
        let mut bad_material_refs = 0usize;
        for (m, _) in self.triangles.iter_mut() {
            if *m >= material_count {
                bad_material_refs += 1;
                *m = u32::MAX; // patched below
            }
        }
        if bad_material_refs > 0 {
            let d = match default_material {
                Some(d) => d,
                None => {
                    let d = self.materials.len() as u32;
                    self.materials.push(Material::default_grey());
                    d
                }
            };
            for (m, _) in self.triangles.iter_mut() {
                if *m == u32::MAX {
                    *m = d;
                }
            }
            self.warn(format!(
                "{bad_material_refs} triangles referred to a missing material and use the default one"
            ));
        }
    }

    /// Drops texture references past the textures (with a warning naming each such
    /// material, drawn untextured) and sets non-finite colour components to 1.
    fn repair_materials(&mut self) {
        let texture_count = self.textures.len() as u32;
        let mut bad_textures = Vec::new();
        for m in self.materials.iter_mut() {
            if m.texture.is_some_and(|t| t >= texture_count) {
                m.texture = None;
                bad_textures.push(m.name.clone());
            }
            for c in m.base_color.iter_mut() {
                if !c.is_finite() {
                    *c = 1.0;
                }
            }
        }
        for name in bad_textures {
            self.warn(format!(
                "material '{name}' referred to a missing texture; drawn untextured"
            ));
        }
    }

    /// The triangles that have an area, with one warning counting the others (and the
    /// partial triangles `add_mesh` left out); an error when none is left.
    fn drop_degenerate_triangles(&mut self) -> Result<Vec<(u32, [u32; 3])>, ModelError> {
        let mut dropped = self.partial_triangles;
        let mut kept_triangles = Vec::with_capacity(self.triangles.len());
        for (m, t) in std::mem::take(&mut self.triangles) {
            if normals::is_degenerate_triangle(&self.positions, t) {
                dropped += 1;
            } else {
                kept_triangles.push((m, t));
            }
        }
        if dropped > 0 {
            self.warn(format!("dropped {dropped} degenerate triangles"));
        }
        if kept_triangles.is_empty() {
            let detail = if dropped > 0 {
                format!("; all {dropped} triangles were degenerate (zero area or repeated corners)")
            } else {
                String::new()
            };
            return Err(ModelError::NoTriangles {
                file: self.file.clone(),
                detail,
            });
        }
        Ok(kept_triangles)
    }

    /// The index buffer and its draw ranges: triangles grouped by material, in order
    /// of first use (stable within a material); an error past `u32` indices.
    fn group_by_material(
        &self,
        triangles: &[(u32, [u32; 3])],
    ) -> Result<(Vec<u32>, Vec<Primitive>), ModelError> {
        let mut bucket_of: std::collections::HashMap<u32, usize> = Default::default();
        let mut buckets: Vec<(u32, Vec<u32>)> = Vec::new();
        for (m, t) in triangles {
            let b = *bucket_of.entry(*m).or_insert_with(|| {
                buckets.push((*m, Vec::new()));
                buckets.len() - 1
            });
            buckets[b].1.extend_from_slice(t);
        }
        let total: usize = buckets.iter().map(|(_, b)| b.len()).sum();
        if total > u32::MAX as usize {
            return Err(ModelError::TooLarge {
                file: self.file.clone(),
                count: total,
                limit: u32::MAX as u64,
            });
        }
        let mut indices: Vec<u32> = Vec::with_capacity(total);
        let mut primitives = Vec::with_capacity(buckets.len());
        for (m, b) in buckets {
            primitives.push(Primitive {
                first_index: indices.len() as u32,
                index_count: b.len() as u32,
                material: m,
            });
            indices.extend_from_slice(&b);
        }
        Ok((indices, primitives))
    }

    /// Drops the vertices no kept triangle uses (left by degenerate triangles, skipped
    /// corners or pole vertices of generated meshes), renumbering `indices` in order
    /// of first use; for each vertex kept, the index it had.
    fn drop_unused_vertices(&mut self, indices: &mut [u32]) -> Vec<u32> {
        let mut new_index = vec![u32::MAX; self.positions.len()];
        let mut next = 0u32;
        for i in indices.iter_mut() {
            let slot = &mut new_index[*i as usize];
            if *slot == u32::MAX {
                *slot = next;
                next += 1;
            }
            *i = *slot;
        }
        let mut order = vec![0usize; next as usize];
        for (old, &new) in new_index.iter().enumerate() {
            if new != u32::MAX {
                order[new as usize] = old;
            }
        }
        self.positions = order.iter().map(|&o| self.positions[o]).collect();
        self.normals = order.iter().map(|&o| self.normals[o]).collect();
        self.uvs = order.iter().map(|&o| self.uvs[o]).collect();
        order.into_iter().map(|o| o as u32).collect()
    }

    /// The vertex normals, missing or invalid ones computed from the triangles: a
    /// warning when the file had usable normals (so some were wrong), a log line when
    /// it had none.
    fn repair_normals(&mut self, indices: &[u32]) -> Vec<Vec3> {
        let had_some_normals = self.normals.iter().any(|&n| normals::is_usable_normal(n));
        let mut vertex_normals = std::mem::take(&mut self.normals);
        let replaced = normals::repair_normals(&self.positions, indices, &mut vertex_normals);
        if had_some_normals && replaced > 0 {
            self.warn(format!(
                "{replaced} missing or invalid normals were replaced by computed ones"
            ));
        } else if replaced > 0 {
            log::info!("{}: computed normals for {replaced} vertices", self.file);
        }
        vertex_normals
    }

    /// Sets non-finite uvs to (0,0), with a warning counting them.
    fn repair_uvs(&mut self) {
        let mut bad_uvs = 0usize;
        for uv in self.uvs.iter_mut() {
            if !(uv[0].is_finite() && uv[1].is_finite()) {
                *uv = [0.0, 0.0];
                bad_uvs += 1;
            }
        }
        if bad_uvs > 0 {
            self.warn(format!(
                "{bad_uvs} non-finite texture coordinates set to (0,0)"
            ));
        }
    }

    /// The `f64` centre of the used vertices' bounds, which the model is recentred
    /// on; an error when their radius is outside [`MIN_RADIUS`]..=[`MAX_RADIUS`].
    fn centre(&self, indices: &[u32]) -> Result<DVec3, ModelError> {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for &i in indices {
            let p = self.positions[i as usize];
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let radius = (hi - lo).length() * 0.5;
        if !(MIN_RADIUS..=MAX_RADIUS).contains(&radius) {
            return Err(ModelError::Scale {
                file: self.file.clone(),
                radius,
                what: if radius < MIN_RADIUS {
                    "too small"
                } else {
                    "too large"
                },
                unit: "units",
                min: MIN_RADIUS,
                max: MAX_RADIUS,
            });
        }
        Ok((lo + hi) * 0.5)
    }

    /// The model, recentred on the `f64` centre of its bounds ([`Self::centre`]):
    /// `f32` vertices relative to it, their bounds, and the file's lights and cameras.
    fn recentred(
        self,
        indices: Vec<u32>,
        primitives: Vec<Primitive>,
        vertex_normals: Vec<Vec3>,
    ) -> Result<Model, ModelError> {
        let origin = self.centre(&indices)?;
        let vertices: Vec<Vertex> = self
            .positions
            .iter()
            .zip(&vertex_normals)
            .zip(&self.uvs)
            .map(|((&p, &n), &uv)| Vertex {
                position: (p - origin).as_vec3().to_array(),
                normal: n.to_array(),
                uv,
            })
            .collect();
        let bounds = Aabb::from_points(indices.iter().map(|&i| {
            let p = vertices[i as usize].position;
            Vec3::from_array(p)
        }))
        .unwrap_or(Aabb {
            min: Vec3::ZERO,
            max: Vec3::ZERO,
        });
        let recentre = DMat4::from_translation(-origin);
        let lights = self
            .lights
            .iter()
            .map(|&(d, color)| DirectionalLight {
                direction: d.as_vec3().normalize_or(Vec3::NEG_Y),
                color,
            })
            .collect();
        let cameras = self
            .cameras
            .iter()
            .map(|&(m, projection)| FileCamera {
                world_from_camera: mat4_from_dmat4(recentre * m),
                projection,
            })
            .collect();

        Ok(Model {
            name: self.name,
            vertices,
            indices,
            primitives,
            materials: self.materials,
            textures: self.textures,
            bounds,
            origin,
            lights,
            cameras,
            warnings: self.warnings,
            motion: None,
            moving_extent: None,
        })
    }
}

/// `f64` → `f32` matrix, element by element.
pub(crate) fn mat4_from_dmat4(m: DMat4) -> Mat4 {
    m.as_mat4()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part<'a>(p: &'a [DVec3], idx: Option<&'a [u32]>) -> MeshPart<'a> {
        MeshPart {
            label: "test part",
            material: 0,
            positions: p,
            normals: None,
            uvs: None,
            indices: idx,
            flip_winding: false,
        }
    }

    #[test]
    fn degenerate_triangles_are_dropped_counted_and_leave_no_nan() {
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0), // collinear with 0 and 1
            DVec3::new(7.0, 7.0, 7.0), // only used by degenerate triangles
        ];
        let idx = [0, 1, 2, 0, 0, 1, 0, 1, 3, 4, 4, 4, 2, 2, 1];
        let mut b = ModelBuilder::new("t", "test.obj");
        b.add_mesh(part(&p, Some(&idx))).unwrap();
        let m = b.build().unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert!(
            m.warnings
                .iter()
                .any(|w| w == "dropped 4 degenerate triangles"),
            "{:?}",
            m.warnings
        );
        for v in &m.vertices {
            let n = Vec3::from_array(v.normal);
            assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-5, "{n}");
            assert!(Vec3::from_array(v.position).is_finite());
        }
        // Vertices only used by dropped triangles are removed.
        assert_eq!(m.vertices.len(), 3);
        assert!(Vec3::from_array(m.vertices[0].normal).abs_diff_eq(Vec3::Z, 1e-6));
    }

    #[test]
    fn only_degenerate_triangles_is_an_error_naming_the_file() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::X * 2.0];
        let mut b = ModelBuilder::new("t", "flat.obj");
        b.add_mesh(part(&p, None)).unwrap();
        let e = b.build().unwrap_err().to_string();
        assert!(e.contains("flat.obj") && e.contains("no triangles"), "{e}");
    }

    #[test]
    fn out_of_range_index_and_nan_position_are_errors() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let mut b = ModelBuilder::new("t", "bad.gltf");
        let e = b
            .add_mesh(part(&p, Some(&[0, 1, 3])))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.gltf") && e.contains("index 3"), "{e}");
        let q = [DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 0.0), DVec3::Y];
        let e = b.add_mesh(part(&q, None)).unwrap_err().to_string();
        assert!(e.contains("bad.gltf") && e.contains("out of range"), "{e}");
    }

    #[test]
    fn far_model_is_recentred_with_f32_precision_kept() {
        let o = DVec3::new(1e5, -2e5, 3e5);
        let p: Vec<DVec3> = [DVec3::ZERO, DVec3::X * 1e-3, DVec3::Y * 1e-3]
            .iter()
            .map(|&v| v + o)
            .collect();
        let mut b = ModelBuilder::new("t", "far");
        b.add_mesh(part(&p, None)).unwrap();
        b.add_camera(
            DMat4::from_translation(o + DVec3::Z),
            FileProjection::Orthographic {
                xmag: 1.0,
                ymag: 1.0,
                znear: 0.1,
                zfar: 10.0,
            },
        );
        let m = b.build().unwrap();
        assert!((m.origin - (o + DVec3::new(5e-4, 5e-4, 0.0))).length() < 1e-9);
        assert!(m.bounds.center().length() < 1e-9);
        // The 1e-3 triangle is resolved to ~1e-10, impossible in f32 at 1e5.
        let e = Vec3::from_array(m.vertices[1].position) - Vec3::from_array(m.vertices[0].position);
        assert!((e - Vec3::X * 1e-3).length() < 1e-9, "{e}");
        let cam = m.cameras[0].world_from_camera.w_axis.truncate();
        assert!(
            (cam - Vec3::new(-5e-4, -5e-4, 1.0)).length() < 1e-6,
            "{cam}"
        );
    }

    #[test]
    fn triangles_are_grouped_into_one_primitive_per_material() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let mut b = ModelBuilder::new("t", "t");
        b.add_material(Material::default_grey());
        b.add_material(Material::default_grey());
        for m in [1, 0, 1] {
            b.add_mesh(MeshPart {
                material: m,
                ..part(&p, None)
            })
            .unwrap();
        }
        let m = b.build().unwrap();
        assert_eq!(m.primitives.len(), 2);
        assert_eq!(m.primitives[0].material, 1);
        assert_eq!(m.primitives[0].index_count, 6);
        assert_eq!(m.primitives[1].first_index, 6);
    }
}

#[cfg(test)]
mod scale_tests {
    use super::*;

    fn triangle_of_radius(r: f64) -> Result<Model, ModelError> {
        let p = [DVec3::ZERO, DVec3::X * r, DVec3::Y * r];
        let mut b = ModelBuilder::new("t", "scaled.obj");
        b.add_mesh(MeshPart {
            label: "t",
            material: 0,
            positions: &p,
            normals: None,
            uvs: None,
            indices: None,
            flip_winding: false,
        })?;
        b.build()
    }

    #[test]
    fn models_too_small_or_too_large_to_frame_are_errors_naming_the_file() {
        for (r, what) in [
            (1e-25, "too small"),
            (1e-40, "too small"),
            (1e20, "too large"),
            (1e30, "too large"),
        ] {
            let e = triangle_of_radius(r).unwrap_err().to_string();
            assert!(
                e.contains("scaled.obj") && e.contains(what) && e.contains("rescale"),
                "radius {r:e}: {e}"
            );
        }
        // The limits themselves load (the radius of this triangle is r/√2).
        triangle_of_radius(MIN_RADIUS * 2.0).expect("smallest");
        triangle_of_radius(MAX_RADIUS).expect("largest");
    }
}
