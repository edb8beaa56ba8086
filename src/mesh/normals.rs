//! Face and vertex normals, computed in f64.
//!
//! Face normals use Newell's method, so they are right for any planar polygon and a best fit
//! for slightly non-planar ones. A polygon is *degenerate* (no normal) when its Newell vector
//! is tiny relative to its size — twice its area below `1e-6` × the sum of its squared edge
//! lengths: zero-area, collinear or repeated vertices — or when a vertex is non-finite or
//! out of range. A *sliver* (the same ratio below `1e-4`, e.g. a needle-thin triangle whose
//! normal direction is unreliable) has a normal but is left out of vertex-normal averaging.

/// How vertex normals are averaged from the adjacent face normals.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum NormalWeighting {
    /// Plain mean of the unit face normals, as the classic model defines.
    #[default]
    Average,
    /// Each face weighted by its area.
    Area,
    /// Each face weighted by its interior angle at the vertex.
    Angle,
}

impl NormalWeighting {
    /// All weightings.
    pub const ALL: [NormalWeighting; 3] = [
        NormalWeighting::Average,
        NormalWeighting::Area,
        NormalWeighting::Angle,
    ];

    /// The name used in scene files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            NormalWeighting::Average => "average",
            NormalWeighting::Area => "area",
            NormalWeighting::Angle => "angle",
        }
    }
}

use std::f64::consts::TAU;

use glam::{DVec3, Vec3};

use super::Mesh;

/// Below this `|Newell vector| / Σ edge²` a polygon has no normal.
const DEGENERATE_RATIO: f64 = 1e-6;
/// Below this `|Newell vector| / Σ edge²` a polygon is left out of vertex-normal averaging.
const SLIVER_RATIO: f64 = 1e-4;
/// A weighted normal sum shorter than this fraction of the total weight counts as zero.
const CANCELLED_RATIO: f64 = 1e-6;

/// Position `index`, in f64, if it exists and is finite.
fn vertex(positions: &[Vec3], index: u32) -> Option<DVec3> {
    let p = positions.get(index as usize)?.as_dvec3();
    p.is_finite().then_some(p)
}

/// The Newell vector (twice the vector area) and the sum of squared edge lengths, or `None`
/// when a vertex is out of range or non-finite.
fn newell(positions: &[Vec3], polygon: &[u32]) -> Option<(DVec3, f64)> {
    let origin = vertex(positions, *polygon.first()?)?;
    let mut sum = DVec3::ZERO;
    let mut edges = 0.0;
    let mut prev = DVec3::ZERO;
    for &index in polygon[1..].iter().chain(&polygon[..1]) {
        let rel = vertex(positions, index)? - origin;
        sum += prev.cross(rel);
        edges += (rel - prev).length_squared();
        prev = rel;
    }
    (sum.is_finite() && edges.is_finite()).then_some((sum, edges))
}

/// A usable face: its unit normal, area and whether it is a sliver.
struct Face {
    normal: DVec3,
    area: f64,
    sliver: bool,
}

fn face(positions: &[Vec3], polygon: &[u32]) -> Option<Face> {
    let (sum, edges) = newell(positions, polygon)?;
    let length = sum.length();
    if edges <= 0.0 || length <= DEGENERATE_RATIO * edges {
        return None;
    }
    Some(Face {
        normal: sum / length,
        area: 0.5 * length,
        sliver: length <= SLIVER_RATIO * edges,
    })
}

/// The unit normal of a polygon (counter-clockwise winding gives the front side) by Newell's
/// method, or `None` when the polygon is degenerate (see the module docs).
#[must_use]
pub fn face_normal(positions: &[Vec3], polygon: &[u32]) -> Option<DVec3> {
    face(positions, polygon).map(|f| f.normal)
}

/// The area of a polygon: half the length of its Newell vector (exact for planar polygons);
/// 0 when a vertex is out of range or non-finite.
#[must_use]
pub fn face_area(positions: &[Vec3], polygon: &[u32]) -> f64 {
    newell(positions, polygon).map_or(0.0, |(sum, _)| 0.5 * sum.length())
}

