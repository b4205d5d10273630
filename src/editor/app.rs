//! The editor's state and its frame: [`EditorApp`] is a composition of the session (the
//! document as a file), the preview link (the worker and its answers), the timeline
//! (the model's clip and time), the shader watch, the graph view and the window, and
//! [`EditorApp::show`] draws one frame from them.
//! The graph document is the only source of truth; every change goes through
//! [`History::apply`](crate::graph::edit::History::apply) as an [`Edit`], and the graph
//! view and the previews are rebuilt from the document. The panels, dialogs, keys and
//! file commands live in the sibling files named for them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Duration;

use egui::Pos2;

use crate::graph::edit::{canonical_ron, Edit};
use crate::graph::{Endpoint, GraphDocument, Value};
use crate::nodes::registry;
use crate::runtime::{FrameStats, Image};
use crate::scene::{load_model, Model};
use egui_wgpu::RenderState;

pub use super::browser::{Browse, ExportSettings};
pub use super::window::{headless_render_state, run, run_benchmark, WINDOW_SIZE};

use super::dialogs::Dialog;
use super::files;
use super::graph_view::{self, GraphView};
use super::keys;
use super::preview_link::{Notice, PreviewLink};
use super::problems::Problems;
use super::session::{read_document, ReadDocument, Session};
use super::shader_watch::ShaderWatch;
use super::timeline::Timeline;
pub use super::timeline::TimelineState;
use super::window::Window;

/// How the editor starts.
#[derive(Clone, Debug)]
pub struct EditorOptions {
    /// The graph file to open; `None` = the embedded default look, untitled.
    pub graph: Option<PathBuf>,
    /// The model file; `None` = the embedded procedural scene.
    pub model: Option<PathBuf>,
    /// Side of the large preview in pixels.
    pub preview_size: u32,
    /// Side of each node's thumbnail in pixels.
    pub thumbnail_size: u32,
    /// Where the recent-files list lives.
    pub config_dir: PathBuf,
    /// Where untitled autosaves live.
    pub data_dir: PathBuf,
    /// How often unsaved work is written to the autosave file.
    pub autosave_every: Duration,
    /// Show costs (state and GPU time on nodes, frame time in the status bar). Snapshot
    /// tests turn them off: they vary from run to run.
    pub timings: bool,
    /// A shaders folder to read WGSL from and watch (hot reload); `None` = the
    /// embedded shaders only.
    pub shaders: Option<PathBuf>,
}

impl Default for EditorOptions {
    fn default() -> Self {
        let (config_dir, data_dir) = files::user_dirs();
        EditorOptions {
            graph: None,
            model: None,
            preview_size: 384,
            thumbnail_size: 64,
            config_dir,
            data_dir,
            autosave_every: Duration::from_secs(5),
            timings: true,
            shaders: None,
        }
    }
}

/// Why the editor could not start.
#[derive(Debug, thiserror::Error)]
pub enum EditorError {
    /// The graph file cannot be read or parsed at all (File → Open shows it; a file
    /// with validation problems opens, with the problems shown on their nodes).
    #[error("{0}")]
    Graph(String),
    /// The model file cannot be loaded.
    #[error("{0}")]
    Model(String),
    /// The window could not be opened.
    #[error("cannot open the editor window: {0}")]
    Window(String),
    /// No GPU device for a headless editor (tests).
    #[error("no GPU device for the editor: {0}")]
    Gpu(String),
}

