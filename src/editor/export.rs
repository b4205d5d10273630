//! What leaves the editor: exports of a still or of the clip's frames, rendered on the
//! preview worker through the same steps as `inkgraph render`, and the command line that
//! reproduces the view. Separate from [`super::app`], which draws the frame.

use std::path::PathBuf;
use std::sync::Arc;

use super::app::EditorApp;
use super::preview::{Export, Shot};

impl EditorApp {
    /// The `inkgraph render` command line that reproduces the current view: the saved
    /// file plus a `--set` for each parameter changed since, and the clip and time shown.
    pub fn command_line(&self) -> String {
        let state = self.timeline.state();
        let clip = state
            .clip
            .as_deref()
            .map(|name| (name, state.time, state.fps));
        self.session.command_line(self.catalog, clip)
    }

    /// Renders the graph at `size`, supersampled `supersample`×, to `path` through the
    /// same steps as `inkgraph render`, the model posed as the preview shows it.
    pub fn export(&mut self, path: PathBuf, size: (u32, u32), supersample: u32) {
        let shot = Shot::Still(self.timeline.pose());
        self.start_export(path, size, supersample, shot);
    }

    /// Renders every frame of the clip shown (1 to N at the timeline's rate) to `path`
    /// numbered as `inkgraph render --frames` numbers it (the last run of `#`, or
    /// `_0001` before the extension), as [`EditorApp::export`] renders a still.
    pub fn export_frames(&mut self, path: PathBuf, size: (u32, u32), supersample: u32) {
        let Some(pose) = self.timeline.pose() else {
            self.message = Some(("cannot export frames: choose a clip".to_string(), true));
            return;
        };
        let shot = Shot::Frames {
            clip: pose.clip,
            fps: pose.fps,
            count: self.timeline.frames(),
        };
        self.start_export(path, size, supersample, shot);
    }

    /// Stops the running export before its next frame; the frames written stay.
    pub fn cancel_export(&mut self) {
        self.link.cancel_export();
    }

    fn start_export(&mut self, path: PathBuf, size: (u32, u32), supersample: u32, shot: Shot) {
        match self.session.checked_graph(self.catalog) {
            Ok(graph) => self.link.export(Export {
                graph,
                size,
                supersample,
                path,
                shot,
                cancel: Arc::default(),
            }),
            Err(d) => {
                self.message = Some((
                    format!(
                        "cannot export: {}",
                        d.first().map(|d| d.to_string()).unwrap_or_default()
                    ),
                    true,
                ))
            }
        }
    }

    /// Waits for an export to finish (tests).
    pub fn wait_export(&mut self) {
        let notices = self.link.wait_export(&self.session.doc);
        self.hear(notices);
    }
}
