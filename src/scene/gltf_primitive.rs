//! One glTF triangle primitive read as the file has it, in its mesh's space, for
//! [`super::gltf_loader`]: positions (which it cannot do without), normals and uvs
//! (which it can: an unreadable one is a warning), and indices; once
//! [`super::motion`] has placed it, flat normals are made where the file has none
//! ([`with_flat_normals_if_missing`]). Kept apart from `gltf_loader.rs`, which walks the document
//! and its node tree. Whatever the `gltf` crate's reader would panic on or misread
//! (short strides, zero-count accessors) is refused or skipped before it is read;
//! integer (quantized) attributes were widened to float before (`gltf_decode`).

use glam::{DVec3, Vec3};

use super::builder::ModelBuilder;
use super::error::ModelError;
use super::gltf_loader::gltf_error;
use super::normals;

/// `uv` moved by `KHR_texture_transform`: scale, then rotate, then offset (the
/// extension's `T * R * S`).
fn transform_uv(uv: [f32; 2], offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> [f32; 2] {
    let (sin, cos) = rotation.sin_cos();
    let (u, v) = (uv[0] * scale[0], uv[1] * scale[1]);
    [
        cos * u + sin * v + offset[0],
        -sin * u + cos * v + offset[1],
    ]
}

/// A vertex attribute a primitive can do without (normals, uvs), for the warning that
/// names it when its data cannot be read whole, and what is used instead.
struct OptionalAttribute<'a> {
    label: &'a str,
    name: &'a str,
    instead: &'a str,
}

impl OptionalAttribute<'_> {
    /// `read` when it has one value per vertex; otherwise a warning (an accessor whose
    /// data lies outside its buffer, or whose count is not the vertex count, would be
    /// silently replaced or read short) and `None`.
    fn whole<T>(
        &self,
        b: &mut ModelBuilder,
        read: Option<Vec<T>>,
        vertices: usize,
    ) -> Option<Vec<T>> {
        let problem = match &read {
            None => {
                "its data cannot be read (empty, no buffer view, or outside its buffer)".to_owned()
            }
            Some(values) if values.len() != vertices => {
                format!("it has {} values for {vertices} vertices", values.len())
            }
            Some(_) => return read,
        };
        b.warn(format!(
            "{}: {} is not used: {problem}; {}",
            self.label, self.name, self.instead
        ));
        None
    }
}

/// An accessor is safe to hand to the crate's reader when it has elements (a
/// zero count would underflow its end computation) and, if sparse, a non-empty
/// substitution list.
pub(super) fn accessor_readable(acc: &gltf::Accessor<'_>) -> bool {
    acc.count() > 0 && acc.sparse().is_none_or(|s| s.count() > 0)
}

/// One triangle primitive's vertex data as the file has it, in its mesh's own space:
/// what [`super::motion`] places (by the node, or by the skin's joints) and keeps to pose.
pub(super) struct LocalGeometry {
    pub(super) positions: Vec<Vec3>,
    /// `None` without NORMAL (or with one that cannot be read): flat normals are made
    /// once the primitive is placed.
    pub(super) normals: Option<Vec<Vec3>>,
    pub(super) uvs: Option<Vec<[f32; 2]>>,
    pub(super) indices: Option<Vec<u32>>,
}

/// One triangle primitive's vertex data in world space, ready for the builder.
pub(super) struct PrimitiveGeometry {
    pub(super) positions: Vec<DVec3>,
    pub(super) normals: Option<Vec<Vec3>>,
    pub(super) uvs: Option<Vec<[f32; 2]>>,
    pub(super) indices: Option<Vec<u32>>,
    /// When flat normals split the vertices: for each vertex, the placed vertex it
    /// copies (so whatever else is kept per vertex can be split the same way).
    pub(super) source: Option<Vec<u32>>,
}

/// One triangle primitive being read: the primitive, the buffers its accessors
/// point into, and the names its warnings and errors give.
pub(super) struct PrimitiveSource<'p, 'd> {
    pub(super) prim: &'p gltf::Primitive<'d>,
    pub(super) buffers: &'p [gltf::buffer::Data],
    pub(super) label: &'p str,
    pub(super) file: &'p str,
}

