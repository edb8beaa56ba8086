//! Polygon meshes: vertex positions, optional supplied vertex normals, and polygons.
//!
//! Polygons keep their identity (a cube face is one 4-vertex polygon, not two triangles)
//! because flat shading evaluates the lighting model once per polygon. They are stored
//! flattened: all indices in one array plus an offset array. Polygons are assumed to be planar
//! and convex; [`Mesh::triangles`] fan-triangulates them from their first vertex, preserving
//! the winding. Front faces are counter-clockwise seen from outside (right-handed).

mod builtin;
pub mod locality;
pub mod normals;
pub mod shapes;
pub mod tangents;

pub use builtin::BuiltinMesh;
pub use normals::{
    corner_angle, face_area, face_normal, polygon_centroid, vertex_normals, NormalWeighting,
};
pub use shapes::{cube, plane, sphere, torus, TORUS_MAJOR_RADIUS, TORUS_MINOR_RADIUS};

use glam::{Vec2, Vec3};

/// Why a mesh is unusable, as reported by [`Mesh::validate`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// A polygon refers to a vertex that does not exist.
    #[error(
        "polygon {polygon} refers to vertex {index}, but the mesh has {vertex_count} vertices"
    )]
    IndexOutOfRange {
        /// The polygon's position in the mesh.
        polygon: usize,
        /// The offending vertex index.
        index: u32,
        /// The number of vertices in the mesh.
        vertex_count: usize,
    },
    /// The supplied normals do not match the positions one to one.
    #[error("the mesh has {normals} normals for {positions} positions")]
    NormalCountMismatch {
        /// The number of supplied normals.
        normals: usize,
        /// The number of positions.
        positions: usize,
    },
    /// The vertex colours do not match the positions one to one.
    #[error("the mesh has {colors} colours for {positions} positions")]
    ColorCountMismatch {
        /// The number of colours.
        colors: usize,
        /// The number of positions.
        positions: usize,
    },
    /// The texture coordinates do not match the polygon corners one to one.
    #[error("{uvs} texture coordinates for {corners} polygon corners")]
    UvCountMismatch {
        /// Number of texture coordinates.
        uvs: usize,
        /// Number of polygon corners.
        corners: usize,
    },
    /// A texture coordinate is NaN or infinite.
    #[error("polygon corner {corner} has a non-finite texture coordinate")]
    NonFiniteUv {
        /// The corner index (into the polygons' index lists).
        corner: usize,
    },
    /// A vertex position has a NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite position")]
    NonFinitePosition {
        /// The vertex index.
        vertex: usize,
    },
}

/// A polygon mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals supplied by a model file, one per position; `None` means "compute by
    /// averaging the adjacent face normals" (see [`Mesh::smooth_normals`]).
    pub normals: Option<Vec<Vec3>>,
    /// Per-vertex linear RGB colours (glTF `COLOR_0`), one per position, multiplying the
    /// material's k_a and k_d; `None` for none.
    pub colors: Option<Vec<Vec3>>,
    /// Texture coordinates per polygon corner (one per entry of the polygons' index lists, in
    /// polygon order), so that a vertex may have different coordinates in different polygons:
    /// the seams of the built-in sphere and torus, OBJ `vt` indices. `None`: no coordinates, and
    /// a material's maps are not applied. glTF `v` grows downward from the image's top row.
    pub uvs: Option<Vec<Vec2>>,
    /// All polygons' vertex indices, one polygon after another.
    polygon_indices: Vec<u32>,
    /// Where each polygon starts in `polygon_indices`; polygon count + 1 entries, starting at 0.
    polygon_offsets: Vec<u32>,
}

impl Mesh {
    /// Builds a mesh from positions and polygons (lists of vertex indices, counter-clockwise
    /// seen from the front). Polygons with fewer than 3 vertices are dropped. Indices are not
    /// checked here; see [`Mesh::validate`]. The mesh has no supplied normals.
    ///
    /// # Panics
    ///
    /// If the total number of polygon indices exceeds `u32::MAX`.
    #[must_use]
    pub fn new(
        positions: Vec<Vec3>,
        polygons: impl IntoIterator<Item = impl AsRef<[u32]>>,
    ) -> Self {
        let mut mesh = Mesh {
            positions,
            normals: None,
            colors: None,
            uvs: None,
            polygon_indices: Vec::new(),
            polygon_offsets: vec![0],
        };
        for polygon in polygons {
            mesh.push_polygon(polygon.as_ref());
        }
        mesh
    }

