// inkgraph shared module: view-space positions rebuilt from the linear view depth at a
// pixel, for passes that read the scene's depth in place of its positions
// (`KindHints::rebuilds_position`: 4 bytes a pixel stored, not 16) and for GL, where the
// scene cannot render 32-bit float positions (`shaders/runtime/float_targets.wgsl`).
#define_import_path inkgraph::rebuild

#import inkgraph::frame::frame

// The view-space point at linear view depth `depth` on the view ray through the centre of
// pixel `p`: what the G-buffer's interpolated position is there, up to rounding. The
// projection's x and y rows inverted at the known view z, in a few operations, not two
// inverse-matrix products a load (an outline rebuilds five a pixel): every camera here
// is glam's `perspective_rh` or `orthographic_rh`, with no skew, whose clip w is
// m[2][3]·z + m[3][3] (−z, or 1), and reversed-Z changes only the z row.
fn view_point_at(p: vec2<i32>, depth: f32) -> vec3<f32> {
    let ndc = vec2<f32>(
        (f32(p.x) + 0.5) * frame.size.z * 2.0 - 1.0,
        1.0 - (f32(p.y) + 0.5) * frame.size.w * 2.0,
    );
    let m = frame.clip_from_view;
    let z = -depth;
    let w = m[2][3] * z + m[3][3];
    let x = (ndc.x * w - m[2][0] * z - m[3][0]) / m[0][0];
    let y = (ndc.y * w - m[2][1] * z - m[3][1]) / m[1][1];
    return vec3<f32>(x, y, z);
}

// The scene's position at pixel `p` (w = coverage) from its linear view depth there, as
// the scene's `depth` output stores it: the far plane's depth off the model gives 0, as
// the scene clears its position target.
fn position_from_depth(p: vec2<i32>, depth: f32) -> vec4<f32> {
    let background = bitcast<u32>(depth) == bitcast<u32>(frame.depth_range.y);
    return select(vec4<f32>(view_point_at(p, depth), 1.0), vec4<f32>(0.0), background);
}
