//! The document's life as a file: the graph being edited, its undo history, the file it
//! came from and whether it differs from it, the autosave and the recent-files list;
//! and the editor's file commands (new, open, save, save as, autosave, recover) built on
//! them. Separate from the app so that everything that decides "is this work saved?"
//! sits together.
//!
//! Beside the look the editor keeps its own state ([`EditorState`], `.NAME.ron.editor`,
//! RON): what it shows that is not the look's, the model's clip, time, rate and loop
//! (a look is independent of a model). It is written with every save and autosave and
//! on exit when it changed, read back when the look is opened; it never marks the look
//! unsaved.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::graph::edit::{canonical_ron, History};
use crate::graph::{check, Catalog, Diagnostic, Graph, GraphDocument, FORMAT_VERSION};
use crate::nodes::registry;

use super::app::{EditorApp, EditorError};
use super::browser::Browse;
use super::dialogs::Dialog;
use super::files::{self, FileError, RecentFiles};
use super::graph_view;
use super::problems::without_broken;
use super::timeline::DEFAULT_FPS;

/// The editor's state beside a look: what it shows that is not the look's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub(super) struct EditorState {
    /// The timeline, once a model with clips was shown.
    pub(super) timeline: Option<SavedTimeline>,
}

/// What is kept of the timeline: the clip by name (the model's clips are matched by
/// name when it is read back), the time shown, the rate and loop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub(super) struct SavedTimeline {
    /// The clip's name; `None`: the rest pose.
    pub(super) clip: Option<String>,
    /// Seconds into the clip.
    pub(super) time: f32,
    /// Frames a second.
    pub(super) fps: f32,
    /// Whether playing wraps around.
    pub(super) looping: bool,
}

impl Default for SavedTimeline {
    /// A fresh timeline's: the rest pose at the command line's rate, looping.
    fn default() -> Self {
        SavedTimeline {
            clip: None,
            time: 0.0,
            fps: DEFAULT_FPS,
            looping: true,
        }
    }
}

/// The document being edited and what it is compared with.
pub(super) struct Session {
    /// The graph document: the only source of truth.
    pub(super) doc: GraphDocument,
    pub(super) history: History,
    /// The file being edited, `None` when untitled.
    pub(super) file: Option<PathBuf>,
    /// The canonical text of the document as last opened or saved.
    pub(super) saved: String,
    /// Bumped by every change of the document.
    revision: u64,
    dirty_cache: (u64, bool),
    /// The model file, `None` for the embedded scene.
    pub(super) model_path: Option<PathBuf>,
    pub(super) recent: RecentFiles,
    last_autosave: Instant,
    autosaved_revision: u64,
    /// The editor's state file and what it holds (as read or last written).
    state: Option<(PathBuf, EditorState)>,
    /// The file's format version where it is newer than this build writes: saving over
    /// it would drop what that version holds, so the file is read-only (Save asks for
    /// Save As to another file).
    pub(super) newer_version: Option<u32>,
}

impl Session {
    /// The session of `doc` as read from `file` (`saved`: its canonical text).
    pub(super) fn new(
        doc: GraphDocument,
        saved: String,
        file: Option<PathBuf>,
        model_path: Option<PathBuf>,
        config_dir: &Path,
    ) -> Session {
        Session {
            newer_version: newer_version(&doc),
            doc,
            history: History::default(),
            file,
            saved,
            revision: 0,
            dirty_cache: (u64::MAX, false),
            model_path,
            recent: RecentFiles::load(config_dir),
            last_autosave: Instant::now(),
            autosaved_revision: 0,
            state: None,
        }
    }

    /// Counts a change of the document.
    pub(super) fn changed(&mut self) {
        self.revision += 1;
    }

    /// Whether the document differs from the file.
    pub(super) fn is_dirty(&mut self, catalog: &dyn Catalog) -> bool {
        if self.dirty_cache.0 != self.revision {
            self.dirty_cache = (
                self.revision,
                canonical_ron(&self.doc, catalog) != self.saved,
            );
        }
        self.dirty_cache.1
    }

