//! A kind's full-screen passes: the pipeline of its entry points by typed key, the
//! passes that draw one triangle over the targets (cut to the step's region, timed,
//! counted), the G-buffer clears GL needs, and the compute pass that unpacks a 32-bit
//! float target an adapter could not render (`float_targets`).

use super::float_targets::{needs_packing, Unpack, PACKED_FORMAT, UNPACK_WGSL};
use super::kind_shaders::pass_source;
use super::pass::{color_attachments, PassContext};
use super::pipelines::{
    check_target_limits, fullscreen_render_pipeline_from, one_target_pass, DepthTest, Fullscreen,
    PipelineKey, Variant,
};
use super::pool::PooledTexture;
use super::RuntimeError;

impl PassContext<'_> {
    /// The full-screen pipeline of this kind with these entry points and depth use, for
    /// the given target formats, with a group 2 of the kind's own (`extra`, from
    /// [`PipelineCache::extra_layout`]) after the frame and node groups where given.
    /// Drawn by [`PassContext::draw_fullscreen_with`], or over a depth attachment by
    /// [`PassContext::draw_fullscreen_over`]. Cached by the typed key: a kind uses one
    /// `extra` layout per entry.
    pub fn fullscreen_pipeline(
        &mut self,
        entries: Fullscreen,
        targets: Vec<Option<wgpu::TextureFormat>>,
        extra: Option<&wgpu::BindGroupLayout>,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        let spec = self.node.spec;
        let device = &self.gpu.device;
        let frame_layout = self.frame_layout;
        let shaders = self.kind.shaders;
        let samplers = self.kind.samplers;
        let key = PipelineKey {
            kind: spec.kind,
            variant: Variant::Fullscreen(entries),
            targets: targets.clone(),
        };
        let pointwise = self.kind.shaders.pointwise;
        self.pipelines.pipeline(key, |cache| {
            if let Some(source) = pointwise {
                cache.add_pointwise(spec.kind, source)?;
            }
            let module = cache.module(device, spec.kind, &pass_source(&shaders))?;
            let node_layout = cache.node_layout(device, spec, samplers);
            let mut groups = vec![Some(frame_layout), Some(&node_layout)];
            groups.extend(extra.map(Some));
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(spec.kind),
                bind_group_layouts: &groups,
                immediate_size: 0,
            });
            Ok(fullscreen_render_pipeline_from(
                device,
                spec.kind,
                Some(&layout),
                (&module, entries.vertex, entries.fragment),
                &targets,
                entries.depth.map(DepthTest::state),
            ))
        })
    }

    /// One full-screen pass of fragment entry `fragment`: all inputs bound, all read
    /// outputs written. Where `fragment` is `fs_main` and the
    /// adapter cannot render an output's 32-bit float format, the kind's `fs_packed`
    /// entry writes it as bytes and a compute pass unpacks it (`float_targets`).
    pub fn fullscreen(&mut self, fragment: &'static str) -> Result<(), RuntimeError> {
        let targets = self.output_formats();
        check_target_limits(&self.node.id, &targets, self.gpu)?;
        let float32 = self.gpu.targets.float32;
        let packed: Vec<bool> = targets
            .iter()
            .map(|f| f.is_some_and(|f| needs_packing(float32, f)))
            .collect();
        let inputs = self.inputs.clone();
        let bind_group = self.node_bind_group(&inputs);
        let outputs = self.outputs.clone();
        if !packed.contains(&true) {
            let pipeline =
                self.fullscreen_pipeline(Fullscreen::fragment(fragment), targets, None)?;
            self.draw_fullscreen(&pipeline, &bind_group, &outputs, (true, true));
            return Ok(());
        }
        let single_channel = targets
            .iter()
            .zip(&packed)
            .all(|(f, p)| !p || *f == Some(wgpu::TextureFormat::R32Float));
        if fragment != "fs_main" || !single_channel {
            return Err(RuntimeError::Limits {
                node: self.node.id.clone(),
                message: format!(
                    "{} cannot render to {:?}, and this pass has no packed form",
                    self.gpu.describe(),
                    targets
                ),
            });
        }
        let packed_targets: Vec<Option<wgpu::TextureFormat>> = targets
            .iter()
            .zip(&packed)
            .map(|(f, p)| if *p { Some(PACKED_FORMAT) } else { *f })
            .collect();
        let pipeline =
            self.fullscreen_pipeline(Fullscreen::fragment("fs_packed"), packed_targets, None)?;
        let (width, height) = (self.frame.size.x as u32, self.frame.size.y as u32);
        let scratch: Vec<Option<PooledTexture>> = packed
            .iter()
            .map(|p| p.then(|| self.scratch(PACKED_FORMAT, width, height)))
            .collect();
        let views: Vec<Option<&wgpu::TextureView>> = outputs
            .iter()
            .zip(&scratch)
            .map(|(out, s)| s.as_ref().map(|s| &s.view).or(*out))
            .collect();
        self.draw_fullscreen(&pipeline, &bind_group, &views, (true, false));
        let unpacks: Vec<(&wgpu::TextureView, &wgpu::TextureView)> = scratch
            .iter()
            .zip(&outputs)
            .filter_map(|(s, out)| Some((&s.as_ref()?.view, (*out)?)))
            .collect();
        let count = unpacks.len();
        for (i, (from, to)) in unpacks.into_iter().enumerate() {
            self.unpack(Unpack::R32, from, to, i + 1 == count)?;
        }
        scratch.into_iter().flatten().for_each(|t| self.release(t));
        Ok(())
    }

    /// Clears one colour target in a pass of its own (no draw), counted as a
    /// conversion: GL's separate G-buffer clears, a kept background's zeros.
    pub fn clear_target(&mut self, view: &wgpu::TextureView, clear: wgpu::Color) {
        one_target_pass(self.encoder, "clear", (view, clear));
        *self.passes += 1;
        *self.conversion_passes += 1;
    }

    /// Records one full-screen triangle into `outputs` (cleared first).
    pub fn draw_fullscreen(
        &mut self,
        pipeline: &wgpu::RenderPipeline,
        bind_group: &wgpu::BindGroup,
        outputs: &[Option<&wgpu::TextureView>],
        timing: (bool, bool),
    ) {
        self.draw_fullscreen_with(pipeline, &[bind_group], outputs, timing);
    }

    /// Records one full-screen triangle into `outputs` (cleared first) with `groups`
    /// bound from group 1 on (the node group, then the kind's own). `first`/`last` say
    /// whether this pass opens or closes the step's timing.
    pub fn draw_fullscreen_with(
        &mut self,
        pipeline: &wgpu::RenderPipeline,
        groups: &[&wgpu::BindGroup],
        outputs: &[Option<&wgpu::TextureView>],
        timing: (bool, bool),
    ) {
        self.draw_fullscreen_over(&[pipeline], groups, outputs, None, timing);
    }

    /// [`PassContext::draw_fullscreen_with`] over a depth attachment (a pipeline from
    /// [`PassContext::fullscreen_pipeline`] with a [`DepthTest`]): `depth` is the texture ([`MODEL_DEPTH_FORMAT`])
    /// and whether this pass clears it first (to 1, unmarked); it is kept either way.
    /// A pass that discards where its output is the clear and writes depth 0 elsewhere
    /// marks the pixels a second pass testing `Equal` then shades alone (the despeckle
    /// pass, or a covered pass's background: [`PassContext::marks`]). `pipelines` are
    /// drawn in order in the one pass, each testing what the ones before wrote; over
    /// marks loaded from an earlier pass they test those, so a region step draws them
    /// under one scissor of its region's bounds, not one per band.
    pub fn draw_fullscreen_over(
        &mut self,
        pipelines: &[&wgpu::RenderPipeline],
        groups: &[&wgpu::BindGroup],
        outputs: &[Option<&wgpu::TextureView>],
        depth: Option<(&PooledTexture, bool)>,
        (first, last): (bool, bool),
    ) {
        let attachments = color_attachments(
            outputs,
            std::iter::repeat(wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)),
        );
        let timestamp_writes = self.timestamps(first, last);
        let mut pass = self.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(&self.node.id),
            color_attachments: &attachments,
            depth_stencil_attachment: depth.map(|(depth, marks)| {
                wgpu::RenderPassDepthStencilAttachment {
                    view: &depth.view,
                    depth_ops: Some(wgpu::Operations {
                        load: if marks {
                            wgpu::LoadOp::Clear(1.0)
                        } else {
                            wgpu::LoadOp::Load
                        },
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, self.frame_bind_group, &[]);
        for (index, group) in groups.iter().enumerate() {
            pass.set_bind_group(index as u32 + 1, *group, &[]);
        }
        // Unscissored, the triangle covers the target, whatever its size (the baked
        // paper grain's is not the frame's). Over marks kept from an earlier pass,
        // which lie in the region, one scissor of the region's bounds does.
        let rects = self.scissor.map(|region| match depth {
            Some((_, false)) => vec![region.bounds()],
            _ => region.rects(),
        });
        for pipeline in pipelines {
            pass.set_pipeline(pipeline);
            match &rects {
                Some(rects) => {
                    for rect in rects {
                        let (x, y, width, height) = rect.scissor();
                        pass.set_scissor_rect(x, y, width, height);
                        pass.draw(0..3, 0..1);
                    }
                }
                None => pass.draw(0..3, 0..1),
            }
        }
        drop(pass);
        *self.passes += 1;
    }
    /// Records the compute pass that turns `packed` into `out`; `last` says whether it
    /// closes the step's GPU timing.
    pub fn unpack(
        &mut self,
        what: Unpack,
        packed: &wgpu::TextureView,
        out: &wgpu::TextureView,
        last: bool,
    ) -> Result<(), RuntimeError> {
        let (binding, format) = what.binding();
        let (source, sample_type) = what.source();
        let device = &self.gpu.device;
        let layout = self.pipelines.extra_layout(
            device,
            match what {
                Unpack::R32 => "float_targets.r32_layout",
                Unpack::PositionFromDepth => "float_targets.position_layout",
                Unpack::Bits => "float_targets.bits_layout",
            },
            &[
                wgpu::BindGroupLayoutEntry {
                    binding: source,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Texture {
                        sample_type,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format,
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                },
            ],
        );
        let frame_layout = self.frame_layout;
        let pipeline = self
            .pipelines
            .compute_pipeline("float_targets", what.entry(), |cache| {
                let module = cache.module(device, "runtime/float_targets", UNPACK_WGSL)?;
                let pipeline_layout =
                    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("float_targets.layout"),
                        bind_group_layouts: &[Some(frame_layout), Some(&layout)],
                        immediate_size: 0,
                    });
                Ok(
                    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some("float_targets.pipeline"),
                        layout: Some(&pipeline_layout),
                        module: &module,
                        entry_point: Some(what.entry()),
                        compilation_options: Default::default(),
                        cache: None,
                    }),
                )
            })?;
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("float_targets.group"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: source,
                    resource: wgpu::BindingResource::TextureView(packed),
                },
                wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(out),
                },
            ],
        });
        let (width, height) = (self.frame.size.x as u32, self.frame.size.y as u32);
        let timestamp_writes =
            self.timer
                .as_ref()
                .filter(|_| last)
                .map(|timer| wgpu::ComputePassTimestampWrites {
                    query_set: timer.queries,
                    beginning_of_pass_write_index: None,
                    end_of_pass_write_index: Some(timer.begin + 1),
                });
        let mut pass = self
            .encoder
            .begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&self.node.id),
                timestamp_writes,
            });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, self.frame_bind_group, &[]);
        pass.set_bind_group(1, &group, &[]);
        pass.dispatch_workgroups(width.div_ceil(8), height.div_ceil(8), 1);
        drop(pass);
        *self.passes += 1;
        *self.conversion_passes += 1;
        Ok(())
    }
}
