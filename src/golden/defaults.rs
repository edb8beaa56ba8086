//! What a [`Checker`](super::Checker) assumes when it is not told: where artefacts go, how to
//! say "bless it".

use std::path::{Path, PathBuf};

use super::bless::BLESS_ENV;

/// The folder golden artefacts go to when no output folder is given: `shade-golden` under
/// `CARGO_TARGET_TMPDIR` when it is set, else under the `tmp` folder of the target directory the
/// running executable was built in (a test binary lives in `<target>/<profile>/deps/`; the
/// target directory is the nearest one holding cargo's `CACHEDIR.TAG`), else under
/// `$CARGO_TARGET_DIR/tmp`, else `target/tmp/shade-golden`.
///
/// ```
/// let dir = shade::golden::default_output_dir();
/// assert!(dir.ends_with("shade-golden"));
/// ```
#[must_use]
pub fn default_output_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("CARGO_TARGET_TMPDIR") {
        return PathBuf::from(dir).join("shade-golden");
    }
    let target = std::env::current_exe()
        .ok()
        .and_then(|exe| target_dir_of(&exe))
        .or_else(|| std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("target"));
    target.join("tmp").join("shade-golden")
}

/// The cargo target directory `exe` was built in: its nearest ancestor holding `CACHEDIR.TAG`.
fn target_dir_of(exe: &Path) -> Option<PathBuf> {
    exe.ancestors()
        .skip(1)
        .find(|dir| dir.join("CACHEDIR.TAG").is_file())
        .map(Path::to_path_buf)
}

/// How to bless `name`: the user's own test command again, as far as it can be told from the
/// running test binary (`--release` or `--profile`, and `--test NAME` for an integration test),
/// with `SHADE_BLESS=name`.
pub(crate) fn bless_hint(name: &str) -> String {
    let again = format!("rerun the same command with {BLESS_ENV}={name}");
    match std::env::current_exe()
        .ok()
        .and_then(|exe| cargo_test_command(&exe))
    {
        Some(command) => format!("{again}: `{BLESS_ENV}={name} {command}`"),
        None => again,
    }
}

/// How to act on the failure of `name` whose actual image is in `run_dir`: locally, bless it
/// (`SHADE_BLESS=name …`) or accept this run's image (`shade check --accept`); under CI, where
/// blessing is refused, download the run's folder and accept it where the references live.
/// `missing`: the reference does not exist yet.
pub(crate) fn fix_hint(name: &str, run_dir: &Path, ci: bool, missing: bool) -> String {
    if ci {
        format!(
            "download this run's folder {} (upload it as a CI artefact) and accept its image \
             where the references live: `shade check --accept <downloaded folder> {name}`",
            run_dir.display()
        )
    } else {
        let bless = if missing {
            format!(
                "{} ({BLESS_ENV}=1 blesses every image, {BLESS_ENV}=missing only the missing ones)",
                bless_hint(name)
            )
        } else {
            bless_hint(name)
        };
        format!(
            "{bless}; or accept this run's image: `shade check --accept {} {name}`",
            run_dir.display()
        )
    }
}

/// `cargo test [--release | --profile P] [--test T]` for a test binary at `exe`
/// (`<target>/<profile dir>/deps/<T>-<hash>`), or `None` if `exe` is not one.
fn cargo_test_command(exe: &Path) -> Option<String> {
    let deps = exe.parent()?;
    if deps.file_name()? != "deps" {
        return None;
    }
    let profile_dir = deps.parent()?;
    target_dir_of(exe)?;
    let mut command = String::from("cargo test");
    match profile_dir.file_name()?.to_str()? {
        "debug" => {}
        "release" => command.push_str(" --release"),
        other => command.push_str(&format!(" --profile {other}")),
    }
    let stem = exe.file_stem()?.to_str()?;
    let target = stem.rsplit_once('-').map_or(stem, |(t, _)| t);
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from)?;
    if manifest
        .join("tests")
        .join(format!("{target}.rs"))
        .is_file()
        || manifest
            .join("tests")
            .join(target)
            .join("main.rs")
            .is_file()
    {
        command.push_str(&format!(" --test {target}"));
    }
    Some(command)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_commands_follow_the_binary() {
        let root = super::super::test_util::TempDir::new("hint");
        let target = root.0.join("target");
        std::fs::create_dir_all(target.join("release/deps")).unwrap();
        std::fs::create_dir_all(target.join("fast/deps")).unwrap();
        std::fs::write(target.join("CACHEDIR.TAG"), "").unwrap();
        let release = target.join("release/deps/golden-0123abcd");
        assert_eq!(target_dir_of(&release), Some(target.clone()));
        let command = cargo_test_command(&release).unwrap();
        assert!(command.starts_with("cargo test --release"), "{command}");
        // This crate's own tests/golden.rs makes it an integration test.
        assert!(command.ends_with(" --test golden"), "{command}");
        let other = cargo_test_command(&target.join("fast/deps/shade-99")).unwrap();
        assert_eq!(other, "cargo test --profile fast");
        assert_eq!(cargo_test_command(&target.join("release/shade")), None);
        assert_eq!(cargo_test_command(Path::new("/usr/bin/shade")), None);
    }

    #[test]
    fn the_hint_names_the_variable() {
        assert!(bless_hint("scene-1").contains("SHADE_BLESS=scene-1"));
    }
}
