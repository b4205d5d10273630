//! `render --frames`: which frames a run renders, in the forms render farms send. A
//! frame's number alone decides what it shows (its time in the clip, its turntable
//! angle), never its place in the range, so a farm can split a job anywhere and each
//! chunk renders the same images as the whole.

use std::path::{Path, PathBuf};

use inkgraph::frames::{names_the_frame, numbered, ClipTime};
use inkgraph::graph::Graph;
use inkgraph::runtime::Renderer;

/// The frames of one run, in the order written, each once, numbered from 1.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameRange {
    numbers: Vec<u32>,
    /// Whether it was written as a plain count (`24`: frames 1-24).
    count: bool,
}

impl FrameRange {
    /// Frames 1 to `count`.
    pub fn count(count: u32) -> Self {
        FrameRange {
            numbers: (1..=count).collect(),
            count: true,
        }
    }

    /// The frame numbers, in the order written.
    pub fn numbers(&self) -> &[u32] {
        &self.numbers
    }

    /// How many frames.
    pub fn len(&self) -> u32 {
        self.numbers.len() as u32
    }

    /// The highest frame number: the length of the turntable a plain count turns over.
    pub fn last(&self) -> u32 {
        self.numbers.iter().copied().max().unwrap_or(1)
    }

    /// Whether the run renders one frame (written to the output name itself).
    pub fn is_single(&self) -> bool {
        self.count && self.numbers.len() == 1
    }

    /// The file frame `number` goes to: `out` itself for a single frame whose name has
    /// no place for the number, else `out` numbered as [`inkgraph::frames::numbered`]
    /// says (`{frame}`, the last run of `#`, or `_0001` before the extension).
    pub fn path(&self, out: &Path, number: u32) -> PathBuf {
        if self.is_single() && !names_the_frame(out) {
            return out.to_path_buf();
        }
        numbered(out, number)
    }

    /// What an interrupted render says it wrote: the frames `done` (in the range's
    /// order; each is written whole before the next), and their files.
    pub fn interrupted_line(&self, signal: i32, done: &[u32], out: &Path) -> String {
        let name = signal_hook::low_level::signal_name(signal).unwrap_or("a signal");
        let file = |number: u32| self.path(out, number).display().to_string();
        let frames = self.numbers.len();
        let written = done.len();
        let wrote = match done {
            [] if self.is_single() => format!("did not write {}", out.display()),
            [] => format!("wrote none of the {frames} frames"),
            [only] => format!("wrote frame {only} of {frames} ({})", file(*only)),
            [first, .., last] => {
                let consecutive = done.windows(2).all(|pair| pair[1] == pair[0] + 1);
                let which = match consecutive {
                    true => format!("frames {first}-{last} of {frames}"),
                    false => format!("{written} of the {frames} frames"),
                };
                format!("wrote {which} ({} … {})", file(*first), file(*last))
            }
        };
        format!("interrupted ({name}): {wrote}")
    }

    /// Parses `N` (frames 1-N), `A-B`, `A-BxS` (every S-th frame from A to B) and lists
    /// of those joined by commas (`3-8,13,15-16`), at most `max` frames in all. A frame
    /// named twice, a range that runs backwards, a step of 0 or a frame 0 is an error
    /// that quotes the part.
    pub fn parse(text: &str, max: u32) -> Result<FrameRange, String> {
        let text = text.trim();
        if let Some(token) = UNSUBSTITUTED.iter().find(|token| text.contains(*token)) {
            return Err(format!(
                "--frames \"{text}\": {token} is a render farm's placeholder that was not replaced; OpenCue replaces #FRAME_START# and #FRAME_END# in a layer's command (Deadline <STARTFRAME> and <ENDFRAME>, Flamenco {{frames}}), so run the command through the farm, or write the frames, e.g. 1-48"
            ));
        }
        if let Ok(count) = text.parse::<u32>() {
            return match count {
                0 => Err("--frames 0: a run renders at least one frame".to_string()),
                _ if count > max => Err(format!(
                    "--frames {count}: at most {max} frames a run (split the job)"
                )),
                _ => Ok(FrameRange::count(count)),
            };
        }
        let mut numbers = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for part in text.split(',') {
            let part = part.trim();
            let (first, last, step) = parse_part(part)?;
            let mut frame = first;
            while frame <= last {
                if !seen.insert(frame) {
                    return Err(format!(
                        "--frames \"{text}\": frame {frame} is named twice (in \"{part}\")"
                    ));
                }
                numbers.push(frame);
                if numbers.len() as u64 > u64::from(max) {
                    return Err(format!(
                        "--frames \"{text}\": more than {max} frames a run (split the job)"
                    ));
                }
                match frame.checked_add(step) {
                    Some(next) => frame = next,
                    None => break,
                }
            }
        }
        Ok(FrameRange {
            numbers,
            count: false,
        })
    }
}

