//! The built-in meshes of scene files: which shapes there are and what each costs.

/// The built-in meshes, all centred at the origin.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BuiltinMesh {
    /// Cube from -1 to 1; each face split into `segments`² quads.
    Cube,
    /// UV sphere of radius 1 around +y: `segments` around the axis, `segments / 2` rings.
    Sphere,
    /// Torus around +y with major radius 1 and minor radius 0.4: `segments` around the axis and
    /// `segments / 2` around the tube.
    Torus,
    /// Plane 2×2 in XZ facing +y, split into `segments`² quads.
    Plane,
}

impl BuiltinMesh {
    /// The default tessellation of this mesh.
    #[must_use]
    pub fn default_segments(self) -> u32 {
        match self {
            BuiltinMesh::Cube | BuiltinMesh::Plane => 1,
            BuiltinMesh::Sphere | BuiltinMesh::Torus => 32,
        }
    }

    /// The smallest tessellation that gives a closed, non-degenerate mesh.
    #[must_use]
    pub fn min_segments(self) -> u32 {
        match self {
            BuiltinMesh::Cube | BuiltinMesh::Plane => 1,
            BuiltinMesh::Sphere | BuiltinMesh::Torus => 3,
        }
    }

    /// The vertices and triangles of this mesh at `segments` (exactly what
    /// [`Mesh::builtin`](super::Mesh::builtin) builds), without building it.
    #[must_use]
    pub fn counts(self, segments: u32) -> (u64, u64) {
        let s = u64::from(segments.max(self.min_segments()));
        match self {
            BuiltinMesh::Cube => (6 * (s + 1) * (s + 1), 12 * s * s),
            BuiltinMesh::Plane => ((s + 1) * (s + 1), 2 * s * s),
            BuiltinMesh::Sphere => {
                let rings = (s / 2).max(2);
                (s * (rings - 1) + 2, 2 * s * (rings - 1))
            }
            BuiltinMesh::Torus => {
                let tube = (s / 2).max(3);
                (s * tube, 2 * s * tube)
            }
        }
    }

    /// The name used in scene files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            BuiltinMesh::Cube => "cube",
            BuiltinMesh::Sphere => "sphere",
            BuiltinMesh::Torus => "torus",
            BuiltinMesh::Plane => "plane",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;

    #[test]
    fn counts_are_what_the_builder_builds() {
        for shape in [
            BuiltinMesh::Cube,
            BuiltinMesh::Sphere,
            BuiltinMesh::Torus,
            BuiltinMesh::Plane,
        ] {
            for segments in [0, 1, 2, 3, 4, 7, 16] {
                let mesh = Mesh::builtin(shape, segments);
                assert_eq!(
                    shape.counts(segments),
                    (mesh.vertex_count() as u64, mesh.triangle_count() as u64),
                    "{} at {segments}",
                    shape.name()
                );
            }
        }
    }

    #[test]
    fn defaults_minimums_and_names() {
        let shapes = [
            BuiltinMesh::Cube,
            BuiltinMesh::Sphere,
            BuiltinMesh::Torus,
            BuiltinMesh::Plane,
        ];
        assert_eq!(shapes.map(BuiltinMesh::default_segments), [1, 32, 32, 1]);
        assert_eq!(shapes.map(BuiltinMesh::min_segments), [1, 3, 3, 1]);
        assert_eq!(
            shapes.map(BuiltinMesh::name),
            ["cube", "sphere", "torus", "plane"]
        );
    }
}
