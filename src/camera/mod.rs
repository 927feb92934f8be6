//! The camera: a pose (where it is and which way it looks) and a projection into Vulkan's clip
//! space, stated once here for every renderer: **x right, y down, z in 0..1** (depth 0 at the
//! near plane). The projection flips y so that the camera's "up" is the top row of the image,
//! which keeps counter-clockwise-as-seen triangles front-facing
//! (`VK_FRONT_FACE_COUNTER_CLOCKWISE`).
//!
//! Camera space is OpenGL's here: x right, y up, looking down −z (so z is *back*). OpenCV's
//! axes (x right, y down, z forward) appear only where a user gives or asks for them, in
//! `opencv`.
//!
//! - `opencv`: intrinsics K, extrinsics [R|t], the pinhole projection.
//! - `views`: up axes, named views and orbits around a bounding sphere.
//! - `spec`: [`CameraSpec`], the camera as a user describes it, resolved against a scene.
//! - `mod@print`: a camera as a `[camera]` TOML block, and as K and [R|t].

pub(crate) mod error;
pub(crate) mod opencv;
pub(crate) mod print;
pub(crate) mod spec;
pub(crate) mod views;

use glam::{Mat3, Mat4, Vec3, Vec4};

pub use error::{CameraError, PoseError};
pub use opencv::Intrinsics;
pub use spec::MAX_EYE_DISTANCE;
pub use spec::{CameraSpec, DEFAULT_FOV_Y, ProjectionKind, Up};
pub use views::{Orbit, UpAxis, View};

/// How the camera maps view space to clip space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Vertical field of view, degrees (0 < fov_y < 180); square pixels, centred.
    Perspective {
        /// The full vertical angle, top to bottom of the image, in degrees.
        fov_y_degrees: f32,
    },
    /// Visible height in world units at every depth; width follows the aspect ratio.
    Orthographic {
        /// The visible height, world units.
        height: f32,
    },
    /// A pinhole camera given by its intrinsics in pixels (OpenCV convention).
    Pinhole(Intrinsics),
}

/// Where the camera is and which way it looks, kept as it was given, so that [`Camera::view`]
/// reproduces the given numbers exactly and [`Camera::to_toml`] prints them back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pose {
    /// At `eye`, looking at `target`, `up` towards the top of the image (any vector not
    /// parallel to the viewing direction).
    LookAt {
        /// The centre of projection, world space.
        eye: Vec3,
        /// A world-space point on the viewing axis, seen at the image centre (`!= eye`).
        target: Vec3,
        /// World-space direction towards the top of the image; need not be unit or
        /// orthogonal to the view, only not parallel to it.
        up: Vec3,
    },
    /// OpenCV extrinsics `[R|t]`, rows of world → camera: `x_cam = R·x_world + t` with camera
    /// axes x right, y down, z forward. R is orthonormal with det +1 (see [`Camera::check`]).
    WorldToCamera([[f32; 4]; 3]),
    /// Camera → world in OpenGL / Blender camera axes (nerfstudio's `transform_matrix`): the
    /// orientation's columns right, up, back, and the eye. The view matrix is built from them
    /// as look-at builds it from its axes, so a look-at camera written this way (by
    /// [`Camera::camera_to_world_opengl`]) reads back to the same view matrix, bit for bit.
    CameraToWorld {
        /// Columns: the camera's right, up and back axes, in world space (orthonormal, det +1).
        orientation: Mat3,
        /// The centre of projection, world space.
        eye: Vec3,
    },
}

impl Pose {
    /// The eye (the centre of projection) in world space: `−Rᵀt` for extrinsics.
    pub fn eye(&self) -> Vec3 {
        match *self {
            Pose::LookAt { eye, .. } | Pose::CameraToWorld { eye, .. } => eye,
            Pose::WorldToCamera(m) => {
                let (r, t) = opencv::split(m);
                -(r.transpose() * t)
            }
        }
    }
}

/// Where the camera is, what it sees, and how it projects it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// View space → clip space (Vulkan's: y down, z in 0..1).
    pub projection: Projection,
    /// World space → view space.
    pub pose: Pose,
    /// Distance to the near plane (> 0).
    pub near: f32,
    /// Distance to the far plane (> near).
    pub far: f32,
}

