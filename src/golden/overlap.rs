//! A folder run on every core: [`check_overlapped`] draws scenes on one or more lanes (threads
//! with renderers of their own) while another thread checks each finished image (reads and
//! decodes its reference, compares, writes artefacts). `shade check` and
//! [`check_folder`](super::check_folder) both run their cases through it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Mutex, PoisonError};
use std::time::Instant;

use image::RgbaImage;

use super::results::Case;

/// What drawing one scene of a folder run gave.
#[non_exhaustive]
#[derive(Debug)]
pub enum Drawn {
    /// The image, for the checking thread.
    Image(RgbaImage),
    /// A case decided without an image (e.g. skipped by its rules).
    Case(Box<Case>),
}

/// Images drawn and not yet checked, at most: the drawing threads wait beyond this, so a run
/// holds at most this many images besides those being drawn and the one being checked.
pub const QUEUED_IMAGES: usize = 2;

/// Draws `scenes` (name and scene file) on one thread per lane, each lane taking the next scene
/// not yet taken and drawing it with `draw` and its own state (e.g. its renderers, so each lane
/// builds its own pipelines and the lanes never wait for each other's), and checks each image
/// with `check` on one more thread while the lanes draw on. With one lane, the scenes are drawn
/// on the caller's thread, in order.
///
/// Returns the cases in the order of `scenes`, whichever lane drew them, each with its `scene`
/// (the file) and `seconds` (from the start of its drawing to the end of its check) filled in,
/// and the lanes' states.
///
/// # Errors
/// The error of the first scene (in the order of `scenes`) whose drawing or check failed, as a
/// run on one thread would return it: scenes after it are not started, scenes before it finish.
///
/// # Panics
/// When `lanes` is empty; a panic of `draw` or `check` stops every thread at its next scene
/// and is raised again here.
pub fn check_overlapped<E: Send, L: Send>(
    scenes: &[(String, PathBuf)],
    mut lanes: Vec<L>,
    draw: impl Fn(&mut L, &str, &Path) -> Result<Drawn, E> + Sync,
    check: impl Fn(&str, &RgbaImage) -> Result<Case, E> + Sync,
) -> Result<(Vec<Case>, Vec<L>), E> {
    assert!(!lanes.is_empty(), "check_overlapped needs a lane");
    let next = AtomicUsize::new(0);
    // The index of the first scene that failed (usize::MAX: none): no later scene is started
    // or checked.
    let stop_at = AtomicUsize::new(usize::MAX);
    let first_error: Mutex<Option<(usize, E)>> = Mutex::new(None);
    let fail = |i: usize, e: E| {
        stop_at.fetch_min(i, Ordering::Relaxed);
        let mut first = first_error.lock().unwrap_or_else(PoisonError::into_inner);
        if first.as_ref().is_none_or(|(at, _)| i < *at) {
            *first = Some((i, e));
        }
    };
    let (draw, check, fail) = (&draw, &check, &fail);
    let (next, stop_at) = (&next, &stop_at);
    let cases = std::thread::scope(|s| {
        let (send, receive) = mpsc::sync_channel::<(usize, Drawn, Instant)>(QUEUED_IMAGES);
        let checker = s.spawn(move || {
            let _stop = StopOnPanic(stop_at);
            let mut cases: Vec<Option<Case>> = (0..scenes.len()).map(|_| None).collect();
            for (i, drawn, start) in receive {
                if i > stop_at.load(Ordering::Relaxed) {
                    continue;
                }
                let (name, path) = &scenes[i];
                let case = match drawn {
                    Drawn::Image(image) => check(name, &image),
                    Drawn::Case(case) => Ok(*case),
                };
                match case {
                    Ok(mut case) => {
                        case.scene = path.display().to_string();
                        case.seconds = start.elapsed().as_secs_f64();
                        cases[i] = Some(case);
                    }
                    Err(e) => fail(i, e),
                }
            }
            cases
        });
        let lane_loop = move |lane: &mut L, send: mpsc::SyncSender<(usize, Drawn, Instant)>| {
            let _stop = StopOnPanic(stop_at);
            loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some((name, path)) = scenes.get(i) else {
                    break;
                };
                if i > stop_at.load(Ordering::Relaxed) {
                    break;
                }
                let start = Instant::now();
                match draw(lane, name, path) {
                    // A closed channel means the checking thread is gone (it panicked).
                    Ok(drawn) => {
                        if send.send((i, drawn, start)).is_err() {
                            break;
                        }
                    }
                    Err(e) => {
                        fail(i, e);
                        break;
                    }
                }
            }
        };
        let (first, others) = lanes.split_first_mut().expect("a lane");
        let helpers: Vec<_> = others
            .iter_mut()
            .map(|lane| {
                let send = send.clone();
                s.spawn(move || lane_loop(lane, send))
            })
            .collect();
        lane_loop(first, send);
        for helper in helpers {
            if let Err(panic) = helper.join() {
                std::panic::resume_unwind(panic);
            }
        }
        match checker.join() {
            Ok(cases) => cases,
            Err(panic) => std::panic::resume_unwind(panic),
        }
    });
    if let Some((_, e)) = first_error
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner)
    {
        return Err(e);
    }
    let cases = cases
        .into_iter()
        .map(|c| c.expect("every scene is checked when nothing failed"))
        .collect();
    Ok((cases, lanes))
}

