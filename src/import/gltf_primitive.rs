//! One glTF mesh primitive into a shade [`Mesh`] in the mesh's own space: triangles, strips and
//! fans (other modes are skipped with a warning), indexed or not, morph targets at the node's or
//! mesh's default weights, normals (flat ones, as glTF requires, where the file has none or
//! unusable ones), `COLOR_0` and the `TEXCOORD_n` set the material's base colour texture reads
//! (`TEXCOORD_0` for a material without one: a scene file may put its own map on the mesh).

use glam::{Vec2, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::{Mode, Semantic};

use super::accessor::{self, AccessorError};
use super::buffers::Buffer;
use super::{ImportError, Reader};
use crate::mesh::Mesh;

/// Builds primitive `prim` of mesh `mesh_index`; `Ok(None)` when it has nothing shade draws.
/// `uv_set` is the set the material's texture reads, if it has one.
pub(super) fn build(
    reader: &mut Reader,
    doc: &gltf::Document,
    prim: &gltf::Primitive,
    mesh_index: usize,
    weights: &[f32],
    uv_set: Option<u32>,
    buffers: &[Buffer],
) -> Result<Option<Mesh>, ImportError> {
    let at = format!("meshes[{mesh_index}].primitives[{}]", prim.index());
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        reader.dropped(format!(
            "primitives of mode {mode:?} (first {at}; only triangles are drawn)"
        ));
        return Ok(None);
    }
    let Some(position_acc) = prim.get(&Semantic::Positions) else {
        log::warn!(
            "{}: {at}: skipping a primitive without POSITION",
            reader.path.display()
        );
        return Ok(None);
    };
    let count = position_acc.count();
    // From the JSON: the crate's attribute iterator panics on names it could not parse.
    let root = doc.as_json();
    for (semantic, index) in &root.meshes[mesh_index].primitives[prim.index()].attributes {
        let gltf::json::validation::Checked::Valid(semantic) = semantic else {
            continue;
        };
        let n = root.accessors[index.value()].count.0;
        if n != count as u64 {
            return Err(reader.invalid(format!(
                "{at}: attribute {} has {n} elements but POSITION has {count}",
                semantic.to_string()
            )));
        }
    }
    // Counted before anything is read, so that accessors without data (zeros) cannot allocate
    // more than the vertex budget over all primitives.
    reader.add_vertices(count)?;
    let max = reader.limits.max_vertices;
    let f32_only = [DataType::F32];
    let vec3 = [Dimensions::Vec3];
    let path = reader.path.clone();
    let fail = |e: AccessorError| match e {
        AccessorError::Invalid(m) => ImportError::Invalid {
            path: path.clone(),
            message: format!("{at}: {m}"),
        },
        AccessorError::TooLarge(m) => ImportError::TooLarge {
            path: path.clone(),
            message: format!("{at}: {m}"),
        },
    };
    accessor::expect(&position_acc, "POSITION", &vec3, &f32_only, false).map_err(fail)?;
    let mut positions =
        to_vec3(accessor::read_f32(&position_acc, buffers, false, max).map_err(fail)?);
    let normal_acc = prim.get(&Semantic::Normals);
    let mut normals = match &normal_acc {
        Some(acc) => {
            accessor::expect(acc, "NORMAL", &vec3, &f32_only, false).map_err(fail)?;
            Some(to_vec3(
                accessor::read_f32(acc, buffers, false, max).map_err(fail)?,
            ))
        }
        None => None,
    };
    let colors = match prim.get(&Semantic::Colors(0)) {
        Some(acc) => {
            let dims = [Dimensions::Vec3, Dimensions::Vec4];
            let types = [DataType::F32, DataType::U8, DataType::U16];
            accessor::expect(&acc, "COLOR_0", &dims, &types, true).map_err(fail)?;
            let comps = acc.dimensions().multiplicity();
            let raw = accessor::read_f32(&acc, buffers, true, max).map_err(fail)?;
            Some(
                raw.chunks_exact(comps)
                    .map(|c| Vec3::new(c[0], c[1], c[2]))
                    .collect::<Vec<_>>(),
            )
        }
        None => None,
    };
    // The material's set; without a texture, TEXCOORD_0 where the primitive has it. No material
    // reads that one, so a bad one is a warning and the mesh goes without, as it used to.
    let fallback = uv_set.is_none();
    let uv_set = uv_set.or_else(|| prim.get(&Semantic::TexCoords(0)).map(|_| 0));
    let uvs = match uv_set.map(|set| (set, prim.get(&Semantic::TexCoords(set)))) {
        Some((set, Some(acc))) => {
            let name = format!("TEXCOORD_{set}");
            let read = || -> Result<Vec<Vec2>, ImportError> {
                let types = [DataType::F32, DataType::U8, DataType::U16];
                accessor::expect(&acc, &name, &[Dimensions::Vec2], &types, true).map_err(fail)?;
                let raw = accessor::read_f32(&acc, buffers, false, max).map_err(fail)?;
                let uvs: Vec<Vec2> = raw.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect();
                if let Some(v) = uvs.iter().position(|uv| !uv.is_finite()) {
                    return Err(reader.invalid(format!(
                        "{at}: {name} of vertex {v} is not finite ({})",
                        uvs[v]
                    )));
                }
                Ok(uvs)
            };
            match read() {
                Ok(uvs) => Some(uvs),
                Err(e) if fallback => {
                    log::warn!("{e}; the mesh is read without texture coordinates");
                    None
                }
                Err(e) => return Err(e),
            }
        }
        Some((set, None)) => {
            log::warn!(
                "{}: {at}: the material's base colour texture reads TEXCOORD_{set}, which the \
                 primitive does not have; it is drawn with the factors alone",
                reader.path.display()
            );
            None
        }
        None => None,
    };
    if let Some(c) = &colors {
        let outside = |c: &Vec3| !c.to_array().iter().all(|x| (0.0..=1.0).contains(x));
        if let Some(v) = c.iter().position(outside) {
            return Err(reader.invalid(format!(
                "{at}: COLOR_0 of vertex {v} is outside 0..1 ({})",
                c[v]
            )));
        }
    }
    for (t, target) in prim.morph_targets().enumerate() {
        for (name, acc, base) in [
            ("POSITION", target.positions(), true),
            ("NORMAL", target.normals(), normal_acc.is_some()),
            (
                "TANGENT",
                target.tangents(),
                prim.get(&Semantic::Tangents).is_some(),
            ),
        ] {
            let Some(acc) = acc else { continue };
            if !base {
                return Err(reader.invalid(format!(
                    "{at}: morph target {t} has {name} but the primitive has none"
                )));
            }
            if acc.count() != count {
                return Err(reader.invalid(format!(
                    "{at}: morph target {t} {name} has {} elements for {count} vertices",
                    acc.count()
                )));
            }
            if name == "POSITION" && (acc.min().is_none() || acc.max().is_none()) {
                return Err(reader.invalid(format!(
                    "{at}: morph target {t} POSITION (accessors[{}]) has no min and max",
                    acc.index()
                )));
            }
        }
    }
    for (t, target) in prim.morph_targets().enumerate() {
        let w = weights.get(t).copied().unwrap_or(0.0);
        if w == 0.0 || !w.is_finite() {
            continue;
        }
        if let Some(acc) = target.positions() {
            accessor::expect(&acc, "morph target POSITION", &vec3, &f32_only, false)
                .map_err(fail)?;
            let d = to_vec3(accessor::read_f32(&acc, buffers, false, max).map_err(fail)?);
            if d.len() != count {
                return Err(reader.invalid(format!(
                    "{at}: morph target {t} POSITION has {} elements for {count} vertices",
                    d.len()
                )));
            }
            positions.iter_mut().zip(&d).for_each(|(p, d)| *p += w * *d);
        }
        if let (Some(acc), Some(n)) = (target.normals(), normals.as_mut()) {
            accessor::expect(&acc, "morph target NORMAL", &vec3, &f32_only, false).map_err(fail)?;
            let d = to_vec3(accessor::read_f32(&acc, buffers, false, max).map_err(fail)?);
            if d.len() != count {
                return Err(reader.invalid(format!(
                    "{at}: morph target {t} NORMAL has {} elements for {count} vertices",
                    d.len()
                )));
            }
            n.iter_mut().zip(&d).for_each(|(n, d)| *n += w * *d);
        }
    }
    let order: Vec<u32> = match prim.indices() {
        Some(acc) => {
            if acc.dimensions() != Dimensions::Scalar {
                return Err(reader.invalid(format!(
                    "{at}: indices: accessors[{}] is {:?}, not SCALAR",
                    acc.index(),
                    acc.dimensions()
                )));
            }
            if acc.view().is_some_and(|v| v.stride().is_some()) {
                return Err(reader.invalid(format!(
                    "{at}: indices: accessors[{}] has a byteStride (index data must be tightly \
                     packed)",
                    acc.index()
                )));
            }
            let order = accessor::read_u32(&acc, buffers, max).map_err(fail)?;
            let restart = match acc.data_type() {
                DataType::U8 => u32::from(u8::MAX),
                DataType::U16 => u32::from(u16::MAX),
                _ => u32::MAX,
            };
            if let Some(k) = order.iter().position(|&i| i == restart) {
                return Err(reader.invalid(format!(
                    "{at}: indices: entry {k} is the primitive restart value {restart}, which \
                     glTF does not allow"
                )));
            }
            if let Some((k, &i)) = order.iter().enumerate().find(|(_, &i)| i as usize >= count) {
                return Err(reader.invalid(format!(
                    "{at}: indices: entry {k} is vertex {i}, but the primitive has {count} \
                     vertices"
                )));
            }
            order
        }
        None => (0..u32::try_from(count)
            .map_err(|_| reader.too_large(format!("{at}: too many vertices")))?)
            .collect(),
    };
    let triangles = assemble(mode, &order);
    if triangles.is_empty() {
        log::warn!(
            "{}: {at}: no triangles (all degenerate or too few indices); skipped",
            reader.path.display()
        );
        return Ok(None);
    }
    if let Some(n) = &mut normals {
        let usable = n
            .iter()
            .all(|v| v.is_finite() && v.length_squared() > 1e-20);
        if usable {
            n.iter_mut().for_each(|v| *v = v.normalize());
        } else {
            log::warn!(
                "{}: {at}: NORMAL has zero or non-finite vectors; using flat normals",
                reader.path.display()
            );
            normals = None;
        }
    }
    let mut mesh = match normals {
        Some(n) => {
            let mut mesh = Mesh::new(positions, &triangles).with_normals(n);
            mesh.colors = colors;
            mesh
        }
        None => {
            reader.add_vertices(3 * triangles.len())?;
            flat(&positions, colors.as_deref(), &triangles)
        }
    };
    if let Some(uvs) = uvs {
        // Per polygon corner, in the order of `triangles` (which `flat` keeps).
        let corners: Vec<Vec2> = triangles
            .iter()
            .flatten()
            .map(|&i| uvs[i as usize])
            .collect();
        mesh = mesh.with_corner_uvs(corners);
    }
    mesh.validate()
        .map_err(|e| reader.invalid(format!("{at}: {e}")))?;
    Ok(Some(mesh))
}