/// The editor's state. [`EditorApp::show`] draws one frame into any [`egui::Ui`] (the
/// window's, or a test harness's).
pub struct EditorApp {
    pub(super) options: EditorOptions,
    pub(super) catalog: &'static crate::nodes::Registry,
    /// The document, its history and its file.
    pub(super) session: Session,
    /// The preview worker and what it sent back.
    pub(super) link: PreviewLink,
    /// The model's clip and time.
    pub(super) timeline: Timeline,
    /// Shader hot reload.
    pub(super) shaders: ShaderWatch,
    /// The snarl view of the document.
    pub(super) view: GraphView,
    /// The selected nodes: the only selection (see [`super::selection`]).
    pub(super) selected: BTreeSet<String>,
    /// Where a Shift+drag box selection started (screen), while it is dragged.
    pub(super) box_origin: Option<Pos2>,
    /// The socket shown in the large preview.
    pub(super) previewed: Endpoint,
    /// The document's problems, recomputed after every change.
    pub(super) problems: Problems,
    /// The status bar's message and whether it is an error.
    pub(super) message: Option<(String, bool)>,
    /// What the message reports, where that can go away: it is cleared when the cause
    /// is fixed (while the message is still the one shown).
    pub(super) message_cause: Option<(Cause, String)>,
    /// The search popup (Space / Shift+A): its screen and graph positions.
    pub(super) search: Option<(Pos2, Pos2)>,
    /// The keys window (F1) is open.
    pub(super) show_keys: bool,
    /// Node thumbnails are rendered and shown (View → Thumbnails).
    pub(super) show_thumbnails: bool,
    /// The Ctrl+right-drag stroke that cuts wires (screen), while it is drawn.
    pub(super) cut: Option<Vec<Pos2>>,
    /// The node being dragged alone, to insert into the wire it is dropped on.
    pub(super) dragged_node: Option<String>,
    /// The wire the node being dragged would be inserted into if dropped now, lit in
    /// the last frame: (its output end, its input end).
    pub(super) insertion_hint: Option<(Endpoint, Endpoint)>,
    pub(super) dialog: Option<Dialog>,
    /// The file browser (open, save as, model, export, `Path` parameters).
    pub(super) browser: egui_file_dialog::FileDialog,
    pub(super) window: Window,
    /// Where the large preview was drawn in the last frame.
    pub(super) preview_rect: egui::Rect,
}

/// What a status-bar message reports, where its cause can be fixed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Cause {
    /// A problem of the document: cleared when the document no longer has it.
    Problem,
    /// The preview failed to render: cleared when a preview renders.
    Preview,
}

/// The edit that sets `node.param` to `value`.
pub(super) fn set_param(node: &str, param: &str, value: Value) -> Edit {
    Edit::SetParam {
        node: node.to_string(),
        param: param.to_string(),
        value,
    }
}

impl EditorApp {
    /// Opens the graph and model of `options` and starts the preview worker on the
    /// device of `render_state` (the window's, or a test harness's), which must have
    /// been requested with [`Gpu::device_descriptor`](crate::runtime::Gpu::device_descriptor).
    pub fn new(
        options: EditorOptions,
        render_state: RenderState,
    ) -> Result<EditorApp, EditorError> {
        // A file that cannot be read or parsed does not stop the editor: it opens on the
        // default look, untitled (so nothing is saved over the file), with the reason
        // shown, as File → Open shows it.
        let (opened, unopened) = match options.graph.as_deref().map(read_document) {
            Some(Ok(read)) => (Some(read), None),
            Some(Err(e)) => (None, Some(e)),
            None => (None, None),
        };
        let file = opened.as_ref().and(options.graph.clone());
        let (doc, saved, note) = match opened {
            Some(ReadDocument { doc, saved, note }) => (doc, saved, note),
            None => {
                let (doc, saved) = default_document();
                (doc, saved, None)
            }
        };
        let model = load(options.model.as_deref())?;
        let timeline = Timeline::new(clips_of(&model));
        let link = PreviewLink::start(render_state, model);
        let recovered = files::recoverable_autosave(options.graph.as_deref(), &options.data_dir);
        let previewed = graph_view::output_of(&doc).unwrap_or(Endpoint {
            node: String::new(),
            socket: String::new(),
        });
        let mut app = EditorApp {
            catalog: registry(),
            session: Session::new(doc, saved, file, options.model.clone(), &options.config_dir),
            link,
            timeline,
            shaders: ShaderWatch::new(options.shaders.clone()),
            view: GraphView::default(),
            selected: BTreeSet::new(),
            box_origin: None,
            previewed,
            problems: Problems::default(),
            message: None,
            message_cause: None,
            search: None,
            show_keys: false,
            show_thumbnails: true,
            cut: None,
            dragged_node: None,
            insertion_hint: None,
            dialog: recovered.map(|(autosave, text)| Dialog::Recover { autosave, text }),
            browser: super::browser::file_browser(),
            window: Window::default(),
            preview_rect: egui::Rect::NOTHING,
            options,
        };
        if let Some(file) = app.session.file.clone() {
            app.remember(&file);
        }
        app.view.fit_requested = Some(graph_view::Fit::Legible);
        app.check_shaders();
        app.refresh();
        app.restore_state();
        if let Some(e) = unopened {
            app.message = Some((
                format!("{e} (not opened: this is the default look, untitled)"),
                true,
            ));
        }
        if let Some(note) = note {
            app.message = Some((note, false));
        }
        Ok(app)
    }

