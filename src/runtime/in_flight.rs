//! Frames on their way back from the GPU. A frame job (`render --frames`) reads every
//! frame back; waiting for each before posing the next would leave the GPU idle while
//! the CPU maps, decodes and encodes. [`Renderer::submit`](super::Renderer::submit)
//! instead returns a [`PendingFrame`] as soon as the frame and the copy of its image
//! are submitted, and whichever thread writes the files finishes it, waiting for that
//! frame's submission only, while the renderer's thread poses and submits the next.

use std::sync::{Arc, Mutex};

use super::readback::{Image, Readback};
use super::stats::FrameStats;
use super::RuntimeError;

/// A rendered frame: the output image and what it cost.
pub struct RenderedFrame {
    /// The graph's output socket, read back.
    pub image: Image,
    /// Per-node states and timings.
    pub stats: FrameStats,
}

/// A frame submitted with the copy of its image, not yet read: [`PendingFrame::finish`]
/// waits for it and decodes the image, on any thread.
pub struct PendingFrame {
    readback: Readback,
    submitted: wgpu::SubmissionIndex,
    device: wgpu::Device,
    spares: SpareBuffers,
    /// Per-node states and timings, known when the frame is submitted.
    pub stats: FrameStats,
}

impl PendingFrame {
    pub(super) fn new(
        readback: Readback,
        submitted: wgpu::SubmissionIndex,
        device: wgpu::Device,
        spares: SpareBuffers,
        stats: FrameStats,
    ) -> Self {
        PendingFrame {
            readback,
            submitted,
            device,
            spares,
            stats,
        }
    }

    /// [`PendingFrame::finish`], the image as the display bytes a PNG holds
    /// ([`Image::to_rgb8`](super::Image::to_rgb8)'s), decoded straight to them.
    pub fn finish_rgb8(self) -> Result<(image::RgbImage, FrameStats), RuntimeError> {
        let (image, buffer) = self
            .readback
            .finish_rgb8(&self.device, Some(self.submitted))?;
        self.spares.give(buffer);
        Ok((image, self.stats))
    }

    /// Waits for this frame's GPU work (not for frames submitted after it), reads its
    /// image and hands the copy buffer back for a later frame.
    pub fn finish(self) -> Result<RenderedFrame, RuntimeError> {
        let (image, buffer) = self.readback.finish(&self.device, Some(self.submitted))?;
        self.spares.give(buffer);
        Ok(RenderedFrame {
            image,
            stats: self.stats,
        })
    }
}

/// Copy buffers whose images have been read, kept for the next frames to copy into
/// (a 2048² RGBA16F image is a 32 MiB mappable buffer, not worth making per frame).
/// Frames in flight hand theirs back from the thread that read them.
#[derive(Clone, Default)]
pub(super) struct SpareBuffers(Arc<Mutex<Vec<wgpu::Buffer>>>);

/// Buffers kept: one frame being read while the next is copied into the other.
const SPARE_BUFFERS: usize = 2;

impl SpareBuffers {
    /// A kept buffer (the readback drops it if its size does not fit the image).
    pub(super) fn take(&self) -> Option<wgpu::Buffer> {
        self.0.lock().ok()?.pop()
    }

    /// Keeps `buffer` for a later frame, unless enough are kept.
    pub(super) fn give(&self, buffer: wgpu::Buffer) {
        if let Ok(mut kept) = self.0.lock() {
            if kept.len() < SPARE_BUFFERS {
                kept.push(buffer);
            }
        }
    }
}
