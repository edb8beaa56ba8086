//! MikkTSpace tangents for normal maps, the rule glTF gives for meshes without `TANGENT`
//! (`bevy_mikktspace`, a port of the reference implementation, with no dependencies of its
//! own): one tangent per triangle corner, from the corners' positions, normals and texture
//! coordinates. The renderer's vertex buffers (`src/gpu/tangents.rs`) and the f64 reference
//! (`src/reference/`) both take their tangents from here, so the two turn normals in the same
//! frame. MikkTSpace reads values, not vertex indices (it welds corners whose position, normal
//! and coordinate agree), so the same corners in the same order give the same tangents however
//! the vertices are indexed.

use super::{Mesh, NormalWeighting};

/// What MikkTSpace reads of one corner: position, normal, texture coordinate (glTF's, v down).
pub type Corner = ([f32; 3], [f32; 3], [f32; 2]);

/// The tangent a corner gets where MikkTSpace gives none (only degenerate triangles around it):
/// +x, bitangent sign +1.
pub const DEFAULT_TANGENT: [f32; 4] = [1.0, 0.0, 0.0, 1.0];

/// The triangles MikkTSpace reads, corner `3 f + k` of face `f` from `corner`, and the tangent
/// of each corner as it writes them.
struct Triangles<F> {
    faces: usize,
    corner: F,
    tangents: Vec<[f32; 4]>,
}

impl<F: Fn(usize) -> Corner> bevy_mikktspace::Geometry for Triangles<F> {
    fn num_faces(&self) -> usize {
        self.faces
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        (self.corner)(face * 3 + vert).0
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        (self.corner)(face * 3 + vert).1
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        // MikkTSpace as the tools that write glTF's TANGENT run it: on v upward (1 − v), so that
        // a normal map's +y (green) is the image's up (glTF's texture coordinates run down).
        let [u, v] = (self.corner)(face * 3 + vert).2;
        [u, 1.0 - v]
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        if let Some(t) = tangent_space {
            self.tangents[face * 3 + vert] = t.tangent_encoded();
        }
    }
}

/// MikkTSpace's tangent of each corner of `faces` triangles, whose corner `i` (corner `k` of
/// triangle `i / 3`) `corner(i)` gives: xyz, and w the bitangent's sign (±1);
/// [`DEFAULT_TANGENT`] where it gives none.
#[must_use]
pub fn corner_tangents(faces: usize, corner: impl Fn(usize) -> Corner) -> Vec<[f32; 4]> {
    let mut t = Triangles {
        faces,
        corner,
        tangents: vec![DEFAULT_TANGENT; faces * 3],
    };
    // The only error is a mesh of more faces than MikkTSpace indexes; the default tangents stay.
    if bevy_mikktspace::generate_tangents(&mut t).is_err() {
        log::warn!("MikkTSpace could not take a mesh of {faces} triangles; normal maps on it use +x tangents");
    }
    t.tangents
}

/// The tangents of `mesh`'s smooth form as the renderer draws it with a normal map: each
/// triangle of [`Mesh::triangles`] (in that order) with its vertices' positions, their smooth
/// normals under `weighting`, and its corners' texture coordinates; one tangent per triangle
/// corner (`3 × triangle + k`). `None` where the mesh has no coordinate per corner.
#[must_use]
pub fn smooth_tangents(mesh: &Mesh, weighting: NormalWeighting) -> Option<Vec<[f32; 4]>> {
    let uvs = mesh
        .uvs
        .as_ref()
        .filter(|u| u.len() == mesh.corner_count())?;
    let normals = mesh.smooth_normals(weighting);
    // Each triangle's vertices and mesh corners, fanned from the polygon's first as
    // `Mesh::triangles` fans them.
    let mut corners = Vec::with_capacity(mesh.triangle_count() * 3);
    let mut at = 0u32;
    for polygon in mesh.polygons() {
        for k in 1..polygon.len().saturating_sub(1) {
            for j in [0, k, k + 1] {
                corners.push((polygon[j], at + j as u32));
            }
        }
        at += polygon.len() as u32;
    }
    Some(corner_tangents(corners.len() / 3, |i| {
        let (v, c) = corners[i];
        (
            mesh.positions[v as usize].to_array(),
            normals[v as usize].to_array(),
            uvs[c as usize].to_array(),
        )
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_mapped_straight_gets_the_u_direction_and_no_coordinates_none() {
        // The built-in plane lies in XZ facing +y, u along +x: every corner's tangent is +x.
        let mesh = crate::mesh::plane(2);
        let t = smooth_tangents(&mesh, NormalWeighting::default()).expect("coordinates");
        assert_eq!(t.len(), mesh.triangle_count() * 3);
        for [x, y, z, w] in t {
            assert!((x - 1.0).abs() < 1e-6 && y.abs() < 1e-6 && z.abs() < 1e-6);
            assert_eq!(w.abs(), 1.0);
        }
        let bare = Mesh::new(mesh.positions.clone(), mesh.polygons().map(<[u32]>::to_vec));
        assert!(smooth_tangents(&bare, NormalWeighting::default()).is_none());
    }
}
