//! Transforms baked into meshes: one object's mesh moved to world space ([`bake`]), and a whole
//! scene merged into one mesh ([`merge_scene`], what [`super::load_file`] returns). Both carry
//! every attribute a mesh has: per vertex the normals and colours, per polygon corner the
//! texture coordinates.

use glam::{DMat3, DMat4, DVec3, Vec2, Vec3};

use crate::mesh::Mesh;
use crate::scene::{cofactor_normal_matrix, MeshSource, NormalWeighting, Scene};

/// `mesh` with `m` applied: positions by `m`, supplied normals by its cofactor matrix
/// (renormalised), and every polygon's winding reversed when `m` mirrors (negative determinant),
/// so that front faces stay counter-clockwise and face normals stay outward. Colours are kept;
/// texture coordinates are kept with their corners (reversed with the winding).
#[must_use]
pub(crate) fn bake(mesh: &Mesh, m: DMat4) -> Mesh {
    let positions: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| m.transform_point3(p.as_dvec3()).as_vec3())
        .collect();
    let normal_matrix = cofactor_normal_matrix(DMat3::from_mat4(m));
    let mirrors = m.determinant() < 0.0;
    let polygons = mesh.polygons().map(|p| wound(p, mirrors));
    let mut out = Mesh::new(positions, polygons);
    out.normals = mesh.normals.as_ref().map(|n| {
        n.iter()
            .map(|v| {
                (normal_matrix * v.as_dvec3())
                    .try_normalize()
                    .unwrap_or(DVec3::Y)
                    .as_vec3()
            })
            .collect()
    });
    out.colors.clone_from(&mesh.colors);
    // Each corner's coordinate follows its corner through the same reordering.
    out.uvs = mesh.uvs.as_ref().map(|_| {
        (0..mesh.polygon_count())
            .flat_map(|i| wound(mesh.polygon_uvs(i).unwrap_or_default(), mirrors))
            .collect()
    });
    out
}

/// One polygon's corners (indices or their attributes) in the baked winding: as they are, or,
/// under a mirroring matrix, with the first kept first (fan triangulation starts there) and
/// the rest reversed.
fn wound<T: Clone>(corners: &[T], mirrors: bool) -> Vec<T> {
    let mut corners = corners.to_vec();
    if mirrors && corners.len() > 1 {
        corners[1..].reverse();
    }
    corners
}

