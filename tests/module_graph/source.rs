//! Reading `src/` as text for tests/module_graph.rs: the files of a crate, their code without
//! comments, strings and test items, and the `crate::`, `super::` and `self::` paths they name.

use std::path::Path;

/// The files of the crate rooted at `root` (`src` for the library, `src/bin/shade` for the CLI),
/// leaving out `skip` (the other crate's folder) and test-only files.
pub fn read_crate(root: &Path, skip: Option<&Path>) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if Some(path.as_path()) == skip {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path
                    .strip_prefix(root)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push((rel, std::fs::read_to_string(&path).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// Whether a file holds only tests (included with `#[path]` or `mod tests;`) or doctests.
pub fn test_only(rel: &str) -> bool {
    let stem = rel.rsplit('/').next().unwrap().trim_end_matches(".rs");
    stem == "tests" || stem.ends_with("_tests") || stem == "test_util" || stem == "doc_blocks"
}

/// The code without comments, string and character literals, and test items (those under a
/// `#[cfg(…)]` that names `test`, such as `#[cfg(test)]` or `#[cfg(all(test, feature = "x"))]`,
/// with the attributes after it), line breaks kept.
pub fn strip(code: &str) -> String {
    drop_test_items(&lex(code))
}

/// `code` with comments (line, block, nested) and the insides of string, raw string and
/// character literals removed; lifetimes (`'a`) are kept.
fn lex(code: &str) -> String {
    let c: Vec<char> = code.chars().collect();
    let mut out = String::with_capacity(code.len());
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        match c[i] {
            '/' if next == Some('/') => {
                while i < c.len() && c[i] != '\n' {
                    i += 1;
                }
            }
            '/' if next == Some('*') => {
                let mut depth = 0;
                while i < c.len() {
                    if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                        depth += 1;
                        i += 2;
                    } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        if c[i] == '\n' {
                            out.push('\n');
                        }
                        i += 1;
                    }
                }
            }
            'r' if (next == Some('"') || next == Some('#'))
                && (i == 0 || !(c[i - 1].is_alphanumeric() || c[i - 1] == '_')) =>
            {
                // A raw string r"…" or r#"…"#.
                let mut j = i + 1;
                let mut hashes = 0;
                while c.get(j) == Some(&'#') {
                    hashes += 1;
                    j += 1;
                }
                if c.get(j) != Some(&'"') {
                    out.push(c[i]);
                    i += 1;
                    continue;
                }
                j += 1;
                'raw: while j < c.len() {
                    if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                        j += 1 + hashes;
                        break 'raw;
                    }
                    if c[j] == '\n' {
                        out.push('\n');
                    }
                    j += 1;
                }
                out.push_str("\"\"");
                i = j;
            }
            '"' => {
                let mut j = i + 1;
                while j < c.len() && c[j] != '"' {
                    if c[j] == '\\' {
                        j += 1;
                    } else if c[j] == '\n' {
                        out.push('\n');
                    }
                    j += 1;
                }
                out.push_str("\"\"");
                i = j + 1;
            }
            '\'' => {
                // A character literal ('x', '\n', '\'', '{') or a lifetime ('a).
                let close = if next == Some('\\') {
                    (i + 3..c.len().min(i + 12)).find(|&k| c[k] == '\'')
                } else if c.get(i + 2) == Some(&'\'') {
                    Some(i + 2)
                } else {
                    None
                };
                match close {
                    Some(k) => {
                        out.push_str("' '");
                        i = k + 1;
                    }
                    None => {
                        out.push('\'');
                        i += 1;
                    }
                }
            }
            ch => {
                out.push(ch);
                i += 1;
            }
        }
    }
    out
}