/// A turntable's poses: the scene node's rotation at each frame, its Y advanced by
/// `turn`·(frame − 1)/`period` from where `--rotate` or the file put it. The period is a
/// number of frames fixed for the whole job (`--turn-frames`, else the range's last
/// frame), so a chunk of a range turns each frame as the whole range does.
pub struct Turntable {
    /// The scene node turned.
    pub scene: String,
    /// Its rotation at frame 1.
    pub start: [f32; 3],
    /// Degrees over the period.
    pub turn: f32,
    /// Frames the turn is spread over.
    pub period: u32,
}

impl Turntable {
    /// Turns the scene node to frame `number`'s pose (wrapped into [0, 360), the
    /// parameter's range).
    pub fn pose(&self, graph: &mut Graph, number: u32) -> anyhow::Result<()> {
        let [x, y, z] = self.start;
        let turned = f64::from(self.turn) * f64::from(number - 1) / f64::from(self.period.max(1));
        let y = (f64::from(y) + turned).rem_euclid(360.0) as f32;
        graph
            .set_param(&self.scene, "rotate", &format!("{x},{y},{z}"))
            .map_err(|e| anyhow::anyhow!("--frames: frame {number}: {e}"))
    }
}

/// What changes from frame to frame: the turntable's angle, the clip's time, both or
/// neither (a still).
pub struct Timeline {
    /// The scene node's turn, where the model turns.
    pub turntable: Option<Turntable>,
    /// The clip's time, where one plays (set on the renderer first: `set_clip`).
    pub clip: Option<ClipTime>,
}

impl Timeline {
    /// Poses frame `number`: turns the scene node and sets the clip's time.
    pub fn pose(
        &self,
        graph: &mut Graph,
        renderer: &mut Renderer,
        number: u32,
    ) -> anyhow::Result<()> {
        if let Some(turntable) = &self.turntable {
            turntable.pose(graph, number)?;
        }
        if let Some(clip) = &self.clip {
            renderer.set_time(clip.of(number));
        }
        Ok(())
    }
}

/// Placeholders that render farms replace in a command before they run it: one left in
/// means the command ran outside the farm, or the farm did not know it.
const UNSUBSTITUTED: [&str; 6] = [
    "#FRAME_START#",
    "#FRAME_END#",
    "#IFRAME#",
    "<STARTFRAME>",
    "<ENDFRAME>",
    "{frames}",
];

