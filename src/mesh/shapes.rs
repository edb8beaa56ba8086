//! Built-in meshes, all centred at the origin.
//!
//! Every polygon winds counter-clockwise seen from outside (right-handed, outward normals).
//! Vertices are shared wherever the surface is smooth (the sphere's seam column and poles, the
//! torus in both directions, the inside of each cube face), so averaged vertex normals are
//! right across seams; the cube's faces share no vertices because its edges are creases. All
//! quads are planar (squares, or isosceles trapezoids on the sphere and torus), which matters
//! for flat shading. Each function clamps `segments` up to the shape's minimum.
//!
//! Texture coordinates (per polygon corner, so seams get both ends): the plane `u = (x + 1)/2`,
//! `v = (z + 1)/2`; each cube face 0..1 over its square, unmirrored seen from outside (see
//! [`cube`]); the sphere
//! `u` = longitude / 360° (0 at +z, growing toward +x), `v` = latitude from the north pole (0)
//! to the south (1); the torus `u` = angle round the axis / 360° (0 at +z, growing toward +x),
//! `v` = 1 − angle round the tube / 360° (the angle 0 on the outer equator, growing upward), so
//! that every built-in shows an image unmirrored from outside. `v = 0` is the image's top row,
//! as in glTF.

use std::f64::consts::{PI, TAU};

use glam::{DVec3, Vec2, Vec3};

use super::BuiltinMesh;
use super::Mesh;

/// Major radius of [`torus`]: distance from the origin to the tube's centre line.
pub const TORUS_MAJOR_RADIUS: f32 = 1.0;
/// Minor radius of [`torus`]: radius of the tube.
pub const TORUS_MINOR_RADIUS: f32 = 0.4;

/// An empty polygon list, to start a mesh that polygons are pushed onto.
fn no_polygons() -> [[u32; 3]; 0] {
    []
}

/// Appends an `s`×`s` grid of quads spanning `point(a, b)` for `a`, `b` in −1..1, wound
/// counter-clockwise about `∂point/∂a × ∂point/∂b`: `(s + 1)²` new vertices (row by row, `a`
/// varying fastest) and `s²` quads.
fn grid(
    positions: &mut Vec<Vec3>,
    quads: &mut Vec<[u32; 4]>,
    uvs: &mut Vec<Vec2>,
    s: u32,
    point: impl Fn(f64, f64) -> DVec3,
    uv: impl Fn(f64, f64) -> Vec2,
) {
    let base = positions.len() as u32;
    let side = s + 1;
    for j in 0..side {
        let b = -1.0 + 2.0 * f64::from(j) / f64::from(s);
        for i in 0..side {
            let a = -1.0 + 2.0 * f64::from(i) / f64::from(s);
            positions.push(point(a, b).as_vec3());
        }
    }
    let at = |i: u32, j: u32| base + j * side + i;
    let coord = |k: u32| -1.0 + 2.0 * f64::from(k) / f64::from(s);
    for j in 0..s {
        for i in 0..s {
            quads.push([at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
            for (ci, cj) in [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)] {
                uvs.push(uv(coord(ci), coord(cj)));
            }
        }
    }
}

/// Cube from −1 to 1; each of the 6 faces is split into `segments`×`segments` quads.
///
/// Faces come in the order +x, −x, +y, −y, +z, −z, each with its own `(segments + 1)²`
/// vertices: `6 (s + 1)²` vertices and `6 s²` quads. Each face's texture coordinates span
/// 0..1: `u = (a + 1)/2`, `v = (1 − b)/2` over the face's grid `normal + a·t + b·b̂` (`t × b̂`
/// the outward normal), so the image is unmirrored seen from outside.
#[must_use]
pub fn cube(segments: u32) -> Mesh {
    let s = segments.max(BuiltinMesh::Cube.min_segments());
    let mut positions = Vec::with_capacity(6 * ((s + 1) * (s + 1)) as usize);
    let mut quads = Vec::with_capacity(6 * (s * s) as usize);
    let mut uvs = Vec::with_capacity(24 * (s * s) as usize);
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let normal = DVec3::AXES[axis] * sign;
            let mut u = DVec3::AXES[(axis + 1) % 3];
            let mut v = DVec3::AXES[(axis + 2) % 3];
            if sign < 0.0 {
                std::mem::swap(&mut u, &mut v);
            }
            grid(
                &mut positions,
                &mut quads,
                &mut uvs,
                s,
                |a, b| normal + u * a + v * b,
                |a, b| Vec2::new((a + 1.0) as f32 * 0.5, (1.0 - b) as f32 * 0.5),
            );
        }
    }
    Mesh::new(positions, quads).with_corner_uvs(uvs)
}

