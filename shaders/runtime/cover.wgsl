// inkgraph runtime shader (no node kind): the camera's depth of the model, drawn once a
// frame (`PassContext::cover_depth`) with the G-buffer's transform, for the passes that
// then draw the model again under an `Equal` test to shade its pixels only.
#import inkgraph::frame::{CoverVertex, cover_vertex}

@vertex
fn vs_cover(@location(0) position: vec3<f32>) -> CoverVertex {
    return cover_vertex(position);
}
