//! Recover the dotted key path at a line and column of a YAML text, for parse errors that
//! carry a location but no path. Handles block mappings, block sequences (as indices) and
//! flow mappings on one line, which covers how studies are written.

/// The key path (e.g. `cohorts.tsp2.model.smd`) of the node at `line`:`column` (1-based).
pub fn key_path_at(text: &str, line: usize, column: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if line == 0 || line > lines.len() {
        return String::new();
    }
    let prefix: String = lines[line - 1]
        .chars()
        .take(column.saturating_sub(1))
        .collect();
    let rest: String = lines[line - 1]
        .chars()
        .skip(column.saturating_sub(1))
        .collect();
    // At the `:` of a key (where its missing value would be), the key itself.
    let mut keys = if rest.starts_with(':') {
        flow_keys(&format!("{prefix}:"))
    } else {
        flow_keys(&prefix)
    };
    keys.extend(key_at(rest.trim_start_matches("- ")));
    let mut idx = line - 1;
    loop {
        let ind = indentation(lines[idx]);
        let is_item = is_item_line(lines[idx]);
        if is_item {
            let siblings = (0..idx)
                .rev()
                .map(|j| lines[j])
                .filter(|l| !is_blank(l))
                .take_while(|l| indentation(l) > ind || (indentation(l) == ind && is_item_line(l)))
                .filter(|l| indentation(l) == ind)
                .count();
            keys.insert(0, siblings.to_string());
        }
        let parent = (0..idx).rev().find(|&j| {
            let l = lines[j];
            !is_blank(l)
                && (indentation(l) < ind || (is_item && indentation(l) == ind && !is_item_line(l)))
        });
        let Some(j) = parent else { break };
        if !is_item_line(lines[j])
            && let Some(k) = block_key(lines[j].trim_start())
        {
            keys.insert(0, k);
        }
        idx = j;
    }
    keys.join(".")
}

/// The key path of the mapping that starts at `line`:`column`: where a mapping's first key
/// is written, its parent's path (a missing key is reported at the start of its mapping).
pub fn mapping_path_at(text: &str, line: usize, column: usize) -> String {
    let path = key_path_at(text, line, column);
    let rest: String = text
        .lines()
        .nth(line.saturating_sub(1))
        .unwrap_or("")
        .chars()
        .skip(column.saturating_sub(1))
        .collect();
    if key_at(rest.trim_start_matches("- ")).is_some() {
        path.rsplit_once('.')
            .map_or(String::new(), |(parent, _)| parent.to_string())
    } else {
        path
    }
}

/// Where the key path `key` is written in `text`: the line and column (1-based) of its key,
/// or of the deepest enclosing key that is written (a default or a missing key is located at
/// its mapping). `rename` maps a path read from the text to the naming `key` uses (e.g.
/// scenarios by name). `None` if no part of the path is written.
pub fn locate(text: &str, key: &str, rename: impl Fn(String) -> String) -> Option<(usize, usize)> {
    let mut best: Option<(usize, (usize, usize))> = None;
    for (i, l) in text.lines().enumerate() {
        if is_blank(l) {
            continue;
        }
        let chars: Vec<char> = l.chars().collect();
        for (j, c) in chars.iter().enumerate() {
            let starts = j == 0 || matches!(chars[j - 1], ' ' | '{' | '[' | ',');
            if !starts || c.is_whitespace() || *c == '#' || *c == '-' {
                continue;
            }
            let path = rename(key_path_at(text, i + 1, j + 1));
            if path == key {
                return Some((i + 1, j + 1));
            }
            let within = |outer: &str, inner: &str| {
                !outer.is_empty()
                    && inner.starts_with(outer)
                    && inner[outer.len()..].starts_with('.')
            };
            // The first key inside `key` (e.g. the `name` of a list item) locates `key`
            // itself; otherwise the deepest written parent does.
            let score = if within(key, &path) {
                key.len()
            } else if within(&path, key) {
                path.len()
            } else {
                continue;
            };
            if best.is_none_or(|(n, _)| score > n) {
                best = Some((score, (i + 1, j + 1)));
            }
        }
    }
    best.map(|(_, at)| at)
}

fn is_blank(l: &str) -> bool {
    let t = l.trim_start();
    t.is_empty() || t.starts_with('#')
}

fn is_item_line(l: &str) -> bool {
    let t = l.trim_start();
    t.starts_with("- ") || t == "-"
}

fn indentation(l: &str) -> usize {
    l.len() - l.trim_start().len()
}

fn block_key(t: &str) -> Option<String> {
    let end = t.find(':')?;
    let k = t[..end].trim().trim_matches('"').trim_matches('\'');
    (!k.is_empty() && !k.contains(' ') && !k.starts_with('{')).then(|| k.to_string())
}

