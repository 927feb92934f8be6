//! Many images from one run. A [`Job`] is a scene, its views (cameras), its sweeps (scene values
//! by key path, each a list of values) and what to write; its frames are every view × every
//! combination of sweep values, view-major (the last sweep varies fastest). [`run()`] renders them
//! with one device, one set of pipelines and one upload per distinct geometry, frames in
//! flight, and files encoded on worker threads; sharded over processes, each renders the frames
//! `k` with `k mod N` its index ([`Shard`]).

mod error;
pub(crate) mod load;
pub(crate) mod manifest;
pub(crate) mod run;
pub(crate) mod shard;
pub(crate) mod template;
pub(crate) mod transforms;
mod writes;

use std::path::PathBuf;

use crate::camera::Camera;
use crate::error::{InputError, Result};
use crate::frame::passes::{Pass, Passes};
use crate::frame::{PixelFormat, RenderOptions};
use crate::output::OutputKind;
use crate::scene::Scene;
use crate::scene::keys::{MeshCache, SceneKey};
use crate::shading::Interpolation;

pub use crate::error::JobError;
pub use error::{OutputPathError, RangeError, SweepArgError, SweepError, ViewsError};
pub use load::{CallerNames, JobSource, OrbitSpec, ViewsSpec, is_batch, load, scene};
pub use manifest::ManifestLine;
pub use run::{Event, Note, RunOptions, Summary, make_output_dirs, resumed_frames, run, write_files};
pub use shard::Shard;
pub use template::{Template, TemplateValue};

/// A scene rendered over views and sweeps into files.
#[derive(Debug, Clone)]
pub struct Job {
    /// The scene every frame starts from.
    pub scene: Scene,
    /// At least one: without `[views]`, the scene's own camera.
    pub views: Vec<View>,
    /// In order; their values multiply.
    pub sweeps: Vec<Sweep>,
    /// The files every frame writes, and the job-wide ones (manifest, sheet, animation).
    pub outputs: Outputs,
    /// `{mesh}` in templates: the input's file name without extension.
    pub mesh_name: String,
    /// Where the image size was given, for an error about it ([`Job::size_context`]).
    pub size_origin: load::SizeOrigin,
    /// The job's own input files (the scene file, the views file), which it must not write
    /// over; the scene's mesh files are in [`Scene::files`].
    pub inputs: Vec<JobInput>,
}

/// A file a job reads, for the check that it writes over none ([`Job::check`]).
#[derive(Debug, Clone, PartialEq)]
pub struct JobInput {
    /// The file.
    pub path: PathBuf,
    /// What it is, for messages: `the scene file`, `--views-file`.
    pub what: String,
}

/// One camera of a job.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// For labels and `{name}`: `front`, `orbit 30°`, a transforms.json frame's file name.
    pub name: String,
    /// The camera, already resolved against the scene.
    pub camera: Camera,
    /// An image size of its own (a transforms.json frame's `w`×`h`), else the scene's.
    pub size: Option<(u32, u32)>,
    /// A transforms.json frame's `file_path`, which `{name}` gives with its folders
    /// (`template::path_value`); `None` for other views.
    pub file_path: Option<String>,
}

/// A scene value taken through a list of values.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The scene value it sets (`materials.gold.shininess`).
    pub key: SceneKey,
    /// Its values in order, as TOML values; each is checked like the scene file's own.
    pub values: Vec<toml::Value>,
    /// Where it was given, for messages: `scene.toml:14: sweep[0]`, `--sweep`.
    pub origin: String,
}

