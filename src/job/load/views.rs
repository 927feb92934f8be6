//! A job's views: the caller's, else the file's `[views]` (an orbit, named views, camera tables
//! or a transforms.json), else the scene's own camera. Each view's camera keys are laid over the
//! scene's (the file's `[camera]` with the caller's keys over it) and resolved once, here.

use std::path::Path;

use super::input::Input;
use super::tables::RawJob;
use super::{JobSource, MAX_FRAMES, OrbitSpec, ViewsSpec};
use crate::camera::{CameraSpec, Intrinsics};
use crate::error::{InputError, Result};
use crate::job::error::ViewsError;
use crate::job::{View, transforms};
use crate::scene::Scene;
use crate::scene::locate::KeyPath;

/// The views of the job: the caller's over the file's; with neither, the scene's camera.
pub(super) fn of_job(
    source: &JobSource,
    raw: &RawJob,
    input: &Input,
    scene: &Scene,
    camera: &CameraSpec,
) -> Result<Vec<View>> {
    // A transforms.json's own image size gives way only to one the user chose.
    let image_sized = raw.image.as_ref().is_some_and(|i| i.width.is_some() || i.height.is_some());
    let sized = source.size.is_some() || (input.own_size && image_sized);
    let views = Views { scene, bounds: scene.bounding_sphere(), camera, sized };
    match (&source.views, &raw.views) {
        (Some(v), _) => views
            .of(v, Path::new(""))
            .map_err(|m| InputError::new(m.to_string()).key(source.names.views).into()),
        (None, Some(v)) => views.of(v, &input.base).map_err(|m| input.fail(&KeyPath::root("views"), &m)),
        (None, None) => {
            Ok(vec![View { name: "camera".into(), camera: scene.camera, size: None, file_path: None }])
        }
    }
}

type Made = std::result::Result<Vec<View>, ViewsError>;

/// What each view's camera is resolved against.
struct Views<'a> {
    scene: &'a Scene,
    /// The scene's bounding sphere, which each camera frames.
    bounds: (glam::Vec3, f32),
    /// The scene's camera keys, which each view's lie over.
    camera: &'a CameraSpec,
    /// Whether the image size is the user's, which a transforms.json's sizes give way to.
    sized: bool,
}

impl Views<'_> {
    /// The views of `spec` (exactly one of its kinds), its files relative to `base`.
    fn of(&self, spec: &ViewsSpec, base: &Path) -> Made {
        let given = [spec.orbit.is_some(), spec.named.is_some(), spec.file.is_some(), spec.cameras.is_some()];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(ViewsError::NotOneKind);
        }
        if let Some(orbit) = spec.orbit {
            return self.orbit(orbit);
        }
        if let Some(names) = &spec.named {
            return self.named(names);
        }
        if let Some(cameras) = &spec.cameras {
            return self.cameras(cameras);
        }
        self.file(&base.join(spec.file.as_ref().expect("one of the four")))
    }

    /// The view `name` of camera keys `spec` over the scene's, at `size` (else the scene's).
    fn resolve(&self, name: String, spec: CameraSpec, size: Option<(u32, u32)>) -> Result<View, ViewsError> {
        let (w, h) = size.unwrap_or((self.scene.image.width, self.scene.image.height));
        let camera = spec
            .over(self.camera)
            .resolve(self.bounds, w, h)
            .map_err(|source| ViewsError::Camera { view: name.clone(), source })?;
        Ok(View { name, camera, size, file_path: None })
    }

    /// `count` azimuths, evenly spaced from `start`.
    fn orbit(&self, orbit: OrbitSpec) -> Made {
        if orbit.count == 0 || orbit.count > MAX_FRAMES {
            return Err(ViewsError::OrbitCount { count: orbit.count });
        }
        let start = orbit.start.unwrap_or(0.0);
        (0..orbit.count)
            .map(|k| {
                let azimuth = start + 360.0 * k as f32 / orbit.count as f32;
                let spec = CameraSpec {
                    azimuth: Some(azimuth),
                    elevation: Some(orbit.elevation.unwrap_or(0.0)),
                    distance: orbit.distance,
                    ..CameraSpec::default()
                };
                let name = format!("azimuth {}", crate::job::template::format_float(f64::from(azimuth)));
                self.resolve(name, spec, None)
            })
            .collect()
    }

    /// Named views: `front`, `iso`, ...
    fn named(&self, names: &[String]) -> Made {
        if names.is_empty() {
            return Err(ViewsError::Empty { list: "named" });
        }
        names
            .iter()
            .map(|n| {
                let view = n.parse().map_err(ViewsError::UnknownName)?;
                self.resolve(n.clone(), CameraSpec { view: Some(view), ..CameraSpec::default() }, None)
            })
            .collect()
    }

    /// Camera tables, each over the scene's.
    fn cameras(&self, cameras: &[CameraSpec]) -> Made {
        if cameras.is_empty() {
            return Err(ViewsError::Empty { list: "cameras" });
        }
        cameras
            .iter()
            .enumerate()
            .map(|(i, c)| self.resolve(format!("cameras[{i}]"), c.clone(), None))
            .collect()
    }

    /// The cameras of a nerfstudio / instant-ngp `transforms.json`, at their own sizes unless
    /// the user chose one.
    fn file(&self, file: &Path) -> Made {
        let size = (self.scene.image.width, self.scene.image.height);
        let read = transforms::read(file, self.sized.then_some(size))
            .map_err(|e| ViewsError::File { message: e.to_string() })?;
        for warning in &read.warnings {
            crate::terminal::warn(warning);
        }
        read.views
            .iter()
            .map(|v| {
                let intrinsics =
                    Intrinsics { fx: v.fx as f32, fy: v.fy as f32, cx: v.cx as f32, cy: v.cy as f32 };
                // vkshade's own perspective cameras come back as they were, where the file's K
                // is still theirs (not scaled to another size, not edited).
                let fov_y = v.fov_y_degrees.map(|f| f as f32).filter(|&f| {
                    f > 0.0 && f < 180.0 && Intrinsics::from_fov_y(f, v.width, v.height) == intrinsics
                });
                let spec = CameraSpec {
                    intrinsics: fov_y.is_none().then_some(intrinsics),
                    fov_y,
                    camera_to_world: Some(v.camera_to_world.map(|row| row.map(|x| x as f32))),
                    ..CameraSpec::default()
                };
                let size = (!self.sized).then_some((v.width, v.height));
                let mut view = self.resolve(v.file_path.clone(), spec, size)?;
                view.file_path = Some(v.file_path.clone());
                Ok(view)
            })
            .collect()
    }
}
