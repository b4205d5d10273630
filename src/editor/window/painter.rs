//! Paints egui's meshes on the window's surface (shaders/editor/ui.wgsl). egui-wgpu's
//! renderer keeps the textures (the font atlas, the previews registered on it); this
//! draws with pipelines of its own because egui-wgpu's fragment shader, which kittest
//! needs, branches on a uniform between one texture sample and a four-tap filter, and
//! lavapipe runs both sides for every pixel. On a 200-node graph in a 1400×860 window
//! that branch was a third of the process's CPU time a frame (`bench --window`).
//! Meshes that sample only the atlas's white texel (fills, strokes, node frames) take a
//! pipeline that samples nothing.

use egui::epaint::{ClippedPrimitive, Mesh, Primitive, Vertex, WHITE_UV};
use egui_wgpu::RenderState;

/// The two fragment entries of shaders/editor/ui.wgsl.
struct Pipelines {
    flat: wgpu::RenderPipeline,
    textured: wgpu::RenderPipeline,
}

/// The window's egui painter.
pub(super) struct Painter {
    pipelines: Pipelines,
    screen: wgpu::Buffer,
    screen_group: wgpu::BindGroup,
    vertices: GrowingBuffer,
    indices: GrowingBuffer,
    /// The last frame's meshes gathered, kept so that their lists' room is reused.
    frame: Gathered,
}

/// A frame's meshes in one vertex and one index list, and a draw for each mesh that
/// has a visible scissor rectangle.
#[derive(Default)]
struct Gathered {
    vertices: Vec<Vertex>,
    indices: Vec<u32>,
    draws: Vec<Draw>,
}

/// A buffer that grows to fit a frame's meshes.
struct GrowingBuffer {
    buffer: wgpu::Buffer,
    usage: wgpu::BufferUsages,
}

impl GrowingBuffer {
    fn new(device: &wgpu::Device, usage: wgpu::BufferUsages) -> Self {
        GrowingBuffer {
            buffer: Self::create(device, usage, 1 << 16),
            usage,
        }
    }

