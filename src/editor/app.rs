//! The editor window: menu and status bars, the graph, the preview and the selected
//! node's parameters. The graph document is the only source of truth; every change goes
//! through [`History::apply`] as an [`Edit`], and the graph view and the previews are
//! rebuilt from the document.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use egui::{Color32, Key, Pos2};

use crate::graph::edit::{canonical_ron, fragment, fresh_id, paste, problems, Edit, History};
use crate::graph::{check, Catalog, Endpoint, GraphDocument, Value};
use crate::nodes::registry;
use crate::runtime::{
    read_display, DisplayTexture, FrameStats, Gpu, HeadlessDevice, Image, ShaderOverrides,
};
use crate::scene::{load_model, Model};
use eframe::egui_wgpu::RenderState;

use super::files::{self, RecentFiles};
use super::graph_view::{self, Action, GraphView, NodeCommand, Viewer};
use super::node_search;
use super::params;
use super::preview::{self, PreviewEvent, PreviewRequest, PreviewWorker, Shown};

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
    /// The graph file cannot be read or parsed at all (a file with validation problems
    /// opens, with the problems shown on their nodes).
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

/// What the file browser was opened for.
#[derive(Clone, Debug, PartialEq)]
pub enum Browse {
    /// Open a graph.
    Open,
    /// Save the graph under a new name.
    SaveAs,
    /// Load a model.
    Model,
    /// Choose the export's file; the export dialog comes back with these settings.
    ExportTo {
        /// Width to export at.
        width: u32,
        /// Height.
        height: u32,
        /// Supersampling factor.
        supersample: u32,
    },
    /// Set a `Path` parameter.
    Param {
        /// The node.
        node: String,
        /// The parameter.
        param: &'static str,
    },
}

/// What a confirmation dialog does when the user agrees to drop unsaved work.
#[derive(Clone, Debug, PartialEq)]
enum Then {
    Quit,
    Open(PathBuf),
    New(Option<PathBuf>),
}

/// The modal dialog on screen, if any.
#[derive(Clone, Debug, PartialEq)]
enum Dialog {
    Discard(Then),
    Export {
        path: String,
        width: u32,
        height: u32,
        supersample: u32,
    },
    Recover {
        autosave: PathBuf,
        text: String,
    },
}

