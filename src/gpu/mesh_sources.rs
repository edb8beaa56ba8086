//! The distinct mesh sources of a scene and what each is drawn with: which forms (smooth,
//! faceted), with texture coordinates, with tangents. A prepared scene uploads one mesh each.

use super::mesh_buffers::Forms;
use super::variants::{Drawn, PipelineKind};
use crate::scene::{MeshSource, Scene, ShadingMode};

/// A mesh source and which of its forms are built: the smooth one (shared vertices, for
/// Gouraud, Phong and a user's shader) and the faceted one (for flat shading).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Built<S> {
    pub source: S,
    pub forms: Forms,
}

/// One upload per distinct mesh source, in the forms its objects use.
pub(super) struct Sources<'a> {
    pub list: Vec<Built<&'a MeshSource>>,
    pub of_object: Vec<usize>,
    /// Whether some object draws the mesh with a texture map.
    pub textured: Vec<bool>,
    /// Whether some object draws the mesh with a normal map (its tangents), in any mode.
    pub tangents: Vec<bool>,
}

impl<'a> Sources<'a> {
    /// The distinct mesh sources of `scene` as `drawn` draws them.
    pub fn of(scene: &'a Scene, drawn: Drawn) -> Self {
        let mut list: Vec<Built<&MeshSource>> = Vec::new();
        let mut of_object = Vec::with_capacity(scene.objects.len());
        let mut textured = Vec::new();
        let mut tangents = Vec::new();
        for o in &scene.objects {
            let i = match list.iter().position(|b| b.source == &o.mesh) {
                Some(i) => i,
                None => {
                    list.push(Built {
                        source: &o.mesh,
                        forms: Forms::default(),
                    });
                    textured.push(false);
                    tangents.push(false);
                    list.len() - 1
                }
            };
            let flat = draws_faceted(scene, o, drawn);
            list[i].forms.smooth |= !flat;
            list[i].forms.faceted |= flat;
            textured[i] |= maps_drawn(scene, o, drawn);
            // Whatever the object's mode now: an update may turn it to Phong without
            // rebuilding the buffers (`fits`).
            tangents[i] |= drawn.by_mode() && scene.material_of(o).maps.normal.is_some();
            of_object.push(i);
        }
        Self {
            list,
            of_object,
            textured,
            tangents,
        }
    }
}

/// Whether `object` is drawn from the faceted buffers: shaded flat, by a program that follows
/// the shading modes (the lit ones and the floor; a user's shader draws the smooth ones).
pub(super) fn draws_faceted(scene: &Scene, object: &crate::scene::Object, drawn: Drawn) -> bool {
    matches!(drawn, Drawn::ByMode | Drawn::As(PipelineKind::Floor { .. }))
        && scene.mode_of(object) == ShadingMode::Flat
}

/// Whether `object`'s material maps are drawn: it has some, and the program is the
/// illumination model (a user's shader and the floor sample none).
pub(super) fn maps_drawn(scene: &Scene, object: &crate::scene::Object, drawn: Drawn) -> bool {
    drawn.by_mode() && !scene.material_of(object).maps.is_empty()
}
