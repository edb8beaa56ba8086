//! The default scene of a glTF document: its node hierarchy walked without recursion (refused
//! when cyclic or when a node has two parents), one object per primitive instance, materials,
//! `KHR_lights_punctual` lights and a perspective camera (the first, or the one asked for).

use std::collections::HashMap;

use glam::{DMat4, DVec3, DVec4, EulerRot};

use super::buffers::Buffer;
use super::framing::FileLight;
use super::model_maps::Images;
use super::{gltf_material, gltf_primitive, merge, CameraChoice, ImportError, Imported, Reader};
use crate::scene::{Camera, Light, MeshSource, Object, Scene, SharedMesh, Transform};

pub(super) fn build(
    reader: &mut Reader,
    doc: &gltf::Document,
    buffers: &[Buffer],
) -> Result<Imported, ImportError> {
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let parents = hierarchy(reader, &nodes)?;
    gltf_material::note_document(reader, doc);
    let chosen = match reader.choice.0 {
        Some(i) => Some(doc.scenes().nth(i).ok_or_else(|| {
            reader.invalid(format!(
                "scene {i} was asked for; the file has {} scenes (0..{})",
                doc.scenes().len(),
                doc.scenes().len()
            ))
        })?),
        None => doc.default_scene().or_else(|| doc.scenes().next()),
    };
    let roots: Vec<usize> = match chosen {
        Some(scene) => scene.nodes().map(|n| n.index()).collect(),
        // No scene at all: draw every root node.
        None => (0..nodes.len()).filter(|&i| parents[i].is_none()).collect(),
    };
    let mut b = Builder {
        scene: Scene::default(),
        camera: None,
        lights: Vec::new(),
        meshes: HashMap::new(),
        materials: HashMap::new(),
        images: Images::default(),
    };
    if nodes.is_empty() && doc.scenes().len() == 0 {
        // Neither scenes nor nodes: draw every mesh once, untransformed.
        for mesh in doc.meshes() {
            b.mesh(
                reader,
                doc,
                &mesh,
                mesh.weights().unwrap_or(&[]),
                None,
                DMat4::IDENTITY,
                buffers,
            )?;
        }
    }
    let mut visited = vec![false; nodes.len()];
    let mut stack: Vec<(usize, DMat4)> =
        roots.iter().rev().map(|&i| (i, DMat4::IDENTITY)).collect();
    while let Some((i, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[i], true) {
            return Err(reader.invalid(format!(
                "nodes[{i}] is reached twice from the scene: the node hierarchy has a cycle, or \
                 a root node is also listed as a child or twice"
            )));
        }
        let node = &nodes[i];
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world = parent * local;
        if !world.is_finite() {
            return Err(reader.invalid(format!("nodes[{i}]: its transform is not finite")));
        }
        b.node(reader, doc, node, world, buffers)?;
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child.index(), world));
        }
    }
    if let CameraChoice::Index(i) = reader.choice.1 {
        if b.camera.is_none() {
            return Err(reader.invalid(format!(
                "camera {i} was asked for; the file has {} cameras (0..{}), and a node of the \
                 drawn scene must place a perspective one",
                doc.cameras().len(),
                doc.cameras().len()
            )));
        }
    }
    Ok(Imported {
        scene: b.scene,
        camera: b.camera,
        lights: b.lights,
    })
}

