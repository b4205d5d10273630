//! `linear_depth`: turns the raw depth-buffer value into linear view depth (paper §3.2).
//!
//! The paper linearizes OpenGL depth: remap the window depth to d ∈ [-1, 1], then
//! `z = 2nf / (f + n − d(f − n))`. wgpu's depth is [0, 1] and the camera may be
//! orthographic or reversed-Z, so each convention has its own inverse (near n, far f,
//! d the depth-buffer value):
//!
//! | projection | depth written | linear depth |
//! |---|---|---|
//! | perspective | d = f(z − n) / (z(f − n)) | z = n / ((1 − d) + d·n/f) |
//! | perspective, reversed | d = n(f − z) / (z(f − n)) | z = n / (d + (1 − d)·n/f) |
//! | orthographic | d = (z − n) / (f − n) | z = n + d(f − n) |
//! | orthographic, reversed | d = (f − z) / (f − n) | z = n + (1 − d)(f − n) |
//!
//! The perspective forms are nf / (f − d(f − n)) divided through by f, so no product nf
//! can overflow at huge scales, and written with 1 − d (exact in floats for d ≥ ½) rather
//! than 1 − n/f (which rounds n/f away when f/n is 10⁶): the background d = 1 maps to f
//! exactly. Window depth is the same hyperbola for OpenGL and wgpu
//! (both send n to 0 and f to 1), so for non-reversed perspective the paper's formula on
//! 2d − 1 gives the same z; for orthographic cameras it does not apply at all (depth is
//! linear there). The WGSL in `shaders/linear_depth.wgsl` mirrors [`linearize`]; the unit
//! tests below check it against the paper's formula on the same points.

use crate::graph::{NodeSpec, ParamSet, SocketSpec, SocketType};
use crate::runtime::{NodeKind, UniformBytes};

/// The `linear_depth` kind.
pub struct LinearDepth;

static SPEC: NodeSpec = NodeSpec {
    kind: "linear_depth",
    doc: "Linear view depth from the raw depth buffer (paper §3.2), with the inverse derived for wgpu's [0, 1] depth: perspective or orthographic, normal or reversed-Z, as the scene's camera says.",
    inputs: &[SocketSpec::required(
        "zbuffer",
        SocketType::RawDepth,
        "raw depth-buffer value from the scene",
    )],
    outputs: &[SocketSpec::required(
        "depth",
        SocketType::Depth,
        "linear view depth (distance along the view axis); background = far",
    )],
    params: &[],
    bypass: None,
    param_inputs: &[],
    param_outputs: &[],
};

impl NodeKind for LinearDepth {
    fn spec(&self) -> &'static NodeSpec {
        &SPEC
    }

    fn wgsl(&self) -> Option<&'static str> {
        Some(include_str!("../../shaders/linear_depth.wgsl"))
    }

    fn uniform(&self, _params: &ParamSet) -> UniformBytes {
        // The camera convention comes from the frame uniforms (`depth_range`).
        UniformBytes::none()
    }
}

/// The depth convention of a camera.
#[derive(Clone, Copy, Debug)]
pub struct DepthConvention {
    /// Near plane distance (> 0 for perspective).
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
    /// Orthographic projection (depth linear in z).
    pub orthographic: bool,
    /// Reversed-Z (near at depth 1, far at 0).
    pub reversed: bool,
}

