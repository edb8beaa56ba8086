//! No loops between modules: every `crate::…`, `super::…` and `self::…` path of every file under
//! `src/` (in `use` items and in code) is resolved to the module it names, and at each level of
//! the tree (the crate root's entries, then each folder's) the imports between sibling modules
//! must form no cycle. A folder counts as one module at the level above it (with `x.rs` beside
//! `x/`), each other file as one; a folder's own `mod.rs` is its face (it declares and re-exports
//! its children) and is not a node. Test-only files and `#[cfg(test)]` modules are left out.
//!
//! A path to an item a folder re-exports (`crate::scene::Light`) is resolved to the child file
//! that defines it (`scene/light.rs`) by the items each file defines at its top level.
//!
//! `the_check_finds_a_planted_loop` shows that the check fails on a loop, in a tree in memory.
//! `no_process_wide_mutable_state` holds `src/` to no `static` with interior mutability.

#[path = "module_graph/source.rs"]
mod source;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use source::{paths, read_crate, strip, test_only};

/// A source file: its module path (`["gpu", "variants", "key"]`), whether it is its module's
/// face (`mod.rs`, `lib.rs`, `main.rs`, or `x.rs` beside `x/`), and its code.
struct File {
    name: String,
    module: Vec<String>,
    face: bool,
    code: String,
}

/// `rel` (relative to the crate root) as a [`File`]; `folders` are the crate's folders.
fn to_file(rel: &str, code: &str, folders: &BTreeSet<String>) -> File {
    let parts: Vec<&str> = rel.trim_end_matches(".rs").split('/').collect();
    let last = *parts.last().unwrap();
    let (module, face) = match last {
        "mod" | "lib" | "main" => (parts[..parts.len() - 1].to_vec(), true),
        _ => {
            let beside = parts.join("/");
            (parts.clone(), folders.contains(&beside))
        }
    };
    File {
        name: rel.to_owned(),
        module: module.into_iter().map(str::to_owned).collect(),
        face,
        code: strip(code),
    }
}

/// `path` as written in `file`, as an absolute module path (segments after `crate`).
fn resolve(file: &File, path: &str) -> Option<Vec<String>> {
    let mut segments = path.split("::").filter(|s| !s.is_empty());
    let first = segments.next()?;
    let mut at: Vec<String> = match first {
        "crate" | "$crate" => Vec::new(),
        "self" => file.module.clone(),
        "super" => parent(&file.module)?,
        _ => return None,
    };
    for s in segments {
        match s {
            "super" => at = parent(&at)?,
            "self" => {}
            "*" => break,
            s => at.push(s.to_owned()),
        }
    }
    Some(at)
}

fn parent(module: &[String]) -> Option<Vec<String>> {
    (!module.is_empty()).then(|| module[..module.len() - 1].to_vec())
}

/// The top-level items each file defines: `struct`, `enum`, `fn`, `trait`, `type`, `const`,
/// `static`, `union`, `macro_rules!`.
fn definitions(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in code.lines() {
        if line.starts_with(char::is_whitespace) {
            continue;
        }
        let mut words = line
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '!'))
            .filter(|w| !w.is_empty())
            .skip_while(|w| {
                matches!(
                    *w,
                    "pub" | "crate" | "super" | "in" | "unsafe" | "async" | "extern"
                )
            });
        if let (Some(kind), Some(name)) = (words.next(), words.next()) {
            if matches!(
                kind,
                "struct"
                    | "enum"
                    | "fn"
                    | "trait"
                    | "type"
                    | "const"
                    | "static"
                    | "union"
                    | "macro_rules!"
            ) {
                out.insert(name.to_owned());
            }
        }
    }
    out
}

/// An import between two sibling modules, with the file and path that make it.
#[derive(Debug, Clone)]
struct Edge {
    level: Vec<String>,
    from: String,
    to: String,
    because: String,
}