/// `code` (lexed) without its test items: an attribute `#[cfg(…)]` naming `test` (not
/// `not(test)`), the attributes after it, and the item they annotate, up to its `;` or its
/// closing brace.
fn drop_test_items(code: &str) -> String {
    let c: Vec<char> = code.chars().collect();
    let mut out = String::with_capacity(code.len());
    let mut i = 0;
    while i < c.len() {
        if c[i] == '#' && c.get(i + 1) == Some(&'[') {
            let end = attribute_end(&c, i);
            let attr: String = c[i..end].iter().collect();
            let compact: String = attr.chars().filter(|ch| !ch.is_whitespace()).collect();
            let names_test = compact.starts_with("#[cfg(")
                && compact
                    .split(|ch: char| !(ch.is_alphanumeric() || ch == '_'))
                    .any(|w| w == "test")
                && !compact.contains("not(test");
            if names_test {
                // Skip further attributes, then the item.
                let mut j = end;
                loop {
                    while j < c.len() && c[j].is_whitespace() {
                        j += 1;
                    }
                    if c.get(j) == Some(&'#') && c.get(j + 1) == Some(&'[') {
                        j = attribute_end(&c, j);
                    } else {
                        break;
                    }
                }
                let mut depth = 0usize;
                while j < c.len() {
                    match c[j] {
                        '{' => depth += 1,
                        '}' => {
                            depth = depth.saturating_sub(1);
                            if depth == 0 {
                                j += 1;
                                break;
                            }
                        }
                        ';' if depth == 0 => {
                            j += 1;
                            break;
                        }
                        _ => {}
                    }
                    j += 1;
                }
                // Keep the line breaks, so that line numbers still mean something.
                out.extend(c[i..j.min(c.len())].iter().filter(|ch| **ch == '\n'));
                i = j;
                continue;
            }
        }
        out.push(c[i]);
        i += 1;
    }
    out
}

/// The index just past the `]` closing the attribute that starts at `start` (`#[`).
fn attribute_end(c: &[char], start: usize) -> usize {
    let mut depth = 0usize;
    for (k, ch) in c.iter().enumerate().skip(start + 1) {
        match ch {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    return k + 1;
                }
            }
            _ => {}
        }
    }
    c.len()
}

/// Every path the code names from `crate`, `super` or `self`, as written (`use` trees expanded).
pub fn paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    // `use` items, with their trees.
    let mut rest = code;
    while let Some(at) = find_word(rest, "use") {
        let after = &rest[at + 3..];
        let end = after.find(';').unwrap_or(after.len());
        let tree = after[..end]
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        let tree = ["::", "{", "}", ","].iter().fold(tree, |t, p| {
            t.replace(&format!(" {p}"), p).replace(&format!("{p} "), p)
        });
        expand("", &tree, &mut out);
        rest = &after[end..];
    }
    // Paths in code: `crate::a::b`, `super::x`, `self::y`.
    let bytes = code.as_bytes();
    for start in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(i) = code[from..].find(start) {
            let i = from + i;
            from = i + start.len();
            if i > 0
                && (bytes[i - 1].is_ascii_alphanumeric()
                    || bytes[i - 1] == b'_'
                    || bytes[i - 1] == b':')
            {
                continue;
            }
            let end = code[i..]
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':'))
                .map_or(code.len(), |e| i + e);
            out.push(code[i..end].trim_end_matches(':').to_owned());
        }
    }
    out.retain(|p| p.starts_with("crate") || p.starts_with("super") || p.starts_with("self"));
    out.sort();
    out.dedup();
    out
}

/// The position of `word` as a whole word at the start of an item in `text`.
fn find_word(text: &str, word: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = text[from..].find(word) {
        let i = from + i;
        let before = text[..i].chars().last();
        let after = text[i + word.len()..].chars().next();
        let starts = before.is_none_or(|c| c.is_whitespace() || ";{})".contains(c));
        if starts && after.is_some_and(char::is_whitespace) {
            return Some(i);
        }
        from = i + word.len();
    }
    None
}

/// Expands a `use` tree (white space removed) under `prefix` into flat paths.
fn expand(prefix: &str, tree: &str, out: &mut Vec<String>) {
    let join = |p: &str, s: &str| {
        if p.is_empty() {
            s.to_owned()
        } else if s == "self" {
            p.to_owned()
        } else {
            format!("{p}::{s}")
        }
    };
    if let Some(open) = tree.find('{') {
        let head = tree[..open].trim_end_matches("::");
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let prefix = join(prefix, head);
        let (mut depth, mut last) = (0, 0);
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    expand(&prefix, &inner[last..i], out);
                    last = i + 1;
                }
                _ => {}
            }
        }
        expand(&prefix, &inner[last..], out);
    } else if !tree.is_empty() {
        out.push(join(prefix, tree.split(" as ").next().unwrap()));
    }
}