    /// Looks at the watched shaders folder now; when any file changed since the last
    /// look, sends all its WGSL to the worker, which swaps pipelines only if every
    /// shader composes (else the error is shown and the last good ones keep running).
    /// Called a few times a second while the window is open.
    pub fn check_shaders(&mut self) {
        if let Some(overrides) = self.shaders.look() {
            self.link.set_shaders(overrides);
        }
    }

    /// The last shader reload's error, if the current shaders do not compose.
    pub fn shader_error(&self) -> Option<&str> {
        self.shaders.error.as_deref()
    }

    /// The graph document being edited.
    pub fn document(&self) -> &GraphDocument {
        &self.session.doc
    }

    /// The file being edited, `None` when untitled.
    pub fn file(&self) -> Option<&Path> {
        self.session.file.as_deref()
    }

    /// The last large preview received (the last good frame while the graph has
    /// problems), read back from its texture: what egui shows, for tests.
    pub fn preview_image(&self) -> Option<Image> {
        self.link.read(self.link.preview.as_ref()?)
    }

    /// The node thumbnails received, by node id.
    pub fn thumbnail_ids(&self) -> Vec<String> {
        self.link.thumbnails.keys().cloned().collect()
    }

    /// From receiving the last preview request to its image, in milliseconds (the
    /// status bar's "change to preview").
    pub fn latency_ms(&self) -> Option<f64> {
        self.link.latency_ms
    }

    /// The statistics of the last preview frame (states and GPU times per node).
    pub fn frame_stats(&self) -> Option<&FrameStats> {
        self.link.stats.as_ref()
    }

    /// Whether the worker is still answering the last request (the UI goes on drawing
    /// meanwhile).
    pub fn rendering(&self) -> bool {
        self.link.rendering()
    }

    /// The thumbnail of a node, read back from its texture (tests).
    pub fn thumbnail(&self, id: &str) -> Option<Image> {
        self.link.read(self.link.thumbnails.get(id)?)
    }

    /// Problems shown on each node, by node id.
    pub fn node_problems(&self) -> &BTreeMap<String, Vec<String>> {
        &self.problems.nodes
    }

    /// The message in the status bar and whether it is an error.
    pub fn message(&self) -> Option<(&str, bool)> {
        self.message.as_ref().map(|(m, e)| (m.as_str(), *e))
    }

    /// The selected nodes.
    pub fn selection(&self) -> &BTreeSet<String> {
        &self.selected
    }

    /// Whether a dialog asks to restore an autosave.
    pub fn offers_recovery(&self) -> bool {
        matches!(self.dialog, Some(Dialog::Recover { .. }))
    }

    /// Whether the document differs from the file.
    pub fn is_dirty(&mut self) -> bool {
        self.session.is_dirty(self.catalog)
    }

    /// The window title: the file name, `*` when there are unsaved changes, and why it is
    /// read-only where it is (a newer format version).
    pub fn title(&mut self) -> String {
        let name = self.session.name();
        let star = if self.is_dirty() { "*" } else { "" };
        let read_only = match self.session.newer_version {
            Some(version) => format!(" (read-only: format version {version})"),
            None => String::new(),
        };
        format!("{name}{star}{read_only} — inkgraph")
    }

    /// Applies an edit through the history; a refused edit shows its reason.
    pub fn apply(&mut self, edit: Edit, dragging: bool) -> bool {
        let session = &mut self.session;
        match session
            .history
            .apply(edit, dragging, &mut session.doc, self.catalog)
        {
            Ok(diagnostics) => {
                self.changed();
                self.message = diagnostics.first().map(|d| (d.to_string(), false));
                self.message_cause = self
                    .message
                    .as_ref()
                    .filter(|(text, _)| self.problems.texts.contains(text))
                    .map(|(text, _)| (Cause::Problem, text.clone()));
                true
            }
            Err(e) => {
                self.message = Some((format!("refused: {e}"), true));
                false
            }
        }
    }

