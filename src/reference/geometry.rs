//! The scene's triangles as the GPU draws them, in f64 world space: each object's mesh loaded as
//! the renderer loads it, its positions (the mesh's f32 values) carried by `Transform::matrix()`,
//! the smooth form's averaged normals (the scene's weighting) and the faceted form's polygon
//! normal and centroid through the cofactor normal matrix, the vertex colours (flat: the
//! polygon's mean), the texture coordinates per corner (the smooth form splits at seams, so a
//! corner's coordinate is the one its vertex carries), and which faces are culled.

use glam::{DMat4, DVec2, DVec3, DVec4};

use super::ReferenceError;
use crate::lighting::Bvh;
use crate::mesh::{normals, Mesh};
use crate::scene::{Material, Object, Scene, ShadingMode};

/// One triangle of an object's mesh: its vertices, its corners (indices into the mesh's
/// per-corner data) and its polygon.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tri {
    pub v: [u32; 3],
    pub corners: [u32; 3],
    pub polygon: u32,
    /// Its index in its surface's `tris` (and `Mesh::triangles`).
    pub index: u32,
}

/// One object, ready to be hit and shaded.
#[derive(Debug, Clone)]
pub(crate) struct Surface {
    pub object: u32,
    pub material: Material,
    pub mode: ShadingMode,
    /// Back faces (the side the normals do not point to) are not drawn.
    pub cull_back: bool,
    /// The model matrix flips winding: the front face is clockwise on screen (the GPU's
    /// `object.facing`, which `shows_front` reads on culled and two-sided meshes alike).
    pub mirrored: bool,
    /// Gouraud lights back faces with the negated normal (`two_sided`); without it (a culled
    /// mesh) the back colour is the front's.
    pub two_sided: bool,
    pub positions: Vec<DVec3>,
    /// Smooth normals in world space (unit, or zero).
    pub normals: Vec<DVec3>,
    pub colors: Option<Vec<DVec3>>,
    pub uvs: Option<Vec<DVec2>>,
    /// With a normal map drawn (Phong, texture coordinates): per triangle corner (corner k of
    /// triangle i at `3 i + k`), MikkTSpace's tangent of the smooth form the GPU draws
    /// (`mesh::tangents`) carried as the vertex shader carries it: xyz through the model
    /// matrix and made unit, w (the bitangent's sign) turned where the model matrix mirrors.
    pub tangents: Option<Vec<DVec4>>,
    pub tris: Vec<Tri>,
    /// Per polygon: world normal (unit or zero), world centroid, mean vertex colour.
    pub poly_normal: Vec<DVec3>,
    pub poly_center: Vec<DVec3>,
    pub poly_color: Vec<DVec3>,
}

/// Every object of a scene and a hierarchy over all their triangles.
#[derive(Debug, Clone)]
pub(crate) struct World {
    pub surfaces: Vec<Surface>,
    /// Per global triangle id: (surface, triangle within it).
    pub owner: Vec<(u32, u32)>,
    pub bvh: Bvh,
}

/// `v / |v|`, or zero for a (near) zero vector (the shaders' `safe_normalize`).
pub(crate) fn safe_normalize(v: DVec3) -> DVec3 {
    let len = v.length();
    if len > 1e-30 && len.is_finite() {
        v / len
    } else {
        DVec3::ZERO
    }
}

/// Whether every undirected edge of `mesh` belongs to exactly two polygons (the GPU's
/// `is_closed`, written plainly).
fn is_closed(mesh: &Mesh) -> bool {
    let mut edges: Vec<(u32, u32)> = mesh
        .polygons()
        .flat_map(|p| {
            (0..p.len()).map(move |i| {
                let (a, b) = (p[i], p[(i + 1) % p.len()]);
                (a.min(b), a.max(b))
            })
        })
        .collect();
    if edges.is_empty() {
        return false;
    }
    edges.sort_unstable();
    edges.chunk_by(|a, b| a == b).all(|run| run.len() == 2)
}