/// What a job writes (relative paths start at the working directory).
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    /// Each frame's image (`.png` or `.exr`); `None` writes no images (a library caller gets
    /// the pixels through [`Event::Rendered`]).
    pub path: Option<Template>,
    /// One JSON line per finished frame.
    pub manifest: Option<PathBuf>,
    /// The frames' cameras in nerfstudio's `transforms.json` format.
    pub transforms: Option<PathBuf>,
    /// A contact sheet: one labelled panel per frame, views down, values across.
    pub sheet: Option<PathBuf>,
    /// An animated PNG of the frames in order.
    pub animation: Option<PathBuf>,
    /// Time each animation frame is shown.
    pub animation_delay_ms: u16,
    /// The passes each frame writes: all in one `.exr`, or one file each with `{pass}` in
    /// the path.
    pub passes: Passes,
    /// Also write a false-colour PNG of each ID pass (`{pass}` = `object_id-preview`, or the
    /// path's stem + `.object_id-preview.png`).
    pub id_preview: bool,
    /// Which outputs a scene file named (the others are the caller's), for messages and for
    /// the rule that keeps them inside its folder ([`Job::check`]).
    pub origins: Vec<(OutputKey, SceneOrigin)>,
    /// Write the scene file's outputs wherever they say, outside its folder too (the
    /// caller's choice).
    pub anywhere: bool,
    /// How the caller names the outputs it gives, for messages.
    pub names: CallerNames,
}

/// One of a job's outputs, as [`Outputs`] holds them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum OutputKey {
    /// The frames' images ([`Outputs::path`]).
    Path,
    /// [`Outputs::manifest`].
    Manifest,
    /// [`Outputs::transforms`].
    Transforms,
    /// [`Outputs::sheet`].
    Sheet,
    /// [`Outputs::animation`].
    Animation,
}

impl OutputKey {
    /// Its key in a scene file's `[output]`.
    pub fn scene_key(self) -> &'static str {
        match self {
            OutputKey::Path => "path",
            OutputKey::Manifest => "manifest",
            OutputKey::Transforms => "transforms",
            OutputKey::Sheet => "sheet",
            OutputKey::Animation => "animation",
        }
    }
}

/// Where a scene file named an output.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneOrigin {
    /// The scene file.
    pub file: PathBuf,
    /// The line of its key, where found.
    pub line: Option<usize>,
    /// The folder its paths start at, and must stay in (or in the working directory).
    pub folder: PathBuf,
}

impl Outputs {
    /// Where the scene file named `key`, if it did (else the caller did).
    pub fn scene_origin(&self, key: OutputKey) -> Option<&SceneOrigin> {
        self.origins.iter().find(|(k, _)| *k == key).map(|(_, o)| o)
    }

    /// Who named `key`, for messages: the caller's name for it (`--sheet` in the binary), or
    /// `scene.toml:12: [output] sheet`.
    pub fn label(&self, key: OutputKey) -> String {
        match self.scene_origin(key) {
            Some(SceneOrigin { file, line: Some(line), .. }) => {
                format!("{}:{line}: [output] {}", file.display(), key.scene_key())
            }
            Some(SceneOrigin { file, line: None, .. }) => {
                format!("{}: [output] {}", file.display(), key.scene_key())
            }
            None => self.names.output(key).to_string(),
        }
    }
}

/// One file a frame writes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameFile {
    /// The output template filled in for this frame.
    pub path: String,
    /// The format, from the path's extension.
    pub kind: OutputKind,
    /// The passes it holds.
    pub passes: Passes,
    /// A false-colour preview of its one ID pass.
    pub preview: bool,
}

/// One frame: which view and which value of each sweep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameSpec {
    /// Index in the whole job.
    pub index: usize,
    /// Index into [`Job::views`].
    pub view: usize,
    /// Per sweep, the index of its value.
    pub values: Vec<usize>,
}

/// Names a template may use besides the sweeps' names.
pub(crate) const TEMPLATE_NAMES: [&str; 5] = ["view", "frame", "mesh", "name", "pass"];

impl Job {
    /// Number of frames: views × the product of the sweeps' lengths.
    pub fn frame_count(&self) -> usize {
        self.views.len() * self.combinations()
    }

    /// Combinations of sweep values per view.
    pub fn combinations(&self) -> usize {
        self.sweeps.iter().map(|s| s.values.len()).product()
    }

    /// Frame `index` (< [`Self::frame_count`]).
    pub fn frame(&self, index: usize) -> FrameSpec {
        let combos = self.combinations();
        let (view, mut rest) = (index / combos, index % combos);
        let mut values = vec![0; self.sweeps.len()];
        for (slot, sweep) in values.iter_mut().zip(&self.sweeps).rev() {
            *slot = rest % sweep.values.len();
            rest /= sweep.values.len();
        }
        FrameSpec { index, view, values }
    }

