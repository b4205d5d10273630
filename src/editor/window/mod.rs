//! The editor's window: its loop ([`runner`]) and painter ([`painter`]), its device
//! (requested like the runtime's), the headless equivalent for tests, closing, and what
//! the app knows of its window (egui's context, the title shown, whether closing is
//! allowed). Separate because none
//! of it is about the graph: it is where the editor meets the windowing system.

use std::sync::Arc;

use egui_wgpu::RenderState;

use crate::runtime::{Gpu, HeadlessDevice};

use super::app::{EditorApp, EditorError, EditorOptions};
use super::files;
use super::frame_log::FrameLog;
use super::window_bench::{SharedReport, WindowDrive, WindowReport};

mod painter;
mod runner;

/// What the app knows of its window.
#[derive(Default)]
pub(super) struct Window {
    /// The UI's context, known after the first frame.
    pub(super) ctx: Option<egui::Context>,
    /// The title last sent to the window.
    title: String,
    /// Closing was confirmed (or there was nothing to lose).
    pub(super) allow_close: bool,
    /// Frame times printed on stderr (`INKGRAPH_FRAME_TIMES=1`).
    pub(super) frame_log: Option<FrameLog>,
    /// The window clears to the graph canvas's colour, so the canvas is not filled
    /// again ([`EditorApp::clear_color`]); kittest's frames, which draw on a
    /// background of their own, keep the filled canvas.
    pub(super) clears_to_canvas: bool,
    /// `bench --window`'s gestures.
    pub(super) drive: Option<WindowDrive>,
}

impl Window {
    /// Keeps `ctx` on the first frame; returns whether this was it.
    pub(super) fn first_frame(&mut self, ctx: &egui::Context) -> bool {
        if self.ctx.is_some() {
            return false;
        }
        self.ctx = Some(ctx.clone());
        true
    }

    /// Shows `title` when it differs from the one shown.
    pub(super) fn set_title(&mut self, ctx: &egui::Context, title: String) {
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
    }

    /// Closes the window, unsaved work or not.
    pub(super) fn close(&mut self) {
        self.allow_close = true;
        if let Some(ctx) = &self.ctx {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }
}

/// What the window's loop ([`runner`]) asks of the app.
impl EditorApp {
    /// One frame of the UI; `cpu`: the last frame's time on the UI thread.
    fn frame(&mut self, ui: &mut egui::Ui, cpu: Option<f32>) {
        if let Some(log) = &mut self.window.frame_log {
            log.frame(cpu);
        }
        if let Some(drive) = &mut self.window.drive {
            drive.frame(cpu);
        }
        self.show(ui);
    }

    /// The graph canvas's colour: the canvas covers the window but for the panels,
    /// and its fill, a second full-window layer, was the largest share of what
    /// lavapipe drew each frame (0.95 of the 2.2 million pixels of a 200-node graph's
    /// frame at 1400×860).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.extreme_bg_color.to_normalized_gamma_f32()
    }

    /// `bench --window`'s gestures, added to the window's input.
    fn raw_input_hook(&mut self, ctx: &egui::Context, raw: &mut egui::RawInput) {
        let ready = self.link.preview.is_some() && !self.link.rendering();
        let pointer = self.view.viewport.center();
        if let Some(drive) = &mut self.window.drive {
            if drive.input(ctx, raw, ready, pointer) {
                self.window.close();
            }
        }
    }

    /// The window closes.
    fn on_exit(&mut self) {
        self.save_state();
        // A clean exit with unsaved work the user chose to drop keeps the autosave
        // only until it is discarded; a crash leaves it for the next start.
        if self.window.allow_close && !self.is_dirty() {
            files::remove_autosave(self.session.file.as_deref(), &self.options.data_dir);
        }
    }
}

/// The window's size at start, in points (`bench --window`'s default too).
pub const WINDOW_SIZE: [f32; 2] = [1400.0, 860.0];

/// Opens the editor window and runs until it closes.
pub fn run(options: EditorOptions) -> Result<(), EditorError> {
    open(options, WINDOW_SIZE, None)
}

/// `bench --window`: opens the editor window at `size`, drives `frames` frames of each
/// gesture ([`WindowDrive`]) once its preview is drawn, closes it and returns their
/// times.
pub fn run_benchmark(
    options: EditorOptions,
    size: [f32; 2],
    frames: usize,
) -> Result<WindowReport, EditorError> {
    let report = SharedReport::default();
    open(
        options,
        size,
        Some(WindowDrive::new(frames, report.clone())),
    )?;
    let report = std::mem::take(&mut *report.lock().unwrap_or_else(|e| e.into_inner()));
    Ok(report)
}

/// Opens the window and runs until it closes.
fn open(
    options: EditorOptions,
    size: [f32; 2],
    drive: Option<WindowDrive>,
) -> Result<(), EditorError> {
    let viewport = egui::ViewportBuilder::default()
        .with_inner_size(size)
        .with_title("inkgraph")
        .with_app_id("inkgraph");
    runner::run(
        viewport,
        window_wgpu_options(),
        Box::new(move |render_state| {
            let adapter = render_state.adapter.get_info().name;
            let mut app = EditorApp::new(options, render_state)?;
            app.window.frame_log = FrameLog::from_env();
            app.window.clears_to_canvas = true;
            if let Some(drive) = &drive {
                drive.set_adapter(adapter);
            }
            app.window.drive = drive;
            Ok(app)
        }),
    )
}

/// The window's device: requested like the runtime's headless one
/// ([`Gpu::device_descriptor`]: timestamps, the G-buffer's limits), on the adapter
/// `WGPU_ADAPTER_NAME` names when it is set, so previews render on the device egui draws
/// with.
fn window_wgpu_options() -> egui_wgpu::WgpuConfiguration {
    use egui_wgpu::{WgpuConfiguration, WgpuSetup, WgpuSetupCreateNew};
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
    use egui_wgpu::{RendererOptions, WgpuConfiguration, WgpuSetup, WgpuSetupExisting};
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
