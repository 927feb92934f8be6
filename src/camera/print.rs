//! A camera as text: a `[camera]` TOML block that gives the same camera back, and its OpenCV
//! K and [R|t].
//!
//! Numbers are printed exactly: the shortest decimal that reads back as the same f32 (TOML
//! readers go through f64, so where that one would round differently, the f64 value's).

use super::spec::{CameraSpec, ProjectionKind, Up};
use super::{Camera, Pose, Projection};

impl Camera {
    /// The camera as a `[camera]` TOML block, with every value explicit (`near` and `far`
    /// too), so that pasted into any scene it gives this camera bit for bit.
    pub fn to_toml(&self) -> String {
        CameraSpec::from(self).to_toml()
    }

    /// K and [R|t] in OpenCV's convention for a `width`×`height` image, two lines.
    pub fn opencv_text(&self, width: u32, height: u32) -> String {
        let k = match self.intrinsics(width, height) {
            Some(k) => {
                let [r0, r1, r2] = k.k();
                format!("K = [{}, {}, {}]", row(&r0), row(&r1), row(&r2))
            }
            None => "K = none: an orthographic camera has no pinhole intrinsics".to_string(),
        };
        let [r0, r1, r2] = self.world_to_camera_opencv();
        format!("{k}\n[R|t] = [{}, {}, {}]\n", row(&r0), row(&r1), row(&r2))
    }
}

impl From<&Camera> for CameraSpec {
    /// The keys that give `camera` back exactly: eye, target and up or world_to_camera;
    /// fov_y, projection and height, or intrinsics; near and far.
    fn from(camera: &Camera) -> CameraSpec {
        let mut spec = CameraSpec { near: Some(camera.near), far: Some(camera.far), ..CameraSpec::default() };
        match camera.pose {
            Pose::LookAt { eye, target, up } => {
                spec.eye = Some(eye.to_array());
                spec.target = Some(target.to_array());
                spec.up = Some(Up::Vector(up.to_array()));
            }
            Pose::WorldToCamera(m) => spec.world_to_camera = Some(m),
            Pose::CameraToWorld { .. } => {
                let rows = camera.camera_to_world_opengl().transpose().to_cols_array_2d();
                spec.camera_to_world = Some(rows);
            }
        }
        match camera.projection {
            Projection::Perspective { fov_y_degrees } => spec.fov_y = Some(fov_y_degrees),
            Projection::Orthographic { height } => {
                spec.projection = Some(ProjectionKind::Orthographic);
                spec.height = Some(height);
            }
            Projection::Pinhole(k) => spec.intrinsics = Some(k),
        }
        spec
    }
}

impl CameraSpec {
    /// The keys given, as a `[camera]` TOML block.
    pub fn to_toml(&self) -> String {
        let mut out = String::from("[camera]\n");
        let mut key = |key: &str, value: String| out.push_str(&format!("{key} = {value}\n"));
        if let Some(p) = self.projection {
            key(
                "projection",
                quoted(if p == ProjectionKind::Orthographic { "orthographic" } else { "perspective" }),
            );
        }
        for (name, v) in [("eye", self.eye), ("target", self.target)] {
            if let Some(v) = v {
                key(name, row(&v));
            }
        }
        match self.up {
            Some(Up::Vector(v)) => key("up", row(&v)),
            Some(Up::Axis(a)) => key("up", quoted(a.name())),
            None => {}
        }
        for (name, v) in [("fov_y", self.fov_y), ("height", self.height)] {
            if let Some(v) = v {
                key(name, number(v));
            }
        }
        if let Some(k) = self.intrinsics {
            let fields = format!(
                "fx = {}, fy = {}, cx = {}, cy = {}",
                number(k.fx),
                number(k.fy),
                number(k.cx),
                number(k.cy)
            );
            key("intrinsics", format!("{{ {fields} }}"));
        }
        if let Some([r0, r1, r2]) = self.world_to_camera {
            key("world_to_camera", format!("[\n    {},\n    {},\n    {},\n]", row(&r0), row(&r1), row(&r2)));
        }
        if let Some(rows) = self.camera_to_world {
            let rows: Vec<String> = rows.iter().map(|r| format!("    {},\n", row(r))).collect();
            key("camera_to_world", format!("[\n{}]", rows.concat()));
        }
        if let Some(v) = self.view {
            key("view", quoted(v.name()));
        }
        for (name, v) in [
            ("azimuth", self.azimuth),
            ("elevation", self.elevation),
            ("distance", self.distance),
            ("near", self.near),
            ("far", self.far),
        ] {
            if let Some(v) = v {
                key(name, number(v));
            }
        }
        out
    }
}

fn quoted(s: &str) -> String {
    format!("\"{s}\"")
}

/// `[a, b, c]` of exact numbers.
fn row(values: &[f32]) -> String {
    let numbers: Vec<String> = values.iter().map(|&v| number(v)).collect();
    format!("[{}]", numbers.join(", "))
}

/// `x` as a TOML float that reads back as the same f32 bits.
pub(crate) fn number(x: f32) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    // `{:?}` always writes a float ("1.0", "1e-7", "-0.0"), never a TOML integer.
    let short = format!("{x:?}");
    let reads_back = short.parse::<f64>().is_ok_and(|v| (v as f32).to_bits() == x.to_bits());
    if reads_back { short } else { format!("{:?}", f64::from(x)) }
}
