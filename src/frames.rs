//! A clip's frames as `render --frames` and the editor's timeline count them: frame F
//! (from 1) shows the clip at `start + (F − 1) / fps` seconds, a clip played from its
//! start has the frames whose time lies within it, and frame F of a sequence goes to
//! the file whose `{frame}` or last run of `#` is F. One place, so that the editor's export writes
//! the files the command line writes, with the poses it renders.

use std::path::{Path, PathBuf};

/// Where a clip's frames are in time: frame F at `start + (F − 1) / fps` seconds, so
/// frame 1 is at `start` (a still's pose, or the first frame's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipTime {
    /// Seconds of frame 1.
    pub start: f32,
    /// Frames a second.
    pub fps: f32,
}

impl ClipTime {
    /// The time of frame `number`, in `f64` so a long range does not drift.
    pub fn of(&self, number: u32) -> f32 {
        (f64::from(self.start) + f64::from(number.max(1) - 1) / f64::from(self.fps)) as f32
    }

    /// The frame shown at `seconds`: the nearest frame, at least 1.
    pub fn frame_at(&self, seconds: f32) -> u32 {
        let frames = (f64::from(seconds) - f64::from(self.start)) * f64::from(self.fps);
        (frames.round().max(0.0) + 1.0).min(f64::from(u32::MAX)) as u32
    }

    /// How many frames from `start` lie within a clip of `duration` seconds: every F
    /// with `(F − 1) / fps ≤ duration` (to a thousandth of a frame, for times that are
    /// a frame's in decimal but not in binary), at least 1. Walk (0.71 s) at 24 fps has
    /// 18 (the last at 0.708 s); a clip of exactly 1 s has 25, its end pose the last.
    pub fn frames_within(&self, duration: f32) -> u32 {
        let span = (f64::from(duration) - f64::from(self.start)).max(0.0);
        let frames = (span * f64::from(self.fps) + 1e-3).floor() + 1.0;
        frames.min(f64::from(u32::MAX)) as u32
    }
}

/// The frame field of an output name: the frame number, padded to four digits.
pub const FRAME_FIELD: &str = "{frame}";

/// The file frame `number` of a sequence goes to: every `{frame}` in `out`'s file name
/// replaced by the number padded to four digits; else the last run of `#` replaced by
/// the number, zero-padded to the run's length (a longer number is written whole:
/// `f_####.png` holds frame 12345 as `f_12345.png`); else `_` and the number padded to
/// four digits before the extension (Blender's convention, with an underscore). The
/// folders' `#` and dots are left alone.
pub fn numbered(out: &Path, number: u32) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if name.contains(FRAME_FIELD) {
        return out.with_file_name(name.replace(FRAME_FIELD, &format!("{number:04}")));
    }
    let name = match name.rfind('#') {
        Some(last) => {
            let first = name[..last].rfind(|c| c != '#').map_or(0, |i| i + 1);
            let width = last + 1 - first;
            format!("{}{number:0width$}{}", &name[..first], &name[last + 1..])
        }
        None => {
            let (stem, extension) = match name.rfind('.') {
                Some(dot) if dot > 0 => name.split_at(dot),
                _ => (name.as_str(), ""),
            };
            format!("{stem}_{number:04}{extension}")
        }
    };
    out.with_file_name(name)
}

/// Whether `out`'s file name says where the frame number goes (`{frame}` or a run of
/// `#`): such a name is numbered even for a single frame.
pub fn names_the_frame(out: &Path) -> bool {
    out.file_name()
        .map(|n| n.to_string_lossy())
        .is_some_and(|name| name.contains(FRAME_FIELD) || name.contains('#'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clip_has_the_frames_whose_time_lies_within_it() {
        let at = |fps| ClipTime { start: 0.0, fps };
        // The Fox's clips at 24 fps.
        assert_eq!(at(24.0).frames_within(0.708_333_3), 18);
        assert_eq!(at(24.0).frames_within(0.71), 18);
        assert_eq!(at(24.0).frames_within(3.42), 83);
        // A whole number of frames ends on the clip's last pose.
        assert_eq!(at(24.0).frames_within(1.0), 25);
        assert_eq!(at(30.0).frames_within(0.1), 4);
        assert_eq!(at(24.0).frames_within(0.0), 1);
        // Every counted frame is within the clip, the next one past it.
        for (duration, fps) in [(0.71_f32, 24.0_f32), (1.16, 24.0), (3.42, 30.0), (0.5, 7.0)] {
            let clip = at(fps);
            let n = clip.frames_within(duration);
            assert!(clip.of(n) <= duration + 1e-4, "{duration} at {fps}");
            assert!(clip.of(n + 1) > duration, "{duration} at {fps}");
            assert_eq!(clip.frame_at(clip.of(n)), n);
        }
    }

    #[test]
    fn frame_times_and_back() {
        let clip = ClipTime {
            start: 0.0,
            fps: 24.0,
        };
        assert_eq!(clip.of(1), 0.0);
        assert!((clip.of(12) - 0.458_333).abs() < 1e-6);
        assert_eq!(clip.frame_at(0.458), 12);
        assert_eq!(clip.frame_at(-1.0), 1);
        let later = ClipTime {
            start: 0.5,
            fps: 10.0,
        };
        assert_eq!(later.of(3), 0.7);
        assert_eq!(later.frame_at(0.7), 3);
    }

    #[test]
    fn the_last_run_of_hashes_is_the_number() {
        let path = |out: &str, number| numbered(Path::new(out), number);
        assert_eq!(path("out/fox.png", 3), Path::new("out/fox_0003.png"));
        assert_eq!(path("out/fox_##.png", 3), Path::new("out/fox_03.png"));
        assert_eq!(path("a#b###.png", 7), Path::new("a#b007.png"));
        assert_eq!(path("f##.png", 120), Path::new("f120.png"));
        assert_eq!(path("v1.2/##/shot", 2), Path::new("v1.2/##/shot_0002"));
        assert_eq!(path(".png", 2), Path::new(".png_0002"));
        // Padding is a minimum: a longer number is written whole.
        assert_eq!(path("f_####.png", 7), Path::new("f_0007.png"));
        assert_eq!(path("f_####.png", 12345), Path::new("f_12345.png"));
        assert_eq!(path("f_{frame}.png", 7), Path::new("f_0007.png"));
        assert_eq!(
            path("{frame}/f_{frame}#.png", 12),
            Path::new("{frame}/f_0012#.png")
        );
        assert!(names_the_frame(Path::new("out/f_{frame}.png")));
        assert!(names_the_frame(Path::new("f_#.png")));
        assert!(!names_the_frame(Path::new("f#/f.png")));
    }
}