/// Every object of `scene` in one mesh in world space, transforms baked in: positions by the
/// object's matrix, supplied normals by its cofactor matrix (renormalised), and the winding of
/// every polygon reversed under a mirroring transform.
/// Supplied normals are kept when every object has them, dropped (left to the renderer's
/// averaging) when none has, and averaged for the objects without them otherwise. Vertex colours
/// are kept, white for objects without. Texture coordinates are kept when any object has them,
/// (0, 0) at the corners of objects without (a map there samples one texel; a warning says so).
///
/// # Errors
/// A message when an object's mesh file cannot be read or the result would overflow a mesh.
///
/// ```
/// let mut scene = shade::Scene::demo();
/// let mesh = shade::import::merge_scene(&scene).unwrap();
/// assert!(mesh.polygon_count() > 6);
/// scene.objects.clear();
/// assert_eq!(shade::import::merge_scene(&scene).unwrap().polygon_count(), 0);
/// ```
pub fn merge_scene(scene: &Scene) -> Result<Mesh, String> {
    let mut parts = Vec::with_capacity(scene.objects.len());
    for object in &scene.objects {
        let mesh = match &object.mesh {
            MeshSource::Shared(shared) => std::borrow::Cow::Borrowed(&*shared.0),
            MeshSource::Builtin { shape, segments } => {
                std::borrow::Cow::Owned(Mesh::builtin(*shape, *segments))
            }
            MeshSource::File(path) => {
                std::borrow::Cow::Owned(super::load_file(path).map_err(|e| e.to_string())?)
            }
        };
        parts.push(bake(&mesh, object.transform.matrix()));
    }
    let all_normals = parts.iter().all(|m| m.normals.is_some());
    let any_normals = parts.iter().any(|m| m.normals.is_some());
    let any_colors = parts.iter().any(|m| m.colors.is_some());
    let any_uvs = parts.iter().any(|m| m.uvs.is_some());
    let total: usize = parts.iter().map(Mesh::vertex_count).sum();
    if u32::try_from(total).is_err() {
        return Err(format!("{total} vertices do not fit in one mesh"));
    }
    let mut positions = Vec::with_capacity(total);
    let mut normals = Vec::with_capacity(if any_normals { total } else { 0 });
    let mut colors = Vec::with_capacity(if any_colors { total } else { 0 });
    let corners: usize = parts.iter().map(Mesh::corner_count).sum();
    let mut uvs = Vec::with_capacity(if any_uvs { corners } else { 0 });
    let mut polygons: Vec<Vec<u32>> = Vec::new();
    for part in &parts {
        let base = positions.len() as u32;
        positions.extend_from_slice(&part.positions);
        if any_normals {
            match &part.normals {
                Some(n) => normals.extend_from_slice(n),
                None => normals.extend(part.smooth_normals(NormalWeighting::Average)),
            }
        }
        if any_colors {
            match &part.colors {
                Some(c) => colors.extend_from_slice(c),
                None => colors.extend(std::iter::repeat_n(Vec3::ONE, part.vertex_count())),
            }
        }
        if any_uvs {
            match &part.uvs {
                Some(c) => uvs.extend_from_slice(c),
                None => uvs.extend(std::iter::repeat_n(Vec2::ZERO, part.corner_count())),
            }
        }
        polygons.extend(
            part.polygons()
                .map(|p| p.iter().map(|&i| base + i).collect()),
        );
    }
    let mut mesh = Mesh::new(positions, polygons);
    if any_normals {
        if !all_normals {
            log::info!("merging meshes with and without normals: averaged the missing ones");
        }
        mesh.normals = Some(normals);
    }
    if any_colors {
        mesh.colors = Some(colors);
    }
    if any_uvs {
        let bare = parts.iter().filter(|m| m.uvs.is_none()).count();
        if bare > 0 {
            log::warn!(
                "{bare} of {} parts have no texture coordinates: they get (0, 0), so a map on \
                 this mesh draws one texel over them",
                parts.len()
            );
        }
        mesh.uvs = Some(uvs);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirroring_flips_winding_and_keeps_normals_outward() {
        let tri = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], [[0u32, 1, 2]])
            .with_normals(vec![Vec3::Z; 3]);
        let mirrored = bake(&tri, DMat4::from_scale(DVec3::new(1.0, 1.0, -1.0)));
        assert_eq!(mirrored.polygon(0), &[0, 2, 1]);
        assert_eq!(mirrored.normals.as_ref().unwrap()[0], -Vec3::Z);
        let flipped_x = bake(&tri, DMat4::from_scale(DVec3::new(-2.0, 1.0, 1.0)));
        assert_eq!(flipped_x.polygon(0), &[0, 2, 1]);
        // Face normal from the new winding agrees with the carried normal.
        let face = crate::mesh::face_normal(&flipped_x.positions, flipped_x.polygon(0)).unwrap();
        assert!((face - DVec3::Z).length() < 1e-6, "{face}");
        assert_eq!(flipped_x.normals.as_ref().unwrap()[0], Vec3::Z);
    }

    /// A triangle and a quad, each corner's coordinate telling which corner it is.
    fn textured() -> Mesh {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let uvs = (0..7).map(|i| Vec2::new(i as f32, 0.5)).collect();
        Mesh::new(p, [vec![0u32, 1, 2], vec![0, 1, 2, 3]]).with_corner_uvs(uvs)
    }

    #[test]
    fn baking_keeps_each_corners_texture_coordinate() {
        let mesh = textured();
        let moved = bake(&mesh, DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0)));
        assert_eq!(moved.uvs, mesh.uvs);
        // Mirrored, the winding is reversed after the first corner and the coordinates follow
        // their corners.
        let mirrored = bake(&mesh, DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0)));
        assert_eq!(mirrored.polygon(1), &[0, 3, 2, 1]);
        let u = |m: &Mesh, i| {
            m.polygon_uvs(i)
                .unwrap()
                .iter()
                .map(|c| c.x)
                .collect::<Vec<_>>()
        };
        assert_eq!(u(&mirrored, 0), [0.0, 2.0, 1.0]);
        assert_eq!(u(&mirrored, 1), [3.0, 6.0, 5.0, 4.0]);
        assert_eq!(mirrored.validate(), Ok(()));
    }

    #[test]
    fn merging_keeps_texture_coordinates_and_fills_the_missing_ones() {
        use crate::scene::{Object, SharedMesh};
        let mut scene = Scene::default();
        let object = |mesh: Mesh| Object {
            mesh: MeshSource::Shared(SharedMesh::new(mesh)),
            material: 0,
            transform: crate::scene::Transform::default(),
            shading: None,
        };
        scene.objects = vec![object(textured())];
        let one = merge_scene(&scene).unwrap();
        assert_eq!(one.uvs, textured().uvs);
        // A second object without coordinates gets (0, 0) at each of its 3 corners.
        let bare = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], [[0u32, 1, 2]]);
        scene.objects.push(object(bare.clone()));
        let two = merge_scene(&scene).unwrap();
        let mut expected = textured().uvs.unwrap();
        expected.extend([Vec2::ZERO; 3]);
        assert_eq!(two.uvs, Some(expected));
        assert_eq!(two.validate(), Ok(()));
        // None has them: none are made up.
        scene.objects = vec![object(bare)];
        assert_eq!(merge_scene(&scene).unwrap().uvs, None);
    }

    #[test]
    fn shear_uses_the_inverse_transpose() {
        let tri = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Z], [[0u32, 2, 1]])
            .with_normals(vec![Vec3::Y; 3]);
        let shear = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        let out = bake(&tri, shear);
        let expected = (DMat3::from_mat4(shear).inverse().transpose() * DVec3::Y).normalize();
        let got = out.normals.as_ref().unwrap()[0].as_dvec3();
        assert!((got - expected).length() < 1e-6, "{got} vs {expected}");
    }
}