/// The editor's state. [`EditorApp::show`] draws one frame into any [`egui::Ui`] (the
/// eframe window, or a test harness).
pub struct EditorApp {
    options: EditorOptions,
    catalog: &'static crate::nodes::Registry,
    doc: GraphDocument,
    history: History,
    file: Option<PathBuf>,
    /// The canonical text of the document as last opened or saved.
    saved: String,
    /// Bumped by every change of the document.
    revision: u64,
    dirty_cache: (u64, bool),
    model_path: Option<PathBuf>,
    view: GraphView,
    selected: BTreeSet<String>,
    previewed: Endpoint,
    worker: PreviewWorker,
    generation: u64,
    /// What the last preview request was made from: (the document without positions,
    /// the socket, the model version).
    requested: Option<(String, Endpoint, u64)>,
    model_version: u64,
    /// egui's renderer on the device the preview worker renders on: display textures
    /// are registered with it as native textures.
    render_state: RenderState,
    preview: Option<Shown>,
    thumbnails: BTreeMap<String, Shown>,
    stats: Option<FrameStats>,
    latency_ms: Option<f64>,
    costs: BTreeMap<String, (&'static str, Option<f64>)>,
    problems: BTreeMap<String, Vec<String>>,
    graph_problems: Vec<String>,
    message: Option<(String, bool)>,
    /// The search popup (Space / Shift+A): its screen and graph positions.
    search: Option<(Pos2, Pos2)>,
    show_keys: bool,
    dialog: Option<Dialog>,
    recent: RecentFiles,
    last_autosave: Instant,
    autosaved_revision: u64,
    allow_close: bool,
    /// The running export's step, step count and step name.
    exporting: Option<(usize, usize, &'static str)>,
    /// The UI's context, known after the first frame.
    ctx: Option<egui::Context>,
    wake: Arc<Mutex<Option<egui::Context>>>,
    title: String,
    /// Where the large preview was drawn in the last frame.
    preview_rect: egui::Rect,
    /// The file browser (open, save as, model, export, `Path` parameters).
    browser: egui_file_dialog::FileDialog,
    /// The watched shaders folder, when hot reload is on.
    shader_watch: Option<ShaderWatch>,
    /// The last shader reload's error (file:line and message), shown until fixed.
    shader_error: Option<String>,
}

/// A shaders folder and what its files looked like at the last look (path, length,
/// modification time), polled a few times a second: a change reloads every shader.
struct ShaderWatch {
    dir: PathBuf,
    stamp: Vec<(PathBuf, u64, Option<std::time::SystemTime>)>,
    last_look: Instant,
    /// Reloads sent to the worker (the first, at start, is not announced).
    sent: u32,
}

impl ShaderWatch {
    fn look(dir: &Path) -> Vec<(PathBuf, u64, Option<std::time::SystemTime>)> {
        let mut stamp = Vec::new();
        let mut folders = vec![dir.to_path_buf()];
        while let Some(folder) = folders.pop() {
            for entry in std::fs::read_dir(&folder).into_iter().flatten().flatten() {
                let path = entry.path();
                match entry.metadata() {
                    Ok(m) if m.is_dir() => folders.push(path),
                    Ok(m) => stamp.push((path, m.len(), m.modified().ok())),
                    Err(_) => {}
                }
            }
        }
        stamp.sort();
        stamp
    }
}

const SNARL_ID: &str = "inkgraph.graph";

/// The file browser's filters.
const GRAPH_FILES: &str = "graphs (.ron)";
const MODEL_FILES: &str = "models (.gltf .glb .obj)";
const IMAGE_FILES: &str = "images (.png .jpg)";

/// How often the watched shaders folder is looked at.
const SHADER_POLL: Duration = Duration::from_millis(400);

impl EditorApp {
    /// Opens the graph and model of `options` and starts the preview worker on the
    /// device of `render_state` (the window's, or a test harness's), which must have
    /// been requested with [`Gpu::device_descriptor`].
    pub fn new(
        options: EditorOptions,
        render_state: RenderState,
    ) -> Result<EditorApp, EditorError> {
        let (doc, saved) = match &options.graph {
            Some(path) => read_document(path)?,
            None => {
                let doc = GraphDocument::from_ron(crate::defaults::GRAPH_RON)
                    .expect("the embedded graph parses")
                    .migrate();
                let saved = canonical_ron(&doc, registry());
                (doc, saved)
            }
        };
        let model = load(options.model.as_deref())?;
        // The worker wakes the UI once the UI has shown a frame (and so has a context).
        let wake: Arc<Mutex<Option<egui::Context>>> = Arc::default();
        let wake_ctx = wake.clone();
        let gpu = Gpu::wrap(
            &render_state.adapter,
            render_state.device.clone(),
            render_state.queue.clone(),
        );
        let worker = PreviewWorker::start(gpu, model, move || {
            if let Some(ctx) = wake_ctx.lock().ok().and_then(|c| c.clone()) {
                ctx.request_repaint();
            }
        });
        let recovered = files::recoverable_autosave(options.graph.as_deref(), &options.data_dir);
        let previewed = graph_view::output_of(&doc).unwrap_or(Endpoint {
            node: String::new(),
            socket: String::new(),
        });
        let mut app = EditorApp {
            catalog: registry(),
            history: History::default(),
            file: options.graph.clone(),
            saved,
            revision: 0,
            dirty_cache: (u64::MAX, false),
            model_path: options.model.clone(),
            view: GraphView::default(),
            selected: BTreeSet::new(),
            previewed,
            worker,
            generation: 0,
            requested: None,
            model_version: 0,
            render_state,
            preview: None,
            thumbnails: BTreeMap::new(),
            stats: None,
            latency_ms: None,
            costs: BTreeMap::new(),
            problems: BTreeMap::new(),
            graph_problems: Vec::new(),
            message: None,
            search: None,
            show_keys: false,
            dialog: recovered.map(|(autosave, text)| Dialog::Recover { autosave, text }),
            recent: RecentFiles::load(&options.config_dir),
            last_autosave: Instant::now(),
            autosaved_revision: 0,
            allow_close: false,
            exporting: None,
            ctx: None,
            wake,
            title: String::new(),
            preview_rect: egui::Rect::NOTHING,
            shader_watch: options.shaders.clone().map(|dir| ShaderWatch {
                dir,
                stamp: Vec::new(),
                last_look: Instant::now(),
                sent: 0,
            }),
            shader_error: None,
            browser: egui_file_dialog::FileDialog::new()
                .add_file_filter_extensions(GRAPH_FILES, vec!["ron"])
                .add_file_filter_extensions(MODEL_FILES, vec!["gltf", "glb", "obj"])
                .add_file_filter_extensions(IMAGE_FILES, vec!["png", "jpg", "jpeg"]),
            doc,
            options,
        };
        if let Some(file) = app.file.clone() {
            app.remember(&file);
        }
        app.check_shaders();
        app.refresh();
        Ok(app)
    }

    /// Looks at the watched shaders folder now; when any file changed since the last
    /// look, sends all its WGSL to the worker, which swaps pipelines only if every
    /// shader composes (else the error is shown and the last good ones keep running).
    /// Called a few times a second while the window is open.
    pub fn check_shaders(&mut self) {
        let Some(watch) = &mut self.shader_watch else {
            return;
        };
        watch.last_look = Instant::now();
        let stamp = ShaderWatch::look(&watch.dir);
        if stamp == watch.stamp {
            return;
        }
        watch.stamp = stamp;
        match ShaderOverrides::read_dir(&watch.dir) {
            Ok(overrides) => {
                watch.sent += 1;
                self.worker.set_shaders(overrides);
                // Render again after the reload, even though the graph is unchanged.
                self.requested = None;
            }
            Err(e) => {
                self.shader_error = Some(format!("{}: {e}", watch.dir.display()));
            }
        }
    }

    /// The last shader reload's error, if the current shaders do not compose.
    pub fn shader_error(&self) -> Option<&str> {
        self.shader_error.as_deref()
    }

    /// The graph document being edited.
    pub fn document(&self) -> &GraphDocument {
        &self.doc
    }

    /// The file being edited, `None` when untitled.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// The last large preview received (the last good frame while the graph has
    /// problems), read back from its texture: what egui shows, for tests.
    pub fn preview_image(&self) -> Option<Image> {
        self.read(self.preview.as_ref()?)
    }

    /// The node thumbnails received, by node id.
    pub fn thumbnail_ids(&self) -> Vec<String> {
        self.thumbnails.keys().cloned().collect()
    }

    /// From receiving the last preview request to its image, in milliseconds (the
    /// status bar's "change to preview").
    pub fn latency_ms(&self) -> Option<f64> {
        self.latency_ms
    }

    /// The statistics of the last preview frame (states and GPU times per node).
    pub fn frame_stats(&self) -> Option<&FrameStats> {
        self.stats.as_ref()
    }

    /// Whether the worker is still answering the last request (the UI goes on drawing
    /// meanwhile).
    pub fn rendering(&self) -> bool {
        self.worker.received < self.worker.sent
    }

    /// The thumbnail of a node, read back from its texture (tests).
    pub fn thumbnail(&self, id: &str) -> Option<Image> {
        self.read(self.thumbnails.get(id)?)
    }

    fn read(&self, shown: &Shown) -> Option<Image> {
        let state = &self.render_state;
        read_display(&state.device, &state.queue, &shown.display).ok()
    }

    /// Problems shown on each node, by node id.
    pub fn node_problems(&self) -> &BTreeMap<String, Vec<String>> {
        &self.problems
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
        if self.dirty_cache.0 != self.revision {
            self.dirty_cache = (
                self.revision,
                canonical_ron(&self.doc, self.catalog) != self.saved,
            );
        }
        self.dirty_cache.1
    }

    /// The window title: the file name, `*` when there are unsaved changes.
    pub fn title(&mut self) -> String {
        let name = self
            .file
            .as_ref()
            .and_then(|f| f.file_name())
            .map_or("untitled".to_string(), |n| n.to_string_lossy().into_owned());
        let star = if self.is_dirty() { "*" } else { "" };
        format!("{name}{star} — inkgraph")
    }

    /// Applies an edit through the history; a refused edit shows its reason.
    pub fn apply(&mut self, edit: Edit, dragging: bool) -> bool {
        match self
            .history
            .apply(edit, dragging, &mut self.doc, self.catalog)
        {
            Ok(diagnostics) => {
                self.message = diagnostics.first().map(|d| (d.to_string(), false));
                self.changed();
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
        if self.history.undo(&mut self.doc, self.catalog) {
            self.changed();
        }
    }

    /// Redoes the last undone step.
    pub fn redo(&mut self) {
        if self.history.redo(&mut self.doc, self.catalog) {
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

    /// A node's rectangle on screen in the last frame (tests click it).
    pub fn node_screen_rect(&self, id: &str) -> Option<egui::Rect> {
        self.view.screen_rect(id)
    }

    /// Where a pin (`node.socket`, an output or an input) was drawn on screen in the
    /// last frame (tests drag wires).
    pub fn pin_screen_pos(&self, node: &str, socket: &str, output: bool) -> Option<Pos2> {
        self.view.pin_screen_pos(node, socket, output)
    }

    /// Selects exactly this node.
    pub fn select(&mut self, id: &str) {
        self.selected = BTreeSet::from([id.to_string()]);
    }

    fn changed(&mut self) {
        self.revision += 1;
        self.refresh();
    }

    /// Recomputes the problems shown on nodes.
    fn refresh(&mut self) {
        self.problems.clear();
        self.graph_problems.clear();
        for d in problems(&self.doc, self.catalog) {
            match &d.node {
                Some(node) if self.doc.nodes.contains_key(node) => self
                    .problems
                    .entry(node.clone())
                    .or_default()
                    .push(d.message.clone()),
                _ => self.graph_problems.push(d.to_string()),
            }
        }
        self.view.sync(&self.doc, self.catalog);
        if !self.doc.nodes.contains_key(&self.previewed.node) {
            if let Some(out) = graph_view::output_of(&self.doc) {
                self.previewed = out;
            }
        }
        self.selected.retain(|id| self.doc.nodes.contains_key(id));
    }

    /// Sends a preview request when the graph, the previewed socket or the model changed
    /// and the graph checks; a graph with problems keeps the last good frame.
    fn request_preview(&mut self) {
        // Positions do not change the image: moving a node renders nothing.
        let mut unplaced = self.doc.clone();
        for node in unplaced.nodes.values_mut() {
            node.pos = (0.0, 0.0);
        }
        let key = (
            unplaced.to_ron(),
            self.previewed.clone(),
            self.model_version,
        );
        if self.requested.as_ref() == Some(&key) {
            return;
        }
        self.requested = Some(key);
        let Ok(graph) = self.checked_graph() else {
            return;
        };
        let socket_ok = graph
            .nodes
            .get(&self.previewed.node)
            .is_some_and(|n| n.spec.output(&self.previewed.socket).is_some());
        let socket = if socket_ok {
            self.previewed.clone()
        } else {
            graph.output.clone()
        };
        self.generation += 1;
        let thumbnails = preview::thumbnail_sockets(&graph);
        self.worker.request(PreviewRequest {
            generation: self.generation,
            graph,
            socket,
            size: self.options.preview_size,
            thumbnails,
            thumbnail_size: self.options.thumbnail_size,
        });
    }

    fn receive(&mut self, events: Vec<PreviewEvent>) {
        for event in events {
            match event {
                PreviewEvent::Main(result) => {
                    if result.generation != self.generation {
                        continue;
                    }
                    self.latency_ms = Some(result.latency_ms);
                    match result.main {
                        Ok(display) => {
                            self.preview = Some(self.register(self.preview.as_ref(), display));
                        }
                        Err(e) => self.message = Some((format!("preview: {e}"), true)),
                    }
                    if let Some(stats) = result.stats {
                        self.costs = preview::node_costs(&stats);
                        self.stats = Some(stats);
                    }
                }
                PreviewEvent::Thumbnail(t) => {
                    if t.generation != self.generation {
                        continue;
                    }
                    let shown = self.register(self.thumbnails.get(&t.node), t.shown);
                    self.thumbnails.insert(t.node, shown);
                }
                PreviewEvent::ExportStep { step, of, name } => {
                    self.exporting = Some((step, of, name));
                }
                PreviewEvent::Exported(e) => {
                    self.exporting = None;
                    self.message = Some(match e.outcome {
                        Ok(path) => (format!("exported {}", path.display()), false),
                        Err(e) => (format!("export failed: {e}"), true),
                    });
                }
                PreviewEvent::Shaders(outcome) => match outcome {
                    // The folder's shaders are the running ones now (swapped in, or
                    // already running after a refused edit was undone).
                    Ok(changed) => {
                        let was_broken = self.shader_error.take().is_some();
                        let first = self.shader_watch.as_ref().is_some_and(|w| w.sent == 1);
                        if was_broken || (changed && !first) {
                            self.message = Some(("shaders reloaded".to_string(), false));
                        }
                    }
                    Err(e) => self.shader_error = Some(e),
                },
                PreviewEvent::Done(_) => {}
                PreviewEvent::Failed(e) => self.message = Some((format!("no preview: {e}"), true)),
            }
        }
        let gone: Vec<String> = self
            .thumbnails
            .keys()
            .filter(|id| !self.doc.nodes.contains_key(*id))
            .cloned()
            .collect();
        let mut renderer = self.render_state.renderer.write();
        for id in gone {
            if let Some(shown) = self.thumbnails.remove(&id) {
                renderer.free_texture(&shown.id);
            }
        }
    }

    /// Shows `display` where `old` was shown (registered now when there was nothing).
    /// The worker draws into the same texture while its size stays, so egui's binding
    /// is re-pointed only when the texture changed.
    fn register(&self, old: Option<&Shown>, display: DisplayTexture) -> Shown {
        let state = &self.render_state;
        let filter = wgpu::FilterMode::Linear;
        let id = match old {
            Some(old) if old.display.texture == display.texture => old.id,
            Some(old) => {
                state
                    .renderer
                    .write()
                    .update_egui_texture_from_wgpu_texture(
                        &state.device,
                        &display.view,
                        filter,
                        old.id,
                    );
                old.id
            }
            None => {
                state
                    .renderer
                    .write()
                    .register_native_texture(&state.device, &display.view, filter)
            }
        };
        Shown { id, display }
    }

    /// Drops every thumbnail (another graph was opened), freeing egui's bindings.
    fn forget_thumbnails(&mut self) {
        let mut renderer = self.render_state.renderer.write();
        for (_, shown) in std::mem::take(&mut self.thumbnails) {
            renderer.free_texture(&shown.id);
        }
    }

    /// Blocks until the preview and thumbnails of the current document are rendered and
    /// received (tests, and export of the current view).
    pub fn settle(&mut self) {
        self.request_preview();
        let events = self.worker.wait();
        self.receive(events);
    }

    /// Saves to the current file (or asks for a name).
    pub fn save(&mut self) -> bool {
        match self.file.clone() {
            Some(path) => self.save_as(&path),
            None => {
                self.browse(Browse::SaveAs);
                false
            }
        }
    }

    /// Saves the canonical text to `path`, atomically.
    pub fn save_as(&mut self, path: &Path) -> bool {
        let text = canonical_ron(&self.doc, self.catalog);
        match files::write_atomic(path, text.as_bytes()) {
            Ok(()) => {
                files::remove_autosave(self.file.as_deref(), &self.options.data_dir);
                self.file = Some(path.to_path_buf());
                self.saved = text;
                self.dirty_cache = (u64::MAX, false);
                self.message = Some((format!("saved {}", path.display()), false));
                self.remember(path);
                true
            }
            Err(e) => {
                self.message = Some((e.to_string(), true));
                false
            }
        }
    }

    /// Writes the autosave now if there is unsaved work.
    pub fn autosave(&mut self) {
        self.last_autosave = Instant::now();
        if self.autosaved_revision == self.revision || !self.is_dirty() {
            return;
        }
        let path = files::autosave_path(self.file.as_deref(), &self.options.data_dir);
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let text = canonical_ron(&self.doc, self.catalog);
        match files::write_atomic(&path, text.as_bytes()) {
            Ok(()) => self.autosaved_revision = self.revision,
            Err(e) => self.message = Some((format!("autosave: {e}"), true)),
        }
    }

    /// Accepts the offered autosave: its graph becomes the (unsaved) document.
    pub fn recover(&mut self) {
        if let Some(Dialog::Recover { autosave, text }) = self.dialog.take() {
            self.restore(&autosave, &text);
        }
    }

    fn restore(&mut self, autosave: &Path, text: &str) {
        match GraphDocument::from_ron(text) {
            Ok(doc) => {
                self.doc = doc.migrate();
                self.history.clear();
                self.changed();
                self.message = Some((format!("restored {}", autosave.display()), false));
            }
            Err(e) => {
                self.message = Some((
                    format!(
                        "{}:{}:{}: {}",
                        autosave.display(),
                        e.line,
                        e.column,
                        e.message
                    ),
                    true,
                ))
            }
        }
    }

    /// Opens a graph file over the current one (no question asked: callers ask first).
    pub fn open(&mut self, path: &Path) {
        match read_document(path) {
            Ok((doc, saved)) => {
                self.doc = doc;
                self.saved = saved;
                self.file = Some(path.to_path_buf());
                self.history.clear();
                self.selected.clear();
                self.forget_thumbnails();
                if let Some(out) = graph_view::output_of(&self.doc) {
                    self.previewed = out;
                }
                self.remember(path);
                self.changed();
                self.dirty_cache = (u64::MAX, false);
                self.view.fit_requested = true;
            }
            Err(e) => self.message = Some((e.to_string(), true)),
        }
    }

    fn new_from(&mut self, preset: Option<&Path>) {
        let text = match preset {
            Some(p) => match files::read_text(p) {
                Ok(t) => t,
                Err(e) => {
                    self.message = Some((e.to_string(), true));
                    return;
                }
            },
            None => crate::defaults::GRAPH_RON.to_string(),
        };
        match GraphDocument::from_ron(&text) {
            Ok(doc) => {
                self.doc = doc.migrate();
                self.file = None;
                self.saved = String::new();
                self.history.clear();
                self.selected.clear();
                self.forget_thumbnails();
                if let Some(out) = graph_view::output_of(&self.doc) {
                    self.previewed = out;
                }
                self.changed();
                self.view.fit_requested = true;
            }
            Err(e) => {
                self.message = Some((format!("{}:{}: {}", e.line, e.column, e.message), true))
            }
        }
    }

    fn remember(&mut self, path: &Path) {
        if let Err(e) = self.recent.push(path, &self.options.config_dir) {
            log::warn!("recent files: {e}");
        }
    }

    /// Runs `then` now, or asks first when there is unsaved work.
    fn guarded(&mut self, then: Then) {
        if self.is_dirty() {
            self.dialog = Some(Dialog::Discard(then));
        } else {
            self.run_then(then);
        }
    }

    fn run_then(&mut self, then: Then) {
        match then {
            Then::Quit => {
                self.allow_close = true;
                if let Some(ctx) = &self.ctx {
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            Then::Open(path) => self.open(&path),
            Then::New(preset) => self.new_from(preset.as_deref()),
        }
    }

    /// Loads a model file (a file dropped on the window).
    pub fn load_model(&mut self, path: &Path) {
        match load_model(path) {
            Ok(model) => {
                self.worker.set_model(model);
                self.model_path = Some(path.to_path_buf());
                self.model_version += 1;
                self.message = Some((format!("model {}", path.display()), false));
            }
            Err(e) => self.message = Some((e.to_string(), true)),
        }
    }

    /// The `inkgraph render` command line that reproduces the current view: the saved
    /// file plus a `--set` for each parameter changed since.
    pub fn command_line(&self) -> String {
        let mut parts = vec!["inkgraph".to_string(), "render".to_string()];
        match &self.file {
            Some(f) => parts.push(shell_quote(&f.display().to_string())),
            None => parts.push("graphs/sketch.ron".to_string()),
        }
        if let Some(m) = &self.model_path {
            parts.push("--model".to_string());
            parts.push(shell_quote(&m.display().to_string()));
        }
        let saved = if self.file.is_some() {
            GraphDocument::from_ron(&self.saved).ok()
        } else {
            GraphDocument::from_ron(crate::defaults::GRAPH_RON).ok()
        };
        let (Ok(now), Some(Ok(before))) = (
            check(&self.doc, self.catalog, None),
            saved.map(|d| check(&d, self.catalog, None)),
        ) else {
            return parts.join(" ");
        };
        for (id, node) in &now.nodes {
            let Some(old) = before.nodes.get(id) else {
                continue;
            };
            for ((name, value), (_, old_value)) in node.params.iter().zip(old.params.iter()) {
                if value != old_value {
                    parts.push("--set".to_string());
                    parts.push(shell_quote(&format!("{id}.{name}={}", cli_value(value))));
                }
            }
        }
        parts.join(" ")
    }

    /// Draws one frame.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.ctx.is_none() {
            self.ctx = Some(ctx.clone());
            if let Ok(mut wake) = self.wake.lock() {
                *wake = Some(ctx.clone());
            }
        }
        let events = self.worker.poll();
        self.receive(events);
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
        self.browser(&ctx);
        if self.show_keys {
            egui::Window::new("Keys")
                .open(&mut self.show_keys)
                .collapsible(false)
                .show(&ctx, keys_help);
        }
        self.keyboard(&ctx);

        let title = self.title();
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
        if let Some(watch) = &self.shader_watch {
            if watch.last_look.elapsed() >= SHADER_POLL {
                self.check_shaders();
            }
            ctx.request_repaint_after(SHADER_POLL);
        }
        self.request_preview();
        if self.last_autosave.elapsed() >= self.options.autosave_every {
            self.autosave();
        }
        if self.worker.received < self.worker.sent {
            ctx.request_repaint_after(Duration::from_millis(30));
        }
        ctx.request_repaint_after(self.options.autosave_every);
    }

    fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        for path in dropped {
            let ext = path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default();
            match ext.as_str() {
                "gltf" | "glb" | "obj" => self.load_model(&path),
                "ron" => self.guarded(Then::Open(path)),
                _ => {
                    self.message = Some((
                        format!(
                            "{}: drop a .gltf, .glb or .obj model or a .ron graph",
                            path.display()
                        ),
                        true,
                    ))
                }
            }
        }
    }

    fn handle_close(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested()) && !self.allow_close && self.is_dirty() {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.dialog = Some(Dialog::Discard(Then::Quit));
        }
    }

    fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                ui.menu_button("New from preset", |ui| {
                    if ui.button("sketch (embedded default)").clicked() {
                        self.guarded(Then::New(None));
                        ui.close();
                    }
                    for preset in files::presets() {
                        let name = preset
                            .file_stem()
                            .map_or(String::new(), |s| s.to_string_lossy().into_owned());
                        if ui.button(name).clicked() {
                            self.guarded(Then::New(Some(preset)));
                            ui.close();
                        }
                    }
                });
                if ui.button("Open…").clicked() {
                    self.browse(Browse::Open);
                    ui.close();
                }
                ui.menu_button("Open recent", |ui| {
                    if self.recent.paths.is_empty() {
                        ui.label("(none)");
                    }
                    for path in self.recent.paths.clone() {
                        if ui.button(path.display().to_string()).clicked() {
                            self.guarded(Then::Open(path));
                            ui.close();
                        }
                    }
                });
                if ui.button("Save (Ctrl+S)").clicked() {
                    self.save();
                    ui.close();
                }
                if ui.button("Save as…").clicked() {
                    self.browse(Browse::SaveAs);
                    ui.close();
                }
                if ui.button("Load model…").clicked() {
                    self.browse(Browse::Model);
                    ui.close();
                }
                ui.separator();
                if ui.button("Export PNG…").clicked() {
                    self.dialog = Some(Dialog::Export {
                        path: "render.png".to_string(),
                        width: 1024,
                        height: 1024,
                        supersample: 1,
                    });
                    ui.close();
                }
                if ui.button("Copy the command line").clicked() {
                    let cmd = self.command_line();
                    ui.ctx().copy_text(cmd.clone());
                    self.message = Some((format!("copied: {cmd}"), false));
                    ui.close();
                }
                ui.separator();
                if ui.button("Quit").clicked() {
                    self.guarded(Then::Quit);
                    ui.close();
                }
            });
            ui.menu_button("Edit", |ui| {
                if ui
                    .add_enabled(self.history.can_undo(), egui::Button::new("Undo (Ctrl+Z)"))
                    .clicked()
                {
                    self.undo();
                    ui.close();
                }
                if ui
                    .add_enabled(
                        self.history.can_redo(),
                        egui::Button::new("Redo (Ctrl+Shift+Z)"),
                    )
                    .clicked()
                {
                    self.redo();
                    ui.close();
                }
            });
            if ui.button("Keys (F1)").clicked() {
                self.show_keys = !self.show_keys;
            }
        });
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if let Some(stats) = self.stats.as_ref().filter(|_| self.options.timings) {
                ui.label(format!(
                    "frame {:.1} ms · {} passes · textures {:.1} MiB · {}",
                    stats.frame_ms,
                    stats.passes,
                    stats.peak_texture_bytes as f64 / (1024.0 * 1024.0),
                    stats.adapter
                ));
            }
            if let Some(ms) = self.latency_ms.filter(|_| self.options.timings) {
                ui.label(format!("· change to preview {ms:.0} ms"));
            }
            if let Some((step, of, name)) = self.exporting {
                ui.add(
                    egui::ProgressBar::new(step as f32 / of as f32)
                        .desired_width(160.0)
                        .text(format!("exporting: {name}")),
                );
            }
            if let Some((text, error)) = &self.message {
                let colour = if *error {
                    Color32::from_rgb(230, 90, 90)
                } else {
                    ui.visuals().text_color()
                };
                ui.label(egui::RichText::new(text).color(colour));
            }
        });
    }

    fn scene_node(&self) -> Option<String> {
        self.doc
            .nodes
            .iter()
            .find(|(_, n)| n.kind == "scene")
            .map(|(id, _)| id.clone())
    }

    fn preview_panel(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label(egui::RichText::new(format!("preview: {}", self.previewed)).strong());
            if ui
                .button("iso view")
                .on_hover_text("back to the isometric camera, no rotation or offset")
                .clicked()
            {
                self.reset_camera();
            }
        });
        let side = self.options.preview_size as f32;
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(side, side), egui::Sense::click_and_drag());
        self.preview_rect = rect;
        match &self.preview {
            Some(shown) => {
                ui.painter().image(
                    shown.id,
                    rect,
                    egui::Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                    Color32::WHITE,
                );
            }
            None => {
                ui.painter().rect_filled(rect, 0.0, Color32::from_gray(30));
                ui.painter().text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    "rendering…",
                    egui::FontId::proportional(14.0),
                    Color32::GRAY,
                );
            }
        }
        if !self.problems.is_empty() || !self.graph_problems.is_empty() {
            ui.painter().text(
                rect.left_top() + egui::vec2(6.0, 6.0),
                egui::Align2::LEFT_TOP,
                "graph has problems: last good frame",
                egui::FontId::proportional(12.0),
                Color32::from_rgb(230, 90, 90),
            );
        }
        self.camera_gestures(ui, &response);
        for p in &self.graph_problems {
            ui.colored_label(Color32::from_rgb(230, 90, 90), p);
        }
        if let Some(error) = &self.shader_error {
            ui.colored_label(
                Color32::from_rgb(230, 90, 90),
                "shader error: the last good shaders keep running",
            );
            ui.label(
                egui::RichText::new(error)
                    .monospace()
                    .color(Color32::from_rgb(230, 150, 150)),
            );
        }
    }

    /// Orbit (drag), pan (Shift or secondary drag) and dolly (scroll, perspective camera)
    /// through the scene node's `rotate` and `translate` parameters.
    fn camera_gestures(&mut self, ui: &egui::Ui, response: &egui::Response) {
        let Some(scene) = self.scene_node() else {
            return;
        };
        let value = |app: &Self, name: &str| -> [f32; 3] {
            let spec = app.catalog.spec("scene").and_then(|s| s.param(name));
            app.doc.nodes[&scene]
                .params
                .get(name)
                .zip(spec)
                .and_then(|(v, s)| crate::graph::check_value(s, v).ok())
                .map_or([0.0; 3], |v| match v {
                    Value::Vec3(v) => v,
                    _ => [0.0; 3],
                })
        };
        if response.dragged() {
            let d = response.drag_delta();
            let pan = ui.input(|i| i.modifiers.shift)
                || response.dragged_by(egui::PointerButton::Secondary);
            if pan {
                let mut t = value(self, "translate");
                let k = 2.0 / self.options.preview_size as f32;
                t[0] = (t[0] + d.x * k).clamp(-10.0, 10.0);
                t[1] = (t[1] - d.y * k).clamp(-10.0, 10.0);
                self.apply(self.set(&scene, "translate", Value::Vec3(t)), true);
            } else {
                let mut r = value(self, "rotate");
                r[0] = wrap_degrees(r[0] + d.y * 0.5);
                r[1] = wrap_degrees(r[1] + d.x * 0.5);
                self.apply(self.set(&scene, "rotate", Value::Vec3(r)), true);
            }
        }
        if response.drag_stopped() {
            self.history.end_drag();
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll.abs() > 0.5 {
                let mut t = value(self, "translate");
                t[2] = (t[2] - scroll * 0.005).clamp(-10.0, 10.0);
                self.apply(self.set(&scene, "translate", Value::Vec3(t)), true);
            }
        }
    }

    fn set(&self, node: &str, param: &str, value: Value) -> Edit {
        Edit::SetParam {
            node: node.to_string(),
            param: param.to_string(),
            value,
        }
    }

    fn reset_camera(&mut self) {
        if let Some(scene) = self.scene_node() {
            let edit = Edit::Batch(vec![
                self.set(&scene, "camera", Value::Choice("iso")),
                self.set(&scene, "rotate", Value::Vec3([0.0; 3])),
                self.set(&scene, "translate", Value::Vec3([0.0; 3])),
            ]);
            self.apply(edit, false);
        }
    }

    fn params_panel(&mut self, ui: &mut egui::Ui) {
        let id = match self.selected.iter().collect::<Vec<_>>()[..] {
            [id] => id.clone(),
            _ => {
                ui.label(egui::RichText::new("click a node to edit its parameters").weak());
                return;
            }
        };
        let Some(node) = self.doc.nodes.get(&id) else {
            return;
        };
        let Some(spec) = self.catalog.spec(&node.kind) else {
            ui.colored_label(
                Color32::from_rgb(230, 90, 90),
                format!("{id}: unknown kind \"{}\"", node.kind),
            );
            return;
        };
        ui.label(egui::RichText::new(format!("{id} ({})", spec.kind)).strong())
            .on_hover_text(spec.doc);
        let muted = node.muted;
        let mut toggle = false;
        ui.horizontal(|ui| {
            let mut m = muted;
            if ui.checkbox(&mut m, "muted (M)").changed() {
                toggle = true;
            }
            if let Some(out) = spec.outputs.first() {
                if ui.button("use as output").clicked() {
                    let edit = Edit::SetOutput {
                        output: Endpoint {
                            node: id.clone(),
                            socket: out.name.to_string(),
                        },
                    };
                    self.apply(edit, false);
                }
            }
        });
        if toggle {
            self.apply(
                Edit::SetMuted {
                    node: id.clone(),
                    muted: !muted,
                },
                false,
            );
        }
        if let Some(problems) = self.problems.get(&id) {
            for p in problems {
                ui.colored_label(
                    Color32::from_rgb(230, 90, 90),
                    format!("node \"{id}\": {p}"),
                );
            }
        }
        let doc_params = self.doc.nodes[&id].params.clone();
        let out = params::show(ui, spec.params, |name| {
            let pspec = spec.param(name).expect("spec lists it");
            doc_params
                .get(name)
                .and_then(|v| crate::graph::check_value(pspec, v).ok())
                .unwrap_or_else(|| crate::graph::default_value(&pspec.ty))
        });
        if let Some(change) = out.change {
            let edit = self.set(&id, change.param, change.value);
            self.apply(edit, change.dragging);
        }
        if out.drag_ended {
            self.history.end_drag();
        }
        if let Some(param) = out.browse {
            self.browse(Browse::Param { node: id, param });
        }
    }

    /// What the file browser is open for, while it is open.
    pub fn browsing(&self) -> Option<Browse> {
        (*self.browser.state() == egui_file_dialog::DialogState::Open)
            .then(|| self.browser.user_data::<Browse>().cloned())
            .flatten()
    }

    /// Opens the file browser for `purpose`, in the graph's folder.
    pub fn browse(&mut self, purpose: Browse) {
        let folder = self
            .file
            .as_ref()
            .and_then(|f| f.parent())
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let config = self.browser.config_mut();
        config.initial_directory = folder;
        config.default_file_name = match &purpose {
            Browse::SaveAs => self
                .file
                .as_ref()
                .and_then(|f| f.file_name())
                .map_or("graph.ron".to_string(), |n| {
                    n.to_string_lossy().into_owned()
                }),
            Browse::ExportTo { .. } => "render.png".to_string(),
            _ => String::new(),
        };
        config.default_file_filter = Some(
            match &purpose {
                Browse::Open | Browse::SaveAs => GRAPH_FILES,
                Browse::Model => MODEL_FILES,
                Browse::ExportTo { .. } | Browse::Param { .. } => IMAGE_FILES,
            }
            .to_string(),
        );
        match purpose {
            Browse::SaveAs | Browse::ExportTo { .. } => self.browser.save_file(),
            _ => self.browser.pick_file(),
        }
        self.browser.set_user_data(purpose);
    }

    /// Draws the file browser while it is open and acts on a picked file.
    fn browser(&mut self, ctx: &egui::Context) {
        self.browser.update(ctx);
        let Some(path) = self.browser.take_picked() else {
            return;
        };
        let Some(purpose) = self.browser.user_data::<Browse>().cloned() else {
            return;
        };
        self.picked(purpose, path);
    }

    /// Does what the file browser was opened for with `path` (tests call it directly).
    pub fn picked(&mut self, purpose: Browse, path: PathBuf) {
        match purpose {
            Browse::Open => self.guarded(Then::Open(path)),
            Browse::SaveAs => {
                self.save_as(&path);
            }
            Browse::Model => self.load_model(&path),
            Browse::ExportTo {
                width,
                height,
                supersample,
            } => {
                self.dialog = Some(Dialog::Export {
                    path: path.display().to_string(),
                    width,
                    height,
                    supersample,
                })
            }
            Browse::Param { node, param } => {
                let stored = files::relative_to_graph(&path, self.file.as_deref());
                let edit = self.set(&node, param, Value::Path(stored));
                self.apply(edit, false);
            }
        }
    }

    fn graph_panel(&mut self, ui: &mut egui::Ui) {
        self.view.viewport = ui.available_rect_before_wrap();
        let fit = if std::mem::take(&mut self.view.fit_requested) {
            let bounds = self
                .view
                .rects
                .values()
                .copied()
                .reduce(|a, b| a.union(b))
                .or_else(|| {
                    self.doc
                        .nodes
                        .values()
                        .map(|n| {
                            egui::Rect::from_min_size(
                                Pos2::new(n.pos.0, n.pos.1),
                                egui::vec2(180.0, 160.0),
                            )
                        })
                        .reduce(|a, b| a.union(b))
                });
            bounds.map(|b| (self.view.viewport, b))
        } else {
            None
        };
        let output = graph_view::output_of(&self.doc);
        // Pins are recorded as snarl draws them; nodes gone since do not linger.
        self.view.pins.borrow_mut().clear();
        let mut viewer = Viewer {
            catalog: self.catalog,
            problems: &self.problems,
            costs: &self.costs,
            timings: self.options.timings,
            thumbnails: &self.thumbnails,
            previewed: &self.previewed,
            output,
            selected: &self.selected,
            actions: Vec::new(),
            rects: BTreeMap::new(),
            pins: self.view.pins.clone(),
            to_global: self.view.to_global,
            fit,
        };
        let mut style = egui_snarl::ui::SnarlStyle::new();
        style.collapsible = Some(false);
        egui_snarl::ui::SnarlWidget::new()
            .id(egui::Id::new(SNARL_ID))
            .style(style)
            .show(&mut self.view.snarl, &mut viewer, ui);
        let actions = std::mem::take(&mut viewer.actions);
        self.view.rects = std::mem::take(&mut viewer.rects);
        self.view.to_global = viewer.to_global;

        // Node drags: one undo step per drag.
        let pointer_down = ui.input(|i| i.pointer.primary_down());
        let moves = self.view.moves(&self.doc);
        if !moves.is_empty() {
            for m in moves {
                self.apply(m, pointer_down);
            }
        } else if !pointer_down {
            self.history.end_drag();
        }
        let click = ui.input(|i| {
            (i.pointer.primary_clicked() && !i.modifiers.shift)
                .then(|| i.pointer.interact_pos())
                .flatten()
        });
        if let Some(pos) = click.filter(|p| self.view.viewport.contains(*p)) {
            if self.search.is_none() && !ui.ctx().any_popup_open() {
                match self.view.node_at(pos) {
                    Some(id) => self.selected = BTreeSet::from([id.to_string()]),
                    None => self.selected.clear(),
                }
            }
        }
        for action in actions {
            self.act(action);
        }
    }

    fn act(&mut self, action: Action) {
        match action {
            Action::Edit(edit, dragging) => {
                self.apply(edit, dragging);
            }
            Action::Select(id) => self.select(&id),
            Action::Preview(socket) => self.previewed = socket,
            Action::Add { kind, pos, wire } => self.add_node(kind, pos, wire),
            Action::NodeCommand(id, command) => match command {
                NodeCommand::ToggleMute => self.toggle_mute(&[id]),
                NodeCommand::Remove => self.remove(&[id]),
                NodeCommand::Duplicate => self.duplicate(&[id]),
                NodeCommand::SetOutput => {
                    let out = self
                        .doc
                        .nodes
                        .get(&id)
                        .and_then(|n| self.catalog.spec(&n.kind))
                        .and_then(|s| s.outputs.first());
                    if let Some(out) = out {
                        self.apply(
                            Edit::SetOutput {
                                output: Endpoint {
                                    node: id,
                                    socket: out.name.to_string(),
                                },
                            },
                            false,
                        );
                    }
                }
            },
        }
    }

    /// Adds a node of `kind` at `pos` (graph space), wired to a dropped wire, selected.
    pub fn add_node(
        &mut self,
        kind: &'static str,
        pos: (f32, f32),
        wire: Option<graph_view::WireEnd>,
    ) {
        let Some(spec) = self.catalog.spec(kind) else {
            return;
        };
        let id = fresh_id(&self.doc, kind);
        let edit = node_search::add_edit(id.clone(), kind, pos, spec, wire);
        if self.apply(edit, false) {
            self.select(&id);
        }
    }

    fn targets(&self) -> Vec<String> {
        let mut ids = self.selected.clone();
        if let Some(ctx) = &self.ctx {
            ids.extend(self.view.box_selection(ctx, egui::Id::new(SNARL_ID)));
        }
        ids.into_iter()
            .filter(|id| self.doc.nodes.contains_key(id))
            .collect()
    }

    /// Mutes every given node that is unmuted, or unmutes them all when all are muted.
    pub fn toggle_mute(&mut self, ids: &[String]) {
        let all_muted = ids
            .iter()
            .all(|id| self.doc.nodes.get(id).is_some_and(|n| n.muted));
        let edits: Vec<Edit> = ids
            .iter()
            .map(|id| Edit::SetMuted {
                node: id.clone(),
                muted: !all_muted,
            })
            .collect();
        if !edits.is_empty() {
            self.apply(Edit::Batch(edits), false);
        }
    }

    fn remove(&mut self, ids: &[String]) {
        let edits: Vec<Edit> = ids
            .iter()
            .map(|id| Edit::RemoveNode { id: id.clone() })
            .collect();
        if !edits.is_empty() {
            self.apply(Edit::Batch(edits), false);
        }
    }

    fn duplicate(&mut self, ids: &[String]) {
        let set: BTreeSet<String> = ids.iter().cloned().collect();
        let frag = fragment(&self.doc, &set);
        let Some(min) = frag
            .nodes
            .values()
            .map(|n| n.pos)
            .reduce(|a, b| (a.0.min(b.0), a.1.min(b.1)))
        else {
            return;
        };
        let (edit, new_ids) = paste(&self.doc, &frag, (min.0 + 40.0, min.1 + 40.0));
        if self.apply(edit, false) {
            self.selected = new_ids.into_iter().collect();
        }
    }

    fn paste_text(&mut self, text: &str, at: Pos2) {
        match GraphDocument::from_ron(text) {
            Ok(frag) if !frag.nodes.is_empty() => {
                let (edit, new_ids) = paste(&self.doc, &frag, (at.x, at.y));
                if self.apply(edit, false) {
                    self.selected = new_ids.into_iter().collect();
                }
            }
            Ok(_) => {}
            Err(e) => {
                self.message = Some((
                    format!(
                        "paste: not inkgraph nodes ({}:{}: {})",
                        e.line, e.column, e.message
                    ),
                    true,
                ))
            }
        }
    }

    fn keyboard(&mut self, ctx: &egui::Context) {
        if self.dialog.is_some() {
            return;
        }
        let typing = ctx.egui_wants_keyboard_input();
        let command = |i: &egui::InputState, key| i.modifiers.command && i.key_pressed(key);
        let (undo, redo, save) = ctx.input(|i| {
            let undo = command(i, Key::Z) && !i.modifiers.shift;
            let redo = (command(i, Key::Z) && i.modifiers.shift) || command(i, Key::Y);
            (undo, redo, command(i, Key::S))
        });
        if save {
            self.save();
        }
        if typing {
            return;
        }
        if undo {
            self.undo();
        }
        if redo {
            self.redo();
        }
        let pointer = ctx
            .input(|i| i.pointer.latest_pos())
            .unwrap_or(self.view.viewport.center());
        let in_graph = self.view.viewport.contains(pointer);
        let pressed = |key| ctx.input(|i| i.key_pressed(key) && !i.modifiers.command);
        if pressed(Key::F1) {
            self.show_keys = !self.show_keys;
        }
        if pressed(Key::Home) {
            self.view.fit_requested = true;
        }
        let shift_a = ctx.input(|i| i.modifiers.shift && i.key_pressed(Key::A));
        if in_graph && (pressed(Key::Space) || shift_a) && self.search.is_none() {
            self.search = Some((pointer, self.view.to_graph(pointer)));
        }
        let targets = self.targets();
        if !targets.is_empty() {
            if pressed(Key::Delete) || pressed(Key::Backspace) {
                self.remove(&targets);
            }
            if ctx.input(|i| i.key_pressed(Key::M) && !i.modifiers.any()) {
                self.toggle_mute(&targets);
            }
            if ctx.input(|i| command(i, Key::D)) {
                self.duplicate(&targets);
            }
        }
        let events = ctx.input(|i| i.events.clone());
        // The windowing layer turns Ctrl+C into a Copy event; a bare key event (tests,
        // other integrations) copies too.
        let copy_key = ctx.input(|i| command(i, Key::C));
        let copy = copy_key
            || events
                .iter()
                .any(|e| matches!(e, egui::Event::Copy | egui::Event::Cut));
        if copy && !targets.is_empty() {
            let set: BTreeSet<String> = targets.iter().cloned().collect();
            ctx.copy_text(fragment(&self.doc, &set).to_ron());
            self.message = Some((format!("copied {} node(s) as RON", set.len()), false));
        }
        for event in events {
            match event {
                egui::Event::Paste(text) if in_graph => {
                    let at = self.view.to_graph(pointer);
                    self.paste_text(&text, at);
                }
                _ => {}
            }
        }
    }

    fn search_popup(&mut self, ctx: &egui::Context) {
        let Some((screen, graph)) = self.search else {
            return;
        };
        let mut picked = None;
        let area = egui::Area::new(egui::Id::new("inkgraph.search_popup"))
            .order(egui::Order::Foreground)
            .fixed_pos(screen)
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    picked = node_search::search_menu(ui, self.catalog, None);
                });
            });
        let escape = ctx.input(|i| i.key_pressed(Key::Escape));
        let clicked_outside = ctx.input(|i| i.pointer.any_pressed())
            && !area
                .response
                .rect
                .contains(ctx.input(|i| i.pointer.interact_pos()).unwrap_or(screen));
        if let Some(kind) = picked {
            self.search = None;
            self.add_node(kind, (graph.x, graph.y), None);
        } else if escape || clicked_outside {
            self.search = None;
        }
    }

    fn dialogs(&mut self, ctx: &egui::Context) {
        // The dialog is taken out while it is drawn; its buttons may open another one
        // (Save → Save as), which then replaces it.
        let Some(dialog) = self.dialog.take() else {
            return;
        };
        let mut close = false;
        let mut keep = dialog.clone();
        egui::Modal::new(egui::Id::new("inkgraph.dialog")).show(ctx, |ui| {
            ui.set_min_width(360.0);
            match dialog {
                Dialog::Discard(then) => {
                    ui.label("The graph has unsaved changes.");
                    ui.horizontal(|ui| {
                        if ui.button("Save").clicked() {
                            close = true;
                            if self.save() {
                                self.run_then(then.clone());
                            }
                        }
                        if ui.button("Discard changes").clicked() {
                            close = true;
                            files::remove_autosave(self.file.as_deref(), &self.options.data_dir);
                            self.saved = canonical_ron(&self.doc, self.catalog);
                            self.dirty_cache = (u64::MAX, false);
                            self.run_then(then.clone());
                        }
                        if ui.button("Cancel").clicked() {
                            close = true;
                        }
                    });
                }
                Dialog::Export {
                    mut path,
                    mut width,
                    mut height,
                    mut supersample,
                } => {
                    ui.label("Export PNG (the same render as `inkgraph render`):");
                    ui.horizontal(|ui| {
                        ui.text_edit_singleline(&mut path);
                        if ui.button("…").on_hover_text("choose the file").clicked() {
                            close = true;
                            self.browse(Browse::ExportTo {
                                width,
                                height,
                                supersample,
                            });
                        }
                    });
                    ui.horizontal(|ui| {
                        ui.add(
                            egui::DragValue::new(&mut width)
                                .range(1..=8192)
                                .prefix("w "),
                        );
                        ui.add(
                            egui::DragValue::new(&mut height)
                                .range(1..=8192)
                                .prefix("h "),
                        );
                        ui.add(
                            egui::DragValue::new(&mut supersample)
                                .range(1..=crate::runtime::MAX_SUPERSAMPLE)
                                .prefix("supersample ")
                                .suffix("×"),
                        )
                        .on_hover_text("render at k× the size and filter down (anti-aliasing)");
                    });
                    ui.horizontal(|ui| {
                        if ui.button("Export").clicked() {
                            close = true;
                            self.export(PathBuf::from(path.trim()), (width, height), supersample);
                        }
                        if ui.button("Cancel").clicked() {
                            close = true;
                        }
                    });
                    keep = Dialog::Export {
                        path,
                        width,
                        height,
                        supersample,
                    };
                }
                Dialog::Recover { autosave, text } => {
                    ui.label(format!(
                        "Unsaved work from an earlier session was found:\n{}",
                        autosave.display()
                    ));
                    ui.horizontal(|ui| {
                        if ui.button("Restore").clicked() {
                            self.restore(&autosave, &text);
                            close = true;
                        }
                        if ui.button("Discard").clicked() {
                            files::remove_autosave(self.file.as_deref(), &self.options.data_dir);
                            close = true;
                        }
                    });
                }
            }
        });
        if !close && self.dialog.is_none() {
            self.dialog = Some(keep);
        }
    }

    /// The document checked, with `Path` parameters resolved against the graph's folder.
    fn checked_graph(&self) -> Result<crate::graph::Graph, Vec<crate::graph::Diagnostic>> {
        let mut graph = check(&self.doc, self.catalog, None)?;
        graph.base_dir = self.file.as_ref().and_then(|f| f.parent()).map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
            .to_path_buf()
        });
        Ok(graph)
    }

    /// Renders the graph at `size`, supersampled `supersample`×, to `path` through the
    /// same steps as `inkgraph render`.
    pub fn export(&mut self, path: PathBuf, size: (u32, u32), supersample: u32) {
        match self.checked_graph() {
            Ok(graph) => {
                self.exporting = Some((0, 1, "starting"));
                self.worker.export(graph, size, supersample, path);
            }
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
        while self.exporting.is_some() {
            match self.worker.wait_event() {
                Some(event) => self.receive(vec![event]),
                None => break,
            }
        }
    }
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    fn on_exit(&mut self) {
        // A clean exit with unsaved work the user chose to drop keeps the autosave
        // only until it is discarded; a crash leaves it for the next start.
        if self.allow_close && !self.is_dirty() {
            files::remove_autosave(self.file.as_deref(), &self.options.data_dir);
        }
    }
}