/// The parent of each node, refusing a node with two parents or a cycle anywhere in the
/// hierarchy (the nodes must form a forest), in time linear in the number of nodes and children.
fn hierarchy(reader: &Reader, nodes: &[gltf::Node]) -> Result<Vec<Option<usize>>, ImportError> {
    let mut parents: Vec<Option<usize>> = vec![None; nodes.len()];
    for node in nodes {
        for child in node.children() {
            let c = child.index();
            if let Some(p) = parents[c] {
                return Err(reader.invalid(format!(
                    "nodes[{c}] has two parents, nodes[{p}] and nodes[{}] (a node may have one)",
                    node.index()
                )));
            }
            parents[c] = Some(node.index());
        }
    }
    // With one parent each, a cycle is a parent chain that returns to itself. Mark every node
    // with the walk it was first reached in; meeting a node of the current walk is a cycle.
    let mut walk_of: Vec<usize> = vec![usize::MAX; nodes.len()];
    for start in 0..nodes.len() {
        let mut i = start;
        loop {
            if walk_of[i] == start {
                return Err(
                    reader.invalid(format!("the node hierarchy has a cycle through nodes[{i}]"))
                );
            }
            if walk_of[i] != usize::MAX {
                break;
            }
            walk_of[i] = start;
            match parents[i] {
                Some(p) => i = p,
                None => break,
            }
        }
    }
    Ok(parents)
}

struct Builder {
    scene: Scene,
    camera: Option<(Camera, Option<f64>)>,
    lights: Vec<FileLight>,
    /// Built primitives by (mesh, primitive, node whose own morph weights apply).
    meshes: HashMap<(usize, usize, Option<usize>), Option<SharedMesh>>,
    /// glTF material index → scene material index.
    materials: HashMap<usize, usize>,
    images: Images,
}

impl Builder {
    fn node(
        &mut self,
        reader: &mut Reader,
        doc: &gltf::Document,
        node: &gltf::Node,
        world: DMat4,
        buffers: &[Buffer],
    ) -> Result<(), ImportError> {
        if let Some(mesh) = node.mesh() {
            let weights = node.weights().or(mesh.weights()).unwrap_or(&[]);
            let owner = node.weights().map(|_| node.index());
            self.mesh(reader, doc, &mesh, weights, owner, world, buffers)?;
        }
        if let Some(camera) = node.camera() {
            let wanted = match reader.choice.1 {
                CameraChoice::First => self.camera.is_none(),
                CameraChoice::Index(i) => camera.index() == i && self.camera.is_none(),
                CameraChoice::Auto => false,
            };
            if wanted {
                self.camera = camera_of(reader, &camera, world)?;
            }
        }
        if let Some(light) = node.light() {
            if let Some(l) = light_of(reader, &light, world)? {
                self.lights.push(l);
            }
        }
        Ok(())
    }

    /// Objects for every primitive of `mesh` at `world`, with the morph `weights` of node `owner`
    /// (`None`: the mesh's own).
    #[allow(clippy::too_many_arguments)]
    fn mesh(
        &mut self,
        reader: &mut Reader,
        doc: &gltf::Document,
        mesh: &gltf::Mesh,
        weights: &[f32],
        owner: Option<usize>,
        world: DMat4,
        buffers: &[Buffer],
    ) -> Result<(), ImportError> {
        let targets = mesh
            .primitives()
            .next()
            .map_or(0, |p| p.morph_targets().len());
        if let Some(p) = mesh
            .primitives()
            .find(|p| p.morph_targets().len() != targets)
        {
            return Err(reader.invalid(format!(
                "meshes[{}]: primitive {} has {} morph targets, primitive 0 has {targets} (all \
                 must have the same number)",
                mesh.index(),
                p.index(),
                p.morph_targets().len()
            )));
        }
        let whose = owner.map_or(format!("meshes[{}]", mesh.index()), |n| {
            format!("nodes[{n}]")
        });
        if !weights.is_empty() && weights.len() != targets {
            return Err(reader.invalid(format!(
                "{whose}.weights has {} entries for {targets} morph targets",
                weights.len()
            )));
        }
        for prim in mesh.primitives() {
            let key = (mesh.index(), prim.index(), owner);
            let shared = match self.meshes.get(&key) {
                Some(built) => built.clone(),
                None => {
                    let uv_set = gltf_material::uv_set(&prim.material());
                    let built = gltf_primitive::build(
                        reader,
                        doc,
                        &prim,
                        mesh.index(),
                        weights,
                        uv_set,
                        buffers,
                    )?
                    .map(SharedMesh::new);
                    self.meshes.insert(key, built.clone());
                    built
                }
            };
            if prim.get(&gltf::Semantic::Tangents).is_some()
                && prim.material().normal_texture().is_some()
            {
                reader.dropped(
                    "TANGENT (normal maps use MikkTSpace tangents computed from the normals and \
                     texture coordinates instead)",
                );
            }
            if let Some(shared) = shared {
                let material = self.material(reader, &prim.material(), buffers);
                self.place(reader, shared, world, material)?;
            }
        }
        Ok(())
    }

