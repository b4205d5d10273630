//! Which directional light shades the scene: [`key_light`], and how a file's
//! physical light intensity becomes a shading colour ([`intensity_from_lux`]).

use glam::Vec3;

use super::model::{DirectionalLight, Model};

/// Where the default key light comes *from*: upper left, in front (+Z is toward
/// the front-view camera, +Y up, -X left). `(-1, 2, 1)` normalized: about 54.7°
/// above the horizon. Seen by the isometric camera (from +X+Y+Z) the three visible
/// faces of a cube get three distinct light levels (top bright, front mid, right
/// side in shadow), which is what cel shading needs to read well.
pub const DEFAULT_KEY_LIGHT_FROM: Vec3 = Vec3::new(-1.0, 2.0, 1.0);

/// Colour of the default key light: white, intensity 1.
pub const DEFAULT_KEY_LIGHT_COLOR: Vec3 = Vec3::ONE;

/// The default key light used when a file has no directional light.
pub fn default_key_light() -> DirectionalLight {
    DirectionalLight {
        direction: -DEFAULT_KEY_LIGHT_FROM.normalize(),
        color: DEFAULT_KEY_LIGHT_COLOR,
    }
}

/// The light that shades the model: the file's first directional light
/// (KHR_lights_punctual), else [`default_key_light`].
pub fn key_light(model: &Model) -> DirectionalLight {
    model
        .lights
        .iter()
        .copied()
        .find(|l| l.direction.is_finite() && l.color.is_finite() && l.direction.length() > 0.5)
        .unwrap_or_else(default_key_light)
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
    fn default_key_light_comes_from_upper_left_front() {
        let l = default_key_light();
        assert!((l.direction.length() - 1.0).abs() < 1e-6);
        // Travels down, to the right, toward the back.
        assert!(l.direction.y < 0.0 && l.direction.x > 0.0 && l.direction.z < 0.0);
    }
}
