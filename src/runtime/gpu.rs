//! The headless device: any adapter wgpu finds (a real GPU, lavapipe, llvmpipe), honouring
//! `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`, with timestamp queries when the adapter has them.
//!
//! No wgpu error ends the process: wgpu's default handler panics on any validation or
//! out-of-memory error, so the device gets a handler that records errors instead, and
//! frames check that record (and error scopes) and return a [`RuntimeError`].

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::RuntimeError;

/// Errors wgpu reported outside any error scope, and whether the device was lost.
#[derive(Default)]
pub struct ErrorSink {
    uncaptured: Mutex<Vec<String>>,
    lost: Mutex<Option<String>>,
}

impl ErrorSink {
    /// Takes the errors recorded since the last call.
    pub fn take(&self) -> Vec<String> {
        std::mem::take(&mut *self.uncaptured.lock().unwrap_or_else(|e| e.into_inner()))
    }

    /// Why the device was lost, if it was.
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

/// What the adapter can render to and how many targets one pass may write.
#[derive(Clone, Copy, Debug)]
pub struct TargetCaps {
    /// `R32Float` and `Rgba32Float` are colour-renderable (Vulkan, Metal, DX12: yes; GL
    /// and WebGL2: no). Without them 32-bit float targets are written packed into
    /// `Rgba8Unorm` and unpacked by a compute pass (`runtime::float_targets`).
    pub float32: bool,
    /// Colour attachments one pass may write.
    pub max_attachments: u32,
    /// Bytes all colour attachments of one pass may take per sample.
    pub max_bytes_per_sample: u32,
}

/// The texture formats the runtime creates (socket formats, packed targets, depth).
pub const RUNTIME_FORMATS: [wgpu::TextureFormat; 6] = [
    wgpu::TextureFormat::Rgba16Float,
    wgpu::TextureFormat::R32Float,
    wgpu::TextureFormat::Rgba32Float,
    wgpu::TextureFormat::R8Unorm,
    wgpu::TextureFormat::Rgba8Unorm,
    wgpu::TextureFormat::Depth32Float,
];

/// A device and queue plus what we learned about the adapter. Clones share the device
/// (the editor's two preview renderers run on one).
#[derive(Clone)]
pub struct Gpu {
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter name, backend, driver.
    pub info: wgpu::AdapterInfo,
    /// Whether passes can be timed on the GPU.
    pub timestamps: bool,
    /// Largest 2D texture side.
    pub max_texture_side: u32,
    /// Largest buffer (bounds the readback of one image).
    pub max_buffer_size: u64,
    /// Render-target capabilities.
    pub targets: TargetCaps,
    /// Whether shaders may gather (`textureGather`: four texels in one instruction,
    /// GLSL ES 3.10 / GLSL 4.00). Vulkan, Metal, DX12 and WebGPU: yes. GL: where compute
    /// shaders are (ES 3.1, GL 4.3), which wgpu reports and GL contexts below those
    /// versions (WebGL2 among them) lack; there kernels load texel by texel.
    pub gathers: bool,
    /// Whether compute passes with three storage buffers can run (every backend but GL
    /// below ES 3.1 / GL 4.3): what posing a model that moves on the GPU needs
    /// (`runtime::skinning`); without it poses are written from the CPU.
    pub computes: bool,
    /// Errors wgpu reported outside error scopes, and device loss.
    pub errors: Arc<ErrorSink>,
    /// The usages the adapter allows for each of the formats the runtime creates (`RUNTIME_FORMATS`).
    pub allowed_usages: HashMap<wgpu::TextureFormat, wgpu::TextureUsages>,
}

/// A device opened without a window, with the instance and adapter it came from (what
/// egui's renderer needs to share it: the editor's tests draw on the runtime's device).
pub struct HeadlessDevice {
    /// The instance the adapter was found on.
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The logical device, requested with [`Gpu::device_descriptor`].
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl HeadlessDevice {
    /// Opens a device on the first of `backend_sets` that has an adapter.
    pub fn open(backend_sets: Vec<wgpu::Backends>) -> Result<HeadlessDevice, RuntimeError> {
        quiet_wsi_probe();
        let (instance, adapter) = pollster::block_on(pick_adapter(backend_sets))?;
        let info = adapter.get_info();
        // The G-buffer pass writes up to five targets (37 bytes per sample), above the
        // WebGPU default of 32: the descriptor asks for what the adapter really offers.
        let (device, queue) = pollster::block_on(
            adapter.request_device(&Gpu::device_descriptor(&adapter)),
        )
        .map_err(|e| RuntimeError::Device(format!("{} ({:?}): {e}", info.name, info.backend)))?;
        Ok(HeadlessDevice {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// The same, on `WGPU_BACKEND` or Vulkan/Metal/DX12, then GL (as [`Gpu::headless`]).
    pub fn open_default() -> Result<HeadlessDevice, RuntimeError> {
        HeadlessDevice::open(backend_sets())
    }
}

impl Gpu {
    /// Opens a device without a window. Errors say which adapters were seen and, when
    /// there are none, which package provides a software one.
    pub fn headless() -> Result<Gpu, RuntimeError> {
        Gpu::headless_on(backend_sets())
    }

    /// Opens a device on the first of `backend_sets` that has an adapter (tests compare
    /// backends with it; [`Gpu::headless`] passes `WGPU_BACKEND` or Vulkan/Metal/DX12,
    /// then GL).
    pub fn headless_on(backend_sets: Vec<wgpu::Backends>) -> Result<Gpu, RuntimeError> {
        let parts = HeadlessDevice::open(backend_sets)?;
        Ok(Gpu::wrap(&parts.adapter, parts.device, parts.queue))
    }

    /// What a device for the runtime is requested with: timestamps where the adapter has
    /// them, and [`Gpu::required_limits`]. The editor opens its window's device with it,
    /// so the window's device is one the runtime can render on.
    pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
        let mut required_features = wgpu::Features::empty();
        if adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            required_features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        wgpu::DeviceDescriptor {
            label: Some("inkgraph.device"),
            required_features,
            required_limits: Gpu::required_limits(adapter),
            ..Default::default()
        }
    }

    /// Wraps a device opened on `adapter` (headless, or an editor window's): reads the
    /// adapter's target capabilities and installs the error handler and the device-lost
    /// callback. The device must have been requested with [`Gpu::required_limits`].
    pub fn wrap(adapter: &wgpu::Adapter, device: wgpu::Device, queue: wgpu::Queue) -> Gpu {
        let allowed_usages: HashMap<_, _> = RUNTIME_FORMATS
            .into_iter()
            .map(|f| (f, adapter.get_texture_format_features(f).allowed_usages))
            .collect();
        let renderable =
            |format| allowed_usages[&format].contains(wgpu::TextureUsages::RENDER_ATTACHMENT);
        let limits = device.limits();
        let targets = TargetCaps {
            float32: renderable(wgpu::TextureFormat::R32Float)
                && renderable(wgpu::TextureFormat::Rgba32Float),
            max_attachments: limits.max_color_attachments,
            max_bytes_per_sample: limits.max_color_attachment_bytes_per_sample,
        };
        let errors = Arc::new(ErrorSink::default());
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            sink.uncaptured
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(error.to_string());
        }));
        let sink = errors.clone();
        device.set_device_lost_callback(move |reason, message| {
            *sink.lost.lock().unwrap_or_else(|e| e.into_inner()) =
                Some(format!("{reason:?}: {message}"));
        });
        let computes = adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
            && limits.max_storage_buffers_per_shader_stage >= 3;
        let gathers = adapter.get_info().backend != wgpu::Backend::Gl
            || adapter
                .get_downlevel_capabilities()
                .flags
                .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS);
        Gpu {
            timestamps: device.features().contains(wgpu::Features::TIMESTAMP_QUERY),
            gathers,
            computes,
            info: adapter.get_info(),
            max_texture_side: limits.max_texture_dimension_2d,
            max_buffer_size: limits.max_buffer_size,
            targets,
            errors,
            allowed_usages,
            device,
            queue,
        }
    }