/// Linear view depth of depth-buffer value `d` (clamped to [0, 1]); the CPU mirror of
/// `linearize` in `shaders/linear_depth.wgsl`.
pub fn linearize(d: f32, c: DepthConvention) -> f32 {
    let d = d.clamp(0.0, 1.0);
    let (n, f) = (c.near, c.far);
    // The weights of the near and far plane in the buffer value: (1 − d, d), swapped when
    // reversed. Each is used as stored where it is small (d itself, not 1 − (1 − d)), and
    // 1 − d is exact in floats for d ≥ ½, so both planes map back exactly.
    let (near_weight, far_weight) = if c.reversed {
        (d, 1.0 - d)
    } else {
        (1.0 - d, d)
    };
    if c.orthographic {
        return n + far_weight * (f - n);
    }
    let ratio = n / f;
    let denominator = near_weight + far_weight * ratio;
    // The denominator is ≥ n/f in exact arithmetic; rounding must not push z past f.
    n / denominator.max(ratio).max(1e-30)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat4, Vec4};

    /// The paper's OpenGL formula, d already remapped to [-1, 1].
    fn paper(d_ndc: f64, n: f64, f: f64) -> f64 {
        2.0 * n * f / (f + n - d_ndc * (f - n))
    }

    /// Depth-buffer value of view depth `z` under `proj` (wgpu: ndc z is the buffer value).
    fn depth_of(proj: Mat4, z: f32) -> f32 {
        let clip = proj * Vec4::new(0.0, 0.0, -z, 1.0);
        clip.z / clip.w
    }

    /// View depths spread from near to far (geometrically, so both ends are sampled).
    fn depths(n: f32, f: f32) -> Vec<f32> {
        (0..=40)
            .map(|i| n * (f / n).powf(i as f32 / 40.0))
            .collect()
    }

    /// The error one rounding of d (f32, 2^-24 relative, ≥ 2^-24 absolute near 0)
    /// causes in z: |dz/dd| · ulp, plus 4 ulps of z for the arithmetic.
    fn tolerance(z: f32, n: f32, f: f32, orthographic: bool) -> f32 {
        let slope = if orthographic {
            f - n
        } else {
            z * z * (f - n) / (n * f)
        };
        4.0 * (slope * f32::EPSILON + z * f32::EPSILON)
    }

    #[test]
    fn perspective_inverse_matches_the_papers_opengl_formula() {
        for (n, f) in [(0.1f32, 10.0f32), (1.0, 5.0), (0.01, 1e4), (1.0, 1e6)] {
            let gl = Mat4::perspective_rh_gl(1.0, 1.0, n, f);
            let wgpu = Mat4::perspective_rh(1.0, 1.0, n, f);
            for z in depths(n, f) {
                // The paper: OpenGL's window depth remapped to [-1, 1] is GL's ndc z.
                let d_gl = f64::from(depth_of(gl, z));
                let by_paper = paper(d_gl, f64::from(n), f64::from(f)) as f32;
                let c = DepthConvention {
                    near: n,
                    far: f,
                    orthographic: false,
                    reversed: false,
                };
                let ours = linearize(depth_of(wgpu, z), c);
                let tol = tolerance(z, n, f, false);
                assert!(
                    (ours - z).abs() <= tol && (by_paper - z).abs() <= 4.0 * tol,
                    "n {n} f {f} z {z}: ours {ours}, paper {by_paper} (tolerance {tol})"
                );
                // Same window-depth hyperbola: the paper's formula on 2d − 1 agrees.
                let on_wgpu =
                    paper(2.0 * f64::from(depth_of(wgpu, z)) - 1.0, n.into(), f.into()) as f32;
                assert!(
                    (on_wgpu - ours).abs() <= 4.0 * tol,
                    "z {z}: {on_wgpu} vs {ours}"
                );
            }
        }
    }

    #[test]
    fn reversed_perspective_inverse_recovers_view_depth() {
        for (n, f) in [(0.1f32, 10.0f32), (1.0, 5.0), (1.0, 1e6)] {
            // Reversed-Z is the projection with near and far swapped.
            let proj = Mat4::perspective_rh(1.0, 1.0, f, n);
            let c = DepthConvention {
                near: n,
                far: f,
                orthographic: false,
                reversed: true,
            };
            for z in depths(n, f) {
                let d = depth_of(proj, z);
                let ours = linearize(d, c);
                // Reversed-Z spends the float density near 0 on the far range: the error
                // stays a few ulps of z at every depth.
                let tol = 16.0 * z * f32::EPSILON;
                assert!(
                    (ours - z).abs() <= tol,
                    "n {n} f {f} z {z}: {ours} (tolerance {tol})"
                );
                // The paper's formula applies to 1 − d (the non-reversed buffer value).
                let by_paper = paper(1.0 - 2.0 * f64::from(d), n.into(), f.into()) as f32;
                assert!(
                    (by_paper - z).abs() <= 4.0 * tolerance(z, n, f, false),
                    "z {z}: {by_paper}"
                );
            }
        }
    }

    #[test]
    fn orthographic_inverse_is_linear_where_the_papers_formula_fails() {
        for reversed in [false, true] {
            let (n, f) = (1.0f32, 5.0f32);
            let proj = if reversed {
                Mat4::orthographic_rh(-1.0, 1.0, -1.0, 1.0, f, n)
            } else {
                Mat4::orthographic_rh(-1.0, 1.0, -1.0, 1.0, n, f)
            };
            let c = DepthConvention {
                near: n,
                far: f,
                orthographic: true,
                reversed,
            };
            for z in depths(n, f) {
                let d = depth_of(proj, z);
                let ours = linearize(d, c);
                assert!(
                    (ours - z).abs() <= tolerance(z, n, f, true),
                    "z {z}: {ours}"
                );
            }
            // Half way between the planes, the perspective formula is 37% off.
            let d = depth_of(proj, 3.0);
            let d = if reversed { 1.0 - d } else { d };
            let wrong = paper(2.0 * f64::from(d) - 1.0, n.into(), f.into());
            assert!(
                (wrong - 3.0).abs() > 1.0,
                "the paper's formula gives {wrong}"
            );
        }
    }

    #[test]
    fn background_depth_maps_to_the_far_plane_and_never_overflows() {
        for orthographic in [false, true] {
            for reversed in [false, true] {
                let c = DepthConvention {
                    near: 1e-3,
                    far: 1e3,
                    orthographic,
                    reversed,
                };
                let background = if reversed { 0.0 } else { 1.0 };
                let z = linearize(background, c);
                assert!((z - 1e3).abs() <= 1e3 * 1e-5, "{c:?}: {z}");
                for d in [-1.0, 0.0, 0.5, 1.0, 2.0, f32::MAX] {
                    let z = linearize(d, c);
                    assert!(
                        z.is_finite() && (1e-3 * 0.999..=1e3 * 1.001).contains(&z),
                        "{c:?} d {d}: {z}"
                    );
                }
            }
        }
    }
}
