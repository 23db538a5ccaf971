//! Source locations and located errors: every bad input names the file, line, column and key
//! path, shows the line, and says how to fix it where we know (in the spirit of ruff and uv).

use std::fmt;
use std::path::{Path, PathBuf};

/// A 1-based line and column in the study file (0 when unknown, e.g. for defaults).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Loc {
    /// 1-based line, 0 if unknown.
    pub line: u32,
    /// 1-based column, 0 if unknown.
    pub column: u32,
}

impl From<serde_saphyr::Location> for Loc {
    fn from(l: serde_saphyr::Location) -> Self {
        Loc {
            line: l.line() as u32,
            column: l.column() as u32,
        }
    }
}

/// An error in a study file, with where it is and what to do.
#[derive(Debug, Clone)]
pub struct StudyError {
    /// The study file (or a file it names, such as a cases CSV).
    pub file: PathBuf,
    /// Where in that file; line 0 if the error concerns the file as a whole.
    pub loc: Loc,
    /// Dotted key path, e.g. `cohorts.tsp2.mass`; empty if unknown.
    pub key: String,
    /// What is wrong.
    pub message: String,
    /// Help and the source line, boxed to keep `Result<_, StudyError>` small.
    pub extra: Box<Extra>,
}

/// The optional parts of a [`StudyError`].
#[derive(Debug, Clone, Default)]
pub struct Extra {
    /// How to fix it, if we can say.
    pub help: Option<String>,
    /// The offending source line, for display.
    pub snippet: Option<String>,
}

impl StudyError {
    /// A new error at `loc` for `key`.
    pub fn new(file: &Path, loc: Loc, key: impl Into<String>, message: impl Into<String>) -> Self {
        StudyError {
            file: file.to_path_buf(),
            loc,
            key: key.into(),
            message: message.into(),
            extra: Box::default(),
        }
    }

    /// Add a hint on how to fix the input.
    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.extra.help = Some(help.into());
        self
    }

    /// Attach the source line from `text` (the file's contents).
    pub fn with_source(mut self, text: &str) -> Self {
        if self.loc.line > 0 {
            self.extra.snippet = text
                .lines()
                .nth(self.loc.line as usize - 1)
                .map(str::to_string);
        }
        self
    }
}

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "error: {}", self.message)?;
        if self.loc.line > 0 {
            writeln!(
                f,
                "  --> {}:{}:{}",
                self.file.display(),
                self.loc.line,
                self.loc.column
            )?;
        } else {
            writeln!(f, "  --> {}", self.file.display())?;
        }
        if let Some(line) = &self.extra.snippet {
            let n = self.loc.line.to_string();
            let pad = " ".repeat(n.len());
            writeln!(f, "{pad} |")?;
            writeln!(f, "{n} | {line}")?;
            let col = self.loc.column.max(1) as usize - 1;
            writeln!(f, "{pad} | {}^", " ".repeat(col))?;
        }
        if !self.key.is_empty() {
            writeln!(f, "  = key: {}", self.key)?;
        }
        if let Some(h) = &self.extra.help {
            writeln!(f, "  = help: {h}")?;
        }
        Ok(())
    }
}

impl std::error::Error for StudyError {}

/// A deserializer's message with Rust type names in words (`expected f64` → `expected a
/// number`), for users who write YAML, not Rust.
pub fn plain_types(message: &str) -> String {
    message
        .replace("expected u32", "expected a whole number (0 or more)")
        .replace("expected u64", "expected a whole number (0 or more)")
        .replace("expected f64", "expected a number")
}
