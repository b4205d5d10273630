//! Frame times of the editor's window, for measuring it by hand (#32's 30 frames a
//! second): with `INKGRAPH_FRAME_TIMES=1` every 60 frames print one line on stderr, the
//! interval between frames and the UI thread's time of a frame (the UI, its
//! tessellation and painting, without waiting for the display). Kittest's frame times
//! (tests/editor/performance.rs) leave out the window's surface and its presenting.

use std::time::Instant;

/// Frames summarised in one line.
const FRAMES: usize = 60;

/// The frames since the last line.
pub(super) struct FrameLog {
    last: Option<Instant>,
    intervals: Vec<f64>,
    cpu: Vec<f64>,
}

impl FrameLog {
    /// A log when `INKGRAPH_FRAME_TIMES` is `1`.
    pub(super) fn from_env() -> Option<Self> {
        (std::env::var("INKGRAPH_FRAME_TIMES").as_deref() == Ok("1")).then(|| FrameLog {
            last: None,
            intervals: Vec::with_capacity(FRAMES),
            cpu: Vec::with_capacity(FRAMES),
        })
    }

    /// Notes a frame that starts now; `cpu_seconds`: the UI thread's time of the one
    /// before.
    pub(super) fn frame(&mut self, cpu_seconds: Option<f32>) {
        let now = Instant::now();
        if let Some(last) = self.last.replace(now) {
            self.intervals.push((now - last).as_secs_f64() * 1e3);
        }
        self.cpu.extend(cpu_seconds.map(|s| f64::from(s) * 1e3));
        if self.intervals.len() >= FRAMES {
            eprintln!(
                "frames: {} intervals ms {}; cpu ms {}",
                self.intervals.len(),
                summary(&mut self.intervals),
                summary(&mut self.cpu)
            );
            self.intervals.clear();
            self.cpu.clear();
        }
    }
}

/// `median p90 max` of `times`, which it sorts.
fn summary(times: &mut [f64]) -> String {
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times.get(((times.len() as f64 - 1.0) * q) as usize);
    match (at(0.5), at(0.9), times.last()) {
        (Some(m), Some(p), Some(x)) => format!("median {m:.1} p90 {p:.1} max {x:.1}"),
        _ => "none".to_string(),
    }
}