/// Every import between siblings of the crate given as `(relative path, code)`.
fn edges(sources: &[(String, String)]) -> Vec<Edge> {
    let folders: BTreeSet<String> = sources
        .iter()
        .filter_map(|(rel, _)| rel.rsplit_once('/').map(|(d, _)| d.to_owned()))
        .flat_map(|d| {
            let parts: Vec<&str> = d.split('/').collect();
            (1..=parts.len())
                .map(move |n| parts[..n].join("/"))
                .collect::<Vec<_>>()
        })
        .collect();
    let files: Vec<File> = sources
        .iter()
        .filter(|(rel, _)| !test_only(rel))
        .map(|(rel, code)| to_file(rel, code, &folders))
        .collect();
    let defined: Vec<BTreeSet<String>> = files.iter().map(|f| definitions(&f.code)).collect();
    // The child of `level` holding the item `name`: the module that defines it at its top level.
    let holder = |level: &[String], name: &str| -> Option<String> {
        let mut found: Option<String> = None;
        for (f, defs) in files.iter().zip(&defined) {
            if f.module.len() > level.len() && f.module.starts_with(level) && defs.contains(name) {
                let child = f.module[level.len()].clone();
                if found.as_ref().is_some_and(|c| *c != child) {
                    return None; // Defined in two children: cannot tell; no edge.
                }
                found = Some(child);
            }
        }
        found
    };
    let is_child = |level: &[String], name: &str| {
        files.iter().any(|f| {
            f.module.len() > level.len()
                && f.module.starts_with(level)
                && f.module[level.len()] == name
        })
    };
    let mut out = Vec::new();
    for file in &files {
        for written in paths(&file.code) {
            let Some(target) = resolve(file, &written) else {
                continue;
            };
            let common = file
                .module
                .iter()
                .zip(&target)
                .take_while(|(a, b)| a == b)
                .count();
            // The file's own module (its face) is the level's; faces are not nodes.
            if common == file.module.len() && file.face {
                continue;
            }
            let level = file.module[..common].to_vec();
            if common >= file.module.len() || common >= target.len() {
                continue; // A path to the file's own module or one of its ancestors.
            }
            let from = file.module[common].clone();
            let name = &target[common];
            let to = if is_child(&level, name) {
                Some(name.clone())
            } else {
                holder(&level, name)
            };
            if let Some(to) = to.filter(|to| *to != from) {
                out.push(Edge {
                    level,
                    from,
                    to,
                    because: format!("{}: {written}", file.name),
                });
            }
        }
    }
    out
}

/// The tangles of each level: every set of two or more siblings that reach each other (a
/// strongly connected component), as the edges inside it.
fn cycles(edges: &[Edge]) -> Vec<Vec<Edge>> {
    let mut by_level: BTreeMap<Vec<String>, Vec<&Edge>> = BTreeMap::new();
    for e in edges {
        by_level.entry(e.level.clone()).or_default().push(e);
    }
    let mut found = Vec::new();
    for level_edges in by_level.values() {
        let mut next: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
        for e in level_edges {
            next.entry(e.from.as_str())
                .or_default()
                .insert(e.to.as_str());
        }
        let reach = |from: &str| {
            let mut seen: BTreeSet<&str> = BTreeSet::new();
            let mut stack = vec![from];
            while let Some(n) = stack.pop() {
                for m in next.get(n).into_iter().flatten() {
                    if seen.insert(m) {
                        stack.push(m);
                    }
                }
            }
            seen
        };
        let reaches: BTreeMap<&str, BTreeSet<&str>> = next.keys().map(|n| (*n, reach(n))).collect();
        let mut placed: BTreeSet<&str> = BTreeSet::new();
        for (n, r) in &reaches {
            if placed.contains(n) || !r.contains(n) {
                continue;
            }
            // `n` is on a loop: its component is what it reaches and what reaches it back.
            let component: BTreeSet<&str> = r
                .iter()
                .copied()
                .filter(|m| reaches.get(m).is_some_and(|back| back.contains(n)))
                .collect();
            placed.extend(component.iter().copied());
            let inside: Vec<Edge> = level_edges
                .iter()
                .filter(|e| {
                    component.contains(e.from.as_str()) && component.contains(e.to.as_str())
                })
                .map(|e| (*e).clone())
                .collect();
            found.push(inside);
        }
    }
    found
}

fn describe(cycle: &[Edge]) -> String {
    let level = if cycle[0].level.is_empty() {
        "the crate root".to_owned()
    } else {
        cycle[0].level.join("/")
    };
    let steps: Vec<String> = cycle
        .iter()
        .map(|e| format!("  {} → {} ({})", e.from, e.to, e.because))
        .collect();
    format!("a loop among the modules of {level}:\n{}", steps.join("\n"))
}

