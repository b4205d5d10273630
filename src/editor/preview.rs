//! The preview: a worker thread that owns the runtime's [`Renderer`]s (incremental
//! mode) on the editor window's own wgpu device and renders what the editor asks, newest
//! request only, so the UI never waits on a frame. The preview is one frame of its
//! socket, the thumbnails one frame of all their sockets (`Renderer::frame` with several
//! roots); each result is a display texture (`Renderer::display`) that the editor
//! registers as an egui native texture: no pixel goes through the CPU.
//!
//! Two renderers: one for the large preview and one for the thumbnails, so the
//! thumbnails' small frames never evict the preview's cached nodes (the cache is per node
//! and per frame size). A request carries the pose (a clip, its rate and a time): each
//! renderer is set to it before its frame, so a new time re-runs only what depends on
//! the geometry. Exports run here too, between requests, on a renderer of their own.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Instant;

use crate::frames::{numbered, ClipTime};
use crate::graph::{Endpoint, Graph};
use crate::runtime::{
    DisplayTexture, FrameStats, Gpu, Renderer, RuntimeError, ShaderOverrides, StepState,
};
use crate::scene::Model;
use crate::untrusted::Confinement;

/// A pose of the model: `time` seconds into clip `clip` (an index into the model's
/// clips), the camera framing every pose of the clip sampled at `fps`
/// ([`Renderer::set_clip`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipPose {
    /// The clip.
    pub clip: usize,
    /// The frame rate the clip is framed at.
    pub fps: f32,
    /// Seconds from the clip's start.
    pub time: f32,
}

/// What to render.
#[derive(Clone)]
pub struct PreviewRequest {
    /// Increases with every request; results carry it back.
    pub generation: u64,
    /// The checked graph.
    pub graph: Graph,
    /// The socket shown large.
    pub socket: Endpoint,
    /// Size of the large preview (square).
    pub size: u32,
    /// Sockets to render as thumbnails (one per node), with their size.
    pub thumbnails: Vec<Endpoint>,
    /// Thumbnail size (square).
    pub thumbnail_size: u32,
    /// The model's pose; `None`: the rest pose.
    pub pose: Option<ClipPose>,
}

/// A finished render.
pub struct PreviewResult {
    /// The request it answers.
    pub generation: u64,
    /// The large preview, or why it failed.
    pub main: Result<DisplayTexture, String>,
    /// Its frame statistics (states and GPU times per node).
    pub stats: Option<FrameStats>,
    /// From request to image, in milliseconds.
    pub latency_ms: f64,
}

/// A display texture and the egui texture id it is shown under (the editor registers
/// it with egui's renderer as a native texture).
pub struct Shown {
    /// egui's id for it.
    pub id: egui::TextureId,
    /// The texture.
    pub display: DisplayTexture,
}

impl Shown {
    /// The size it is drawn at inside `bound`, its aspect kept: a frame is square, a
    /// map's layers are wide.
    pub fn fitted(&self, bound: egui::Vec2) -> egui::Vec2 {
        let size = self.display.texture.size();
        let (width, height) = (size.width.max(1) as f32, size.height.max(1) as f32);
        let scale = (bound.x / width).min(bound.y / height);
        egui::vec2(width * scale, height * scale)
    }
}

/// A finished thumbnail.
pub struct ThumbnailResult {
    /// The request it belongs to.
    pub generation: u64,
    /// The node.
    pub node: String,
    /// Its display texture.
    pub shown: DisplayTexture,
}

/// What an export renders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shot {
    /// One PNG of the model in this pose (`None`: the rest pose).
    Still(Option<ClipPose>),
    /// Frames 1 to `count` of clip `clip` at `fps`, frame F at (F − 1) / `fps` seconds
    /// and written to the path numbered F ([`crate::frames`]), as `inkgraph render
    /// --animation --frames 1-COUNT --fps FPS` writes them.
    Frames {
        /// The clip.
        clip: usize,
        /// Frames a second.
        fps: f32,
        /// How many frames.
        count: u32,
    },
}

