//! How a renderer draws (its [`Program`] into a target format: [`Drawing`]) and the key of
//! each object of a scene under it.

use super::key::{FeatureKey, PipelineKind, Program, SceneFeatures, TargetWrite};
use crate::gpu::mesh_buffers::MeshInfo;
use crate::scene::{Object, Scene, ShadingMode};

/// What every object is drawn as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Drawn {
    /// The illumination model, each object in its own shading mode.
    #[default]
    ByMode,
    /// Every object as this kind instead (a user's shader, the floor).
    As(PipelineKind),
}

impl Drawn {
    /// Whether objects are drawn with the illumination model (their own shading modes).
    pub(crate) fn by_mode(self) -> bool {
        self == Drawn::ByMode
    }
}

/// How a renderer draws every object: as its shading mode or as another kind (a user's shader,
/// the floor), specialised or with the general shader, into a target written how.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Drawing {
    /// What every object is drawn as.
    pub drawn: Drawn,
    /// The general shader everywhere.
    pub general: bool,
    /// How fragments are written.
    pub target: TargetWrite,
    /// Lights' terms are their visibility ([`Program::Visibility`]).
    pub visibility: bool,
}

impl Drawing {
    /// How `program` draws into a target of `format`.
    pub(crate) fn of(program: &Program, format: wgpu::TextureFormat) -> Self {
        Self {
            drawn: match program {
                Program::Custom(_) => Drawn::As(PipelineKind::Custom),
                Program::Floor => Drawn::As(PipelineKind::Floor { faceted: false }),
                _ => Drawn::ByMode,
            },
            general: *program == Program::General,
            target: TargetWrite::of(format),
            visibility: *program == Program::Visibility,
        }
    }
}

/// The key of every object of `scene`; `infos[i]` describes object `i`'s mesh.
#[must_use]
pub(crate) fn object_keys(scene: &Scene, infos: &[MeshInfo], drawing: Drawing) -> Vec<FeatureKey> {
    keys_of(scene, infos.iter(), drawing).collect()
}

/// [`object_keys`] as an iterator (no allocation: [`PreparedScene::update`](super::PreparedScene::update)
/// checks the keys every frame).
pub(crate) fn keys_of<'a>(
    scene: &'a Scene,
    infos: impl Iterator<Item = &'a MeshInfo> + 'a,
    drawing: Drawing,
) -> impl Iterator<Item = FeatureKey> + 'a {
    let features = SceneFeatures::of(scene);
    scene
        .objects
        .iter()
        .zip(infos)
        .map(move |(o, info)| key_for(scene, features, o, info, drawing))
}

/// The key of `object` (with a mesh of shape `info`) of `scene`, whose features are `features`.
pub(crate) fn key_for(
    scene: &Scene,
    features: SceneFeatures,
    object: &Object,
    info: &MeshInfo,
    drawing: Drawing,
) -> FeatureKey {
    let mode = scene.mode_of(object);
    let kind = match drawing.drawn {
        Drawn::As(PipelineKind::Floor { .. }) => PipelineKind::Floor {
            faceted: mode == ShadingMode::Flat,
        },
        Drawn::As(kind) => kind,
        Drawn::ByMode => PipelineKind::Mode(mode),
    };
    FeatureKey::new(
        scene,
        features,
        object,
        kind,
        info,
        (drawing.general, drawing.target, drawing.visibility),
    )
}