fn check(sources: &[(String, String)]) -> Result<usize, String> {
    let edges = edges(sources);
    let found = cycles(&edges);
    if found.is_empty() {
        Ok(edges.len())
    } else {
        Err(found
            .iter()
            .map(|c| describe(c))
            .collect::<Vec<_>>()
            .join("\n"))
    }
}

/// The crate root's graph as docs/layout.md draws it: one line per module, lowest layer first
/// (a module's layer is one above the highest it uses), with the modules it uses.
fn root_graph(sources: &[(String, String)]) -> String {
    let mut uses: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let folders: BTreeSet<String> = sources
        .iter()
        .filter(|(rel, _)| !test_only(rel))
        .map(|(rel, _)| {
            rel.split('/')
                .next()
                .unwrap()
                .trim_end_matches(".rs")
                .to_owned()
        })
        .filter(|m| m != "lib")
        .collect();
    for m in &folders {
        uses.entry(m.clone()).or_default();
    }
    for e in edges(sources).into_iter().filter(|e| e.level.is_empty()) {
        uses.entry(e.from).or_default().insert(e.to);
    }
    let mut layer: BTreeMap<String, usize> = BTreeMap::new();
    while layer.len() < uses.len() {
        let placed = layer.len();
        for (m, deps) in &uses {
            if !layer.contains_key(m) && deps.iter().all(|d| layer.contains_key(d)) {
                let l = deps.iter().map(|d| layer[d] + 1).max().unwrap_or(0);
                layer.insert(m.clone(), l);
            }
        }
        if layer.len() == placed {
            let left: Vec<&String> = uses.keys().filter(|m| !layer.contains_key(*m)).collect();
            panic!("a loop among {left:?}: no layer for them (see the loop test)");
        }
    }
    let mut lines: Vec<(usize, String)> = uses
        .iter()
        .map(|(m, deps)| {
            let deps: Vec<&str> = deps.iter().map(String::as_str).collect();
            let line = if deps.is_empty() {
                format!("{m:<9} (uses no other module)")
            } else {
                format!("{m:<9} → {}", deps.join(", "))
            };
            (layer[m], line)
        })
        .collect();
    lines.sort();
    lines
        .into_iter()
        .map(|(l, line)| format!("{l}  {line}\n"))
        .collect()
}

/// docs/layout.md's module graph is the one the code has (`MODULE_GRAPH_UPDATE=1` rewrites it).
#[test]
fn the_documented_module_graph_is_the_code_s() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sources = read_crate(&root.join("src"), Some(&root.join("src/bin")));
    let graph = root_graph(&sources);
    let path = root.join("docs/layout.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let (begin, end) = (
        "<!-- module graph -->\n```text\n",
        "```\n<!-- end module graph -->",
    );
    let start = doc
        .find(begin)
        .expect("docs/layout.md has a module graph block")
        + begin.len();
    let stop = start + doc[start..].find(end).expect("the block is closed");
    if doc[start..stop] != graph {
        if std::env::var_os("MODULE_GRAPH_UPDATE").is_some() {
            std::fs::write(&path, format!("{}{graph}{}", &doc[..start], &doc[stop..])).unwrap();
        } else {
            panic!(
                "docs/layout.md's module graph is stale (MODULE_GRAPH_UPDATE=1 rewrites it); the code's:\n{graph}"
            );
        }
    }
}

#[test]
fn no_module_imports_another_that_imports_it_back() {
    // `MODULE_GRAPH_ROOT` checks another checkout (e.g. an older commit's `git archive`).
    let root = std::env::var_os("MODULE_GRAPH_ROOT").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf(),
        Into::into,
    );
    let root = root.as_path();
    let bin = root.join("src/bin/shade");
    for (name, sources) in [
        (
            "the library",
            read_crate(&root.join("src"), Some(&root.join("src/bin"))),
        ),
        ("the CLI", read_crate(&bin, None)),
    ] {
        let edges = check(&sources).unwrap_or_else(|e| panic!("{name}: {e}"));
        // The check reads real imports: the library's run into the hundreds.
        assert!(
            edges > 20,
            "{name}: only {edges} imports between modules were read"
        );
    }
}

