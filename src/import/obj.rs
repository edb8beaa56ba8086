//! Wavefront OBJ (with MTL material libraries) through `tobj`: one object per group/material
//! run, n-gon faces kept as polygons (flat shading lights each polygon once), `vn` normals and
//! `v x y z r g b` vertex colours where every vertex of a group has them, `vt` texture
//! coordinates, and `map_Ka`/`map_Kd`/`map_Ks` maps (see `docs/models.md`).

use std::io::{BufReader, Cursor};

use std::path::Path;

use glam::{DVec2, Vec2, Vec3};

use super::model_maps::{mtl_sampler, parse_mtl_map, Images};
use super::{phong_from_mtl, ImportError, Imported, Reader};
use crate::mesh::Mesh;
use crate::scene::{Material, MeshSource, Object, Scene, SharedMesh, Transform};
use crate::texture::{ColorSpace, TextureMap, UvTransform};

pub(super) fn load(reader: &mut Reader) -> Result<Imported, ImportError> {
    let path = reader.path.clone();
    let bytes = reader.read(&path, "the model file")?;
    if bytes.is_empty() {
        return Err(reader.parse_error("the file is empty (0 bytes)"));
    }
    let options = tobj::LoadOptions {
        triangulate: false,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let base = reader.base();
    // Material libraries are read through the same byte budget; tobj's loader callback cannot
    // borrow the reader mutably, so the libraries' bytes are counted afterwards.
    let mtl_bytes = std::cell::Cell::new(0u64);
    let mtl_budget = reader.limits.max_bytes.saturating_sub(bytes.len() as u64);
    let root = reader.root.clone();
    let escaped = std::cell::RefCell::new(None);
    // Texture paths in an MTL file are relative to its folder: the first library's.
    let mtl_dir = std::cell::RefCell::new(None);
    let load_mtl = |name: &Path| -> tobj::MTLLoadResult {
        let file = base.join(name);
        mtl_dir
            .borrow_mut()
            .get_or_insert_with(|| file.parent().map(Path::to_path_buf).unwrap_or_default());
        if let Some(root) = &root {
            if let Err(outside) = super::confine(root, &file) {
                *escaped.borrow_mut() = Some(outside);
                return Err(tobj::LoadError::OpenFileFailed);
            }
        }
        let data = read_bounded(&file, mtl_budget.saturating_sub(mtl_bytes.get()))
            .map_err(|_| tobj::LoadError::OpenFileFailed)?;
        mtl_bytes.set(mtl_bytes.get() + data.len() as u64);
        tobj::load_mtl_buf(&mut BufReader::new(Cursor::new(data)))
    };
    let bytes = without_lines_and_points(bytes);
    let (models, materials) =
        tobj::load_obj_buf(&mut BufReader::new(Cursor::new(&bytes)), &options, load_mtl)
            .map_err(|e| reader.parse_error(format!("not a valid OBJ file: {e}")))?;
    drop(bytes);
    if let Some(outside) = escaped.into_inner() {
        return Err(ImportError::OutsideRoot {
            path: reader.path.clone(),
            outside,
        });
    }
    let materials = match materials {
        Ok(m) => m,
        Err(e) => {
            log::warn!(
                "{}: its material library could not be read ({e}); using the default material",
                path.display()
            );
            Vec::new()
        }
    };
    let mtl_dir = mtl_dir.into_inner().unwrap_or_else(|| base.clone());
    let mut scene = Scene::default();
    let mut images = Images::default();
    let first = scene.materials.len();
    for (i, m) in materials.iter().enumerate() {
        if m.illumination_model.is_some_and(|n| n > 2) {
            log::info!(
                "{}: material {:?} asks for illum {}; drawn as illum 2 (Phong)",
                path.display(),
                m.name,
                m.illumination_model.unwrap_or(2)
            );
        }
        let mut material = phong_from_mtl(
            m.ambient,
            m.diffuse,
            m.specular,
            m.shininess,
            m.illumination_model,
        );
        let name = if m.name.is_empty() {
            format!("mtl material {i}")
        } else {
            m.name.clone()
        };
        add_maps(
            reader,
            &mut scene,
            &mut images,
            &mtl_dir,
            m,
            &name,
            &mut material,
        );
        scene.add_material(name, material);
    }
    for model in &models {
        let Some(mesh) = mesh_of(reader, model)? else {
            continue;
        };
        let material = model
            .mesh
            .material_id
            .filter(|&id| id < materials.len())
            .map_or(0, |id| first + id);
        reader.add_object(mesh.triangle_count())?;
        scene.objects.push(Object {
            mesh: MeshSource::Shared(SharedMesh::new(mesh)),
            material,
            transform: Transform::default(),
            shading: None,
        });
    }
    reader.bytes_read(mtl_bytes.get())?;
    Ok(Imported {
        scene,
        camera: None,
        lights: Vec::new(),
    })
}

/// The `map_Ka`, `map_Kd` and `map_Ks` maps of MTL material `m`, each multiplying its factor;
/// without a `map_Ka` statement, `map_Kd` stands for it (as glTF's base colour texture
/// multiplies both); a `map_Ka` that cannot be read leaves k_a alone.
fn add_maps(
    reader: &mut Reader,
    scene: &mut Scene,
    images: &mut Images,
    mtl_dir: &Path,
    m: &tobj::Material,
    name: &str,
    material: &mut Material,
) {
    let mut map = |text: &Option<String>| -> Option<usize> {
        let text = text.as_deref()?;
        let Some(parsed) = parse_mtl_map(text) else {
            log::warn!(
                "{}: material {name:?}: a map statement {text:?} names no file; ignored",
                reader.path.display()
            );
            return None;
        };
        let file = mtl_dir.join(&parsed.file);
        let image = images.file(reader, &file, ColorSpace::Srgb, name)?;
        // OBJ's v runs up from the bottom of the image, shade's down from the top (the mesh's
        // coordinates are flipped on import): v_img = 1 − (s v_obj + o) = s v + (1 − s − o).
        let t = parsed.transform;
        let transform = UvTransform {
            offset: DVec2::new(t.offset.x, 1.0 - t.scale.y - t.offset.y),
            rotation: 0.0,
            scale: t.scale,
        };
        Some(scene.add_texture(TextureMap {
            image,
            sampler: mtl_sampler(parsed.clamp),
            transform,
            set: 0,
            source: file.display().to_string(),
        }))
    };
    let kd = map(&m.diffuse_texture);
    let ka = match &m.ambient_texture {
        Some(_) => map(&m.ambient_texture),
        None => kd,
    };
    let ks = map(&m.specular_texture);
    material.maps.ka = ka;
    material.maps.kd = kd;
    material.maps.ks = ks;
}

/// The OBJ text with its `l` (polyline) and `p` (point) statements blanked: shade draws
/// neither, and tobj would read a polyline of four or more vertices as a face.
fn without_lines_and_points(mut bytes: Vec<u8>) -> Vec<u8> {
    let mut start = 0;
    while start < bytes.len() {
        let end = bytes[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |e| start + e);
        let line = &bytes[start..end];
        let first = line.iter().position(|b| !b.is_ascii_whitespace());
        if let Some(f) = first {
            let rest = &line[f..];
            if (rest.starts_with(b"l") || rest.starts_with(b"p"))
                && rest.get(1).is_none_or(u8::is_ascii_whitespace)
            {
                bytes[start..end].fill(b' ');
            }
        }
        start = end + 1;
    }
    bytes
}

/// Reads at most `limit` bytes of `file`, failing if it has more.
fn read_bounded(file: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut data = Vec::new();
    std::fs::File::open(file)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut data)?;
    if data.len() as u64 > limit {
        return Err(std::io::Error::other(
            "material library over the byte limit",
        ));
    }
    Ok(data)
}

