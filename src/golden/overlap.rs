//! A folder run on every core: [`check_overlapped`] draws scenes on one or more lanes (threads
//! with renderers of their own) while another thread checks each finished image (reads and
//! decodes its reference, compares, writes artefacts). `shade check` and
//! [`check_folder`](super::check_folder) both run their cases through it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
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
/// The first error of `draw` or `check`; the other threads stop at their next scene.
///
/// # Panics
/// When `lanes` is empty.
pub fn check_overlapped<E: Send, L: Send>(
    scenes: &[(String, PathBuf)],
    mut lanes: Vec<L>,
    draw: impl Fn(&mut L, &str, &Path) -> Result<Drawn, E> + Sync,
    check: impl Fn(&str, &RgbaImage) -> Result<Case, E> + Sync,
) -> Result<(Vec<Case>, Vec<L>), E> {
    assert!(!lanes.is_empty(), "check_overlapped needs a lane");
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let first_error: Mutex<Option<E>> = Mutex::new(None);
    let fail = |e: E| {
        stop.store(true, Ordering::Relaxed);
        let mut first = first_error.lock().unwrap_or_else(PoisonError::into_inner);
        first.get_or_insert(e);
    };
    let (draw, check, fail) = (&draw, &check, &fail);
    let (next, stop) = (&next, &stop);
    let cases = std::thread::scope(|s| {
        let (send, receive) = mpsc::sync_channel::<(usize, Drawn, Instant)>(QUEUED_IMAGES);
        let checker = s.spawn(move || {
            let mut cases: Vec<Option<Case>> = (0..scenes.len()).map(|_| None).collect();
            for (i, drawn, start) in receive {
                if stop.load(Ordering::Relaxed) {
                    break;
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
                    Err(e) => {
                        fail(e);
                        break;
                    }
                }
            }
            cases
        });
        let lane_loop = move |lane: &mut L, send: mpsc::SyncSender<(usize, Drawn, Instant)>| {
            while !stop.load(Ordering::Relaxed) {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some((name, path)) = scenes.get(i) else {
                    break;
                };
                let start = Instant::now();
                match draw(lane, name, path) {
                    // A closed channel means the checking thread stopped on an error.
                    Ok(drawn) => {
                        if send.send((i, drawn, start)).is_err() {
                            break;
                        }
                    }
                    Err(e) => {
                        fail(e);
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
    if let Some(e) = first_error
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
            // The lanes stop soon after: at most the queue and one in each lane's hands.
            let n = drawn.load(std::sync::atomic::Ordering::Relaxed);
            assert!(n <= 3 + QUEUED_IMAGES + lanes, "{n} scenes drawn");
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
}
