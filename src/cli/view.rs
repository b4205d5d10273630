//! The warning `render` gives when the model covers no pixel: in-range values of the
//! scene node (a translation, a perspective camera inside the model) can move it out of
//! the frame, and the image is the background alone, written with exit 0.

use inkgraph::graph::{default_value, to_document_value, Graph, Node};
use inkgraph::runtime::{Renderer, RuntimeError};

/// The scene parameters that place the model in the frame, in the order they are
/// blamed: the one that moves it first, then the camera's.
const PLACING: [&str; 5] = ["translate", "camera", "rotate", "fov", "framing"];

/// `None` while the graph's scene node shows the model in a `width`×`height` frame
/// (or there is no single scene node to ask); else the warning, naming the first
/// parameter set off its default whose default alone brings the model back.
pub fn out_of_view(
    renderer: &Renderer,
    graph: &Graph,
    (width, height): (u32, u32),
) -> Result<Option<String>, RuntimeError> {
    let live = graph.live_nodes();
    let scenes: Vec<&Node> = graph
        .nodes
        .values()
        .filter(|n| live.contains(&n.id) && n.spec.kind == "scene")
        .collect();
    let [scene] = scenes.as_slice() else {
        return Ok(None);
    };
    if renderer.model_in_view(scene, width, height)? != Some(false) {
        return Ok(None);
    }
    let blank = "the model covers no pixel of the frame: the image is the background only";
    for name in PLACING {
        let Some(spec) = scene.spec.param(name) else {
            continue;
        };
        let default = default_value(&spec.ty);
        let value = scene.params.get(name);
        if *value == default {
            continue;
        }
        let mut moved_back = (*scene).clone();
        moved_back.params.set(name, default.clone());
        // A camera the reset value cannot set up (no file camera) brings nothing back.
        if renderer
            .model_in_view(&moved_back, width, height)
            .ok()
            .flatten()
            == Some(true)
        {
            return Ok(Some(format!(
                "{blank}; {}.{name} = {} moves it out of view (at its default, {}, it shows)",
                scene.id,
                to_document_value(value),
                to_document_value(&default)
            )));
        }
    }
    Ok(Some(format!(
        "{blank}; its camera ({}) does not look at it",
        PLACING
            .iter()
            .map(|p| format!("{}.{p}", scene.id))
            .collect::<Vec<_>>()
            .join(", ")
    )))
}
