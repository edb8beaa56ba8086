//! Scaling: warm frame time (and its floor) against pixel count, triangle count and light count,
//! with the exponent of the fitted power law `t = a·x^b`.

use anyhow::Result;
use serde::Serialize;
use shade::{HeadlessGpu, Scene};

use super::measure;
use super::summary::{power_fit, r_squared};
use shade::report::least_squares;

/// One point of a sweep.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    /// The swept quantity (pixels, triangles or lights).
    pub x: f64,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Triangles drawn.
    pub triangles: u64,
    /// Median warm frame, ms.
    pub warm_ms: f64,
    /// Median floor frame, ms.
    pub floor_ms: f64,
    /// Median GPU time of the pass, ms.
    pub gpu_ms: Option<f64>,
}

/// One sweep with its fits.
#[derive(Debug, Clone, Serialize)]
pub struct Sweep {
    /// `pixels`, `triangles` or `lights`.
    pub sweep: &'static str,
    /// The points, in increasing x.
    pub points: Vec<Point>,
    /// Fitted exponent `b` of `warm_ms = a·x^b` over every point.
    pub exponent: Option<f64>,
    /// The same fit over the upper half of the points, where fixed costs weigh least.
    pub exponent_upper: Option<f64>,
    /// Fitted exponent of the floor.
    pub floor_exponent: Option<f64>,
    /// Slope of the straight-line fit of `warm_ms` against x, ms per unit of x.
    pub ms_per_unit: Option<f64>,
    /// Its intercept: the fixed cost, ms.
    pub fixed_ms: Option<f64>,
    /// How well that line fits (1: every point on it): "linear in x" with a fixed cost.
    pub linear_r2: Option<f64>,
}

/// The swept scene: the benchmark sphere (sphere-720p) at `width`×`height` with `segments`
/// around and `lights` point lights on a ring (their intensities sum to 1).
pub fn scene(width: u32, height: u32, segments: u32, lights: usize) -> Scene {
    let mut text = format!(
        "[image]\nwidth = {width}\nheight = {height}\n\
         [camera]\neye = [0, 0, 4]\ntarget = [0, 0, 0]\nfov_y_deg = 45\n\
         [shading]\nmode = \"phong\"\nspecular = \"phong\"\n\
         [ambient]\nintensity = 0.1\n\
         [material.m]\nka = [0.8, 0.3, 0.2]\nkd = [0.8, 0.3, 0.2]\nks = 0.5\nn = 32\n\
         [[object]]\nmesh = \"sphere\"\nsegments = {segments}\nmaterial = \"m\"\n"
    );
    for i in 0..lights {
        let a = i as f64 / lights as f64 * std::f64::consts::TAU;
        let (x, y) = (2.0 + 3.0 * a.cos(), 3.0 + 3.0 * a.sin());
        text.push_str(&format!(
            "[[light]]\nkind = \"point\"\nposition = [{x}, {y}, 4]\nintensity = {}\n",
            1.0 / lights as f64
        ));
    }
    shade::scene::parse_scene(&text, std::path::Path::new("scaling.toml"))
        .expect("the sweep scene is valid")
}

/// What to sweep: (name, x values, scene of x).
type Spec = (&'static str, Vec<f64>, Box<dyn Fn(f64) -> Scene>);

fn specs(quick: bool) -> Vec<Spec> {
    let sizes: Vec<(u32, u32)> = if quick {
        vec![(256, 256), (512, 512), (1024, 1024)]
    } else {
        vec![
            (256, 256),
            (512, 512),
            (1024, 1024),
            (1920, 1080),
            (2560, 1440),
            (3840, 2160),
        ]
    };
    let segments: Vec<u32> = if quick {
        vec![32, 64, 128]
    } else {
        vec![32, 64, 128, 256, 512, 1024, 2048]
    };
    let lights: Vec<usize> = if quick {
        vec![1, 4, 16]
    } else {
        vec![1, 2, 4, 8, 16, 64, 256]
    };
    let pixel_of = sizes.clone();
    vec![
        (
            "pixels",
            sizes.iter().map(|(w, h)| f64::from(w * h)).collect(),
            Box::new(move |x| {
                let (w, h) = pixel_of
                    .iter()
                    .copied()
                    .find(|(w, h)| f64::from(w * h) == x)
                    .unwrap_or((1280, 720));
                scene(w, h, 64, 1)
            }),
        ),
        (
            "triangles",
            // A UV sphere of s segments has s·(s/2)·2 − 2s = s² − 2s triangles.
            segments.iter().map(|&s| f64::from(s * s - 2 * s)).collect(),
            Box::new(|x| {
                let s = (1.0 + (1.0 + x).sqrt()).round() as u32;
                scene(1280, 720, s, 1)
            }),
        ),
        (
            "lights",
            lights.iter().map(|&n| n as f64).collect(),
            Box::new(|x| scene(1280, 720, 64, x as usize)),
        ),
    ]
}

/// Runs the three sweeps with `frames` warm frames per point.
pub fn run(
    gpu: &HeadlessGpu,
    frames: usize,
    quick: bool,
    progress: &dyn Fn(&str),
) -> Result<Vec<Sweep>> {
    let mut sweeps = Vec::new();
    for (name, xs, make) in specs(quick) {
        let mut points = Vec::new();
        for x in xs {
            let scene = make(x);
            progress(&format!("{name} = {x}"));
            let w = measure::warm(gpu, &scene, frames)?;
            points.push(Point {
                x,
                width: scene.image.width,
                height: scene.image.height,
                triangles: w.triangles,
                warm_ms: w.warm.median,
                floor_ms: w.floor.median,
                gpu_ms: w.gpu.map(|g| g.median),
            });
        }
        sweeps.push(fit(name, points));
    }
    Ok(sweeps)
}

fn fit(sweep: &'static str, points: Vec<Point>) -> Sweep {
    let warm: Vec<(f64, f64)> = points.iter().map(|p| (p.x, p.warm_ms)).collect();
    let floor: Vec<(f64, f64)> = points.iter().map(|p| (p.x, p.floor_ms)).collect();
    let upper = &warm[warm.len() / 2..];
    let line = least_squares(&warm);
    Sweep {
        sweep,
        exponent: power_fit(&warm).map(|f| f.1),
        exponent_upper: power_fit(upper).map(|f| f.1),
        floor_exponent: power_fit(&floor).map(|f| f.1),
        ms_per_unit: line.map(|l| l.0),
        fixed_ms: line.map(|l| l.1),
        linear_r2: line.map(|l| r_squared(&warm, l)),
        points,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_scenes_have_what_they_say() {
        for (name, xs, make) in specs(false) {
            for x in xs {
                let s = make(x);
                match name {
                    "pixels" => assert_eq!(f64::from(s.image.width * s.image.height), x),
                    "lights" => assert_eq!(s.lights.len() as f64, x),
                    _ => {
                        let shade::scene::MeshSource::Builtin { segments, .. } = s.objects[0].mesh
                        else {
                            panic!("a built-in sphere");
                        };
                        assert_eq!(f64::from(segments * segments - 2 * segments), x);
                    }
                }
            }
        }
    }
}
