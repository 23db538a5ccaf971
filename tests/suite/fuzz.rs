//! A bounded, seeded mutation fuzzer over the study parser and loader (issue 10): every
//! shipped study and test study, mutated the ways a hurried user or an attacker would (lines
//! deleted, duplicated or swapped, scalars made negative, NaN, empty or a string, brackets
//! unbalanced, tabs, NULs, deep nesting, alias bombs), is loaded under `catch_unwind`. No input
//! may panic, and every refusal names a line and column ≥ 1 and a key path, in stride's own
//! words.
//!
//! Numbers the mutator writes are at most 1000 in size, so that a mutant cannot ask for a
//! huge allocation (allocation limits are another test's business).

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use stride::study::Study;

/// Mutants per run: a few seconds in the dev profile. `STRIDE_FUZZ_MUTANTS` and
/// `STRIDE_FUZZ_SEED` run longer or other series by hand.
const MUTANTS: usize = 2000;
const SEED: u64 = 0x5eed_0010;

fn from_env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// splitmix64: seeded, no dependency, the same mutants on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Values a scalar is replaced with.
const VALUES: &[&str] = &[
    "0",
    "-1",
    "-1000",
    "1000",
    "0.5",
    "-0.0",
    ".nan",
    "NaN",
    "\"\"",
    "",
    "~",
    "abc",
    "\"x y\"",
    "[]",
    "{}",
    "[1, 2]",
    "true",
    "{ grid: [1, 2] }",
    "{ grid: [] }",
    "{ linspace: [0, 1, 3] }",
    "{ uniform: { low: 1, high: 0 } }",
    "{ normal: { mean: 1, sd: -1 } }",
    "{ choice: [] }",
    "{ expr: \"2^-1\" }",
    "{ expr: \"(1 +\" }",
    "{ expr: \"nope * 2\" }",
    "{ expr: \"2x\" }",
    "{ nope: 1 }",
    "*undefined",
    "&a 1",
    "!!binary aGk=",
    "[1, [2, [3]]]",
    "'unterminated",
    "\"unterminated",
];

