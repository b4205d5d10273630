//! The timeline under the preview, shown when the model has clips: which clip, the
//! frame shown, the frame rate, loop, and playing. Frames are the command line's
//! ([`crate::frames::ClipTime`]): frame F at (F − 1) / fps seconds, frames 1 to N
//! those within the clip. Playing advances by the real time elapsed, but only once the
//! worker has delivered the last frame asked (a frame is never queued behind another):
//! a slow machine drops frames and the achieved rate is shown. The pose reaches the
//! worker inside the preview request ([`super::preview::ClipPose`]); the UI thread never
//! renders. What is saved of it is in the editor's state beside the look
//! ([`super::session`]), never in the look.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use crate::frames::ClipTime;
use crate::scene::ClipInfo;

use super::app::EditorApp;
use super::preview::ClipPose;
use super::session::SavedTimeline;

/// The frame rate a timeline starts at (the command line's default).
pub(super) const DEFAULT_FPS: f32 = 24.0;
/// The frame rates the fps field takes (the command line's `--fps` takes up to 1000).
const FPS_RANGE: std::ops::RangeInclusive<f32> = 1.0..=1000.0;

/// The clip shown, its frame and how it plays.
pub(super) struct Timeline {
    /// The model's clips (empty: no timeline).
    pub(super) clips: Vec<ClipInfo>,
    /// The clip chosen; `None`: the rest pose.
    pub(super) clip: Option<usize>,
    /// The frame shown, from 1.
    pub(super) frame: u32,
    pub(super) fps: f32,
    pub(super) looping: bool,
    /// While playing: when it started and the clip's time then.
    clock: Option<(Instant, f64)>,
    /// When the last previews came back while playing (the achieved rate).
    arrivals: VecDeque<Instant>,
    /// The link's count of delivered previews at the last tick.
    delivered: u64,
}

/// What the timeline shows, for tests and tools.
#[derive(Clone, Debug, PartialEq)]
pub struct TimelineState {
    /// The clip's name; `None`: the rest pose.
    pub clip: Option<String>,
    /// The frame shown, from 1.
    pub frame: u32,
    /// How many frames the clip has at this rate.
    pub frames: u32,
    /// The frame's time in seconds.
    pub time: f32,
    /// Frames a second.
    pub fps: f32,
    /// Whether playing wraps around at the end.
    pub looping: bool,
    /// Whether it plays.
    pub playing: bool,
    /// Previews shown a second while playing (over the last second), once measured.
    pub achieved_fps: Option<f32>,
}

impl Timeline {
    /// The timeline of a model with `clips`, at the rest pose.
    pub(super) fn new(clips: Vec<ClipInfo>) -> Timeline {
        Timeline {
            clips,
            clip: None,
            frame: 1,
            fps: DEFAULT_FPS,
            looping: true,
            clock: None,
            arrivals: VecDeque::new(),
            delivered: 0,
        }
    }

    fn times(&self) -> ClipTime {
        ClipTime {
            start: 0.0,
            fps: self.fps,
        }
    }

    /// Frames 1 to this of the chosen clip (1 for the rest pose).
    pub(super) fn frames(&self) -> u32 {
        self.clip
            .and_then(|c| self.clips.get(c))
            .map_or(1, |c| self.times().frames_within(c.duration))
    }

    /// The time of the frame shown.
    pub(super) fn time(&self) -> f32 {
        self.times().of(self.frame)
    }

    /// The pose to render; `None`: the rest pose.
    pub(super) fn pose(&self) -> Option<ClipPose> {
        self.clip.map(|clip| ClipPose {
            clip,
            fps: self.fps,
            time: self.time(),
        })
    }

    pub(super) fn playing(&self) -> bool {
        self.clock.is_some()
    }

    /// Another model's clips: the clip of the same name stays chosen (its frame kept
    /// within it), else the rest pose.
    pub(super) fn set_clips(&mut self, clips: Vec<ClipInfo>) {
        let name = self.clip_name();
        self.clips = clips;
        self.clip = name.and_then(|n| ClipInfo::index_in(&self.clips, &n));
        self.clock = None;
        self.frame = self.frame.clamp(1, self.frames());
    }

    fn clip_name(&self) -> Option<String> {
        self.clip
            .and_then(|c| self.clips.get(c))
            .map(|c| c.name.clone())
    }

    /// Chooses a clip (`None`: the rest pose), from frame 1.
    pub(super) fn choose(&mut self, clip: Option<usize>) {
        if clip != self.clip {
            self.clip = clip.filter(|&c| c < self.clips.len());
            self.frame = 1;
            self.clock = None;
        }
    }