    /// The scene of `frame`: the view's camera and image size, then each sweep's value.
    pub fn scene_for(
        &self,
        frame: &FrameSpec,
        meshes: &mut MeshCache,
    ) -> std::result::Result<Scene, SweepError> {
        let mut scene = self.scene.clone();
        let view = &self.views[frame.view];
        if let Some((w, h)) = view.size {
            (scene.image.width, scene.image.height) = (w, h);
        }
        scene.set_camera(view.camera);
        for (sweep, &v) in self.sweeps.iter().zip(&frame.values) {
            let value = &sweep.values[v];
            sweep.key.set(&mut scene, value, meshes).map_err(|e| sweep.error(v, e))?;
        }
        Ok(scene)
    }

    /// The interpolation modes its frames use (the faceted pipeline needs its own vertices).
    pub fn modes(&self) -> Vec<Interpolation> {
        let mut modes = vec![self.scene.shading.interpolation];
        for sweep in self.sweeps.iter().filter(|s| s.key.path() == "shading.interpolation") {
            modes.extend(sweep.values.iter().filter_map(|v| v.as_str()?.parse::<Interpolation>().ok()));
        }
        modes
    }

    /// The pixel format of its images: float for `.exr` and `.npy`, else 8-bit.
    pub fn pixel_format(&self) -> PixelFormat {
        let kind = self.outputs.path.as_ref().and_then(|t| output_kind(t).ok());
        kind.map_or(PixelFormat::Rgba8, OutputKind::pixel_format)
    }

    /// The render options of its frames: the pixel format and the passes.
    pub fn render_options(&self) -> RenderOptions {
        RenderOptions { format: self.pixel_format(), passes: self.outputs.passes, ..RenderOptions::default() }
    }

    /// The main file of `frame`: the one holding its colour (else its first pass), as the
    /// template gives it.
    pub fn path_for(&self, frame: &FrameSpec) -> Option<String> {
        let files = self.files_for(frame);
        let main = files.iter().find(|f| f.passes.contains(Pass::Color)).or(files.first());
        main.map(|f| f.path.clone())
    }

    /// Every file `frame` writes: one per pass with `{pass}` in the template, else one.
    pub fn files_for(&self, frame: &FrameSpec) -> Vec<FrameFile> {
        let Some(template) = self.outputs.path.as_ref() else { return Vec::new() };
        let Ok(kind) = output_kind(template) else { return Vec::new() };
        let render = |pass: &str| {
            template.render(|name| match name {
                "pass" => Some(TemplateValue::Str(pass.to_string())),
                _ => self.template_value(frame, name),
            })
        };
        let passes = self.outputs.passes;
        let mut files = Vec::new();
        if template.uses("pass") {
            for p in passes.iter() {
                files.push(FrameFile {
                    path: render(p.name()),
                    kind,
                    passes: Passes::NONE.with(p),
                    preview: false,
                });
            }
        } else {
            files.push(FrameFile { path: render(""), kind, passes, preview: false });
        }
        if self.outputs.id_preview {
            for p in passes.iter().filter(|p| p.is_id()) {
                let path = if template.uses("pass") {
                    let path = render(&format!("{p}-preview"));
                    std::path::Path::new(&path).with_extension("png").to_string_lossy().into_owned()
                } else {
                    let main = std::path::PathBuf::from(render(""));
                    main.with_extension(format!("{p}-preview.png")).to_string_lossy().into_owned()
                };
                files.push(FrameFile {
                    path,
                    kind: OutputKind::Png,
                    passes: Passes::NONE.with(p),
                    preview: true,
                });
            }
        }
        files
    }