/// Opens the editor window and runs until it closes.
pub fn run(options: EditorOptions) -> Result<(), EditorError> {
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1400.0, 860.0])
            .with_title("inkgraph")
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: window_wgpu_options(),
        ..Default::default()
    };
    let mut start_error = None;
    let result = eframe::run_native(
        "inkgraph",
        native,
        Box::new(|cc| {
            let render_state = cc
                .wgpu_render_state
                .clone()
                .ok_or("eframe started without its wgpu renderer")?;
            match EditorApp::new(options, render_state) {
                Ok(mut app) => {
                    app.view.fit_requested = true;
                    Ok(Box::new(app))
                }
                Err(e) => {
                    let text = e.to_string();
                    start_error = Some(e);
                    Err(text.into())
                }
            }
        }),
    );
    if let Some(e) = start_error {
        return Err(e);
    }
    result.map_err(|e| EditorError::Window(e.to_string()))
}

/// The window's device: requested like the runtime's headless one
/// ([`Gpu::device_descriptor`]: timestamps, the G-buffer's limits), on the adapter
/// `WGPU_ADAPTER_NAME` names when it is set, so previews render on the device egui draws
/// with.
fn window_wgpu_options() -> eframe::egui_wgpu::WgpuConfiguration {
    use eframe::egui_wgpu::{WgpuConfiguration, WgpuSetup, WgpuSetupCreateNew};
    let mut setup = WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = Arc::new(Gpu::device_descriptor);
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        setup.native_adapter_selector = Some(Arc::new(move |adapters, _surface| {
            adapters
                .iter()
                .find(|a| Gpu::is_named(a, &wanted))
                .cloned()
                .ok_or_else(|| format!("WGPU_ADAPTER_NAME={wanted} matches no adapter"))
        }));
    }
    WgpuConfiguration {
        wgpu_setup: WgpuSetup::CreateNew(setup),
        ..Default::default()
    }
}

