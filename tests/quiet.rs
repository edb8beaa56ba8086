//! A successful run says nothing of errors or warnings, in the bare environment of a CI
//! container: no `XDG_RUNTIME_DIR` (Mesa's device-select layer used to make libwayland print
//! `error: XDG_RUNTIME_DIR is invalid or not set` twice on every render), on Vulkan and on GL.
//! An empty `WGPU_BACKEND=` (as a CI matrix leaves it) counts as unset; an unknown name is bad
//! input that names it.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{shade, temp_dir};

/// `shade ARGS` with only `PATH` and `HOME` from this process's environment, and `extra`.
fn bare(args: &[&std::ffi::OsStr], extra: &[(&str, &std::ffi::OsStr)]) -> Output {
    let mut command: Command = shade();
    command.env_clear();
    for name in ["PATH", "HOME"] {
        if let Some(v) = std::env::var_os(name) {
            command.env(name, v);
        }
    }
    command
        .envs(extra.iter().copied())
        .args(args)
        .output()
        .unwrap()
}

/// Fails unless `out` succeeded with no line of stderr that says error or warning.
fn assert_quiet(what: &str, out: &Output) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{what}: {}: {stderr}", out.status);
    let loud: Vec<&str> = stderr
        .lines()
        .filter(|l| {
            let l = l.to_lowercase();
            l.contains("error") || l.contains("warn")
        })
        .collect();
    assert!(loud.is_empty(), "{what}: stderr says {loud:?}");
}

fn os<S: AsRef<std::ffi::OsStr> + ?Sized>(s: &S) -> &std::ffi::OsStr {
    s.as_ref()
}

#[test]
fn successful_runs_are_quiet_without_a_session_on_vulkan_and_gl() {
    let dir = temp_dir("quiet");
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let runtime = dir.join("runtime");
    std::fs::create_dir_all(&runtime).unwrap();
    for backend in ["", "vulkan", "gl"] {
        for xdg in [None, Some(runtime.as_os_str())] {
            let mut extra = vec![("WGPU_BACKEND", os(backend))];
            if let Some(x) = xdg {
                extra.push(("XDG_RUNTIME_DIR", x));
            }
            let what = format!("WGPU_BACKEND={backend:?}, XDG_RUNTIME_DIR {xdg:?}");
            let png = dir.join("demo.png");
            let _ = std::fs::remove_file(&png);
            let _ = std::fs::remove_dir_all(dir.join("batch"));
            let out = bare(&[os("render"), os("-o"), os(&png)], &extra);
            assert_quiet(&format!("render, {what}"), &out);
            assert!(image::open(&png).is_ok(), "{what}");
            let out = bare(
                &[os("render"), os(&scenes), os("-o"), os(&dir.join("batch"))],
                &extra,
            );
            assert_quiet(&format!("batch, {what}"), &out);
            assert_eq!(
                std::fs::read_dir(dir.join("batch")).unwrap().count(),
                12,
                "{what}"
            );
            let refs = dir.join(format!("refs-{backend}"));
            let check = [
                os("check"),
                os(&scenes),
                os("--refs"),
                os(&refs),
                os("--out"),
            ];
            let out = bare(
                &[&check[..], &[os(&dir.join("bless")), os("--bless")]].concat(),
                &extra,
            );
            assert_quiet(&format!("check --bless, {what}"), &out);
            let _ = std::fs::remove_dir_all(dir.join("check"));
            let out = bare(&[&check[..], &[os(&dir.join("check"))]].concat(), &extra);
            assert_quiet(&format!("check, {what}"), &out);
            assert!(dir.join("check/results.json").is_file(), "{what}");
        }
    }
}

#[test]
fn an_unknown_backend_name_is_bad_input_that_names_it() {
    let dir = temp_dir("backend-name");
    let png = dir.join("x.png");
    let out = bare(
        &[os("render"), os("-o"), os(&png)],
        &[("WGPU_BACKEND", os("vulkan,opngl"))],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("WGPU_BACKEND")
            && stderr.contains("`opngl`")
            && stderr.contains("vulkan, gl"),
        "{stderr}"
    );
    assert!(!png.exists());
}
