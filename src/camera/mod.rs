//! The camera: a right-handed view (looking down −z, y up) and a projection into Vulkan's clip
//! space, stated once here for every renderer: **x right, y down, z in 0..1** (depth 0 at the
//! near plane). The projection flips y so that world "up" is the top row of the image, which
//! keeps counter-clockwise-as-seen triangles front-facing (`VK_FRONT_FACE_COUNTER_CLOCKWISE`).

use glam::{Mat4, Vec3, Vec4};

/// Perspective or orthographic projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Vertical field of view, degrees (0 < fov_y < 180).
    Perspective { fov_y_degrees: f32 },
    /// Visible height in world units at every depth; width follows the aspect ratio.
    Orthographic { height: f32 },
}

/// Where the camera is and what it sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub projection: Projection,
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Distance to the near plane (> 0).
    pub near: f32,
    /// Distance to the far plane (> near).
    pub far: f32,
}

impl Camera {
    /// World → view: eye at the origin looking down −z, `up` towards +y.
    pub fn view(&self) -> Mat4 {
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        Mat4::from_cols(
            Vec4::new(right.x, up.x, -forward.x, 0.0),
            Vec4::new(right.y, up.y, -forward.y, 0.0),
            Vec4::new(right.z, up.z, -forward.z, 0.0),
            Vec4::new(-right.dot(self.eye), -up.dot(self.eye), forward.dot(self.eye), 1.0),
        )
    }

    /// View → clip, Vulkan convention (y down, z in 0..1) for an image of `aspect` = w / h.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let (n, f) = (self.near, self.far);
        match self.projection {
            Projection::Perspective { fov_y_degrees } => {
                let s = 1.0 / (0.5 * fov_y_degrees.to_radians()).tan();
                Mat4::from_cols(
                    Vec4::new(s / aspect, 0.0, 0.0, 0.0),
                    Vec4::new(0.0, -s, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, f / (n - f), -1.0),
                    Vec4::new(0.0, 0.0, n * f / (n - f), 0.0),
                )
            }
            Projection::Orthographic { height } => {
                let width = height * aspect;
                Mat4::from_cols(
                    Vec4::new(2.0 / width, 0.0, 0.0, 0.0),
                    Vec4::new(0.0, -2.0 / height, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, 1.0 / (n - f), 0.0),
                    Vec4::new(0.0, 0.0, n / (n - f), 1.0),
                )
            }
        }
    }

    /// World → clip.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Unit vector from the target towards the eye: V for `viewer = "infinite"`.
    pub fn backward(&self) -> Vec3 {
        (self.eye - self.target).normalize()
    }

    /// Checks the camera's geometry; returns the offending field and what is wrong.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let forward = self.target - self.eye;
        if forward.length_squared() == 0.0 {
            return Err(("eye", "eye and target are the same point".into()));
        }
        if self.up.length_squared() == 0.0 {
            return Err(("up", "up must not be a zero vector".into()));
        }
        if forward.normalize().cross(self.up.normalize()).length() < 1e-6 {
            return Err(("up", "up is parallel to the viewing direction (target - eye)".into()));
        }
        if !self.near.is_finite() || self.near <= 0.0 {
            return Err(("near", format!("near must be positive (got {})", self.near)));
        }
        if !self.far.is_finite() || self.far <= self.near {
            return Err(("far", format!("far ({}) must be beyond near ({})", self.far, self.near)));
        }
        match self.projection {
            Projection::Perspective { fov_y_degrees: fov } if fov.is_nan() || fov <= 0.0 || fov >= 180.0 => {
                Err(("fov_y", format!("fov_y must be in (0, 180) degrees (got {fov})")))
            }
            Projection::Orthographic { height } if !height.is_finite() || height <= 0.0 => {
                Err(("height", format!("height must be positive (got {height})")))
            }
            _ => Ok(()),
        }
    }

    /// A perspective camera that frames a bounding sphere (`center`, `radius`) from the
    /// front, slightly right and above, for an image of `aspect` = w / h; fov_y 30°.
    pub fn framing(center: Vec3, radius: f32, aspect: f32) -> Camera {
        let fov_y_degrees: f32 = 30.0;
        let half_y = 0.5 * fov_y_degrees.to_radians();
        let half_x = (half_y.tan() * aspect).atan();
        let half = half_y.min(half_x);
        let radius = if radius > 0.0 { radius } else { 1.0 };
        // Distance at which the sphere touches the narrower side, plus a 10% margin.
        let distance = 1.1 * radius / half.sin();
        let direction = Vec3::new(0.35, 0.3, 1.0).normalize();
        Camera {
            projection: Projection::Perspective { fov_y_degrees },
            eye: center + distance * direction,
            target: center,
            up: Vec3::Y,
            near: (distance - 1.5 * radius).max(distance * 1e-3),
            far: distance + 1.5 * radius,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(projection: Projection) -> Camera {
        Camera {
            projection,
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            near: 1.0,
            far: 10.0,
        }
    }

    #[test]
    fn clip_space_is_vulkan() {
        for p in [Projection::Perspective { fov_y_degrees: 60.0 }, Projection::Orthographic { height: 4.0 }] {
            let m = camera(p).view_proj(1.0);
            let ndc = |w: Vec3| {
                let c = m * w.extend(1.0);
                c.truncate() / c.w
            };
            assert!(ndc(Vec3::new(0.0, 0.0, 4.0)).z.abs() < 1e-6, "near plane -> z = 0");
            assert!((ndc(Vec3::new(0.0, 0.0, -5.0)).z - 1.0).abs() < 1e-6, "far plane -> z = 1");
            assert!(ndc(Vec3::new(0.0, 1.0, 0.0)).y < 0.0, "world up is towards -y (top row)");
            assert!(ndc(Vec3::new(1.0, 0.0, 0.0)).x > 0.0, "world right is +x");
        }
    }

    #[test]
    fn bad_geometry_names_the_field() {
        let mut c = camera(Projection::Perspective { fov_y_degrees: 60.0 });
        c.target = c.eye;
        assert_eq!(c.check().unwrap_err().0, "eye");
        let mut c = camera(Projection::Perspective { fov_y_degrees: 60.0 });
        c.up = Vec3::Z;
        assert_eq!(c.check().unwrap_err().0, "up");
        c.up = Vec3::Y;
        c.far = 0.5;
        assert_eq!(c.check().unwrap_err().0, "far");
    }

    #[test]
    fn framing_sees_the_whole_sphere() {
        for aspect in [0.5, 1.0, 2.0] {
            let c = Camera::framing(Vec3::new(1.0, 2.0, 3.0), 2.0, aspect);
            let m = c.view_proj(aspect);
            for d in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
                let clip = m * (Vec3::new(1.0, 2.0, 3.0) + 2.0 * d).extend(1.0);
                let ndc = clip.truncate() / clip.w;
                assert!(ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0, "{aspect} {d}");
                assert!(ndc.z > 0.0 && ndc.z < 1.0, "{aspect} {d}");
            }
        }
    }
}