/// An export to PNG: what the export dialog asks the worker for.
pub struct Export {
    /// The checked graph.
    pub graph: Graph,
    /// The image's size.
    pub size: (u32, u32),
    /// Supersampling factor.
    pub supersample: u32,
    /// The file (for frames: numbered).
    pub path: PathBuf,
    /// A still or a clip's frames.
    pub shot: Shot,
    /// Set to stop the export before its next frame (the frames written stay).
    pub cancel: Arc<AtomicBool>,
}

/// A finished PNG export.
pub struct ExportResult {
    /// What was written (or, cancelled, what was written before), or why nothing was.
    pub outcome: Result<String, String>,
}

/// Something the worker reports.
pub enum PreviewEvent {
    /// The large preview is ready.
    Main(PreviewResult),
    /// One thumbnail is ready.
    Thumbnail(ThumbnailResult),
    /// An export finished.
    Exported(ExportResult),
    /// An export reached step `step` of `of` (named).
    ExportStep {
        /// The step now running, from 0.
        step: usize,
        /// How many there are.
        of: usize,
        /// What it does.
        name: String,
    },
    /// A shader reload: whether anything changed, or why nothing did (file:line).
    Shaders(Result<bool, String>),
    /// Every image of this request (preview and thumbnails) has been sent, or the
    /// thumbnails were cut short by a newer job.
    Done(u64),
    /// The worker could not start (no GPU adapter).
    Failed(String),
}

enum Job {
    Render(Box<PreviewRequest>),
    Model(Box<Model>),
    Shaders(Box<ShaderOverrides>),
    Export(Box<Export>),
}

/// The handle the editor holds: send requests, poll results.
pub struct PreviewWorker {
    jobs: Option<Sender<Job>>,
    events: Receiver<PreviewEvent>,
    thread: Option<JoinHandle<()>>,
    /// The generation of the last request sent.
    pub sent: u64,
    /// The generation of the last request fully answered.
    pub received: u64,
}

impl PreviewWorker {
    /// Starts the worker on `gpu` (the window's device) with `model`; `wake` is called
    /// after each event so the UI repaints.
    pub fn start(gpu: Gpu, model: Model, wake: impl Fn() + Send + 'static) -> PreviewWorker {
        let (jobs, job_rx) = mpsc::channel::<Job>();
        let (event_tx, events) = mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("inkgraph-preview".to_string())
            .spawn(move || worker(gpu, model, job_rx, event_tx, wake))
            .expect("the OS can start a thread");
        PreviewWorker {
            jobs: Some(jobs),
            events,
            thread: Some(thread),
            sent: 0,
            received: 0,
        }
    }

    /// Asks for a render; older pending requests are dropped by the worker.
    pub fn request(&mut self, request: PreviewRequest) {
        self.sent = request.generation;
        self.send(Job::Render(Box::new(request)));
    }

    /// Replaces the model (a file dropped on the window).
    pub fn set_model(&mut self, model: Model) {
        self.send(Job::Model(Box::new(model)));
    }

    /// Reads shaders from `overrides` from now on (hot reload), if they all compose.
    pub fn set_shaders(&mut self, overrides: ShaderOverrides) {
        self.send(Job::Shaders(Box::new(overrides)));
    }

    /// Renders `export` to PNG as `inkgraph render` does, reporting each step (each
    /// frame).
    pub fn export(&mut self, export: Export) {
        self.send(Job::Export(Box::new(export)));
    }

    fn send(&self, job: Job) {
        if let Some(jobs) = &self.jobs {
            // A closed channel means the worker failed to start; that was reported.
            let _ = jobs.send(job);
        }
    }