/// The mean of a polygon's vertices. Out-of-range and non-finite vertices are skipped; the
/// result is the origin when none is left.
#[must_use]
pub fn polygon_centroid(positions: &[Vec3], polygon: &[u32]) -> DVec3 {
    let (sum, count) = polygon
        .iter()
        .filter_map(|&i| vertex(positions, i))
        .fold((DVec3::ZERO, 0u32), |(s, c), p| (s + p, c + 1));
    if count == 0 {
        DVec3::ZERO
    } else {
        sum / f64::from(count)
    }
}

/// The interior angle of a polygon at `corner` (a position in `polygon`, not a vertex index),
/// in radians: in 0..π at convex corners, above π at reflex corners of a non-convex polygon
/// (judged against the polygon's normal). 0 when an edge at the corner has zero length, a
/// vertex is out of range or non-finite, or `corner >= polygon.len()`.
#[must_use]
pub fn corner_angle(positions: &[Vec3], polygon: &[u32], corner: usize) -> f64 {
    corner_angle_with(positions, polygon, corner, face_normal(positions, polygon))
}

fn corner_angle_with(
    positions: &[Vec3],
    polygon: &[u32],
    corner: usize,
    normal: Option<DVec3>,
) -> f64 {
    let len = polygon.len();
    if len < 3 || corner >= len {
        return 0.0;
    }
    let at = |k: usize| vertex(positions, polygon[k % len]);
    let (Some(prev), Some(here), Some(next)) = (at(corner + len - 1), at(corner), at(corner + 1))
    else {
        return 0.0;
    };
    let (to_next, to_prev) = (next - here, prev - here);
    if to_next == DVec3::ZERO || to_prev == DVec3::ZERO {
        return 0.0;
    }
    let cross = to_next.cross(to_prev);
    let angle = cross.length().atan2(to_next.dot(to_prev));
    match normal {
        Some(n) if cross.dot(n) < 0.0 => TAU - angle,
        _ => angle,
    }
}

/// Per-vertex normals averaged from the unit normals of the adjacent polygons, then
/// normalised: a plain mean ([`NormalWeighting::Average`], as the classic model defines),
/// weighted by polygon area ([`NormalWeighting::Area`]) or by the polygon's interior angle at
/// the vertex ([`NormalWeighting::Angle`]).
///
/// Degenerate and sliver polygons are ignored (see the module docs), as are polygons with an
/// out-of-range or non-finite vertex. A vertex whose weighted sum (nearly) cancels, or with
/// no usable polygon, gets the normal of its first non-degenerate adjacent polygon, or
/// `(0, 0, 0)` when it has none (the renderer treats a zero normal as "use the geometric
/// normal"). The result has one entry per position and is never NaN. Supplied normals
/// (`mesh.normals`) are not looked at; see [`Mesh::smooth_normals`].
#[must_use]
pub fn vertex_normals(mesh: &Mesh, weighting: NormalWeighting) -> Vec<Vec3> {
    let positions = &mesh.positions;
    let count = positions.len();
    let mut sums = vec![DVec3::ZERO; count];
    let mut weights = vec![0.0_f64; count];
    let mut fallback: Vec<Option<DVec3>> = vec![None; count];
    for polygon in mesh.polygons() {
        // `face` succeeding means every index is in range.
        let Some(face) = face(positions, polygon) else {
            continue;
        };
        for (corner, &index) in polygon.iter().enumerate() {
            let v = index as usize;
            fallback[v].get_or_insert(face.normal);
            if face.sliver {
                continue;
            }
            // A vertex repeated within a polygon counts that polygon once (Angle sums its
            // corners instead).
            let first_time = !polygon[..corner].contains(&index);
            let weight = match weighting {
                NormalWeighting::Average if first_time => 1.0,
                NormalWeighting::Area if first_time => face.area,
                NormalWeighting::Angle => {
                    corner_angle_with(positions, polygon, corner, Some(face.normal))
                }
                _ => 0.0,
            };
            sums[v] += face.normal * weight;
            weights[v] += weight;
        }
    }
    sums.iter()
        .zip(&weights)
        .zip(&fallback)
        .map(|((&sum, &weight), fallback)| {
            let length = sum.length();
            if weight > 0.0 && length > CANCELLED_RATIO * weight {
                (sum / length).as_vec3()
            } else {
                fallback.map_or(Vec3::ZERO, |n| n.as_vec3())
            }
        })
        .collect()
}

