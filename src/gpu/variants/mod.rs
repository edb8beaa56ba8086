//! The key layer, in one place: what a renderer draws ([`Program`]), what each draw is
//! ([`PipelineKind`]), the [`FeatureKey`] that selects a shader variant and its pipeline, the
//! preprocessor that cuts a variant out of the WGSL files, the composed sources, and the variants
//! a scene is drawn with ([`scene_variants`]).

mod drawing;
mod key;
pub mod preprocess;
mod sources;
mod user_shader;

pub(crate) use drawing::{key_for, object_keys, Drawing, Drawn};
pub(crate) use key::SceneFeatures;
pub use key::{FeatureKey, LightBucket, PipelineKind, Program, TargetWrite};
pub use sources::{
    custom_shader_source, mesh_shader_source, user_variant_source, validate_wgsl, variant_source,
    WgslFiles, CUSTOM_WGSL, FLOOR_WGSL, LIGHTING_WGSL, MESH_WGSL, WGSL_FILES,
};
pub use user_shader::{check_user_wgsl, USER_SHADE_SIGNATURE};

use super::mesh_buffers::{load_mesh, MeshInfo};
use crate::gpu::error::RenderError;

/// Every distinct shader variant `scene` is drawn with by `program` (specialised, or the general
/// one), with its key, without a GPU: model files are read to know their shapes.
///
/// # Errors
/// [`RenderError::Mesh`] if a mesh cannot be read.
pub fn scene_variants(
    scene: &crate::Scene,
    program: &Program,
) -> Result<Vec<(FeatureKey, String)>, RenderError> {
    Ok(scene_pipelines(scene, program)?.0)
}

/// Shader variants with their keys, as [`scene_variants`] gives them.
pub type Variants = Vec<(FeatureKey, String)>;

/// [`scene_variants`], and for each of `scene.objects` the index of the variant it is drawn
/// with.
///
/// # Errors
/// [`RenderError::Mesh`] if a mesh cannot be read.
pub fn scene_pipelines(
    scene: &crate::Scene,
    program: &Program,
) -> Result<(Variants, Vec<usize>), RenderError> {
    let infos = scene
        .objects
        .iter()
        .map(|o| load_mesh(&o.mesh, scene).map(|m| MeshInfo::of_smooth(&m, scene.shading.normals)))
        .collect::<Result<Vec<_>, _>>()?;
    let drawing = Drawing::of(program, wgpu::TextureFormat::Rgba8UnormSrgb);
    let mut out: Vec<(FeatureKey, String)> = Vec::new();
    let mut of_object = Vec::with_capacity(scene.objects.len());
    for key in object_keys(scene, &infos, drawing) {
        let at = match out.iter().position(|(k, _)| *k == key) {
            Some(at) => at,
            None => {
                let source = match program {
                    Program::Custom(user) => user_variant_source(&key.source_key(), user),
                    _ => variant_source(&key.source_key()),
                };
                out.push((key, source));
                out.len() - 1
            }
        };
        of_object.push(at);
    }
    Ok((out, of_object))
}
