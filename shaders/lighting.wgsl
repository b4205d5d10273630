// inkgraph node `lighting`: the paper's §2 light model on the G-buffer; the work is
// `apply` in shaders/pointwise/lighting.wgsl, which a fused pass calls too.
#import inkgraph::fullscreen::{FullscreenVertex, fullscreen_vertex, pixel_of, load_clamped}
#import inkgraph::pointwise::lighting::{Params, apply}

@group(1) @binding(0) var<uniform> params: Params;
@group(1) @binding(1) var albedo_in: texture_2d<f32>;
@group(1) @binding(2) var normal_in: texture_2d<f32>;
@group(1) @binding(3) var position_in: texture_2d<f32>;
@group(1) @binding(4) var shadow_in: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FullscreenVertex {
    return fullscreen_vertex(index);
}

struct Targets {
    @location(0) color: vec4<f32>,
    @location(1) terms: vec4<f32>,
}

@fragment
fn fs_main(in: FullscreenVertex) -> Targets {
    let p = pixel_of(in.clip);
    // Missing shadow input: the runtime binds a 1×1 "lit" texture, hence the clamped load.
    let o = apply(params, p, textureLoad(albedo_in, p, 0), textureLoad(normal_in, p, 0), textureLoad(position_in, p, 0), load_clamped(shadow_in, p));
    var targets: Targets;
    targets.color = o.color;
    targets.terms = o.terms;
    return targets;
}