impl Camera {
    /// A camera at `eye` looking at `target`, `up` towards the top of the image.
    ///
    /// ```
    /// use glam::{Vec3, Vec4};
    /// use vkshade::camera::{Camera, Projection};
    ///
    /// let projection = Projection::Perspective { fov_y_degrees: 45.0 };
    /// let camera = Camera::look_at(projection, Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 0.1, 100.0);
    /// // The target lands in the middle of the image, in Vulkan's clip space (z in 0..1).
    /// let clip = camera.view_proj(640, 480) * Vec4::new(0.0, 0.0, 0.0, 1.0);
    /// let ndc = clip.truncate() / clip.w;
    /// assert!(ndc.x.abs() < 1e-6 && ndc.y.abs() < 1e-6 && (0.0..1.0).contains(&ndc.z));
    /// // And as OpenCV would have it: K from the field of view, [R|t] world to camera.
    /// let k = camera.intrinsics(640, 480).unwrap();
    /// assert!((k.cx - 320.0).abs() <= 0.5 && (k.cy - 240.0).abs() <= 0.5);
    /// ```
    pub fn look_at(projection: Projection, eye: Vec3, target: Vec3, up: Vec3, near: f32, far: f32) -> Camera {
        Camera { projection, pose: Pose::LookAt { eye, target, up }, near, far }
    }

    /// A pinhole camera from OpenCV intrinsics (pixels) and extrinsics (`[R|t]`, world →
    /// camera, rows). Check it with [`Camera::check`].
    pub fn from_opencv(
        intrinsics: Intrinsics,
        world_to_camera: [[f32; 4]; 3],
        near: f32,
        far: f32,
    ) -> Camera {
        Camera {
            projection: Projection::Pinhole(intrinsics),
            pose: Pose::WorldToCamera(world_to_camera),
            near,
            far,
        }
    }

    /// The eye (the centre of projection) in world space.
    pub fn eye(&self) -> Vec3 {
        self.pose.eye()
    }

    /// Camera → world rotation: columns right, up, back (OpenGL camera axes).
    pub fn orientation(&self) -> Mat3 {
        match self.pose {
            Pose::LookAt { eye, target, up } => {
                let (right, up, forward) = look_at_axes(eye, target, up);
                Mat3::from_cols(right, up, -forward)
            }
            Pose::WorldToCamera(m) => {
                let (r, _) = opencv::split(m);
                Mat3::from_cols(r.row(0), -r.row(1), -r.row(2))
            }
            Pose::CameraToWorld { orientation, .. } => orientation,
        }
    }

    /// World → view: eye at the origin looking down −z, y up.
    pub fn view(&self) -> Mat4 {
        match self.pose {
            Pose::LookAt { eye, target, up } => {
                let (right, up, forward) = look_at_axes(eye, target, up);
                view_from_axes(right, up, forward, eye)
            }
            Pose::CameraToWorld { orientation: r, eye } => view_from_axes(r.x_axis, r.y_axis, -r.z_axis, eye),
            // diag(1, −1, −1) · [R|t]: OpenCV's y down and z forward become y up and z back.
            Pose::WorldToCamera([r0, r1, r2]) => Mat4::from_cols(
                Vec4::new(r0[0], -r1[0], -r2[0], 0.0),
                Vec4::new(r0[1], -r1[1], -r2[1], 0.0),
                Vec4::new(r0[2], -r1[2], -r2[2], 0.0),
                Vec4::new(r0[3], -r1[3], -r2[3], 1.0),
            ),
        }
    }

