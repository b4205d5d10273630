//! FLIP, LDR: the perceptual difference of a test image from a reference as a viewer
//! flipping between them sees it (P. Andersson, J. Nilsson, T. Akenine-Möller,
//! M. Oskarsson, K. Åström, M. D. Fairchild, "FLIP: A Difference Evaluator for
//! Alternating Images", HPG 2020). A port of its LDR pipeline, written here because the
//! `nv-flip` crate builds NVIDIA's C++ with a C++ toolchain at install time:
//!
//! 1. colour: sRGB → linear → XYZ → YCxCz; each channel filtered by the contrast
//!    sensitivity of its opponent channel (sums of Gaussians, the paper's a/b constants,
//!    at 67 pixels per degree: a 0.7 m wide 4K screen seen from 0.7 m); back to linear
//!    RGB clamped to [0, 1], CIELAB, Hunt-adjusted (a, b scaled by L/100); HyAB distance
//!    to the power 0.7, mapped to [0, 1] against the green–blue distance (pc 0.4, pt 0.95);
//! 2. features: edges (first Gaussian derivative) and points (second derivative) of the
//!    luminance, σ = ½ · 0.082° in pixels; the larger difference of their magnitudes,
//!    /√2, to the power ½;
//! 3. per pixel, colour error ^ (1 − feature error).
//!
//! Gaussians are separable, so every filter is two 1-D passes (clamped at the border).

/// Pixels per degree of the paper's default viewing setup.
const PPD: f32 = 67.020_6;

const RGB_TO_XYZ: [[f32; 3]; 3] = [
    [0.412_456_4, 0.357_576_1, 0.180_437_5],
    [0.212_672_9, 0.715_152_2, 0.072_175],
    [0.019_333_9, 0.119_192, 0.950_304_1],
];
const XYZ_TO_RGB: [[f32; 3]; 3] = [
    [3.240_454_2, -1.537_138_5, -0.498_531_4],
    [-0.969_266, 1.876_010_8, 0.041_556],
    [0.055_643_4, -0.204_025_9, 1.057_225_2],
];

fn mul(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}

fn srgb_to_linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn white() -> [f32; 3] {
    mul(&RGB_TO_XYZ, [1.0; 3])
}

