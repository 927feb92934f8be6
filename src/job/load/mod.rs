//! A job from a scene file's `[views]`, `[[sweep]]` and `[output]`, and from its caller's
//! overrides ([`JobSource`]), which win over the file's. Every error names the file, line and
//! key (or the caller's name for what it gave, [`CallerNames`]).
//!
//! Paths in the file are relative to its directory, like its meshes; paths from the caller are
//! relative to the working directory.
//!
//! The overrides go in before anything is resolved: the size, mode, samples and camera keys
//! into the scene's parse (`ParseOptions`), whose camera keys the views then lay theirs over;
//! the views, sweeps and outputs over the file's own tables (`tables.rs`, `views.rs`). The
//! input itself, a scene file, the demo or a bare mesh built as a one-object scene, is
//! `input.rs`.

mod input;
mod tables;
mod views;

use std::path::PathBuf;

use serde::Deserialize;

use super::{Job, JobInput, OutputKey, Sweep, View};
use crate::camera::CameraSpec;
use crate::error::{Error, InputError, Result};
use crate::frame::passes::Passes;
use crate::scene::Scene;
use crate::scene::locate::{KeyPath, locate};
use crate::scene::parse::ParseOptions;
use crate::shading::Interpolation;
use input::Input;
use tables::RawJob;

/// Frames shown per second in an animation, when `[output]` gives none.
pub const DEFAULT_ANIMATION_FPS: f32 = 12.0;

/// Where a job comes from: an input and what the command line says over it.
#[derive(Debug, Clone, Default)]
pub struct JobSource {
    /// A scene file (`.toml`), a mesh (`.obj`, `.ply`, `.stl`) or a built-in mesh name; `None`: the
    /// demo.
    pub input: Option<String>,
    /// Image size over the scene's.
    pub size: Option<(u32, u32)>,
    /// Interpolation mode over the scene's `[shading] interpolation` (`--mode`).
    pub mode: Option<Interpolation>,
    /// Samples per pixel over the scene's `[image] samples` (`--samples`).
    pub samples: Option<u32>,
    /// Camera keys over the scene's `[camera]` (`--view`, `--azimuth`, ...).
    pub camera: Option<CameraSpec>,
    /// Views replacing the file's `[views]` (`--orbit`, `--views`, `--views-file`).
    pub views: Option<ViewsSpec>,
    /// Sweeps after the file's (`--sweep KEY=V,...`).
    pub sweeps: Vec<(String, Vec<toml::Value>)>,
    /// Outputs over the file's `[output]`, each relative to the working directory.
    pub path: Option<String>,
    /// `--manifest`: one JSON line per frame ([`Outputs::manifest`](super::Outputs::manifest)).
    pub manifest: Option<PathBuf>,
    /// `--transforms`: the frames' cameras as a nerfstudio `transforms.json`.
    pub transforms: Option<PathBuf>,
    /// `--sheet`: a contact sheet of every frame.
    pub sheet: Option<PathBuf>,
    /// `--animation`: an animated PNG of the frames in order.
    pub animation: Option<PathBuf>,
    /// Passes over the file's `[output] passes` (`--passes`).
    pub passes: Option<Passes>,
    /// False-colour previews of the ID passes (`--id-preview`, `[output] id_preview`).
    pub id_preview: bool,
    /// The image path when neither the command line nor `[output]` gives one (`vkshade.png`
    /// for the binary; `None`: no images, the pixels go to the caller only).
    pub default_path: Option<String>,
    /// Let the scene file's `[output]` write outside its folder (`--output-anywhere`,
    /// [`Outputs::anywhere`](super::Outputs::anywhere)).
    pub output_anywhere: bool,
    /// How messages name what this source gives over the scene file.
    pub names: CallerNames,
}