    /// Events that arrived since the last call.
    pub fn poll(&mut self) -> Vec<PreviewEvent> {
        let mut out = Vec::new();
        while let Ok(event) = self.events.try_recv() {
            self.note(&event);
            out.push(event);
        }
        out
    }

    /// Blocks until the worker answered the last request (tests and export wait on it).
    pub fn wait(&mut self) -> Vec<PreviewEvent> {
        let mut out = self.poll();
        while self.received < self.sent {
            match self.events.recv() {
                Ok(event) => {
                    self.note(&event);
                    let failed = matches!(event, PreviewEvent::Failed(_));
                    out.push(event);
                    if failed {
                        break;
                    }
                }
                Err(_) => break,
            }
        }
        out
    }

    /// Blocks until the next event of any kind (an export's result).
    pub fn wait_event(&mut self) -> Option<PreviewEvent> {
        let event = self.events.recv().ok()?;
        self.note(&event);
        Some(event)
    }

    fn note(&mut self, event: &PreviewEvent) {
        match event {
            PreviewEvent::Done(generation) => self.received = *generation,
            // Nothing more will come: do not wait for it.
            PreviewEvent::Failed(_) => self.received = self.sent,
            _ => {}
        }
    }
}

impl Drop for PreviewWorker {
    fn drop(&mut self) {
        // Closing the channel ends the worker's loop after its current frame.
        self.jobs = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn worker(
    gpu: Gpu,
    mut model: Model,
    jobs: Receiver<Job>,
    events: Sender<PreviewEvent>,
    wake: impl Fn() + Send + 'static,
) {
    let send = |event| {
        let _ = events.send(event);
        wake();
    };
    let open = || -> Result<Renderer, String> {
        let mut renderer = Renderer::new(gpu.clone(), model.clone(), crate::nodes::registry())
            .map_err(|e| e.to_string())?;
        renderer.set_incremental(true);
        // The editor's paths are the user's own picks in its file browser, stored
        // relative to the graph wherever they lie (`render` confines them).
        renderer.set_confinement(Confinement::anywhere());
        Ok(renderer)
    };
    let (mut main, mut thumbs) = match (open(), open()) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            send(PreviewEvent::Failed(e));
            return;
        }
    };
    let mut pending: Option<Job> = None;
    loop {
        let job = match pending.take() {
            Some(job) => job,
            None => match jobs.recv() {
                Ok(job) => job,
                Err(_) => return,
            },
        };
        match job {
            Job::Model(new) => {
                main.set_model((*new).clone());
                thumbs.set_model((*new).clone());
                model = *new;
            }
            Job::Shaders(overrides) => {
                // Both renderers or neither: they check the same files.
                let outcome = main
                    .set_shaders((*overrides).clone())
                    .and_then(|changed| Ok(thumbs.set_shaders(*overrides)? || changed))
                    .map_err(|e| e.to_string());
                send(PreviewEvent::Shaders(outcome));
            }
            Job::Export(job) => {
                let step = |step, of, name| send(PreviewEvent::ExportStep { step, of, name });
                let outcome = export(&gpu, &model, &job, step);
                send(PreviewEvent::Exported(ExportResult { outcome }));
            }
            Job::Render(request) => {
                // Only the newest render request matters; keep other jobs in order.
                let mut request = request;
                loop {
                    match jobs.try_recv() {
                        Ok(Job::Render(newer)) => request = newer,
                        Ok(other) => {
                            pending = Some(other);
                            break;
                        }
                        Err(TryRecvError::Empty) => break,
                        Err(TryRecvError::Disconnected) => return,
                    }
                }
                let started = Instant::now();
                let socket = std::slice::from_ref(&request.socket);
                let (shown, stats) = if is_picture(&request.graph, &request.socket) {
                    (main.picture(&request.graph, &request.socket), None)
                } else {
                    match pose(&mut main, request.pose).and_then(|()| {
                        main.frame(&request.graph, request.size, request.size, socket)
                    }) {
                        Ok(frame) => (main.display(&frame.outputs[0]), Some(frame.stats)),
                        Err(e) => (Err(e), None),
                    }
                };
                // Latency is to the finished image: wait for the GPU (this thread
                // only; it also keeps the worker from queueing frames ahead of it).
                let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
                send(PreviewEvent::Main(PreviewResult {
                    generation: request.generation,
                    main: shown.map_err(|e| e.to_string()),
                    stats,
                    latency_ms: started.elapsed().as_secs_f64() * 1e3,
                }));
                // Every thumbnail in one frame: one plan, each node once; each
                // displayed and sent, unless a newer request makes them stale. A
                // parameter socket's is its kind's picture (`Renderer::picture`).
                // (None asked, while a clip plays: none rendered.)
                let size = request.thumbnail_size;
                let (pictures, sockets): (Vec<Endpoint>, Vec<Endpoint>) = request
                    .thumbnails
                    .iter()
                    .cloned()
                    .partition(|s| is_picture(&request.graph, s));
                let frame = match sockets.is_empty() {
                    true => Ok(Vec::new()),
                    false => pose(&mut thumbs, request.pose).and_then(|()| {
                        Ok(thumbs.frame(&request.graph, size, size, &sockets)?.outputs)
                    }),
                };
                for texture in frame.unwrap_or_default() {
                    match newer_job(&jobs, &mut pending) {
                        None => return,
                        Some(true) => break,
                        Some(false) => {}
                    }
                    if let Ok(shown) = thumbs.display(&texture) {
                        send(PreviewEvent::Thumbnail(ThumbnailResult {
                            generation: request.generation,
                            node: texture.socket.node.clone(),
                            shown,
                        }));
                    }
                }
                for socket in &pictures {
                    match newer_job(&jobs, &mut pending) {
                        None => return,
                        Some(true) => break,
                        Some(false) => {}
                    }
                    if let Ok(shown) = thumbs.picture(&request.graph, socket) {
                        send(PreviewEvent::Thumbnail(ThumbnailResult {
                            generation: request.generation,
                            node: socket.node.clone(),
                            shown,
                        }));
                    }
                }
                send(PreviewEvent::Done(request.generation));
            }
        }
    }
}