    /// Returns the mesh with the given supplied per-vertex normals.
    #[must_use]
    pub fn with_normals(mut self, normals: Vec<Vec3>) -> Self {
        self.normals = Some(normals);
        self
    }

    /// Returns the mesh with texture coordinates per polygon corner (see [`Mesh::uvs`]).
    #[must_use]
    pub fn with_corner_uvs(mut self, uvs: Vec<Vec2>) -> Self {
        self.uvs = Some(uvs);
        self
    }

    /// Returns the mesh with texture coordinates per vertex (one per position), stored per
    /// corner. Indices past `uvs` get (0, 0); [`Mesh::validate`] reports those of the polygons.
    #[must_use]
    pub fn with_vertex_uvs(mut self, uvs: &[Vec2]) -> Self {
        let corners = self
            .polygon_indices
            .iter()
            .map(|&i| uvs.get(i as usize).copied().unwrap_or(Vec2::ZERO))
            .collect();
        self.uvs = Some(corners);
        self
    }

    /// The number of polygon corners (the sum of the polygons' vertex counts).
    #[must_use]
    pub fn corner_count(&self) -> usize {
        self.polygon_indices.len()
    }

    /// The texture coordinates of polygon `i`'s corners, if the mesh has them.
    ///
    /// # Panics
    ///
    /// If `i >= self.polygon_count()`.
    #[must_use]
    pub fn polygon_uvs(&self, i: usize) -> Option<&[Vec2]> {
        let start = self.polygon_offsets[i] as usize;
        let end = self.polygon_offsets[i + 1] as usize;
        self.uvs.as_ref().and_then(|uvs| uvs.get(start..end))
    }

    /// A built-in shape (see [`shapes`]); `segments` is clamped up to `shape.min_segments()`.
    #[must_use]
    pub fn builtin(shape: BuiltinMesh, segments: u32) -> Self {
        let segments = segments.max(shape.min_segments());
        match shape {
            BuiltinMesh::Cube => shapes::cube(segments),
            BuiltinMesh::Sphere => shapes::sphere(segments),
            BuiltinMesh::Torus => shapes::torus(segments),
            BuiltinMesh::Plane => shapes::plane(segments),
        }
    }

    /// Appends a polygon, dropping it if it has fewer than 3 vertices.
    fn push_polygon(&mut self, polygon: &[u32]) {
        if polygon.len() < 3 {
            return;
        }
        self.polygon_indices.extend_from_slice(polygon);
        let end = u32::try_from(self.polygon_indices.len()).expect("too many polygon indices");
        self.polygon_offsets.push(end);
    }

    /// The number of vertices (positions).
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The number of polygons.
    #[must_use]
    pub fn polygon_count(&self) -> usize {
        self.polygon_offsets.len().saturating_sub(1)
    }

    /// The vertex indices of polygon `i`.
    ///
    /// # Panics
    ///
    /// If `i >= self.polygon_count()`.
    #[must_use]
    pub fn polygon(&self, i: usize) -> &[u32] {
        let start = self.polygon_offsets[i] as usize;
        let end = self.polygon_offsets[i + 1] as usize;
        &self.polygon_indices[start..end]
    }