    /// Shows frame `frame` (kept within the clip); a scrub stops playing.
    pub(super) fn seek(&mut self, frame: u32) {
        self.clock = None;
        self.frame = frame.clamp(1, self.frames());
    }

    /// A new rate: the time shown stays (to the nearest frame), playing goes on from it.
    pub(super) fn set_fps(&mut self, fps: f32) {
        let fps = fps.clamp(*FPS_RANGE.start(), *FPS_RANGE.end());
        if fps == self.fps || !fps.is_finite() {
            return;
        }
        let time = self.time();
        self.fps = fps;
        self.frame = self.times().frame_at(time).clamp(1, self.frames());
        if self.clock.is_some() {
            self.clock = Some((Instant::now(), f64::from(self.time())));
        }
    }

    /// Plays from the frame shown (from frame 1 when it stopped at the end), or pauses.
    pub(super) fn toggle_play(&mut self, now: Instant) {
        if self.clock.take().is_some() || self.clip.is_none() {
            return;
        }
        if !self.looping && self.frame >= self.frames() {
            self.frame = 1;
        }
        self.clock = Some((now, f64::from(self.time())));
        self.arrivals.clear();
    }

    /// Advances a playing clip to the frame of `now`, when the worker is `idle` (it has
    /// delivered the last frame asked); `delivered` is the link's count of previews
    /// received. Without loop, playing stops on the last frame.
    pub(super) fn tick(&mut self, now: Instant, idle: bool, delivered: u64) {
        if delivered != self.delivered && self.clock.is_some() {
            self.arrivals.push_back(now);
            while self
                .arrivals
                .front()
                .is_some_and(|&t| now - t > Duration::from_secs(1))
            {
                self.arrivals.pop_front();
            }
        }
        self.delivered = delivered;
        let Some((started, from)) = self.clock else {
            return;
        };
        if !idle {
            return;
        }
        let seconds = from + (now - started).as_secs_f64();
        // (A thousandth of a frame: the start frame's own time gives the start frame.)
        let played = (seconds * f64::from(self.fps) + 1e-3).floor() as u64 + 1;
        let frames = u64::from(self.frames());
        self.frame = if played <= frames {
            played as u32
        } else if self.looping {
            ((played - 1) % frames + 1) as u32
        } else {
            self.clock = None;
            frames as u32
        };
    }

    /// Previews shown a second over the last second of playing.
    fn achieved_fps(&self) -> Option<f32> {
        let (first, last) = (self.arrivals.front()?, self.arrivals.back()?);
        let span = (*last - *first).as_secs_f32();
        (self.arrivals.len() >= 2 && span > 0.0).then(|| (self.arrivals.len() - 1) as f32 / span)
    }

    /// What the timeline shows.
    pub(super) fn state(&self) -> TimelineState {
        TimelineState {
            clip: self.clip_name(),
            frame: self.frame,
            frames: self.frames(),
            time: self.time(),
            fps: self.fps,
            looping: self.looping,
            playing: self.playing(),
            achieved_fps: self.achieved_fps(),
        }
    }

    /// What the editor's state keeps of it.
    pub(super) fn saved(&self) -> SavedTimeline {
        SavedTimeline {
            clip: self.clip_name(),
            time: self.time(),
            fps: self.fps,
            looping: self.looping,
        }
    }

    /// Shows what was saved: the clip of that name if the model has one (else the rest
    /// pose), the frame nearest the time, the rate and loop.
    pub(super) fn restore(&mut self, saved: &SavedTimeline) {
        self.clock = None;
        self.fps = if FPS_RANGE.contains(&saved.fps) {
            saved.fps
        } else {
            DEFAULT_FPS
        };
        self.looping = saved.looping;
        let clip = saved.clip.as_ref();
        self.clip = clip.and_then(|n| ClipInfo::index_in(&self.clips, n));
        let time = if saved.time.is_finite() {
            saved.time
        } else {
            0.0
        };
        self.frame = self.times().frame_at(time).clamp(1, self.frames());
    }

    /// The clip box: the rest pose or a clip, as wide as the room left.
    fn clip_box(&mut self, ui: &mut egui::Ui) {
        let mut clip = self.clip;
        egui::ComboBox::from_id_salt("inkgraph.timeline.clip")
            .selected_text(self.clip_label(clip))
            .width(ui.available_width())
            .show_ui(ui, |ui| {
                for choice in std::iter::once(None).chain((0..self.clips.len()).map(Some)) {
                    ui.selectable_value(&mut clip, choice, self.clip_label(choice));
                }
            })
            .response
            .on_hover_text("the model's clip shown (not saved in the look)");
        self.choose(clip);
    }