/// Whether a newer job has come (kept in `pending`), which makes the thumbnails still to
/// send stale; `None` once the editor has gone.
fn newer_job(jobs: &Receiver<Job>, pending: &mut Option<Job>) -> Option<bool> {
    if pending.is_some() {
        return Some(true);
    }
    match jobs.try_recv() {
        Ok(job) => {
            *pending = Some(job);
            Some(true)
        }
        Err(TryRecvError::Disconnected) => None,
        Err(TryRecvError::Empty) => Some(false),
    }
}

/// Whether `socket` is a parameter output of `graph` (a `tam` node's map): shown as its
/// kind's picture, not rendered as a frame.
pub fn is_picture(graph: &Graph, socket: &Endpoint) -> bool {
    graph
        .nodes
        .get(&socket.node)
        .is_some_and(|n| n.spec.param_output(&socket.socket).is_some())
}

/// Sets `renderer` to `pose`: the clip at its rate (framed anew only when either
/// changed, `Renderer::set_clip`), then the time.
fn pose(renderer: &mut Renderer, pose: Option<ClipPose>) -> Result<(), RuntimeError> {
    renderer.set_clip(pose.map(|p| p.clip), pose.map_or(1.0, |p| p.fps))?;
    if let Some(pose) = pose {
        renderer.set_time(pose.time);
    }
    Ok(())
}

