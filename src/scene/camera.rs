//! The pinhole camera: look-at, vertical field of view, near and far planes.

use glam::{DMat4, DVec3, DVec4};

/// A perspective look-at camera in world space (f64).
///
/// The aspect ratio is not stored: it comes from the image the camera renders into.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Position of the eye.
    pub eye: DVec3,
    /// Point the camera looks at.
    pub target: DVec3,
    /// Approximate up direction; need not be orthogonal to the view direction.
    pub up: DVec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f64,
    /// Distance to the near clipping plane (> 0).
    pub near: f64,
    /// Distance to the far clipping plane (> near).
    pub far: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            eye: DVec3::new(0.0, 0.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y_deg: 40.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// The view matrix of a camera moved to the origin: world positions must first have the eye
    /// subtracted (camera-relative rendering), which keeps f32 precision near the viewer.
    #[must_use]
    pub fn view_rotation(&self) -> DMat4 {
        glam::dcamera::rh::view::look_to_mat4(
            DVec3::ZERO,
            (self.target - self.eye).normalize(),
            self.up.normalize(),
        )
    }

    /// The projection matrix for `aspect` = width / height, with reversed depth: the near plane maps
    /// to depth 1 and the far plane to depth 0 (depth test `Greater`, cleared to 0), which spreads
    /// f32 depth precision evenly over distance.
    #[must_use]
    pub fn projection(&self, aspect: f64) -> DMat4 {
        glam::dcamera::rh::proj::directx::perspective(
            self.fov_y_deg.to_radians(),
            aspect,
            self.far,
            self.near,
        )
    }

    /// Camera-relative world → clip space.
    #[must_use]
    pub fn view_projection(&self, aspect: f64) -> DMat4 {
        self.projection(aspect) * self.view_rotation()
    }

    /// The ray through the centre of pixel (`px`, `py`) of a `width`×`height` image (pixel (0,0) is
    /// the top-left one): returns the eye and the unit direction in world space.
    #[must_use]
    pub fn pixel_ray(&self, px: u32, py: u32, width: u32, height: u32) -> (DVec3, DVec3) {
        let ndc_x = 2.0 * (f64::from(px) + 0.5) / f64::from(width) - 1.0;
        let ndc_y = 1.0 - 2.0 * (f64::from(py) + 0.5) / f64::from(height);
        let inv = self
            .view_projection(f64::from(width) / f64::from(height))
            .inverse();
        let far = inv * DVec4::new(ndc_x, ndc_y, 0.5, 1.0);
        let dir = (far.truncate() / far.w).normalize();
        (self.eye, dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_turns_the_line_of_sight_to_minus_z() {
        let cam = Camera {
            eye: DVec3::new(5.0, 1.0, 2.0),
            target: DVec3::new(9.0, 1.0, 2.0),
            ..Camera::default()
        };
        let r = cam.view_rotation();
        assert!((r.transform_vector3(DVec3::X) - DVec3::NEG_Z).length() < 1e-12);
        assert!((r.transform_vector3(DVec3::Y) - DVec3::Y).length() < 1e-12);
        assert!((r.transform_vector3(DVec3::Z) - DVec3::X).length() < 1e-12);
        // The ray through the centre of the image follows the line of sight.
        let (o, d) = cam.pixel_ray(50, 50, 101, 101);
        assert_eq!(o, cam.eye);
        assert!((d - DVec3::X).length() < 1e-12, "{d}");
    }

    #[test]
    fn centre_ray_points_at_target() {
        let cam = Camera::default();
        let (o, d) = cam.pixel_ray(50, 50, 101, 101);
        assert_eq!(o, cam.eye);
        assert!((d - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-12, "{d}");
    }

    #[test]
    fn corner_ray_matches_field_of_view() {
        let cam = Camera::default();
        // Top edge of a 1-pixel-high image: the ray through its centre is the axis; use a tall
        // image and check the top pixel's elevation is close to half the field of view.
        let h = 2000;
        let (_, d) = cam.pixel_ray(0, 0, 1, h);
        let elevation = d.y.atan2(-d.z).to_degrees();
        assert!((elevation - 20.0).abs() < 0.05, "{elevation}");
    }

    #[test]
    fn a_wide_images_edge_ray_spans_its_aspect() {
        // 200 × 100: the right-edge pixel centre sits at 2 tan(20°) (1 - 1/200) across.
        let (_, d) = Camera::default().pixel_ray(199, 50, 200, 100);
        let azimuth = d.x.atan2(-d.z).to_degrees();
        let expected = (2.0 * 20f64.to_radians().tan() * 0.995).atan().to_degrees();
        assert!((azimuth - expected).abs() < 1e-9, "{azimuth} vs {expected}");
    }

    #[test]
    fn the_near_plane_moves_no_ray() {
        // The ray is unprojected from depth 0.5, 2 near-distances away: with near = 5 its point
        // lies 10 units out, its coordinates far beyond the homogeneous w.
        let close = Camera::default();
        let far_near = Camera {
            near: 5.0,
            far: 1000.0,
            ..Camera::default()
        };
        for (px, py) in [(0, 0), (99, 0), (37, 61), (99, 79)] {
            let (_, a) = close.pixel_ray(px, py, 100, 80);
            let (_, b) = far_near.pixel_ray(px, py, 100, 80);
            assert!(a.distance(b) < 1e-12, "{px},{py}: {a} vs {b}");
        }
    }

    #[test]
    fn reversed_depth_maps_near_to_one() {
        let cam = Camera::default();
        let p = cam.projection(1.0);
        let near = p * DVec4::new(0.0, 0.0, -cam.near, 1.0);
        let far = p * DVec4::new(0.0, 0.0, -cam.far, 1.0);
        assert!((near.z / near.w - 1.0).abs() < 1e-12);
        assert!((far.z / far.w).abs() < 1e-12);
    }
}