fn to_vec3(flat: Vec<f32>) -> Vec<Vec3> {
    flat.chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect()
}

/// Triangles of a list, strip or fan of vertex indices, counter-clockwise as glTF defines them;
/// triangles that repeat a vertex (zero area, as strips use to join) are dropped.
pub(super) fn assemble(mode: Mode, order: &[u32]) -> Vec<[u32; 3]> {
    let n = order.len();
    let tris: Vec<[u32; 3]> = match mode {
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [order[i], order[i + 1], order[i + 2]]
                } else {
                    [order[i + 1], order[i], order[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..n.saturating_sub(1))
            .map(|i| [order[0], order[i], order[i + 1]])
            .collect(),
        _ => order.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
    };
    tris.into_iter()
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect()
}

/// A mesh whose every triangle has its own three vertices, with the triangle's normal: glTF's
/// rule for primitives without normals ("flat normals").
fn flat(positions: &[Vec3], colors: Option<&[Vec3]>, triangles: &[[u32; 3]]) -> Mesh {
    let mut p = Vec::with_capacity(triangles.len() * 3);
    let mut n = Vec::with_capacity(triangles.len() * 3);
    let mut c = colors.map(|_| Vec::with_capacity(triangles.len() * 3));
    for t in triangles {
        let [a, b, d] = t.map(|i| positions[i as usize]);
        let normal = (b - a).cross(d - a).try_normalize().unwrap_or(Vec3::Y);
        for &i in t {
            p.push(positions[i as usize]);
            n.push(normal);
            if let (Some(out), Some(src)) = (c.as_mut(), colors) {
                out.push(src[i as usize]);
            }
        }
    }
    let polygons = (0..triangles.len() as u32).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]);
    let mut mesh = Mesh::new(p, polygons).with_normals(n);
    mesh.colors = c;
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_counter_clockwise_winding() {
        assert_eq!(assemble(Mode::Triangles, &[0, 1, 2, 3, 4]), vec![[0, 1, 2]]);
        assert_eq!(
            assemble(Mode::TriangleStrip, &[0, 1, 2, 3, 4]),
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        assert_eq!(
            assemble(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![[0, 1, 2], [0, 2, 3]]
        );
        assert_eq!(
            assemble(Mode::TriangleStrip, &[0, 1]),
            Vec::<[u32; 3]>::new()
        );
        // A degenerate joining triangle is dropped.
        assert_eq!(
            assemble(Mode::TriangleStrip, &[0, 1, 1, 2]),
            Vec::<[u32; 3]>::new()
        );
    }

    #[test]
    fn flat_normals_unweld_every_triangle() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let m = flat(&p, None, &[[0, 1, 2], [0, 3, 1]]);
        assert_eq!(m.vertex_count(), 6);
        let n = m.normals.unwrap();
        assert_eq!(n[0], Vec3::Z);
        assert_eq!(n[3], Vec3::Y);
    }
}
