//! The editor window's loop: winit's events, egui-winit's input and platform output,
//! [`Painter`] and a thread that presents. It replaces eframe's loop for one reason,
//! measured (#32, `bench --window`): on a machine without a GPU, presenting a frame
//! waits for lavapipe to finish drawing it and then copies it to the display server,
//! and eframe does that on the UI thread, so no frame's UI was built while the last
//! one was drawn. Here the UI of the next frame is built while the present thread
//! waits; the surface is acquired again only once the last frame is presented.

use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use egui::{ViewportCommand, ViewportId};
use egui_wgpu::{RenderState, RendererOptions, WgpuConfiguration, WgpuSetup};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::window::{Window as WinitWindow, WindowId};

use super::painter::Painter;
use crate::editor::app::{EditorApp, EditorError};

/// Makes the app once its window and device exist.
pub(super) type MakeApp = Box<dyn FnOnce(RenderState) -> Result<EditorApp, EditorError>>;

/// Opens a window built by `viewport` and runs `make_app`'s app in it until it closes.
pub(super) fn run(
    viewport: egui::ViewportBuilder,
    config: WgpuConfiguration,
    make_app: MakeApp,
) -> Result<(), EditorError> {
    let window_error = |e: &dyn std::fmt::Display| EditorError::Window(e.to_string());
    let event_loop = EventLoop::<Wake>::with_user_event()
        .build()
        .map_err(|e| window_error(&e))?;
    let mut runner = Runner {
        viewport,
        config,
        make_app: Some(make_app),
        proxy: event_loop.create_proxy(),
        open: None,
        error: None,
    };
    event_loop
        .run_app(&mut runner)
        .map_err(|e| window_error(&e))?;
    match runner.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// What wakes the loop from outside winit: egui asking for a frame (a worker's answer
/// arrived, an animation runs).
#[derive(Debug)]
enum Wake {
    Repaint(Instant),
}

struct Runner {
    viewport: egui::ViewportBuilder,
    config: WgpuConfiguration,
    make_app: Option<MakeApp>,
    proxy: EventLoopProxy<Wake>,
    /// The window, once winit has resumed.
    open: Option<Open>,
    error: Option<EditorError>,
}

/// A window and what draws in it.
struct Open {
    /// First, so that it is dropped first: the last frame is presented before the
    /// surface goes.
    presenter: Presenter,
    window: Arc<WinitWindow>,
    surface: wgpu::Surface<'static>,
    surface_config: wgpu::SurfaceConfiguration,
    /// The window changed size since the surface was configured.
    reconfigure: bool,
    render_state: RenderState,
    painter: Painter,
    input: egui_winit::State,
    info: egui::ViewportInfo,
    /// Clipboard events asked for by the last frame's viewport commands.
    pending_events: Vec<egui::Event>,
    app: EditorApp,
    /// When egui wants its next frame.
    repaint_at: Option<Instant>,
    /// The last frame's time on the UI thread: the UI, its tessellation and recording its
    /// painting, without waiting for the display.
    last_frame_seconds: Option<f32>,
}

impl ApplicationHandler<Wake> for Runner {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.open.is_some() {
            return;
        }
        let Some(make_app) = self.make_app.take() else {
            return;
        };
        match Open::new(
            event_loop,
            &self.viewport,
            &self.config,
            &self.proxy,
            make_app,
        ) {
            Ok(open) => self.open = Some(open),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(open) = &mut self.open else {
            return;
        };
        match &event {
            WindowEvent::RedrawRequested => {
                if !open.frame() {
                    open.app.on_exit();
                    event_loop.exit();
                }
                return;
            }
            WindowEvent::Resized(_) => open.reconfigure = true,
            WindowEvent::CloseRequested => {
                // Asked of the app in the next frame, which may cancel it (unsaved work).
                open.info.events.push(egui::ViewportEvent::Close);
                open.window.request_redraw();
            }
            _ => {}
        }
        if open.input.on_window_event(&open.window, &event).repaint {
            open.window.request_redraw();
        }
    }

    fn user_event(&mut self, _: &ActiveEventLoop, Wake::Repaint(when): Wake) {
        if let Some(open) = &mut self.open {
            open.repaint_by(when);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(open) = &mut self.open else {
            return;
        };
        match open.repaint_at {
            Some(at) if at <= Instant::now() => {
                open.repaint_at = None;
                open.window.request_redraw();
                event_loop.set_control_flow(ControlFlow::Wait);
            }
            Some(at) => event_loop.set_control_flow(ControlFlow::WaitUntil(at)),
            None => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }
}

impl Open {
    fn new(
        event_loop: &ActiveEventLoop,
        viewport: &egui::ViewportBuilder,
        config: &WgpuConfiguration,
        proxy: &EventLoopProxy<Wake>,
        make_app: MakeApp,
    ) -> Result<Self, EditorError> {
        let gpu_error = |e: &dyn std::fmt::Display| EditorError::Gpu(e.to_string());
        let ctx = egui::Context::default();
        let window = egui_winit::create_window(&ctx, event_loop, viewport)
            .map_err(|e| EditorError::Window(e.to_string()))?;
        let window = Arc::new(window);
        // wgpu's GL backend (EGL) opens its instance on the window's display.
        let mut config = config.clone();
        if let WgpuSetup::CreateNew(create_new) = &mut config.wgpu_setup {
            create_new
                .display_handle
                .get_or_insert_with(|| Box::new(event_loop.owned_display_handle()));
        }
        let config = &config;
        let instance = pollster::block_on(config.wgpu_setup.new_instance());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| gpu_error(&e))?;
        let render_state = pollster::block_on(RenderState::create(
            config,
            &instance,
            Some(&surface),
            RendererOptions::default(),
        ))
        .map_err(|e| gpu_error(&e))?;
        let size = window.inner_size();
        let mut surface_config = surface
            .get_default_config(&render_state.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| gpu_error(&"the window's surface does not fit the adapter"))?;
        surface_config.format = render_state.target_format;
        // egui blends in gamma space: an sRGB surface is drawn through a plain view.
        surface_config.view_formats = vec![render_state.target_format.remove_srgb_suffix()];
        surface_config.present_mode = config.surface.present_mode;
        surface.configure(&render_state.device, &surface_config);

        let proxy = proxy.clone();
        ctx.set_request_repaint_callback(move |info| {
            if let Some(at) = Instant::now().checked_add(info.delay) {
                // Fails only once the loop has ended.
                let _ = proxy.send_event(Wake::Repaint(at));
            }
        });
        let max_texture_side = render_state.device.limits().max_texture_dimension_2d as usize;
        let input = egui_winit::State::new(
            ctx.clone(),
            ViewportId::ROOT,
            event_loop,
            Some(window.scale_factor() as f32),
            event_loop.system_theme(),
            Some(max_texture_side),
        );
        let mut info = egui::ViewportInfo::default();
        egui_winit::update_viewport_info(&mut info, &ctx, &window, true);
        let painter = Painter::new(&render_state);
        let app = make_app(render_state.clone())?;
        let presenter = Presenter::start(render_state.queue.clone());
        window.request_redraw();
        Ok(Open {
            presenter,
            window,
            surface,
            surface_config,
            reconfigure: false,
            render_state,
            painter,
            input,
            info,
            pending_events: Vec::new(),
            app,
            repaint_at: None,
            last_frame_seconds: None,
        })
    }

    /// Runs one frame; returns whether the window stays open.
    fn frame(&mut self) -> bool {
        let started = Instant::now();
        let ctx = self.input.egui_ctx().clone();
        egui_winit::update_viewport_info(&mut self.info, &ctx, &self.window, false);
        let mut raw = self.input.take_egui_input(&self.window);
        raw.viewports = std::iter::once((ViewportId::ROOT, self.info.clone())).collect();
        raw.events.append(&mut self.pending_events);
        self.info.events.clear();
        self.app.raw_input_hook(&ctx, &mut raw);
        let close_requested = raw.viewport().close_requested();

        let seconds = self.last_frame_seconds;
        let mut output = ctx.run_ui(raw, |ui| self.app.frame(ui, seconds));
        self.input
            .handle_platform_output(&self.window, output.platform_output);
        let (mut commands, repaint_delay) = output
            .viewport_output
            .remove(&ViewportId::ROOT)
            .map_or((Vec::new(), Duration::MAX), |v| {
                (v.commands, v.repaint_delay)
            });
        let cancelled = commands.contains(&ViewportCommand::CancelClose);
        commands.retain(|c| *c != ViewportCommand::CancelClose);
        let mut actions = Vec::new();
        egui_winit::process_viewport_commands(
            &ctx,
            &mut self.info,
            commands,
            &self.window,
            &mut actions,
        );
        self.pending_events
            .extend(actions.into_iter().filter_map(|action| match action {
                egui_winit::ActionRequested::Cut => Some(egui::Event::Cut),
                egui_winit::ActionRequested::Copy => Some(egui::Event::Copy),
                egui_winit::ActionRequested::Paste => {
                    self.input.clipboard_text().map(egui::Event::Paste)
                }
                // The editor takes no screenshots of its window.
                egui_winit::ActionRequested::Screenshot(_) => None,
            }));
        if !self.info.events.is_empty() {
            // The app asked to close: the next frame asks it again, as a close button.
            self.window.request_redraw();
        }
        if close_requested && !cancelled {
            // The window goes, and its textures with it.
            let mut textures = output.textures_delta;
            textures.clear();
            return false;
        }

        let primitives = ctx.tessellate(output.shapes, output.pixels_per_point);
        let clear = self.app.clear_color(&ctx.global_style().visuals);
        let mut textures = output.textures_delta;
        let waited = self.paint(&primitives, &mut textures, output.pixels_per_point, clear);
        self.last_frame_seconds = Some((started.elapsed() - waited).as_secs_f32());

        // Duration::MAX, egui's "no frame wanted", has no instant.
        if let Some(at) = Instant::now().checked_add(repaint_delay) {
            self.repaint_by(at);
        }
        true
    }

    /// Asks for a frame by `at`, or by when one was asked for already if sooner.
    fn repaint_by(&mut self, at: Instant) {
        self.repaint_at = Some(self.repaint_at.map_or(at, |t| t.min(at)));
    }

    /// Draws the frame on the surface and hands it to the present thread, once the last
    /// one is presented; returns how long that took.
    fn paint(
        &mut self,
        primitives: &[egui::ClippedPrimitive],
        textures: &mut egui::TexturesDelta,
        pixels_per_point: f32,
        clear: [f32; 4],
    ) -> Duration {
        let waited = self.presenter.wait();
        self.painter.update_textures(&self.render_state, textures);
        let frame = self.acquire();
        let Some(frame) = frame else {
            self.painter.free_textures(&self.render_state, textures);
            return waited;
        };
        let device = &self.render_state.device;
        let view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.surface_config.format.remove_srgb_suffix()),
            ..Default::default()
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        let size_px = [self.surface_config.width, self.surface_config.height];
        self.painter.paint(
            &self.render_state,
            &mut encoder,
            &view,
            size_px,
            pixels_per_point,
            clear,
            primitives,
        );
        self.render_state.queue.submit([encoder.finish()]);
        self.painter.free_textures(&self.render_state, textures);
        self.window.pre_present_notify();
        self.presenter.present(frame);
        waited
    }
}

impl Open {
    /// The surface's next texture, configured again first when the window's size
    /// changed; `None` when there is none to draw on this time.
    fn acquire(&mut self) -> Option<wgpu::SurfaceTexture> {
        let size = self.window.inner_size();
        if self.reconfigure && size.width > 0 && size.height > 0 {
            self.surface_config.width = size.width;
            self.surface_config.height = size.height;
            self.surface
                .configure(&self.render_state.device, &self.surface_config);
            self.reconfigure = false;
        }
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame) => Some(frame),
            wgpu::CurrentSurfaceTexture::Suboptimal(frame) => {
                self.reconfigure = true;
                Some(frame)
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                // Configured again before the next frame, which is asked for now.
                self.reconfigure = true;
                self.window.request_redraw();
                None
            }
            // Occluded, timed out: nothing to draw on this time.
            _ => None,
        }
    }
}