#[test]
fn the_check_finds_a_planted_loop() {
    let tree = |extra: &str| {
        vec![
            (
                "lib.rs".to_owned(),
                "mod a;\nmod b;\npub use b::Thing;\n".to_owned(),
            ),
            (
                "a.rs".to_owned(),
                format!("use crate::Thing;\npub fn f() {{}}\n{extra}"),
            ),
            (
                "b/mod.rs".to_owned(),
                "mod inner;\npub use inner::Thing;\n".to_owned(),
            ),
            ("b/inner.rs".to_owned(), "pub struct Thing;\n".to_owned()),
        ]
    };
    // a → b (through the root's re-export of b's Thing): no loop.
    assert_eq!(check(&tree("")), Ok(1));
    // b → a in code, not in a `use`: a loop, named with the file and the path.
    let mut planted = tree("");
    planted[3].1.push_str("fn g() { crate::a::f() }\n");
    let err = check(&planted).unwrap_err();
    assert!(
        err.contains("b → a") && err.contains("b/inner.rs: crate::a::f"),
        "{err}"
    );
    // A test module's imports do not count, nor do comments.
    let mut tests_only = tree("");
    tests_only[3]
        .1
        .push_str("// crate::a::f\n#[cfg(test)]\nmod tests {\n    use crate::a::f;\n}\n");
    assert_eq!(check(&tests_only), Ok(1));
    // Within a folder: two sibling files that use each other.
    let siblings = vec![
        ("lib.rs".to_owned(), "mod s;\n".to_owned()),
        ("s/mod.rs".to_owned(), "mod x;\nmod y;\n".to_owned()),
        (
            "s/x.rs".to_owned(),
            "use super::y::Y;\npub struct X;\n".to_owned(),
        ),
        (
            "s/y.rs".to_owned(),
            "pub struct Y;\nfn f(_: super::X) {}\n".to_owned(),
        ),
    ];
    let err = check(&siblings).unwrap_err();
    assert!(err.contains("a loop among the modules of s"), "{err}");
}

/// The `static`s of `sources` (tests left out) that hold interior mutability: process-wide
/// state that a value passed down should hold instead.
fn mutable_statics(sources: &[(String, String)]) -> Vec<String> {
    const INTERIOR: [&str; 8] = [
        "Mutex",
        "RwLock",
        "Atomic",
        "Once",
        "Cell",
        "LazyLock",
        "thread_local",
        "static mut",
    ];
    let mut found = Vec::new();
    for (rel, code) in sources.iter().filter(|(rel, _)| !test_only(rel)) {
        for line in strip(code).lines() {
            let mut t = line.trim_start();
            // Attributes and a visibility before `static`: `#[used] pub(in crate::x) static …`.
            while t.starts_with("#[") {
                t = t.find(']').map_or("", |e| t[e + 1..].trim_start());
            }
            if let Some(rest) = t.strip_prefix("pub") {
                t = match rest.trim_start().strip_prefix('(') {
                    Some(inner) => inner.find(')').map_or("", |e| inner[e + 1..].trim_start()),
                    None => rest.trim_start(),
                };
            }
            let declares = t.starts_with("static ") || t.starts_with("thread_local!");
            if declares && INTERIOR.iter().any(|w| t.contains(w)) {
                found.push(format!("{rel}: {}", line.trim()));
            }
        }
    }
    found
}

#[test]
fn no_process_wide_mutable_state() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let found = mutable_statics(&read_crate(&root.join("src"), None));
    assert!(
        found.is_empty(),
        "statics with interior mutability:\n{}",
        found.join("\n")
    );
    // The check sees one, and leaves test code and plain constants alone.
    let planted = vec![(
        "a.rs".to_owned(),
        "static FONT: &[u8] = b\"Mutex\";\nstatic LAST: std::sync::Mutex<u8> = std::sync::Mutex::new(0);\n\
         #[used] pub(in crate::a) static N: std::sync::atomic::AtomicU8 = AtomicU8::new(0);\n\
         #[cfg(test)]\nmod tests {\n    static T: std::sync::OnceLock<u8> = std::sync::OnceLock::new();\n}\n\
         #[cfg(all(test, feature = \"x\"))]\n#[allow(unused)]\nstatic U: std::sync::Once = std::sync::Once::new();\n"
            .to_owned(),
    )];
    assert_eq!(
        mutable_statics(&planted),
        [
            "a.rs: static LAST: std::sync::Mutex<u8> = std::sync::Mutex::new(0);",
            "a.rs: #[used] pub(in crate::a) static N: std::sync::atomic::AtomicU8 = AtomicU8::new(0);"
        ]
    );
}