    /// The polygons' vertex indices, in order.
    pub fn polygons(&self) -> impl ExactSizeIterator<Item = &[u32]> + Clone + '_ {
        self.polygon_offsets
            .windows(2)
            .map(|w| &self.polygon_indices[w[0] as usize..w[1] as usize])
    }

    /// The number of triangles [`Mesh::triangles`] yields: the sum of (vertex count − 2).
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.polygon_indices.len() - 2 * self.polygon_count()
    }

    /// Fan triangulation of every polygon, in polygon order, preserving the winding.
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.polygons().flat_map(fan)
    }

    /// Fan triangulation of polygon `i`: `[p0, p1, p2], [p0, p2, p3], …`.
    ///
    /// # Panics
    ///
    /// If `i >= self.polygon_count()`.
    pub fn polygon_triangles(&self, i: usize) -> impl Iterator<Item = [u32; 3]> + '_ {
        fan(self.polygon(i))
    }

    /// Checks that the supplied normals (if any) match the positions, that every position is
    /// finite and that every polygon index refers to an existing vertex. Reports the first
    /// problem found, in that order.
    pub fn validate(&self) -> Result<(), MeshError> {
        if let Some(normals) = &self.normals {
            if normals.len() != self.positions.len() {
                return Err(MeshError::NormalCountMismatch {
                    normals: normals.len(),
                    positions: self.positions.len(),
                });
            }
        }
        if let Some(colors) = &self.colors {
            if colors.len() != self.positions.len() {
                return Err(MeshError::ColorCountMismatch {
                    colors: colors.len(),
                    positions: self.positions.len(),
                });
            }
        }
        if let Some(uvs) = &self.uvs {
            if uvs.len() != self.polygon_indices.len() {
                return Err(MeshError::UvCountMismatch {
                    uvs: uvs.len(),
                    corners: self.polygon_indices.len(),
                });
            }
            if let Some(corner) = uvs.iter().position(|uv| !uv.is_finite()) {
                return Err(MeshError::NonFiniteUv { corner });
            }
        }
        if let Some(vertex) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinitePosition { vertex });
        }
        let vertex_count = self.positions.len();
        for (polygon, indices) in self.polygons().enumerate() {
            if let Some(&index) = indices.iter().find(|&&i| i as usize >= vertex_count) {
                return Err(MeshError::IndexOutOfRange {
                    polygon,
                    index,
                    vertex_count,
                });
            }
        }
        Ok(())
    }
}

