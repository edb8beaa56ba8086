//! The budget of a scene: triangles drawn and vertices built over all its objects, and the bytes
//! of its shadow maps, against [`Scene::limits`](crate::Scene::limits) — the same limits imported
//! models are read within. Built-in and in-memory meshes and the shadow maps are counted before
//! anything is built; model files as they are read.

use super::error::RenderError;
use crate::import::Limits;
use crate::scene::{MeshSource, Scene};

/// What each mesh source costs: `(vertices, triangles)` once built, `None` until a file is read.
pub(crate) type Counts = Option<(u64, u64)>;

/// The counts of `source` known without reading a file.
pub(crate) fn known(source: &MeshSource) -> Counts {
    match source {
        MeshSource::Builtin { shape, segments } => Some(shape.counts(*segments)),
        MeshSource::Shared(mesh) => {
            Some((mesh.0.vertex_count() as u64, mesh.0.triangle_count() as u64))
        }
        MeshSource::File(_) => None,
    }
}

/// Checks the sources' counts (vertices once per source, triangles once per object drawing it;
/// sources not yet read count nothing) against `limits`.
///
/// # Errors
/// [`RenderError::OverBudget`] naming the budget, the totals and the largest objects.
pub(crate) fn check(
    scene: &Scene,
    counts: &[Counts],
    of_object: &[usize],
    limits: &Limits,
) -> Result<(), RenderError> {
    let vertices: u64 = counts.iter().flatten().map(|c| c.0).sum();
    let triangles: u64 = of_object
        .iter()
        .map(|&m| counts[m].map_or(0, |c| c.1))
        .sum();
    let over = if triangles > limits.max_triangles as u64 {
        Some((
            "triangles drawn",
            triangles,
            limits.max_triangles as u64,
            "max_triangles",
        ))
    } else if vertices > limits.max_vertices as u64 {
        Some((
            "vertices built",
            vertices,
            limits.max_vertices as u64,
            "max_vertices",
        ))
    } else {
        None
    };
    let Some((what, total, limit, field)) = over else {
        return Ok(());
    };
    let mut largest: Vec<(usize, u64)> = of_object
        .iter()
        .enumerate()
        .map(|(o, &m)| (o, counts[m].map_or(0, |c| c.1)))
        .collect();
    largest.sort_by_key(|&(_, t)| std::cmp::Reverse(t));
    let named: Vec<String> = largest
        .iter()
        .take(3)
        .map(|&(o, t)| {
            format!(
                "object {o} ({}) {t} triangles",
                describe(&scene.objects[o].mesh)
            )
        })
        .collect();
    Err(RenderError::OverBudget {
        message: format!(
            "{} objects, {total} {what}, over the limit of {limit} (Scene::limits.{field}); largest: {}",
            scene.objects.len(),
            named.join(", ")
        ),
    })
}

/// Checks the bytes of the scene's shadow maps, `layers` of `resolution`² (what the device
/// allows), against `limits`.
///
/// # Errors
/// [`RenderError::OverBudget`] naming the layers, the resolution and the keys to change.
pub(crate) fn check_shadow_maps(
    layers: u64,
    resolution: u32,
    limits: &Limits,
) -> Result<(), RenderError> {
    let bytes = layers * u64::from(resolution) * u64::from(resolution) * 4;
    if bytes <= limits.max_shadow_map_bytes {
        return Ok(());
    }
    Err(RenderError::OverBudget {
        message: format!(
            "shadow maps of {layers} layers at {resolution}² need {bytes} bytes, over the limit \
             of {} (Scene::limits.max_shadow_map_bytes); lower `shadows.resolution` (1..=16384) \
             or shadow fewer lights (a point light takes 6 layers; the count includes a spare layer)",
            limits.max_shadow_map_bytes
        ),
    })
}

/// A mesh source as errors and warnings name it: the file, the built-in shape and its segments,
/// or "in-memory mesh".
pub(super) fn describe(source: &MeshSource) -> String {
    match source {
        MeshSource::Builtin { shape, segments } => {
            format!("{} with {segments} segments", shape.name())
        }
        MeshSource::File(path) => path.display().to_string(),
        MeshSource::Shared(_) => "in-memory mesh".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::BuiltinMesh;

    #[test]
    fn shadow_maps_are_within_the_budget_up_to_and_including_it() {
        let limits = Limits::default();
        // One spot at 16384² with its spare layer: exactly 2 GiB, half the default.
        assert!(check_shadow_maps(2, 16384, &limits).is_ok());
        assert!(
            check_shadow_maps(4, 16384, &limits).is_ok(),
            "4 GiB is the limit itself"
        );
        let err = check_shadow_maps(5, 16384, &limits)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("5 layers at 16384² need 5368709120 bytes")
                && err.contains("limit of 4294967296")
                && err.contains("shadows.resolution"),
            "{err}"
        );
        assert!(check_shadow_maps(0, 16384, &limits).is_ok());
    }

    #[test]
    fn twenty_huge_spheres_are_refused_before_anything_is_built() {
        let mut scene = Scene::default();
        let sphere = MeshSource::Builtin {
            shape: BuiltinMesh::Sphere,
            segments: 4095,
        };
        for _ in 0..20 {
            scene.objects.push(crate::scene::Object {
                mesh: sphere.clone(),
                material: 0,
                transform: crate::scene::Transform::default(),
                shading: None,
            });
        }
        let counts = [known(&sphere)];
        let err = check(&scene, &counts, &[0; 20], &Limits::default()).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("max_triangles"), "{text}");
        assert!(text.contains("sphere with 4095 segments"), "{text}");
        assert!(text.contains("20 objects"), "{text}");
        // One of them fits.
        assert!(check(&scene, &counts, &[0], &Limits::default()).is_ok());
    }
}