    /// Undoes the last step.
    pub fn undo(&mut self) {
        let session = &mut self.session;
        if session.history.undo(&mut session.doc, self.catalog) {
            self.changed();
        }
    }

    /// Redoes the last undone step.
    pub fn redo(&mut self) {
        let session = &mut self.session;
        if session.history.redo(&mut session.doc, self.catalog) {
            self.changed();
        }
    }

    /// Chooses the socket shown in the large preview.
    pub fn set_previewed(&mut self, socket: Endpoint) {
        self.previewed = socket;
    }

    /// The large preview's rectangle on screen in the last frame (tests drag on it).
    pub fn preview_rect(&self) -> egui::Rect {
        self.preview_rect
    }

    /// Turns the node thumbnails on or off, as View → Thumbnails does.
    pub fn set_thumbnails(&mut self, on: bool) {
        self.show_thumbnails = on;
    }

    /// The graph view's zoom in the last frame (1: a graph point is a screen point).
    pub fn graph_zoom(&self) -> f32 {
        self.view.to_global.scaling
    }

    /// A node's rectangle on screen in the last frame (tests click it).
    pub fn node_screen_rect(&self, id: &str) -> Option<egui::Rect> {
        self.view.screen_rect(id)
    }

    /// Where a pin (`node.socket`, an output or an input) was drawn on screen in the
    /// last frame (tests drag wires).
    pub fn pin_screen_pos(&self, node: &str, socket: &str, output: bool) -> Option<Pos2> {
        self.view.pin_screen_pos(node, socket, output)
    }

    /// The socket shown in the large preview.
    pub fn previewed(&self) -> &Endpoint {
        &self.previewed
    }

    /// How the socket `node.socket` showed the wire being dragged in the last frame:
    /// `Some(true)` lit (the wire fits it), `Some(false)` dimmed, `None` when no wire
    /// is dragged towards it.
    pub fn wire_hint(&self, node: &str, socket: &str) -> Option<bool> {
        let key = (node.to_string(), socket.to_string());
        let hint = self.view.hints.get(&key)?;
        Some(*hint == graph_view::WireHint::Fits)
    }

    /// The wire lit in the last frame as the one the node being dragged would be
    /// inserted into: `("from.socket", "to.socket")`; `None` when none is.
    pub fn insertion_hint(&self) -> Option<(String, String)> {
        let (from, to) = self.insertion_hint.as_ref()?;
        Some((
            format!("{}.{}", from.node, from.socket),
            format!("{}.{}", to.node, to.socket),
        ))
    }

    /// Selects exactly this node.
    pub fn select(&mut self, id: &str) {
        self.selected = BTreeSet::from([id.to_string()]);
    }

    /// After every change of the document.
    pub(super) fn changed(&mut self) {
        self.session.changed();
        self.refresh();
    }

    /// Recomputes the problems shown on nodes and the view; keeps the preview and the
    /// selection on nodes that exist.
    fn refresh(&mut self) {
        let doc = &self.session.doc;
        self.problems = Problems::of(doc, self.catalog);
        self.view.sync(doc, self.catalog);
        if !doc.nodes.contains_key(&self.previewed.node) {
            if let Some(out) = graph_view::output_of(doc) {
                self.previewed = out;
            }
        }
        self.selected.retain(|id| doc.nodes.contains_key(id));
        if let Some((Cause::Problem, text)) = &self.message_cause {
            if !self.problems.texts.contains(text) {
                self.clear_message(Cause::Problem);
            }
        }
    }

    /// Clears the message when it is still the one that reported `cause`.
    fn clear_message(&mut self, cause: Cause) {
        let Some((reported, text)) = self.message_cause.take() else {
            return;
        };
        if reported != cause {
            self.message_cause = Some((reported, text));
        } else if self
            .message
            .as_ref()
            .is_some_and(|(shown, _)| *shown == text)
        {
            self.message = None;
        }
    }