/// One comma-separated part: `A`, `A-B` or `A-BxS`, as (first, last, step).
fn parse_part(part: &str) -> Result<(u32, u32, u32), String> {
    let bad = |why: &str| {
        Err(format!(
            "--frames: \"{part}\" {why}; write a count (24), a range (1-48), a stepped range (1-48x2) or a list (3-8,13,15-16)"
        ))
    };
    let number = |s: &str| s.trim().parse::<u32>().ok();
    let (range, step) = match part.split_once(['x', 'X']) {
        Some((range, step)) => match number(step) {
            Some(0) | None => return bad("has no whole step of at least 1 after the x"),
            Some(step) => (range, step),
        },
        None => (part, 1),
    };
    let (first, last) = match range.split_once('-') {
        Some((a, b)) => match (number(a), number(b)) {
            (Some(a), Some(b)) => (a, b),
            _ => return bad("is not two whole frame numbers joined by -"),
        },
        None if step == 1 => match number(range) {
            Some(frame) => (frame, frame),
            None => return bad("is not a frame number"),
        },
        None => return bad("has a step but no range"),
    };
    if first == 0 {
        return bad("names frame 0, but frames are numbered from 1");
    }
    if last < first {
        return bad("runs backwards");
    }
    Ok((first, last, step))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_frame_keeps_its_name_and_a_range_is_numbered() {
        let range = FrameRange::parse("1-200", 1000).unwrap();
        assert_eq!(
            range.path(Path::new("out/fox_##.png"), 3),
            Path::new("out/fox_03.png")
        );
        let single = FrameRange::count(1);
        assert_eq!(
            single.path(Path::new("out/fox.png"), 1),
            Path::new("out/fox.png")
        );
        // A one-frame chunk of a job is numbered like the job's frames.
        let chunk = FrameRange::parse("5-5", 10).unwrap();
        assert_eq!(chunk.path(Path::new("f_##.png"), 5), Path::new("f_05.png"));
    }

    fn frames(text: &str) -> Vec<u32> {
        FrameRange::parse(text, 1000).unwrap().numbers().to_vec()
    }

    #[test]
    fn reads_the_forms_render_farms_send() {
        assert_eq!(frames("3"), [1, 2, 3]);
        assert_eq!(frames("1-6"), [1, 2, 3, 4, 5, 6]);
        assert_eq!(frames("1-9x2"), [1, 3, 5, 7, 9]);
        assert_eq!(frames("1-8x3"), [1, 4, 7]);
        assert_eq!(frames("3-8,13,15-16"), [3, 4, 5, 6, 7, 8, 13, 15, 16]);
        assert_eq!(frames(" 7 - 7 "), [7]);
        assert!(FrameRange::parse("1", 10).unwrap().is_single());
        assert!(!FrameRange::parse("5-5", 10).unwrap().is_single());
        assert_eq!(FrameRange::parse("3-8,13", 10).unwrap().last(), 13);
    }

    /// Each scheduler's command template with its placeholders as the scheduler fills
    /// them for a chunk, and the frames that chunk renders.
    #[test]
    fn reads_each_schedulers_chunk_as_it_fills_it_in() {
        let fill = |template: &str, first: u32, last: u32| {
            template
                .replace("#FRAME_START#", &first.to_string())
                .replace("#FRAME_END#", &last.to_string())
                .replace("<STARTFRAME>", &first.to_string())
                .replace("<ENDFRAME>", &last.to_string())
                .replace("${first}", &first.to_string())
                .replace("${last}", &last.to_string())
        };
        // Left unfilled, a farm's own placeholder is named as one.
        for (scheduler, template, unfilled) in [
            ("OpenCue", "#FRAME_START#-#FRAME_END#", "not replaced"),
            ("Deadline", "<STARTFRAME>-<ENDFRAME>", "not replaced"),
            (
                "Slurm, Flamenco (contrib/)",
                "${first}-${last}",
                "two whole",
            ),
        ] {
            assert_eq!(
                frames(&fill(template, 13, 16)),
                [13, 14, 15, 16],
                "{scheduler}"
            );
            // A chunk of one frame is that frame, not a count from 1.
            assert_eq!(frames(&fill(template, 7, 7)), [7], "{scheduler}");
            let error = FrameRange::parse(template, 1000).unwrap_err();
            assert!(error.contains(unfilled), "{scheduler}: {error}");
        }
        // Flamenco's and Blender's frame lists, Blender's stepped ranges.
        assert_eq!(frames("1-3,5,8-9"), [1, 2, 3, 5, 8, 9]);
        assert_eq!(frames("1-48x12"), [1, 13, 25, 37]);
        let error = FrameRange::parse("{frames}", 1000).unwrap_err();
        assert!(error.contains("Flamenco"), "{error}");
    }

    #[test]
    fn refuses_what_is_not_a_range_with_the_part_named() {
        for (text, says) in [
            ("0", "at least one"),
            ("0-4", "frame 0"),
            ("8-3", "backwards"),
            ("1-8x0", "step"),
            ("1-4,3", "named twice"),
            ("a-b", "two whole"),
            ("1-", "two whole"),
            ("5x2", "no range"),
            ("", "not a frame number"),
            ("1-2000", "more than 1000"),
            ("2000", "at most 1000"),
            ("1-4;6", "two whole"),
            ("-5", "two whole"),
            ("1:10", "not a frame number"),
            ("1-10y2", "two whole"),
        ] {
            let error = FrameRange::parse(text, 1000).unwrap_err();
            assert!(error.contains(says), "{text}: {error}");
        }
    }
}
