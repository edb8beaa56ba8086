//! Meshes on the GPU: the smooth form (shared vertices with averaged normals, for Gouraud and
//! Phong) and the faceted form (each polygon's own vertices carrying its normal and centroid, for
//! flat shading). Only the forms that some object of the scene uses are built.

use super::error::RenderError;
use super::mesh_origin::shift;
use super::uniforms::{arr, FacetVertex, SmoothVertex};
use crate::mesh::{locality, normals, Mesh};
use crate::scene::{MeshSource, NormalWeighting, Scene};

/// The mesh of `source`; model files are read within `scene`'s limits and root.
///
/// # Errors
/// [`RenderError::Mesh`] if the mesh cannot be read or is invalid.
pub(crate) fn load_mesh<'a>(
    source: &'a MeshSource,
    scene: &Scene,
) -> Result<std::borrow::Cow<'a, Mesh>, RenderError> {
    // An in-memory mesh is checked here: a model file's import checks its own.
    if let MeshSource::Shared(mesh) = source {
        mesh.0.validate().map_err(|e| RenderError::Mesh {
            source_name: "in-memory mesh".into(),
            message: e.to_string(),
        })?;
        if mesh.0.polygon_count() == 0 {
            return Err(RenderError::Mesh {
                source_name: "in-memory mesh".into(),
                message: "the mesh has no polygons".into(),
            });
        }
    }
    crate::import::mesh_of(source, scene).map_err(|e| RenderError::Mesh {
        source_name: match source {
            MeshSource::File(path) => path.display().to_string(),
            _ => "in-memory mesh".into(),
        },
        message: e.to_string(),
    })
}

/// Which forms of a mesh are built: the smooth one (shared vertices with averaged normals, for
/// Gouraud, Phong and a user's shader) and the faceted one (each polygon's own vertices, for flat
/// shading).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Forms {
    /// The smooth form.
    pub smooth: bool,
    /// The faceted form.
    pub faceted: bool,
}

/// One vertex and one index buffer.
#[derive(Debug)]
pub struct IndexedBuffers {
    /// Vertex buffer.
    pub vertices: wgpu::Buffer,
    /// `u32` index buffer (triangle list).
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// Vertex colours (`[f32; 3]` per vertex, slot 1), if the mesh has them.
    pub colors: Option<wgpu::Buffer>,
    /// Texture coordinates (`[f32; 2]` per vertex, the slot after the colours), if the mesh
    /// has them and some object draws it with a texture map.
    pub uvs: Option<wgpu::Buffer>,
    /// MikkTSpace tangents (`[f32; 4]` per vertex, the slot after the coordinates), if some
    /// object draws the smooth form with a normal map.
    pub tangents: Option<wgpu::Buffer>,
}

/// What the renderer needs to know of a mesh's shape.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshInfo {
    /// Every edge is shared by exactly two polygons: from outside, no back face can be seen.
    pub closed: bool,
    /// Centre of the model-space bounding box.
    pub center: glam::Vec3,
    /// Radius of the model-space bounding sphere around `center`.
    pub radius: f32,
    /// Half the sides of the model-space bounding box around `center`.
    pub half_extent: glam::Vec3,
    /// Triangles drawn per instance.
    pub triangles: u32,
    /// It has vertex colours.
    pub has_colors: bool,
    /// It has texture coordinates.
    pub has_uvs: bool,
    /// Every triangle's three smooth (vertex) normals point to the side its winding faces
    /// (a positive dot product with its geometric normal, with margin): an interpolated normal
    /// then never vanishes nor turns away from a front face, so a Phong fragment of a front face
    /// needs no geometric-normal fallback. Measured by [`MeshInfo::of_smooth`] and when the
    /// smooth form is uploaded; `false` from [`MeshInfo::of`].
    pub normals_face_out: bool,
    /// The origin its vertices are uploaded relative to (`mesh_origin::upload_origin`): zero
    /// unless the mesh lies far from the model-space origin; the object's model matrix is
    /// `mesh_origin::placed` by it.
    pub origin: glam::Vec3,
}

impl MeshInfo {
    /// [`MeshInfo::of`] with [`normals_face_out`](Self::normals_face_out) measured on the
    /// smooth normals averaged with `weighting`, as the renderer uploads them.
    #[must_use]
    pub fn of_smooth(mesh: &Mesh, weighting: NormalWeighting) -> Self {
        let (v, i) = smooth_vertices(mesh, weighting);
        Self {
            normals_face_out: normals_agree(&v, &i),
            ..Self::of(mesh)
        }
    }