/// egui's renderer on a headless device opened like the CLI's (`WGPU_BACKEND`,
/// `WGPU_ADAPTER_NAME`): what tests and offscreen tools give [`EditorApp::new`] in place
/// of a window's.
pub fn headless_render_state() -> Result<RenderState, EditorError> {
    use eframe::egui_wgpu::{RendererOptions, WgpuConfiguration, WgpuSetup, WgpuSetupExisting};
    let parts = HeadlessDevice::open_default().map_err(|e| EditorError::Gpu(e.to_string()))?;
    let instance = parts.instance.clone();
    let config = WgpuConfiguration {
        wgpu_setup: WgpuSetup::Existing(WgpuSetupExisting {
            instance: parts.instance,
            adapter: parts.adapter,
            device: parts.device,
            queue: parts.queue,
        }),
        ..Default::default()
    };
    pollster::block_on(RenderState::create(
        &config,
        &instance,
        None,
        RendererOptions::PREDICTABLE,
    ))
    .map_err(|e| EditorError::Gpu(e.to_string()))
}

fn read_document(path: &Path) -> Result<(GraphDocument, String), EditorError> {
    let text = files::read_text(path).map_err(|e| EditorError::Graph(e.to_string()))?;
    let doc = GraphDocument::from_ron(&text)
        .map_err(|e| {
            EditorError::Graph(format!(
                "{}:{}:{}: syntax error: {}",
                path.display(),
                e.line,
                e.column,
                e.message
            ))
        })?
        .migrate();
    let saved = canonical_ron(&doc, registry());
    Ok((doc, saved))
}

