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

/// What the YAML reader found wrong, in stride's words: the message, a help line, and for a
/// missing key its name (the error then concerns that key of the enclosing mapping).
pub struct YamlProblem {
    /// What is wrong.
    pub message: String,
    /// How to fix it, if we can say.
    pub help: Option<String>,
    /// The key that is missing, for a "missing key" error.
    pub missing: Option<&'static str>,
}

/// Translate a serde-saphyr error into stride's wording: no Rust type names, no option names
/// of the library, and a hint where one helps.
pub fn yaml_problem(e: &serde_saphyr::Error) -> YamlProblem {
    use serde_saphyr::{Error as E, MessageFormatter};
    let plain = |message: String, help: Option<&str>| YamlProblem {
        message,
        help: help.map(str::to_string),
        missing: None,
    };
    let too_complex = "the file is too large or too complex for a study";
    match e.without_snippet() {
        E::DuplicateMappingKey { key, .. } => plain(
            match key {
                Some(k) => format!("`{k}` is written twice in the same mapping"),
                None => "a key is written twice in the same mapping".into(),
            },
            Some("keep one of them: each key appears once in its mapping"),
        ),
        E::SerdeMissingField { field, .. } => YamlProblem {
            missing: Some(field),
            ..plain(
                format!("missing key `{field}`"),
                Some("add it; docs/study-format.md and `stride schema` list the keys"),
            )
        },
        E::SerdeUnknownField {
            field, expected, ..
        } => plain(
            format!("unknown field `{field}`{}", expected_list(expected)),
            Some("check the spelling; docs/study-format.md and `stride schema` list every key"),
        ),
        E::SerdeUnknownVariant {
            variant, expected, ..
        } => plain(
            format!("unknown name `{variant}`{}", expected_list(expected)),
            Some("check the spelling; docs/study-format.md lists the accepted names"),
        ),
        E::SerdeInvalidType {
            unexpected,
            expected,
            ..
        } => plain(
            format!(
                "found {}, expected {}",
                plain_found(unexpected),
                plain_expected(expected)
            ),
            None,
        ),
        E::SerdeInvalidValue {
            unexpected,
            expected,
            ..
        } => plain(
            format!(
                "{} is not allowed here: expected {}",
                plain_found(unexpected),
                plain_expected(expected)
            ),
            None,
        ),
        E::SerdeInvalidLength { len, expected, .. } => plain(
            format!("found {len} entries, expected {}", plain_expected(expected)),
            None,
        ),
        E::Eof { .. } => plain(
            "the file ends in the middle of a value".into(),
            Some("close every open bracket and quote"),
        ),
        E::UnknownAnchor { .. } => plain(
            "this alias (`*name`) refers to no anchor (`&name`) written before it".into(),
            None,
        ),
        E::AliasReplayCounterOverflow { .. }
        | E::AliasReplayLimitExceeded { .. }
        | E::AliasExpansionLimitExceeded { .. }
        | E::AliasReplayStackDepthExceeded { .. } => plain(
            format!("{too_complex}: its aliases (`*name`) expand too far"),
            Some("write the values out, or use fewer nested aliases"),
        ),
        E::Budget { .. } => plain(
            format!("{too_complex}: it is nested too deeply or too long"),
            Some("a study nests a few levels deep; check for unclosed brackets"),
        ),
        E::MultipleDocuments { .. } => plain(
            "the file holds more than one YAML document (`---`)".into(),
            Some("keep one study per file"),
        ),
        E::NonFiniteFloat { value, .. } => plain(format!("`{value}` is not a finite number"), None),
        E::QuotingRequired { value, .. } => {
            plain(format!("the value `{value}` must be quoted"), None)
        }
        E::InvalidScalar { ty, .. } => plain(format!("this is not {}", plain_expected(ty)), None),
        E::TaggedStructFieldName { tag, .. } => plain(
            format!("the key carries the YAML tag `{tag}`, which a study does not use"),
            Some("remove the `!…` before the key"),
        ),
        E::InvalidUtf8Input => plain("the file is not UTF-8 text".into(), None),
        E::NullIntoString { .. } => plain("a value is missing here".into(), None),
        E::Unexpected { expected, .. } => {
            plain(format!("expected {}", plain_expected(expected)), None)
        }
        E::ExternallyTaggedEnumExpectedScalarOrMapping { .. }
        | E::ExpectedStringKeyForExternallyTaggedEnum { .. }
        | E::ExpectedMappingEndAfterEnumVariantValue { .. } => plain(
            "expected a name or a mapping with one key (e.g. `{ sine: { … } }`)".into(),
            None,
        ),
        E::Message { msg, .. } if msg.starts_with("data did not match any variant") => plain(
            "this value has none of the forms this key accepts".into(),
            Some("docs/study-format.md and `stride schema` show what each key takes"),
        ),
        E::Message { msg, .. } => plain(plain_types(msg), None),
        other => {
            let text = serde_saphyr::UserMessageFormatter.format_message(other);
            let first = text.lines().next().unwrap_or("invalid study file");
            plain(
                plain_types(first.split(" at line ").next().unwrap_or(first)),
                None,
            )
        }
    }
}

/// `, expected one of `a`, `b`` for a list of names, or nothing.
fn expected_list(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => format!(", expected `{one}`"),
        _ => {
            let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
            format!(", expected one of {}", quoted.join(", "))
        }
    }
}

/// serde's description of what it expected, in words for YAML writers.
fn plain_expected(expected: &str) -> String {
    let e = expected.trim();
    if e.starts_with("struct ") || e == "a map" || e == "map" {
        return "a mapping (`key: value` lines or `{ key: value }`)".into();
    }
    if e.starts_with("tuple") || e == "a sequence" || e == "sequence" {
        return "a list (`[a, b]` or `- a` lines)".into();
    }
    match e {
        "f64" | "f32" | "floating point" => "a number".into(),
        "string scalar" => "a text value".into(),
        "mapping start" => "a mapping (`key: value` lines or `{ key: value }`)".into(),
        "sequence start" => "a list (`[a, b]` or `- a` lines)".into(),
        "u32" | "u64" | "usize" | "u8" | "u16" => "a whole number (0 or more)".into(),
        "i32" | "i64" | "isize" => "a whole number".into(),
        "bool" | "a boolean" => "`true` or `false`".into(),
        "string" | "a string" | "char" => "a text value".into(),
        "variant identifier" | "field identifier" | "enum" | "enum variant" => "a name".into(),
        _ => plain_types(e),
    }
}

/// serde's description of what it found.
fn plain_found(unexpected: &str) -> String {
    let u = unexpected.trim();
    match u {
        "sequence" => "a list".into(),
        "map" => "a mapping".into(),
        "unit value" | "unit" | "null" => "an empty value".into(),
        _ => u
            .replacen("floating point", "the number", 1)
            .replacen("integer", "the number", 1)
            .replacen("string", "the text", 1)
            .replacen("boolean", "the value", 1),
    }
}