    /// Sends a preview request when the graph, the previewed socket, the model or its
    /// pose changed and the graph checks; a graph with problems keeps the last good
    /// frame.
    fn request_preview(&mut self) {
        let sizes = (self.options.preview_size, self.options.thumbnail_size);
        // Without thumbnails the request is the one a playing clip makes: the preview only.
        let pose = (
            self.timeline.pose(),
            self.timeline.playing() || !self.show_thumbnails,
        );
        let (session, catalog) = (&self.session, self.catalog);
        self.link
            .request(&session.doc, &self.previewed, sizes, pose, || {
                session.preview_graph(catalog)
            });
    }

    /// Acts on what the worker's events tell: messages, shader verdicts.
    pub(super) fn hear(&mut self, notices: Vec<Notice>) {
        for notice in notices {
            match notice {
                Notice::Message(text, error) => self.message = Some((text, error)),
                Notice::PreviewFailed(text) => {
                    self.message = Some((text.clone(), true));
                    self.message_cause = Some((Cause::Preview, text));
                }
                Notice::Rendered => self.clear_message(Cause::Preview),
                Notice::Shaders(outcome) => {
                    if self.shaders.verdict(outcome) {
                        self.message = Some(("shaders reloaded".to_string(), false));
                    }
                }
            }
        }
    }

    /// Blocks until the preview and thumbnails of the current document are rendered and
    /// received (tests, and export of the current view).
    pub fn settle(&mut self) {
        self.request_preview();
        let notices = self.link.wait(&self.session.doc);
        self.hear(notices);
    }

    /// Loads a model file (a file dropped on the window).
    pub fn load_model(&mut self, path: &Path) {
        match load_model(path) {
            Ok(model) => {
                self.timeline.set_clips(clips_of(&model));
                self.link.set_model(model);
                self.session.model_path = Some(path.to_path_buf());
                self.message = Some((format!("model {}", path.display()), false));
            }
            Err(e) => self.message = Some((e.to_string(), true)),
        }
    }

    /// Draws one frame.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.window.first_frame(&ctx) {
            self.link.wake(&ctx);
        }
        let notices = self.link.poll(&self.session.doc);
        self.hear(notices);
        self.handle_dropped_files(&ctx);
        self.handle_close(&ctx);

        egui::Panel::top("inkgraph.menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("inkgraph.status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::right("inkgraph.side")
            .resizable(true)
            .default_size(self.options.preview_size as f32 + 24.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.preview_panel(ui);
                    ui.separator();
                    self.params_panel(ui);
                });
            });
        egui::CentralPanel::no_frame().show(ui, |ui| self.graph_panel(ui));

        self.search_popup(&ctx);
        self.dialogs(&ctx);
        self.file_browser(&ctx);
        if self.show_keys {
            egui::Window::new("Keys")
                .open(&mut self.show_keys)
                .collapsible(false)
                .show(&ctx, keys::help);
        }
        self.keyboard(&ctx);
        self.play(&ctx);

        let title = self.title();
        self.window.set_title(&ctx, title);
        if let Some(overrides) = self.shaders.poll(&ctx) {
            self.link.set_shaders(overrides);
        }
        self.request_preview();
        if self.session.autosave_due(self.options.autosave_every) {
            self.autosave();
        }
        if self.link.rendering() {
            ctx.request_repaint_after(Duration::from_millis(30));
        }
        ctx.request_repaint_after(self.options.autosave_every);
    }
}

/// The embedded default look and its canonical text.
fn default_document() -> (GraphDocument, String) {
    let doc = GraphDocument::from_ron(crate::defaults::GRAPH_RON)
        .expect("the embedded graph parses")
        .migrate();
    let saved = canonical_ron(&doc, registry());
    (doc, saved)
}

/// The model's clips (none for a model that does not move).
fn clips_of(model: &Model) -> Vec<crate::scene::ClipInfo> {
    model
        .motion
        .as_ref()
        .map_or(Vec::new(), |m| m.clips().to_vec())
}

/// The model file, or the embedded procedural scene.
fn load(path: Option<&Path>) -> Result<Model, EditorError> {
    match path {
        Some(p) => load_model(p).map_err(|e| EditorError::Model(e.to_string())),
        None => Ok(crate::defaults::model()),
    }
}
