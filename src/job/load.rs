//! A job from a scene file's `[views]`, `[[sweep]]` and `[output]`, and from the command line's
//! flags, which win over the file's. Every error names the file, line and key (or the flag).
//!
//! Paths in the file are relative to its directory, like its meshes; paths from the command
//! line are relative to the working directory.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::error::{OutputPathError, RangeError, ViewsError};
use super::transforms;
use super::{Job, JobInput, OutputKey, Outputs, SceneOrigin, Sweep, Template, View};
use crate::camera::{CameraSpec, Intrinsics};
use crate::error::{Error, InputError, Result};
use crate::frame::passes::Passes;
use crate::scene::keys::SceneKey;
use crate::scene::locate::{KeyPath, line_column, locate};
use crate::scene::parse::{self, DEFAULT_SIZE, ParseOptions};
use crate::scene::{DEMO_TOML, Scene};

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
    /// Camera keys over the scene's `[camera]` (`--view`, `--azimuth`, ...).
    pub camera: Option<CameraSpec>,
    /// Views replacing the file's `[views]` (`--orbit`, `--views`, `--views-file`).
    pub views: Option<ViewsSpec>,
    /// Sweeps after the file's (`--sweep KEY=V,...`).
    pub sweeps: Vec<(String, Vec<toml::Value>)>,
    /// Outputs over the file's `[output]`, each relative to the working directory.
    pub path: Option<String>,
    /// `--manifest`: one JSON line per frame ([`Outputs::manifest`]).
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
    /// [`Outputs::anywhere`]).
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

#[derive(Debug, Default, Deserialize)]
struct RawJob {
    camera: Option<CameraSpec>,
    image: Option<RawImageSize>,
    views: Option<ViewsSpec>,
    #[serde(default)]
    sweep: Vec<RawSweep>,
    output: Option<RawOutput>,
}