    /// One object for `mesh` at `world`: as a transform when `world` is translation · rotation ·
    /// scale (instances then share the mesh), else with `world` baked into a copy.
    fn place(
        &mut self,
        reader: &mut Reader,
        mesh: SharedMesh,
        world: DMat4,
        material: usize,
    ) -> Result<(), ImportError> {
        reader.add_object(mesh.0.triangle_count())?;
        let (mesh, transform) = match trs(world) {
            Some(t) => (mesh, t),
            None => {
                reader.add_vertices(mesh.0.vertex_count())?;
                (
                    SharedMesh::new(merge::bake(&mesh.0, world)),
                    Transform::default(),
                )
            }
        };
        self.scene.objects.push(Object {
            mesh: MeshSource::Shared(mesh),
            material,
            transform,
            shading: None,
        });
        Ok(())
    }

    /// The scene material for a glTF material (see `docs/models.md`); a primitive without one
    /// gets shade's default material.
    fn material(&mut self, reader: &mut Reader, m: &gltf::Material, buffers: &[Buffer]) -> usize {
        let Some(index) = m.index() else {
            return 0;
        };
        if let Some(&i) = self.materials.get(&index) {
            return i;
        }
        let name = match m.name() {
            Some(n) => format!("{n} (materials[{index}])"),
            None => format!("materials[{index}]"),
        };
        let material =
            gltf_material::material(reader, &mut self.images, &mut self.scene, m, buffers, &name);
        let i = self.scene.add_material(name, material);
        self.materials.insert(index, i);
        i
    }
}

/// `m` as a [`Transform`] when it is exactly (to 1e-9 relative) translation · rotation · scale.
fn trs(m: DMat4) -> Option<Transform> {
    if (m.row(3) - DVec4::W).abs().max_element() > 1e-12 {
        return None;
    }
    let (scale, rotation, translate) = m.to_scale_rotation_translation();
    if !(scale.is_finite() && rotation.is_finite() && translate.is_finite())
        || scale.min_element().abs() == 0.0
    {
        return None;
    }
    let (z, y, x) = rotation.to_euler(EulerRot::ZYX);
    let t = Transform {
        translate,
        rotate_deg: DVec3::new(x, y, z) * (180.0 / std::f64::consts::PI),
        scale,
    };
    let size = glam::DMat3::from_mat4(m)
        .to_cols_array()
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    let err = (t.matrix() - m)
        .to_cols_array()
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    (err <= 1e-9 * size.max(translate.abs().max_element()).max(1e-300)).then_some(t)
}

/// A perspective camera at `world`; orthographic ones are skipped with a warning.
fn camera_of(
    reader: &Reader,
    camera: &gltf::Camera,
    world: DMat4,
) -> Result<Option<(Camera, Option<f64>)>, ImportError> {
    let at = format!("cameras[{}]", camera.index());
    let gltf::camera::Projection::Perspective(p) = camera.projection() else {
        log::warn!(
            "{}: {at} is orthographic; shade draws perspective only, so the model is framed instead",
            reader.path.display()
        );
        return Ok(None);
    };
    let yfov = f64::from(p.yfov());
    let near = f64::from(p.znear());
    let far = p.zfar().map_or(f64::INFINITY, f64::from);
    if !(yfov > 0.0 && yfov < std::f64::consts::PI) {
        return Err(reader.invalid(format!("{at}.perspective.yfov {yfov} is not in (0, π)")));
    }
    if !(near > 0.0 && near.is_finite()) || far <= near {
        return Err(reader.invalid(format!(
            "{at}.perspective: znear {near} must be > 0 and zfar {far} > znear"
        )));
    }
    let aspect = p.aspect_ratio().map(f64::from);
    if aspect.is_some_and(|a| !(a > 0.0 && a.is_finite())) {
        return Err(reader.invalid(format!("{at}.perspective.aspectRatio must be > 0")));
    }
    let eye = world.transform_point3(DVec3::ZERO);
    let forward = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
    let up = world.transform_vector3(DVec3::Y).normalize_or_zero();
    if forward == DVec3::ZERO || up == DVec3::ZERO || forward.cross(up).length() < 1e-6 {
        log::warn!(
            "{}: {at}: its node's transform collapses the view; framing the model instead",
            reader.path.display()
        );
        return Ok(None);
    }
    let cam = Camera {
        eye,
        target: eye + forward,
        up,
        fov_y_deg: yfov.to_degrees(),
        near,
        far,
    };
    Ok(Some((cam, aspect)))
}

