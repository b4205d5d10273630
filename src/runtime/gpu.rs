//! The headless device: any adapter wgpu finds (a real GPU, lavapipe, llvmpipe), honouring
//! `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`, with timestamp queries when the adapter has them.

use super::RuntimeError;

/// A device and queue plus what we learned about the adapter.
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
}

impl Gpu {
    /// Opens a device without a window. Errors say which adapters were seen and, when
    /// there are none, which package provides a software one.
    pub fn headless() -> Result<Gpu, RuntimeError> {
        let adapter = pollster::block_on(pick_adapter())?;
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mut features = wgpu::Features::empty();
        if timestamps {
            features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        // The G-buffer pass writes up to five targets (37 bytes per sample), above the
        // WebGPU default of 32, so ask for what the adapter really offers.
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("inkgraph.device"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| RuntimeError::Device(format!("{} ({:?}): {e}", info.name, info.backend)))?;
        Ok(Gpu {
            device,
            queue,
            info,
            timestamps,
            max_texture_side: limits.max_texture_dimension_2d,
        })
    }

    /// "name (backend)" for messages and stats.
    pub fn describe(&self) -> String {
        format!("{} ({})", self.info.name, self.info.backend)
    }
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
async fn pick_adapter() -> Result<wgpu::Adapter, RuntimeError> {
    let mut last_seen = Vec::new();
    for backends in backend_sets() {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        match pick_from(&instance, backends).await {
            Ok(adapter) => return Ok(adapter),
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
         software Vulkan driver lavapipe: on Debian/Ubuntu `apt-get install mesa-vulkan-drivers`. \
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
        let wanted_lower = wanted.to_lowercase();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&wanted_lower))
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