#[derive(Debug, Default, Deserialize)]
struct RawImageSize {
    width: Option<u32>,
    height: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    key: String,
    values: Option<Vec<toml::Value>>,
    range: Option<RawRange>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRange {
    from: f64,
    to: f64,
    count: usize,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    path: Option<String>,
    manifest: Option<PathBuf>,
    transforms: Option<PathBuf>,
    sheet: Option<PathBuf>,
    animation: Option<PathBuf>,
    /// Frames per second of the animation.
    fps: Option<f32>,
    /// The passes to write.
    passes: Option<Vec<String>>,
    /// False-colour previews of the ID passes.
    id_preview: Option<bool>,
}

/// The text of an input, the file it came from and the directory its paths start at.
struct Input {
    text: String,
    /// Whether the text's `[image]` size is the user's (a scene file's, the demo's), not the
    /// default one a bare mesh's scene is made with.
    own_size: bool,
    file: Option<PathBuf>,
    base: PathBuf,
    name: String,
}

/// Loads the job `source` describes.
pub fn load(source: &JobSource) -> Result<Job> {
    let names = source.names;
    let input = read_input(source.input.as_deref(), source.size)?;
    let file = input.file.as_deref();
    let fail = |path: &KeyPath, message: &dyn std::fmt::Display| -> Error {
        let mut e = InputError::new(message.to_string()).key(path.to_string());
        if let Some(f) = file {
            e = e.in_file(f);
        }
        if let Some((line, column)) = locate(&input.text, path) {
            e = e.at(line, Some(column));
        }
        e.into()
    };
    let raw: RawJob = crate::scene::sections::read_head(&input.text).map_err(|e| {
        let mut err = InputError::new(e.message());
        if let Some(span) = e.span() {
            let (line, column) = line_column(&input.text, span.start);
            err = err.at(line, Some(column));
        }
        if let Some(f) = file {
            err = err.in_file(f);
        }
        Error::from(err)
    })?;
    let options = ParseOptions { base: Some(&input.base), size: source.size, camera: source.camera.as_ref() };
    let scene = parse::parse_with(&input.text, file, &options)?;
    let file_camera = raw.camera.clone().unwrap_or_default();
    let camera = source.camera.as_ref().map_or(file_camera.clone(), |c| c.over(&file_camera));
    // A transforms.json's own image size gives way only to one the user chose.
    let image_sized = raw.image.as_ref().is_some_and(|i| i.width.is_some() || i.height.is_some());
    let sized = source.size.is_some() || (input.own_size && image_sized);
    let views = match (&source.views, &raw.views) {
        (Some(v), _) => views(&scene, &camera, v, Path::new(""), sized)
            .map_err(|m| InputError::new(m.to_string()).key(names.views))?,
        (None, Some(v)) => {
            views(&scene, &camera, v, &input.base, sized).map_err(|m| fail(&KeyPath::root("views"), &m))?
        }
        (None, None) => {
            vec![View { name: "camera".into(), camera: scene.camera, size: None, file_path: None }]
        }
    };
    let mut sweeps = Vec::new();
    for (i, s) in raw.sweep.iter().enumerate() {
        let at = KeyPath::root("sweep").index(i);
        let origin = match (file, locate(&input.text, &at)) {
            (Some(f), Some((line, _))) => format!("{}:{line}: sweep[{i}]", f.display()),
            _ => format!("sweep[{i}]"),
        };
        let key = SceneKey::parse(&s.key, &scene).map_err(|m| fail(&at.key("key"), &m))?;
        let values = match (&s.values, &s.range) {
            (Some(v), None) => v.clone(),
            (None, Some(r)) => range(r).map_err(|m| fail(&at.key("range"), &m))?,
            _ => {
                return Err(fail(
                    &at,
                    &"a sweep gives `values` or `range = { from, to, count }`, one of them",
                ));
            }
        };
        sweeps.push(Sweep { key, values, origin });
    }
    for (key, values) in &source.sweeps {
        let key =
            SceneKey::parse(key, &scene).map_err(|m| InputError::new(m.to_string()).key(names.sweep))?;
        sweeps.push(Sweep { key, values: values.clone(), origin: names.sweep.into() });
    }
    let out = raw.output.unwrap_or_default();
    let from_file = |p: &Option<PathBuf>| p.as_ref().map(|p| input.base.join(p));
    let from_flags = |p: &Option<PathBuf>| p.clone();
    let fps = out.fps.unwrap_or(DEFAULT_ANIMATION_FPS);
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(fail(&KeyPath::root("output").key("fps"), &format!("must be in (0, 1000] (got {fps})")));
    }
    let path = match (&source.path, &out.path) {
        (Some(p), _) => {
            Some(template_at(Path::new(""), p).map_err(|m| InputError::new(m.to_string()).key(names.path))?)
        }
        (None, Some(p)) => {
            Some(template_at(&input.base, p).map_err(|m| fail(&KeyPath::root("output").key("path"), &m))?)
        }
        (None, None) => match &source.default_path {
            Some(p) => Some(template_at(Path::new(""), p).map_err(|m| InputError::new(m.to_string()))?),
            None => None,
        },
    };
    let passes = match (&source.passes, &out.passes) {
        (Some(p), _) => *p,
        (None, Some(names)) => Passes::from_names(names.iter().map(String::as_str))
            .map_err(|m| fail(&KeyPath::root("output").key("passes"), &m))?,
        (None, None) => Passes::COLOR,
    };
    // The outputs the scene file names (those the command line does not give).
    let given = [
        (OutputKey::Path, source.path.is_none() && out.path.is_some()),
        (OutputKey::Manifest, source.manifest.is_none() && out.manifest.is_some()),
        (OutputKey::Transforms, source.transforms.is_none() && out.transforms.is_some()),
        (OutputKey::Sheet, source.sheet.is_none() && out.sheet.is_some()),
        (OutputKey::Animation, source.animation.is_none() && out.animation.is_some()),
    ];
    let origins = match file {
        Some(file) => given
            .iter()
            .filter(|(_, from_file)| *from_file)
            .map(|&(key, _)| {
                let line = locate(&input.text, &KeyPath::root("output").key(key.scene_key())).map(|(l, _)| l);
                (key, SceneOrigin { file: file.to_path_buf(), line, folder: input.base.clone() })
            })
            .collect(),
        None => Vec::new(),
    };
    let mut inputs: Vec<JobInput> =
        file.map(|f| JobInput { path: f.to_path_buf(), what: "the scene file".into() }).into_iter().collect();
    match (&source.views, &raw.views) {
        (Some(ViewsSpec { file: Some(f), .. }), _) => {
            inputs.push(JobInput { path: f.clone(), what: names.views_file.into() })
        }
        (None, Some(ViewsSpec { file: Some(f), .. })) => {
            inputs.push(JobInput { path: input.base.join(f), what: "the views file ([views] file)".into() })
        }
        _ => {}
    }
    let outputs = Outputs {
        origins,
        anywhere: source.output_anywhere,
        passes,
        id_preview: source.id_preview || out.id_preview.unwrap_or(false),
        path,
        manifest: from_flags(&source.manifest).or_else(|| from_file(&out.manifest)),
        transforms: from_flags(&source.transforms).or_else(|| from_file(&out.transforms)),
        sheet: from_flags(&source.sheet).or_else(|| from_file(&out.sheet)),
        animation: from_flags(&source.animation).or_else(|| from_file(&out.animation)),
        animation_delay_ms: (1000.0 / fps).round().clamp(1.0, 65535.0) as u16,
        names: source.names,
    };
    // Views × each sweep's values, without overflow.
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
    let size_origin = if source.size.is_some() {
        SizeOrigin::Caller
    } else if input.own_size {
        let image = raw.image.unwrap_or_default();
        let at = |given: Option<u32>, key: &str| {
            given.and_then(|_| locate(&input.text, &KeyPath::root("image").key(key)))
        };
        SizeOrigin::Scene {
            file: input.file.clone(),
            width: at(image.width, "width"),
            height: at(image.height, "height"),
        }
    } else {
        SizeOrigin::Default
    };
    // Checked (swept values, templates, collisions) by `run`, before anything renders.
    Ok(Job { scene, views, sweeps, outputs, mesh_name: input.name, inputs, size_origin })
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
    /// ([`SizeOrigin::Caller`]) is left for the caller to name.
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
    let input = read_input(input, size)?;
    let options = ParseOptions { base: Some(&input.base), size, camera: None };
    parse::parse_with(&input.text, input.file.as_deref(), &options)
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

/// The input's text: a scene file as it is; a mesh as a one-object scene.
fn read_input(input: Option<&str>, size: Option<(u32, u32)>) -> Result<Input> {
    let Some(input) = input else {
        return Ok(Input {
            text: DEMO_TOML.to_string(),
            own_size: true,
            file: None,
            base: PathBuf::new(),
            name: "demo".into(),
        });
    };
    let path = Path::new(input);
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let name = path.file_stem().map_or(input.to_string(), |s| s.to_string_lossy().into_owned());
    match ext.as_deref() {
        Some("toml") => {
            let text = crate::input::read_text(path, crate::input::Limit::Scene)
                .map_err(|e| InputError::cannot_read(path, &e))?;
            let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
            Ok(Input { text, own_size: true, file: Some(path.to_path_buf()), base, name })
        }
        _ if crate::mesh::is_mesh_file(path) || crate::mesh::builtin::builtin(input).is_some() => {
            if !path.exists() && ext.is_some() {
                return Err(InputError::new("cannot read: no such file").in_file(path).into());
            }
            let (w, h) = size.unwrap_or(DEFAULT_SIZE);
            let text = Scene::mesh_toml(input, w, h);
            Ok(Input { text, own_size: false, file: None, base: PathBuf::new(), name })
        }
        _ => Err(InputError::new(format!(
            "{input}: not a scene (.toml), a mesh (.obj, .ply, .stl) or a built-in mesh (sphere, plane, cube)"
        ))
        .into()),
    }
}

/// The views of `spec`, each camera laid over `camera` (the scene's, with the flags').
fn views(
    scene: &Scene,
    camera: &CameraSpec,
    spec: &ViewsSpec,
    base: &Path,
    sized: bool,
) -> std::result::Result<Vec<View>, ViewsError> {
    let given = [spec.orbit.is_some(), spec.named.is_some(), spec.file.is_some(), spec.cameras.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err(ViewsError::NotOneKind);
    }
    let (w, h) = (scene.image.width, scene.image.height);
    let bounds = scene.bounding_sphere();
    let resolve = |name: String, spec: CameraSpec, size: Option<(u32, u32)>| {
        let (vw, vh) = size.unwrap_or((w, h));
        let camera = spec
            .over(camera)
            .resolve(bounds, vw, vh)
            .map_err(|(key, message)| ViewsError::Camera { view: name.clone(), key, message })?;
        Ok::<View, ViewsError>(View { name, camera, size, file_path: None })
    };
    if let Some(orbit) = spec.orbit {
        if orbit.count == 0 || orbit.count > MAX_FRAMES {
            return Err(ViewsError::OrbitCount { count: orbit.count });
        }
        let start = orbit.start.unwrap_or(0.0);
        return (0..orbit.count)
            .map(|k| {
                let azimuth = start + 360.0 * k as f32 / orbit.count as f32;
                let spec = CameraSpec {
                    azimuth: Some(azimuth),
                    elevation: Some(orbit.elevation.unwrap_or(0.0)),
                    distance: orbit.distance,
                    ..CameraSpec::default()
                };
                resolve(format!("azimuth {}", super::template::format_float(f64::from(azimuth))), spec, None)
            })
            .collect();
    }
    if let Some(names) = &spec.named {
        if names.is_empty() {
            return Err(ViewsError::Empty { list: "named" });
        }
        return names
            .iter()
            .map(|n| {
                let view = n.parse().map_err(|message: String| ViewsError::UnknownName { message })?;
                resolve(n.clone(), CameraSpec { view: Some(view), ..CameraSpec::default() }, None)
            })
            .collect();
    }
    if let Some(cameras) = &spec.cameras {
        if cameras.is_empty() {
            return Err(ViewsError::Empty { list: "cameras" });
        }
        return cameras
            .iter()
            .enumerate()
            .map(|(i, c)| resolve(format!("cameras[{i}]"), c.clone(), None))
            .collect();
    }
    let file = base.join(spec.file.as_ref().expect("one of the four"));
    let read = transforms::read(&file, sized.then_some((w, h)))
        .map_err(|e| ViewsError::File { message: e.to_string() })?;
    for warning in &read.warnings {
        crate::terminal::warn(warning);
    }
    read.views
        .iter()
        .map(|v| {
            let intrinsics =
                Intrinsics { fx: v.fx as f32, fy: v.fy as f32, cx: v.cx as f32, cy: v.cy as f32 };
            // vkshade's own perspective cameras come back as they were, where the file's K is
            // still theirs (not scaled to another size, not edited).
            let fov_y = v.fov_y_degrees.map(|f| f as f32).filter(|&f| {
                f > 0.0 && f < 180.0 && Intrinsics::from_fov_y(f, v.width, v.height) == intrinsics
            });
            let spec = CameraSpec {
                intrinsics: fov_y.is_none().then_some(intrinsics),
                fov_y,
                camera_to_world: Some(v.camera_to_world.map(|row| row.map(|x| x as f32))),
                ..CameraSpec::default()
            };
            let size = (!sized).then_some((v.width, v.height));
            let mut view = resolve(v.file_path.clone(), spec, size)?;
            view.file_path = Some(v.file_path.clone());
            Ok(view)
        })
        .collect()
}

/// The most frames one job may have (views × swept values): far above any dataset or sweep
/// (NeRF scenes have hundreds of views), and below what listing every frame's files costs.
pub const MAX_FRAMES: usize = 1_000_000;

/// The values of `range`: `count` evenly spaced from `from` to `to`, both included.
fn range(r: &RawRange) -> std::result::Result<Vec<toml::Value>, RangeError> {
    if r.count == 0 || r.count > MAX_FRAMES {
        return Err(RangeError::Count { count: r.count });
    }
    if !(r.from.is_finite() && r.to.is_finite()) {
        return Err(RangeError::NotFinite);
    }
    let step = if r.count > 1 { (r.to - r.from) / (r.count - 1) as f64 } else { 0.0 };
    Ok((0..r.count)
        .map(|i| {
            toml::Value::Float(if i + 1 == r.count && r.count > 1 { r.to } else { r.from + step * i as f64 })
        })
        .collect())
}

/// The template `text`, relative to `dir` (whose braces are escaped) unless it is absolute.
fn template_at(dir: &Path, text: &str) -> std::result::Result<Template, OutputPathError> {
    let template =
        |t: &str| Template::parse(t).map_err(|source| OutputPathError { text: text.to_string(), source });
    if Path::new(text).is_absolute() || dir.as_os_str().is_empty() {
        return template(text);
    }
    let dir = dir.to_string_lossy().replace('{', "{{").replace('}', "}}");
    template(&format!("{}/{text}", dir.trim_end_matches('/')))
}