/// The same steps as `inkgraph render`: a one-shot renderer (the previews' caches stay
/// as they are), posed, render, read back, 8-bit RGB PNG, atomic write; `step` is told
/// each (step, of, name), each frame for a clip's frames. Returns what was written.
fn export(
    gpu: &Gpu,
    model: &Model,
    job: &Export,
    step: impl Fn(usize, usize, String),
) -> Result<String, String> {
    let failed = |e: RuntimeError| e.to_string();
    let mut renderer =
        Renderer::new(gpu.clone(), model.clone(), crate::nodes::registry()).map_err(failed)?;
    renderer.set_confinement(Confinement::anywhere());
    renderer.set_supersample(job.supersample).map_err(failed)?;
    match job.shot {
        Shot::Still(still) => {
            pose(&mut renderer, still).map_err(failed)?;
            let steps = |n, name: &str| step(n, 4, name.to_string());
            let bytes = png(&mut renderer, &job.graph, job.size, steps)?;
            steps(3, "writing");
            write(&job.path, &bytes)?;
            Ok(format!("exported {}", job.path.display()))
        }
        Shot::Frames { clip, fps, count } => {
            renderer.set_clip(Some(clip), fps).map_err(failed)?;
            let times = ClipTime { start: 0.0, fps };
            let written = |n: u32| match n {
                0 => "no frame".to_string(),
                1 => numbered(&job.path, 1).display().to_string(),
                _ => format!(
                    "{} … {}",
                    numbered(&job.path, 1).display(),
                    numbered(&job.path, n).display()
                ),
            };
            for number in 1..=count {
                if job.cancel.load(Ordering::Relaxed) {
                    let done = number - 1;
                    return Ok(format!(
                        "export cancelled: wrote {done} of {count} frames ({})",
                        written(done)
                    ));
                }
                let at = (number - 1) as usize;
                step(at, count as usize, format!("frame {number} of {count}"));
                renderer.set_time(times.of(number));
                let bytes = png(&mut renderer, &job.graph, job.size, |_, _| {})?;
                write(&numbered(&job.path, number), &bytes)?;
            }
            Ok(format!("exported {} ({count} frames)", written(count)))
        }
    }
}

/// Renders `graph`'s output at `size` with `renderer` as it is posed, read back and
/// encoded as an 8-bit RGB PNG; `step` is told each step from 0 (3 is the caller's:
/// writing).
fn png(
    renderer: &mut Renderer,
    graph: &Graph,
    (width, height): (u32, u32),
    step: impl Fn(usize, &str),
) -> Result<Vec<u8>, String> {
    step(0, "rendering");
    let failed = |e: RuntimeError| format!("render failed: {e}");
    let output = std::slice::from_ref(&graph.output);
    let frame = renderer
        .frame(graph, width, height, output)
        .map_err(failed)?;
    step(1, "reading back");
    let image = renderer.read_back(&frame.outputs[0]).map_err(failed)?;
    step(2, "encoding the PNG");
    let mut bytes = Vec::new();
    image
        .to_rgb8()
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| format!("PNG encoding failed: {e}"))?;
    Ok(bytes)
}

/// Writes `bytes` to `path` atomically.
fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    super::files::write_atomic(path, bytes).map_err(|e| e.to_string())
}

/// Thumbnail sockets: the first output of each node whose thumbnail is not hidden (a
/// hidden one is left out of the frame's roots, so it costs nothing), a parameter
/// output where it has no other (a `tam` node's map, shown as its layers).
pub fn thumbnail_sockets(graph: &Graph) -> Vec<Endpoint> {
    graph
        .nodes
        .values()
        .filter(|n| !n.thumbnail_hidden)
        .filter_map(|n| {
            n.spec.sockets(true).next().map(|s| Endpoint {
                node: n.id.clone(),
                socket: s.name.to_string(),
            })
        })
        .collect()
}

/// Per-node summaries of a frame for the node bodies: state and GPU time.
pub fn node_costs(stats: &FrameStats) -> BTreeMap<String, (StepState, Option<f64>)> {
    stats
        .nodes
        .iter()
        .map(|n| (n.id.clone(), (n.state, n.gpu_ms)))
        .collect()
}
