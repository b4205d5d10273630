//! Camera framing: from a model's bounds and the user's [`CameraSetup`] to view
//! and projection matrices ([`frame`]).
//!
//! Pure `glam`, wgpu conventions: right-handed world and view space (the camera
//! looks along -Z, +Y up), clip depth in [0, 1] (`Mat4::perspective_rh` /
//! `Mat4::orthographic_rh`). The framing is scale- and offset-invariant, in either
//! of two [`Framing`]s: `fit` makes the projection of the model's vertices in this
//! view span [`FRAME_FILL`] of the image (tight, so a long, flat or T-posed model is
//! not a speck: the default for stills), `sphere` makes the bounding sphere (centre and
//! half-diagonal) span it, which does not change as the model turns (turntables).
//! Near/far hug the model where [`CameraSetup::translate`] puts it, so a model of
//! radius 1e-3 or 1e4 renders identically, moving it toward or away from the camera
//! never clips it, and depth precision is spent on the model only.

use std::fmt;
use std::str::FromStr;

use glam::{EulerRot, Mat4, Vec3, Vec4Swizzles};

use super::error::ModelError;
use super::model::{Aabb, FileCamera, FileProjection, Model};

/// Fraction of the image's half-extent (on its shorter axis) that the bounding
/// sphere's silhouette spans.
pub const FRAME_FILL: f32 = 0.9;

/// Extra depth range around the bounding sphere, relative to its radius, so the
/// nearest and farthest points never touch the clip planes.
pub const DEPTH_MARGIN: f32 = 0.01;

/// Smallest near/far ratio used when a camera is inside (or very close to) the
/// bounding sphere: near = far × this.
pub const MIN_NEAR_FAR_RATIO: f32 = 1e-5;

/// What the default cameras fit into [`FRAME_FILL`] of the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Framing {
    /// The projected model in this view: its vertices, turned by
    /// [`CameraSetup::rotate_deg`], span [`FRAME_FILL`] of the image on the axis that
    /// limits (orthographic views centre on them too). The bounding sphere of a long
    /// or spread-out model is loose (the Fox covered half the area other viewers give
    /// it), and so is its box (a T-posed robot, seen from the isometric direction,
    /// covered 0.49× the area three.js gives it), so stills fit the vertices.
    #[default]
    Fit,
    /// The bounding sphere: the same size whatever the rotation, so a turntable does
    /// not pump in and out.
    Sphere,
}

impl Framing {
    /// All framings, in the order they are listed to users.
    pub const ALL: [Framing; 2] = [Framing::Fit, Framing::Sphere];

    /// The parameter name: "fit" or "sphere".
    pub fn name(self) -> &'static str {
        match self {
            Framing::Fit => "fit",
            Framing::Sphere => "sphere",
        }
    }
}

impl fmt::Display for Framing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Framing {
    type Err = ModelError;

    /// Parses "fit" or "sphere" (case-insensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "fit" => Ok(Framing::Fit),
            "sphere" => Ok(Framing::Sphere),
            _ => Err(ModelError::InvalidCamera(format!(
                "unknown framing '{s}'; expected fit or sphere"
            ))),
        }
    }
}

/// How the camera is placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CameraMode {
    /// Orthographic, looking from the direction (1,1,1) toward the model: the
    /// classic isometric view (35.264° elevation, 45° azimuth). The paper's viewer.
    #[default]
    Isometric,
    /// Orthographic front view, looking along -Z.
    Orthographic,
    /// Perspective from the isometric direction, at the distance where the
    /// bounding sphere fills [`FRAME_FILL`] of the image.
    Perspective,
    /// The file's first camera.
    File,
}

impl CameraMode {
    /// All modes, in the order they are listed to users.
    pub const ALL: [CameraMode; 4] = [
        CameraMode::Isometric,
        CameraMode::Orthographic,
        CameraMode::Perspective,
        CameraMode::File,
    ];

    /// The command-line name: "iso", "ortho", "perspective" or "file".
    pub fn name(self) -> &'static str {
        match self {
            CameraMode::Isometric => "iso",
            CameraMode::Orthographic => "ortho",
            CameraMode::Perspective => "perspective",
            CameraMode::File => "file",
        }
    }
}