/// Fan triangulation of one polygon from its first vertex.
fn fan(polygon: &[u32]) -> impl Iterator<Item = [u32; 3]> + '_ {
    (1..polygon.len().saturating_sub(1)).map(move |k| [polygon[0], polygon[k], polygon[k + 1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Mesh {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        Mesh::new(positions, [[0u32, 1, 2, 3]])
    }

    #[test]
    fn new_drops_short_polygons_and_keeps_order() {
        let polys: Vec<Vec<u32>> = vec![vec![0, 1], vec![0, 1, 2], vec![], vec![3, 2, 1, 0]];
        let mesh = Mesh::new(square().positions, polys);
        assert_eq!(mesh.polygon_count(), 2);
        assert_eq!(mesh.polygon(0), &[0, 1, 2]);
        assert_eq!(mesh.polygon(1), &[3, 2, 1, 0]);
        assert_eq!(
            mesh.polygons().collect::<Vec<_>>(),
            vec![&[0, 1, 2][..], &[3, 2, 1, 0]]
        );
        assert_eq!(mesh.triangle_count(), 3);
        assert_eq!(mesh.vertex_count(), 4);
        assert!(mesh.normals.is_none());
    }

    #[test]
    fn corners_carry_their_texture_coordinates() {
        // A triangle and a quad: 7 corners, the quad's uvs from the fourth on.
        let polys: Vec<Vec<u32>> = vec![vec![0, 1, 2], vec![3, 2, 1, 0]];
        let mesh = Mesh::new(square().positions, polys);
        assert_eq!(mesh.corner_count(), 7);
        assert_eq!(mesh.polygon_uvs(0), None);
        let uvs: Vec<Vec2> = (0..7).map(|i| Vec2::new(i as f32, 0.5)).collect();
        let mesh = mesh.with_corner_uvs(uvs.clone());
        assert_eq!(mesh.polygon_uvs(0), Some(&uvs[0..3]));
        assert_eq!(mesh.polygon_uvs(1), Some(&uvs[3..7]));
        assert_eq!(mesh.validate(), Ok(()));
        // Per vertex: each corner gets its vertex's.
        let by_vertex = [Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE];
        let m = square().with_vertex_uvs(&by_vertex);
        assert_eq!(m.polygon_uvs(0), Some(&by_vertex[..]));
    }

    #[test]
    fn count_mismatches_are_reported() {
        let mut m = square();
        m.colors = Some(vec![Vec3::ONE; 3]);
        assert_eq!(
            m.validate(),
            Err(MeshError::ColorCountMismatch {
                colors: 3,
                positions: 4
            })
        );
        m.colors = Some(vec![Vec3::ONE; 4]);
        assert_eq!(m.validate(), Ok(()));
        let m = square().with_corner_uvs(vec![Vec2::ZERO; 3]);
        assert_eq!(
            m.validate(),
            Err(MeshError::UvCountMismatch { uvs: 3, corners: 4 })
        );
        let m = square().with_corner_uvs(vec![Vec2::ZERO, Vec2::NAN, Vec2::ZERO, Vec2::ZERO]);
        assert_eq!(m.validate(), Err(MeshError::NonFiniteUv { corner: 1 }));
    }

    #[test]
    fn fan_triangulation_of_quad_uses_polygon_indices() {
        let mesh = Mesh::new(vec![Vec3::ZERO; 10], [[7u32, 3, 9, 5]]);
        let tris: Vec<_> = mesh.polygon_triangles(0).collect();
        assert_eq!(tris, vec![[7, 3, 9], [7, 9, 5]]);
        let square = square();
        assert_eq!(
            square.triangles().collect::<Vec<_>>(),
            vec![[0, 1, 2], [0, 2, 3]]
        );
    }

    #[test]
    fn triangles_cover_all_polygons_in_order() {
        let mesh = Mesh::new(vec![Vec3::ZERO; 6], [vec![0u32, 1, 2], vec![1, 2, 3, 4, 5]]);
        let tris: Vec<_> = mesh.triangles().collect();
        assert_eq!(tris, vec![[0, 1, 2], [1, 2, 3], [1, 3, 4], [1, 4, 5]]);
        assert_eq!(tris.len(), mesh.triangle_count());
    }

    #[test]
    fn empty_mesh() {
        let mesh = Mesh::new(Vec::new(), Vec::<[u32; 3]>::new());
        assert_eq!(mesh.polygon_count(), 0);
        assert_eq!(mesh.triangle_count(), 0);
        assert_eq!(mesh.triangles().count(), 0);
        assert_eq!(mesh.validate(), Ok(()));
    }

    #[test]
    fn validate_reports_problems() {
        assert_eq!(square().validate(), Ok(()));
        let bad_index = Mesh::new(square().positions, [vec![0u32, 1, 2], vec![0, 2, 4]]);
        assert_eq!(
            bad_index.validate(),
            Err(MeshError::IndexOutOfRange {
                polygon: 1,
                index: 4,
                vertex_count: 4
            })
        );
        let bad_normals = square().with_normals(vec![Vec3::Z; 3]);
        assert_eq!(
            bad_normals.validate(),
            Err(MeshError::NormalCountMismatch {
                normals: 3,
                positions: 4
            })
        );
        let mut nan = square();
        nan.positions[2].y = f32::NAN;
        assert_eq!(
            nan.validate(),
            Err(MeshError::NonFinitePosition { vertex: 2 })
        );
    }

    #[test]
    fn builtin_clamps_segments() {
        assert_eq!(Mesh::builtin(BuiltinMesh::Sphere, 0), shapes::sphere(3));
        assert_eq!(Mesh::builtin(BuiltinMesh::Torus, 1), shapes::torus(3));
        assert_eq!(Mesh::builtin(BuiltinMesh::Cube, 0), shapes::cube(1));
        assert_eq!(Mesh::builtin(BuiltinMesh::Plane, 0).polygon_count(), 1);
        assert_eq!(Mesh::builtin(BuiltinMesh::Sphere, 8), shapes::sphere(8));
        assert_eq!(Mesh::builtin(BuiltinMesh::Cube, 2).polygon_count(), 24);
    }
}