/// Plane 2×2 in XZ (x, z in −1..1) at y = 0 facing +y, split into `segments`×`segments`
/// quads: `(s + 1)²` vertices and `s²` quads. Texture coordinates `u = (x + 1)/2`,
/// `v = (z + 1)/2`: seen from above with −z up, the image is upright.
#[must_use]
pub fn plane(segments: u32) -> Mesh {
    let s = segments.max(BuiltinMesh::Plane.min_segments());
    let mut positions = Vec::with_capacity(((s + 1) * (s + 1)) as usize);
    let mut quads = Vec::with_capacity((s * s) as usize);
    let mut uvs = Vec::with_capacity(4 * (s * s) as usize);
    // ẑ × x̂ = ŷ, so stepping along z first winds counter-clockwise seen from +y.
    grid(
        &mut positions,
        &mut quads,
        &mut uvs,
        s,
        |a, b| DVec3::new(b, 0.0, a),
        |a, b| Vec2::new((b + 1.0) as f32 * 0.5, (a + 1.0) as f32 * 0.5),
    );
    Mesh::new(positions, quads).with_corner_uvs(uvs)
}

/// UV sphere of radius 1 around the +y axis: `n = max(segments, 3)` vertices around the axis
/// and `r = max(n / 2, 2)` latitude bands.
///
/// Vertex 0 is the north pole (+y), the last vertex the south pole (−y), and between them
/// `r − 1` rings of `n` vertices: `n (r − 1) + 2` vertices. Polygons: `n` triangles round
/// each pole and `n (r − 2)` quads, i.e. `n r` polygons and `2 n (r − 1)` triangles.
#[must_use]
pub fn sphere(segments: u32) -> Mesh {
    let n = segments.max(BuiltinMesh::Sphere.min_segments());
    let rings = (n / 2).max(2);
    let mut positions = Vec::with_capacity((n * (rings - 1) + 2) as usize);
    positions.push(Vec3::Y);
    for i in 1..rings {
        let (sin_phi, cos_phi) = (PI * f64::from(i) / f64::from(rings)).sin_cos();
        for j in 0..n {
            let (sin_a, cos_a) = (TAU * f64::from(j) / f64::from(n)).sin_cos();
            positions.push(DVec3::new(sin_phi * sin_a, cos_phi, sin_phi * cos_a).as_vec3());
        }
    }
    positions.push(Vec3::NEG_Y);
    let south = positions.len() as u32 - 1;
    // Vertex `j` (wrapping round the seam) of ring `i` (1 ..= rings − 1, from the north).
    let at = |i: u32, j: u32| 1 + (i - 1) * n + j % n;

    // Texture coordinates of ring `i` (0: north pole, `rings`: south pole), column `j` (not
    // wrapped: column n is the seam's other side, u = 1).
    let uv = |i: u32, j: f64| {
        Vec2::new(
            (j / f64::from(n)) as f32,
            (f64::from(i) / f64::from(rings)) as f32,
        )
    };
    let mut uvs = Vec::new();
    // Stepping south (+φ) then east (+azimuth) winds counter-clockwise seen from outside.
    let mut mesh = Mesh::new(positions, no_polygons());
    for j in 0..n {
        mesh.push_polygon(&[0, at(1, j), at(1, j + 1)]);
        let jf = f64::from(j);
        uvs.extend([uv(0, jf + 0.5), uv(1, jf), uv(1, jf + 1.0)]);
    }
    for i in 1..rings - 1 {
        for j in 0..n {
            mesh.push_polygon(&[at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
            let jf = f64::from(j);
            uvs.extend([
                uv(i, jf),
                uv(i + 1, jf),
                uv(i + 1, jf + 1.0),
                uv(i, jf + 1.0),
            ]);
        }
    }
    for j in 0..n {
        mesh.push_polygon(&[at(rings - 1, j), south, at(rings - 1, j + 1)]);
        let jf = f64::from(j);
        uvs.extend([
            uv(rings - 1, jf),
            uv(rings, jf + 0.5),
            uv(rings - 1, jf + 1.0),
        ]);
    }
    mesh.with_corner_uvs(uvs)
}

/// Torus around the +y axis with major radius [`TORUS_MAJOR_RADIUS`] and minor radius
/// [`TORUS_MINOR_RADIUS`]: `n = max(segments, 3)` steps around the axis and
/// `m = max(n / 2, 3)` around the tube, giving `n m` vertices and `n m` quads.
///
/// Vertex `i m + k` is step `i` round the axis and `k` round the tube (`k = 0` on the outer
/// equator).
#[must_use]
pub fn torus(segments: u32) -> Mesh {
    let n = segments.max(BuiltinMesh::Torus.min_segments());
    let m = (n / 2).max(3);
    let major = f64::from(TORUS_MAJOR_RADIUS);
    let minor = f64::from(TORUS_MINOR_RADIUS);
    let mut positions = Vec::with_capacity((n * m) as usize);
    for i in 0..n {
        let (sin_u, cos_u) = (TAU * f64::from(i) / f64::from(n)).sin_cos();
        let radial = DVec3::new(sin_u, 0.0, cos_u);
        for k in 0..m {
            let (sin_v, cos_v) = (TAU * f64::from(k) / f64::from(m)).sin_cos();
            let p = radial * (major + minor * cos_v) + DVec3::Y * (minor * sin_v);
            positions.push(p.as_vec3());
        }
    }
    let at = |i: u32, k: u32| (i % n) * m + k % m;
    // Stepping round the axis then round the tube winds counter-clockwise seen from outside.
    // The tube angle runs up the outside of the tube, the image's v down it: 1 − k/m keeps the
    // image unmirrored seen from outside.
    let uv = |i: u32, k: u32| {
        Vec2::new(
            (f64::from(i) / f64::from(n)) as f32,
            (1.0 - f64::from(k) / f64::from(m)) as f32,
        )
    };
    let mut uvs = Vec::with_capacity(4 * (n * m) as usize);
    let mut mesh = Mesh::new(positions, no_polygons());
    for i in 0..n {
        for k in 0..m {
            mesh.push_polygon(&[at(i, k), at(i + 1, k), at(i + 1, k + 1), at(i, k + 1)]);
            uvs.extend([uv(i, k), uv(i + 1, k), uv(i + 1, k + 1), uv(i, k + 1)]);
        }
    }
    mesh.with_corner_uvs(uvs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::normals::{face_normal, polygon_centroid, vertex_normals};
    use crate::mesh::NormalWeighting;

    /// Closed builtins with a function giving, for a polygon, the centre its normal must point
    /// away from.
    fn closed_shapes(segments: u32) -> Vec<(&'static str, Mesh, Centre)> {
        vec![
            ("cube", cube(segments), |_, _| DVec3::ZERO),
            ("sphere", sphere(segments), |_, _| DVec3::ZERO),
            ("torus", torus(segments), torus_polygon_centre),
        ]
    }

    const ALL: [NormalWeighting; 3] = [
        NormalWeighting::Average,
        NormalWeighting::Area,
        NormalWeighting::Angle,
    ];

    type Centre = fn(&[Vec3], &[u32]) -> DVec3;

    /// The point of the torus' tube centre line nearest to `p`.
    fn tube_centre(p: DVec3) -> DVec3 {
        DVec3::new(p.x, 0.0, p.z).normalize() * f64::from(TORUS_MAJOR_RADIUS)
    }

    /// The mean of the tube-centre points nearest to a polygon's vertices: on the polygonal
    /// centre line, so right for coarse tori too (unlike the point nearest the centroid).
    fn torus_polygon_centre(positions: &[Vec3], polygon: &[u32]) -> DVec3 {
        let sum: DVec3 = polygon
            .iter()
            .map(|&i| tube_centre(positions[i as usize].as_dvec3()))
            .sum();
        sum / polygon.len() as f64
    }

    #[test]
    fn texture_coordinates_follow_the_documented_rules() {
        // The plane: u = (x + 1)/2, v = (z + 1)/2 at every corner.
        let p = plane(3);
        for k in 0..p.polygon_count() {
            for (&i, uv) in p.polygon(k).iter().zip(p.polygon_uvs(k).unwrap()) {
                let x = p.positions[i as usize];
                let want = Vec2::new((x.x + 1.0) * 0.5, (x.z + 1.0) * 0.5);
                assert!((*uv - want).abs().max_element() < 1e-6, "{uv} vs {want}");
            }
        }
        // Each cube face spans 0..1 exactly once.
        let c = cube(2);
        let mut corners_at = std::collections::HashMap::new();
        for k in 0..c.polygon_count() {
            for uv in c.polygon_uvs(k).unwrap() {
                assert!(
                    (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y),
                    "{uv}"
                );
                *corners_at
                    .entry(((uv.x * 2.0) as u32, (uv.y * 2.0) as u32))
                    .or_insert(0) += 1;
            }
        }
        // A 2×2 face grid: its 9 grid points are used by 1, 2 or 4 of its quads; 6 faces.
        assert_eq!(corners_at[&(0, 0)], 6);
        assert_eq!(corners_at[&(1, 1)], 24);
        assert_eq!(corners_at[&(1, 0)], 12);
        // The sphere: u the longitude from +z toward +x, v the latitude from the north pole
        // (at the poles, u is the column's middle).
        let sp = sphere(12);
        for k in 0..sp.polygon_count() {
            for (&i, uv) in sp.polygon(k).iter().zip(sp.polygon_uvs(k).unwrap()) {
                let p = sp.positions[i as usize].as_dvec3();
                let v = p.y.clamp(-1.0, 1.0).acos() / std::f64::consts::PI;
                assert!((f64::from(uv.y) - v).abs() < 1e-5, "{p}: {uv} vs v {v}");
                if p.y.abs() < 1.0 - 1e-6 {
                    let u = p.x.atan2(p.z).rem_euclid(TAU) / TAU;
                    let du = (f64::from(uv.x) - u).abs();
                    assert!(du < 1e-5 || (du - 1.0).abs() < 1e-5, "{p}: {uv} vs u {u}");
                }
            }
        }
        // The torus: u as the sphere's, v = 1 − the tube angle (0 on the outer equator, up).
        let t = torus(12);
        for k in 0..t.polygon_count() {
            for (&i, uv) in t.polygon(k).iter().zip(t.polygon_uvs(k).unwrap()) {
                let p = t.positions[i as usize].as_dvec3();
                let r = p.x.hypot(p.z) - f64::from(TORUS_MAJOR_RADIUS);
                let v = 1.0 - p.y.atan2(r).rem_euclid(TAU) / TAU;
                let u = p.x.atan2(p.z).rem_euclid(TAU) / TAU;
                let near = |a: f64, b: f64| {
                    let d = (a - b).abs();
                    d < 1e-5 || (d - 1.0).abs() < 1e-5
                };
                assert!(
                    near(f64::from(uv.x), u) && near(f64::from(uv.y), v),
                    "{p}: {uv}"
                );
            }
        }
        // Unmirrored seen from outside: with v pointing down the image, a polygon wound
        // counter-clockwise seen from outside winds clockwise in (u, v).
        for (name, mesh) in [
            ("plane", plane(3)),
            ("cube", cube(2)),
            ("sphere", sphere(12)),
            ("torus", torus(12)),
        ] {
            for k in 0..mesh.polygon_count() {
                let uv = mesh.polygon_uvs(k).unwrap();
                let area: f32 = (0..uv.len())
                    .map(|j| uv[j].perp_dot(uv[(j + 1) % uv.len()]))
                    .sum();
                assert!(area < 0.0, "{name} polygon {k}: uv area {area}");
            }
        }
    }

    #[test]
    fn counts() {
        for s in [1u32, 2, 3, 5] {
            let c = cube(s);
            let (s, v) = (s as usize, s as usize + 1);
            assert_eq!(c.vertex_count(), 6 * v * v);
            assert_eq!(c.polygon_count(), 6 * s * s);
            assert_eq!(c.triangle_count(), 12 * s * s);
            let p = plane(s as u32);
            assert_eq!(p.vertex_count(), v * v);
            assert_eq!(p.polygon_count(), s * s);
            assert_eq!(p.triangle_count(), 2 * s * s);
        }
        // (segments, around, bands)
        for (s, n, r) in [
            (3u32, 3usize, 2usize),
            (4, 4, 2),
            (5, 5, 2),
            (8, 8, 4),
            (9, 9, 4),
            (32, 32, 16),
        ] {
            let m = sphere(s);
            assert_eq!(m.vertex_count(), n * (r - 1) + 2, "sphere({s})");
            assert_eq!(m.polygon_count(), n * r, "sphere({s})");
            assert_eq!(m.triangle_count(), 2 * n * (r - 1), "sphere({s})");
            let quads = m.polygons().filter(|p| p.len() == 4).count();
            let tris = m.polygons().filter(|p| p.len() == 3).count();
            assert_eq!((quads, tris), (n * (r - 2), 2 * n), "sphere({s})");
        }
        assert_eq!(sphere(8).vertex_count(), 26);
        // (segments, around, tube)
        for (s, n, m) in [
            (3u32, 3usize, 3usize),
            (6, 6, 3),
            (7, 7, 3),
            (8, 8, 4),
            (32, 32, 16),
        ] {
            let t = torus(s);
            assert_eq!(t.vertex_count(), n * m, "torus({s})");
            assert_eq!(t.polygon_count(), n * m, "torus({s})");
            assert!(t.polygons().all(|p| p.len() == 4));
            assert_eq!(t.triangle_count(), 2 * n * m, "torus({s})");
        }
        use super::BuiltinMesh;
        for s in [0u32, 1, 2, 3, 4, 5, 7, 8, 9, 32, 33] {
            for shape in [
                BuiltinMesh::Cube,
                BuiltinMesh::Plane,
                BuiltinMesh::Sphere,
                BuiltinMesh::Torus,
            ] {
                let m = crate::mesh::Mesh::builtin(shape, s);
                let counted = (m.vertex_count() as u64, m.triangle_count() as u64);
                assert_eq!(shape.counts(s), counted, "{shape:?}({s})");
            }
        }
        assert_eq!(sphere(0), sphere(3));
        assert_eq!(torus(0), torus(3));
        assert_eq!(cube(0), cube(1));
        assert_eq!(plane(0), plane(1));
    }

    #[test]
    fn all_valid_and_every_vertex_used() {
        for s in [1u32, 3, 4, 8] {
            for mesh in [cube(s), sphere(s), torus(s), plane(s)] {
                assert_eq!(mesh.validate(), Ok(()));
                let mut used = vec![false; mesh.vertex_count()];
                mesh.polygons()
                    .flatten()
                    .for_each(|&i| used[i as usize] = true);
                assert!(used.iter().all(|&u| u));
            }
        }
    }

    #[test]
    fn closed_shapes_wind_outward() {
        for s in [1u32, 3, 4, 7, 16] {
            for (name, mesh, centre) in closed_shapes(s) {
                for (i, poly) in mesh.polygons().enumerate() {
                    let n = face_normal(&mesh.positions, poly)
                        .unwrap_or_else(|| panic!("{name}({s}) polygon {i} degenerate"));
                    let c = polygon_centroid(&mesh.positions, poly);
                    assert!(
                        n.dot(c - centre(&mesh.positions, poly)) > 0.0,
                        "{name}({s}) polygon {i} winds inward"
                    );
                }
            }
        }
    }

    #[test]
    fn plane_faces_up() {
        for s in [1u32, 4] {
            let mesh = plane(s);
            for poly in mesh.polygons() {
                let n = face_normal(&mesh.positions, poly).unwrap();
                assert!(n.abs_diff_eq(DVec3::Y, 1e-12), "{n}");
            }
            assert!(mesh
                .positions
                .iter()
                .all(|p| p.y == 0.0 && p.x.abs() <= 1.0 && p.z.abs() <= 1.0));
            let min = mesh.positions.iter().fold(Vec3::MAX, |a, &p| a.min(p));
            let max = mesh.positions.iter().fold(Vec3::MIN, |a, &p| a.max(p));
            assert_eq!(
                (min, max),
                (Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 1.0))
            );
        }
    }

    #[test]
    fn cube_extent_and_no_shared_face_vertices() {
        let mesh = cube(3);
        assert!(mesh.positions.iter().all(|p| p.abs().max_element() == 1.0));
        // Each vertex belongs to polygons of exactly one face direction.
        let mut dir = vec![None; mesh.vertex_count()];
        for poly in mesh.polygons() {
            let n = face_normal(&mesh.positions, poly).unwrap().round();
            for &i in poly {
                assert!(*dir[i as usize].get_or_insert(n) == n);
            }
        }
    }

    #[test]
    fn cube_normals_are_face_normals() {
        for s in [1u32, 3] {
            let mesh = cube(s);
            for w in ALL {
                let normals = vertex_normals(&mesh, w);
                for poly in mesh.polygons() {
                    let n = face_normal(&mesh.positions, poly).unwrap();
                    for &i in poly {
                        assert!(normals[i as usize].as_dvec3().abs_diff_eq(n, 1e-6), "{w:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn torus_normals_point_away_from_tube_centre() {
        // Largest angle from the true normal, in degrees. Area and Angle weighting are pulled
        // by the larger outer quads, an error that shrinks as 1/segments².
        let cases = [
            (NormalWeighting::Average, 8, 0.5),
            (NormalWeighting::Average, 32, 0.1),
            (NormalWeighting::Area, 32, 1.5),
            (NormalWeighting::Area, 64, 0.5),
            (NormalWeighting::Angle, 32, 1.5),
            (NormalWeighting::Angle, 64, 0.5),
        ];
        for (w, s, tolerance_deg) in cases {
            let mesh = torus(s);
            for (n, p) in vertex_normals(&mesh, w).iter().zip(&mesh.positions) {
                let p = p.as_dvec3();
                let err = n.as_dvec3().angle_between(p - tube_centre(p)).to_degrees();
                assert!(err < tolerance_deg, "torus({s}) {w:?} at {p}: {err}°");
            }
        }
    }

    #[test]
    fn sphere_and_torus_shape() {
        let s = sphere(12);
        assert_eq!(s.positions[0], Vec3::Y);
        assert_eq!(*s.positions.last().unwrap(), Vec3::NEG_Y);
        assert!(s.positions.iter().all(|p| (p.length() - 1.0).abs() < 1e-6));
        let t = torus(12);
        for p in &t.positions {
            let d = (p.as_dvec3() - tube_centre(p.as_dvec3())).length();
            assert!((d - f64::from(TORUS_MINOR_RADIUS)).abs() < 1e-6);
        }
    }

    #[test]
    fn quads_are_planar() {
        for s in [3u32, 4, 8, 17, 64] {
            for mesh in [sphere(s), torus(s), cube(s.min(8)), plane(s.min(8))] {
                for poly in mesh.polygons().filter(|p| p.len() == 4) {
                    let [a, b, c, d] =
                        [0, 1, 2, 3].map(|k| mesh.positions[poly[k] as usize].as_dvec3());
                    let n = (b - a).cross(c - a).normalize();
                    let dist = (d - a).dot(n).abs();
                    assert!(dist < 1e-5, "quad {poly:?} of segments {s}: {dist}");
                }
            }
        }
    }

    #[test]
    fn the_cube_has_one_face_toward_each_of_the_six_axes() {
        // (cargo-mutants: dropping the `-` of the second sign drew +x, +y, +z twice.)
        let mesh = cube(2);
        let mut seen = std::collections::BTreeSet::new();
        for p in mesh.polygons() {
            let n = face_normal(&mesh.positions, p).unwrap();
            let axis = (0..3)
                .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
                .unwrap();
            seen.insert((axis, n[axis] > 0.0));
        }
        assert_eq!(seen.len(), 6, "{seen:?}");
    }

    #[test]
    fn each_pole_corner_sits_between_its_neighbours_in_u() {
        // The pole is one vertex, but each polar triangle's corner there takes the u of the
        // middle of its edge, so the texture is not sheared toward the poles.
        let n = 8;
        let mesh = sphere(n);
        let polygons: Vec<&[u32]> = mesh.polygons().collect();
        for (i, p) in polygons.iter().enumerate() {
            if p.len() != 3 {
                continue;
            }
            let uv = mesh.polygon_uvs(i).unwrap();
            // North: the pole first; south: the pole in the middle.
            let (pole, a, b) = if i < n as usize { (0, 1, 2) } else { (1, 0, 2) };
            let mid = (uv[a].x + uv[b].x) / 2.0;
            assert!((uv[pole].x - mid).abs() < 1e-6, "polygon {i}: {uv:?}");
        }
    }
}
