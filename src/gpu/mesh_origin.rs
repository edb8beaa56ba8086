//! Where a mesh's vertices are uploaded from: an origin of its own for a mesh far from the
//! model-space origin, so that the vertex stage's f32 product works with small numbers.
//!
//! The vertex stage computes `model · p` in f32 with `model` made camera-relative in f64. For a
//! mesh whose coordinates lie near 14 678 (a surveyed OBJ), the terms of that product are about
//! 14 678 while their sum is a few units: the f32 spacing there (about 10⁻³) moved the vertices
//! of `tests/data/tinyobjloader/models/issue-295-trianguation-failure.obj` by about 0.04 px,
//! ten times the rasteriser's snapping, and `shade verify` found 5 pixels wrong. Uploaded as
//! `p − o` with the model matrix `model · T(o)` (in f64), the same product works with numbers
//! the size of the mesh.
//!
//! `p − o` is exact in f32 for every coordinate, so the GPU draws the very triangles of the
//! mesh (the f64 reference, which knows nothing of `o`, stays right):
//! - per axis, `o` is 0 unless the mesh lies farther from 0 than its own size on that axis
//!   (`min |p| > max p − min p`): meshes around the origin upload their coordinates unchanged;
//! - otherwise `o` is the middle of the axis's range rounded to a multiple of the f32 spacing
//!   `u` at the largest `|p|`. Every coordinate `p` is a multiple of its own spacing, which
//!   divides `u` (powers of two), so `p − o` is a multiple of `p`'s spacing; and
//!   `|p − o| ≤ (max − min)/2 + u/2 < |p|`, so it needs no more bits than `p`: it is
//!   representable, and f32 subtraction returns it exactly.

use glam::{DMat4, Vec3};

/// The origin `mesh`'s vertices are uploaded relative to (see the module's rule); zero for a
/// mesh around the model-space origin, or with a coordinate that is not finite.
#[must_use]
pub fn upload_origin(positions: &[Vec3]) -> Vec3 {
    let (lo, hi) = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    origin_of_range(lo, hi)
}

/// [`upload_origin`] of a mesh whose coordinates span `lo..=hi` (an empty mesh's fold, with
/// `lo` infinite, gives zero).
pub(crate) fn origin_of_range(lo: Vec3, hi: Vec3) -> Vec3 {
    if !lo.is_finite() || !hi.is_finite() {
        return Vec3::ZERO;
    }
    Vec3::new(
        axis_origin(lo.x, hi.x),
        axis_origin(lo.y, hi.y),
        axis_origin(lo.z, hi.z),
    )
}

/// The origin on one axis whose coordinates span `lo..=hi` (finite).
fn axis_origin(lo: f32, hi: f32) -> f32 {
    let (l, h) = (f64::from(lo), f64::from(hi));
    let nearest = if l > 0.0 {
        l
    } else if h < 0.0 {
        -h
    } else {
        return 0.0;
    };
    if nearest <= h - l {
        return 0.0;
    }
    let farthest = lo.abs().max(hi.abs());
    // The f32 spacing at the largest magnitude, a power of two, from its exponent bits (the
    // next float up would be infinite at f32::MAX); subnormals are spaced 2^-149.
    let exponent = ((farthest.to_bits() >> 23) & 0xff) as i32;
    let unit = 2f64.powi(exponent.max(1) - 127 - 23);
    (((l + h) * 0.5 / unit).round() * unit) as f32
}

/// The model matrix that places vertices uploaded relative to `origin`: `model · T(origin)`.
#[must_use]
pub fn placed(model: DMat4, origin: Vec3) -> DMat4 {
    if origin == Vec3::ZERO {
        return model;
    }
    model * DMat4::from_translation(origin.as_dvec3())
}