impl fmt::Display for CameraMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CameraMode {
    type Err = ModelError;

    /// Parses "iso", "ortho", "perspective" or "file" (case-insensitive; the long
    /// forms "isometric", "orthographic" and "persp" are accepted too).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "iso" | "isometric" => Ok(CameraMode::Isometric),
            "ortho" | "orthographic" | "front" => Ok(CameraMode::Orthographic),
            "perspective" | "persp" => Ok(CameraMode::Perspective),
            "file" => Ok(CameraMode::File),
            _ => Err(ModelError::InvalidCamera(format!(
                "unknown camera mode '{s}'; expected iso, ortho, perspective or file"
            ))),
        }
    }
}

/// What the user asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSetup {
    /// Camera placement.
    pub mode: CameraMode,
    /// Rotation of the *model* about its bounds centre, in degrees, as Euler
    /// angles X, Y, Z: `Mat4::from_euler(EulerRot::XYZ, x, y, z)`, i.e. the matrix
    /// `Rx · Ry · Rz` (intrinsic X, then Y, then Z; equivalently, a point is
    /// rotated about world Z first, then Y, then X).
    pub rotate_deg: Vec3,
    /// Vertical field of view in degrees, for [`CameraMode::Perspective`]; must be
    /// in (0, 180) whatever the mode.
    pub fov_y_deg: f32,
    /// Output image width / height (> 0).
    pub aspect: f32,
    /// What the default modes fit in the image (ignored by [`CameraMode::File`]).
    pub framing: Framing,
    /// Offset of the model along the camera's right, up and back axes, in model radii
    /// (the bounds' half-diagonal), applied after the framing: x/y move it on screen,
    /// z toward (+) or away from (−) the camera. Near/far follow it.
    pub translate: Vec3,
}

impl Default for CameraSetup {
    /// Isometric, fit framing, no rotation or offset, 40° field of view, square image.
    fn default() -> Self {
        CameraSetup {
            mode: CameraMode::Isometric,
            rotate_deg: Vec3::ZERO,
            fov_y_deg: 40.0,
            aspect: 1.0,
            framing: Framing::Fit,
            translate: Vec3::ZERO,
        }
    }
}

/// The matrices a render pass needs. A model-space point `p` (the recentred frame
/// of [`crate::scene::Model`]) reaches clip space as `proj * view * model * p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraMatrices {
    /// World (recentred model frame) → view space.
    pub view: Mat4,
    /// View → clip space, depth in [0, 1].
    pub proj: Mat4,
    /// Model → world: the Euler rotation of [`CameraSetup::rotate_deg`] about the
    /// bounds centre, then the offset of [`CameraSetup::translate`].
    pub model: Mat4,
    /// Near plane distance (> 0).
    pub near: f32,
    /// Far plane distance (> near).
    pub far: f32,
    /// Camera position in world space (for orthographic modes: a point on the
    /// viewing axis in front of the model).
    pub eye: Vec3,
    /// True for orthographic projections (the linear-depth formula differs).
    pub orthographic: bool,
}

/// Where the camera is and how the model is turned: what every projection shares.
struct Pose {
    view: Mat4,
    eye: Vec3,
    model: Mat4,
}

impl Pose {
    fn orthographic(self, half_w: f32, half_h: f32, near: f32, far: f32) -> CameraMatrices {
        let proj = Mat4::orthographic_rh(-half_w, half_w, -half_h, half_h, near, far);
        self.with(proj, near, far, true)
    }

    fn perspective(self, fov_y: f32, aspect: f32, near: f32, far: f32) -> CameraMatrices {
        self.with(
            Mat4::perspective_rh(fov_y, aspect, near, far),
            near,
            far,
            false,
        )
    }

    fn with(self, proj: Mat4, near: f32, far: f32, orthographic: bool) -> CameraMatrices {
        let Pose { view, eye, model } = self;
        CameraMatrices {
            view,
            proj,
            model,
            near,
            far,
            eye,
            orthographic,
        }
    }
}