/// Characters inserted at random places.
const CHARS: &[&str] = &[
    "\t", "\0", ":", "- ", "{", "}", "[", "]", ",", "\"", "'", "&", "*", "!", "%", "|", ">", "#",
    "?", "@", "`", "\u{feff}", "\r", "\n", "  ",
];

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..1 + rng.below(3) {
        if lines.is_empty() {
            lines.push(String::new());
        }
        let n = lines.len();
        let i = rng.below(n);
        match rng.below(12) {
            0 => {
                lines.remove(i);
            }
            1 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            2 => lines.swap(i, rng.below(n)),
            // A block value: what follows `key: `.
            3 | 4 => {
                if let Some(at) = lines[i].find(": ") {
                    let v = *rng.pick(VALUES);
                    lines[i] = format!("{}: {v}", &lines[i][..at]);
                }
            }
            // A number anywhere in the line.
            5 => {
                let l = &lines[i];
                if let Some(start) = l.find(|c: char| c.is_ascii_digit()) {
                    let end = l[start..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                        .map_or(l.len(), |e| start + e);
                    let v = *rng.pick(VALUES);
                    lines[i] = format!("{}{v}{}", &l[..start], &l[end..]);
                }
            }
            6 => {
                let c = *rng.pick(CHARS);
                let l = &lines[i];
                let cut = (0..=l.len())
                    .filter(|k| l.is_char_boundary(*k))
                    .nth(rng.below(l.chars().count() + 1))
                    .unwrap_or(0);
                lines[i] = format!("{}{c}{}", &l[..cut], &l[cut..]);
            }
            7 => {
                let l = &lines[i];
                lines[i] = match rng.below(3) {
                    0 => format!("  {l}"),
                    1 => l.strip_prefix("  ").unwrap_or(l).to_string(),
                    _ => l.trim_start().to_string(),
                };
            }
            // Deep nesting in a value.
            8 => {
                if let Some(at) = lines[i].find(": ") {
                    let depth = 1 + rng.below(300);
                    let (open, close) = if rng.below(2) == 0 {
                        ("[".repeat(depth), "]".repeat(depth))
                    } else {
                        ("{a: ".repeat(depth), "}".repeat(depth))
                    };
                    lines[i] = format!("{}: {open}1{close}", &lines[i][..at]);
                }
            }
            // An alias bomb as a new top-level key.
            9 => {
                let mut bomb = vec!["lol0: &l0 [x, x, x, x, x, x, x, x, x, x]".to_string()];
                for k in 1..9 {
                    let refs = vec![format!("*l{}", k - 1); 10].join(", ");
                    bomb.push(format!("lol{k}: &l{k} [{refs}]"));
                }
                let at = rng.below(n + 1);
                for (k, b) in bomb.into_iter().enumerate() {
                    lines.insert(at + k, b);
                }
            }
            // An early end.
            10 => {
                lines.truncate(i);
                if rng.below(2) == 0
                    && let Some(l) = lines.last_mut()
                {
                    let keep = rng.below(l.chars().count() + 1);
                    *l = l.chars().take(keep).collect();
                }
            }
            // The whole value of a line with a flow map: a bracket removed.
            _ => {
                if let Some(at) = lines[i].rfind(['}', ']']) {
                    lines[i].remove(at);
                }
            }
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

/// Library wording that must not reach a user.
const LIBRARY_WORDS: &[&str] = &[
    "DuplicateKeyPolicy",
    "Options",
    "serde",
    "saphyr",
    "invalid type",
    "invalid value",
    "variant",
    "u32",
    "u64",
    "usize",
    "f64",
    "i64",
    "struct ",
    "at line",
    "enum",
    "tagged",
    "Option<",
];

fn study_files() -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = ["studies", "tests/data"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root.join(d)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    files
}

/// The kind of a refusal: its message up to the first name or number.
fn kind(message: &str) -> String {
    let head: String = message
        .split(['`', ':', '(', '"'])
        .next()
        .unwrap_or("")
        .chars()
        .filter(|c| !c.is_ascii_digit())
        .collect();
    head.trim().to_string()
}

#[test]
fn mutated_studies_never_panic_and_every_refusal_is_located() {
    let files = study_files();
    assert!(files.len() >= 5, "{files:?}");
    let mutants = from_env("STRIDE_FUZZ_MUTANTS", MUTANTS);
    let mut rng = Rng(from_env("STRIDE_FUZZ_SEED", SEED));
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    let (mut accepted, mut failures) = (0usize, Vec::new());
    let mut broken: BTreeMap<&str, usize> = BTreeMap::new();
    for n in 0..mutants {
        let path = &files[n % files.len()];
        let text = mutate(&std::fs::read_to_string(path).unwrap(), &mut rng);
        let loaded = catch_unwind(AssertUnwindSafe(|| Study::from_text(path, text.clone())));
        let e = match loaded {
            Ok(Ok(_)) => {
                accepted += 1;
                continue;
            }
            Ok(Err(e)) => e,
            Err(_) => {
                *broken.entry("panic").or_default() += 1;
                failures.push(format!("PANIC on mutant of {}:\n{text}", path.display()));
                continue;
            }
        };
        *kinds.entry(kind(&e.message)).or_default() += 1;
        let mut wrong = Vec::new();
        if e.loc.line < 1 || e.loc.column < 1 {
            wrong.push("no line:column");
        }
        if e.key.is_empty() {
            wrong.push("no key path");
        }
        if LIBRARY_WORDS.iter().any(|w| e.message.contains(w)) {
            wrong.push("library wording");
        }
        for w in &wrong {
            *broken.entry(w).or_default() += 1;
        }
        if !wrong.is_empty() {
            let mutant = if failures.len() < 2 {
                text.as_str()
            } else {
                ""
            };
            failures.push(format!(
                "{} ({}):\n{e}{mutant}",
                wrong.join(", "),
                path.display()
            ));
        }
    }
    let refused: usize = kinds.values().sum();
    println!(
        "{mutants} mutants of {} studies: {accepted} accepted, {refused} refused",
        files.len()
    );
    for (k, c) in &kinds {
        println!("{c:6}  {k}");
    }
    println!("broken promises: {broken:?}");
    assert!(
        failures.is_empty(),
        "{} of {mutants} mutants broke the promise; the first:\n{}",
        failures.len(),
        failures
            .iter()
            .take(12)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n=====\n")
    );
}