    /// View → clip, Vulkan convention (y down, z in 0..1), for a `width`×`height` image.
    pub fn projection_matrix(&self, width: u32, height: u32) -> Mat4 {
        let (n, f) = (self.near, self.far);
        let aspect = width as f32 / height as f32;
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
            Projection::Pinhole(k) => k.projection_matrix(width, height, n, f),
        }
    }

    /// World → clip for a `width`×`height` image.
    pub fn view_proj(&self, width: u32, height: u32) -> Mat4 {
        self.projection_matrix(width, height) * self.view()
    }

    /// Unit vector along the camera's back axis (from the target towards the eye): V for
    /// `viewer = "infinite"`.
    pub fn backward(&self) -> Vec3 {
        match self.pose {
            Pose::LookAt { eye, target, .. } => (eye - target).normalize(),
            Pose::WorldToCamera(m) => -opencv::split(m).0.row(2).normalize(),
            Pose::CameraToWorld { orientation, .. } => orientation.z_axis,
        }
    }

    /// The pinhole intrinsics this camera has at `width`×`height`: its own, or for a
    /// perspective camera the equivalent K (square pixels, principal point at the centre).
    /// An orthographic camera has none.
    pub fn intrinsics(&self, width: u32, height: u32) -> Option<Intrinsics> {
        match self.projection {
            Projection::Perspective { fov_y_degrees } => {
                Some(Intrinsics::from_fov_y(fov_y_degrees, width, height))
            }
            Projection::Orthographic { .. } => None,
            Projection::Pinhole(k) => Some(k),
        }
    }

    /// The extrinsics `[R|t]` in OpenCV axes (x right, y down, z forward), rows of world →
    /// camera; exactly as given for a camera made by [`Camera::from_opencv`].
    pub fn world_to_camera_opencv(&self) -> [[f32; 4]; 3] {
        match self.pose {
            Pose::LookAt { .. } | Pose::CameraToWorld { .. } => {
                let m = self.view();
                // The view's rows 0, 1, 2 with rows 1 and 2 negated (exact).
                let row = |i: usize, sign: f32| {
                    let r = m.row(i);
                    [sign * r.x, sign * r.y, sign * r.z, sign * r.w]
                };
                [row(0, 1.0), row(1, -1.0), row(2, -1.0)]
            }
            Pose::WorldToCamera(m) => m,
        }
    }

    /// Camera → world in OpenGL camera axes (columns right, up, back, eye): nerfstudio's and
    /// instant-ngp's `transform_matrix`.
    pub fn camera_to_world_opengl(&self) -> Mat4 {
        let r = self.orientation();
        Mat4::from_cols(
            r.x_axis.extend(0.0),
            r.y_axis.extend(0.0),
            r.z_axis.extend(0.0),
            self.eye().extend(1.0),
        )
    }

    /// Checks the camera's geometry ([`CameraError::key`] names the key at fault).
    pub fn check(&self) -> Result<(), CameraError> {
        match self.pose {
            Pose::LookAt { eye, target, up } => {
                let forward = target - eye;
                if forward.length_squared() == 0.0 {
                    return Err(CameraError::SamePoint);
                }
                if !forward.length_squared().is_finite() {
                    // Not a fault of `up`: the direction cannot be normalised in f32.
                    return Err(CameraError::TooFarApart);
                }
                if up.length_squared() == 0.0 {
                    return Err(CameraError::ZeroUp);
                }
                if forward.normalize().cross(up.normalize()).length() < 1e-6 {
                    return Err(CameraError::UpParallel);
                }
            }
            Pose::WorldToCamera(m) => opencv::check_world_to_camera(m)
                .map_err(|source| CameraError::Pose { key: "world_to_camera", source })?,
            Pose::CameraToWorld { .. } => {
                let m = self.world_to_camera_opencv();
                opencv::check_world_to_camera(m)
                    .map_err(|source| CameraError::Pose { key: "camera_to_world", source })?;
            }
        }
        if !self.near.is_finite() || self.near <= 0.0 {
            return Err(CameraError::Near { near: self.near });
        }
        if !self.far.is_finite() || self.far <= self.near {
            return Err(CameraError::Far { far: self.far, near: self.near });
        }
        match self.projection {
            Projection::Perspective { fov_y_degrees: fov } if fov.is_nan() || fov <= 0.0 || fov >= 180.0 => {
                Err(CameraError::FovY { fov_y: fov })
            }
            Projection::Orthographic { height } if !height.is_finite() || height <= 0.0 => {
                Err(CameraError::Height { height })
            }
            Projection::Pinhole(k) => k.check(),
            _ => Ok(()),
        }
    }

    /// A perspective camera that frames a bounding sphere (`center`, `radius`) from the
    /// front, slightly right and above, for an image of `aspect` = w / h; fov_y 30°.
    pub fn framing(center: Vec3, radius: f32, aspect: f32) -> Camera {
        let fov_y_degrees = views::FRAMING_FOV_Y;
        let distance = views::framing_distance(radius, views::half_angle(fov_y_degrees, aspect));
        let radius = views::framing_radius(radius);
        let eye = center + distance * views::FRAMING_DIRECTION.normalize();
        let near = (distance - 1.5 * radius).max(distance * 1e-3);
        let far = distance + 1.5 * radius;
        Camera::look_at(Projection::Perspective { fov_y_degrees }, eye, center, Vec3::Y, near, far)
    }
}

/// World → view from the camera's axes in world space and its eye: rows right, up, −forward,
/// translated by the eye.
fn view_from_axes(right: Vec3, up: Vec3, forward: Vec3, eye: Vec3) -> Mat4 {
    Mat4::from_cols(
        Vec4::new(right.x, up.x, -forward.x, 0.0),
        Vec4::new(right.y, up.y, -forward.y, 0.0),
        Vec4::new(right.z, up.z, -forward.z, 0.0),
        Vec4::new(-right.dot(eye), -up.dot(eye), forward.dot(eye), 1.0),
    )
}

/// The look-at frame: right, up (both unit) and forward, computed as `view` always has.
fn look_at_axes(eye: Vec3, target: Vec3, up: Vec3) -> (Vec3, Vec3, Vec3) {
    let forward = (target - eye).normalize();
    let right = forward.cross(up).normalize();
    let up = right.cross(forward);
    (right, up, forward)
}

#[cfg(test)]
mod tests;