    fn template_value(&self, frame: &FrameSpec, name: &str) -> Option<TemplateValue> {
        match name {
            "view" => Some(TemplateValue::Int(frame.view as i64)),
            "frame" => Some(TemplateValue::Int(frame.index as i64)),
            "mesh" => Some(TemplateValue::Str(self.mesh_name.clone())),
            "name" => {
                let view = &self.views[frame.view];
                let path = view.file_path.as_deref().and_then(template::path_value);
                Some(path.unwrap_or_else(|| TemplateValue::Str(view.name.clone())))
            }
            _ => {
                let (sweep, &v) =
                    self.sweeps.iter().zip(&frame.values).find(|(s, _)| s.key.name() == name)?;
                Some(template_value(&sweep.values[v]))
            }
        }
    }

    /// The labels of `frame`'s contact-sheet panel: its view (if there are several), then each
    /// swept value.
    pub fn labels(&self, frame: &FrameSpec) -> Vec<String> {
        let mut labels = Vec::new();
        if self.views.len() > 1 {
            labels.push(format!("view {}: {}", frame.view, self.views[frame.view].name));
        }
        for (sweep, &v) in self.sweeps.iter().zip(&frame.values) {
            labels.push(format!("{} = {}", sweep.key.name(), value_text(&sweep.values[v])));
        }
        labels
    }

    /// Every check that can fail before anything renders: each swept value is valid, sweep
    /// names are distinct, the template names only what exists, and every file the job
    /// writes is its own (`src/job/writes.rs`): no two outputs one file, none a file the job
    /// reads, a scene file's outputs inside its folder, no file name too long.
    pub fn check(&self) -> Result<()> {
        self.check_with(&mut MeshCache::default(), &Shard::ALL)
    }

    /// [`Self::check`] for the frames of `shard` (and its manifest), loading meshes a swept
    /// crease angle needs into `meshes` (where the run that follows finds them).
    pub fn check_with(&self, meshes: &mut MeshCache, shard: &Shard) -> Result<()> {
        for (i, sweep) in self.sweeps.iter().enumerate() {
            if sweep.values.is_empty() {
                return Err(InputError::new(format!(
                    "{}: `values` is empty: a sweep needs at least one value",
                    sweep.origin
                ))
                .into());
            }
            if let Some(other) = self.sweeps[..i].iter().find(|s| s.key.name() == sweep.key.name()) {
                return Err(InputError::new(format!(
                    "{}: `{}` and `{}` would both be `{{{}}}` in the output template: sweep one of them",
                    sweep.origin,
                    other.key,
                    sweep.key,
                    sweep.key.name()
                ))
                .into());
            }
            for (v, value) in sweep.values.iter().enumerate() {
                let mut scene = self.scene.clone();
                sweep.key.set(&mut scene, value, meshes).map_err(|e| sweep.error(v, e))?;
            }
        }
        if let Some(template) = &self.outputs.path {
            let kind = output_kind(template)?;
            let mut known: Vec<&str> = TEMPLATE_NAMES.to_vec();
            known.extend(self.sweeps.iter().map(|s| s.key.name()));
            template
                .check_names(&known)
                .map_err(|e| InputError::new(format!("output path `{template}`: {e}")))?;
            self.check_passes(template, kind)?;
            if template.uses("name") {
                let unsafe_path = self.views.iter().enumerate().find_map(|(i, v)| {
                    let path = v.file_path.as_deref()?;
                    template::path_value(path).is_none().then_some((i, path))
                });
                if let Some((i, path)) = unsafe_path {
                    return Err(InputError::new(format!(
                        "output path `{template}`: view {i}'s file_path `{path}` is absolute or has a `..`: \
                         {{name}} keeps a transforms.json file_path's folders, so it must be a relative path \
                         below the output's folder"
                    ))
                    .into());
                }
            }
        }
        writes::check(self, shard)
    }
}

impl Job {
    /// The passes fit the files: several passes need `{pass}` unless they go to one `.exr`,
    /// and each file's kind can hold its pass.
    fn check_passes(&self, template: &Template, kind: OutputKind) -> Result<()> {
        let passes = self.outputs.passes;
        let fail = |m: String| -> Result<()> {
            Err(InputError::new(format!("output path `{template}`: {m}")).into())
        };
        if passes.is_empty() {
            return fail("no pass to write".into());
        }
        if !template.uses("pass") && passes.len() > 1 && !kind.holds_many() {
            return fail(format!(
                "{} passes ({}) cannot share one .{} file: add {{pass}} to the path (one file per pass) or write one .exr",
                passes.len(),
                passes.names(),
                kind.extension()
            ));
        }
        if let Some(why) = passes.iter().find_map(|p| kind.refuses(p)) {
            return fail(why);
        }
        if self.outputs.id_preview && !passes.iter().any(Pass::is_id) {
            return fail("an ID preview needs the object_id or material_id pass".into());
        }
        Ok(())
    }
}