impl CameraMatrices {
    /// `proj * view`.
    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }

    /// `proj * view * model`: model space straight to clip space.
    pub fn clip_from_model(&self) -> Mat4 {
        self.proj * self.view * self.model
    }

    /// Unit vector the camera looks along, in world space.
    pub fn forward(&self) -> Vec3 {
        (-self.view.inverse().z_axis.xyz()).normalize_or(Vec3::NEG_Z)
    }
}

/// The direction from the model toward the isometric camera: (1,1,1) normalized.
pub fn isometric_direction() -> Vec3 {
    Vec3::ONE.normalize()
}

fn check_setup(setup: &CameraSetup) -> Result<(), ModelError> {
    if !(setup.aspect.is_finite() && setup.aspect > 0.0) {
        return Err(ModelError::InvalidCamera(format!(
            "the aspect ratio must be a positive number, got {}",
            setup.aspect
        )));
    }
    if !(setup.fov_y_deg.is_finite() && setup.fov_y_deg > 0.0 && setup.fov_y_deg < 180.0) {
        return Err(ModelError::InvalidCamera(format!(
            "the vertical field of view must be between 0 and 180 degrees (exclusive), got {}",
            setup.fov_y_deg
        )));
    }
    if !setup.rotate_deg.is_finite() {
        return Err(ModelError::InvalidCamera(format!(
            "the model rotation must be finite, got {}",
            setup.rotate_deg
        )));
    }
    if !setup.translate.is_finite() {
        return Err(ModelError::InvalidCamera(format!(
            "the model offset must be finite, got {}",
            setup.translate
        )));
    }
    Ok(())
}

/// Near and far planes hugging a sphere whose centre is at view depth `depth`.
fn fit_depth(depth: f32, radius: f32) -> (f32, f32) {
    fit_depth_range(depth - radius, depth + radius, radius)
}

/// Near and far planes around the view depths `[nearest, farthest]` of the model,
/// padded by [`DEPTH_MARGIN`] × `radius`. A model partly behind the camera keeps a
/// positive near (far × [`MIN_NEAR_FAR_RATIO`]); one wholly behind it gets a small
/// valid range in front (nothing is visible then anyway).
fn fit_depth_range(nearest: f32, farthest: f32, radius: f32) -> (f32, f32) {
    let pad = radius * DEPTH_MARGIN;
    let far = if farthest + pad > 0.0 {
        farthest + pad
    } else {
        2.0 * (radius + pad)
    };
    let near = (nearest - pad).max(far * MIN_NEAR_FAR_RATIO);
    (near, far)
}