/// How a caller names, in messages, what it gives over a scene file: the binary's flags
/// (`--sweep`), or by default a library caller's plain words (`sweep`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CallerNames {
    /// [`JobSource::views`].
    pub views: &'static str,
    /// [`JobSource::views`]' file, as an input the job must not write over.
    pub views_file: &'static str,
    /// [`JobSource::sweeps`].
    pub sweep: &'static str,
    /// [`JobSource::path`].
    pub path: &'static str,
    /// [`JobSource::manifest`].
    pub manifest: &'static str,
    /// [`JobSource::transforms`].
    pub transforms: &'static str,
    /// [`JobSource::sheet`].
    pub sheet: &'static str,
    /// [`JobSource::animation`].
    pub animation: &'static str,
    /// What to do to write a scene file's output outside its folder, completing "to write
    /// there, ...".
    pub write_anywhere: &'static str,
}

impl Default for CallerNames {
    fn default() -> Self {
        CallerNames {
            views: "views",
            views_file: "the views file",
            sweep: "sweep",
            path: "output path",
            manifest: "manifest",
            transforms: "transforms",
            sheet: "sheet",
            animation: "animation",
            write_anywhere: "give the path in the job source, or let it write anywhere",
        }
    }
}

impl CallerNames {
    /// The name of output `key` when the caller gives it.
    pub fn output(&self, key: OutputKey) -> &'static str {
        match key {
            OutputKey::Path => self.path,
            OutputKey::Manifest => self.manifest,
            OutputKey::Transforms => self.transforms,
            OutputKey::Sheet => self.sheet,
            OutputKey::Animation => self.animation,
        }
    }
}

/// `[views]`: exactly one of its keys.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewsSpec {
    /// Evenly spaced azimuths around the framing.
    pub orbit: Option<OrbitSpec>,
    /// Named views: `front`, `iso`, ...
    pub named: Option<Vec<String>>,
    /// A nerfstudio / instant-ngp `transforms.json`.
    pub file: Option<PathBuf>,
    /// Camera tables, each laid over the scene's `[camera]`.
    pub cameras: Option<Vec<CameraSpec>>,
}

/// `orbit = { count = 36, elevation = 20.0 }`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitSpec {
    /// How many views, spaced `360 / count` degrees apart (required, at least 1).
    pub count: usize,
    /// Degrees above the equator (default 0).
    pub elevation: Option<f32>,
    /// Azimuth of the first view, degrees (default 0, the front).
    pub start: Option<f32>,
    /// A factor of the framing distance (default 1).
    pub distance: Option<f32>,
}

/// Loads the job `source` describes.
pub fn load(source: &JobSource) -> Result<Job> {
    let input = Input::read(source.input.as_deref())?;
    let (raw, raw_scene) = input.read_tables()?;
    let parsed = input.scene(
        raw_scene,
        &ParseOptions {
            base: Some(&input.base),
            size: source.size,
            camera: source.camera.as_ref(),
            mode: source.mode,
            samples: source.samples,
        },
    )?;
    let scene = parsed.scene;
    let views = views::of_job(source, &raw, &input, &scene, &parsed.camera)?;
    let sweeps = tables::sweeps(source, &raw, &input, &scene)?;
    let outputs = tables::outputs(source, raw.output.as_ref(), &input)?;
    check_frame_count(&views, &sweeps)?;
    let inputs = job_inputs(source, &raw, &input);
    let size_origin = size_origin(source, &raw, &input);
    // Checked (swept values, templates, collisions) by `run`, before anything renders.
    Ok(Job { scene, views, sweeps, outputs, mesh_name: input.name, inputs, size_origin })
}

/// The files the job reads besides its meshes: the scene file, and a views file.
fn job_inputs(source: &JobSource, raw: &RawJob, input: &Input) -> Vec<JobInput> {
    let file = input.file.as_ref();
    let mut inputs: Vec<JobInput> =
        file.map(|f| JobInput { path: f.clone(), what: "the scene file".into() }).into_iter().collect();
    match (&source.views, &raw.views) {
        (Some(ViewsSpec { file: Some(f), .. }), _) => {
            inputs.push(JobInput { path: f.clone(), what: source.names.views_file.into() })
        }
        (None, Some(ViewsSpec { file: Some(f), .. })) => {
            inputs.push(JobInput { path: input.base.join(f), what: "the views file ([views] file)".into() })
        }
        _ => {}
    }
    inputs
}