fn load(path: Option<&Path>) -> Result<Model, EditorError> {
    match path {
        Some(p) => load_model(p).map_err(|e| EditorError::Model(e.to_string())),
        None => Ok(crate::defaults::model()),
    }
}

fn wrap_degrees(x: f32) -> f32 {
    let mut x = x % 360.0;
    if x > 180.0 {
        x -= 360.0;
    } else if x < -180.0 {
        x += 360.0;
    }
    x
}

/// A value as `--set` takes it.
fn cli_value(value: &Value) -> String {
    match value {
        Value::Float(x) => format!("{x}"),
        Value::Int(i) => i.to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Choice(c) => c.to_string(),
        Value::Vec3(v) => format!("{},{},{}", v[0], v[1], v[2]),
        Value::Path(p) => p.clone(),
    }
}

fn shell_quote(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "._-/=,:".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The F1 window.
fn keys_help(ui: &mut egui::Ui) {
    egui::Grid::new("keys")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for (key, what) in KEYS {
                ui.label(egui::RichText::new(*key).monospace());
                ui.label(*what);
                ui.end_row();
            }
        });
}

/// Every key of the editor, as the F1 window and the README list them.
pub const KEYS: &[(&str, &str)] = &[
    (
        "Space / Shift+A / right click",
        "add a node: type to search (\"cel\"), Enter picks the first",
    ),
    (
        "drag from a socket",
        "wire; drop on empty canvas to add a node wired to it",
    ),
    ("click", "select a node and show its parameters"),
    ("click an output socket", "show it in the preview"),
    (
        "Shift+drag / Shift+click",
        "box-select / add to the selection",
    ),
    ("Delete / Backspace", "remove the selection"),
    ("M", "mute / unmute the selection (bypass)"),
    ("Ctrl+D", "duplicate the selection"),
    ("Ctrl+C / Ctrl+V", "copy / paste nodes as RON text"),
    ("Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y", "undo / redo"),
    ("Ctrl+S", "save"),
    ("Home", "fit the graph in the view"),
    (
        "drag / Shift+drag / scroll on the preview",
        "orbit / pan / dolly the camera",
    ),
    ("F1", "this list"),
];
