//! Socket textures as images a person sees, on the GPU: the editor's previews and
//! thumbnails are egui native textures of these, never copied through the CPU. One
//! full-screen pass of `shaders/runtime/display.wgsl` maps any socket format into an
//! `Rgba8Unorm` texture of display-encoded bytes (what egui-wgpu's native textures must
//! be), with the same mapping as
//! the PNG the CLI writes (`Image::to_rgb8`), except that depth and positions are scaled
//! by the far plane rather than by their largest value.

use crate::graph::{Endpoint, SocketType};

use super::formats::{format_of, texture_2d};
use super::frame::FrameTexture;
use super::gpu::Gpu;
use super::pipelines::{
    draw_fullscreen_triangle, fullscreen_render_pipeline, texture_entry, uniform_entry,
    PipelineCache, PipelineKey, Variant,
};
use super::readback::Image;
use super::readback::{map_read, record_copy};
use super::RuntimeError;

/// The format display textures have.
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

const WGSL: &str = include_str!("../../shaders/runtime/display.wgsl");

/// A socket's display texture and its view (what egui registers). Clones share it.
#[derive(Clone, Debug)]
pub struct DisplayTexture {
    /// The texture, `DISPLAY_FORMAT`.
    pub texture: wgpu::Texture,
    /// Its full view.
    pub view: wgpu::TextureView,
}

/// Display textures by socket, reused while the size stays the same.
#[derive(Default)]
pub struct Displays {
    textures: std::collections::HashMap<Endpoint, DisplayTexture>,
    /// The picture last uploaded to a socket's texture ([`Displays::upload`]), so that
    /// the editor's next request for the same picture (every edit elsewhere in the
    /// graph asks again) reuses the texture instead of converting and uploading it.
    pictures: std::collections::HashMap<Endpoint, image::GrayImage>,
    /// The params uniform of each (mode, single-channel) pair, made once.
    params: std::collections::HashMap<(u8, bool), wgpu::Buffer>,
}

impl Displays {
    /// The display form of `shown` (see the module doc), rendered now into the display
    /// texture of its socket ([`Renderer::display`](super::Renderer::display)).
    pub(super) fn draw(
        &mut self,
        (gpu, pipelines): (&Gpu, &mut PipelineCache),
        (frame_layout, frame_bind_group): (&wgpu::BindGroupLayout, &wgpu::BindGroup),
        shown: &FrameTexture,
    ) -> Result<DisplayTexture, RuntimeError> {
        let device = gpu.device.clone();
        let target = self.target(&device, &shown.socket, shown.texture.size());
        self.pictures.remove(&shown.socket);
        let mode = match shown.ty {
            SocketType::Normal => 1.0,
            SocketType::Depth | SocketType::Position => 2.0,
            _ => 0.0,
        };
        let single = if format_of(shown.ty).components() == 1 {
            1.0
        } else {
            0.0
        };
        let params = self
            .params
            .entry((mode as u8, single > 0.5))
            .or_insert_with(|| {
                wgpu::util::DeviceExt::create_buffer_init(
                    &device,
                    &wgpu::util::BufferInitDescriptor {
                        label: Some("display.params"),
                        contents: bytemuck::cast_slice(&[mode, single, 0.0f32, 0.0]),
                        usage: wgpu::BufferUsages::UNIFORM,
                    },
                )
            })
            .clone();
        let layout = pipelines.extra_layout(
            &device,
            "display.layout",
            &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(1, wgpu::ShaderStages::FRAGMENT),
            ],
        );
        let key = PipelineKey {
            kind: "runtime/display",
            variant: Variant::Own("display"),
            targets: vec![Some(DISPLAY_FORMAT)],
        };
        let pipeline = pipelines.pipeline(key, |cache| {
            let module = cache.module(&device, "runtime/display", WGSL)?;
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("display.pipeline_layout"),
                bind_group_layouts: &[Some(frame_layout), Some(&layout)],
                immediate_size: 0,
            });
            Ok(fullscreen_render_pipeline(
                &device,
                "display.pipeline",
                Some(&pipeline_layout),
                (&module, "fs_main"),
                &[Some(DISPLAY_FORMAT)],
            ))
        })?;
        // Cached by (layout, params, view): a preview shown again binds the same group.
        let group = pipelines.bind_group(
            &device,
            "display",
            &layout,
            (&[&params], &[&shown.view], &[]),
        );
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("display.encoder"),
        });
        draw_fullscreen_triangle(
            &mut encoder,
            "display.pass",
            (&target.view, wgpu::Color::BLACK),
            &pipeline,
            &[frame_bind_group, &group],
        );
        gpu.queue.submit([encoder.finish()]);
        Ok(target)
    }

    /// The display texture of `socket` showing `picture` (grey levels), uploaded now
    /// unless it already shows exactly that picture.
    pub(super) fn upload(
        &mut self,
        gpu: &Gpu,
        socket: &Endpoint,
        picture: image::GrayImage,
    ) -> DisplayTexture {
        let size = wgpu::Extent3d {
            width: picture.width(),
            height: picture.height(),
            depth_or_array_layers: 1,
        };
        let target = self.target(&gpu.device, socket, size);
        if self.pictures.get(socket) == Some(&picture) {
            return target;
        }
        let rgba: Vec<u8> = picture.iter().flat_map(|&g| [g, g, g, 255]).collect();
        gpu.queue.write_texture(
            target.texture.as_image_copy(),
            &rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * size.width),
                rows_per_image: Some(size.height),
            },
            size,
        );
        self.pictures.insert(socket.clone(), picture);
        target
    }

    /// The display texture of `socket`, made anew when its size changed.
    fn target(
        &mut self,
        device: &wgpu::Device,
        socket: &Endpoint,
        size: wgpu::Extent3d,
    ) -> DisplayTexture {
        let entry = self
            .textures
            .entry(socket.clone())
            .or_insert_with(|| new_display(device, size));
        if entry.texture.size() != size {
            *entry = new_display(device, size);
        }
        entry.clone()
    }
}

fn new_display(device: &wgpu::Device, size: wgpu::Extent3d) -> DisplayTexture {
    let texture = device.create_texture(&texture_2d(
        "display.texture",
        (size.width, size.height),
        DISPLAY_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
    ));
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    DisplayTexture { texture, view }
}

/// Reads a display texture back (blocking): the bytes egui shows, as a colour [`Image`]
/// of `byte / 255` (so `Image::to_rgb8` gives the same bytes). For tests and
/// screenshots; the editor itself never reads its previews back.
pub fn read_display(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    shown: &DisplayTexture,
) -> Result<Image, RuntimeError> {
    let size = shown.texture.size();
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("display.readback"),
    });
    let (buffer, row) = record_copy(device, &mut encoder, &shown.texture, 4, None);
    queue.submit([encoder.finish()]);
    let bytes = map_read(device, &buffer)?;
    let pixels = (0..size.height as usize)
        .flat_map(|y| {
            let line = &bytes[y * row as usize..];
            (0..size.width as usize)
                .map(move |x| std::array::from_fn(|c| f32::from(line[x * 4 + c]) / 255.0))
        })
        .collect();
    Ok(Image {
        width: size.width,
        height: size.height,
        ty: SocketType::Color,
        pixels,
    })
}