/// Whether the eye may see `mesh`'s back faces: the mesh is open, squashed flat, or the eye lies
/// within its bounding sphere (the GPU's `back_faces_visible`).
fn back_faces_visible(scene: &Scene, object: &Object, mesh: &Mesh) -> bool {
    let t = &object.transform;
    if !is_closed(mesh) || t.scale.abs().min_element() == 0.0 {
        return true;
    }
    let (lo, hi) = mesh.positions.iter().fold(
        (
            glam::Vec3::splat(f32::INFINITY),
            glam::Vec3::splat(f32::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let center = (lo + hi) * 0.5;
    let radius = mesh
        .positions
        .iter()
        .map(|p| (*p - center).length())
        .fold(0.0, f32::max);
    let c = t.matrix().transform_point3(center.as_dvec3());
    scene.camera.eye.distance(c) <= f64::from(radius) * t.scale.abs().max_element() * 1.001
}

fn surface(scene: &Scene, index: usize, object: &Object) -> Result<Surface, ReferenceError> {
    let mesh = crate::import::mesh_of(&object.mesh, scene)
        .map_err(|e| ReferenceError::Mesh(e.to_string()))?;
    let material = *scene.material_of(object);
    let two_sided = material.double_sided && back_faces_visible(scene, object, &mesh);
    let cull_back = !two_sided;
    let model: DMat4 = object.transform.matrix();
    let normal_matrix = object.transform.normal_matrix();
    let mirrored = model.determinant() < 0.0;
    let positions: Vec<DVec3> = mesh
        .positions
        .iter()
        .map(|p| model.transform_point3(p.as_dvec3()))
        .collect();
    let normals = mesh
        .smooth_normals(scene.shading.normals)
        .iter()
        .map(|n| safe_normalize(normal_matrix * n.as_dvec3()))
        .collect();
    let colors = mesh
        .colors
        .as_ref()
        .map(|c| c.iter().map(|c| c.as_dvec3()).collect::<Vec<_>>());
    let uvs = mesh
        .uvs
        .as_ref()
        .filter(|u| u.len() == mesh.corner_count())
        .map(|u| u.iter().map(|u| u.as_dvec2()).collect());
    let normal_mapped = material.maps.normal.is_some()
        && uvs.is_some()
        && scene.mode_of(object) == ShadingMode::Phong;
    let tangents = normal_mapped
        .then(|| crate::mesh::tangents::smooth_tangents(&mesh, scene.shading.normals))
        .flatten()
        .map(|t| {
            let facing = if model.determinant() < 0.0 { -1.0 } else { 1.0 };
            t.iter()
                .map(|t| {
                    let xyz = model.transform_vector3(glam::Vec3::from_slice(t).as_dvec3());
                    safe_normalize(xyz).extend(f64::from(t[3]) * facing)
                })
                .collect()
        });
    let mut tris = Vec::with_capacity(mesh.triangle_count());
    let (mut poly_normal, mut poly_center, mut poly_color) = (vec![], vec![], vec![]);
    let mut at = 0u32;
    for (pi, polygon) in mesh.polygons().enumerate() {
        for k in 1..polygon.len().saturating_sub(1) {
            tris.push(Tri {
                v: [polygon[0], polygon[k], polygon[k + 1]],
                corners: [at, at + k as u32, at + k as u32 + 1],
                polygon: pi as u32,
                index: tris.len() as u32,
            });
        }
        // The faceted form holds the normal and centroid as f32 (FacetVertex).
        let n = normals::face_normal(&mesh.positions, polygon)
            .unwrap_or_default()
            .as_vec3()
            .as_dvec3();
        poly_normal.push(safe_normalize(normal_matrix * n));
        let c = normals::polygon_centroid(&mesh.positions, polygon)
            .as_vec3()
            .as_dvec3();
        poly_center.push(model.transform_point3(c));
        let mean = polygon
            .iter()
            .map(|&i| {
                mesh.colors
                    .as_ref()
                    .and_then(|c| c.get(i as usize))
                    .copied()
                    .unwrap_or(glam::Vec3::ONE)
            })
            .sum::<glam::Vec3>()
            / polygon.len().max(1) as f32;
        poly_color.push(mean.as_dvec3());
        at += polygon.len() as u32;
    }
    Ok(Surface {
        object: index as u32,
        mode: scene.mode_of(object),
        material,
        cull_back,
        mirrored,
        two_sided,
        positions,
        normals,
        colors,
        uvs,
        tangents,
        tris,
        poly_normal,
        poly_center,
        poly_color,
    })
}

impl World {
    /// Loads every object of `scene`.
    pub fn new(scene: &Scene) -> Result<Self, ReferenceError> {
        let mut surfaces = Vec::with_capacity(scene.objects.len());
        for (i, o) in scene.objects.iter().enumerate() {
            surfaces.push(surface(scene, i, o)?);
        }
        let mut owner = Vec::new();
        let mut triangles = Vec::new();
        for (si, s) in surfaces.iter().enumerate() {
            for (ti, t) in s.tris.iter().enumerate() {
                owner.push((si as u32, ti as u32));
                triangles.push(t.v.map(|v| s.positions[v as usize]));
            }
        }
        Ok(Self {
            surfaces,
            owner,
            bvh: Bvh::new(triangles),
        })
    }

    /// The surface and triangle of global triangle `id`.
    pub fn triangle(&self, id: u32) -> (&Surface, &Tri) {
        let (s, t) = self.owner[id as usize];
        let s = &self.surfaces[s as usize];
        (s, &s.tris[t as usize])
    }

    /// The three world positions of global triangle `id`.
    pub fn corners(&self, id: u32) -> [DVec3; 3] {
        let (s, t) = self.triangle(id);
        t.v.map(|v| s.positions[v as usize])
    }
}