impl Sweep {
    /// Value `v` cannot be set, because of `source`.
    fn error(&self, v: usize, source: crate::scene::error::KeyError) -> SweepError {
        let (origin, key) = (self.origin.clone(), self.key.to_string());
        SweepError { origin, index: v, value: self.values[v].clone(), key, source: Box::new(source) }
    }
}

/// The kind of file a template names, by its extension (as for a single `-o` file).
fn output_kind(template: &Template) -> std::result::Result<OutputKind, InputError> {
    OutputKind::for_path(std::path::Path::new(&template.to_string()))
}

/// A swept value in a file name: numbers in shortest form, strings as written, arrays joined
/// by `_`.
pub(crate) fn template_value(value: &toml::Value) -> TemplateValue {
    match value {
        toml::Value::Integer(i) => TemplateValue::Int(*i),
        toml::Value::Float(f) => TemplateValue::Float(*f),
        toml::Value::String(s) => TemplateValue::Str(s.clone()),
        other => TemplateValue::Str(value_text(other).replace(", ", "_")),
    }
}

/// A swept value as a person reads it: `10`, `phong`, `0.8, 0.2, 0.2`.
pub(crate) fn value_text(value: &toml::Value) -> String {
    match value {
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => template::format_float(*f),
        toml::Value::String(s) => s.clone(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::Array(a) => a.iter().map(value_text).collect::<Vec<_>>().join(", "),
        // A spectrum table: `illuminant=A scale=0.8`.
        toml::Value::Table(t) => {
            t.iter().map(|(k, v)| format!("{k}={}", value_text(v))).collect::<Vec<_>>().join(" ")
        }
        other => other.to_string(),
    }
}

/// Parses a command-line sweep, `KEY=V1,V2,...`: each value as TOML (`10`, `0.5`, `[1, 0, 0]`,
/// `"x"`, `{ illuminant = "A" }`), and a bare word as a string (`phong`). Commas inside brackets
/// and braces belong to the value. An item that is more TOML than one value (`5\nbogus = 1`)
/// is an error, not its first value.
pub fn parse_sweep_arg(text: &str) -> std::result::Result<(String, Vec<toml::Value>), SweepArgError> {
    let (key, list) =
        text.split_once('=').ok_or_else(|| SweepArgError::NotKeyValues { text: text.to_string() })?;
    let (mut items, mut current, mut depth) = (Vec::new(), String::new(), 0i32);
    for c in list.chars() {
        match c {
            ',' if depth == 0 => items.push(std::mem::take(&mut current)),
            c => {
                depth += match c {
                    '[' | '{' => 1,
                    ']' | '}' => -1,
                    _ => 0,
                };
                current.push(c);
            }
        }
    }
    items.push(current);
    if depth != 0 {
        return Err(SweepArgError::Unbalanced { text: text.to_string() });
    }
    let mut values = Vec::new();
    for item in items.iter().map(|i| i.trim()) {
        if item.is_empty() {
            return Err(SweepArgError::EmptyValue { text: text.to_string() });
        }
        let parsed = match toml::from_str::<toml::Table>(&format!("v = {item}")) {
            // A value, then more TOML after a newline (`5\nbogus = 1`): not one value.
            Ok(table) if table.len() > 1 || !table.contains_key("v") => {
                return Err(SweepArgError::MoreThanOneValue { item: item.to_string() });
            }
            Ok(mut table) => table.remove("v"),
            Err(_) => None,
        };
        values.push(parsed.unwrap_or_else(|| toml::Value::String(item.to_string())));
    }
    Ok((key.trim().to_string(), values))
}

#[cfg(test)]
mod tests;
