//! Objects: a mesh placed in the world with a material and an optional shading mode.

use std::path::PathBuf;

use glam::{DMat3, DMat4, DQuat, DVec3};

use super::ShadingMode;
pub use crate::mesh::BuiltinMesh;

/// Where an object's mesh comes from.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum MeshSource {
    /// A built-in shape with its tessellation.
    Builtin {
        /// Which shape.
        shape: BuiltinMesh,
        /// Tessellation (see [`BuiltinMesh`]).
        segments: u32,
    },
    /// A model file (.obj, .gltf, .glb), already resolved against the scene file's folder.
    File(PathBuf),
    /// A mesh already in memory (an imported model's primitive, or one built in code).
    Shared(SharedMesh),
}

/// A mesh shared by reference: equal (and hashed) by identity, so objects made from the same
/// `SharedMesh` share its GPU buffers.
#[derive(Debug, Clone)]
pub struct SharedMesh(pub std::sync::Arc<crate::mesh::Mesh>);

impl SharedMesh {
    /// Wraps `mesh`.
    #[must_use]
    pub fn new(mesh: crate::mesh::Mesh) -> Self {
        Self(std::sync::Arc::new(mesh))
    }
}

impl PartialEq for SharedMesh {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Eq for SharedMesh {}

impl std::hash::Hash for SharedMesh {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        std::sync::Arc::as_ptr(&self.0).hash(state);
    }
}

/// Scale, then rotation, then translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Translation.
    pub translate: DVec3,
    /// Rotation in degrees about X, then Y, then Z (fixed axes): `R = Rz · Ry · Rx`.
    pub rotate_deg: DVec3,
    /// Scale per axis.
    pub scale: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            translate: DVec3::ZERO,
            rotate_deg: DVec3::ZERO,
            scale: DVec3::ONE,
        }
    }
}

impl Transform {
    /// The rotation as a quaternion.
    #[must_use]
    pub fn rotation(&self) -> DQuat {
        let r = self.rotate_deg;
        DQuat::from_rotation_z(r.z.to_radians())
            * DQuat::from_rotation_y(r.y.to_radians())
            * DQuat::from_rotation_x(r.x.to_radians())
    }

    /// Model → world matrix `T · R · S`.
    #[must_use]
    pub fn matrix(&self) -> DMat4 {
        DMat4::from_scale_rotation_translation(self.scale, self.rotation(), self.translate)
    }

    /// The matrix that carries model-space normals to world space: the cofactor matrix of the
    /// linear part, signed so it points like the inverse-transpose. Unlike the inverse-transpose it
    /// exists for singular scales (a plane squashed to a line keeps a defined normal); its length
    /// is arbitrary, so normals are renormalised after it.
    #[must_use]
    pub fn normal_matrix(&self) -> DMat3 {
        cofactor_normal_matrix(DMat3::from_mat4(self.matrix()))
    }
}

/// The cofactor matrix of `m` (equal to `det(m) · m^-T`), multiplied by the sign of the determinant
/// and scaled so its largest element is 1 (or the zero matrix if `m` is zero).
#[must_use]
pub fn cofactor_normal_matrix(m: DMat3) -> DMat3 {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    // Columns of the cofactor matrix: cross products of pairs of columns.
    let cof = DMat3::from_cols(b.cross(c), c.cross(a), a.cross(b));
    let sign = if m.determinant() < 0.0 { -1.0 } else { 1.0 };
    let max = cof
        .to_cols_array()
        .iter()
        .fold(0.0_f64, |acc, v| acc.max(v.abs()));
    if max > 0.0 {
        cof * (sign / max)
    } else {
        cof
    }
}

/// A mesh placed in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// The mesh.
    pub mesh: MeshSource,
    /// Index into [`super::Scene::materials`].
    pub material: usize,
    /// Model → world.
    pub transform: Transform,
    /// Shading mode for this object; `None` uses the scene's.
    pub shading: Option<ShadingMode>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cofactor_normal_matrix_is_scaled_to_a_largest_entry_of_one_and_finite_when_singular() {
        let m = DMat3::from_diagonal(DVec3::new(2.0, 4.0, 8.0));
        // Cofactors diag(32, 16, 8), scaled by 1/32.
        let n = cofactor_normal_matrix(m);
        assert_eq!(n, DMat3::from_diagonal(DVec3::new(1.0, 0.5, 0.25)));
        assert_eq!(cofactor_normal_matrix(DMat3::ZERO), DMat3::ZERO);
    }

    #[test]
    fn shared_meshes_are_equal_and_hash_alike_only_when_they_are_the_same_mesh() {
        use std::hash::{BuildHasher, RandomState};
        let a = SharedMesh::new(crate::mesh::Mesh::builtin(
            crate::scene::BuiltinMesh::Cube,
            1,
        ));
        let b = SharedMesh::new(crate::mesh::Mesh::builtin(
            crate::scene::BuiltinMesh::Cube,
            1,
        ));
        let hasher = RandomState::new();
        assert!(a == a.clone() && a != b);
        assert_eq!(hasher.hash_one(&a), hasher.hash_one(a.clone()));
        assert_ne!(hasher.hash_one(&a), hasher.hash_one(&b));
    }

    #[test]
    fn normal_matrix_is_inverse_transpose_direction() {
        let t = Transform {
            translate: DVec3::new(1.0, 2.0, 3.0),
            rotate_deg: DVec3::new(10.0, 20.0, 30.0),
            scale: DVec3::new(2.0, 0.5, -3.0),
        };
        let m = DMat3::from_mat4(t.matrix());
        let it = m.inverse().transpose();
        let n = DVec3::new(0.3, -0.4, 0.8).normalize();
        let a = (t.normal_matrix() * n).normalize();
        let b = (it * n).normalize();
        assert!((a - b).length() < 1e-12, "{a} vs {b}");
    }

    #[test]
    fn singular_scale_keeps_plane_normal() {
        let t = Transform {
            scale: DVec3::new(3.0, 0.0, 2.0),
            ..Transform::default()
        };
        let n = (t.normal_matrix() * DVec3::Y).normalize();
        assert!((n - DVec3::Y).length() < 1e-12, "{n}");
    }

    #[test]
    fn rotation_order_is_x_then_y_then_z() {
        let t = Transform {
            rotate_deg: DVec3::new(90.0, 90.0, 0.0),
            ..Transform::default()
        };
        // X by 90° takes +y to +z; then Y by 90° takes +z to +x.
        let v = t.rotation() * DVec3::Y;
        assert!((v - DVec3::X).length() < 1e-12, "{v}");
    }
}