    /// `text` is what the file holds now.
    pub(super) fn mark_saved(&mut self, text: String) {
        self.saved = text;
        self.dirty_cache = (u64::MAX, false);
    }

    /// The file's name, or "untitled".
    pub(super) fn name(&self) -> String {
        self.file
            .as_ref()
            .and_then(|f| f.file_name())
            .map_or("untitled".to_string(), |n| n.to_string_lossy().into_owned())
    }

    /// The folder of the file, "." for a bare file name; `None` when untitled.
    pub(super) fn folder(&self) -> Option<PathBuf> {
        self.file.as_ref().and_then(|f| f.parent()).map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
            .to_path_buf()
        })
    }

    /// The document checked, with `Path` parameters resolved against the graph's folder;
    /// where nodes have problems that do not reach the output, the rest of the document
    /// ([`without_broken`]). The diagnostics are the whole document's.
    pub(super) fn checked_graph(&self, catalog: &dyn Catalog) -> Result<Graph, Vec<Diagnostic>> {
        match self.preview_graph(catalog)? {
            (graph, true) => Ok(graph),
            (_, false) => Err(check(&self.doc, catalog, None).err().unwrap_or_default()),
        }
    }

    /// What of the document can be previewed, and whether it holds the output: the
    /// document checked; else the document less its broken nodes and all they feed,
    /// `true` where the output is still in it; else, where a broken node reaches the
    /// output, the same less the output (its output a surviving node's), `false`: the
    /// nodes upstream of the broken one keep their thumbnails, the preview its last
    /// good frame.
    pub(super) fn preview_graph(
        &self,
        catalog: &dyn Catalog,
    ) -> Result<(Graph, bool), Vec<Diagnostic>> {
        let located = |mut graph: Graph| {
            graph.base_dir = self.folder();
            graph
        };
        let diagnostics = match check(&self.doc, catalog, None) {
            Ok(graph) => return Ok((located(graph), true)),
            Err(diagnostics) => diagnostics,
        };
        let broken = diagnostics.iter().filter_map(|d| d.node.clone());
        let mut kept = without_broken(&self.doc, broken);
        let output = graph_view::output_of(&self.doc).map(|o| o.node);
        let whole = output.is_some_and(|node| kept.nodes.contains_key(&node));
        if !whole {
            let first = kept.nodes.iter().find_map(|(id, node)| {
                let socket = catalog.spec(&node.kind)?.outputs.first()?;
                Some(format!("{id}.{}", socket.name))
            });
            match first {
                Some(output) => kept.output = output,
                None => return Err(diagnostics),
            }
        }
        check(&kept, catalog, None)
            .map(|graph| (located(graph), whole))
            .map_err(|_| diagnostics)
    }

    /// Whether `every` has passed since the last autosave.
    pub(super) fn autosave_due(&self, every: Duration) -> bool {
        self.last_autosave.elapsed() >= every
    }

    /// Writes the autosave into `data_dir` now if there is unsaved work.
    fn autosave(&mut self, data_dir: &Path, catalog: &dyn Catalog) -> Result<(), FileError> {
        self.last_autosave = Instant::now();
        if self.autosaved_revision == self.revision || !self.is_dirty(catalog) {
            return Ok(());
        }
        let path = files::autosave_path(self.file.as_deref(), data_dir);
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let text = canonical_ron(&self.doc, catalog);
        files::write_atomic(&path, text.as_bytes())?;
        self.autosaved_revision = self.revision;
        Ok(())
    }

    /// Puts `path` first in the recent-files list kept in `config_dir`.
    pub(super) fn remember(&mut self, path: &Path, config_dir: &Path) {
        if let Err(e) = self.recent.push(path, config_dir) {
            log::warn!("recent files: {e}");
        }
    }
}

/// `doc`'s format version where it is newer than this build writes.
pub(super) fn newer_version(doc: &GraphDocument) -> Option<u32> {
    (doc.version > FORMAT_VERSION).then_some(doc.version)
}

