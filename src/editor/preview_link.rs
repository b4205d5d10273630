//! The UI side of the preview worker: what was asked of it, what came back, and the
//! egui textures its images are shown through. Separate from the worker itself
//! ([`super::preview`], its own thread) and from the app (which only says what to show
//! and hears back [`Notice`]s), so that request bookkeeping, generations and texture
//! registration live in one place.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use egui_wgpu::RenderState;

use crate::graph::{Diagnostic, Endpoint, Graph, GraphDocument, NodeDocument};
use crate::runtime::{
    read_display, DisplayTexture, FrameStats, Gpu, Image, ShaderOverrides, StepState,
};
use crate::scene::Model;

use super::preview::{self, ClipPose, Export, PreviewEvent, PreviewRequest, PreviewWorker, Shown};

/// What the worker's events tell the rest of the editor.
pub(super) enum Notice {
    /// A status-bar message and whether it is an error.
    Message(String, bool),
    /// The preview failed to render, and why (an error until a preview renders).
    PreviewFailed(String),
    /// A preview rendered.
    Rendered,
    /// The worker's verdict on a shader reload (see [`super::shader_watch::ShaderWatch::verdict`]).
    Shaders(Result<bool, String>),
}

/// The preview worker and what the UI keeps of its answers.
pub(super) struct PreviewLink {
    worker: PreviewWorker,
    /// The generation of the last request; older answers are dropped.
    generation: u64,
    /// What the last preview request was made from.
    requested: Option<Requested>,
    /// Whether the last request's large image is shown: not where a broken node cut
    /// the output off and only the thumbnails upstream of it were rendered.
    main_wanted: bool,
    model_version: u64,
    /// egui's renderer on the device the preview worker renders on: display textures
    /// are registered with it as native textures.
    render_state: RenderState,
    /// The UI's context once it has shown a frame: the worker wakes it.
    wake: Arc<Mutex<Option<egui::Context>>>,
    /// The large preview.
    pub(super) preview: Option<Shown>,
    /// The node thumbnails, by node id.
    pub(super) thumbnails: BTreeMap<String, Shown>,
    /// The statistics of the last preview frame.
    pub(super) stats: Option<FrameStats>,
    /// From receiving the last preview request to its image, in milliseconds.
    pub(super) latency_ms: Option<f64>,
    /// Per node: state and GPU time of the last preview.
    pub(super) costs: BTreeMap<String, (StepState, Option<f64>)>,
    /// The running export's step, step count and step name.
    pub(super) exporting: Option<(usize, usize, String)>,
    /// Set to cancel the running export.
    cancel: Arc<AtomicBool>,
    /// How many large previews have come back (the timeline counts those it played).
    pub(super) delivered: u64,
    /// Poses asked while a clip played and the worker still rendered the last request
    /// (none: playing waits for each frame).
    pub(super) queued_while_playing: u64,
}

/// What a preview request was made from: the document without positions, the socket,
/// the model version, the pose, and whether it asked for the thumbnails (not while a
/// clip plays).
struct Requested {
    document: GraphDocument,
    socket: Endpoint,
    model_version: u64,
    pose: Option<ClipPose>,
    thumbnails: bool,
}

impl PreviewLink {
    /// Starts the worker on the device of `render_state` with `model`.
    pub(super) fn start(render_state: RenderState, model: Model) -> PreviewLink {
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
        PreviewLink {
            worker,
            generation: 0,
            requested: None,
            main_wanted: true,
            model_version: 0,
            render_state,
            wake,
            preview: None,
            thumbnails: BTreeMap::new(),
            stats: None,
            latency_ms: None,
            costs: BTreeMap::new(),
            exporting: None,
            cancel: Arc::default(),
            delivered: 0,
            queued_while_playing: 0,
        }
    }

    /// From now on the worker wakes `ctx` after each event.
    pub(super) fn wake(&self, ctx: &egui::Context) {
        if let Ok(mut wake) = self.wake.lock() {
            *wake = Some(ctx.clone());
        }
    }

    /// Whether the worker is still answering the last request.
    pub(super) fn rendering(&self) -> bool {
        self.worker.received < self.worker.sent
    }

    /// A shown image read back from its texture (tests).
    pub(super) fn read(&self, shown: &Shown) -> Option<Image> {
        let state = &self.render_state;
        read_display(&state.device, &state.queue, &shown.display).ok()
    }

    /// Sends a preview request when the graph, the previewed socket, the model or its
    /// pose changed and the graph checks (`checked`, called only then: the graph to
    /// render and whether it holds the output); a graph with problems keeps the last
    /// good frame, and where the output is cut off only thumbnails are shown. `sizes`: the preview's and each thumbnail's
    /// side; while a clip is `playing` only the preview is rendered, the thumbnails
    /// once it stops.
    pub(super) fn request(
        &mut self,
        doc: &GraphDocument,
        previewed: &Endpoint,
        sizes: (u32, u32),
        (pose, playing): (Option<ClipPose>, bool),
        checked: impl FnOnce() -> Result<(Graph, bool), Vec<Diagnostic>>,
    ) {
        // The same image asked again only for the thumbnails it went without. Compared
        // in place every frame (a copy or a RON text of a 200-node graph per frame cost
        // the UI milliseconds); copied only when it changed.
        let same = self.requested.as_ref().is_some_and(|r| {
            same_image(&r.document, doc)
                && (&r.socket, r.model_version, r.pose) == (previewed, self.model_version, pose)
                && (r.thumbnails || playing)
        });
        if same {
            return;
        }
        let key = Requested {
            document: doc.clone(),
            socket: previewed.clone(),
            model_version: self.model_version,
            pose,
            thumbnails: !playing,
        };
        let new_pose = self.requested.as_ref().is_none_or(|r| r.pose != pose);
        if playing && new_pose && self.rendering() {
            self.queued_while_playing += 1;
        }
        self.requested = Some(key);
        let Ok((graph, whole)) = checked() else {
            return;
        };
        self.main_wanted = whole;
        let socket_ok = graph
            .nodes
            .get(&previewed.node)
            .is_some_and(|n| n.spec.socket(true, &previewed.socket).is_some());
        let socket = if socket_ok {
            previewed.clone()
        } else {
            graph.output.clone()
        };
        self.generation += 1;
        let thumbnails = match playing {
            true => Vec::new(),
            false => preview::thumbnail_sockets(&graph),
        };
        self.worker.request(PreviewRequest {
            generation: self.generation,
            graph,
            socket,
            size: sizes.0,
            thumbnails,
            thumbnail_size: sizes.1,
            pose,
        });
    }