    /// The limits to request on `adapter`: all it offers, since the G-buffer may write
    /// more bytes per sample than the WebGPU default.
    pub fn required_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
        adapter.limits()
    }

    /// Whether `adapter` is the one `WGPU_ADAPTER_NAME=wanted` names: its name contains
    /// `wanted`, ignoring case.
    pub fn is_named(adapter: &wgpu::Adapter, wanted: &str) -> bool {
        adapter
            .get_info()
            .name
            .to_lowercase()
            .contains(&wanted.to_lowercase())
    }

    /// "name (backend)" for messages and stats.
    pub fn describe(&self) -> String {
        format!("{} ({})", self.info.name, self.info.backend)
    }
}

/// Mesa's Vulkan WSI prints "error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment." on every instance when the variable is missing (CI runners, ssh, docker),
/// which reads like an inkgraph error. A headless device never presents, so a private
/// empty runtime directory is all it needs: set once, before the first instance, while
/// no other thread can be inside the drivers (every instance is created after this).
fn quiet_wsi_probe() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let valid = std::env::var_os("XDG_RUNTIME_DIR")
            .map(std::path::PathBuf::from)
            .is_some_and(|dir| dir.is_absolute() && dir.is_dir());
        if valid {
            return;
        }
        // One directory for all runs, never written to: nothing to clean up. Another
        // user's directory of that name fails the chmod and is left alone.
        let dir = std::env::temp_dir().join("inkgraph-xdg-runtime");
        let made = std::fs::create_dir_all(&dir).and_then(|()| {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700))?;
            }
            Ok(())
        });
        if made.is_ok() {
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    });
}