    fn create(device: &wgpu::Device, usage: wgpu::BufferUsages, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("editor ui"),
            size,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Writes `bytes` from the start, growing first when they do not fit. Vertices (20
    /// bytes) and `u32` indices are whole multiples of wgpu's 4-byte copy alignment.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let size = bytes.len() as u64;
        if size > self.buffer.size() {
            self.buffer = Self::create(device, self.usage, size.next_power_of_two());
        }
        if size > 0 {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// One mesh's draw: its indices in the frame's index buffer, where its vertices start,
/// its scissor rectangle in pixels and whether it samples a texture.
struct Draw {
    indices: std::ops::Range<u32>,
    base_vertex: i32,
    scissor: [u32; 4],
    texture: egui::TextureId,
    textured: bool,
}

impl Painter {
    pub(super) fn new(render_state: &RenderState) -> Self {
        let device = &render_state.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("editor ui"),
            source: wgpu::ShaderSource::Wgsl(
                include_str!("../../../shaders/editor/ui.wgsl").into(),
            ),
        });
        let screen_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("editor ui screen"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("editor ui"),
            bind_group_layouts: &[Some(&screen_layout), Some(&texture_layout(device))],
            immediate_size: 0,
        });
        let pipeline = |entry: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Uint32],
                    })],
                    compilation_options: Default::default(),
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry),
                    targets: &[Some(wgpu::ColorTargetState {
                        // The surface is drawn through a plain view ([`runner`]).
                        format: render_state.target_format.remove_srgb_suffix(),
                        // egui's colours are premultiplied; its blend, as egui-wgpu's.
                        blend: Some(wgpu::BlendState {
                            color: wgpu::BlendComponent {
                                src_factor: wgpu::BlendFactor::One,
                                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                                operation: wgpu::BlendOperation::Add,
                            },
                            alpha: wgpu::BlendComponent {
                                src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
                                dst_factor: wgpu::BlendFactor::One,
                                operation: wgpu::BlendOperation::Add,
                            },
                        }),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                    compilation_options: Default::default(),
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let screen = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("editor ui screen"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let screen_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("editor ui screen"),
            layout: &screen_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: screen.as_entire_binding(),
            }],
        });
        Painter {
            pipelines: Pipelines {
                flat: pipeline("fs_flat"),
                textured: pipeline("fs_textured"),
            },
            screen,
            screen_group,
            vertices: GrowingBuffer::new(device, wgpu::BufferUsages::VERTEX),
            indices: GrowingBuffer::new(device, wgpu::BufferUsages::INDEX),
            frame: Gathered::default(),
        }
    }

    /// Applies the textures `textures` sets (egui's texture changes) to egui-wgpu's
    /// renderer, before the frame that draws with them.
    pub(super) fn update_textures(
        &self,
        render_state: &RenderState,
        textures: &mut egui::TexturesDelta,
    ) {
        let mut renderer = render_state.renderer.write();
        for (id, deltas) in std::mem::take(&mut textures.set) {
            for delta in &deltas {
                renderer.update_texture(&render_state.device, &render_state.queue, id, delta);
            }
        }
    }

    /// Records the drawing of `primitives` into `target`, cleared to `clear` first.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn paint(
        &mut self,
        render_state: &RenderState,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size_px: [u32; 2],
        pixels_per_point: f32,
        clear: [f32; 4],
        primitives: &[ClippedPrimitive],
    ) {
        let (device, queue) = (&render_state.device, &render_state.queue);
        let renderer = render_state.renderer.read();
        let size_points = [
            size_px[0] as f32 / pixels_per_point,
            size_px[1] as f32 / pixels_per_point,
        ];
        queue.write_buffer(
            &self.screen,
            0,
            bytemuck::cast_slice(&[size_points[0], size_points[1], 0.0, 0.0]),
        );
        self.frame.gather(primitives, pixels_per_point, size_px);
        self.vertices
            .write(device, queue, bytemuck::cast_slice(&self.frame.vertices));
        self.indices
            .write(device, queue, bytemuck::cast_slice(&self.frame.indices));

        let mut pass = cleared_pass(encoder, target, clear);
        pass.set_bind_group(0, &self.screen_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.buffer.slice(..));
        pass.set_index_buffer(self.indices.buffer.slice(..), wgpu::IndexFormat::Uint32);
        for draw in &self.frame.draws {
            let Some(texture) = renderer.texture(&draw.texture) else {
                continue;
            };
            let [x, y, w, h] = draw.scissor;
            pass.set_scissor_rect(x, y, w, h);
            pass.set_pipeline(if draw.textured {
                &self.pipelines.textured
            } else {
                &self.pipelines.flat
            });
            pass.set_bind_group(1, &texture.bind_group, &[]);
            pass.draw_indexed(draw.indices.clone(), draw.base_vertex, 0..1);
        }
    }

    /// Frees the textures egui is done with, once the frame that last drew them is
    /// submitted.
    pub(super) fn free_textures(
        &self,
        render_state: &RenderState,
        textures: &mut egui::TexturesDelta,
    ) {
        let mut renderer = render_state.renderer.write();
        for id in std::mem::take(&mut textures.free) {
            renderer.free_texture(&id);
        }
    }
}

/// A render pass on `target`, cleared to `clear` (gamma-space RGBA) first.
fn cleared_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    clear: [f32; 4],
) -> wgpu::RenderPass<'e> {
    let [r, g, b, a] = clear.map(f64::from);
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("editor ui"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// egui-wgpu's texture bind group layout, entry for entry: wgpu shares layouts made
/// alike, so the renderer's texture bind groups bind to these pipelines.
fn texture_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("egui_texture_bind_group_layout"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    multisampled: false,
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    })
}

