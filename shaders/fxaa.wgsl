// inkgraph node `fxaa`: FXAA 3.11 quality, preset 12 (T. Lottes, NVIDIA 2011; a port of
// `FxaaPixelShader` of Fxaa3_11.h with FXAA_QUALITY__PRESET 12, luma computed from rgb).
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex}
#import inkgraph::safe::store_color

struct Params {
    subpix: f32,
    edge_threshold: f32,
    edge_threshold_min: f32,
    _pad: f32,
}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var color_in: texture_2d<f32>;
@group(1) @binding(2) var linear_clamp: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

fn tap(uv: vec2<f32>) -> vec4<f32> {
    return textureSampleLevel(color_in, linear_clamp, uv, 0.0);
}

// Perceptual luma of a display-encoded colour (Rec. 601 weights, clamped to [0, 1]).
fn luma(c: vec4<f32>) -> f32 {
    return dot(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(0.299, 0.587, 0.114));
}

fn luma_at(uv: vec2<f32>, offset: vec2<f32>, rcp_frame: vec2<f32>) -> f32 {
    return luma(tap(uv + offset * rcp_frame));
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let rcp_frame = 1.0 / vec2<f32>(textureDimensions(color_in));
    var pos_m = in.clip.xy * rcp_frame;
    let subpix = params.subpix;
    let edge_threshold = params.edge_threshold;
    let edge_threshold_min = params.edge_threshold_min;

    let rgby_m = tap(pos_m);
    let luma_m = luma(rgby_m);
    var luma_s = luma_at(pos_m, vec2<f32>(0.0, 1.0), rcp_frame);
    let luma_e = luma_at(pos_m, vec2<f32>(1.0, 0.0), rcp_frame);
    var luma_n = luma_at(pos_m, vec2<f32>(0.0, -1.0), rcp_frame);
    let luma_w = luma_at(pos_m, vec2<f32>(-1.0, 0.0), rcp_frame);

    let range_max = max(max(luma_n, luma_w), max(luma_e, max(luma_s, luma_m)));
    let range_min = min(min(luma_n, luma_w), min(luma_e, min(luma_s, luma_m)));
    let range = range_max - range_min;
    if range < max(edge_threshold_min, range_max * edge_threshold) {
        return store_color(rgby_m);
    }

    let luma_nw = luma_at(pos_m, vec2<f32>(-1.0, -1.0), rcp_frame);
    let luma_se = luma_at(pos_m, vec2<f32>(1.0, 1.0), rcp_frame);
    let luma_ne = luma_at(pos_m, vec2<f32>(1.0, -1.0), rcp_frame);
    let luma_sw = luma_at(pos_m, vec2<f32>(-1.0, 1.0), rcp_frame);

    // Edge direction from the 3x3 second differences, the centre row counted twice.
    let luma_ns = luma_n + luma_s;
    let luma_we = luma_w + luma_e;
    let subpix_rcp_range = 1.0 / range;
    let subpix_nswe = luma_ns + luma_we;
    let edge_horz1 = -2.0 * luma_m + luma_ns;
    let edge_vert1 = -2.0 * luma_m + luma_we;
    let luma_nese = luma_ne + luma_se;
    let luma_nwne = luma_nw + luma_ne;
    let edge_horz2 = -2.0 * luma_e + luma_nese;
    let edge_vert2 = -2.0 * luma_n + luma_nwne;
    let luma_nwsw = luma_nw + luma_sw;
    let luma_swse = luma_sw + luma_se;
    let edge_horz4 = abs(edge_horz1) * 2.0 + abs(edge_horz2);
    let edge_vert4 = abs(edge_vert1) * 2.0 + abs(edge_vert2);
    let edge_horz3 = -2.0 * luma_w + luma_nwsw;
    let edge_vert3 = -2.0 * luma_s + luma_swse;
    let edge_horz = abs(edge_horz3) + edge_horz4;
    let edge_vert = abs(edge_vert3) + edge_vert4;

    let subpix_nwswnese = luma_nwsw + luma_nese;
    var length_sign = rcp_frame.x;
    let horz_span = edge_horz >= edge_vert;
    let subpix_a = subpix_nswe * 2.0 + subpix_nwswnese;
    if !horz_span {
        luma_n = luma_w;
        luma_s = luma_e;
    } else {
        length_sign = rcp_frame.y;
    }
    let subpix_b = subpix_a * (1.0 / 12.0) - luma_m;

    let gradient_n = luma_n - luma_m;
    let gradient_s = luma_s - luma_m;
    var luma_nn = luma_n + luma_m;
    let luma_ss = luma_s + luma_m;
    let pair_n = abs(gradient_n) >= abs(gradient_s);
    let gradient = max(abs(gradient_n), abs(gradient_s));
    if pair_n {
        length_sign = -length_sign;
    }
    let subpix_c = clamp(abs(subpix_b) * subpix_rcp_range, 0.0, 1.0);

    // Step half a texel across the edge, then search both ways along it.
    var pos_b = pos_m;
    var off_np: vec2<f32>;
    if horz_span {
        off_np = vec2<f32>(rcp_frame.x, 0.0);
        pos_b.y += length_sign * 0.5;
    } else {
        off_np = vec2<f32>(0.0, rcp_frame.y);
        pos_b.x += length_sign * 0.5;
    }
    var pos_n = pos_b - off_np;
    var pos_p = pos_b + off_np;
    let subpix_d = -2.0 * subpix_c + 3.0;
    var luma_end_n = luma(tap(pos_n));
    let subpix_e = subpix_c * subpix_c;
    var luma_end_p = luma(tap(pos_p));
    if !pair_n {
        luma_nn = luma_ss;
    }
    let gradient_scaled = gradient * 0.25;
    let luma_mm = luma_m - luma_nn * 0.5;
    let subpix_f = subpix_d * subpix_e;
    let luma_mlt_zero = luma_mm < 0.0;
    luma_end_n -= luma_nn * 0.5;
    luma_end_p -= luma_nn * 0.5;
    var done_n = abs(luma_end_n) >= gradient_scaled;
    var done_p = abs(luma_end_p) >= gradient_scaled;
    if !done_n {
        pos_n -= off_np * 1.5;
    }
    if !done_p {
        pos_p += off_np * 1.5;
    }
    // The remaining steps of preset 12: 2, 4, 12 texels.
    let steps = array<f32, 3>(2.0, 4.0, 12.0);
    for (var i = 0; i < 3; i++) {
        if done_n && done_p {
            break;
        }
        if !done_n {
            luma_end_n = luma(tap(pos_n)) - luma_nn * 0.5;
        }
        if !done_p {
            luma_end_p = luma(tap(pos_p)) - luma_nn * 0.5;
        }
        done_n = abs(luma_end_n) >= gradient_scaled;
        done_p = abs(luma_end_p) >= gradient_scaled;
        if !done_n {
            pos_n -= off_np * steps[i];
        }
        if !done_p {
            pos_p += off_np * steps[i];
        }
    }

    var dst_n = pos_m.x - pos_n.x;
    var dst_p = pos_p.x - pos_m.x;
    if !horz_span {
        dst_n = pos_m.y - pos_n.y;
        dst_p = pos_p.y - pos_m.y;
    }
    let good_span_n = (luma_end_n < 0.0) != luma_mlt_zero;
    let good_span_p = (luma_end_p < 0.0) != luma_mlt_zero;
    let span_length_rcp = 1.0 / (dst_p + dst_n);
    let direction_n = dst_n < dst_p;
    let dst = min(dst_n, dst_p);
    let good_span = select(good_span_p, good_span_n, direction_n);
    let subpix_g = subpix_f * subpix_f;
    let pixel_offset = dst * (-span_length_rcp) + 0.5;
    let subpix_h = subpix_g * subpix;
    let pixel_offset_good = select(0.0, pixel_offset, good_span);
    let pixel_offset_subpix = max(pixel_offset_good, subpix_h);
    if !horz_span {
        pos_m.x += pixel_offset_subpix * length_sign;
    } else {
        pos_m.y += pixel_offset_subpix * length_sign;
    }
    return store_color(tap(pos_m));
}