/// The backends to try: `WGPU_BACKEND` if set, else the primary ones (Vulkan, Metal,
/// DX12) and only when those have no adapter, GL: probing GL first prints EGL noise on
/// headless machines and finds llvmpipe, which lavapipe outperforms.
fn backend_sets() -> Vec<wgpu::Backends> {
    match wgpu::Backends::from_env() {
        Some(backends) => vec![backends],
        None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL],
    }
}

/// `WGPU_ADAPTER_NAME` (a case-insensitive substring) picks among all adapters; otherwise
/// wgpu's default choice, falling back to any adapter at all (software ones included).
async fn pick_adapter(
    backend_sets: Vec<wgpu::Backends>,
) -> Result<(wgpu::Instance, wgpu::Adapter), RuntimeError> {
    let mut last_seen = Vec::new();
    for backends in backend_sets {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        match pick_from(&instance, backends).await {
            Ok(adapter) => return Ok((instance, adapter)),
            Err(seen) => last_seen.extend(seen),
        }
    }
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        return Err(RuntimeError::NoAdapter(format!(
            "WGPU_ADAPTER_NAME={wanted} matches no adapter; adapters found: {}",
            if last_seen.is_empty() {
                "none".to_string()
            } else {
                last_seen.join(", ")
            }
        )));
    }
    Err(RuntimeError::NoAdapter(
        "no GPU adapter found (wgpu saw none on any backend). Without a GPU, install the \
         software Vulkan driver lavapipe: on Debian/Ubuntu `apt-get install mesa-vulkan-drivers` \
         (or Mesa's OpenGL: `apt-get install libegl-mesa0 libgl1-mesa-dri`). \
         WGPU_BACKEND (vulkan, gl, metal, dx12) and WGPU_ADAPTER_NAME select an adapter."
            .to_string(),
    ))
}

/// An adapter of `instance`, or the names of those seen when none fits.
async fn pick_from(
    instance: &wgpu::Instance,
    backends: wgpu::Backends,
) -> Result<wgpu::Adapter, Vec<String>> {
    let adapters = instance.enumerate_adapters(backends).await;
    let seen: Vec<String> = adapters
        .iter()
        .map(|a| format!("{} ({})", a.get_info().name, a.get_info().backend))
        .collect();
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        return adapters
            .into_iter()
            .find(|a| Gpu::is_named(a, &wanted))
            .ok_or(seen);
    }
    let options = wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::from_env()
            .unwrap_or(wgpu::PowerPreference::HighPerformance),
        ..Default::default()
    };
    if let Ok(adapter) = instance.request_adapter(&options).await {
        return Ok(adapter);
    }
    adapters.into_iter().next().ok_or(seen)
}