impl<'p> PrimitiveSource<'p, '_> {
    /// Reads the primitive's vertices in its mesh's space: its positions (which it
    /// cannot do without), normals and uvs (which it can), and its indices; `Ok(None)`
    /// when it is skipped, with a warning. What the crate's reader would panic on or
    /// misread is refused before it is read.
    pub(super) fn read(&self, b: &mut ModelBuilder) -> Result<Option<LocalGeometry>, ModelError> {
        let Some(pos_acc) = self.position_accessor(b) else {
            return Ok(None);
        };
        self.check_vertex_layout(&pos_acc)?;
        let positions = self.read_positions(&pos_acc)?;
        let normals = self.read_normals(b, positions.len());
        let uvs = self.read_uvs(b, positions.len());
        if self.has_empty_indices(b) {
            return Ok(None);
        }
        let indices = self.read_indices()?;
        Ok(Some(LocalGeometry {
            positions,
            normals,
            uvs,
            indices,
        }))
    }

    /// The crate's reader of this primitive's accessors, looking buffers up by index.
    fn reader(
        &self,
    ) -> gltf::mesh::Reader<'p, 'p, impl Clone + Fn(gltf::Buffer<'p>) -> Option<&'p [u8]>> {
        let buffers = self.buffers;
        self.prim
            .reader(move |buf| buffers.get(buf.index()).map(|d| d.0.as_slice()))
    }

    /// The POSITION accessor, or `None` (with a warning) when there is none or it is
    /// empty.
    fn position_accessor(&self, b: &mut ModelBuilder) -> Option<gltf::Accessor<'p>> {
        let label = self.label;
        let Some(pos_acc) = self.prim.get(&gltf::Semantic::Positions) else {
            b.warn(format!("{label} has no POSITION attribute and was skipped"));
            return None;
        };
        if !accessor_readable(&pos_acc) {
            b.warn(format!(
                "{label} has an empty POSITION accessor and was skipped"
            ));
            return None;
        }
        Some(pos_acc)
    }

    /// Refuses accessors the crate's reader would misread or panic on: a buffer view
    /// whose stride is shorter than one element (it would read overlapping elements:
    /// a debug assertion in it), and positions or normals that are not VEC3 (integer
    /// ones arrive dequantised to float: `gltf_decode`).
    fn check_vertex_layout(&self, pos_acc: &gltf::Accessor<'_>) -> Result<(), ModelError> {
        let (prim, label, file) = (self.prim, self.label, self.file);
        let short_stride = prim
            .attributes()
            .map(|(_, a)| a)
            .chain(prim.indices())
            .find(|a| {
                a.view()
                    .and_then(|v| v.stride())
                    .is_some_and(|stride| stride < a.size())
            });
        if let Some(acc) = short_stride {
            return Err(gltf_error(
                file,
                format!(
                    "{label}: accessor {} has {}-byte elements but its buffer view's byteStride is {}",
                    acc.index(),
                    acc.size(),
                    acc.view().and_then(|v| v.stride()).unwrap_or(0)
                ),
            ));
        }
        for (semantic, acc) in [
            ("POSITION", Some(pos_acc.clone())),
            ("NORMAL", prim.get(&gltf::Semantic::Normals)),
        ] {
            if let Some(acc) = acc.filter(|a| a.dimensions() != gltf::accessor::Dimensions::Vec3) {
                return Err(gltf_error(
                    file,
                    format!(
                        "{label}: {semantic} is a {:?} accessor; glTF requires VEC3",
                        acc.dimensions()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The positions as the file has them; an error when they cannot be read whole.
    fn read_positions(&self, pos_acc: &gltf::Accessor<'_>) -> Result<Vec<Vec3>, ModelError> {
        let (label, file) = (self.label, self.file);
        let Some(positions) = self.reader().read_positions() else {
            return Err(gltf_error(
                file,
                format!(
                    "{label}: the POSITION data cannot be read (no buffer view, or it lies outside its buffer)"
                ),
            ));
        };
        let positions: Vec<Vec3> = positions.map(Vec3::from_array).collect();
        if positions.len() != pos_acc.count() {
            return Err(gltf_error(
                file,
                format!(
                    "{label}: POSITION has {} of its {} elements",
                    positions.len(),
                    pos_acc.count()
                ),
            ));
        }
        Ok(positions)
    }

    /// The normals as the file has them; `None` without them, or (with a warning)
    /// when they cannot be read whole: then flat normals are made.
    fn read_normals(&self, b: &mut ModelBuilder, vertices: usize) -> Option<Vec<Vec3>> {
        let acc = self.prim.get(&gltf::Semantic::Normals)?;
        let read = accessor_readable(&acc)
            .then(|| self.reader().read_normals())
            .flatten()
            .map(|it| it.map(Vec3::from_array).collect());
        let attribute = OptionalAttribute {
            label: self.label,
            name: "NORMAL",
            instead: "flat normals are computed instead",
        };
        attribute.whole(b, read, vertices)
    }

    /// The uvs of the set the base colour texture reads, moved by its
    /// `KHR_texture_transform`; `None` (uvs (0,0)) without them, or with a warning
    /// when they are of a kind the crate cannot read or cannot be read whole.
    fn read_uvs(&self, b: &mut ModelBuilder, vertices: usize) -> Option<Vec<[f32; 2]>> {
        let label = self.label;
        let material = self.prim.material();
        let base_texture = material.pbr_metallic_roughness().base_color_texture();
        let uv_transform = base_texture
            .as_ref()
            .and_then(|info| info.texture_transform());
        let uv_set = uv_transform
            .as_ref()
            .and_then(|t| t.tex_coord())
            .or_else(|| base_texture.as_ref().map(|info| info.tex_coord()))
            .unwrap_or(0);
        match self.prim.get(&gltf::Semantic::TexCoords(uv_set)) {
            // Integer uvs (KHR_mesh_quantization) arrive as float: `gltf_decode`.
            Some(acc) if acc.dimensions() != gltf::accessor::Dimensions::Vec2 => {
                b.warn(format!(
                    "{label}: TEXCOORD_{uv_set} is a {:?} accessor, not VEC2; uvs set to (0,0)",
                    acc.dimensions()
                ));
                None
            }
            Some(acc) => {
                let read = accessor_readable(&acc)
                    .then(|| self.reader().read_tex_coords(uv_set))
                    .flatten()
                    .map(|t| match &uv_transform {
                        Some(tt) => t
                            .into_f32()
                            .map(|uv| transform_uv(uv, tt.offset(), tt.rotation(), tt.scale()))
                            .collect(),
                        None => t.into_f32().collect(),
                    });
                let name = format!("TEXCOORD_{uv_set}");
                let attribute = OptionalAttribute {
                    label,
                    name: &name,
                    instead: "uvs set to (0,0)",
                };
                attribute.whole(b, read, vertices)
            }
            _ => {
                if material
                    .pbr_metallic_roughness()
                    .base_color_texture()
                    .is_some()
                {
                    b.warn(format!(
                        "{label} has no TEXCOORD_{uv_set} for its base colour texture; uvs set to (0,0)"
                    ));
                }
                None
            }
        }
    }

    /// Whether the primitive has an index accessor with nothing in it (warned: the
    /// primitive is skipped).
    fn has_empty_indices(&self, b: &mut ModelBuilder) -> bool {
        let empty = self
            .prim
            .indices()
            .is_some_and(|acc| !accessor_readable(&acc));
        if empty {
            b.warn(format!(
                "{} has an empty index accessor and was skipped",
                self.label
            ));
        }
        empty
    }

    /// The index list, `None` for a non-indexed primitive; an error when its type
    /// is not an unsigned integer or its data cannot be read.
    fn read_indices(&self) -> Result<Option<Vec<u32>>, ModelError> {
        let (label, file) = (self.label, self.file);
        let Some(acc) = self.prim.indices() else {
            return Ok(None);
        };
        // glTF indices are unsigned; the crate's reader would reach an
        // `unreachable!` on any other component type.
        use gltf::accessor::DataType;
        if !matches!(
            acc.data_type(),
            DataType::U8 | DataType::U16 | DataType::U32
        ) {
            return Err(gltf_error(
                file,
                format!(
                    "{label}: the indices use component type {:?}; glTF indices are unsigned bytes, shorts or ints",
                    acc.data_type()
                ),
            ));
        }
        match self.reader().read_indices() {
            Some(it) => Ok(Some(it.into_u32().collect())),
            None => Err(gltf_error(
                file,
                format!(
                    "{label}: the index data cannot be read (no buffer view, or it lies outside its buffer)"
                ),
            )),
        }
    }
}

/// Without NORMAL the spec asks for flat normals: unweld every face (`share_equal`:
/// see [`normals::flat_normals`]). (With an index out of range, leave the part as it
/// is: the builder reports it.)
pub(super) fn with_flat_normals_if_missing(
    part: PrimitiveGeometry,
    mirrored: bool,
    share_equal: bool,
) -> PrimitiveGeometry {
    if part.normals.is_some() {
        return part;
    }
    let PrimitiveGeometry {
        positions,
        uvs,
        indices,
        ..
    } = part;
    let all: Vec<u32> = match indices {
        Some(i) => i,
        None => (0..positions.len() as u32).collect(),
    };
    if all.iter().any(|&i| i as usize >= positions.len()) {
        return PrimitiveGeometry {
            positions,
            normals: None,
            uvs,
            indices: Some(all),
            source: None,
        };
    }
    let split = normals::flat_normals(&positions, &all, mirrored, share_equal);
    let uvs = match uvs {
        Some(uv) if uv.len() == positions.len() => Some(split.gather(&uv)),
        other => other,
    };
    PrimitiveGeometry {
        positions: split.gather(&positions),
        normals: Some(split.normals),
        uvs,
        indices: Some(split.indices),
        source: Some(split.source),
    }
}