impl Gathered {
    /// Gathers `primitives` in place of the last frame's.
    fn gather(
        &mut self,
        primitives: &[ClippedPrimitive],
        pixels_per_point: f32,
        size_px: [u32; 2],
    ) {
        self.vertices.clear();
        self.indices.clear();
        self.draws.clear();
        for ClippedPrimitive {
            clip_rect,
            primitive,
        } in primitives
        {
            // The editor draws no paint callbacks: its previews are textures.
            let Primitive::Mesh(mesh) = primitive else {
                continue;
            };
            let Some(scissor) = scissor(*clip_rect, pixels_per_point, size_px) else {
                continue;
            };
            if mesh.indices.is_empty() {
                continue;
            }
            let start = self.indices.len() as u32;
            self.draws.push(Draw {
                indices: start..start + mesh.indices.len() as u32,
                base_vertex: self.vertices.len() as i32,
                scissor,
                texture: mesh.texture_id,
                textured: samples_texture(mesh),
            });
            self.vertices.extend_from_slice(&mesh.vertices);
            self.indices.extend_from_slice(&mesh.indices);
        }
    }
}

/// Whether a mesh reads its texture anywhere but the font atlas's white texel, where
/// sampling gives 1 (egui's shapes without a texture point there).
fn samples_texture(mesh: &Mesh) -> bool {
    mesh.texture_id != egui::TextureId::default() || mesh.vertices.iter().any(|v| v.uv != WHITE_UV)
}