    /// "Walk (0.71 s)".
    fn clip_label(&self, clip: Option<usize>) -> String {
        match clip.and_then(|c| self.clips.get(c)) {
            Some(c) => format!("{} ({:.2} s)", c.name, c.duration),
            None => "rest pose".to_string(),
        }
    }
}

impl EditorApp {
    /// What the timeline shows; `None` for a model without clips (no timeline).
    pub fn timeline(&self) -> Option<TimelineState> {
        (!self.timeline.clips.is_empty()).then(|| self.timeline.state())
    }

    /// Shows the clip called `name` (`None`: the rest pose) from frame 1, as the clip
    /// box does; whether the model has it.
    pub fn choose_clip(&mut self, name: Option<&str>) -> bool {
        let clip = name.map(|n| ClipInfo::index_in(&self.timeline.clips, n));
        match clip {
            Some(None) => false,
            Some(Some(index)) => {
                self.timeline.choose(Some(index));
                true
            }
            None => {
                self.timeline.choose(None);
                true
            }
        }
    }

    /// Shows frame `frame` of the clip (kept within it), as a scrub does.
    pub fn seek(&mut self, frame: u32) {
        self.timeline.seek(frame);
    }

    /// Sets the timeline's rate, as its fps field does (the time shown stays).
    pub fn set_fps(&mut self, fps: f32) {
        self.timeline.set_fps(fps);
    }

    /// How many preview requests went out while the worker still rendered the last
    /// one, with a clip playing (playing waits for each frame: none).
    pub fn queued_while_playing(&self) -> u64 {
        self.link.queued_while_playing
    }

    /// The timeline under the preview (nothing for a model without clips).
    pub(super) fn timeline_panel(&mut self, ui: &mut egui::Ui) {
        if self.timeline.clips.is_empty() {
            return;
        }
        let now = Instant::now();
        let timeline = &mut self.timeline;
        // As wide as the preview: loop and fps on the right, the clip box filling the
        // rest (on a row of its own beside a small preview).
        let width = ui.available_width().min(self.options.preview_size as f32);
        let row = egui::vec2(width, ui.spacing().interact_size.y);
        let right_to_left = egui::Layout::right_to_left(egui::Align::Center);
        let narrow = width < 240.0;
        if narrow {
            ui.allocate_ui_with_layout(row, right_to_left, |ui| timeline.clip_box(ui));
        }
        ui.allocate_ui_with_layout(row, right_to_left, |ui| {
            ui.checkbox(&mut timeline.looping, "loop")
                .on_hover_text("play on from frame 1 at the end (off: stop there)");
            let mut fps = timeline.fps;
            ui.add(
                egui::DragValue::new(&mut fps)
                    .range(FPS_RANGE)
                    .speed(0.2)
                    .custom_formatter(|fps, _| decimal(fps))
                    .suffix(" fps"),
            )
            .on_hover_text("frames a second: frame F is at (F − 1) / fps seconds");
            timeline.set_fps(fps);
            if !narrow {
                timeline.clip_box(ui);
            }
        });
        let posed = timeline.clip.is_some();
        ui.add_enabled_ui(posed, |ui| {
            ui.horizontal(|ui| {
                // A clicked button gives the keyboard back, so the timeline's keys go on
                // working (and Space is not also that button's click).
                let clicked = |response: egui::Response| {
                    let clicked = response.clicked();
                    if clicked {
                        response.surrender_focus();
                    }
                    clicked
                };
                if clicked(ui.button("⏮").on_hover_text("first frame (Shift+Left)")) {
                    timeline.seek(1);
                }
                let (icon, tip) = match timeline.playing() {
                    true => ("⏸", "pause (Space)"),
                    false => ("▶", "play (Space)"),
                };
                if clicked(ui.button(icon).on_hover_text(tip)) {
                    timeline.toggle_play(now);
                }
                if clicked(ui.button("⏭").on_hover_text("last frame (Shift+Right)")) {
                    timeline.seek(timeline.frames());
                }
                let mut frame = timeline.frame;
                let used = ui.min_rect().width() + ui.spacing().item_spacing.x;
                ui.spacing_mut().slider_width = (width - used).max(40.0);
                let slider = egui::Slider::new(&mut frame, 1..=timeline.frames())
                    .show_value(false)
                    .trailing_fill(true);
                if ui.add(slider).changed() {
                    timeline.seek(frame);
                }
            });
        });
        ui.horizontal(|ui| {
            let text = match posed {
                true => format!(
                    "frame {} / {} · {:.3} s",
                    timeline.frame,
                    timeline.frames(),
                    timeline.time()
                ),
                false => "rest pose: choose a clip to play it".to_string(),
            };
            ui.label(text);
            let achieved = timeline.achieved_fps().filter(|_| self.options.timings);
            if let (true, Some(rate)) = (timeline.playing(), achieved) {
                ui.label(egui::RichText::new(format!("· playing at {rate:.1} fps")).weak());
            }
        });
    }