/// A `KHR_lights_punctual` light at `world` (position from the node's origin, direction its -Z
/// axis), in the file's units; `range` is ignored (see `docs/models.md`).
fn light_of(
    reader: &Reader,
    light: &gltf::khr_lights_punctual::Light,
    world: DMat4,
) -> Result<Option<FileLight>, ImportError> {
    use gltf::khr_lights_punctual::Kind;
    let at = format!("KHR_lights_punctual.lights[{}]", light.index());
    let color = DVec3::from_array(light.color().map(f64::from));
    let intensity = f64::from(light.intensity());
    if !color.is_finite() || color.min_element() < 0.0 {
        return Err(reader.invalid(format!("{at}.color must be >= 0")));
    }
    if !(intensity >= 0.0 && intensity.is_finite()) {
        return Err(reader.invalid(format!("{at}.intensity {intensity} must be >= 0")));
    }
    if light.range().is_some_and(|r| r.is_nan() || r <= 0.0) {
        return Err(reader.invalid(format!("{at}.range must be > 0")));
    }
    let position = world.transform_point3(DVec3::ZERO);
    let direction = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
    let needs_direction = !matches!(light.kind(), Kind::Point);
    if needs_direction && direction == DVec3::ZERO {
        log::warn!(
            "{}: {at}: its node's transform has no -Z direction; skipped",
            reader.path.display()
        );
        return Ok(None);
    }
    let placed = match light.kind() {
        Kind::Directional => Light::directional(direction).color(color).intensity(0.0),
        Kind::Point => Light::point(position).color(color).intensity(0.0),
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let (inner, outer) = (f64::from(inner_cone_angle), f64::from(outer_cone_angle));
            if !(0.0 <= inner && inner < outer && outer <= std::f64::consts::FRAC_PI_2) {
                return Err(reader.invalid(format!(
                    "{at}.spot: need 0 <= innerConeAngle ({inner}) < outerConeAngle ({outer}) <= π/2"
                )));
            }
            Light::spot(position, direction, outer.to_degrees())
                .inner_cone(inner.to_degrees())
                .color(color)
                .intensity(0.0)
        }
    };
    Ok(Some(FileLight {
        light: placed,
        intensity,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    #[test]
    fn rigid_and_scaled_transforms_become_transforms() {
        let m = DMat4::from_scale_rotation_translation(
            DVec3::new(2.0, -0.5, 3.0),
            DQuat::from_euler(EulerRot::XYZ, 0.3, -1.1, 2.5),
            DVec3::new(1.0, -2.0, 5.0),
        );
        let t = trs(m).expect("a TRS matrix decomposes");
        assert!((t.matrix() - m)
            .to_cols_array()
            .iter()
            .all(|v| v.abs() < 1e-9));
    }

    #[test]
    fn shear_and_projection_are_baked() {
        let shear = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 0.7, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        assert!(trs(shear).is_none());
        let mut projective = DMat4::IDENTITY;
        projective.x_axis.w = 0.5;
        assert!(trs(projective).is_none());
        assert!(trs(DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0))).is_none());
    }
}