fn xyz_to_ycxcz(xyz: [f32; 3], w: [f32; 3]) -> [f32; 3] {
    let (x, y, z) = (xyz[0] / w[0], xyz[1] / w[1], xyz[2] / w[2]);
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

fn ycxcz_to_xyz(c: [f32; 3], w: [f32; 3]) -> [f32; 3] {
    let y = (c[0] + 16.0) / 116.0;
    let x = c[1] / 500.0 + y;
    let z = y - c[2] / 200.0;
    [x * w[0], y * w[1], z * w[2]]
}

fn xyz_to_lab(xyz: [f32; 3], w: [f32; 3]) -> [f32; 3] {
    let delta: f32 = 6.0 / 29.0;
    let f = |t: f32| {
        if t > delta.powi(3) {
            t.cbrt()
        } else {
            t / (3.0 * delta * delta) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (f(xyz[0] / w[0]), f(xyz[1] / w[1]), f(xyz[2] / w[2]));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// Hunt-adjusted CIELAB of a linear RGB colour.
fn hunt_lab(rgb: [f32; 3], w: [f32; 3]) -> [f32; 3] {
    let lab = xyz_to_lab(mul(&RGB_TO_XYZ, rgb), w);
    [lab[0], 0.01 * lab[0] * lab[1], 0.01 * lab[0] * lab[2]]
}

fn hyab(a: [f32; 3], b: [f32; 3]) -> f32 {
    (a[0] - b[0]).abs() + ((a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// A single-channel image.
struct Plane {
    width: usize,
    height: usize,
    data: Vec<f32>,
}

impl Plane {
    /// Convolves with `kx` along x then `ky` along y (odd lengths, centred), clamped.
    fn separable(&self, kx: &[f32], ky: &[f32]) -> Plane {
        let (w, h) = (self.width, self.height);
        let pass = |src: &[f32], k: &[f32], horizontal: bool| -> Vec<f32> {
            let r = (k.len() / 2) as isize;
            let mut out = vec![0.0; w * h];
            for y in 0..h {
                for x in 0..w {
                    let mut sum = 0.0;
                    for (i, kv) in k.iter().enumerate() {
                        let d = i as isize - r;
                        let (sx, sy) = if horizontal {
                            ((x as isize + d).clamp(0, w as isize - 1) as usize, y)
                        } else {
                            (x, (y as isize + d).clamp(0, h as isize - 1) as usize)
                        };
                        sum += kv * src[sy * w + sx];
                    }
                    out[y * w + x] = sum;
                }
            }
            out
        };
        let tmp = pass(&self.data, kx, true);
        Plane {
            width: w,
            height: h,
            data: pass(&tmp, ky, false),
        }
    }
}

/// exp(−π² d² / b) at pixel offsets −r..=r, d in degrees.
fn csf_gaussian(b: f32, r: i32) -> Vec<f32> {
    let pi2 = std::f32::consts::PI.powi(2);
    (-r..=r)
        .map(|i| {
            let d = i as f32 / PPD;
            (-pi2 * d * d / b).exp()
        })
        .collect()
}

/// The CSF filter of one opponent channel applied to `plane`: a1·√(π/b1)·G(b1) +
/// a2·√(π/b2)·G(b2), normalized to sum 1.
fn csf_filter(plane: &Plane, (a1, b1, a2, b2): (f32, f32, f32, f32), r: i32) -> Plane {
    let pi = std::f32::consts::PI;
    let (g1, g2) = (csf_gaussian(b1, r), csf_gaussian(b2, r));
    let (w1, w2) = (a1 * (pi / b1).sqrt(), a2 * (pi / b2).sqrt());
    let total = w1 * g1.iter().sum::<f32>().powi(2) + w2 * g2.iter().sum::<f32>().powi(2);
    let p1 = plane.separable(&g1, &g1);
    if a2 == 0.0 {
        return Plane {
            data: p1.data.iter().map(|v| v * w1 / total).collect(),
            ..p1
        };
    }
    let p2 = plane.separable(&g2, &g2);
    Plane {
        data: p1
            .data
            .iter()
            .zip(&p2.data)
            .map(|(a, b)| (w1 * a + w2 * b) / total)
            .collect(),
        ..p1
    }
}

/// Edge (first derivative) and point (second derivative) kernels of the feature
/// detector along one axis, and the Gaussian across, normalized as FLIP's: positive
/// weights of each 2-D kernel sum to 1, negative ones to −1.
fn feature_kernels() -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let sigma = 0.5 * 0.082 * PPD;
    let r = (3.0 * sigma).ceil() as i32;
    let g: Vec<f32> = (-r..=r)
        .map(|x| (-(x * x) as f32 / (2.0 * sigma * sigma)).exp())
        .collect();
    let g_sum: f32 = g.iter().sum();
    let across: Vec<f32> = g.iter().map(|v| v / g_sum).collect();
    let edge: Vec<f32> = (-r..=r).zip(&g).map(|(x, g)| -(x as f32) * g).collect();
    let edge_pos: f32 = edge.iter().filter(|v| **v > 0.0).sum();
    let edge = edge.iter().map(|v| v / edge_pos).collect();
    let point: Vec<f32> = (-r..=r)
        .zip(&g)
        .map(|(x, g)| ((x * x) as f32 / (sigma * sigma) - 1.0) * g)
        .collect();
    let pos: f32 = point.iter().filter(|v| **v > 0.0).sum();
    let neg: f32 = -point.iter().filter(|v| **v < 0.0).sum::<f32>();
    let point = point
        .iter()
        .map(|v| if *v > 0.0 { v / pos } else { v / neg })
        .collect();
    (edge, point, across)
}

/// Edge and point magnitudes of a luminance plane.
fn features(y: &Plane) -> (Vec<f32>, Vec<f32>) {
    let (edge, point, across) = feature_kernels();
    let (ex, ey) = (y.separable(&edge, &across), y.separable(&across, &edge));
    let (px, py) = (y.separable(&point, &across), y.separable(&across, &point));
    let mag = |a: &Plane, b: &Plane| -> Vec<f32> {
        a.data
            .iter()
            .zip(&b.data)
            .map(|(a, b)| (a * a + b * b).sqrt())
            .collect()
    };
    (mag(&ex, &ey), mag(&px, &py))
}

/// The per-pixel FLIP error map of `test` against `reference`: display-encoded
/// (sRGB) RGB in [0, 1], `width` × `height`, row-major. Values in [0, 1].
pub fn flip_map(
    reference: &[[f32; 3]],
    test: &[[f32; 3]],
    width: usize,
    height: usize,
) -> Vec<f32> {
    let w = white();
    let r = (3.0 * (0.04f32 / (2.0 * std::f32::consts::PI.powi(2))).sqrt() * PPD).ceil() as i32;
    let channels = [
        (1.0, 0.0047, 0.0, 1e-5),
        (1.0, 0.0053, 0.0, 1e-5),
        (34.1, 0.04, 13.5, 0.025),
    ];
    let prepare = |img: &[[f32; 3]]| {
        let linear: Vec<[f32; 3]> = img.iter().map(|p| p.map(srgb_to_linear)).collect();
        let ycxcz: Vec<[f32; 3]> = linear
            .iter()
            .map(|p| xyz_to_ycxcz(mul(&RGB_TO_XYZ, *p), w))
            .collect();
        let filtered: Vec<Plane> = (0..3)
            .map(|c| {
                let plane = Plane {
                    width,
                    height,
                    data: ycxcz.iter().map(|p| p[c]).collect(),
                };
                csf_filter(&plane, channels[c], r)
            })
            .collect();
        let lab: Vec<[f32; 3]> = (0..width * height)
            .map(|i| {
                let c = [
                    filtered[0].data[i],
                    filtered[1].data[i],
                    filtered[2].data[i],
                ];
                let rgb = mul(&XYZ_TO_RGB, ycxcz_to_xyz(c, w)).map(|v| v.clamp(0.0, 1.0));
                hunt_lab(rgb, w)
            })
            .collect();
        // Feature detection on the unfiltered luminance, relative to white.
        let luminance = Plane {
            width,
            height,
            data: ycxcz.iter().map(|p| (p[0] + 16.0) / 116.0).collect(),
        };
        (lab, features(&luminance))
    };
    let (lab_r, (edge_r, point_r)) = prepare(reference);
    let (lab_t, (edge_t, point_t)) = prepare(test);
    let cmax = hyab(hunt_lab([0.0, 1.0, 0.0], w), hunt_lab([0.0, 0.0, 1.0], w)).powf(0.7);
    let (pc, pt) = (0.4, 0.95);
    (0..width * height)
        .map(|i| {
            let de = hyab(lab_r[i], lab_t[i]).powf(0.7);
            let color = if de < pc * cmax {
                pt / (pc * cmax) * de
            } else {
                pt + (de - pc * cmax) / (cmax - pc * cmax) * (1.0 - pt)
            };
            let feature = ((edge_r[i] - edge_t[i])
                .abs()
                .max((point_r[i] - point_t[i]).abs())
                / std::f32::consts::SQRT_2)
                .powf(0.5);
            color.powf(1.0 - feature)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(name: &str) -> (Vec<[f32; 3]>, usize, usize) {
        let path = format!("{}/tests/data/flip/{name}", env!("CARGO_MANIFEST_DIR"));
        let image = image::open(&path).expect("test image").to_rgb8();
        let pixels = image
            .pixels()
            .map(|p| p.0.map(|c| f32::from(c) / 255.0))
            .collect();
        (pixels, image.width() as usize, image.height() as usize)
    }

    /// The port against NVIDIA's own FLIP (the `flip-evaluator` 1.7 Python package,
    /// LDR, 67 PPD: `flip_evaluator.evaluate(reference, test, "LDR")`) on three pairs of
    /// 256² renders of outline_tangent.ron (aliased, FXAA, supersample 4), whose means
    /// and 99th percentiles are written here.
    #[test]
    fn matches_nvidias_flip_on_rendered_pairs() {
        let pairs = [
            ("supersample4.png", "aliased.png", 0.015931, 0.201187),
            ("supersample4.png", "fxaa.png", 0.011578, 0.155692),
            ("aliased.png", "fxaa.png", 0.015797, 0.187620),
        ];
        for (reference, test, nv_mean, nv_p99) in pairs {
            let (r, w, h) = load(reference);
            let (t, _, _) = load(test);
            let mut map = flip_map(&r, &t, w, h);
            let mean = map.iter().sum::<f32>() / map.len() as f32;
            map.sort_by(f32::total_cmp);
            let p99 = map[(map.len() as f32 * 0.99) as usize];
            // Measured: means equal to 1e-6, p99s within 0.04 %.
            assert!(
                (mean - nv_mean).abs() < 1e-3 * nv_mean,
                "{reference} vs {test}: mean {mean} against {nv_mean}"
            );
            assert!(
                (p99 - nv_p99).abs() < 5e-3 * nv_p99,
                "{reference} vs {test}: p99 {p99} against {nv_p99}"
            );
        }
    }

    fn flat(v: [f32; 3], n: usize) -> Vec<[f32; 3]> {
        vec![v; n * n]
    }

    #[test]
    fn equal_images_have_no_error_and_black_against_white_the_most() {
        let n = 24;
        let grey = flat([0.5; 3], n);
        assert!(flip_map(&grey, &grey, n, n).iter().all(|e| *e < 1e-4));
        let black_white = flip_map(&flat([0.0; 3], n), &flat([1.0; 3], n), n, n);
        assert!(black_white.iter().all(|e| *e > 0.9), "{}", black_white[0]);
    }

    #[test]
    fn error_grows_with_the_difference_and_a_moved_edge_is_seen() {
        let n = 32;
        let reference = flat([0.5; 3], n);
        let small = flip_map(&reference, &flat([0.52; 3], n), n, n)[n * n / 2];
        let large = flip_map(&reference, &flat([0.7; 3], n), n, n)[n * n / 2];
        assert!(0.0 < small && small < large, "{small} {large}");
        // A vertical edge one pixel apart: error at the edge, none far from it.
        let edge = |at: usize| -> Vec<[f32; 3]> {
            (0..n * n)
                .map(|i| if i % n < at { [0.0; 3] } else { [1.0; 3] })
                .collect()
        };
        let map = flip_map(&edge(16), &edge(17), n, n);
        assert!(map[n * 8 + 16] > 0.3, "at the edge {}", map[n * 8 + 16]);
        assert!(map[n * 8 + 2] < 0.01, "far from it {}", map[n * 8 + 2]);
    }
}