/// Stops every thread of a run at its next scene when the thread holding it unwinds.
struct StopOnPanic<'a>(&'a AtomicUsize);

impl Drop for StopOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.store(0, Ordering::Relaxed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::golden::results::Status;

    fn scenes(n: usize) -> Vec<(String, PathBuf)> {
        (0..n)
            .map(|i| (format!("s{i}"), PathBuf::from(format!("s{i}.toml"))))
            .collect()
    }

    fn case(name: &str) -> Case {
        Case::new(name)
    }

    #[test]
    fn cases_come_back_in_order_with_their_scene() {
        let scenes = scenes(9);
        for lanes in [1, 2, 3] {
            let (cases, lanes) = check_overlapped(
                &scenes,
                vec![0usize; lanes],
                |drawn: &mut usize, name, _| -> Result<Drawn, String> {
                    *drawn += 1;
                    std::thread::sleep(std::time::Duration::from_millis(2));
                    Ok(if name == "s3" {
                        let mut c = case(name);
                        c.status = Status::Skipped;
                        Drawn::Case(Box::new(c))
                    } else {
                        Drawn::Image(RgbaImage::new(1, 1))
                    })
                },
                |name, _| Ok(case(name)),
            )
            .unwrap();
            let names: Vec<_> = cases.iter().map(|c| c.name.as_str()).collect();
            assert_eq!(
                names,
                ["s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8"]
            );
            assert_eq!(cases[3].status, Status::Skipped);
            assert!(cases
                .iter()
                .all(|c| c.scene.ends_with(".toml") && c.seconds > 0.0));
            assert_eq!(lanes.iter().sum::<usize>(), 9, "every scene drawn once");
            if lanes.len() > 1 {
                assert!(lanes.iter().all(|n| *n > 0), "every lane drew: {lanes:?}");
            }
        }
    }

    #[test]
    fn the_first_error_of_either_side_stops_the_run() {
        let scenes = scenes(50);
        for lanes in [1, 2] {
            let drawn = std::sync::atomic::AtomicUsize::new(0);
            let err = check_overlapped(
                &scenes,
                vec![(); lanes],
                |_, _, _| {
                    drawn.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    Ok(Drawn::Image(RgbaImage::new(1, 1)))
                },
                |name, _| {
                    if name == "s2" {
                        Err(format!("{name} failed"))
                    } else {
                        Ok(case(name))
                    }
                },
            )
            .unwrap_err();
            assert_eq!(err, "s2 failed");
            // One lane stops soon after: at most the queue and one more in its hands. (With
            // several, a lane slow to queue s2 lets the others draw on until it does.)
            let n = drawn.load(std::sync::atomic::Ordering::Relaxed);
            if lanes == 1 {
                assert!(n <= 3 + QUEUED_IMAGES + 1, "{n} scenes drawn");
            }
            let err = check_overlapped(
                &scenes,
                vec![(); lanes],
                |_, name, _| {
                    if name == "s4" {
                        Err("draw s4".to_owned())
                    } else {
                        Ok(Drawn::Image(RgbaImage::new(1, 1)))
                    }
                },
                |name, _| Ok(case(name)),
            )
            .unwrap_err();
            assert_eq!(err, "draw s4");
        }
    }

    #[test]
    fn the_error_of_the_first_failing_scene_wins_and_a_panic_stops_every_lane() {
        let scenes = scenes(40);
        for lanes in [1, 2, 3] {
            // The draw of s6 fails at once, the check of s3 only after a while: s3 is returned,
            // as one thread drawing and checking in order would.
            let err = check_overlapped(
                &scenes,
                vec![(); lanes],
                |_, name, _| match name {
                    "s6" => Err("draw s6".to_owned()),
                    _ => Ok(Drawn::Image(RgbaImage::new(1, 1))),
                },
                |name, _| {
                    std::thread::sleep(std::time::Duration::from_millis(3));
                    match name {
                        "s3" => Err("check s3".to_owned()),
                        _ => Ok(case(name)),
                    }
                },
            )
            .unwrap_err();
            assert_eq!(err, "check s3", "{lanes} lanes");
            let drawn = std::sync::atomic::AtomicUsize::new(0);
            let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                check_overlapped(
                    &scenes,
                    vec![(); lanes],
                    |_, name, _| -> Result<Drawn, String> {
                        drawn.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        std::thread::sleep(std::time::Duration::from_millis(1));
                        assert_ne!(name, "s5", "a planted panic");
                        Ok(Drawn::Image(RgbaImage::new(1, 1)))
                    },
                    |name, _| Ok(case(name)),
                )
            }));
            assert!(run.is_err(), "the panic is raised again");
            let n = drawn.load(std::sync::atomic::Ordering::Relaxed);
            assert!(n <= 6 + lanes, "{n} scenes drawn after a panic at s5");
        }
    }
}
