//! Errors of scenario files, with their position in the file (or in a
//! `--set` assignment) and the source line.

use std::fmt;

use super::spans::Position;

/// What kind of mistake a [`ScenarioError`] reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The scenario file (or a table file) could not be read.
    Io,
    /// The file is not valid TOML.
    Syntax,
    /// A key the schema does not know.
    UnknownKey,
    /// A value of the wrong type (a string where a number is expected, …).
    Type,
    /// A value out of its allowed range, or not finite.
    Invalid,
    /// A required key is missing.
    Missing,
    /// Keys that exclude each other are both given (or neither of a pair
    /// of which exactly one is required).
    Conflict,
    /// A malformed `--set` assignment.
    Assignment,
}

/// A mistake in a scenario: where it is (file, line, column), which key,
/// and what is wrong.
///
/// Displayed as `{file}:{line}:{column}: {key}: {message}` (absent parts
/// left out), followed by the source line with a caret under the column
/// when it is known. For `--set` assignments the file is `--set`, the line
/// is 1 and the column points into the assignment string.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct ScenarioError {
    /// What kind of mistake.
    pub kind: ErrorKind,
    /// The scenario file (as given), a table file, or `--set`.
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column in characters, when known.
    pub column: Option<usize>,
    /// The key path concerned, e.g. `tether.beads` or `lead.drag.mach[3]`.
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
    /// The source line and the width of the caret, when known (boxed to
    /// keep the error small).
    snippet: Option<Box<Snippet>>,
}

/// The source line an error is on, for the caret display.
#[derive(Debug, Clone, PartialEq)]
struct Snippet {
    /// The whole line.
    source_line: String,
    /// Characters to underline from the column.
    width: usize,
}

impl ScenarioError {
    /// An error with no position.
    pub(crate) fn new(kind: ErrorKind, file: &str, key: Option<String>, message: String) -> Self {
        ScenarioError {
            kind,
            file: file.to_string(),
            line: None,
            column: None,
            key,
            message,
            snippet: None,
        }
    }

    /// The source line the error is on (of the file, the CSV table or the
    /// `--set` assignment), when known.
    pub fn source_line(&self) -> Option<&str> {
        self.snippet.as_deref().map(|s| s.source_line.as_str())
    }

    /// The error for a scenario (or table) file that cannot be read.
    pub(crate) fn io(what: &str, path: &str, err: &std::io::Error) -> Self {
        Self::new(
            ErrorKind::Io,
            path,
            None,
            format!("cannot read {what} '{path}': {}", io_message(err)),
        )
    }

    /// Sets the position.
    pub(crate) fn at(mut self, pos: Position) -> Self {
        self.line = Some(pos.line);
        self.column = Some(pos.column);
        self.snippet = Some(Box::new(Snippet {
            source_line: pos.source_line,
            width: pos.width,
        }));
        self
    }

    fn render(&self) -> String {
        let mut head = String::new();
        // A scenario file that cannot be read names itself in the message.
        if self.kind != ErrorKind::Io || self.line.is_some() {
            head.push_str(&self.file);
            for n in [self.line, self.column].into_iter().flatten() {
                head.push_str(&format!(":{n}"));
            }
            head.push_str(": ");
            if let Some(key) = &self.key {
                head.push_str(key);
                head.push_str(": ");
            }
        }
        head.push_str(&self.message);
        if let (Some(snippet), Some(col)) = (&self.snippet, self.column) {
            let src = &snippet.source_line;
            let gutter = self.line.map_or(String::new(), |l| l.to_string());
            let pad = " ".repeat(gutter.len());
            // Keep tabs so that the caret lines up with the source.
            let lead: String = src
                .chars()
                .take(col.saturating_sub(1))
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            let room = src
                .chars()
                .count()
                .saturating_sub(col.saturating_sub(1))
                .max(1);
            let carets = "^".repeat(snippet.width.clamp(1, room));
            head.push_str(&format!("\n {gutter} | {src}\n {pad} | {lead}{carets}"));
        }
        head
    }
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ErrorKind::Io => "cannot read",
            ErrorKind::Syntax => "TOML syntax error",
            ErrorKind::UnknownKey => "unknown key",
            ErrorKind::Type => "wrong type",
            ErrorKind::Invalid => "invalid value",
            ErrorKind::Missing => "missing key",
            ErrorKind::Conflict => "conflicting keys",
            ErrorKind::Assignment => "malformed assignment",
        })
    }
}

/// The OS message of an I/O error without the " (os error N)" suffix.
pub(crate) fn io_message(err: &std::io::Error) -> String {
    let text = err.to_string();
    match text.find(" (os error") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

/// Where a [`Problem`] is.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum At {
    /// The value at this key path (or its nearest existing ancestor).
    Value(String),
    /// The key itself at this key path.
    Key(String),
    /// A position in another file (a CSV table).
    File {
        /// The file as resolved.
        file: String,
        /// Where in it (boxed to keep problems small).
        position: Box<Position>,
    },
}

/// An error found while reading a document, before it is given a file
/// position (the document being read has no spans).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Problem {
    /// The kind of mistake.
    pub kind: ErrorKind,
    /// The key path shown in the message.
    pub key: Option<String>,
    /// The message.
    pub message: String,
    /// Where to point.
    pub at: At,
}

impl Problem {
    /// A problem with the value at `key`.
    pub(crate) fn value(kind: ErrorKind, key: &str, message: impl Into<String>) -> Self {
        Problem {
            kind,
            key: Some(key.to_string()),
            message: message.into(),
            at: At::Value(key.to_string()),
        }
    }

    /// A problem pointing at `at` but naming `key`.
    pub(crate) fn named(kind: ErrorKind, key: &str, message: impl Into<String>, at: At) -> Self {
        Problem {
            kind,
            key: Some(key.to_string()),
            message: message.into(),
            at,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rendering() {
        let e = ScenarioError::new(
            ErrorKind::Type,
            "a.toml",
            Some("tether.beads".into()),
            "expected an integer, found string \"ten\"".into(),
        )
        .at(Position {
            line: 12,
            column: 9,
            width: 5,
            source_line: "beads = \"ten\"".into(),
        });
        assert_eq!(
            e.to_string(),
            "a.toml:12:9: tether.beads: expected an integer, found string \"ten\"\n \
             12 | beads = \"ten\"\n    |         ^^^^^"
        );
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let e = ScenarioError::io("scenario", "x.toml", &io);
        assert!(e.to_string().starts_with("cannot read scenario 'x.toml': "));
        let e = ScenarioError::new(ErrorKind::Missing, "b.toml", None, "m".into());
        assert_eq!(e.to_string(), "b.toml: m");
    }
}