/// `clip` (points) in whole pixels inside the surface, or `None` when nothing of it is.
fn scissor(clip: egui::Rect, pixels_per_point: f32, size_px: [u32; 2]) -> Option<[u32; 4]> {
    let px = |v: f32, max: u32| ((v * pixels_per_point).round().max(0.0) as u32).min(max);
    let (x0, y0) = (px(clip.min.x, size_px[0]), px(clip.min.y, size_px[1]));
    let (x1, y1) = (px(clip.max.x, size_px[0]), px(clip.max.y, size_px[1]));
    (x1 > x0 && y1 > y0).then(|| [x0, y0, x1 - x0, y1 - y0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::editor::app::headless_render_state;
    use crate::runtime::readback::{map_read, record_copy};
    use egui_wgpu;

    const SIZE: [u32; 2] = [240, 160];

    /// A frame with text, a button, filled and stroked shapes and an image of its own
    /// (its texture is handed back, kept alive until both have drawn).
    fn frame(ctx: &egui::Context) -> (egui::FullOutput, Option<egui::TextureHandle>) {
        let mut kept = None;
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(SIZE[0] as f32, SIZE[1] as f32),
            )),
            ..Default::default()
        };
        let output = ctx.run_ui(input, |ui| {
            egui::CentralPanel::default().show(ui, |ui| {
                ui.heading("inkgraph");
                let _ = ui.button("Save as");
                let ramp = (0..256)
                    .map(|i| egui::Color32::from_rgb((i % 16 * 16) as u8, (i / 16 * 16) as u8, 128))
                    .collect();
                let ramp = egui::ColorImage::new([16, 16], ramp);
                let texture = ui.ctx().load_texture("ramp", ramp, Default::default());
                ui.image((texture.id(), egui::vec2(48.0, 48.0)));
                kept = Some(texture);
                let rect =
                    egui::Rect::from_min_size(egui::pos2(150.0, 20.0), egui::vec2(60.0, 40.0));
                ui.painter().rect_filled(
                    rect,
                    6.0,
                    egui::Color32::from_rgba_unmultiplied(200, 60, 40, 180),
                );
                ui.painter().circle_stroke(
                    rect.center(),
                    30.0,
                    egui::Stroke::new(1.5, egui::Color32::LIGHT_BLUE),
                );
            });
        });
        (output, kept)
    }

    fn target(device: &wgpu::Device, format: wgpu::TextureFormat) -> wgpu::Texture {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some("painter test"),
            size: wgpu::Extent3d {
                width: SIZE[0],
                height: SIZE[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        })
    }

    fn read(rs: &RenderState, texture: &wgpu::Texture, encoder: wgpu::CommandEncoder) -> Vec<u8> {
        let mut encoder = encoder;
        let (buffer, row) = record_copy(&rs.device, &mut encoder, texture, 4, None);
        rs.queue.submit([encoder.finish()]);
        let bytes = map_read(&rs.device, &buffer).expect("readback");
        bytes
            .chunks(row as usize)
            .flat_map(|r| r[..SIZE[0] as usize * 4].to_vec())
            .collect()
    }

    /// The window's painter draws what egui-wgpu's renderer draws, pixel for pixel
    /// within rounding (egui-wgpu filters textures by hand for kittest here). Written
    /// against a planted bug: glyphs taken for untextured meshes (`&&` for `||` in
    /// `samples_texture`) made 2,427 channels differ.
    #[test]
    fn the_window_painter_draws_what_egui_wgpu_draws() {
        let rs = headless_render_state().expect("a headless device");
        let ctx = egui::Context::default();
        let (output, _kept) = frame(&ctx);
        let primitives = ctx.tessellate(output.shapes, output.pixels_per_point);
        let (device, queue) = (&rs.device, &rs.queue);
        let clear = [0.1, 0.1, 0.1, 1.0];

        let ours = target(device, rs.target_format);
        let mut painter = Painter::new(&rs);
        let mut encoder = device.create_command_encoder(&Default::default());
        let view = ours.create_view(&Default::default());
        let mut textures = output.textures_delta;
        painter.update_textures(&rs, &mut textures);
        painter.paint(&rs, &mut encoder, &view, SIZE, 1.0, clear, &primitives);
        let ours = read(&rs, &ours, encoder);

        let theirs = target(device, rs.target_format);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: SIZE,
            pixels_per_point: 1.0,
        };
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut renderer = rs.renderer.write();
            renderer.update_buffers(device, queue, &mut encoder, &primitives, &screen);
            let view = theirs.create_view(&Default::default());
            let mut pass = cleared_pass(&mut encoder, &view, clear).forget_lifetime();
            renderer.render(&mut pass, &primitives, &screen);
        }
        let theirs = read(&rs, &theirs, encoder);
        painter.free_textures(&rs, &mut textures);

        let differing = ours
            .iter()
            .zip(&theirs)
            .filter(|(a, b)| a.abs_diff(**b) > 2)
            .count();
        if differing * 1000 > ours.len() {
            let dir = std::env::temp_dir();
            for (name, bytes) in [("ours", &ours), ("egui_wgpu", &theirs)] {
                let path = dir.join(format!("inkgraph_painter_{name}.png"));
                let _ = image::RgbaImage::from_raw(SIZE[0], SIZE[1], bytes.clone())
                    .map(|image| image.save(&path));
                eprintln!("wrote {}", path.display());
            }
        }
        let drawn = theirs.chunks(4).filter(|p| p[0] > 40 || p[2] > 40).count();
        assert!(drawn > 500, "the frame drew little: {drawn} pixels");
        assert!(
            differing * 1000 <= ours.len(),
            "{differing} of {} channels differ by more than 2",
            ours.len()
        );
        let mut gathered = Gathered::default();
        gathered.gather(&primitives, 1.0, SIZE);
        let flat = gathered.draws.iter().filter(|d| !d.textured).count();
        assert!(flat > 0, "no mesh took the pipeline that samples nothing");
    }

    #[test]
    fn a_clip_rectangle_is_kept_inside_the_surface_in_whole_pixels() {
        let clip = egui::Rect::from_min_max(egui::pos2(-5.0, 10.2), egui::pos2(50.0, 900.0));
        assert_eq!(scissor(clip, 2.0, [80, 600]), Some([0, 20, 80, 580]));
        let outside = egui::Rect::from_min_max(egui::pos2(90.0, 0.0), egui::pos2(95.0, 5.0));
        assert_eq!(scissor(outside, 1.0, [80, 600]), None);
    }

    #[test]
    fn only_meshes_that_read_beyond_the_white_texel_are_textured() {
        let mut fill = Mesh::default();
        fill.colored_vertex(egui::pos2(0.0, 0.0), egui::Color32::RED);
        assert!(!samples_texture(&fill));
        let mut glyph = fill.clone();
        glyph.vertices[0].uv = egui::pos2(0.25, 0.5);
        assert!(samples_texture(&glyph));
        let mut image = fill.clone();
        image.texture_id = egui::TextureId::User(3);
        assert!(samples_texture(&image));
    }
}
