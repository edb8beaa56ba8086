//! The tangents of a smooth mesh's vertices for normal maps: MikkTSpace
//! (`crate::mesh::tangents`, which the f64 reference uses too), over the vertices split at
//! texture seams, with the normals the renderer draws. `TANGENT` itself is not read (the import
//! names it where a file has it).

use super::uniforms::SmoothVertex;
use crate::mesh::tangents::corner_tangents;

/// The smooth form with tangents: MikkTSpace's tangent of every corner (xyz, and w the
/// bitangent's sign, ±1), and each vertex split where its corners got different tangents (a
/// mirrored seam: coordinates shared across a mirror line, the bitangent's sign opposite). A
/// corner MikkTSpace gives none (only degenerate triangles around it) gets
/// `mesh::tangents::DEFAULT_TANGENT`. Takes and returns the vertices, their coordinates, the
/// triangle indices and each vertex's position index, with the tangents.
#[must_use]
pub(crate) fn split_by_tangents(form: SmoothForm) -> (SmoothForm, Vec<[f32; 4]>) {
    let SmoothForm {
        vertices,
        uvs,
        indices,
        origin,
    } = form;
    let corners = corner_tangents(indices.len() / 3, |i| {
        let k = indices[i] as usize;
        (vertices[k].position, vertices[k].normal, uvs[k])
    });
    let mut seen: std::collections::HashMap<(u32, [u32; 4]), u32> =
        std::collections::HashMap::with_capacity(vertices.len());
    let (mut v, mut c, mut o, mut tangents) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut out = Vec::with_capacity(indices.len());
    for (&i, tangent) in indices.iter().zip(&corners) {
        let key = (i, tangent.map(f32::to_bits));
        let index = *seen.entry(key).or_insert_with(|| {
            v.push(vertices[i as usize]);
            c.push(uvs[i as usize]);
            o.push(origin[i as usize]);
            tangents.push(*tangent);
            v.len() as u32 - 1
        });
        out.push(index);
    }
    let form = SmoothForm {
        vertices: v,
        uvs: c,
        indices: out,
        origin: o,
    };
    (form, tangents)
}

/// A smooth form split at texture seams: its vertices, their coordinates, the triangle indices
/// and each vertex's position index (`smooth_vertices_with_uvs`).
pub(crate) struct SmoothForm {
    pub vertices: Vec<SmoothVertex>,
    pub uvs: Vec<[f32; 2]>,
    pub indices: Vec<u32>,
    pub origin: Vec<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mirrored_seam_splits_its_vertices() {
        // Two quads side by side sharing the middle edge's coordinates (u = 1 there on both):
        // the right one mirrors the left in u, so its tangents point the other way.
        let v = |x: f32, y: f32| SmoothVertex {
            position: [x, y, 0.0],
            normal: [0.0, 0.0, 1.0],
        };
        let vertices = vec![
            v(-1.0, -1.0),
            v(0.0, -1.0),
            v(0.0, 1.0),
            v(-1.0, 1.0),
            v(1.0, -1.0),
            v(1.0, 1.0),
        ];
        let uvs = vec![
            [0.0, 1.0],
            [1.0, 1.0],
            [1.0, 0.0],
            [0.0, 0.0],
            [0.0, 1.0],
            [0.0, 0.0],
        ];
        let indices = vec![0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2];
        let (f, t) = split_by_tangents(SmoothForm {
            vertices,
            uvs,
            indices,
            origin: (0..6).collect(),
        });
        let (v, i, origin) = (f.vertices, f.indices, f.origin);
        assert_eq!(v.len(), 8, "the two middle vertices are split");
        for (corner, &index) in i.iter().enumerate() {
            let x = t[index as usize][0];
            assert_eq!(x, if corner < 6 { 1.0 } else { -1.0 }, "corner {corner}");
        }
        assert_eq!(origin.len(), 8);
    }

    #[test]
    fn a_quad_mapped_straight_gets_the_u_direction() {
        // A unit quad in XY facing +z, u along +x and v down (glTF's v).
        let v = |x: f32, y: f32| SmoothVertex {
            position: [x, y, 0.0],
            normal: [0.0, 0.0, 1.0],
        };
        let vertices = [v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)];
        let uvs = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
        let (f, t) = split_by_tangents(SmoothForm {
            vertices: vertices.to_vec(),
            uvs: uvs.to_vec(),
            indices: vec![0, 1, 2, 0, 2, 3],
            origin: vec![0, 1, 2, 3],
        });
        assert_eq!(
            (f.vertices.len(), f.indices.len()),
            (4, 6),
            "one tangent a vertex: no split"
        );
        for tangent in t {
            let [x, y, z, w] = tangent;
            assert!(
                (x - 1.0).abs() < 1e-6 && y.abs() < 1e-6 && z.abs() < 1e-6,
                "{tangent:?}"
            );
            // The image's up is +y here: the bitangent n × t = +y, sign +1.
            assert_eq!(w, 1.0, "{tangent:?}");
        }
    }

    #[test]
    fn the_references_corner_tangents_are_the_vertex_buffers() {
        // The f64 reference takes `mesh::tangents::smooth_tangents` per triangle corner; the
        // renderer's split vertices must carry the same tangent at every corner, on a mesh
        // with seams (the sphere's) and another weighting.
        use crate::mesh::tangents::smooth_tangents;
        use crate::mesh::NormalWeighting;
        for (mesh, weighting) in [
            (crate::mesh::sphere(12), NormalWeighting::default()),
            (crate::mesh::torus(10), NormalWeighting::Area),
        ] {
            let (v, uvs, indices, origin) =
                super::super::mesh_buffers::smooth_vertices_with_uvs(&mesh, weighting);
            let (f, t) = split_by_tangents(SmoothForm {
                vertices: v,
                uvs,
                indices,
                origin,
            });
            let corners = smooth_tangents(&mesh, weighting).expect("the mesh has coordinates");
            assert_eq!(corners.len(), f.indices.len());
            for (corner, &index) in f.indices.iter().enumerate() {
                assert_eq!(t[index as usize], corners[corner], "corner {corner}");
            }
        }
    }
}
