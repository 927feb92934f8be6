//! OpenCV's pinhole camera: intrinsics K in pixels and extrinsics `[R|t]`, and the Vulkan
//! projection they give.
//!
//! OpenCV's conventions: camera axes x right, y down, z forward (the look direction); a point
//! `(x, y, z)` in camera space is seen at pixel `u = fx·x/z + cx`, `v = fy·y/z + cy`, where
//! pixel (0, 0) is the *centre* of the top-left pixel. Vulkan's framebuffer coordinates put
//! that centre at (0.5, 0.5), so the point lands at framebuffer `(u + 0.5, v + 0.5)`.

use super::error::{CameraError, PoseError};
use glam::{Mat3, Mat4, Vec3, Vec4};
use serde::Deserialize;

/// How far from orthonormal the rotation of `[R|t]` may be: max |RᵀR − I| over its entries.
/// A rotation written with 5 significant digits is within ~1e-5; f32 rounding of an exact one
/// within ~1e-7; a scaled or sheared matrix is well outside.
pub const ORTHONORMAL_TOLERANCE: f64 = 1e-4;

/// Pinhole intrinsics in pixels, OpenCV convention (no skew, no distortion).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intrinsics {
    /// Focal length in pixels along x (> 0).
    pub fx: f32,
    /// Focal length in pixels along y (> 0).
    pub fy: f32,
    /// Principal point x, pixels from the centre of the top-left pixel.
    pub cx: f32,
    /// Principal point y, pixels from the centre of the top-left pixel (y down).
    pub cy: f32,
}

impl Intrinsics {
    /// The K of a perspective camera with vertical field of view `fov_y_degrees` on a
    /// `width`×`height` image: square pixels, principal point at the image centre.
    pub fn from_fov_y(fov_y_degrees: f32, width: u32, height: u32) -> Intrinsics {
        let f = 0.5 * height as f32 / (0.5 * fov_y_degrees.to_radians()).tan();
        Intrinsics { fx: f, fy: f, cx: 0.5 * width as f32 - 0.5, cy: 0.5 * height as f32 - 0.5 }
    }

    /// K as rows: `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`.
    pub fn k(&self) -> [[f32; 3]; 3] {
        [[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]]
    }

    /// View (OpenGL axes) → clip (Vulkan) for a `width`×`height` image, near `n`, far `f`.
    /// With `(x_v, y_v, z_v) = (x, −y, −z)` of OpenCV camera space:
    /// `clip_x = (2fx/W)·x_v + (1 − 2(cx + ½)/W)·z_v`, `clip_y = −(2fy/H)·y_v + (1 − 2(cy + ½)/H)·z_v`,
    /// `clip_w = −z_v`, and `clip_z` as for [`super::Projection::Perspective`]; so the viewport
    /// puts the point at framebuffer `(fx·x/z + cx + ½, fy·y/z + cy + ½)`.
    pub fn projection_matrix(&self, width: u32, height: u32, n: f32, f: f32) -> Mat4 {
        let (w, h) = (width as f32, height as f32);
        Mat4::from_cols(
            Vec4::new(2.0 * self.fx / w, 0.0, 0.0, 0.0),
            Vec4::new(0.0, -2.0 * self.fy / h, 0.0, 0.0),
            Vec4::new(1.0 - 2.0 * (self.cx + 0.5) / w, 1.0 - 2.0 * (self.cy + 0.5) / h, f / (n - f), -1.0),
            Vec4::new(0.0, 0.0, n * f / (n - f), 0.0),
        )
    }

    /// The smallest angle between the optical axis and an edge of a `width`×`height` image
    /// (radians; not positive when the principal point lies outside the image).
    pub fn half_angle(&self, width: u32, height: u32) -> f32 {
        let (w, h) = (width as f32, height as f32);
        let (x, y) = (self.cx + 0.5, self.cy + 0.5);
        let edges = [x / self.fx, (w - x) / self.fx, y / self.fy, (h - y) / self.fy];
        edges.iter().map(|t| t.atan()).fold(f32::INFINITY, f32::min)
    }

    /// Checks the values ([`CameraError::key`] names the key at fault).
    pub fn check(&self) -> Result<(), CameraError> {
        for (key, v) in [("intrinsics.fx", self.fx), ("intrinsics.fy", self.fy)] {
            if !v.is_finite() || v <= 0.0 {
                return Err(CameraError::FocalLength { key, value: v });
            }
        }
        for (key, v) in [("intrinsics.cx", self.cx), ("intrinsics.cy", self.cy)] {
            if !v.is_finite() {
                return Err(CameraError::PrincipalPoint { key, value: v });
            }
        }
        Ok(())
    }
}

/// `[R|t]` as R and t.
pub fn split([r0, r1, r2]: [[f32; 4]; 3]) -> (Mat3, Vec3) {
    let r = Mat3::from_cols(
        Vec3::new(r0[0], r1[0], r2[0]),
        Vec3::new(r0[1], r1[1], r2[1]),
        Vec3::new(r0[2], r1[2], r2[2]),
    );
    (r, Vec3::new(r0[3], r1[3], r2[3]))
}

/// Checks that `[R|t]` is finite and R a rotation: orthonormal within
/// [`ORTHONORMAL_TOLERANCE`] and not a reflection.
pub fn check_world_to_camera(m: [[f32; 4]; 3]) -> Result<(), PoseError> {
    if m.iter().flatten().any(|v| !v.is_finite()) {
        return Err(PoseError::NotFinite { m });
    }
    let r = m.map(|row| row.map(f64::from));
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| r[k][i] * r[k][j]).sum();
            worst = worst.max((dot - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    if worst > ORTHONORMAL_TOLERANCE {
        return Err(PoseError::NotOrthonormal { worst, tolerance: ORTHONORMAL_TOLERANCE });
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    if det < 0.0 {
        return Err(PoseError::Reflection { det });
    }
    Ok(())
}
