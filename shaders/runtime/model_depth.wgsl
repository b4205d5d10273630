// inkgraph runtime shader (no node kind): the camera's depth of the model, drawn once a
// frame (`PassContext::model_depth`) with the G-buffer's transform, for the passes that
// then draw the model again under an `Equal` test to shade its pixels only.
#import inkgraph::frame::{ModelVertex, model_vertex}

@vertex
fn vs_model_depth(@location(0) position: vec3<f32>) -> ModelVertex {
    return model_vertex(position);
}