    /// Measures `mesh`'s shape (not its normals).
    #[must_use]
    pub fn of(mesh: &Mesh) -> Self {
        let (lo, hi) = mesh.positions.iter().fold(
            (
                glam::Vec3::splat(f32::INFINITY),
                glam::Vec3::splat(f32::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let center = if mesh.positions.is_empty() {
            glam::Vec3::ZERO
        } else {
            (lo + hi) * 0.5
        };
        let radius = mesh
            .positions
            .iter()
            .map(|p| (*p - center).length())
            .fold(0.0, f32::max);
        Self {
            closed: is_closed(mesh),
            center,
            radius,
            half_extent: if mesh.positions.is_empty() {
                glam::Vec3::ZERO
            } else {
                (hi - lo) * 0.5
            },
            triangles: mesh.triangle_count() as u32,
            has_colors: mesh.colors.is_some(),
            has_uvs: mesh.uvs.is_some(),
            normals_face_out: false,
            origin: super::mesh_origin::origin_of_range(lo, hi),
        }
    }
}

/// Whether every undirected edge of `mesh` belongs to exactly two polygons.
///
/// Edges are bucketed by their smaller vertex (a counting sort, linear in the mesh) and only
/// each vertex's few neighbours are sorted: for the million-triangle benchmark sphere, a hash map
/// of edges had been 29 % of the whole cold render.
#[must_use]
pub fn is_closed(mesh: &Mesh) -> bool {
    let edges = || {
        mesh.polygons().flat_map(|p| {
            (0..p.len()).map(move |i| {
                let (a, b) = (p[i], p[(i + 1) % p.len()]);
                (a.min(b) as usize, a.max(b))
            })
        })
    };
    let vertices = mesh.positions.len();
    let mut start = vec![0usize; vertices + 1];
    for (a, _) in edges() {
        match start.get_mut(a + 1) {
            Some(n) => *n += 1,
            None => return false, // an index past the vertices: not a valid closed mesh
        }
    }
    for i in 0..vertices {
        start[i + 1] += start[i];
    }
    if start[vertices] == 0 {
        return false;
    }
    let mut fill = start.clone();
    let mut others = vec![0u32; start[vertices]];
    for (a, b) in edges() {
        others[fill[a]] = b;
        fill[a] += 1;
    }
    start.windows(2).all(|w| {
        let bucket = &mut others[w[0]..w[1]];
        bucket.sort_unstable();
        bucket.chunk_by(|x, y| x == y).all(|run| run.len() == 2)
    })
}

/// A mesh uploaded in the forms the scene needs.
#[derive(Debug, Default)]
pub struct GpuMesh {
    /// Smooth form, if any object draws it with Gouraud or Phong shading.
    pub smooth: Option<IndexedBuffers>,
    /// Faceted form, if any object draws it flat.
    pub faceted: Option<IndexedBuffers>,
    /// Its shape.
    pub info: MeshInfo,
}

/// Vertices and triangle indices of the smooth form.
#[must_use]
pub fn smooth_vertices(mesh: &Mesh, weighting: NormalWeighting) -> (Vec<SmoothVertex>, Vec<u32>) {
    let normals = mesh.smooth_normals(weighting);
    let vertices = mesh
        .positions
        .iter()
        .zip(&normals)
        .map(|(p, n)| SmoothVertex {
            position: arr(*p),
            normal: arr(*n),
        })
        .collect();
    let indices = mesh.triangles().flatten().collect();
    (vertices, indices)
}

/// The smooth form with texture coordinates: a vertex for each distinct (position, texture
/// coordinate) pair, so that seams (a vertex with other coordinates in other polygons) split,
/// while normals and colours stay those of the position (averaged across the seam). Returns the
/// vertices, their coordinates, the triangle indices and, for each new vertex, its position's
/// index.
#[must_use]
pub fn smooth_vertices_with_uvs(
    mesh: &Mesh,
    weighting: NormalWeighting,
) -> (Vec<SmoothVertex>, Vec<[f32; 2]>, Vec<u32>, Vec<u32>) {
    let (base, base_indices) = smooth_vertices(mesh, weighting);
    let Some(uvs) = mesh.uvs.as_ref().filter(|u| u.len() == mesh.corner_count()) else {
        let origin = (0..base.len() as u32).collect();
        let coords = vec![[0.0; 2]; base.len()];
        return (base, coords, base_indices, origin);
    };
    let mut seen: std::collections::HashMap<(u32, [u32; 2]), u32> =
        std::collections::HashMap::with_capacity(mesh.vertex_count());
    let (mut vertices, mut coords, mut origin) = (Vec::new(), Vec::new(), Vec::new());
    let mut corners = Vec::with_capacity(mesh.corner_count());
    for (&p, uv) in mesh.polygons().flatten().zip(uvs) {
        let key = (p, [uv.x.to_bits(), uv.y.to_bits()]);
        let index = *seen.entry(key).or_insert_with(|| {
            vertices.push(base[p as usize]);
            coords.push(uv.to_array());
            origin.push(p);
            vertices.len() as u32 - 1
        });
        corners.push(index);
    }
    let mut indices = Vec::with_capacity(mesh.triangle_count() * 3);
    let mut at = 0usize;
    for polygon in mesh.polygons() {
        let c = &corners[at..at + polygon.len()];
        for k in 1..c.len() - 1 {
            indices.extend_from_slice(&[c[0], c[k], c[k + 1]]);
        }
        at += polygon.len();
    }
    (vertices, coords, indices, origin)
}

/// The colour of each faceted vertex: its polygon's mean vertex colour.
#[must_use]
pub fn facet_colors(mesh: &Mesh, colors: &[glam::Vec3]) -> Vec<[f32; 3]> {
    let mut out = Vec::new();
    for polygon in mesh.polygons() {
        let sum: glam::Vec3 = polygon
            .iter()
            .map(|&i| colors.get(i as usize).copied().unwrap_or(glam::Vec3::ONE))
            .sum();
        let mean = (sum / polygon.len() as f32).to_array();
        out.extend(std::iter::repeat_n(mean, polygon.len()));
    }
    out
}

/// Vertices and triangle indices of the faceted form.
#[must_use]
pub fn facet_vertices(mesh: &Mesh) -> (Vec<FacetVertex>, Vec<u32>) {
    let mut vertices = Vec::with_capacity(mesh.polygons().map(<[u32]>::len).sum());
    let mut indices = Vec::with_capacity(mesh.triangle_count() * 3);
    for polygon in mesh.polygons() {
        let normal = normals::face_normal(&mesh.positions, polygon).unwrap_or_default();
        let center = normals::polygon_centroid(&mesh.positions, polygon);
        let base = vertices.len() as u32;
        for &i in polygon {
            vertices.push(FacetVertex {
                position: arr(mesh.positions[i as usize]),
                face_normal: normal.as_vec3().to_array(),
                face_center: center.as_vec3().to_array(),
            });
        }
        for k in 1..polygon.len() as u32 - 1 {
            indices.extend_from_slice(&[base, base + k, base + k + 1]);
        }
    }
    (vertices, indices)
}

/// The smooth form reordered for vertex reuse when its own order reuses vertices poorly
/// ([`locality::needs_reordering`]): triangles along a Morton curve, vertices renumbered by
/// first use (vertex colours with them). Well-ordered meshes come back unchanged.
fn in_draw_order(
    positions: &[glam::Vec3],
    vertices: Vec<SmoothVertex>,
    indices: Vec<u32>,
    colors: Option<Vec<[f32; 3]>>,
) -> (Vec<SmoothVertex>, Vec<u32>, Option<Vec<[f32; 3]>>) {
    let mut triangles: Vec<[u32; 3]> = indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    if !locality::needs_reordering(&triangles) {
        return (vertices, indices, colors);
    }
    locality::spatial_order(&mut triangles, positions);
    let old = locality::first_use_order(&mut triangles, vertices.len());
    let pick = |o: &u32| vertices[*o as usize];
    let reordered = old.iter().map(pick).collect();
    let colors = colors.map(|c| old.iter().map(|o| c[*o as usize]).collect());
    (reordered, triangles.concat(), colors)
}

/// A buffer holding `contents`, written through the queue. Not `create_buffer_init`: that maps
/// the buffer at creation and panics inside wgpu when the device is already lost; a write to a
/// lost device is an error the caller's error scope or handler sees.
pub(crate) fn buffer_with(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (contents.len() as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT),
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    if !contents.is_empty() {
        queue.write_buffer(&buffer, 0, contents);
    }
    buffer
}

/// Vertex colours, texture coordinates and tangents, each if the form has them.
type Extras = (
    Option<Vec<[f32; 3]>>,
    Option<Vec<[f32; 2]>>,
    Option<Vec<[f32; 4]>>,
);

fn upload<V: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    v: &[V],
    i: &[u32],
    (colors, uvs, tangents): Extras,
) -> IndexedBuffers {
    let vertex = wgpu::BufferUsages::VERTEX;
    IndexedBuffers {
        colors: colors.map(|c| buffer_with(device, queue, label, bytemuck::cast_slice(&c), vertex)),
        uvs: uvs.map(|c| buffer_with(device, queue, label, bytemuck::cast_slice(&c), vertex)),
        tangents: tangents
            .map(|c| buffer_with(device, queue, label, bytemuck::cast_slice(&c), vertex)),
        vertices: buffer_with(device, queue, label, bytemuck::cast_slice(v), vertex),
        indices: buffer_with(
            device,
            queue,
            label,
            bytemuck::cast_slice(i),
            wgpu::BufferUsages::INDEX,
        ),
        index_count: i.len() as u32,
    }
}

/// Refuses a mesh whose buffers would exceed the device's buffer limits, naming the limit.
fn check_limits(
    device: &wgpu::Device,
    mesh: &Mesh,
    smooth: bool,
    faceted: bool,
) -> Result<(), RenderError> {
    let limits = device.limits();
    let max = limits.max_buffer_size;
    let corners: u64 = mesh.polygons().map(|p| p.len() as u64).sum();
    let sizes = [
        (
            "smooth vertex buffer",
            smooth,
            mesh.positions.len() as u64 * std::mem::size_of::<SmoothVertex>() as u64,
        ),
        (
            "faceted vertex buffer",
            faceted,
            corners * std::mem::size_of::<FacetVertex>() as u64,
        ),
        ("index buffer", true, mesh.triangle_count() as u64 * 12),
    ];
    for (field, used, size) in sizes {
        if used && size > max {
            return Err(RenderError::TooLarge {
                field,
                value: size,
                limit: max,
            });
        }
    }
    Ok(())
}

impl GpuMesh {
    /// Uploads the forms of `mesh` that are asked for; with `textured` (some object draws it
    /// with a map) and texture coordinates in the mesh, each form also gets its coordinates,
    /// the smooth one with its vertices split at seams (`smooth_vertices_with_uvs`), and with
    /// `tangents` (some object draws it in Phong mode with a normal map) their MikkTSpace
    /// tangents.
    ///
    /// # Errors
    /// [`RenderError::TooLarge`] if a buffer would exceed the device's `max_buffer_size`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &Mesh,
        weighting: NormalWeighting,
        forms: Forms,
        (textured, tangents): (bool, bool),
    ) -> Result<Self, RenderError> {
        let Forms { smooth, faceted } = forms;
        check_limits(device, mesh, smooth, faceted)?;
        let textured = textured && mesh.uvs.is_some();
        let mut normals_face_out = false;
        // Normals, tangents and draw order come from the mesh's own coordinates; only the
        // uploaded positions are relative to the origin (exactly: `mesh_origin`).
        let info = MeshInfo::of(mesh);
        let mesh_origin = info.origin;
        let mut gpu = Self {
            smooth: smooth.then(|| {
                let colors = |origin: Option<&[u32]>| {
                    mesh.colors.as_ref().map(|c| match origin {
                        Some(o) => o.iter().map(|&p| c[p as usize].to_array()).collect(),
                        None => c.iter().map(|c| c.to_array()).collect(),
                    })
                };
                if textured {
                    // Split vertices keep the mesh's order (reordering is for vertex reuse of
                    // scattered meshes; the seams' copies are few).
                    let (v, uvs, i, origin) = smooth_vertices_with_uvs(mesh, weighting);
                    normals_face_out = normals_agree(&v, &i);
                    let (v, uvs, i, origin, tangents) = if tangents {
                        use super::tangents::{split_by_tangents, SmoothForm};
                        let (f, t) = split_by_tangents(SmoothForm {
                            vertices: v,
                            uvs,
                            indices: i,
                            origin,
                        });
                        (f.vertices, f.uvs, f.indices, f.origin, Some(t))
                    } else {
                        (v, uvs, i, origin, None)
                    };
                    let colors = colors(Some(&origin));
                    let mut v = v;
                    shift(v.iter_mut().map(|v| &mut v.position), mesh_origin);
                    return upload(
                        device,
                        queue,
                        "shade smooth mesh",
                        &v,
                        &i,
                        (colors, Some(uvs), tangents),
                    );
                }
                let (v, i) = smooth_vertices(mesh, weighting);
                normals_face_out = normals_agree(&v, &i);
                let (mut v, i, colors) = in_draw_order(&mesh.positions, v, i, colors(None));
                shift(v.iter_mut().map(|v| &mut v.position), mesh_origin);
                upload(
                    device,
                    queue,
                    "shade smooth mesh",
                    &v,
                    &i,
                    (colors, None, None),
                )
            }),
            faceted: faceted.then(|| {
                let (mut v, i) = facet_vertices(mesh);
                let points = v
                    .iter_mut()
                    .flat_map(|v| [&mut v.position, &mut v.face_center]);
                shift(points, mesh_origin);
                let colors = mesh.colors.as_ref().map(|c| facet_colors(mesh, c));
                let uvs = textured
                    .then(|| {
                        mesh.uvs
                            .as_ref()
                            .map(|u| u.iter().map(|c| c.to_array()).collect())
                    })
                    .flatten();
                upload(
                    device,
                    queue,
                    "shade faceted mesh",
                    &v,
                    &i,
                    (colors, uvs, None),
                )
            }),
            info,
        };
        gpu.info.normals_face_out = normals_face_out;
        Ok(gpu)
    }
}

/// Whether every triangle's vertex normals have a positive dot product (at least 1e-3 between
/// unit vectors) with its geometric normal; false for a degenerate triangle or a zero normal.
fn normals_agree(vertices: &[SmoothVertex], indices: &[u32]) -> bool {
    let at = |i: u32| {
        vertices
            .get(i as usize)
            .map(|v| (glam::Vec3::from(v.position), glam::Vec3::from(v.normal)))
    };
    indices.chunks_exact(3).all(|t| {
        let (Some((p0, n0)), Some((p1, n1)), Some((p2, n2))) = (at(t[0]), at(t[1]), at(t[2]))
        else {
            return false;
        };
        let Some(g) = (p1 - p0).cross(p2 - p0).try_normalize() else {
            return false;
        };
        [n0, n1, n2]
            .iter()
            .all(|n| n.try_normalize().is_some_and(|n| n.dot(g) > 1e-3))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::BuiltinMesh;
    use glam::Vec3;

    #[test]
    fn closed_means_every_edge_in_exactly_two_polygons() {
        // The cube's faces share no vertices (its edges are creases): open by topology.
        assert!(!is_closed(&Mesh::builtin(BuiltinMesh::Cube, 2)));
        for shape in [BuiltinMesh::Sphere, BuiltinMesh::Torus] {
            assert!(is_closed(&Mesh::builtin(shape, 12)), "{shape:?}");
        }
        assert!(!is_closed(&Mesh::builtin(BuiltinMesh::Plane, 4)));
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        assert!(!is_closed(&Mesh::new(p.clone(), [[0u32, 1, 2]])));
        let tetrahedron = [[0u32, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        assert!(is_closed(&Mesh::new(p.clone(), tetrahedron)));
        // A fin: edge (0, 1) in three triangles.
        let fin = [[0u32, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2], [0, 1, 2]];
        assert!(!is_closed(&Mesh::new(p.clone(), fin)));
        assert!(!is_closed(&Mesh::new(p.clone(), Vec::<[u32; 3]>::new())));
        // An index past the vertices (an unvalidated mesh) is not closed, and does not panic.
        assert!(!is_closed(&Mesh::new(p, [[0u32, 1, 9]])));
    }

    #[test]
    fn normals_face_out_only_when_every_vertex_normal_agrees_with_its_faces() {
        let w = NormalWeighting::Average;
        for shape in [BuiltinMesh::Sphere, BuiltinMesh::Torus, BuiltinMesh::Plane] {
            assert!(
                MeshInfo::of_smooth(&Mesh::builtin(shape, 16), w).normals_face_out,
                "{shape:?}"
            );
        }
        assert!(!MeshInfo::of(&Mesh::builtin(BuiltinMesh::Sphere, 16)).normals_face_out);
        // One vertex normal flipped: the fallback stays.
        let sphere = Mesh::builtin(BuiltinMesh::Sphere, 16);
        let mut normals = sphere.smooth_normals(w);
        normals[5] = -normals[5];
        let flipped = sphere.clone().with_normals(normals);
        assert!(!MeshInfo::of_smooth(&flipped, w).normals_face_out);
        // A degenerate triangle has no face to agree with.
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert!(!MeshInfo::of_smooth(&Mesh::new(p, [[0u32, 1, 2]]), w).normals_face_out);
    }
}
