//! The camera gestures on the large preview: orbit, pan and dolly, and the `iso view`
//! reset. Separate because the camera has no state of its own in the editor: it is the
//! scene node's `rotate` and `translate` parameters, and each gesture is an edit of
//! them (a drag is one undo step).

use crate::graph::edit::Edit;
use crate::graph::{Catalog, Value};

use super::app::{set_param, EditorApp};

impl EditorApp {
    /// The scene node's id, if the graph has one.
    fn scene_node(&self) -> Option<String> {
        self.session
            .doc
            .nodes
            .iter()
            .find(|(_, n)| n.kind == "scene")
            .map(|(id, _)| id.clone())
    }

    /// The scene node's `name` parameter as a vector (zero when unset or not one).
    fn scene_vec3(&self, scene: &str, name: &str) -> [f32; 3] {
        let spec = self.catalog.spec("scene").and_then(|s| s.param(name));
        self.session.doc.nodes[scene]
            .params
            .get(name)
            .zip(spec)
            .and_then(|(v, s)| crate::graph::check_value(s, v).ok())
            .map_or([0.0; 3], |v| match v {
                Value::Vec3(v) => v,
                _ => [0.0; 3],
            })
    }

    /// Orbit (drag), pan (Shift or secondary drag) and dolly (scroll, perspective camera)
    /// through the scene node's `rotate` and `translate` parameters.
    pub(super) fn camera_gestures(&mut self, ui: &egui::Ui, response: &egui::Response) {
        let Some(scene) = self.scene_node() else {
            return;
        };
        if response.dragged() {
            let d = response.drag_delta();
            let pan = ui.input(|i| i.modifiers.shift)
                || response.dragged_by(egui::PointerButton::Secondary);
            if pan {
                let mut t = self.scene_vec3(&scene, "translate");
                let k = 2.0 / self.options.preview_size as f32;
                t[0] = (t[0] + d.x * k).clamp(-10.0, 10.0);
                t[1] = (t[1] - d.y * k).clamp(-10.0, 10.0);
                self.apply(set_param(&scene, "translate", Value::Vec3(t)), true);
            } else {
                let mut r = self.scene_vec3(&scene, "rotate");
                r[0] = wrap_degrees(r[0] + d.y * 0.5);
                r[1] = wrap_degrees(r[1] + d.x * 0.5);
                self.apply(set_param(&scene, "rotate", Value::Vec3(r)), true);
            }
        }
        if response.drag_stopped() {
            self.session.history.end_drag();
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll.abs() > 0.5 {
                let mut t = self.scene_vec3(&scene, "translate");
                t[2] = (t[2] - scroll * 0.005).clamp(-10.0, 10.0);
                self.apply(set_param(&scene, "translate", Value::Vec3(t)), true);
            }
        }
    }

    /// Back to the isometric camera, no rotation or offset: one undo step.
    pub(super) fn reset_camera(&mut self) {
        if let Some(scene) = self.scene_node() {
            let edit = Edit::Batch(vec![
                set_param(&scene, "camera", Value::Choice("iso")),
                set_param(&scene, "rotate", Value::Vec3([0.0; 3])),
                set_param(&scene, "translate", Value::Vec3([0.0; 3])),
            ]);
            self.apply(edit, false);
        }
    }
}

/// An angle in degrees brought into -180..=180.
fn wrap_degrees(x: f32) -> f32 {
    let mut x = x % 360.0;
    if x > 180.0 {
        x -= 360.0;
    } else if x < -180.0 {
        x += 360.0;
    }
    x
}
