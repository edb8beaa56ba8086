//! A bounded fuzz run (part of `cargo test`): the scene parser and the model importers are fed
//! mutations of a seed corpus — the shipped scenes, the bad-input table and a few real models —
//! and must answer every input with a value or an error, never a panic or a hang.
//!
//! Longer runs: `PROPTEST_CASES=100000 cargo test --release --test fuzz`. A failing input is
//! printed (minimised) by proptest; add it to `tests/bad/` or as a case below.

use std::path::{Path, PathBuf};

use proptest::prelude::*;

/// `PROPTEST_CASES` from the environment, or the bounded default of the CI run.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &Path, ext: &[&str]) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    v.retain(|p| {
        p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| ext.contains(&e))
    });
    v.sort();
    v
}

fn scene_seeds() -> Vec<String> {
    let mut paths = files(&root().join("assets/scenes"), &["toml"]);
    paths.extend(files(&root().join("tests/bad"), &["toml"]));
    paths
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

fn model_seeds() -> Vec<(String, Vec<u8>)> {
    let data = root().join("tests/data/khronos-sample-assets");
    [
        "Box/glTF-Binary/Box.glb",
        "Box/glTF-Embedded/Box.gltf",
        "BoxInterleaved/glTF-Embedded/BoxInterleaved.gltf",
        "Triangle/glTF-Embedded/Triangle.gltf",
    ]
    .iter()
    .map(|p| data.join(p))
    .chain(files(&root().join("tests/bad"), &["obj"]))
    .filter(|p| p.is_file())
    .map(|p| {
        (
            p.extension().unwrap().to_string_lossy().to_string(),
            std::fs::read(&p).unwrap(),
        )
    })
    .collect()
}

/// A mutation: truncate, overwrite, insert or delete bytes at positions chosen by the strategy.
#[derive(Debug, Clone)]
enum Edit {
    Truncate(usize),
    Set(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let interesting = prop_oneof![
        any::<u8>(),
        Just(b'['),
        Just(b']'),
        Just(b'"'),
        Just(b'='),
        Just(b'-'),
        Just(b'9'),
        Just(b'\n'),
        Just(0u8),
        Just(0xff),
        Just(b'{'),
        Just(b'}'),
    ];
    let edit = prop_oneof![
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), interesting.clone()).prop_map(|(i, b)| Edit::Set(i, b)),
        (any::<usize>(), prop::collection::vec(interesting, 1..16))
            .prop_map(|(i, b)| Edit::Insert(i, b)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| Edit::Delete(i, n)),
    ];
    prop::collection::vec(edit, 1..6)
}

fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for e in edits {
        let at = |i: usize, len: usize| if len == 0 { 0 } else { i % (len + 1) };
        match e {
            Edit::Truncate(i) => v.truncate(at(*i, v.len())),
            Edit::Set(i, b) if !v.is_empty() => {
                let i = i % v.len();
                v[i] = *b;
            }
            Edit::Set(..) => {}
            Edit::Insert(i, bytes) => {
                let i = at(*i, v.len());
                v.splice(i..i, bytes.iter().copied());
            }
            Edit::Delete(i, n) => {
                let i = at(*i, v.len());
                let end = (i + n).min(v.len());
                v.drain(i..end);
            }
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(5000), ..ProptestConfig::default() })]

    #[test]
    fn the_scene_parser_never_panics(seed in any::<prop::sample::Index>(), edits in edits()) {
        let seeds = scene_seeds();
        let text = String::from_utf8_lossy(&apply(seeds[seed.index(seeds.len())].as_bytes(), &edits)).to_string();
        let result = std::panic::catch_unwind(|| shade::scene::parse_scene(&text, Path::new("fuzz.toml")));
        prop_assert!(result.is_ok(), "the parser panicked on:\n{text}");
        if let Ok(Err(e)) = result {
            prop_assert!(e.to_string().starts_with("fuzz.toml:"), "{e}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(1000), ..ProptestConfig::default() })]

    #[test]
    fn the_model_importers_never_panic(seed in any::<prop::sample::Index>(), edits in edits()) {
        let seeds = model_seeds();
        let (ext, bytes) = &seeds[seed.index(seeds.len())];
        let scratch = tempfile::tempdir().unwrap();
        let dir = scratch.path();
        let path = dir.join(format!("input.{ext}"));
        std::fs::write(&path, apply(bytes, &edits)).unwrap();
        // The importers catch panics of their dependencies themselves; a panic here is theirs.
        let result = std::panic::catch_unwind(|| {
            let _ = shade::import::load_file(&path);
            let _ = shade::import::load_scene(&path);
        });
        prop_assert!(result.is_ok(), "an importer panicked on a mutation of a .{ext} seed");
    }
}

#[test]
fn the_corpus_is_there() {
    assert!(scene_seeds().len() >= 20);
    assert!(
        model_seeds().len() >= 4,
        "{:?}",
        model_seeds().iter().map(|s| &s.0).collect::<Vec<_>>()
    );
}
