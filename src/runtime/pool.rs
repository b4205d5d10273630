//! The texture pool: textures are kept between frames and handed out by (format, size),
//! so a plan's aliased slots and a pass's scratch targets reuse memory instead of
//! allocating every frame. It also measures the peak bytes in use.

use std::collections::HashMap;

use super::formats::texture_2d;

/// What a pooled texture is for; all pooled textures can be rendered to, read by passes
/// and copied out (read back).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TextureKey {
    /// Texel format.
    pub format: wgpu::TextureFormat,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl TextureKey {
    /// Bytes of one texture with this key.
    pub fn bytes(&self) -> u64 {
        let texel = self
            .format
            .block_copy_size(Some(wgpu::TextureAspect::All))
            .unwrap_or(4);
        u64::from(texel) * u64::from(self.width) * u64::from(self.height)
    }
}

/// A texture on loan from the pool.
pub struct PooledTexture {
    /// Its key.
    pub key: TextureKey,
    /// The texture.
    pub texture: wgpu::Texture,
    /// Its default view.
    pub view: wgpu::TextureView,
}

/// Free textures by key, plus accounting of what is on loan.
#[derive(Default)]
pub struct TexturePool {
    /// What the adapter allows per format (a format missing here gets what is asked).
    allowed: HashMap<wgpu::TextureFormat, wgpu::TextureUsages>,
    free: HashMap<TextureKey, Vec<PooledTexture>>,
    in_use_bytes: u64,
    peak_bytes: u64,
    scratch_bytes: u64,
}

/// The usages a pooled texture of `format` is created with, out of those the adapter
/// allows: colour textures are rendered to, read and copied out; 32-bit floats may also
/// be written as storage (where they cannot be rendered to, e.g. on GL); depth textures
/// are attachments read by comparison.
pub fn usages_for(
    format: wgpu::TextureFormat,
    allowed: Option<wgpu::TextureUsages>,
) -> wgpu::TextureUsages {
    use wgpu::TextureUsages as U;
    let wanted = if format.is_depth_stencil_format() {
        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING
    } else if matches!(
        format,
        wgpu::TextureFormat::R32Float | wgpu::TextureFormat::Rgba32Float
    ) {
        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC | U::COPY_DST | U::STORAGE_BINDING
    } else {
        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC | U::COPY_DST
    };
    allowed.map_or(wanted, |a| wanted & a)
}

impl TexturePool {
    /// An empty pool for an adapter that allows `allowed` per format.
    pub fn new(allowed: HashMap<wgpu::TextureFormat, wgpu::TextureUsages>) -> Self {
        TexturePool {
            allowed,
            ..Default::default()
        }
    }

    /// A texture for `key`: a free one if any, else a new one.
    pub fn acquire(&mut self, device: &wgpu::Device, key: TextureKey) -> PooledTexture {
        let texture = self
            .free
            .get_mut(&key)
            .and_then(|free| {
                // Always the same free texture (the least by wgpu's order), not the last
                // released: a steady frame then binds the same textures as the one
                // before, and its cached bind groups hit.
                let least =
                    (0..free.len()).min_by(|a, b| free[*a].texture.cmp(&free[*b].texture))?;
                Some(free.swap_remove(least))
            })
            .unwrap_or_else(|| {
                let texture = device.create_texture(&texture_2d(
                    "pool.texture",
                    (key.width, key.height),
                    key.format,
                    usages_for(key.format, self.allowed.get(&key.format).copied()),
                ));
                let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
                PooledTexture { key, texture, view }
            });
        self.in_use_bytes += key.bytes();
        self.peak_bytes = self.peak_bytes.max(self.in_use_bytes);
        texture
    }

    /// Gives a texture back. Commands already recorded that use it stay valid: wgpu
    /// orders later passes that reuse it after them.
    pub fn release(&mut self, texture: PooledTexture) {
        self.in_use_bytes = self.in_use_bytes.saturating_sub(texture.key.bytes());
        self.free.entry(texture.key).or_default().push(texture);
    }

    /// Starts measuring a new frame's peak and total.
    pub fn reset_peak(&mut self) {
        self.peak_bytes = self.in_use_bytes;
        self.scratch_bytes = 0;
    }

    /// A texture for a pass's own use (a depth attachment, a ping-pong target), counted
    /// apart so statistics can say what a frame would take without any reuse.
    pub fn acquire_scratch(&mut self, device: &wgpu::Device, key: TextureKey) -> PooledTexture {
        self.scratch_bytes += key.bytes();
        self.acquire(device, key)
    }

    /// Bytes of every scratch loan since [`TexturePool::reset_peak`].
    pub fn scratch_bytes(&self) -> u64 {
        self.scratch_bytes
    }

    /// The most bytes on loan at once since [`TexturePool::reset_peak`].
    pub fn peak_bytes(&self) -> u64 {
        self.peak_bytes
    }
}