/// One tobj model as a mesh; `None` when it has no faces.
fn mesh_of(reader: &mut Reader, model: &tobj::Model) -> Result<Option<Mesh>, ImportError> {
    let m = &model.mesh;
    let at = if model.name.is_empty() {
        "an unnamed group".to_string()
    } else {
        format!("group {:?}", model.name)
    };
    let positions: Vec<Vec3> = m
        .positions
        .chunks_exact(3)
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect();
    let count = positions.len();
    let arities: Vec<usize> = if m.face_arities.is_empty() {
        vec![3; m.indices.len() / 3]
    } else {
        m.face_arities.iter().map(|&a| a as usize).collect()
    };
    if arities.is_empty() {
        return Ok(None);
    }
    reader.add_vertices(count)?;
    let mut polygons: Vec<&[u32]> = Vec::with_capacity(arities.len());
    let mut start = 0usize;
    for (f, arity) in arities.into_iter().enumerate() {
        let face = start
            .checked_add(arity)
            .and_then(|end| m.indices.get(start..end))
            .ok_or_else(|| reader.invalid(format!("{at}: face {f} runs past the index list")))?;
        if let Some(&i) = face.iter().find(|&&i| i as usize >= count) {
            return Err(reader.invalid(format!(
                "{at}: face {f} refers to vertex {} but the group has {count}",
                i + 1
            )));
        }
        polygons.push(face);
        start += arity;
    }
    let mut mesh = Mesh::new(positions, polygons);
    if m.normals.len() == m.positions.len() {
        let normals: Vec<Vec3> = m
            .normals
            .chunks_exact(3)
            .map(|n| Vec3::new(n[0], n[1], n[2]))
            .collect();
        if normals
            .iter()
            .all(|n| n.is_finite() && n.length_squared() > 1e-20)
        {
            mesh.normals = Some(normals.into_iter().map(Vec3::normalize).collect());
        } else {
            log::warn!(
                "{}: {at}: zero or non-finite vn normals; averaging face normals instead",
                reader.path.display()
            );
        }
    }
    if !m.texcoords.is_empty() && m.texcoords.len() / 2 == count {
        // OBJ's v points up the image; shade's (glTF's) down from its top row.
        let uvs: Vec<Vec2> = m
            .texcoords
            .chunks_exact(2)
            .map(|t| {
                let uv = Vec2::new(t[0], 1.0 - t[1]);
                if uv.is_finite() {
                    uv
                } else {
                    Vec2::ZERO
                }
            })
            .collect();
        mesh = mesh.with_vertex_uvs(&uvs);
    }
    if m.vertex_color.len() == m.positions.len() {
        mesh.colors = Some(
            m.vertex_color
                .chunks_exact(3)
                .map(|c| {
                    let v = Vec3::new(c[0], c[1], c[2]);
                    if v.is_finite() {
                        v.max(Vec3::ZERO)
                    } else {
                        Vec3::ONE
                    }
                })
                .collect(),
        );
    }
    mesh.validate()
        .map_err(|e| reader.invalid(format!("{at}: {e}")))?;
    if mesh.polygon_count() == 0 {
        return Ok(None);
    }
    Ok(Some(mesh))
}
