//! Which directional light shades the scene: [`key_light`], and how a file's
//! physical light intensity becomes a shading colour ([`intensity_from_lux`]).

use glam::{Mat4, Vec3};

use super::model::{DirectionalLight, Model};

/// Where the default key light comes *from*, in view space (+X right, +Y up, +Z toward
/// the viewer): above and a little to the left, in front, `(-0.2, 0.6, 1)` normalized,
/// about 32° off the view axis (viewers such as three.js light their default view about
/// that way). The light turns with the camera, so every view and every model gets the
/// same first look: the faces toward the viewer lit, the lower right in half-light. A
/// world-fixed light was ~62° off the isometric axis and left 57% of the Fox's pixels
/// without direct light (10% with this one; 35° from the upper left left 23%).
pub const DEFAULT_KEY_LIGHT_FROM_VIEW: Vec3 = Vec3::new(-0.2, 0.6, 1.0);

/// Colour of the default key light: white, intensity 1.
pub const DEFAULT_KEY_LIGHT_COLOR: Vec3 = Vec3::ONE;

/// The unit vector along `direction`, for any non-zero finite vector however short:
/// scaled by its largest component before it is normalized, so `[1e-10, 0, 0]` is +X
/// (its squared length, 1e-20, is below what a length test can tell from zero). `None`
/// for `[0, 0, 0]`, which has no direction.
pub fn unit_direction(direction: Vec3) -> Option<Vec3> {
    let largest = direction.abs().max_element();
    (largest > 0.0 && largest.is_finite()).then(|| (direction / largest).normalize())
}

/// The default key light used when a file has no directional light, in world space for
/// the camera `view_from_world` (only its rotation matters).
pub fn default_key_light(view_from_world: Mat4) -> DirectionalLight {
    let from = view_from_world
        .inverse()
        .transform_vector3(DEFAULT_KEY_LIGHT_FROM_VIEW)
        .normalize_or(DEFAULT_KEY_LIGHT_FROM_VIEW.normalize());
    DirectionalLight {
        direction: -from,
        color: DEFAULT_KEY_LIGHT_COLOR,
    }
}

/// The light that shades the model: the file's first directional light
/// (KHR_lights_punctual), fixed in the scene as the file placed it, else
/// [`default_key_light`] for the camera `view_from_world`.
pub fn key_light(model: &Model, view_from_world: Mat4) -> DirectionalLight {
    model
        .lights
        .iter()
        .copied()
        .find(|l| l.direction.is_finite() && l.color.is_finite() && l.direction.length() > 0.5)
        .unwrap_or_else(|| default_key_light(view_from_world))
}

/// Maps a KHR_lights_punctual directional intensity (lux, lm/m²) to the
/// multiplier folded into [`DirectionalLight::color`], in about 0..3.
///
/// Files disagree wildly on scale: hand-written and three.js files use 1–3 "lux",
/// Blender writes W/m² × 683 (a strength-3 sun is 2049 lux), physical daylight
/// is ~1e5. The mapping keeps small values as they are and log-compresses large
/// ones, so every file gets a usable, monotone brightness:
/// - `I <= 1`: `I` (clamped at 0);
/// - `I > 1`: `1 + log_683(I)` (683 lx → 2, 1e5 lx → 2.76),
/// - capped at 3 (reached at 683² ≈ 4.7e5 lx); non-finite → 1.
pub fn intensity_from_lux(lux: f32) -> f32 {
    if !lux.is_finite() {
        return 1.0;
    }
    if lux <= 1.0 {
        return lux.max(0.0);
    }
    (1.0 + lux.ln() / 683f32.ln()).min(3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scene's custom light uses this: `[1e-10, 0, 0]` is +X (it was refused as
    /// zero), a subnormal length too, and only `[0, 0, 0]` has no direction.
    #[test]
    fn any_non_zero_vector_has_a_unit_direction() {
        assert_eq!(unit_direction(Vec3::new(1e-10, 0.0, 0.0)), Some(Vec3::X));
        assert_eq!(
            unit_direction(Vec3::new(0.0, -1e-40, 0.0)),
            Some(Vec3::NEG_Y)
        );
        let d = unit_direction(Vec3::new(3e-20, 0.0, 4e-20)).expect("a direction");
        assert!((d - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-6, "{d}");
        assert_eq!(unit_direction(Vec3::ZERO), None);
    }

    #[test]
    fn lux_mapping_is_monotone_continuous_and_bounded() {
        assert_eq!(intensity_from_lux(0.5), 0.5);
        assert!((intensity_from_lux(1.0) - 1.0).abs() < 1e-6);
        assert!((intensity_from_lux(1.0001) - 1.0).abs() < 1e-3);
        assert!((intensity_from_lux(683.0) - 2.0).abs() < 1e-5);
        assert_eq!(intensity_from_lux(1e9), 3.0);
        assert_eq!(intensity_from_lux(-5.0), 0.0);
        assert_eq!(intensity_from_lux(f32::NAN), 1.0);
        let mut last = 0.0;
        for i in 0..1000 {
            let v = intensity_from_lux(i as f32 * 10.0);
            assert!(v >= last);
            last = v;
        }
    }

    #[test]
    fn default_key_light_is_30_to_45_degrees_off_the_view_axis_from_above_left() {
        let iso = Mat4::look_at_rh(Vec3::ONE, Vec3::ZERO, Vec3::Y);
        for view in [Mat4::IDENTITY, iso] {
            let l = default_key_light(view);
            assert!((l.direction.length() - 1.0).abs() < 1e-6);
            // In view space it comes from the upper left, toward the viewer.
            let from = view.transform_vector3(-l.direction);
            assert!(from.x < 0.0 && from.y > 0.0 && from.z > 0.0, "{from}");
            let off_axis = from.z.acos().to_degrees();
            assert!((30.0..=45.0).contains(&off_axis), "{off_axis}°");
        }
        // Camera-relative: the isometric camera's light is not the front camera's.
        let world_iso = -default_key_light(iso).direction;
        let to_camera = Vec3::ONE.normalize();
        let off_axis = world_iso.dot(to_camera).acos().to_degrees();
        assert!((30.0..=45.0).contains(&off_axis), "{off_axis}°");
    }
}
