//! The WGSL helpers every node relies on, run on the GPU over edge-case inputs and
//! compared with an f64 reference in Rust, each with its stated tolerance: the safe
//! helpers (`shaders/shared/safe.wgsl`), cel quantization, both Reinhard forms and the
//! linear-depth inverse for each camera convention, and the noise helpers' integer-free
//! forms against the integer ones (`shaders/shared/noise.wgsl`). The node functions are taken from
//! the node shaders' own text (`shaders/pointwise/` for the pointwise kinds), so the code
//! tested is the code that runs, fused or not.

mod common;

use inkgraph::nodes::{linearize, DepthConvention};
use inkgraph::runtime::{Gpu, ShaderComposer};

/// Runs `body` — WGSL defining `fn eval(x: vec4<f32>) -> vec4<f32>` — on every input
/// on the GPU and returns the outputs.
fn run(body: &str, inputs: &[[f32; 4]]) -> Vec<[f32; 4]> {
    let source = format!(
        "{body}
@group(0) @binding(0) var<storage, read> inputs: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> outputs: array<vec4<f32>>;
@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {{
    if id.x < arrayLength(&inputs) {{
        outputs[id.x] = eval(inputs[id.x]);
    }}
}}"
    );
    let module = ShaderComposer::new()
        .expect("shared modules")
        .compose("tests/numerics.wgsl", &source)
        .unwrap_or_else(|e| panic!("{e}"));
    let gpu = Gpu::headless().unwrap_or_else(|e| panic!("no GPU adapter: {e}"));
    let device = &gpu.device;
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("numerics"),
        source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("numerics"),
        layout: None,
        module: &shader,
        entry_point: Some("cs_main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let bytes = (inputs.len() * 16) as u64;
    let input = wgpu::util::DeviceExt::create_buffer_init(
        device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("numerics.in"),
            contents: bytemuck::cast_slice(inputs),
            usage: wgpu::BufferUsages::STORAGE,
        },
    );
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("numerics.out"),
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let read = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("numerics.read"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("numerics"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups((inputs.len() as u32).div_ceil(64), 1, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &read, 0, bytes);
    gpu.queue.submit([encoder.finish()]);
    read.slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.expect("map"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let data = read.slice(..).get_mapped_range().expect("mapped").to_vec();
    bytemuck::cast_slice(&data).to_vec()
}

/// |got − want| ≤ rel · |want| + abs, and `got` finite.
fn close(got: f32, want: f64, rel: f64, abs: f64) -> bool {
    got.is_finite() && (f64::from(got) - want).abs() <= rel * want.abs() + abs
}

/// Values a helper must survive: zeros, denormals, tiny, ordinary, huge, f32 extremes.
const EDGES: [f32; 14] = [
    0.0, -0.0, 1e-45, 1e-38, 1e-30, 1e-7, 0.5, 1.0, 2.0, 1e7, 1e30, 3.0e38, -1.0, -1e30,
];

#[test]
fn safe_div_matches_f64_and_never_divides_by_less_than_its_floor() {
    let inputs: Vec<[f32; 4]> = EDGES
        .iter()
        .flat_map(|a| EDGES.iter().map(move |b| [*a, *b, 0.0, 0.0]))
        .collect();
    let out = run(
        "#import inkgraph::safe::safe_div
fn eval(x: vec4<f32>) -> vec4<f32> { return vec4<f32>(safe_div(x.x, x.y, 1e-30)); }",
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let (a, b) = (f64::from(i[0]), f64::from(i[1]));
        let sign = if b < 0.0 { -1.0 } else { 1.0 };
        let want = a / (sign * b.abs().max(1e-30));
        // Results beyond f32 overflow to ±Inf in f32 arithmetic as in f64→f32; compare
        // only those f32 can hold. Tolerance: 1 ulp of the division.
        if want.abs() < f64::from(f32::MAX) {
            assert!(
                close(o[0], want, 2.0 * f64::from(f32::EPSILON), 1e-44),
                "{a} / {b}: {} vs {want}",
                o[0]
            );
        }
    }
}

#[test]
fn safe_pow_is_defined_everywhere_and_matches_f64_where_it_matters() {
    let exponents = [0.0f32, -1.0, 1e-7, 0.5, 1.0, 2.2, 48.0, 1e4];
    let inputs: Vec<[f32; 4]> = EDGES
        .iter()
        .flat_map(|b| exponents.iter().map(move |e| [*b, *e, 0.0, 0.0]))
        .collect();
    let out = run(
        "#import inkgraph::safe::safe_pow
fn eval(x: vec4<f32>) -> vec4<f32> { return vec4<f32>(safe_pow(x.x, x.y)); }",
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let (b, e) = (f64::from(i[0]), f64::from(i[1]));
        let want = if e <= 0.0 {
            1.0
        } else if b <= 0.0 {
            0.0
        } else {
            // The helper caps the exponent of 2 at 15.9 (below HALF_MAX) and the result
            // at HALF_MAX.
            (e * b.log2()).min(15.9).exp2().min(65504.0)
        };
        // exp2/log2 on GPUs are approximations: 1e-5 relative (about 2^-17), plus
        // 1e-6 absolute near 0.
        assert!(close(o[0], want, 1e-5, 1e-6), "{b}^{e}: {} vs {want}", o[0]);
    }
}

#[test]
fn safe_normalize_gives_unit_vectors_or_the_fallback_never_nan() {
    let inputs: Vec<[f32; 4]> = EDGES
        .iter()
        .flat_map(|x| [[*x, 0.0, 0.0, 0.0], [*x, *x, *x, 0.0], [*x, 1e-7, -*x, 0.0]])
        .chain([[f32::NAN, 1.0, 0.0, 0.0], [f32::INFINITY, 0.0, 0.0, 0.0]])
        .collect();
    let out = run(
        "#import inkgraph::safe::safe_normalize
fn eval(x: vec4<f32>) -> vec4<f32> { return vec4<f32>(safe_normalize(x.xyz, vec3<f32>(0.0, 0.0, 7.0)), 0.0); }",
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let v = [f64::from(i[0]), f64::from(i[1]), f64::from(i[2])];
        let m = v.iter().fold(0.0f64, |a, c| a.max(c.abs()));
        let want = if !m.is_finite() || m < 1e-30 || v.iter().any(|c| c.is_nan()) {
            [0.0, 0.0, 7.0]
        } else {
            let len = v.iter().map(|c| c * c).sum::<f64>().sqrt();
            [v[0] / len, v[1] / len, v[2] / len]
        };
        for c in 0..3 {
            // inverseSqrt is approximate on GPUs: 2e-6 absolute on unit components.
            assert!(close(o[c], want[c], 0.0, 2e-6), "{v:?}: {o:?} vs {want:?}");
        }
    }
}

#[test]
fn store_color_turns_non_finite_into_zero_and_clamps_to_half_float() {
    let inputs = [
        [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30],
        [-1e30, 65504.0, 0.25, -0.0],
    ];
    let out = run(
        "#import inkgraph::safe::store_color
fn eval(x: vec4<f32>) -> vec4<f32> { return store_color(x); }",
        &inputs,
    );
    assert_eq!(out[0], [0.0, 0.0, 0.0, 65504.0]);
    assert_eq!(out[1], [-65504.0, 65504.0, 0.25, 0.0]);
}

#[test]
fn cel_quantize_gives_exact_levels_and_n_dot_l_of_one_is_the_top_level() {
    let source =
        std::fs::read_to_string(common::root().join("shaders/pointwise/cel_quantize.wgsl"))
            .expect("shader");
    let quantize = common::wgsl_function(&source, "quantize");
    let mut inputs = Vec::new();
    for n in [1.0f32, 2.0, 3.0, 5.0, 8.0] {
        for x in [
            -1.0f32, 0.0, 1e-7, 0.2, 0.3333333, 0.5, 0.9999999, 1.0, 1.5, 1e30,
        ] {
            inputs.push([x, n, 0.0, 0.0]);
        }
    }
    let out = run(
        &format!("{quantize}\nfn eval(x: vec4<f32>) -> vec4<f32> {{ return vec4<f32>(quantize(x.x, x.y)); }}"),
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let (x, n) = (f64::from(i[0]), f64::from(i[1]));
        let want = if n < 1.5 {
            0.0
        } else {
            (x.clamp(0.0, 1.0) * n).floor().min(n - 1.0) / (n - 1.0)
        };
        // Exact: k / (n − 1) for whole k, one rounding.
        assert!(
            close(o[0], want, f64::from(f32::EPSILON), 0.0),
            "quantize({x}, {n}) = {} vs {want}",
            o[0]
        );
        if x >= 1.0 && n >= 2.0 {
            assert_eq!(o[0], 1.0, "a head-on face reaches the top level, not above");
        }
    }
}

#[test]
fn both_reinhard_forms_match_f64_map_the_white_point_to_one_and_stay_finite() {
    let source = std::fs::read_to_string(common::root().join("shaders/pointwise/tone_map.wgsl"))
        .expect("shader");
    let reinhard = common::wgsl_function(&source, "reinhard");
    let params = common::wgsl_struct(&source, "Params");
    let mut inputs = Vec::new();
    for white in [1e-30f32, 1e-6, 0.5, 1.0, 1.3, 4.0, 1e6] {
        for extended in [0.0f32, 1.0] {
            for c in [0.0f32, 1e-6, 0.25, 1.0, white, 3.0, 1e4, 3e38, -1.0] {
                inputs.push([c, white, extended, 0.0]);
            }
        }
    }
    let out = run(
        &format!(
            "#import inkgraph::safe::HALF_MAX
{params}
{reinhard}
fn eval(x: vec4<f32>) -> vec4<f32> {{
    var params: Params;
    params.white = x.y;
    params.extended = x.z;
    return vec4<f32>(reinhard(params, x.x));
}}"
        ),
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let (c, w, extended) = (
            f64::from(i[0]).clamp(0.0, 65504.0),
            f64::from(i[1]),
            i[2] > 0.5,
        );
        let factor = if extended {
            1.0 + c / (w * w)
        } else {
            1.0 + 1.0 / w
        };
        let want = (c / (1.0 + c) * factor.min(65504.0)).min(65504.0);
        // A few f32 roundings of t·factor: 1e-6 relative.
        assert!(
            close(o[0], want, 1e-6, 1e-12),
            "c {c} W {w} extended {extended}: {} vs {want}",
            o[0]
        );
        // Light is clamped to HALF_MAX before the curve, so a white point above it
        // cannot be reached (W = 1e6 maps to 0.99999).
        if i[0] == i[1] && (1e-6..=65504.0).contains(&w) {
            assert!(
                (o[0] - 1.0).abs() < 1e-5,
                "white point {w} maps to {}",
                o[0]
            );
        }
    }
}

#[test]
fn linear_depth_inverts_every_camera_convention_like_the_f64_reference() {
    let source =
        std::fs::read_to_string(common::root().join("shaders/linear_depth.wgsl")).expect("shader");
    let body = common::wgsl_function(&source, "linearize");
    let conventions: Vec<DepthConvention> = [(0.1f32, 10.0f32), (1.0, 1e6), (1e-3, 1e3)]
        .into_iter()
        .flat_map(|(near, far)| {
            [(false, false), (false, true), (true, false), (true, true)].map(
                |(orthographic, reversed)| DepthConvention {
                    near,
                    far,
                    orthographic,
                    reversed,
                },
            )
        })
        .collect();
    let mut inputs = Vec::new();
    for c in &conventions {
        for d in [0.0f32, 1e-7, 0.25, 0.5, 0.9, 0.999999, 1.0, -1.0, 2.0] {
            inputs.push([
                d,
                c.near,
                c.far,
                (u8::from(c.orthographic) + 2 * u8::from(c.reversed)) as f32,
            ]);
        }
    }
    let out = run(
        &format!(
            "#import inkgraph::safe::safe_div
struct FrameLike {{ depth_range: vec4<f32> }}
var<private> frame: FrameLike;
{body}
fn eval(x: vec4<f32>) -> vec4<f32> {{
    let flags = u32(x.w);
    frame.depth_range = vec4<f32>(x.y, x.z, f32(flags & 1u), f32(flags >> 1u));
    return vec4<f32>(linearize(x.x));
}}"
        ),
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let flags = i[3] as u8;
        let c = DepthConvention {
            near: i[1],
            far: i[2],
            orthographic: flags & 1 == 1,
            reversed: flags & 2 == 2,
        };
        // The f64 inverse of each convention's depth (linear_depth.rs's table).
        let (n, f, d) = (
            f64::from(c.near),
            f64::from(c.far),
            f64::from(i[0]).clamp(0.0, 1.0),
        );
        let (near_w, far_w) = if c.reversed {
            (d, 1.0 - d)
        } else {
            (1.0 - d, d)
        };
        let want = if c.orthographic {
            n + far_w * (f - n)
        } else {
            n / (near_w + far_w * n / f)
        };
        // f32 evaluation of the same form: a few ulps of the result.
        assert!(
            close(o[0], want, 8.0 * f64::from(f32::EPSILON), 0.0),
            "{c:?} d {d}: {} vs {want}",
            o[0]
        );
        // And the CPU mirror agrees with the GPU to the bit but for rounding order.
        let cpu = linearize(i[0], c);
        assert!(
            close(o[0], f64::from(cpu), 4.0 * f64::from(f32::EPSILON), 0.0),
            "{c:?} d {d}: GPU {} CPU {cpu}",
            o[0]
        );
    }
}

#[test]
fn blinn_phong_matches_f64_from_head_on_to_grazing_and_behind() {
    let mut inputs = Vec::new();
    // Light at angle a from the normal (in the xz plane), view along the normal.
    for a_deg in [0.0f32, 10.0, 45.0, 89.9, 90.0, 120.0, 180.0] {
        for exponent in [0.0f32, 1.0, 48.0, 1e4] {
            inputs.push([a_deg.to_radians(), exponent, 0.0, 0.0]);
        }
    }
    let out = run(
        "#import inkgraph::shading::blinn_phong
fn eval(x: vec4<f32>) -> vec4<f32> {
    let l = vec3<f32>(sin(x.x), 0.0, cos(x.x));
    return vec4<f32>(blinn_phong(vec3<f32>(0.0, 0.0, 1.0), l, vec3<f32>(0.0, 0.0, 1.0), x.y));
}",
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let (a, e) = (f64::from(i[0]), f64::from(i[1]));
        // h is halfway between l and v: n·h = cos(a / 2); 0 once the light is behind.
        let want = if a.cos() <= 0.0 {
            0.0
        } else if e <= 0.0 {
            1.0
        } else {
            ((a / 2.0).cos().powf(e)).min(65504.0)
        };
        // sin/cos of the f32 angle and exp2/log2: 2e-5 relative + 1e-6 absolute.
        assert!(
            close(o[0], want, 2e-5, 1e-6),
            "angle {a} exponent {e}: {} vs {want}",
            o[0]
        );
    }
}

#[test]
fn the_papers_slope_bias_grows_toward_grazing_light_and_never_drops_below_its_floor() {
    let source = std::fs::read_to_string(common::root().join("shaders/pointwise/shadow_map.wgsl"))
        .expect("shader");
    let bias = common::wgsl_function(&source, "slope_bias");
    let mut inputs = Vec::new();
    for n_dot_l in [-1.0f32, 0.0, 1e-6, 0.3, 0.999, 1.0, 2.0] {
        for (scale, least) in [(0.01f32, 0.001f32), (0.0, 0.0), (1.0, 0.5)] {
            inputs.push([n_dot_l, scale, least, 0.0]);
        }
    }
    let out = run(
        &format!("{bias}\nfn eval(x: vec4<f32>) -> vec4<f32> {{ return vec4<f32>(slope_bias(x.x, x.y, x.z)); }}"),
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let (c, scale, least) = (f64::from(i[0]), f64::from(i[1]), f64::from(i[2]));
        let want = (scale * (1.0 - c.clamp(0.0, 1.0))).max(least);
        assert!(
            close(o[0], want, 2.0 * f64::from(f32::EPSILON), 1e-9),
            "n·l {c}: {} vs {want}",
            o[0]
        );
    }
}

#[test]
fn wrap_whole_is_the_euclidean_remainder_up_to_its_range() {
    // Whole numbers around the multiples of each period, the negatives, and the ends of
    // the range (|t| + period ≤ 2^24), where a float quotient rounds.
    let mut inputs = Vec::new();
    for period in [1.0f32, 3.0, 7.0, 512.0, 1000.0, 16384.0] {
        let top = 16_777_216.0 - period;
        let mut ts = vec![0.0f32, 1.0, period - 1.0, top, top - 1.0];
        for k in [1.0f32, 2.0, 3.0, 1000.0, 4097.0, (top / period).floor()] {
            for d in [-1.0f32, 0.0, 1.0] {
                ts.push(k * period + d);
            }
        }
        ts.extend((0..50).map(|i| ((i * 2_654_435_761u64) % 16_000_000) as f32));
        for t in ts.into_iter().filter(|t| t.abs() + period <= 16_777_216.0) {
            inputs.push([t, period, 0.0, 0.0]);
            inputs.push([-t, period, 0.0, 0.0]);
        }
    }
    let out = run(
        "#import inkgraph::noise::wrap_whole
fn eval(x: vec4<f32>) -> vec4<f32> { return vec4<f32>(wrap_whole(x.xx, x.yy), 0.0, 0.0); }",
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        let want = (i[0] as i64).rem_euclid(i[1] as i64) as f32;
        assert_eq!(o[0], want, "{} wrapped by {}", i[0], i[1]);
    }
}

#[test]
fn row_noise_is_value_noise_on_whole_rows_bit_for_bit() {
    // Pencil strokes k take row 7k: small, negative and large k (past 2^24 / 7 the row
    // itself rounds, as it does for value_noise), at lattice points and between them.
    let mut inputs = Vec::new();
    for k in [0.0f32, 1.0, -1.0, 5.0, -37.0, 1e5, -2.5e6, 3e6, 1e7, -1e9] {
        for x in [
            0.0f32,
            0.25,
            0.5,
            0.999,
            1.0,
            -0.5,
            -3.75,
            1e3 + 0.3,
            -7e4 - 0.6,
            1048575.5,
            3e6 + 0.5,
        ] {
            inputs.push([x, k * 7.0, 0.0, 0.0]);
        }
    }
    let out = run(
        "#import inkgraph::noise::{row_noise, value_noise}
fn eval(x: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(row_noise(x.x, x.y, 20u), value_noise(x.xy, vec2<i32>(1 << 20)), 0.0, 0.0);
}",
        &inputs,
    );
    for (i, o) in inputs.iter().zip(&out) {
        assert!((0.0..=1.0).contains(&o[1]), "value_noise({i:?}) = {}", o[1]);
        assert_eq!(
            o[0].to_bits(),
            o[1].to_bits(),
            "at {i:?}: row {} vs value {}",
            o[0],
            o[1]
        );
    }
}
