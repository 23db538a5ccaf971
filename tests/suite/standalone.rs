//! The repository stands alone: a clone with nothing beside it builds, tests and documents
//! itself. Every tracked file is scanned for references to the developers' notes outside the
//! repository and for repository paths (Markdown links, `docs/…`, `data/…`, `studies/…`,
//! `tests/…` and the other top-level folders named in text) that do not exist.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Repository root (the crate is the whole repository).
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Tracked files, relative to the root, with their text (binary files are left out).
fn tracked_texts() -> Vec<(String, String)> {
    let out = Command::new("git")
        .arg("-C")
        .arg(root())
        .args(["ls-files", "-z"])
        .output()
        .expect("git ls-files (the test needs git and a clone)");
    assert!(out.status.success(), "git ls-files failed");
    let list = String::from_utf8(out.stdout).expect("file names are UTF-8");
    let files: Vec<String> = list
        .split('\0')
        .filter(|f| !f.is_empty())
        .map(str::to_string)
        .collect();
    assert!(files.len() > 50, "only {} tracked files", files.len());
    files
        .into_iter()
        .filter_map(|f| {
            let text = std::fs::read_to_string(root().join(&f)).ok()?;
            Some((f, text))
        })
        .collect()
}

/// Names of material that lives beside the repository, not in it. Built from pieces so that
/// this file does not hold them itself.
fn outside_names() -> Vec<String> {
    vec![
        ["..", "/shared"].concat(),
        ["shared", "/thesis"].concat(),
        ["MODELS", ".md"].concat(),
        ["DESIGN", ".md"].concat(),
    ]
}

/// 1-based line of byte offset `at` in `text`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at].matches('\n').count() + 1
}

#[test]
fn no_file_refers_outside_the_repository() {
    let names = outside_names();
    let mut hits = Vec::new();
    for (file, text) in tracked_texts() {
        for name in &names {
            for (at, _) in text.match_indices(name.as_str()) {
                hits.push(format!("{file}:{}: {name}", line_of(&text, at)));
            }
        }
    }
    assert!(
        hits.is_empty(),
        "references outside the repository:\n{}",
        hits.join("\n")
    );
}

/// Top-level folders whose paths, written in any text, must exist.
const FOLDERS: [&str; 9] = [
    "benches/",
    "data/",
    "docs/",
    "examples/",
    "schemas/",
    "src/",
    "studies/",
    "tests/",
    "tools/",
];

/// A character that can continue a path written in text.
fn path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || "_./-".contains(c)
}

/// Repository paths named in `text`: a top-level folder not preceded by a path character, up to
/// the first character that cannot be in a path (globs and placeholders stop there), without a
/// sentence's trailing dot.
fn named_paths(text: &str) -> Vec<(usize, &str)> {
    let mut found = Vec::new();
    for folder in FOLDERS {
        for (at, _) in text.match_indices(folder) {
            if text[..at].chars().next_back().is_some_and(path_char) {
                continue;
            }
            let len = text[at..]
                .find(|c| !path_char(c))
                .unwrap_or(text.len() - at);
            found.push((at, text[at..at + len].trim_end_matches(['.', '-'])));
        }
    }
    found
}

#[test]
fn every_named_repository_path_exists() {
    let mut missing = Vec::new();
    for (file, text) in tracked_texts() {
        for (at, path) in named_paths(&text) {
            if !root().join(path).exists() {
                missing.push(format!("{file}:{}: {path}", line_of(&text, at)));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "paths that do not exist:\n{}",
        missing.join("\n")
    );
}

/// Targets of the Markdown links `[text](target)` in `text` that point into the repository
/// (no scheme, no bare `#anchor`), without their `#anchor`.
fn link_targets(text: &str) -> Vec<(usize, &str)> {
    text.match_indices("](")
        .filter_map(|(at, _)| {
            let rest = &text[at + 2..];
            let target = &rest[..rest.find(')')?];
            let target = target.split('#').next().unwrap_or_default();
            (!target.is_empty() && !target.contains("://") && !target.starts_with("mailto:"))
                .then_some((at, target))
        })
        .collect()
}

#[test]
fn every_relative_markdown_link_resolves() {
    let mut broken = Vec::new();
    let mut links = 0;
    for (file, text) in tracked_texts().iter().filter(|(f, _)| f.ends_with(".md")) {
        let dir = Path::new(file).parent().unwrap_or(Path::new(""));
        for (at, target) in link_targets(text) {
            links += 1;
            if !root().join(dir).join(target).exists() {
                broken.push(format!("{file}:{}: {target}", line_of(text, at)));
            }
        }
    }
    assert!(
        links > 0,
        "no relative Markdown link found: the scan is not working"
    );
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

/// The scanners see what they are meant to see (so an empty result means a clean repository,
/// not a blind test).
#[test]
fn scanners_find_planted_references() {
    let nowhere = ["docs", "/nowhere.md"].concat();
    let text = format!(
        "see `{}` and {nowhere}, [a](../x.md#top), [b](https://e.org) and [c](#here).",
        outside_names()[0]
    );
    assert!(text.contains(&outside_names()[0]));
    let paths: Vec<&str> = named_paths(&text).into_iter().map(|(_, p)| p).collect();
    assert_eq!(paths, [nowhere.as_str()]);
    let links: Vec<&str> = link_targets(&text).into_iter().map(|(_, t)| t).collect();
    assert_eq!(links, ["../x.md"]);
    assert!(
        named_paths("results/docs/x and src/lib.rs.")
            .iter()
            .any(|(_, p)| *p == "src/lib.rs")
    );
    assert_eq!(named_paths("results/docs/x").len(), 0);
}
