//! Graph errors. Every message names the file, the place (line:column where the text
//! has one) and what was expected; checking collects every problem at once.

use std::fmt;
use std::path::PathBuf;

/// One problem found while checking a graph.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// 1-based line and column in the source, when the problem has a place in the text.
    pub position: Option<(usize, usize)>,
    /// The node the problem belongs to, if any.
    pub node: Option<String>,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some((line, col)) = self.position {
            write!(f, "{line}:{col}: ")?;
        }
        if let Some(node) = &self.node {
            write!(f, "node \"{node}\": ")?;
        }
        f.write_str(&self.message)
    }
}

/// Why a graph file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum GraphError {
    /// The file could not be read at all.
    #[error("{}: cannot read graph file: {reason}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error's text, without its "(os error N)" code. Not kept as a
        /// `source`: the chain printer would repeat it.
        reason: String,
    },
    /// The bytes are not UTF-8 text (e.g. a binary file).
    #[error("{}:{line}:{column}: not a text file: invalid UTF-8 at byte {offset}", path.display())]
    NotText {
        /// The file.
        path: PathBuf,
        /// 1-based line of the first invalid byte.
        line: usize,
        /// 1-based column of the first invalid byte.
        column: usize,
        /// Byte offset of the first invalid byte.
        offset: usize,
    },
    /// The text is not valid graph RON.
    #[error("{}:{line}:{column}: syntax error: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser expected.
        message: String,
    },
    /// The graph parsed but does not make sense (unknown names, types, cycles, ranges).
    #[error("{}", format_invalid(path, diagnostics))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem found.
        diagnostics: Vec<Diagnostic>,
    },
}

fn format_invalid(path: &std::path::Path, diagnostics: &[Diagnostic]) -> String {
    let plural = if diagnostics.len() == 1 { "" } else { "s" };
    let mut out = format!(
        "{}: {} problem{plural} in graph:",
        path.display(),
        diagnostics.len()
    );
    for d in diagnostics.iter().take(MAX_LISTED) {
        out.push_str(&format!("\n  {}:{d}", path.display()));
    }
    if let Some(more) = diagnostics.len().checked_sub(MAX_LISTED).filter(|n| *n > 0) {
        let plural = if more == 1 { "" } else { "s" };
        out.push_str(&format!(
            "\n  … and {more} more problem{plural} (the first {MAX_LISTED} are listed)"
        ));
    }
    out
}

/// Problems listed in a graph's error, in file order; the rest are counted. A file of a
/// million copies of one link made `validate` print 169 MB.
pub const MAX_LISTED: usize = 50;