/// Views × each sweep's values, without overflow, at most [`MAX_FRAMES`].
fn check_frame_count(views: &[View], sweeps: &[Sweep]) -> Result<()> {
    let frames = sweeps.iter().try_fold(views.len(), |n, s| n.checked_mul(s.values.len()));
    if frames.is_none_or(|n| n > MAX_FRAMES) {
        let counts: Vec<String> = std::iter::once(views.len())
            .chain(sweeps.iter().map(|s| s.values.len()))
            .map(|n| n.to_string())
            .collect();
        return Err(InputError::new(format!(
            "a job of {} frames is more than the {MAX_FRAMES} one job renders: split it into several jobs",
            counts.join(" × ")
        ))
        .into());
    }
    Ok(())
}

/// Where the image size was given: the caller, the scene's `[image]`, or nowhere.
fn size_origin(source: &JobSource, raw: &RawJob, input: &Input) -> SizeOrigin {
    if source.size.is_some() {
        return SizeOrigin::Caller;
    }
    if !input.own_size {
        return SizeOrigin::Default;
    }
    let image = raw.image.as_ref();
    let at = |given: Option<u32>, key: &str| {
        given.and_then(|_| locate(&input.text, &KeyPath::root("image").key(key)))
    };
    SizeOrigin::Scene {
        file: input.file.clone(),
        width: at(image.and_then(|i| i.width), "width"),
        height: at(image.and_then(|i| i.height), "height"),
    }
}

/// Where a job's image size was given, so that a size the device refuses is named where it
/// was written, as every other bad value of a scene is.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum SizeOrigin {
    /// Nowhere: the default size of a mesh's scene.
    #[default]
    Default,
    /// The caller's ([`JobSource::size`]), which the caller names.
    Caller,
    /// The scene's `[image]` table: its file (`None` for the demo) and the line and column of
    /// `width` and `height` where they are written.
    Scene {
        /// The scene file.
        file: Option<PathBuf>,
        /// 1-based (line, column) of `width`, where written.
        width: Option<(usize, usize)>,
        /// 1-based (line, column) of `height`, where written.
        height: Option<(usize, usize)>,
    },
}

impl Job {
    /// `e` named where the size came from when it is the device refusing the image's size
    /// ([`Error::ImageTooLarge`]): `scene.toml:2:9: image.width: ...`. A size the caller gave
    /// (`SizeOrigin::Caller`) is left for the caller to name.
    pub fn size_context(&self, e: Error) -> Error {
        let Error::ImageTooLarge { width, max, .. } = e else { return e };
        let error = InputError::new(e.to_string());
        match &self.size_origin {
            SizeOrigin::Default | SizeOrigin::Caller => e,
            SizeOrigin::Scene { file, width: width_at, height: height_at } => {
                let (key, at) = if width > max { ("width", width_at) } else { ("height", height_at) };
                let mut error = error.key(format!("image.{key}"));
                if let Some(file) = file {
                    error = error.in_file(file);
                }
                if let Some(&(line, column)) = at.as_ref() {
                    error = error.at(line, Some(column));
                }
                error.into()
            }
        }
    }
}

/// The scene of an input (a scene file, a mesh, a built-in mesh; `None`: the demo) at `size`,
/// without its job: what `vkshade check` reads.
pub fn scene(input: Option<&str>, size: Option<(u32, u32)>) -> Result<Scene> {
    let input = Input::read(input)?;
    let options = ParseOptions { base: Some(&input.base), size, ..ParseOptions::default() };
    input.scene_alone(&options).map(|parsed| parsed.scene)
}

/// Whether `source` makes more than a single image: views, sweeps or job outputs.
pub fn is_batch(job: &Job) -> bool {
    let o = &job.outputs;
    job.frame_count() > 1
        || o.manifest.is_some()
        || o.transforms.is_some()
        || o.sheet.is_some()
        || o.animation.is_some()
}

/// The most frames one job may have (views × swept values): far above any dataset or sweep
/// (NeRF scenes have hundreds of views), and below what listing every frame's files costs.
pub const MAX_FRAMES: usize = 1_000_000;
