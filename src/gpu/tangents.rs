//! The tangents of a smooth mesh's vertices for normal maps: MikkTSpace, the rule glTF gives for
//! meshes without `TANGENT` (`bevy_mikktspace`, a port of the reference implementation), over
//! the vertices split at texture seams, with the normals the renderer draws. `TANGENT` itself
//! is not read: MikkTSpace over the same normals and coordinates gives what the exporters wrote.

use super::uniforms::SmoothVertex;

/// The triangles of `indices` over `vertices` with coordinates `uvs`, as MikkTSpace reads them,
/// and the tangent of each vertex as it writes them.
struct Triangles<'a> {
    vertices: &'a [SmoothVertex],
    uvs: &'a [[f32; 2]],
    indices: &'a [u32],
    tangents: Vec<[f32; 4]>,
}

impl Triangles<'_> {
    fn at(&self, face: usize, vert: usize) -> usize {
        self.indices[face * 3 + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Triangles<'_> {
    fn num_faces(&self) -> usize {
        self.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.vertices[self.at(face, vert)].position
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.vertices[self.at(face, vert)].normal
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        // MikkTSpace as the tools that write glTF's TANGENT run it: on v upward (1 − v), so that
        // a normal map's +y (green) is the image's up (glTF's texture coordinates run down).
        let [u, v] = self.uvs[self.at(face, vert)];
        [u, 1.0 - v]
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        if let Some(t) = tangent_space {
            let i = self.at(face, vert);
            self.tangents[i] = t.tangent_encoded();
        }
    }
}

/// The MikkTSpace tangent of each vertex (xyz, and w the bitangent's sign, ±1): corners that
/// share a vertex share its position, normal and coordinates, so MikkTSpace gives them one
/// tangent. A vertex it gives none (only degenerate triangles around it) gets +x, sign +1.
#[must_use]
pub(crate) fn mikktspace(
    vertices: &[SmoothVertex],
    uvs: &[[f32; 2]],
    indices: &[u32],
) -> Vec<[f32; 4]> {
    let mut t = Triangles {
        vertices,
        uvs,
        indices,
        tangents: vec![[1.0, 0.0, 0.0, 1.0]; vertices.len()],
    };
    // The only error is a mesh of more faces than MikkTSpace indexes; the default tangents stay.
    if bevy_mikktspace::generate_tangents(&mut t).is_err() {
        log::warn!(
            "MikkTSpace could not take a mesh of {} triangles; normal maps on it use +x tangents",
            indices.len() / 3
        );
    }
    t.tangents
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_mapped_straight_gets_the_u_direction() {
        // A unit quad in XY facing +z, u along +x and v down (glTF's v).
        let v = |x: f32, y: f32| SmoothVertex {
            position: [x, y, 0.0],
            normal: [0.0, 0.0, 1.0],
        };
        let vertices = [v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)];
        let uvs = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
        let t = mikktspace(&vertices, &uvs, &[0, 1, 2, 0, 2, 3]);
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
}
