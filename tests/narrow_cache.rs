//! A test binary's own device at llvmpipe's narrow SIMD width (`LP_NATIVE_VECTOR_WIDTH=128`)
//! keeps clear of Mesa's shader cache warmed at the default width.
//!
//! Mesa 22.3 keys that cache without llvmpipe's width (`src/gpu/environment.rs`). The `shade`
//! binary gives each width a folder of its own, but the test binaries are processes of their
//! own and created their devices in whatever folder they inherited: at width 128 after a suite
//! run at the default width, `shadows`, `shadow_stability`, `shadow_mutations`, `models`,
//! `golden_models`, `verify` and others aborted inside the driver (`malloc(): invalid next size`;
//! Electric Fence faults on a 256-bit store, `vextractf128 $1, %ymm6`, into a vertex buffer
//! sized for 4 lanes). With a fresh folder, or the cache disabled, none did.
//! `tests/common`'s device now takes the width's folder first. This file runs its own binary
//! as the child: once at the default width, warming a cache folder, then three times at 128
//! against it; each must exit 0, and the narrow runs must have kept a folder of their own.

mod common;
#[path = "shadows/probe.rs"]
mod probe;

use std::path::Path;
use std::process::{Command, Output};

use glam::DVec3;
use shade::scene::{MeshSource, Object, ShadingMode};

const CHILD: &str = "child_renders_a_shadowed_box_through_the_test_device";

/// What the child draws: the shadow probe with a box for the sphere, a shadowed directional
/// light, Phong (at width 128 this aborted in 3 runs of 3 against a cache warmed at 256).
#[test]
#[ignore = "the child of the test below, which runs it in processes of their own"]
fn child_renders_a_shadowed_box_through_the_test_device() {
    let mut scene = probe::shadow_scene(vec![probe::directional()], ShadingMode::Phong);
    scene.objects[1] = Object::new(MeshSource::cube())
        .scale(0.6)
        .translate(DVec3::new(0.0, 0.6, 0.0));
    let image = common::render(&scene);
    assert!(image.pixels().any(|p| p.0[..3] != [0, 0, 0]), "all black");
}

/// This binary's child test, with Mesa's cache in `cache` (never disabled), at width 128 when
/// `narrow`, else at the machine's own width.
fn child(cache: &Path, narrow: bool) -> Output {
    let mut command = Command::new(std::env::current_exe().unwrap());
    command
        .args([CHILD, "--exact", "--ignored", "--nocapture"])
        .env("MESA_SHADER_CACHE_DIR", cache)
        .env_remove("MESA_SHADER_CACHE_DISABLE");
    if narrow {
        command.env("LP_NATIVE_VECTOR_WIDTH", "128");
    } else {
        command.env_remove("LP_NATIVE_VECTOR_WIDTH");
    }
    command.output().unwrap()
}

/// What a run printed last, for the message.
fn tail(out: &Output) -> String {
    let text = String::from_utf8_lossy(&out.stderr) + String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(4)..].join(" | ")
}

#[test]
fn the_test_device_at_width_128_keeps_clear_of_a_cache_warmed_at_the_default_width() {
    let dir = common::temp_dir("narrow-cache");
    let cache = dir.join("cache");
    let wide = child(&cache, false);
    assert!(
        wide.status.success(),
        "default width: {}: {}",
        wide.status,
        tail(&wide)
    );
    if !String::from_utf8_lossy(&wide.stderr).contains("llvmpipe") {
        eprintln!("not llvmpipe: its width does not apply ({})", tail(&wide));
        return;
    }
    for pass in 0..3 {
        let narrow = child(&cache, true);
        assert!(
            narrow.status.success(),
            "width 128, pass {pass}: {}: {}",
            narrow.status,
            tail(&narrow)
        );
    }
    let own = cache.join("llvmpipe-width-128");
    assert!(
        std::fs::read_dir(&own).is_ok_and(|mut d| d.next().is_some()),
        "no cache of width 128's own at {}",
        own.display()
    );
}
