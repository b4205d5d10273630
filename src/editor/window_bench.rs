//! `inkgraph bench --window`: the editor's frame times in its real window (#32: a
//! 200-node graph pans and zooms at 30 frames a second), the surface, its presenting
//! and the display server included, which kittest's frames (tests/editor/performance.rs)
//! leave out. The editor drives itself: once the preview and thumbnails are drawn, each
//! frame gets one wheel event at the middle of the graph, Shift+wheel (a pan) for
//! `frames` frames, then the plain wheel (a zoom about the pointer), turning back every
//! ten frames, and asks for the next frame at once. So frames follow each other as fast
//! as the machine draws them: events from outside (xdotool) came slower than frames, and
//! the rate measured was theirs.

use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The two gestures, in the order they are driven.
const GESTURES: [&str; 2] = ["pan", "zoom"];

/// Frames of a gesture left out of its times: the first after the other gesture (or
/// the wait) are the start of a new motion, not its steady state.
const SETTLING_FRAMES: usize = 5;

/// Frame times of one gesture, in milliseconds.
#[derive(Clone, Debug, Default)]
pub struct GestureTimes {
    /// `pan` or `zoom`.
    pub gesture: &'static str,
    /// Time from one frame's start to the next's.
    pub intervals_ms: Vec<f64>,
    /// Each frame's time on the UI thread: the UI, its tessellation and the recording
    /// of its painting, without the GPU's work or the wait for the last frame's
    /// presenting.
    pub cpu_ms: Vec<f64>,
    /// This process's CPU time over each interval, every thread: on a software
    /// adapter (lavapipe) its rasterizer's too. Steadier than the intervals, which
    /// move with how the threads share the cores.
    pub process_cpu_ms: Vec<f64>,
}

/// What a driven window measured.
#[derive(Clone, Debug, Default)]
pub struct WindowReport {
    /// The adapter the window draws with.
    pub adapter: String,
    /// One entry a gesture, in [`GESTURES`]' order.
    pub gestures: Vec<GestureTimes>,
}

/// The report, shared with the caller of the window (the window's loop owns the app
/// until the window closes).
pub(super) type SharedReport = Arc<Mutex<WindowReport>>;

/// Drives the window through the gestures and records their frames.
pub(super) struct WindowDrive {
    /// Timed frames a gesture.
    frames: usize,
    /// The preview was ready and the gestures began.
    started: bool,
    /// Frames driven since.
    driven: usize,
    /// The last frame's start, on the wall clock and this process's CPU clock.
    last: Option<(Instant, cpu_time::ProcessTime)>,
    report: SharedReport,
}

impl WindowDrive {
    pub(super) fn new(frames: usize, report: SharedReport) -> Self {
        WindowDrive {
            frames,
            started: false,
            driven: 0,
            last: None,
            report,
        }
    }

    /// Notes the adapter the window draws with.
    pub(super) fn set_adapter(&self, name: String) {
        self.lock().adapter = name;
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, WindowReport> {
        self.report.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Frames a gesture takes, settling included.
    fn per_gesture(&self) -> usize {
        self.frames + SETTLING_FRAMES
    }

    /// The gesture of frame `driven`, and its frame within it; `None` once all are done.
    fn gesture(&self, driven: usize) -> Option<(usize, usize)> {
        let g = driven / self.per_gesture();
        (g < GESTURES.len()).then(|| (g, driven % self.per_gesture()))
    }

    /// Adds this frame's wheel event at `pointer`, and asks for the next frame, once
    /// `ready` (the preview and thumbnails are drawn). Returns whether the gestures are
    /// done (the window is to close).
    pub(super) fn input(
        &mut self,
        ctx: &egui::Context,
        raw: &mut egui::RawInput,
        ready: bool,
        pointer: egui::Pos2,
    ) -> bool {
        if !self.started {
            // Waiting frames go on so that the worker's answers are received.
            ctx.request_repaint();
            self.started = ready;
            if !ready {
                return false;
            }
        }
        let Some((g, i)) = self.gesture(self.driven) else {
            return true;
        };
        let step = if i % 20 < 10 { 40.0 } else { -40.0 };
        let (delta, modifiers) = match GESTURES[g] {
            "pan" => (egui::vec2(step, 0.0), egui::Modifiers::SHIFT),
            _ => (egui::vec2(0.0, step), egui::Modifiers::NONE),
        };
        raw.events.extend([
            egui::Event::ModifiersChanged(modifiers),
            egui::Event::PointerMoved(pointer),
            egui::Event::MouseWheel {
                unit: egui::MouseWheelUnit::Point,
                delta,
                phase: egui::TouchPhase::Move,
                modifiers,
            },
        ]);
        ctx.request_repaint();
        false
    }

    /// Notes a frame that starts now; `cpu_seconds`: the UI thread's time of the one
    /// before. Frames before the gestures start are not timed.
    pub(super) fn frame(&mut self, cpu_seconds: Option<f32>) {
        if !self.started {
            return;
        }
        let now = (Instant::now(), cpu_time::ProcessTime::now());
        let last = self.last.replace(now);
        if let (Some((g, i)), Some((wall, cpu))) = (self.gesture(self.driven), last) {
            if i >= SETTLING_FRAMES {
                let mut report = self.lock();
                if report.gestures.len() <= g {
                    report.gestures.resize_with(g + 1, GestureTimes::default);
                }
                let entry = &mut report.gestures[g];
                entry.gesture = GESTURES[g];
                entry.intervals_ms.push((now.0 - wall).as_secs_f64() * 1e3);
                let process = now.1.duration_since(cpu);
                entry.process_cpu_ms.push(process.as_secs_f64() * 1e3);
                entry.cpu_ms.extend(cpu_seconds.map(|s| f64::from(s) * 1e3));
            }
        }
        self.driven += 1;
    }
}