/// A still-open flow collection in a line prefix.
enum Open {
    Map(Option<String>),
    Seq(usize),
}

/// Keys and indices of the still-open flow collections (and the last key) in a line prefix.
fn flow_keys(prefix: &str) -> Vec<String> {
    let mut stack: Vec<Open> = vec![Open::Map(None)];
    let mut token = String::new();
    for c in prefix.chars() {
        match c {
            '{' => stack.push(Open::Map(None)),
            '[' => stack.push(Open::Seq(0)),
            '}' | ']' => {
                stack.pop();
                if stack.is_empty() {
                    stack.push(Open::Map(None));
                }
            }
            ':' => {
                let k = token
                    .trim()
                    .trim_start_matches("- ")
                    .trim_matches('"')
                    .to_string();
                if !k.is_empty()
                    && let Some(Open::Map(slot)) = stack.last_mut()
                {
                    *slot = Some(k);
                }
            }
            ',' => match stack.last_mut() {
                Some(Open::Seq(i)) => *i += 1,
                // The key–value pair ended: the next key is not yet known.
                Some(Open::Map(slot)) => *slot = None,
                None => {}
            },
            _ => {
                token.push(c);
                continue;
            }
        }
        token.clear();
    }
    stack
        .into_iter()
        .filter_map(|o| match o {
            Open::Map(k) => k,
            Open::Seq(i) => Some(i.to_string()),
        })
        .collect()
}

/// The key written at the start of `rest`, if `rest` starts with `key:`.
fn key_at(rest: &str) -> Option<String> {
    let end = rest.find(':')?;
    let k = &rest[..end];
    (!k.is_empty()
        && k.chars()
            .all(|c| c.is_alphanumeric() || c == '_' || c == '-'))
    .then(|| k.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "study: x\ncohorts:\n  tsp2:\n    mass: 80\n    model:\n      smd: { parameters: silva, mas: 3 }\nscenarios:\n  - name: a\n    structure: s\n  - name: b\n    structure: t\n";

    #[test]
    fn block_and_flow_paths() {
        assert_eq!(key_path_at(TEXT, 4, 11), "cohorts.tsp2.mass");
        assert_eq!(key_path_at(TEXT, 6, 38), "cohorts.tsp2.model.smd.mas");
        assert_eq!(key_path_at(TEXT, 4, 5), "cohorts.tsp2.mass");
        assert_eq!(
            key_path_at("a: [{ b: 1 }, { c: [1, 2] }]\n", 1, 25),
            "a.1.c.1"
        );
        assert_eq!(key_path_at(TEXT, 11, 16), "scenarios.1.structure");
        // An error at a later key of a flow map names that key, not the one before it.
        assert_eq!(
            key_path_at(
                "p: [{ cohort: crowd, count: 2.5 }]
",
                1,
                22
            ),
            "p.0.count"
        );
        assert_eq!(key_path_at(TEXT, 9, 16), "scenarios.0.structure");
        assert_eq!(key_path_at(TEXT, 7, 10), "scenarios");
        assert_eq!(key_path_at(TEXT, 5, 10), "cohorts.tsp2.model");
    }

    #[test]
    fn the_mapping_at_its_first_key() {
        assert_eq!(mapping_path_at(TEXT, 1, 1), "");
        assert_eq!(mapping_path_at(TEXT, 4, 5), "cohorts.tsp2");
        assert_eq!(mapping_path_at(TEXT, 8, 5), "scenarios.0");
        assert_eq!(mapping_path_at(TEXT, 6, 12), "cohorts.tsp2.model.smd");
    }

    #[test]
    fn paths_are_found_in_the_text() {
        let same = |p: String| p;
        assert_eq!(locate(TEXT, "cohorts.tsp2.mass", same), Some((4, 5)));
        assert_eq!(
            locate(TEXT, "cohorts.tsp2.model.smd.mas", same),
            Some((6, 33))
        );
        // A key that is not written: its deepest written parent.
        assert_eq!(locate(TEXT, "cohorts.tsp2.speed", same), Some((3, 3)));
        assert_eq!(locate(TEXT, "scenarios.1.structure", same), Some((11, 5)));
        assert_eq!(locate(TEXT, "monte_carlo.samples", same), None);
        assert_eq!(locate(TEXT, "scenarios.1", same), Some((10, 5)));
        let named = |p: String| p.replace("scenarios.1", "scenarios.b");
        assert_eq!(locate(TEXT, "scenarios.b.structure", named), Some((11, 5)));
    }
}
