//! Whether a scene shows anything: a check on the CPU, before rendering, for the images that
//! would otherwise come out all background without a word — every triangle degenerate, or
//! outside the view volume (beside or behind the camera, before the near plane or past the
//! far one).

use glam::{Vec3, Vec4};

use super::Scene;

/// Why nothing of the scene can be seen, if so.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NothingInView {
    /// Every triangle has zero area.
    Degenerate,
    /// Every triangle with area lies wholly outside one plane of the view volume.
    OutsideTheView,
}

impl NothingInView {
    /// In words, for a warning.
    pub fn describe(self) -> &'static str {
        match self {
            NothingInView::Degenerate => "every triangle has zero area",
            NothingInView::OutsideTheView => {
                "every triangle is outside the view (beside or behind the camera, nearer than \
                 `near` or farther than `far`)"
            }
        }
    }
}

/// `Some(why)` when no triangle of `scene` can cover a pixel; stops at the first triangle
/// that may, so a scene in view costs next to nothing. Conservative: `None` does not promise
/// a covered pixel (a triangle can straddle two planes of the volume and miss it).
pub fn nothing_in_view(scene: &Scene) -> Option<NothingInView> {
    let clip_from_world = scene.camera.view_proj(scene.image.width, scene.image.height);
    let mut any_area = false;
    for object in &scene.objects {
        let clip_from_object = clip_from_world * object.transform.matrix();
        let world = object.transform.matrix();
        let mesh = &object.mesh;
        for t in mesh.indices.chunks_exact(3) {
            let p = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            let [a, b, c] = p.map(|p| world.transform_point3(p));
            if (b - a).cross(c - a) == Vec3::ZERO {
                continue;
            }
            any_area = true;
            let clip = p.map(|p| clip_from_object * p.extend(1.0));
            if !outside_one_plane(&clip) {
                return None;
            }
        }
    }
    Some(if any_area { NothingInView::OutsideTheView } else { NothingInView::Degenerate })
}

/// Whether all three clip-space vertices lie outside the same plane of Vulkan's view volume
/// (`-w <= x, y <= w`, `0 <= z <= w`).
fn outside_one_plane(clip: &[Vec4; 3]) -> bool {
    let planes: [fn(Vec4) -> bool; 6] =
        [|v| v.x < -v.w, |v| v.x > v.w, |v| v.y < -v.w, |v| v.y > v.w, |v| v.z < 0.0, |v| v.z > v.w];
    planes.iter().any(|outside| clip.iter().all(|&v| outside(v)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(text: &str) -> Scene {
        crate::scene::parse::parse(text, None).unwrap()
    }

    #[test]
    fn a_framed_scene_is_in_view_and_one_behind_the_camera_is_not() {
        assert_eq!(nothing_in_view(&scene("[[objects]]\nmesh = \"sphere\"\n")), None);
        let behind =
            "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 10.0]\n[[objects]]\nmesh = \"sphere\"\n";
        assert_eq!(nothing_in_view(&scene(behind)), Some(NothingInView::OutsideTheView));
        let past_far =
            "[camera]\neye = [0.0, 0.0, 50.0]\nnear = 1.0\nfar = 10.0\n[[objects]]\nmesh = \"sphere\"\n";
        assert_eq!(nothing_in_view(&scene(past_far)), Some(NothingInView::OutsideTheView));
    }
}