/// A graph file read for editing.
pub(super) struct ReadDocument {
    /// The document, brought to this format version.
    pub(super) doc: GraphDocument,
    /// The text it was saved as: its canonical text, or the file's own where bringing it
    /// up changed it (then it shows as unsaved until it is saved).
    pub(super) saved: String,
    /// What bringing it up changed, for the status line: `path: what`, or nothing.
    pub(super) note: Option<String>,
}

/// Reads and parses a graph file (see [`ReadDocument`]).
pub(super) fn read_document(path: &Path) -> Result<ReadDocument, EditorError> {
    let text = files::read_text(path).map_err(|e| EditorError::Graph(e.to_string()))?;
    let parsed = GraphDocument::from_ron(&text).map_err(|e| {
        EditorError::Graph(format!(
            "{}:{}:{}: syntax error: {}",
            path.display(),
            e.line,
            e.column,
            e.message
        ))
    })?;
    let notes = parsed.migration_notes();
    let doc = parsed.migrate();
    let (saved, note) = match notes.is_empty() {
        true => (canonical_ron(&doc, registry()), None),
        false => (
            text,
            Some(format!("{}: {}", path.display(), notes.join("; "))),
        ),
    };
    Ok(ReadDocument { doc, saved, note })
}

impl EditorApp {
    /// Saves to the current file (or asks for a name, as for a file of a newer format
    /// version, which is never overwritten).
    pub fn save(&mut self) -> bool {
        if let Some(message) = self.read_only_reason() {
            self.message = Some((format!("{message}: choose another file"), true));
            self.browse(Browse::SaveAs);
            return false;
        }
        match self.session.file.clone() {
            Some(path) => self.save_as(&path),
            None => {
                self.browse(Browse::SaveAs);
                false
            }
        }
    }

    /// Why the current file cannot be saved over: it is of a newer format version.
    pub fn read_only_reason(&self) -> Option<String> {
        let version = self.session.newer_version?;
        let name = self.session.name();
        Some(format!(
            "{name} is format version {version}, newer than this inkgraph writes ({FORMAT_VERSION}); saving over it would drop what version {version} holds"
        ))
    }

    /// Saves the canonical text to `path`, atomically; never over a file of a newer
    /// format version (a copy elsewhere is written in the current one).
    pub fn save_as(&mut self, path: &Path) -> bool {
        if self.session.file.as_deref() == Some(path) {
            if let Some(message) = self.read_only_reason() {
                self.message = Some((message, true));
                return false;
            }
        }
        let text = canonical_ron(&self.session.doc, self.catalog);
        match files::write_atomic(path, text.as_bytes()) {
            Ok(()) => {
                files::remove_autosave(self.session.file.as_deref(), &self.options.data_dir);
                self.session.file = Some(path.to_path_buf());
                self.session.newer_version = None;
                self.session.mark_saved(text);
                self.message = Some((format!("saved {}", path.display()), false));
                self.remember(path);
                self.save_state();
                true
            }
            Err(e) => {
                self.message = Some((e.to_string(), true));
                false
            }
        }
    }

    /// Writes the autosave now if there is unsaved work.
    pub fn autosave(&mut self) {
        if let Err(e) = self.session.autosave(&self.options.data_dir, self.catalog) {
            self.message = Some((format!("autosave: {e}"), true));
        }
        self.save_state();
    }

    /// Writes the editor's state beside the look when it differs from what the file
    /// holds. A fresh timeline is not written where there is no file yet, and a model
    /// without clips keeps the timeline the file has.
    pub(super) fn save_state(&mut self) {
        let path = files::state_path(self.session.file.as_deref(), &self.options.data_dir);
        let held = self.session.state.as_ref().filter(|(p, _)| *p == path);
        let held = held.map(|(_, state)| state.clone());
        let timeline = match self.timeline.clips.is_empty() {
            true => held.as_ref().and_then(|s| s.timeline.clone()),
            false => Some(self.timeline.saved()),
        };
        let state = EditorState { timeline };
        let fresh = [
            EditorState::default(),
            EditorState {
                timeline: Some(SavedTimeline::default()),
            },
        ];
        if held.as_ref() == Some(&state) || (held.is_none() && fresh.contains(&state)) {
            return;
        }
        let text = ron::ser::to_string_pretty(&state, ron::ser::PrettyConfig::new())
            .expect("the editor's state serialises");
        match files::write_atomic(&path, text.as_bytes()) {
            Ok(()) => self.session.state = Some((path, state)),
            Err(e) => self.message = Some((format!("editor state: {e}"), true)),
        }
    }

