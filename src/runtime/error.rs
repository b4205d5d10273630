//! Runtime errors: device, shaders, models and graphs that cannot be executed, and the
//! wgpu error scopes a frame and each node's passes are recorded in, so a wgpu error
//! names the node whose pass it came from.

use crate::plan::Plan;

/// Why a frame could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    /// No adapter at all, or none matching `WGPU_ADAPTER_NAME`.
    #[error("{0}")]
    NoAdapter(String),
    /// The adapter refused to open a device.
    #[error("cannot open a GPU device on {0}")]
    Device(String),
    /// A shader failed to compose or validate (a build defect, reported with its file).
    #[error("shader {file}: {message}")]
    Shader {
        /// The WGSL file.
        file: String,
        /// naga's report.
        message: String,
    },
    /// wgpu reported a validation or out-of-memory error while rendering.
    #[error("GPU error while rendering: {0}")]
    Gpu(String),
    /// wgpu reported an error in a node's pipeline or passes.
    #[error("node \"{node}\": GPU error: {message}")]
    NodeGpu {
        /// Node id.
        node: String,
        /// wgpu's report.
        message: String,
    },
    /// A node's pass needs more than the adapter allows (targets, bytes per sample).
    #[error("node \"{node}\": {message}")]
    Limits {
        /// Node id.
        node: String,
        /// What is needed and what the adapter allows.
        message: String,
    },
    /// The frame would need more memory than the budget or the adapter allows.
    #[error("{0}")]
    Memory(String),
    /// `--check-finite` found NaN or Inf in a pass's output.
    #[error("node \"{node}\": output \"{socket}\" holds {count} NaN/Inf texel(s), the first at pixel ({x}, {y})")]
    NonFinite {
        /// Node id.
        node: String,
        /// Output socket.
        socket: String,
        /// First bad pixel, column.
        x: u32,
        /// First bad pixel, row.
        y: u32,
        /// How many texels are not finite.
        count: u32,
    },
    /// The device was lost (driver reset, GPU removed); a new renderer is needed.
    #[error("the GPU device was lost: {0}")]
    DeviceLost(String),
    /// The graph cannot be planned (e.g. an impossible image size).
    #[error(transparent)]
    Plan(#[from] crate::plan::PlanError),
    /// The graph uses a kind this build does not implement.
    #[error("node \"{node}\": kind \"{kind}\" has no implementation")]
    UnknownKind {
        /// Node id.
        node: String,
        /// Kind name.
        kind: String,
    },
    /// A graph whose structure the runtime cannot execute (e.g. two scene nodes).
    #[error("{0}")]
    Graph(String),
    /// The camera could not be set up for this model.
    #[error(transparent)]
    Model(#[from] crate::scene::ModelError),
    /// A renderer setting out of its range (e.g. a supersampling factor of 5).
    #[error("{0}")]
    Setting(String),
    /// A node's texture file (paper, hatch) could not be read.
    #[error("node \"{node}\": {message}")]
    Texture {
        /// Node id.
        node: String,
        /// What went wrong, naming the file.
        message: String,
    },
}
/// Error scopes for validation, out-of-memory and internal errors, popped together.
pub(super) struct ErrorScopes {
    scopes: Vec<wgpu::ErrorScopeGuard>,
}

impl ErrorScopes {
    pub(super) fn push(device: &wgpu::Device) -> Self {
        ErrorScopes {
            scopes: [
                wgpu::ErrorFilter::Validation,
                wgpu::ErrorFilter::OutOfMemory,
                wgpu::ErrorFilter::Internal,
            ]
            .into_iter()
            .map(|filter| device.push_error_scope(filter))
            .collect(),
        }
    }

    /// The first error caught, as text. Native wgpu resolves the futures at once.
    pub(super) fn pop(mut self) -> Option<String> {
        let mut first = None;
        while let Some(scope) = self.scopes.pop() {
            if let Some(error) = pollster::block_on(scope.pop()) {
                first.get_or_insert(error.to_string());
            }
        }
        first
    }
}

impl Drop for ErrorScopes {
    /// Scopes must be popped in the reverse order of their pushes.
    fn drop(&mut self) {
        while let Some(scope) = self.scopes.pop() {
            drop(scope);
        }
    }
}

impl ErrorScopes {
    /// Runs `encode` (a node's passes) inside scopes of its own: a wgpu error it caused
    /// fails it naming `node`.
    pub(super) fn around(
        device: &wgpu::Device,
        node: &str,
        encode: impl FnOnce() -> Result<(), RuntimeError>,
    ) -> Result<(), RuntimeError> {
        let scopes = ErrorScopes::push(device);
        let encoded = encode();
        match scopes.pop() {
            Some(message) if encoded.is_ok() => Err(RuntimeError::NodeGpu {
                node: node.to_string(),
                message,
            }),
            _ => encoded,
        }
    }
}

/// A frame-level wgpu error, attributed to the node whose pass it names (passes are
/// labelled with node ids) when it names one.
pub(super) fn blame(message: String, plan: &Plan) -> RuntimeError {
    match plan
        .steps
        .iter()
        .find(|s| message.contains(&format!("'{}'", s.node)))
    {
        Some(step) => RuntimeError::NodeGpu {
            node: step.node.clone(),
            message,
        },
        None => RuntimeError::Gpu(message),
    }
}
