//! The input of a job: a scene file's text, the built-in demo's, or a bare mesh, which is a
//! one-object scene built in code; and where errors in it are located.

use std::path::{Path, PathBuf};

use super::tables::RawJob;
use crate::error::{Error, InputError, Result};
use crate::scene::DEMO_TOML;
use crate::scene::locate::{KeyPath, locate};
use crate::scene::parse::{self, DEFAULT_SIZE, ParseOptions, Parsed};
use crate::scene::schema::RawScene;

/// The text of an input, the file it came from and the directory its paths start at.
pub(super) struct Input {
    /// The scene file's text (the demo's; empty for a bare mesh).
    pub(super) text: String,
    /// A bare mesh (a path or a built-in name), whose scene has no text.
    mesh: Option<String>,
    /// Whether the text's `[image]` size is the user's (a scene file's, the demo's), not the
    /// default one a bare mesh's scene is made with.
    pub(super) own_size: bool,
    pub(super) file: Option<PathBuf>,
    pub(super) base: PathBuf,
    pub(super) name: String,
}

impl Input {
    /// The input `input` names: a scene file as it is; a mesh as a one-object scene; `None`:
    /// the demo.
    pub(super) fn read(input: Option<&str>) -> Result<Input> {
        let Some(input) = input else {
            return Ok(Input {
                text: DEMO_TOML.to_string(),
                mesh: None,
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
                Ok(Input { text, mesh: None, own_size: true, file: Some(path.to_path_buf()), base, name })
            }
            _ if crate::mesh::is_mesh_file(path) || crate::mesh::builtin::builtin(input).is_some() => {
                if !path.exists() && ext.is_some() {
                    return Err(InputError::new("cannot read: no such file").in_file(path).into());
                }
                let mesh = Some(input.to_string());
                Ok(Input { text: String::new(), mesh, own_size: false, file: None, base: PathBuf::new(), name })
            }
            _ => Err(InputError::new(format!(
                "{input}: not a scene (.toml), a mesh (.obj, .ply, .stl) or a built-in mesh (sphere, plane, cube)"
            ))
            .into()),
        }
    }

    /// The job's own tables and the scene's schema, read from the one parse of the text (a bare
    /// mesh has no tables and no text: its scene is built in code).
    pub(super) fn read_tables(&self) -> Result<(RawJob, Option<RawScene>)> {
        if self.mesh.is_some() {
            return Ok((RawJob::default(), None));
        }
        let (tables, raw) = parse::read_with(&self.text)
            .map_err(|e| parse::syntax_error(&e, &self.text, self.file.as_deref()))?;
        Ok((tables, Some(raw)))
    }

    /// The scene of `raw` (from [`Self::read_tables`]), with the caller's `options` over it.
    pub(super) fn scene(&self, raw: Option<RawScene>, options: &ParseOptions) -> Result<Parsed> {
        match (raw, &self.mesh) {
            (Some(raw), _) => parse::resolve(raw, &self.text, self.file.as_deref(), options),
            (None, _) => self.scene_alone(options),
        }
    }

    /// The scene alone, its job's tables unread, with the caller's `options` over it.
    pub(super) fn scene_alone(&self, options: &ParseOptions) -> Result<Parsed> {
        match &self.mesh {
            Some(mesh) => parse::mesh_scene(mesh, options.size.unwrap_or(DEFAULT_SIZE), options),
            None => parse::parse_parts(&self.text, self.file.as_deref(), options),
        }
    }

    /// `message` about the key at `path`, located in the text.
    pub(super) fn fail(&self, path: &KeyPath, message: &dyn std::fmt::Display) -> Error {
        let mut e = InputError::new(message.to_string()).key(path.to_string());
        if let Some(f) = &self.file {
            e = e.in_file(f);
        }
        if let Some((line, column)) = locate(&self.text, path) {
            e = e.at(line, Some(column));
        }
        e.into()
    }
}