impl Mesh {
    /// The normals for smooth shading: the supplied [`Mesh::normals`] if there are any
    /// (returned as they are; [`Mesh::validate`] checks their count), else
    /// [`vertex_normals`] with the given weighting.
    #[must_use]
    pub fn smooth_normals(&self, weighting: NormalWeighting) -> Vec<Vec3> {
        match &self.normals {
            Some(normals) => normals.clone(),
            None => vertex_normals(self, weighting),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::sphere;

    const ALL: [NormalWeighting; 3] = [
        NormalWeighting::Average,
        NormalWeighting::Area,
        NormalWeighting::Angle,
    ];

    fn angle(a: Vec3, b: DVec3) -> f64 {
        a.as_dvec3().angle_between(b)
    }

    #[test]
    fn the_degenerate_threshold_is_relative_to_the_edges() {
        // |Newell| / Σ edge² for a triangle of base 1 and height h is h / 1.5 (to first order):
        // a normal above 1e-6, none below.
        let tri = |h: f32| vec![Vec3::ZERO, Vec3::X, Vec3::new(0.5, h, 0.0)];
        assert!(face_normal(&tri(3e-6), &[0, 1, 2]).is_some());
        assert!(face_normal(&tri(1e-6), &[0, 1, 2]).is_none());
        // Scaled up, the same shape keeps its verdict.
        let big = |h: f32| vec![Vec3::ZERO, Vec3::X * 1e3, Vec3::new(500.0, h * 1e3, 0.0)];
        assert!(face_normal(&big(3e-6), &[0, 1, 2]).is_some());
        assert!(face_normal(&big(1e-6), &[0, 1, 2]).is_none());
    }

    #[test]
    fn a_repeated_vertex_counts_its_polygon_once() {
        // Vertex 0 appears twice in the +z polygon and once in the +x triangle: the mean of
        // the two faces, not 2:1.
        let p = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y,
            Vec3::Z,
        ];
        let mesh = Mesh::new(p, [vec![0u32, 1, 2, 0, 3], vec![0, 3, 4]]);
        let n = vertex_normals(&mesh, NormalWeighting::Average)[0];
        let want = Vec3::new(1.0, 0.0, 1.0).normalize();
        assert!((n - want).length() < 1e-6, "{n}");
        let area = |poly: &[u32]| face_area(&mesh.positions, poly) as f32;
        let (a, b) = (area(&[0, 1, 2, 0, 3]), area(&[0, 3, 4]));
        let n = vertex_normals(&mesh, NormalWeighting::Area)[0];
        let want = Vec3::new(b, 0.0, a).normalize();
        assert!((n - want).length() < 1e-6, "{n} vs {want}");
    }

    #[test]
    fn a_nearly_cancelled_sum_falls_back_relative_to_the_weight() {
        // Two faces at vertex 0 whose normals cancel to 1e-6 of a unit; the threshold is 1e-6
        // of the total weight (2), so the first face's normal is used.
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 0.0, 1e-6)];
        let mesh = Mesh::new(p, [[0u32, 1, 2], [0, 2, 3]]);
        let n = vertex_normals(&mesh, NormalWeighting::Average)[0];
        assert_eq!(n, Vec3::Z);
    }

    #[test]
    fn weightings_have_their_scene_file_names() {
        assert_eq!(
            NormalWeighting::ALL.map(NormalWeighting::name),
            ["average", "area", "angle"]
        );
    }

    #[test]
    fn face_normal_area_centroid() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        assert_eq!(face_normal(&p, &[0, 1, 2, 3]), Some(DVec3::Z));
        assert_eq!(face_normal(&p, &[3, 2, 1, 0]), Some(DVec3::NEG_Z));
        assert_eq!(face_normal(&p, &[0, 1, 2]), Some(DVec3::Z));
        assert!((face_area(&p, &[0, 1, 2, 3]) - 1.0).abs() < 1e-12);
        assert!((face_area(&p, &[0, 1, 3]) - 0.5).abs() < 1e-12);
        assert_eq!(
            polygon_centroid(&p, &[0, 1, 2, 3]),
            DVec3::new(0.5, 0.5, 0.0)
        );
        // Translation far away keeps the normal exact.
        let far: Vec<Vec3> = p.iter().map(|&v| v + Vec3::splat(1000.0)).collect();
        assert!(face_normal(&far, &[0, 1, 2, 3])
            .unwrap()
            .abs_diff_eq(DVec3::Z, 1e-9));
    }

    #[test]
    fn face_normal_degenerate_cases() {
        let p = [
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(f32::NAN, 0.0, 0.0),
            Vec3::new(0.1, 0.2, 0.3),
            Vec3::new(0.2, 0.4, 0.6),
            Vec3::new(0.5, 1e-8, 0.0),
        ];
        let cases: [(&[u32], &str); 8] = [
            (&[0, 1, 2], "collinear"),
            (&[0, 4, 5], "collinear after f32 rounding"),
            (&[0, 1, 6], "nearly collinear"),
            (&[1, 1, 1], "repeated"),
            (&[0, 1, 1], "repeated"),
            (&[0, 1, 3], "non-finite"),
            (&[0, 1, 99], "out of range"),
            (&[0, 1], "too short"),
        ];
        for (polygon, why) in cases {
            assert_eq!(face_normal(&p, polygon), None, "{why}");
        }
        assert_eq!(face_area(&p, &[0, 1, 3]), 0.0);
        assert_eq!(face_area(&p, &[0, 1, 99]), 0.0);
    }

    #[test]
    fn corner_angles() {
        let sq = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        for c in 0..4 {
            assert!((corner_angle(&sq, &[0, 1, 2, 3], c) - TAU / 4.0).abs() < 1e-12);
        }
        assert!((corner_angle(&sq, &[0, 1, 3], 1) - TAU / 8.0).abs() < 1e-12);
        assert_eq!(corner_angle(&sq, &[0, 1, 2, 3], 4), 0.0);
        assert_eq!(corner_angle(&sq, &[0, 0, 2, 3], 1), 0.0);
        // L-shaped hexagon (CCW): interior angles sum to 4π, one reflex corner of 3π/2.
        let xy = [0.0, 0.0, 2.0, 0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 0.0, 2.0];
        let l: Vec<Vec3> = xy.chunks(2).map(|c| Vec3::new(c[0], c[1], 0.0)).collect();
        let poly = [0, 1, 2, 3, 4, 5];
        let angles: Vec<f64> = (0..6).map(|c| corner_angle(&l, &poly, c)).collect();
        assert!(
            (angles.iter().sum::<f64>() - 2.0 * TAU).abs() < 1e-9,
            "{angles:?}"
        );
        assert!((angles[3] - 0.75 * TAU).abs() < 1e-12, "{angles:?}");
    }

    #[test]
    fn sphere_normals_match_positions() {
        // Largest angle from the true normal, in degrees. Area weighting is pulled by the
        // small pole triangles next to larger quads, so its error only shrinks as 1/segments.
        let cases = [
            (NormalWeighting::Average, 8, 1.0),
            (NormalWeighting::Average, 32, 0.1),
            (NormalWeighting::Angle, 8, 4.0),
            (NormalWeighting::Angle, 32, 0.5),
            (NormalWeighting::Area, 32, 3.0),
            (NormalWeighting::Area, 64, 1.5),
        ];
        for (w, s, tolerance_deg) in cases {
            let mesh = sphere(s);
            let normals = vertex_normals(&mesh, w);
            for (i, (&n, &p)) in normals.iter().zip(&mesh.positions).enumerate() {
                let err = angle(n, p.as_dvec3()).to_degrees();
                assert!(err < tolerance_deg, "sphere({s}) {w:?} vertex {i}: {err}°");
                assert!((n.length() - 1.0).abs() < 1e-6);
            }
            // Poles are exact by symmetry; the seam column (azimuth 0) is vertex 1 + k·s.
            assert!(angle(normals[0], DVec3::Y) < 1e-6);
            assert!(angle(normals[mesh.vertex_count() - 1], DVec3::NEG_Y) < 1e-6);
            for k in 0..(s / 2 - 1) as usize {
                let seam = 1 + k * s as usize;
                assert!(mesh.positions[seam].x.abs() < 1e-6, "seam vertex {seam}");
                let err = angle(normals[seam], mesh.positions[seam].as_dvec3());
                assert!(err.to_degrees() < tolerance_deg);
            }
        }
    }

    #[test]
    fn degenerate_and_sliver_faces_are_ignored() {
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(2.0, 0.0, 0.0),    // zero-area triangle 0 1 3
            Vec3::new(0.5, 0.0, 1e-5),   // sliver 1 0 4, normal ±y
            Vec3::new(-1.0, -1.0, -1.0), // only in a repeated-vertex triangle
        ];
        let mesh = Mesh::new(positions, [[0u32, 1, 3], [1, 0, 4], [0, 1, 2], [5, 5, 0]]);
        let sliver = face_normal(&mesh.positions, &[1, 0, 4]);
        assert!(
            sliver.is_some_and(|n| n.y.abs() > 0.99),
            "the test needs a real sliver"
        );
        for w in ALL {
            let n = vertex_normals(&mesh, w);
            assert!(n.iter().all(|v| v.is_finite()));
            for v in [0, 1, 2] {
                assert!(
                    n[v].abs_diff_eq(Vec3::Z, 1e-6),
                    "{w:?} vertex {v}: {}",
                    n[v]
                );
            }
            assert_eq!(n[3], Vec3::ZERO, "{w:?}: only a zero-area face");
            assert!(
                n[4].as_dvec3().abs_diff_eq(sliver.unwrap(), 1e-6),
                "{w:?}: sliver fallback"
            );
            assert_eq!(n[5], Vec3::ZERO, "{w:?}: only a repeated-vertex face");
        }
    }

    #[test]
    fn only_degenerate_faces_give_zero_normals() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0), Vec3::ONE];
        let mesh = Mesh::new(positions, [[0u32, 1, 2], [3, 3, 3], [0, 0, 1], [0, 1, 9]]);
        for w in ALL {
            assert_eq!(vertex_normals(&mesh, w), vec![Vec3::ZERO; 4]);
        }
    }

    #[test]
    fn cancelling_faces_fall_back_to_first_face() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
        let mesh = Mesh::new(positions, [[0u32, 1, 2], [0, 2, 1]]);
        for w in ALL {
            assert!(
                vertex_normals(&mesh, w).iter().all(|&n| n == Vec3::Z),
                "{w:?}"
            );
        }
    }

    #[test]
    fn weightings_differ_as_expected() {
        // Around vertex 0: face A (normal +z) is large with a small angle at 0; face B
        // (normal +x) is small with a right angle at 0.
        let positions = vec![
            Vec3::ZERO,
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(10.0, 1.0, 0.0),
            Vec3::Y,
            Vec3::Z,
        ];
        let mesh = Mesh::new(positions, [[0u32, 1, 2], [0, 3, 4]]);
        let [average, area, by_angle] = ALL.map(|w| vertex_normals(&mesh, w)[0]);
        assert!(average.abs_diff_eq(Vec3::new(1.0, 0.0, 1.0).normalize(), 1e-6));
        let to_a = |n: Vec3| angle(n, DVec3::Z);
        assert!(to_a(area) < to_a(average) && to_a(average) < to_a(by_angle));
        // Exact weights: area 5 vs 0.5; angle atan(0.1) vs π/2.
        let expect_area = DVec3::new(0.5, 0.0, 5.0).normalize();
        let expect_angle = DVec3::new(TAU / 4.0, 0.0, 0.1_f64.atan()).normalize();
        assert!(area.as_dvec3().abs_diff_eq(expect_area, 1e-6));
        assert!(by_angle.as_dvec3().abs_diff_eq(expect_angle, 1e-6));
    }

    #[test]
    fn smooth_normals_prefers_supplied() {
        let mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], [[0u32, 1, 2]]);
        assert_eq!(
            mesh.smooth_normals(NormalWeighting::Average),
            vec![Vec3::Z; 3]
        );
        let supplied = vec![Vec3::X, Vec3::Y, Vec3::NEG_Z];
        let mesh = mesh.with_normals(supplied.clone());
        assert_eq!(mesh.smooth_normals(NormalWeighting::Area), supplied);
    }
}
