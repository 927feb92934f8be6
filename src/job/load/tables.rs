//! The job's tables of a scene file, `[[sweep]]` and `[output]`, with the caller's sweeps after
//! the file's and its outputs over the file's.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::input::Input;
use super::{DEFAULT_ANIMATION_FPS, JobSource, MAX_FRAMES, ViewsSpec};
use crate::camera::CameraSpec;
use crate::error::{InputError, Result};
use crate::frame::passes::Passes;
use crate::job::error::{OutputPathError, RangeError};
use crate::job::{OutputKey, Outputs, SceneOrigin, Sweep, Template};
use crate::scene::Scene;
use crate::scene::keys::SceneKey;
use crate::scene::locate::{KeyPath, locate};

/// The tables of a scene file a job reads (the scene's parse ignores them): its views, sweeps
/// and outputs, and whether `[image]` gives a size.
#[derive(Debug, Default, Deserialize)]
pub(super) struct RawJob {
    /// Typed here, unused, so that a bad `[camera]` is reported before the scene's other
    /// errors, as the job's tables are; the scene's parse resolves it.
    #[serde(rename = "camera")]
    _camera: Option<CameraSpec>,
    pub(super) image: Option<RawImageSize>,
    pub(super) views: Option<ViewsSpec>,
    #[serde(default)]
    pub(super) sweep: Vec<RawSweep>,
    pub(super) output: Option<RawOutput>,
}

#[derive(Debug, Default, Deserialize)]
pub(super) struct RawImageSize {
    pub(super) width: Option<u32>,
    pub(super) height: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSweep {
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
pub(super) struct RawOutput {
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

/// The file's sweeps, then the caller's.
pub(super) fn sweeps(source: &JobSource, raw: &RawJob, input: &Input, scene: &Scene) -> Result<Vec<Sweep>> {
    let file = input.file.as_deref();
    let mut sweeps = Vec::new();
    for (i, s) in raw.sweep.iter().enumerate() {
        let at = KeyPath::root("sweep").index(i);
        let origin = match (file, locate(&input.text, &at)) {
            (Some(f), Some((line, _))) => format!("{}:{line}: sweep[{i}]", f.display()),
            _ => format!("sweep[{i}]"),
        };
        let key = SceneKey::parse(&s.key, scene).map_err(|m| input.fail(&at.key("key"), &m))?;
        let values = match (&s.values, &s.range) {
            (Some(v), None) => v.clone(),
            (None, Some(r)) => range(r).map_err(|m| input.fail(&at.key("range"), &m))?,
            _ => {
                return Err(
                    input.fail(&at, &"a sweep gives `values` or `range = { from, to, count }`, one of them")
                );
            }
        };
        sweeps.push(Sweep { key, values, origin });
    }
    let name = source.names.sweep;
    for (key, values) in &source.sweeps {
        let key = SceneKey::parse(key, scene).map_err(|m| InputError::new(m.to_string()).key(name))?;
        sweeps.push(Sweep { key, values: values.clone(), origin: name.into() });
    }
    Ok(sweeps)
}

/// The outputs: the caller's over the file's `[output]`.
pub(super) fn outputs(source: &JobSource, out: Option<&RawOutput>, input: &Input) -> Result<Outputs> {
    let default = RawOutput::default();
    let out = out.unwrap_or(&default);
    let at = |key: &str| KeyPath::root("output").key(key);
    let fps = out.fps.unwrap_or(DEFAULT_ANIMATION_FPS);
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(input.fail(&at("fps"), &format!("must be in (0, 1000] (got {fps})")));
    }
    let path = match (&source.path, &out.path) {
        (Some(p), _) => Some(
            template_at(Path::new(""), p)
                .map_err(|m| InputError::new(m.to_string()).key(source.names.path))?,
        ),
        (None, Some(p)) => Some(template_at(&input.base, p).map_err(|m| input.fail(&at("path"), &m))?),
        (None, None) => match &source.default_path {
            Some(p) => Some(template_at(Path::new(""), p).map_err(|m| InputError::new(m.to_string()))?),
            None => None,
        },
    };
    let passes = match (&source.passes, &out.passes) {
        (Some(p), _) => *p,
        (None, Some(names)) => {
            Passes::named(names.iter().map(String::as_str)).map_err(|m| input.fail(&at("passes"), &m))?
        }
        (None, None) => Passes::COLOR,
    };
    let from_file = |p: &Option<PathBuf>| p.as_ref().map(|p| input.base.join(p));
    Ok(Outputs {
        origins: origins(source, out, input),
        anywhere: source.output_anywhere,
        passes,
        id_preview: source.id_preview || out.id_preview.unwrap_or(false),
        path,
        manifest: source.manifest.clone().or_else(|| from_file(&out.manifest)),
        transforms: source.transforms.clone().or_else(|| from_file(&out.transforms)),
        sheet: source.sheet.clone().or_else(|| from_file(&out.sheet)),
        animation: source.animation.clone().or_else(|| from_file(&out.animation)),
        animation_delay_ms: (1000.0 / fps).round().clamp(1.0, 65535.0) as u16,
        names: source.names,
    })
}

/// The outputs the scene file names (those the caller does not give), and where.
fn origins(source: &JobSource, out: &RawOutput, input: &Input) -> Vec<(OutputKey, SceneOrigin)> {
    let Some(file) = &input.file else { return Vec::new() };
    let given = [
        (OutputKey::Path, source.path.is_none() && out.path.is_some()),
        (OutputKey::Manifest, source.manifest.is_none() && out.manifest.is_some()),
        (OutputKey::Transforms, source.transforms.is_none() && out.transforms.is_some()),
        (OutputKey::Sheet, source.sheet.is_none() && out.sheet.is_some()),
        (OutputKey::Animation, source.animation.is_none() && out.animation.is_some()),
    ];
    given
        .iter()
        .filter(|(_, from_file)| *from_file)
        .map(|&(key, _)| {
            let line = locate(&input.text, &KeyPath::root("output").key(key.scene_key())).map(|(l, _)| l);
            (key, SceneOrigin { file: file.clone(), line, folder: input.base.clone() })
        })
        .collect()
}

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