/// The box's eight corners.
fn box_corners(bounds: &Aabb) -> [Vec3; 8] {
    let (lo, hi) = (bounds.min, bounds.max);
    std::array::from_fn(|i| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// `points` turned by `model`, in the view basis `(right, up, back)` relative to the
/// (turned) centre: `x`, `y` on screen, `z` toward the camera.
fn in_view(
    points: impl Iterator<Item = Vec3> + Clone,
    center: Vec3,
    model: Mat4,
    view: Mat4,
) -> impl Iterator<Item = Vec3> + Clone {
    points.map(move |p| view.transform_vector3(model.transform_point3(p) - center))
}

/// The smallest box, in the view basis, holding every point: `(min, max)`.
fn view_extent(points: impl Iterator<Item = Vec3>) -> (Vec3, Vec3) {
    points.fold((Vec3::MAX, Vec3::MIN), |(lo, hi), c| (lo.min(c), hi.max(c)))
}

/// The orthographic window the `fit` framing shows: its centre on screen (in the view
/// basis) and the half-extent on the image's limiting axis (in units of the vertical
/// half-extent), or the centre and `radius` for `sphere`; never below a millionth of
/// the radius, so a model seen exactly edge-on (a flat quad from the side) still gets
/// a finite frame. Fitting the model's own points, not its box, and centring on them
/// is what makes a T-posed figure fill the frame as other viewers show it (its box,
/// seen from the isometric direction, is far larger than the figure).
fn ortho_window(framing: Framing, extent: (Vec3, Vec3), radius: f32, aspect: f32) -> (Vec3, f32) {
    match framing {
        Framing::Sphere => (Vec3::ZERO, radius * (1.0f32).max(1.0 / aspect)),
        Framing::Fit => {
            let (lo, hi) = extent;
            let middle = Vec3::new((lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5, 0.0);
            let half = (hi - lo) * 0.5;
            (middle, half.y.max(half.x / aspect).max(radius * 1e-6))
        }
    }
}

/// Frames a model as `setup` asks, fitting its own vertices ([`Framing::Fit`]): the
/// projection of the model, not of its box.
pub fn frame_model(model: &Model, setup: &CameraSetup) -> Result<CameraMatrices, ModelError> {
    match &model.moving_extent {
        Some(extent) => frame_points(
            &extent.bounds,
            extent.points.iter().copied(),
            setup,
            &model.cameras,
        ),
        None => {
            let positions = model.vertices.iter().map(|v| Vec3::from_array(v.position));
            frame_points(&model.bounds, positions, setup, &model.cameras)
        }
    }
}

/// Frames `bounds` (the model's recentred bounds) as `setup` asks: [`frame_model`] for
/// a model that is its box.
pub fn frame(
    bounds: &Aabb,
    setup: &CameraSetup,
    file_cameras: &[FileCamera],
) -> Result<CameraMatrices, ModelError> {
    frame_points(bounds, box_corners(bounds).into_iter(), setup, file_cameras)
}

/// Frames `points` (the model's, in the recentred frame; `bounds` their box) as `setup`
/// asks.
///
/// Default modes look at the bounds centre from [`isometric_direction`] (iso,
/// perspective) or from +Z (ortho), with the turned points' projection
/// ([`Framing::Fit`]: an orthographic window centred on it) or the bounding sphere
/// ([`Framing::Sphere`]) covering [`FRAME_FILL`] of the image on
/// the limiting axis, and near/far fitted to the box or the sphere (plus
/// [`DEPTH_MARGIN`]) where [`CameraSetup::translate`] moved it. `File` uses `file_cameras[0]`: its pose (scale
/// removed) and field of view / `ymag`, with the *image's* aspect (so nothing is
/// stretched: `xmag` becomes `ymag * aspect`), the file's near/far where it has
/// valid ones and fitted ones otherwise (glTF's infinite `zfar`).
///
/// Errors: non-finite or non-positive aspect, field of view outside (0°, 180°),
/// non-finite rotation, offset or bounds, `File` without a camera, an invalid file camera.
fn frame_points(
    bounds: &Aabb,
    points: impl Iterator<Item = Vec3> + Clone,
    setup: &CameraSetup,
    file_cameras: &[FileCamera],
) -> Result<CameraMatrices, ModelError> {
    check_setup(setup)?;
    let subject = Subject::new(bounds, setup)?;
    match setup.mode {
        CameraMode::Isometric | CameraMode::Orthographic => {
            Ok(frame_orthographic(&subject, points))
        }
        CameraMode::Perspective => Ok(frame_perspective(&subject, points)),
        CameraMode::File => frame_file_camera(&subject, file_cameras),
    }
}

/// What every camera mode frames: the model's centre and radius (checked finite), its
/// turn about that centre, and the setup asked for.
struct Subject<'s> {
    center: Vec3,
    /// The bounds' half-diagonal; a point-sized model gets a tiny positive one, so
    /// that it still gets a usable frame.
    radius: f32,
    /// [`CameraSetup::rotate_deg`] about the centre.
    turn: Mat4,
    setup: &'s CameraSetup,
}

impl<'s> Subject<'s> {
    fn new(bounds: &Aabb, setup: &'s CameraSetup) -> Result<Self, ModelError> {
        let center = bounds.center();
        let radius = bounds.radius();
        if !center.is_finite() || !radius.is_finite() {
            return Err(ModelError::InvalidCamera(format!(
                "the model bounds are not finite ({:?} .. {:?})",
                bounds.min, bounds.max
            )));
        }
        let radius = if radius > 0.0 {
            radius
        } else {
            (center.length() * 1e-6).max(1e-6)
        };
        let r = setup.rotate_deg;
        let rotation = Mat4::from_euler(
            EulerRot::XYZ,
            r.x.to_radians(),
            r.y.to_radians(),
            r.z.to_radians(),
        );
        let turn = Mat4::from_translation(center) * rotation * Mat4::from_translation(-center);
        Ok(Subject {
            center,
            radius,
            turn,
            setup,
        })
    }

    /// [`CameraSetup::translate`] (in radii) along the axes of `view`; the camera
    /// basis is fixed per mode, so it is known before the camera is placed.
    fn offset(&self, view: Mat4) -> Mat4 {
        let inverse = view.inverse();
        let t = self.setup.translate * self.radius;
        Mat4::from_translation(
            inverse.x_axis.xyz() * t.x + inverse.y_axis.xyz() * t.y + inverse.z_axis.xyz() * t.z,
        )
    }

    /// [`Self::offset`] in `view`, after the turn: the model matrix.
    fn model(&self, view: Mat4) -> Mat4 {
        self.offset(view) * self.turn
    }
}

/// The isometric or front orthographic view: the window [`ortho_window`] fits, centred
/// on the points' projection.
///
/// Moving along the view axis changes nothing on screen, so the eye moves with the
/// model (by `translate.z`) and the depth range stays on it, however far it is moved.
fn frame_orthographic(
    s: &Subject<'_>,
    points: impl Iterator<Item = Vec3> + Clone,
) -> CameraMatrices {
    let (setup, center, radius) = (s.setup, s.center, s.radius);
    let dir = if setup.mode == CameraMode::Isometric {
        isometric_direction()
    } else {
        Vec3::Z
    };
    let distance = 2.0 * radius;
    let axis_view = Mat4::look_at_rh(center + dir, center, Vec3::Y);
    let model = s.model(axis_view);
    let extent = match setup.framing {
        Framing::Sphere => (Vec3::splat(-radius), Vec3::splat(radius)),
        Framing::Fit => view_extent(in_view(points, center, s.turn, axis_view)),
    };
    let (middle, half_h) = ortho_window(setup.framing, extent, radius, setup.aspect);
    let half_h = half_h / FRAME_FILL;
    let half_w = half_h * setup.aspect;
    // The window's centre, moved onto the points' projection.
    let across = axis_view.inverse().transform_vector3(middle);
    let eye = center + across + dir * (distance + setup.translate.z * radius);
    let view = Mat4::look_at_rh(eye, eye - dir, Vec3::Y);
    let (near, far) = match setup.framing {
        Framing::Sphere => fit_depth(distance, radius),
        Framing::Fit => fit_depth_range(distance - extent.1.z, distance - extent.0.z, radius),
    };
    Pose { view, eye, model }.orthographic(half_w, half_h, near, far)
}

/// The perspective view from the isometric direction, at the nearest distance where
/// the sphere or the points fill [`FRAME_FILL`] of the image.
///
/// The camera stays and the model moves (`translate`), so its depths do.
fn frame_perspective(
    s: &Subject<'_>,
    points: impl Iterator<Item = Vec3> + Clone,
) -> CameraMatrices {
    let (setup, center, radius) = (s.setup, s.center, s.radius);
    let fov = setup.fov_y_deg.to_radians();
    let tan_y = (fov * 0.5).tan();
    let tan_x = tan_y * setup.aspect;
    let axis_view = Mat4::look_at_rh(center + isometric_direction(), center, Vec3::Y);
    let viewed = in_view(points, center, s.turn, axis_view);
    let distance = match setup.framing {
        Framing::Sphere => {
            // The silhouette of a sphere at distance D has angular radius
            // asin(r/D); it spans FRAME_FILL of the half-extent when
            // tan(asin(r/D)) = FILL·tan.
            let angular_radius = (FRAME_FILL * tan_y.min(tan_x)).atan();
            radius / angular_radius.sin()
        }
        // A point at (x, y, z) seen from distance D projects to x / (D − z):
        // inside FRAME_FILL of the half-extents when D ≥ z + |x| / (FILL·tan_x)
        // (and the same for y). The nearest such D fits every point; it stays
        // a tenth of a radius in front of the nearest one.
        Framing::Fit => viewed.clone().fold(0.0f32, |d, c| {
            let need = (c.x.abs() / (FRAME_FILL * tan_x))
                .max(c.y.abs() / (FRAME_FILL * tan_y))
                .max(0.1 * radius);
            d.max(c.z + need)
        }),
    };
    let eye = center + isometric_direction() * distance;
    let view = Mat4::look_at_rh(eye, center, Vec3::Y);
    let model = s.model(view);
    let depth = distance - setup.translate.z * radius;
    let (near, far) = match setup.framing {
        Framing::Sphere => fit_depth(depth, radius),
        Framing::Fit => {
            let (lo, hi) = view_extent(viewed);
            fit_depth_range(depth - hi.z, depth - lo.z, radius)
        }
    };
    Pose { view, eye, model }.perspective(fov, setup.aspect, near, far)
}

/// The file's first camera: its pose (scale removed) and projection, with the image's
/// aspect, and near/far fitted to the model where the file's are not valid.
fn frame_file_camera(
    s: &Subject<'_>,
    file_cameras: &[FileCamera],
) -> Result<CameraMatrices, ModelError> {
    let cam = file_cameras.first().ok_or(ModelError::NoFileCamera)?;
    let (_scale, rot, eye) = cam.world_from_camera.to_scale_rotation_translation();
    if !rot.is_finite() || !eye.is_finite() {
        return Err(ModelError::InvalidCamera(
            "the file camera's transform is not finite".to_owned(),
        ));
    }
    let rot = rot.normalize();
    let view = Mat4::from_rotation_translation(rot, eye).inverse();
    let model = s.model(view);
    let forward = rot * Vec3::NEG_Z;
    let depth = forward.dot(model.transform_point3(s.center) - eye);
    let fitted = fit_depth(depth, s.radius);
    let pose = Pose { view, eye, model };
    match cam.projection {
        FileProjection::Perspective {
            yfov_rad,
            znear,
            zfar,
            ..
        } => file_perspective(pose, s.setup.aspect, yfov_rad, (znear, zfar), fitted),
        FileProjection::Orthographic {
            ymag, znear, zfar, ..
        } => file_orthographic(pose, s.setup.aspect, ymag, (znear, zfar), fitted),
    }
}

/// A file's perspective projection: its field of view (an error outside (0, π)), its
/// near plane where positive, its far plane where beyond that (glTF's infinite
/// `zfar` is `None`); otherwise the `fitted` planes.
fn file_perspective(
    pose: Pose,
    aspect: f32,
    yfov_rad: f32,
    (znear, zfar): (f32, Option<f32>),
    (fit_near, fit_far): (f32, f32),
) -> Result<CameraMatrices, ModelError> {
    if !(yfov_rad.is_finite() && yfov_rad > 0.0 && yfov_rad < std::f32::consts::PI) {
        return Err(ModelError::InvalidCamera(format!(
            "the file camera's yfov {yfov_rad} rad is outside (0, π)"
        )));
    }
    let near = if znear.is_finite() && znear > 0.0 {
        znear
    } else {
        fit_near
    };
    let far = match zfar {
        Some(f) if f.is_finite() && f > near => f,
        _ => fit_far.max(near * 2.0),
    };
    Ok(pose.perspective(yfov_rad, aspect, near, far))
}

/// A file's orthographic projection: `ymag` high (an error unless positive), as wide
/// as the image's aspect makes it, with the file's planes where they are a valid
/// range and the `fitted` ones otherwise.
fn file_orthographic(
    pose: Pose,
    aspect: f32,
    ymag: f32,
    (znear, zfar): (f32, f32),
    (fit_near, fit_far): (f32, f32),
) -> Result<CameraMatrices, ModelError> {
    let half_h = ymag.abs();
    if !(half_h.is_finite() && half_h > 0.0) {
        return Err(ModelError::InvalidCamera(format!(
            "the file camera's ymag {ymag} is not a positive number"
        )));
    }
    let (near, far) = if znear.is_finite() && zfar.is_finite() && znear >= 0.0 && zfar > znear {
        (znear, zfar)
    } else {
        (fit_near, fit_far)
    };
    let half_w = half_h * aspect;
    Ok(pose.orthographic(half_w, half_h, near, far))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mode_names_round_trip() {
        for m in CameraMode::ALL {
            assert_eq!(m.to_string().parse::<CameraMode>().unwrap(), m);
        }
        assert_eq!("ISO".parse::<CameraMode>().unwrap(), CameraMode::Isometric);
        let e = "fisheye".parse::<CameraMode>().unwrap_err().to_string();
        assert!(e.contains("fisheye") && e.contains("iso"), "{e}");
    }

    #[test]
    fn bad_aspect_fov_and_rotation_are_errors() {
        let b = Aabb::new(Vec3::splat(-1.0), Vec3::ONE);
        for setup in [
            CameraSetup {
                aspect: 0.0,
                ..Default::default()
            },
            CameraSetup {
                aspect: -1.0,
                ..Default::default()
            },
            CameraSetup {
                aspect: f32::NAN,
                ..Default::default()
            },
            CameraSetup {
                aspect: f32::INFINITY,
                ..Default::default()
            },
            CameraSetup {
                fov_y_deg: 0.0,
                ..Default::default()
            },
            CameraSetup {
                fov_y_deg: 180.0,
                ..Default::default()
            },
            CameraSetup {
                fov_y_deg: f32::NAN,
                ..Default::default()
            },
            CameraSetup {
                rotate_deg: Vec3::new(f32::NAN, 0.0, 0.0),
                ..Default::default()
            },
        ] {
            assert!(
                matches!(frame(&b, &setup, &[]), Err(ModelError::InvalidCamera(_))),
                "{setup:?}"
            );
        }
    }

    #[test]
    fn file_mode_without_camera_says_what_to_use() {
        let b = Aabb::new(Vec3::splat(-1.0), Vec3::ONE);
        let setup = CameraSetup {
            mode: CameraMode::File,
            ..Default::default()
        };
        let e = frame(&b, &setup, &[]).unwrap_err().to_string();
        assert_eq!(
            e,
            "the model has no camera; use --camera iso|ortho|perspective"
        );
    }

    #[test]
    fn file_camera_with_infinite_far_gets_fitted_far() {
        let b = Aabb::new(Vec3::splat(-1.0), Vec3::ONE);
        let cam = FileCamera {
            world_from_camera: Mat4::from_translation(Vec3::new(0.0, 0.0, 10.0)),
            projection: FileProjection::Perspective {
                yfov_rad: 0.8,
                aspect: Some(2.0),
                znear: 0.5,
                zfar: None,
            },
        };
        let setup = CameraSetup {
            mode: CameraMode::File,
            ..Default::default()
        };
        let m = frame(&b, &setup, &[cam]).unwrap();
        assert_eq!(m.near, 0.5);
        let r = b.radius();
        assert!(m.far >= 10.0 + r && m.far < 10.0 + 1.1 * r, "{}", m.far);
        assert!(m.forward().abs_diff_eq(Vec3::NEG_Z, 1e-6));
        assert!(m.eye.abs_diff_eq(Vec3::new(0.0, 0.0, 10.0), 1e-6));
    }

    #[test]
    fn rotation_pivots_on_the_bounds_centre() {
        let b = Aabb::new(Vec3::new(9.0, 9.0, 9.0), Vec3::new(11.0, 11.0, 11.0));
        let setup = CameraSetup {
            rotate_deg: Vec3::new(30.0, 60.0, 90.0),
            ..Default::default()
        };
        let m = frame(&b, &setup, &[]).unwrap();
        assert!(m
            .model
            .transform_point3(b.center())
            .abs_diff_eq(b.center(), 1e-5));
        let want = Mat4::from_rotation_x(30f32.to_radians())
            * Mat4::from_rotation_y(60f32.to_radians())
            * Mat4::from_rotation_z(90f32.to_radians());
        let got =
            Mat4::from_translation(-b.center()) * m.model * Mat4::from_translation(b.center());
        assert!(got.abs_diff_eq(want, 1e-5));
    }
}