    /// Replaces the model; the next request renders again.
    pub(super) fn set_model(&mut self, model: Model) {
        self.worker.set_model(model);
        self.model_version += 1;
    }

    /// Sends reloaded shaders; the next request renders again, even though the graph is
    /// unchanged.
    pub(super) fn set_shaders(&mut self, overrides: ShaderOverrides) {
        self.worker.set_shaders(overrides);
        self.requested = None;
    }

    /// Starts an export (see [`PreviewWorker::export`]); `export`'s cancel flag is
    /// replaced by the one [`PreviewLink::cancel_export`] sets.
    pub(super) fn export(&mut self, mut export: Export) {
        self.exporting = Some((0, 1, "starting".to_string()));
        self.cancel = Arc::default();
        export.cancel = self.cancel.clone();
        self.worker.export(export);
    }

    /// Stops the running export before its next frame.
    pub(super) fn cancel_export(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Takes in the events that arrived since the last frame.
    pub(super) fn poll(&mut self, doc: &GraphDocument) -> Vec<Notice> {
        let events = self.worker.poll();
        self.receive(events, doc)
    }

    /// Blocks until the worker answered the last request.
    pub(super) fn wait(&mut self, doc: &GraphDocument) -> Vec<Notice> {
        let events = self.worker.wait();
        self.receive(events, doc)
    }

    /// Blocks until the running export is over.
    pub(super) fn wait_export(&mut self, doc: &GraphDocument) -> Vec<Notice> {
        let mut notices = Vec::new();
        while self.exporting.is_some() {
            match self.worker.wait_event() {
                Some(event) => notices.extend(self.receive(vec![event], doc)),
                None => break,
            }
        }
        notices
    }

    /// Keeps what the current generation's events bring; frees the thumbnails of nodes
    /// gone from `doc` or whose thumbnail it hides.
    fn receive(&mut self, events: Vec<PreviewEvent>, doc: &GraphDocument) -> Vec<Notice> {
        let mut notices = Vec::new();
        for event in events {
            match event {
                PreviewEvent::Main(result) => {
                    if result.generation != self.generation {
                        continue;
                    }
                    self.delivered += 1;
                    if !self.main_wanted {
                        continue;
                    }
                    self.latency_ms = Some(result.latency_ms);
                    match result.main {
                        Ok(display) => {
                            self.preview = Some(self.register(self.preview.as_ref(), display));
                            notices.push(Notice::Rendered);
                        }
                        Err(e) => notices.push(Notice::PreviewFailed(format!("preview: {e}"))),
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
                    notices.push(match e.outcome {
                        Ok(written) => Notice::Message(written, false),
                        Err(e) => Notice::Message(format!("export failed: {e}"), true),
                    });
                }
                PreviewEvent::Shaders(outcome) => notices.push(Notice::Shaders(outcome)),
                PreviewEvent::Done(_) => {}
                PreviewEvent::Failed(e) => {
                    notices.push(Notice::PreviewFailed(format!("no preview: {e}")))
                }
            }
        }
        // Nodes deleted, or whose thumbnail was hidden: their textures go too.
        let gone: Vec<String> = self
            .thumbnails
            .keys()
            .filter(|id| doc.nodes.get(*id).is_none_or(|n| n.thumbnail_hidden))
            .cloned()
            .collect();
        let mut renderer = self.render_state.renderer.write();
        for id in gone {
            if let Some(shown) = self.thumbnails.remove(&id) {
                renderer.free_texture(&shown.id);
            }
        }
        notices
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
    pub(super) fn forget_thumbnails(&mut self) {
        let mut renderer = self.render_state.renderer.write();
        for (_, shown) in std::mem::take(&mut self.thumbnails) {
            renderer.free_texture(&shown.id);
        }
    }
}

/// Whether two documents render the same images: equal but for what only the editor
/// reads (positions, collapse), so that moving or collapsing a node renders nothing. A
/// hidden thumbnail counts: it changes which thumbnails the request renders.
/// Destructured whole, so that a new field must be placed on one side or the other.
fn same_image(a: &GraphDocument, b: &GraphDocument) -> bool {
    let GraphDocument {
        version,
        meta,
        nodes,
        links,
        output,
    } = a;
    (version, meta, links, output) == (&b.version, &b.meta, &b.links, &b.output)
        && nodes.len() == b.nodes.len()
        && nodes.iter().zip(&b.nodes).all(|((id, x), (other, y))| {
            let NodeDocument {
                kind,
                pos: _,
                params,
                muted,
                collapsed: _,
                thumbnail_hidden,
            } = x;
            id == other
                && (kind, params, muted, thumbnail_hidden)
                    == (&y.kind, &y.params, &y.muted, &y.thumbnail_hidden)
        })
}