    /// Space (the pointer off the graph): play or pause; Left / Right: the previous or
    /// next frame; Shift+Left / Shift+Right: the first or last. Only while a clip is
    /// chosen and no widget has the keyboard.
    pub(super) fn timeline_keys(&mut self, ctx: &egui::Context, in_graph: bool) {
        let timeline = &mut self.timeline;
        if timeline.clip.is_none() || ctx.memory(|m| m.focused().is_some()) {
            return;
        }
        let (space, left, right, shift) = ctx.input(|i| {
            let plain = !i.modifiers.command && !i.modifiers.alt;
            (
                plain && !i.modifiers.shift && i.key_pressed(egui::Key::Space),
                plain && i.key_pressed(egui::Key::ArrowLeft),
                plain && i.key_pressed(egui::Key::ArrowRight),
                i.modifiers.shift,
            )
        });
        if space && !in_graph {
            timeline.toggle_play(Instant::now());
        }
        match (left, right, shift) {
            (true, false, false) => timeline.seek(timeline.frame.saturating_sub(1)),
            (false, true, false) => timeline.seek(timeline.frame + 1),
            (true, false, true) => timeline.seek(1),
            (false, true, true) => timeline.seek(timeline.frames()),
            _ => {}
        }
    }

    /// Advances a playing clip (see [`Timeline::tick`]) and asks for the next repaint:
    /// at the next frame's time while the worker is idle (it wakes the UI otherwise).
    pub(super) fn play(&mut self, ctx: &egui::Context) {
        let idle = !self.link.rendering();
        self.timeline
            .tick(Instant::now(), idle, self.link.delivered);
        if self.timeline.playing() && idle {
            ctx.request_repaint_after(Duration::from_secs_f32(1.0 / self.timeline.fps));
        }
    }
}

/// A rate as written: `24`, `23.976` (three decimals at most).
fn decimal(value: f64) -> String {
    let text = format!("{value:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk() -> Timeline {
        let clip = |name: &str, duration| ClipInfo {
            name: name.to_string(),
            duration,
        };
        let mut timeline = Timeline::new(vec![clip("Survey", 3.42), clip("Walk", 0.71)]);
        timeline.choose(Some(1));
        timeline
    }

    #[test]
    fn playing_follows_the_clock_only_when_the_worker_is_idle() {
        let mut timeline = walk();
        assert_eq!(timeline.frames(), 18);
        let start = Instant::now();
        timeline.toggle_play(start);
        let at = |ms| start + Duration::from_millis(ms);
        timeline.tick(at(100), true, 1);
        assert_eq!(timeline.frame, 3, "0.1 s at 24 fps is frame 3");
        // Busy: the frame stays, however late it is.
        timeline.tick(at(400), false, 1);
        assert_eq!(timeline.frame, 3);
        // Delivered: the frames in between are dropped.
        timeline.tick(at(500), true, 2);
        assert_eq!(timeline.frame, 13);
        // Loop: on from frame 1 after frame 18 (0.75 s is frame 19, that is 1).
        timeline.tick(at(760), true, 3);
        assert_eq!(timeline.frame, 1);
        assert!(timeline.playing());
        let rate = timeline.state().achieved_fps.expect("measured");
        assert!((rate - 2.0 / 0.66).abs() < 0.1, "{rate}");
    }

    #[test]
    fn without_loop_playing_stops_on_the_last_frame_and_plays_again_from_the_first() {
        let mut timeline = walk();
        timeline.looping = false;
        let start = Instant::now();
        timeline.toggle_play(start);
        timeline.tick(start + Duration::from_secs(2), true, 0);
        assert_eq!((timeline.frame, timeline.playing()), (18, false));
        timeline.toggle_play(start);
        assert_eq!((timeline.frame, timeline.playing()), (1, true));
    }

    #[test]
    fn a_new_rate_keeps_the_time_and_a_saved_state_comes_back() {
        let mut timeline = walk();
        timeline.seek(13);
        assert_eq!(timeline.time(), 0.5);
        timeline.set_fps(30.0);
        assert_eq!((timeline.frame, timeline.frames()), (16, 22));
        let saved = timeline.saved();
        let mut other = Timeline::new(timeline.clips.clone());
        other.restore(&saved);
        assert_eq!(other.state(), timeline.state());
        // Another model without that clip: the rest pose.
        other.set_clips(vec![ClipInfo {
            name: "Run".into(),
            duration: 1.16,
        }]);
        assert_eq!((other.clip, other.frame), (None, 1));
    }
}
