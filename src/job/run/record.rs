//! What a run records of a frame: its swept values and camera in the manifest, its camera in
//! transforms.json, and its files' names relative to the manifest.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::camera::Projection;
use crate::error::{InputError, Result};
use crate::frame::passes::{Pass, Passes};
use crate::job::transforms::{self, TransformsView};
use crate::job::{FrameSpec, Job};
use crate::output::OutputKind;
use crate::scene::Scene;
use crate::scene::keys::MeshCache;

/// What a manifest line records of its frame's settings: each swept key's value.
pub(super) fn frame_values(job: &Job, frame: &FrameSpec) -> BTreeMap<String, serde_json::Value> {
    job.sweeps
        .iter()
        .zip(&frame.values)
        .map(|(s, &v)| (s.key.path().to_string(), serde_json::to_value(&s.values[v]).unwrap_or_default()))
        .collect()
}

/// How the manifest names a frame's files: relative to its own directory, as transforms.json
/// does, so that the output folder can move.
pub(super) struct Listing {
    pub(super) dir: PathBuf,
}

impl Listing {
    pub(super) fn new(manifest: Option<&Path>) -> Listing {
        let dir = manifest.and_then(Path::parent).map(Path::to_path_buf).unwrap_or_default();
        Listing { dir: std::path::absolute(&dir).unwrap_or(dir) }
    }

    pub(super) fn name(&self, path: &str) -> String {
        let absolute = std::path::absolute(path).unwrap_or_else(|_| PathBuf::from(path));
        transforms::relative_path(&absolute, &self.dir).unwrap_or_else(|| path.to_string())
    }
}

/// The manifest's record of a frame's camera: image size, K (pixels, OpenCV), world_to_camera
/// (OpenCV axes), near and far.
pub(super) fn camera_record(scene: &Scene) -> serde_json::Value {
    let (w, h) = (scene.image.width, scene.image.height);
    let camera = &scene.camera;
    let k = camera.intrinsics(w, h).map(|k| [[k.fx, 0.0, k.cx], [0.0, k.fy, k.cy], [0.0, 0.0, 1.0]]);
    serde_json::json!({
        "width": w,
        "height": h,
        "K": k,
        "world_to_camera": camera.world_to_camera_opencv(),
        "near": camera.near,
        "far": camera.far,
    })
}

/// Every frame of the job as a transforms.json camera, its image path relative to the file.
pub(super) fn transforms_views(job: &Job, meshes: &mut MeshCache) -> Result<Vec<TransformsView>> {
    let Some(file) = &job.outputs.transforms else { return Ok(Vec::new()) };
    let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut views = Vec::new();
    for k in 0..job.frame_count() {
        let frame = job.frame(k);
        let scene = job.scene_for(&frame, meshes)?;
        let (w, h) = (scene.image.width, scene.image.height);
        let k_camera = scene.camera.intrinsics(w, h).ok_or_else(|| {
            InputError::new("transforms.json holds pinhole cameras: an orthographic camera has none")
        })?;
        let image = job
            .path_for(&frame)
            .ok_or_else(|| InputError::new("transforms needs [output] path: the images it lists"))?;
        let relative = |path: String| transforms::relative_path(Path::new(&path), &dir).unwrap_or(path);
        let file_path = relative(image);
        // nerfstudio reads a depth `.npy` in scene units and a mask image beside each frame.
        let files = job.files_for(&frame);
        let single = |pass: Pass, kind: OutputKind| {
            let f =
                files.iter().find(|f| f.passes == Passes::NONE.with(pass) && f.kind == kind && !f.preview)?;
            Some(relative(f.path.clone())).filter(|p| *p != file_path)
        };
        let (depth_file_path, mask_path) =
            (single(Pass::Depth, OutputKind::Npy), single(Pass::Mask, OutputKind::Png));
        let c2w = scene.camera.camera_to_world_opengl().transpose().to_cols_array_2d();
        views.push(TransformsView {
            file_path,
            fx: f64::from(k_camera.fx),
            fy: f64::from(k_camera.fy),
            cx: f64::from(k_camera.cx),
            cy: f64::from(k_camera.cy),
            width: w,
            height: h,
            camera_to_world: c2w.map(|row| row.map(f64::from)),
            fov_y_degrees: match scene.camera.projection {
                Projection::Perspective { fov_y_degrees } => Some(f64::from(fov_y_degrees)),
                _ => None,
            },
            depth_file_path,
            mask_path,
        });
    }
    Ok(views)
}