/// Each point relative to `origin` (exact in f32 by the module's rule): the positions, and
/// the polygons' centroids, which lie in the mesh's range too.
pub(crate) fn shift<'a>(points: impl Iterator<Item = &'a mut [f32; 3]>, origin: Vec3) {
    if origin != Vec3::ZERO {
        for p in points {
            *p = (Vec3::from(*p) - origin).to_array();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// A small generator (no crate for it): xorshift.
    fn numbers(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn meshes_around_the_origin_keep_their_coordinates() {
        let p = [Vec3::new(-1.0, 0.0, 0.5), Vec3::new(2.0, 3.0, -0.5)];
        assert_eq!(upload_origin(&p), Vec3::ZERO);
        // Off the origin by less than its size: no gain worth a change of rounding.
        let q = [Vec3::new(0.5, 0.5, 0.5), Vec3::new(2.0, 2.0, 2.0)];
        assert_eq!(upload_origin(&q), Vec3::ZERO);
        assert_eq!(upload_origin(&[]), Vec3::ZERO);
        assert_eq!(upload_origin(&[Vec3::new(f32::NAN, 5.0, 5.0)]), Vec3::ZERO);
    }

    #[test]
    fn the_largest_and_the_smallest_floats_have_a_finite_exact_origin() {
        for points in [
            vec![Vec3::splat(f32::MAX), Vec3::splat(f32::MAX * 0.75)],
            vec![Vec3::splat(-f32::MAX), Vec3::splat(-f32::MAX * 0.75)],
            vec![Vec3::splat(3e-45), Vec3::splat(4e-45)],
            vec![Vec3::splat(1.0e-38), Vec3::splat(1.2e-38)],
        ] {
            let o = upload_origin(&points);
            assert!(o.is_finite() && o != Vec3::ZERO, "{points:?}: {o}");
            for p in &points {
                assert_eq!(
                    f64::from((*p - o).x),
                    f64::from(p.x) - f64::from(o.x),
                    "{p} − {o}"
                );
            }
        }
    }

    #[test]
    fn far_meshes_are_uploaded_exactly_relative_to_their_middle() {
        let mut next = numbers(0x5eed);
        for case in 0..400 {
            // Centres from 1 to 10⁷ (both signs), sizes from 10⁻⁴ to a tenth of the distance.
            let centre = 10f64.powf(next() * 7.0) * if case % 2 == 0 { 1.0 } else { -1.0 };
            let size = centre.abs() * 10f64.powf(-next() * 6.0) * 0.1;
            let points: Vec<Vec3> = (0..50)
                .map(|_| {
                    let x = (centre + (next() - 0.5) * size) as f32;
                    let y = (centre + (next() - 0.5) * size) as f32;
                    Vec3::new(x, y, 0.25)
                })
                .collect();
            let o = upload_origin(&points);
            assert!(o.x != 0.0 && o.y != 0.0, "case {case}: {o}");
            assert_eq!(o.z, 0.25, "a flat axis far from 0 is its own origin");
            for p in &points {
                let d = *p - o;
                for k in 0..3 {
                    assert_eq!(
                        f64::from(d[k]),
                        f64::from(p[k]) - f64::from(o[k]),
                        "case {case}: {p} − {o} rounded"
                    );
                }
                assert!(d.abs().max_element() <= p.abs().max_element());
            }
        }
    }

    #[test]
    fn the_placed_matrix_puts_shifted_vertices_where_they_were() {
        let model = DMat4::from_scale_rotation_translation(
            DVec3::new(2.0, 0.5, 1.0),
            glam::DQuat::from_rotation_y(0.3),
            DVec3::new(-3.0, 1.0, 4.0),
        );
        let p = Vec3::new(14_678.125, 14_680.5, 14_679.0);
        let o = upload_origin(&[p, p + Vec3::splat(3.0)]);
        assert_ne!(o, Vec3::ZERO);
        let a = model.transform_point3(p.as_dvec3());
        let b = placed(model, o).transform_point3((p - o).as_dvec3());
        assert!(a.distance(b) < 1e-9 * a.length(), "{a} against {b}");
    }
}