/// A thread that presents frames, one at a time.
struct Presenter {
    /// Presents here when the thread could not start.
    queue: wgpu::Queue,
    frames: Option<mpsc::Sender<wgpu::SurfaceTexture>>,
    presented: mpsc::Receiver<()>,
    /// A frame was sent and its presenting has not been waited for.
    in_flight: bool,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Presenter {
    fn start(queue: wgpu::Queue) -> Self {
        let (frames, to_present) = mpsc::channel::<wgpu::SurfaceTexture>();
        let (done, presented) = mpsc::channel();
        let thread_queue = queue.clone();
        let thread = std::thread::Builder::new()
            .name("inkgraph present".into())
            .spawn(move || {
                for frame in to_present {
                    thread_queue.present(frame);
                    if done.send(()).is_err() {
                        break;
                    }
                }
            })
            .ok();
        Presenter {
            queue,
            frames: Some(frames),
            presented,
            in_flight: false,
            thread,
        }
    }

    /// Presents `frame` on the thread, or here when the thread could not start.
    fn present(&mut self, frame: wgpu::SurfaceTexture) {
        match (&self.thread, &self.frames) {
            (Some(_), Some(frames)) => match frames.send(frame) {
                Ok(()) => self.in_flight = true,
                Err(mpsc::SendError(frame)) => self.queue.present(frame),
            },
            _ => self.queue.present(frame),
        }
    }

    /// Waits until the frame sent last is presented; returns for how long.
    fn wait(&mut self) -> Duration {
        let start = Instant::now();
        if std::mem::take(&mut self.in_flight) {
            // An error means the thread has ended: nothing is presenting.
            let _ = self.presented.recv();
        }
        start.elapsed()
    }
}

impl Drop for Presenter {
    fn drop(&mut self) {
        self.wait();
        self.frames = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}