    /// Reads the editor's state beside the look, if there is one, and shows it; a file
    /// that does not parse is left alone, with a message.
    pub(super) fn restore_state(&mut self) {
        let path = files::state_path(self.session.file.as_deref(), &self.options.data_dir);
        self.session.state = None;
        if !path.exists() {
            return;
        }
        let read = files::read_text(&path)
            .map_err(|e| e.to_string())
            .and_then(|text| {
                ron::from_str::<EditorState>(&text)
                    .map_err(|e| format!("{}: {e} (ignored)", path.display()))
            });
        match read {
            Ok(state) => {
                if let Some(timeline) = &state.timeline {
                    self.timeline.restore(timeline);
                }
                self.session.state = Some((path, state));
            }
            Err(e) => self.message = Some((e, true)),
        }
    }

    /// Accepts the offered autosave: its graph becomes the (unsaved) document.
    pub fn recover(&mut self) {
        if let Some(Dialog::Recover { autosave, text }) = self.dialog.take() {
            self.restore(&autosave, &text);
        }
    }

    /// Makes the autosave `text` (read from `autosave`) the unsaved document.
    pub(super) fn restore(&mut self, autosave: &Path, text: &str) {
        match GraphDocument::from_ron(text) {
            Ok(doc) => {
                self.session.doc = doc.migrate();
                self.session.history.clear();
                self.changed();
                self.message = Some((format!("restored {}", autosave.display()), false));
            }
            Err(e) => {
                self.message = Some((
                    format!(
                        "{}:{}:{}: {}",
                        autosave.display(),
                        e.line,
                        e.column,
                        e.message
                    ),
                    true,
                ))
            }
        }
    }

    /// Opens a graph file over the current one (no question asked: callers ask first).
    pub fn open(&mut self, path: &Path) {
        match read_document(path) {
            Ok(ReadDocument { doc, saved, note }) => {
                self.session.file = Some(path.to_path_buf());
                self.session.newer_version = newer_version(&doc);
                self.replace_document(doc);
                self.remember(path);
                self.changed();
                self.session.mark_saved(saved);
                self.view.fit_requested = Some(graph_view::Fit::Legible);
                self.restore_state();
                if let Some(note) = note {
                    self.message = Some((note, false));
                }
            }
            Err(e) => self.message = Some((e.to_string(), true)),
        }
    }

    /// Starts an untitled document from a preset file, or the embedded default look.
    pub(super) fn new_from(&mut self, preset: Option<&Path>) {
        let text = match preset {
            Some(p) => match files::read_text(p) {
                Ok(t) => t,
                Err(e) => {
                    self.message = Some((e.to_string(), true));
                    return;
                }
            },
            None => crate::defaults::GRAPH_RON.to_string(),
        };
        match GraphDocument::from_ron(&text) {
            Ok(doc) => {
                self.session.file = None;
                self.session.newer_version = None;
                self.session.saved = String::new();
                self.replace_document(doc.migrate());
                self.changed();
                self.view.fit_requested = Some(graph_view::Fit::Legible);
            }
            Err(e) => {
                self.message = Some((format!("{}:{}: {}", e.line, e.column, e.message), true))
            }
        }
    }

    /// Another graph replaces the document: no history, no selection, no thumbnails of
    /// the old one; the preview shows its output.
    fn replace_document(&mut self, doc: GraphDocument) {
        self.session.doc = doc;
        self.session.history.clear();
        self.selected.clear();
        self.link.forget_thumbnails();
        if let Some(out) = graph_view::output_of(&self.session.doc) {
            self.previewed = out;
        }
    }

    /// Puts `path` first in the recent-files list.
    pub(super) fn remember(&mut self, path: &Path) {
        self.session.remember(path, &self.options.config_dir);
    }
}
