//! Scene files: TOML text → a checked [`Scene`]. The schema is in [`super::schema`]; this
//! module fills in defaults, loads meshes, and checks every value, naming the file, line and
//! key of anything wrong.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Vec3, Vec4};
use serde::Deserialize;

use super::check;
use super::color::{self, Color, ColorError, InnerKey, Role};
use super::locate::{KeyPath, line_column, locate};
use super::schema::*;
use super::sections::{OBJECTS_PER_RUN, Sections};
use super::{ColorEncoding, ImageSettings, LightRig, Object, Scene, Transform};
use crate::camera::{Camera, CameraSpec};
use crate::error::{Error, InputError, Result};
use crate::mesh::{self, LoadOptions, Mesh, builtin};
use crate::shading::light::{Attenuation, Light, LightKind, LightSpectra, SpotCone};
use crate::shading::material::{Coefficient, Material, MaterialSpectra, Preset};
use crate::shading::{ColorModel, Interpolation, Shading, Terms};

/// Image size when a scene gives none.
pub const DEFAULT_SIZE: (u32, u32) = (800, 600);
/// `I_La` when a scene gives none: OpenGL's `GL_LIGHT_MODEL_AMBIENT`.
pub const DEFAULT_AMBIENT: f32 = 0.2;
/// Crease angle, degrees, for meshes whose normals are computed.
pub const DEFAULT_CREASE_ANGLE: f32 = 60.0;
/// Background when a scene gives none: dark grey, opaque (linear values).
pub const DEFAULT_BACKGROUND: Vec4 = Vec4::new(0.02, 0.02, 0.025, 1.0);

/// The sizes of scene the f32 pipeline holds, in scene units: the diameter at least the first,
/// every point within the second of the origin. Above 1e18, squared distances (lengths,
/// normalisation, attenuation) leave f32's range (3.4e38); below 1e-9 they fall under its
/// normal numbers, which llvmpipe flushes to zero.
pub const EXTENTS: (f32, f32) = (1e-9, 1e18);

/// Parses a scene; `file` names it in errors and meshes resolve relative to its directory.
pub fn parse(text: &str, file: Option<&Path>) -> Result<Scene> {
    parse_with_base(text, file, file.and_then(Path::parent))
}

/// Parses a scene whose mesh paths resolve relative to `base`.
pub fn parse_with_base(text: &str, file: Option<&Path>, base: Option<&Path>) -> Result<Scene> {
    parse_with(text, file, &ParseOptions { base, ..Default::default() })
}

/// What a caller may decide over a scene file's head.
#[derive(Debug, Clone, Copy, Default)]
pub struct ParseOptions<'a> {
    /// Directory mesh paths are relative to (default: the working directory).
    pub base: Option<&'a Path>,
    /// Image size replacing `[image] width, height` (before the camera is framed).
    pub size: Option<(u32, u32)>,
    /// Camera keys laid over the file's `[camera]` ([`CameraSpec::over`]), before it is
    /// resolved. An error in one of its values names `camera.<key>` with no file or line,
    /// for the caller to relabel as its own (a command-line flag).
    pub camera: Option<&'a CameraSpec>,
    /// Interpolation mode replacing `[shading] interpolation`.
    pub mode: Option<Interpolation>,
    /// Samples per pixel replacing `[image] samples` (checked as the file's are).
    pub samples: Option<u32>,
}

/// A scene as parsed, with what a job reads beside it.
#[derive(Debug)]
pub struct Parsed {
    /// The checked scene, its camera resolved.
    pub scene: Scene,
    /// The camera keys the scene's camera was resolved from: the file's `[camera]` with the
    /// caller's over it ([`ParseOptions::camera`]); a job's views lay theirs over these.
    pub camera: CameraSpec,
}

/// Parses a scene with `options`.
pub fn parse_with(text: &str, file: Option<&Path>, options: &ParseOptions) -> Result<Scene> {
    parse_parts(text, file, options).map(|parsed| parsed.scene)
}

/// Parses a scene with `options`, keeping the camera keys it was resolved from.
pub fn parse_parts(text: &str, file: Option<&Path>, options: &ParseOptions) -> Result<Parsed> {
    let raw = read(text).map_err(|e| syntax_error(&e, text, file))?;
    resolve(raw, text, file, options)
}

/// The scene of one mesh (a path relative to `options.base`, or a built-in name) at `size`,
/// auto-framed and lit by the default rig: built as a scene file with only that would be, with
/// no text to read.
pub fn mesh_scene(mesh: &str, size: (u32, u32), options: &ParseOptions) -> Result<Parsed> {
    let (width, height) = size;
    let raw = RawScene {
        image: Some(RawImage { width: Some(width), height: Some(height), ..RawImage::default() }),
        objects: vec![RawObject::of_mesh(mesh)],
        ..RawScene::default()
    };
    resolve(raw, "", None, options)
}

/// `raw` (read from `text`, in `file`) checked into a scene, with the caller's `options` over
/// it, all before anything is resolved.
pub fn resolve(mut raw: RawScene, text: &str, file: Option<&Path>, options: &ParseOptions) -> Result<Parsed> {
    if let Some((width, height)) = options.size {
        let image = raw.image.get_or_insert_with(Default::default);
        (image.width, image.height) = (Some(width), Some(height));
    }
    let mut resolver = Resolver {
        text,
        file,
        base: options.base.map(Path::to_path_buf).unwrap_or_default(),
        meshes: HashMap::new(),
        drawn_with: HashMap::new(),
        warnings: Vec::new(),
        files: Vec::new(),
        model: ColorModel::Rgb,
    };
    resolver.scene(raw, options)
}

/// The schema of the scene file `text`, read from its [`Sections`] where they can be cut (the
/// document tree of at most [`OBJECTS_PER_RUN`] objects exists at a time), else whole. Any
/// error is the whole file's, as TOML reads it, so the cut changes no message.
pub fn read(text: &str) -> std::result::Result<RawScene, toml::de::Error> {
    read_with::<serde::de::IgnoredAny>(text).map(|(_, raw)| raw)
}

/// The scene file `text` read once: the tables `T` a caller reads beside the scene (a job's
/// `[views]`, `[[sweep]]` and `[output]`, all in the head), then the scene's schema, each from
/// the one document tree ([`read`]'s). `T` fails first.
pub fn read_with<T: serde::de::DeserializeOwned>(
    text: &str,
) -> std::result::Result<(T, RawScene), toml::de::Error> {
    let Some(sections) = Sections::of(text) else { return read_tree(text) };
    let cut = || -> std::result::Result<(T, RawScene), toml::de::Error> {
        let (tables, mut raw) = read_tree::<T>(&sections.head)?;
        raw.objects.reserve_exact(sections.objects.len() * OBJECTS_PER_RUN);
        for run in &sections.objects {
            raw.objects.extend(toml::from_str::<RawObjects>(&text[run.clone()])?.objects);
        }
        raw.objects.shrink_to_fit();
        Ok((tables, raw))
    };
    cut().or_else(|_| read_tree(text))
}

/// `T` and the scene's schema from the document `text`, parsed once; `T` is read from the
/// tables other than `objects` (which it has no part in), so that only those are copied.
fn read_tree<T: serde::de::DeserializeOwned>(
    text: &str,
) -> std::result::Result<(T, RawScene), toml::de::Error> {
    let tree = toml::de::DeTable::parse(text)?;
    let others: toml::de::DeTable = tree
        .get_ref()
        .iter()
        .filter(|(k, _)| k.get_ref() != "objects")
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    let tables = T::deserialize(toml::de::Deserializer::from(toml::Spanned::new(tree.span(), others)))?;
    let raw = RawScene::deserialize(toml::de::Deserializer::from(tree))?;
    Ok((tables, raw))
}

pub(crate) fn syntax_error(e: &toml::de::Error, text: &str, file: Option<&Path>) -> Error {
    let mut err = InputError::new(e.message());
    if let Some(span) = e.span() {
        let (line, column) = line_column(text, span.start);
        err = err.at(line, Some(column));
    }
    if let Some(file) = file {
        err = err.in_file(file);
    }
    err.into()
}

struct Resolver<'a> {
    text: &'a str,
    file: Option<&'a Path>,
    base: PathBuf,
    /// Loaded meshes by (resolved path or built-in name, crease angle bits, weld).
    meshes: HashMap<(String, u32, bool), Arc<Mesh>>,
    /// The materials of a loaded mesh's groups (by the mesh's address, which `meshes` keeps
    /// from being reused, and the material the object names, if any): [`Self::materials_of`].
    drawn_with: HashMap<(*const Mesh, Option<usize>), Arc<[usize]>>,
    warnings: Vec<String>,
    /// The files the meshes were read from.
    files: Vec<PathBuf>,
    /// `[shading] color_model`, which every colour value is read in.
    model: ColorModel,
}

type R<T> = Result<T>;

impl Resolver<'_> {
    /// An error at `path`, located in the text.
    fn fail(&self, path: &KeyPath, message: impl std::fmt::Display) -> Error {
        self.input_error(path, message).into()
    }

    /// A warning at `path`, located in the text like an error.
    fn located(&self, path: &KeyPath, message: impl std::fmt::Display) -> String {
        self.input_error(path, message).to_string()
    }

    fn input_error(&self, path: &KeyPath, message: impl std::fmt::Display) -> InputError {
        let mut err = InputError::new(message.to_string()).key(path.to_string());
        if let Some(file) = self.file {
            err = err.in_file(file);
        }
        if let Some((line, column)) = locate(self.text, path) {
            err = err.at(line, Some(column));
        }
        err
    }

    fn scene(&mut self, raw: RawScene, options: &ParseOptions) -> R<Parsed> {
        let mut image = self.image(raw.image.unwrap_or_default())?;
        let mut shading = self.shading(raw.shading.unwrap_or_default())?;
        // The caller's mode and sample count win over the file's, once those are checked.
        if let Some(n) = options.samples {
            image.samples =
                check::samples(n).map_err(|m| InputError::new(m.to_string()).key("image.samples"))?;
        }
        shading.interpolation = options.mode.unwrap_or(shading.interpolation);
        self.model = shading.color_model;
        let ambient = match raw.ambient.and_then(|a| a.intensity) {
            Some(c) => self.color(&KeyPath::root("ambient").key("intensity"), &c, Role::Emission)?,
            None => self.default_color(Vec3::splat(DEFAULT_AMBIENT), Role::Emission),
        };
        let mut materials = Vec::new();
        let mut named = HashMap::new();
        for (name, m) in &raw.materials {
            named.insert(name.clone(), materials.len());
            materials.push(self.material(name, m)?);
        }
        if raw.objects.is_empty() {
            return Err(self.fail(&KeyPath::root("objects"), "the scene has no [[objects]]"));
        }
        let mut objects = Vec::with_capacity(raw.objects.len());
        for (i, o) in raw.objects.iter().enumerate() {
            objects.push(self.object(&KeyPath::root("objects").index(i), o, &named, &mut materials)?);
        }
        let mut scene = Scene {
            image,
            camera: Camera::framing(Vec3::ZERO, 1.0, 1.0),
            shading,
            ambient: ambient.rgb,
            ambient_spectrum: ambient.spectrum.map(Arc::new),
            lights: Vec::new(),
            light_rig: if raw.lights.is_some() { LightRig::Scene } else { LightRig::Camera },
            materials,
            objects,
            warnings: Vec::new(),
            files: std::mem::take(&mut self.files),
        };
        self.check_extent(&scene)?;
        if let Err(e) = scene.check_spectral() {
            let i = e.object;
            let key = if raw.objects[i].material.is_some() { "material" } else { "mesh" };
            return Err(self.fail(&KeyPath::root("objects").index(i).key(key), e));
        }
        let file_camera = raw.camera.unwrap_or_default();
        let camera_spec = options.camera.map_or_else(|| file_camera.clone(), |o| o.over(&file_camera));
        let camera = self.camera(&camera_spec, options.camera, &scene)?;
        if let Some(lights) = &raw.lights {
            scene.lights = lights
                .iter()
                .enumerate()
                .map(|(i, l)| self.light(&KeyPath::root("lights").index(i), l))
                .collect::<R<_>>()?;
        }
        scene.set_camera(camera);
        scene.warnings = std::mem::take(&mut self.warnings);
        Ok(Parsed { scene, camera: camera_spec })
    }

    fn image(&self, raw: RawImage) -> R<ImageSettings> {
        let path = KeyPath::root("image");
        let width = raw.width.unwrap_or(DEFAULT_SIZE.0);
        let height = raw.height.unwrap_or(DEFAULT_SIZE.1);
        for (key, v) in [("width", width), ("height", height)] {
            if v == 0 {
                return Err(self.fail(&path.key(key), "must be at least 1"));
            }
        }
        let samples =
            check::samples(raw.samples.unwrap_or(1)).map_err(|m| self.fail(&path.key("samples"), m))?;
        let background = match raw.background {
            Some(Rgba(c)) => check::background(c).map_err(|m| self.fail(&path.key("background"), m))?,
            None => DEFAULT_BACKGROUND,
        };
        let color = match raw.color {
            Some(RawColorEncoding::Linear) => ColorEncoding::Linear,
            _ => ColorEncoding::Srgb,
        };
        Ok(ImageSettings { width, height, samples, background, color })
    }

    fn shading(&self, raw: RawShading) -> R<Shading> {
        let mut s = Shading::default();
        if let Some(i) = raw.interpolation {
            s.interpolation = i;
        }
        s.specular = raw.specular.unwrap_or(s.specular);
        s.viewer = raw.viewer.unwrap_or(s.viewer);
        s.two_sided = raw.two_sided.unwrap_or(false);
        s.cull = raw.cull.unwrap_or(s.cull);
        s.color_model = raw.color_model.unwrap_or_default();
        if let Some(terms) = raw.terms {
            s.terms = Terms::NONE;
            for (i, name) in terms.iter().enumerate() {
                if !s.terms.enable(name) {
                    let path = KeyPath::root("shading").key("terms").index(i);
                    let known = Terms::NAMES.join(", ");
                    return Err(self.fail(&path, format!("unknown term `{name}` (known: {known})")));
                }
            }
        }
        Ok(s)
    }

    /// That the scene's size is one the f32 pipeline holds ([`EXTENTS`]), naming the object
    /// that is not.
    fn check_extent(&self, scene: &Scene) -> R<()> {
        let (min, max) = EXTENTS;
        for (i, o) in scene.objects.iter().enumerate() {
            let m = o.transform.matrix();
            let (center, radius) =
                crate::mesh::bounding_sphere(o.mesh.positions.iter().map(|&p| m.transform_point3(p)));
            let reach = center.length() + radius;
            if reach.is_nan() || reach > max {
                let reach = if reach.is_finite() { format!("{reach:.1e}") } else { "more than 1e38".into() };
                let message = format!(
                    "`{}` reaches {reach} units from the origin (as placed); vkshade's float pipeline \
                     holds scenes within {max:.0e}: scale it down or move it (objects[{i}].scale, .translate)",
                    o.mesh.name
                );
                return Err(self.fail(&KeyPath::root("objects").index(i).key("mesh"), message));
            }
        }
        let (_, radius) = scene.bounding_sphere();
        if radius.is_nan() || 2.0 * radius < min {
            let i = 0;
            let message = format!(
                "the scene is {:.1e} units across; the smallest vkshade frames is {min:.0e}: scale it up \
                 (objects[{i}].scale)",
                2.0 * radius
            );
            return Err(self.fail(&KeyPath::root("objects").index(i).key("mesh"), message));
        }
        Ok(())
    }

    /// The camera of `[camera]` with `overrides` laid over it, resolved against the scene.
    /// The camera `spec` (the file's keys with the caller's `overrides` over them) resolved
    /// for `scene`.
    fn camera(&self, spec: &CameraSpec, overrides: Option<&CameraSpec>, scene: &Scene) -> R<Camera> {
        let (width, height) = (scene.image.width, scene.image.height);
        spec.resolve(scene.bounding_sphere(), width, height).map_err(|e| {
            let (key, message) = (e.key(), e.to_string());
            let key_path = key.split('.').fold(KeyPath::root("camera"), |path, k| path.key(k));
            match overrides {
                Some(o) if o.gives(key) => InputError::new(message).key(key_path.to_string()).into(),
                _ => self.fail(&key_path, message),
            }
        })
    }

    fn light(&mut self, path: &KeyPath, raw: &RawLight) -> R<Light> {
        let kind_name = match raw.kind {
            RawLightKind::Directional => "directional",
            RawLightKind::Point => "point",
            RawLightKind::Spot => "spot",
        };
        let has_position = raw.kind != RawLightKind::Directional;
        let has_direction = raw.kind != RawLightKind::Point;
        let is_spot = raw.kind == RawLightKind::Spot;
        let inapplicable = [
            ("position", raw.position.is_some() && !has_position),
            ("direction", raw.direction.is_some() && !has_direction),
            ("cutoff", raw.cutoff.is_some() && !is_spot),
            ("exponent", raw.exponent.is_some() && !is_spot),
        ];
        if let Some((key, _)) = inapplicable.iter().find(|(_, bad)| *bad) {
            return Err(self.fail(&path.key(key), format!("a {kind_name} light has no {key}")));
        }
        if raw.attenuation.is_some() && !has_position {
            // OpenGL keeps attenuation on every light and ignores it for directional ones; so
            // does vkshade, but says so.
            let message = "has no effect on a directional light (f_att = 1)";
            self.warnings.push(self.located(&path.key("attenuation"), message));
        }
        let attenuation = match raw.attenuation {
            Some([a, b, c]) => {
                let att = Attenuation { a, b, c };
                att.check().map_err(|m| self.fail(&path.key("attenuation"), m))?;
                att
            }
            None => Attenuation::NONE,
        };
        let kind = self.light_kind(path, raw, kind_name)?;
        let (ambient, diffuse, specular) = self.light_intensities(path, raw)?;
        let spectra = match (ambient.spectrum, diffuse.spectrum, specular.spectrum) {
            (Some(ambient), Some(diffuse), Some(specular)) => {
                Some(Arc::new(LightSpectra { ambient, diffuse, specular }))
            }
            _ => None,
        };
        Ok(Light {
            kind,
            ambient: ambient.rgb,
            diffuse: diffuse.rgb,
            specular: specular.rgb,
            attenuation,
            spectra,
        })
    }

    /// The light's kind, with its position, direction and cone as the kind needs them.
    fn light_kind(&self, path: &KeyPath, raw: &RawLight, kind_name: &str) -> R<LightKind> {
        let required = |key: &str, v: Option<[f32; 3]>| {
            v.ok_or_else(|| self.fail(&path.key(key), format!("a {kind_name} light needs a {key}")))
        };
        Ok(match raw.kind {
            RawLightKind::Directional => LightKind::Directional {
                direction: self.direction(&path.key("direction"), required("direction", raw.direction)?)?,
            },
            RawLightKind::Point => LightKind::Point {
                position: self.light_position(&path.key("position"), required("position", raw.position)?)?,
            },
            RawLightKind::Spot => {
                let cutoff = raw
                    .cutoff
                    .ok_or_else(|| self.fail(&path.key("cutoff"), "a spot light needs a cutoff (degrees)"))?;
                let cutoff = check::cutoff(cutoff).map_err(|m| self.fail(&path.key("cutoff"), m))?;
                let exponent = check::exponent(raw.exponent.unwrap_or(0.0))
                    .map_err(|m| self.fail(&path.key("exponent"), m))?;
                LightKind::Spot {
                    position: self
                        .light_position(&path.key("position"), required("position", raw.position)?)?,
                    direction: self
                        .direction(&path.key("direction"), required("direction", raw.direction)?)?,
                    cone: SpotCone::new(cutoff, exponent),
                }
            }
        })
    }

    /// The light's ambient, diffuse and specular intensities: `intensity` (default 1) for the
    /// last two unless they are given, no ambient unless it is.
    fn light_intensities(&self, path: &KeyPath, raw: &RawLight) -> R<(Color, Color, Color)> {
        let intensity = match &raw.intensity {
            Some(c) => self.color(&path.key("intensity"), c, Role::Emission)?,
            None => self.default_color(Vec3::ONE, Role::Emission),
        };
        let or = |key: &str, v: &Option<RawColor>, default: &Color| match v {
            Some(c) => self.color(&path.key(key), c, Role::Emission),
            None => Ok(default.clone()),
        };
        let ambient = or("ambient", &raw.ambient, &self.default_color(Vec3::ZERO, Role::Emission))?;
        let diffuse = or("diffuse", &raw.diffuse, &intensity)?;
        let specular = or("specular", &raw.specular, &intensity)?;
        Ok((ambient, diffuse, specular))
    }

    fn material(&self, name: &str, raw: &RawMaterial) -> R<Material> {
        let path = KeyPath::root("materials").key(name);
        let mut m = match &raw.preset {
            Some(preset) => {
                let preset = Preset::from_name(preset).ok_or_else(|| {
                    let msg = format!("unknown preset `{preset}` (known: metal, plastic, planet)");
                    self.fail(&path.key("preset"), msg)
                })?;
                let color = match &raw.color {
                    Some(c) => self.color(&path.key("color"), c, Role::Reflectance)?,
                    None => self.default_color(Vec3::splat(0.8), Role::Reflectance),
                };
                let mut m = preset.material(name, color.rgb);
                m.spectra = color.spectrum.map(|c| Arc::new(preset.spectra(&c)));
                m
            }
            None if raw.color.is_some() => {
                let msg = "color is the base colour of a preset; set preset or give diffuse";
                return Err(self.fail(&path.key("color"), msg));
            }
            None => self
                .upsampled(Material { name: name.to_string(), ..Material::default_grey() })
                .expect("the default grey upsamples"),
        };
        let fields = [
            (Coefficient::Emissive, &raw.emissive),
            (Coefficient::Ambient, &raw.ambient),
            (Coefficient::Diffuse, &raw.diffuse),
            (Coefficient::Specular, &raw.specular),
        ];
        for (c, value) in fields {
            if let Some(value) = value {
                let role = if c.is_emission() { Role::Emission } else { Role::Reflectance };
                let color = self.color(&path.key(c.key()), value, role)?;
                m.set(c, color.rgb, color.spectrum);
            }
        }
        if let Some(n) = raw.shininess {
            m.shininess = check::exponent(n).map_err(|e| self.fail(&path.key("shininess"), e))?;
        }
        if let Some(v) = &raw.vertex_color {
            m.vertex_color = check::vertex_color(v).map_err(|e| self.fail(&path.key("vertex_color"), e))?;
        }
        Ok(m)
    }

    fn object(
        &mut self,
        path: &KeyPath,
        raw: &RawObject,
        named: &HashMap<String, usize>,
        materials: &mut Vec<Material>,
    ) -> R<Object> {
        let crease = check::crease_angle(raw.crease_angle.unwrap_or(DEFAULT_CREASE_ANGLE))
            .map_err(|m| self.fail(&path.key("crease_angle"), m))?;
        let translate = self.point_or(&path.key("translate"), raw.translate, Vec3::ZERO)?;
        let rotate_degrees = self.point_or(&path.key("rotate"), raw.rotate, Vec3::ZERO)?;
        let scale = match raw.scale {
            Some(Rgb(s)) => check::scale(s).map_err(|m| self.fail(&path.key("scale"), m))?,
            None => Vec3::ONE,
        };
        let options = LoadOptions { crease_angle_degrees: crease, weld: raw.weld.unwrap_or(false) };
        let mesh = self.mesh(&path.key("mesh"), &raw.mesh, &options)?;
        let named = match &raw.material {
            Some(name) => Some(*named.get(name).ok_or_else(|| {
                let known: Vec<&str> = named.keys().map(String::as_str).collect();
                let msg = if known.is_empty() {
                    format!("no material `{name}`: the scene defines no [materials]")
                } else {
                    format!("no material `{name}` in [materials] (defined: {})", known.join(", "))
                };
                self.fail(&path.key("material"), msg)
            })?),
            None => None,
        };
        let group_materials = self.materials_of(path, &mesh, named, materials)?;
        Ok(Object {
            mesh,
            transform: Transform { translate, rotate_degrees, scale },
            materials: group_materials,
        })
    }

    /// The materials of `mesh`'s groups: `named` for every group, or, where the object names
    /// none, the mesh's own (its MTL materials and a default grey for groups without one),
    /// appended to `materials` (upsampled in a spectral scene) by the first object that draws
    /// it. Made once per mesh and `named`, and shared by every object that draws the mesh so:
    /// a million cubes hold one default grey and one list of it.
    fn materials_of(
        &mut self,
        path: &KeyPath,
        mesh: &Arc<Mesh>,
        named: Option<usize>,
        materials: &mut Vec<Material>,
    ) -> R<Arc<[usize]>> {
        let key = (Arc::as_ptr(mesh), named);
        if let Some(indices) = self.drawn_with.get(&key) {
            return Ok(indices.clone());
        }
        let indices: Arc<[usize]> = match named {
            Some(index) => vec![index; mesh.groups.len()].into(),
            None => {
                let first = materials.len();
                let indices = mesh_materials(mesh, materials);
                for m in &mut materials[first..] {
                    *m = self.upsampled(m.clone()).map_err(|e| {
                        let why = e.to_string();
                        self.fail(
                            &path.key("mesh"),
                            format!("material `{}` of `{}`: {why}", m.name, mesh.name),
                        )
                    })?;
                }
                indices.into()
            }
        };
        self.drawn_with.insert(key, indices.clone());
        Ok(indices)
    }

    /// The mesh `name` loaded with `options`: once per built-in name, or per file and options,
    /// however many objects name it, so that they share one upload ([`crate::draw::Geometries`]).
    fn mesh(&mut self, path: &KeyPath, name: &str, options: &LoadOptions) -> R<Arc<Mesh>> {
        let is_builtin = builtin::BUILTIN_NAMES.contains(&name);
        let file = self.base.join(name);
        let key = match is_builtin {
            true => (name.to_string(), 0, false), // their normals are fixed: no options apply
            false => (file.display().to_string(), options.crease_angle_degrees.to_bits(), options.weld),
        };
        if let Some(mesh) = self.meshes.get(&key) {
            return Ok(mesh.clone());
        }
        let mesh = match builtin::builtin(name) {
            Some(mesh) => mesh,
            None => {
                if !file.is_file() {
                    let known = builtin::BUILTIN_NAMES.join(", ");
                    let msg =
                        format!("cannot read `{}`: no such file (built-in meshes: {known})", file.display());
                    return Err(self.fail(path, msg));
                }
                let loaded = mesh::load(&file, options)?;
                self.warnings.extend(loaded.warnings);
                self.files.extend(loaded.files);
                loaded.mesh
            }
        };
        let mesh = Arc::new(mesh);
        self.meshes.insert(key, mesh.clone());
        Ok(mesh)
    }

    /// The colour value `raw` at `path`, a `role` value in the scene's colour model; an error
    /// names the key inside the value where it is one (`lights[0].intensity.illuminant`).
    fn color(&self, path: &KeyPath, raw: &RawColor, role: Role) -> R<Color> {
        color::resolve(raw, role, self.model).map_err(|ColorError { inner, message }| {
            let at = inner.iter().fold(path.clone(), |p, k| match k {
                InnerKey::Key(k) => p.key(k),
                InnerKey::Index(i) => p.index(*i),
            });
            self.fail(&at, message)
        })
    }

    /// A default colour in the scene's colour model (upsampled in a spectral scene).
    fn default_color(&self, rgb: Vec3, role: Role) -> Color {
        color::from_rgb(rgb, role, self.model).expect("defaults are valid colours")
    }

    /// `m` with its RGB coefficients upsampled, in a spectral scene (an MTL material, the
    /// default grey); as it is in an RGB one.
    fn upsampled(&self, mut m: Material) -> std::result::Result<Material, crate::spectral::SpectrumError> {
        if self.model == ColorModel::Spectral && m.spectra.is_none() {
            m.spectra = Some(Arc::new(MaterialSpectra::from_rgb(&m)?));
        }
        Ok(m)
    }

    fn point(&self, path: &KeyPath, c: [f32; 3]) -> R<Vec3> {
        check::point(c).map_err(|m| self.fail(path, m))
    }

    /// A light's position: finite, and within [`EXTENTS`] of the origin, so that its distance
    /// to any point of the scene squares without overflow.
    fn light_position(&self, path: &KeyPath, c: [f32; 3]) -> R<Vec3> {
        let p = self.point(path, c)?;
        let max = EXTENTS.1;
        if p.abs().max_element() > max / 2.0 {
            let message = format!("must be within {:.0e} of the origin on each axis (got {c:?})", max / 2.0);
            return Err(self.fail(path, message));
        }
        Ok(p)
    }

    fn point_or(&self, path: &KeyPath, c: Option<[f32; 3]>, default: Vec3) -> R<Vec3> {
        c.map_or(Ok(default), |c| self.point(path, c))
    }

    fn direction(&self, path: &KeyPath, c: [f32; 3]) -> R<Vec3> {
        check::direction(c).map_err(|m| self.fail(path, m))
    }
}

/// Appends the mesh's own (MTL) materials to `materials` and returns, per group, the index
/// it is drawn with; groups with no material get one shared default grey.
fn mesh_materials(mesh: &Mesh, materials: &mut Vec<Material>) -> Vec<usize> {
    let first = materials.len();
    materials.extend(mesh.materials.iter().cloned());
    let mut default = None;
    mesh.groups
        .iter()
        .map(|g| match g.material {
            Some(m) => first + m,
            None => *default.get_or_insert_with(|| {
                materials.push(Material::default_grey());
                materials.len() - 1
            }),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bare_mesh_is_the_scene_its_one_object_scene_file_would_be() {
        let options = ParseOptions::default();
        let built = mesh_scene("sphere", (8, 6), &options).unwrap();
        let text = "[image]\nwidth = 8\nheight = 6\n[[objects]]\nmesh = \"sphere\"\n";
        let read = parse_parts(text, None, &options).unwrap();
        assert_eq!(format!("{:?}", built.scene), format!("{:?}", read.scene));
        assert_eq!(built.camera, read.camera);
    }
    use crate::camera::{Up, UpAxis, View};
    use crate::scene::default_lights;

    const SCENE: &str = "[image]\nwidth = 64\nheight = 48\n\
                         [camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nnear = 1\nfar = 9\nelevation = 95\n\
                         [[objects]]\nmesh = \"sphere\"\ntranslate = [1, 2, 3]\n";

    fn parse_over(text: &str, camera: &CameraSpec) -> Result<Scene> {
        parse_with(
            text,
            Some(Path::new("s.toml")),
            &ParseOptions { camera: Some(camera), ..Default::default() },
        )
    }

    /// `count` cubes, every tenth gold, among other tables, then two of an OBJ with materials.
    fn many_cubes(count: usize) -> String {
        let mut text = String::from("[image]\nwidth = 8\nheight = 8\n");
        for i in 0..count {
            text += &format!("[[objects]]\nmesh = \"cube\"\ntranslate = [{}, 0, 0]\n", 3 * i);
            if i % 10 == 9 {
                text += "material = \"gold\"\n";
            }
            if i == count / 2 {
                text += "[materials.gold]\npreset = \"metal\"\n";
            }
        }
        text + "[[objects]]\nmesh = \"tests/data/obj/two_materials.obj\"\n\
                [[objects]]\nmesh = \"tests/data/obj/two_materials.obj\"\nscale = -1\n"
    }

    #[test]
    fn objects_naming_one_mesh_share_it_and_its_materials() {
        let count = OBJECTS_PER_RUN + 100; // two runs of [[objects]], the head between them
        let scene = parse_with(&many_cubes(count), None, &ParseOptions::default()).unwrap();
        assert_eq!(scene.objects.len(), count + 2);
        let (cubes, obj) = scene.objects.split_at(count);
        let (plain, gold) = (&cubes[0], &cubes[9]);
        for (i, o) in cubes.iter().enumerate() {
            assert!(Arc::ptr_eq(&o.mesh, &plain.mesh), "object {i} has its own cube");
            let like = if i % 10 == 9 { gold } else { plain };
            assert!(Arc::ptr_eq(&o.materials, &like.materials), "object {i} has its own materials");
        }
        assert!(Arc::ptr_eq(&obj[0].mesh, &obj[1].mesh) && Arc::ptr_eq(&obj[0].materials, &obj[1].materials));
        assert_eq!(obj[0].mesh.materials.len(), 2);
        assert_eq!(scene.materials.len(), 4, "gold, the cube's default grey and the OBJ's two, once");
        assert_eq!(&*gold.materials, [0]);
        // One geometry per mesh and winding: what is uploaded.
        let geometries = crate::draw::Geometries::of(&scene);
        assert_eq!(geometries.meshes().count(), 3, "the cube, the OBJ and the OBJ mirrored");
        // What each object holds besides the shared mesh and materials: two pointers and its
        // transform.
        assert!(size_of::<Object>() <= 64, "{} bytes", size_of::<Object>());
    }

    #[test]
    fn a_file_read_in_runs_reads_as_it_does_whole() {
        let text = many_cubes(OBJECTS_PER_RUN + 100);
        let whole: RawScene = toml::from_str(&text).unwrap();
        assert!(Sections::of(&text).is_some_and(|s| s.objects.len() == 2), "read in runs");
        assert_eq!(format!("{:?}", read(&text).unwrap()), format!("{whole:?}"));
        // An error in a run is the whole file's: its line, its message.
        let bad = text.replacen("translate = [12450, 0, 0]", "translate = [12450, 0; 0]", 1);
        let whole = toml::from_str::<RawScene>(&bad).unwrap_err();
        assert_eq!(read(&bad).unwrap_err(), whole);
        let Error::Input(e) = parse(&bad, Some(Path::new("s.toml"))).unwrap_err() else { panic!() };
        let line = 1 + bad.lines().position(|l| l == "translate = [12450, 0; 0]").unwrap();
        assert_eq!((e.line, e.message.as_str()), (Some(line), whole.message()), "{e}");
    }

    #[test]
    fn camera_overrides_replace_the_files_placement() {
        let text = SCENE.replace("elevation = 95\n", "");
        let iso =
            CameraSpec { view: Some(View::Iso), up: Some(Up::Axis(UpAxis::PlusZ)), ..Default::default() };
        let scene = parse_over(&text, &iso).unwrap();
        let expected = iso.resolve(scene.bounding_sphere(), 64, 48).unwrap();
        assert_eq!(scene.camera, expected, "the file's eye, target, near and far are dropped");
        assert_eq!(scene.lights, default_lights(&expected), "the default rig follows the camera");
        let plain = parse_with(&text, None, &ParseOptions::default()).unwrap();
        assert_ne!(plain.camera, scene.camera);
    }

    #[test]
    fn an_error_in_an_override_names_its_key_and_no_line() {
        let text = SCENE.replace("elevation = 95\n", "");
        let e = parse_over(&text, &CameraSpec { elevation: Some(95.0), ..Default::default() }).unwrap_err();
        let Error::Input(e) = e else { panic!("{e}") };
        assert_eq!(
            (e.key.as_deref(), e.file.as_deref(), e.line),
            (Some("camera.elevation"), None, None),
            "{e}"
        );
        // The file's own bad key still points into the file when an override leaves it be.
        let e = parse_over(SCENE, &CameraSpec { azimuth: Some(10.0), ..Default::default() }).unwrap_err();
        let Error::Input(e) = e else { panic!("{e}") };
        assert_eq!((e.key.as_deref(), e.line), (Some("camera.elevation"), Some(9)), "{e}");
    }

    #[test]
    fn vertex_color_is_parsed_and_checked() {
        use crate::shading::material::VertexColor;
        let base = SCENE.replace("elevation = 95\n", "");
        let text = |v: &str| format!("{base}material = \"m\"\n[materials.m]\nvertex_color = \"{v}\"\n");
        let scene = parse_with(&text("emissive"), None, &ParseOptions::default()).unwrap();
        assert_eq!(scene.materials[0].vertex_color, VertexColor::Emissive);
        let scene = parse_with(&base, None, &ParseOptions::default()).unwrap();
        assert!(scene.materials.iter().all(|m| m.vertex_color == VertexColor::Diffuse), "the default");
        let Error::Input(e) = parse(&text("bright"), Some(Path::new("s.toml"))).unwrap_err() else {
            panic!("not an input error")
        };
        assert_eq!((e.key.as_deref(), e.line), (Some("materials.m.vertex_color"), Some(14)), "{e}");
        assert!(e.message.contains("known: diffuse, emissive, ignore"), "{e}");
    }

    const SPECTRAL: &str = r#"[shading]
color_model = "spectral"
[ambient]
intensity = { illuminant = "D65", scale = 0.2 }
[[lights]]
kind = "directional"
direction = [0, 0, -1]
intensity = { illuminant = "A" }
ambient = 0.1
[materials.m]
preset = "plastic"
color = { colorchecker = "orange" }
specular = [0.2, 0.3, 0.4]
[[objects]]
mesh = "sphere"
material = "m"
[[objects]]
mesh = "tests/data/obj/two_materials.obj"
"#;

    #[test]
    fn a_spectral_scene_gives_every_value_a_spectrum() {
        use crate::spectral::{Spectrum, product_rgb};
        let scene = parse_with(SPECTRAL, None, &ParseOptions::default()).unwrap();
        assert_eq!(scene.shading.color_model, ColorModel::Spectral);
        let d65 = Spectrum::illuminant("D65").unwrap();
        assert_eq!(scene.ambient_spectrum.as_deref(), Some(&d65.scaled(0.2).unwrap()));
        let light = scene.lights[0].spectra.as_deref().unwrap();
        assert_eq!(light.diffuse, Spectrum::illuminant("A").unwrap());
        assert_eq!(light.ambient, d65.scaled(0.1).unwrap(), "an RGB light is its RGB times D65");
        let orange = Spectrum::colorchecker("orange").unwrap();
        let m = &scene.materials[0];
        let k = m.spectra.as_deref().unwrap();
        assert_eq!(k.diffuse, orange.scaled(0.6).unwrap(), "the preset's k_d = 0.6·c, per wavelength");
        assert!((m.diffuse - 0.6 * product_rgb(&orange, &d65)).abs().max_element() < 1e-6, "its colour");
        assert!((product_rgb(&k.specular, &d65) - m.specular).abs().max_element() < 1e-6, "upsampled");
        // The MTL materials and the default grey are upsampled, each to its own RGB.
        assert!(scene.materials.len() > 2);
        for m in &scene.materials[1..] {
            let k = m.spectra.as_deref().unwrap_or_else(|| panic!("{} has spectra", m.name));
            assert!((product_rgb(&k.diffuse, &d65) - m.diffuse).abs().max_element() < 1e-6, "{}", m.name);
        }
        // The default rig of a spectral scene has spectra too, view after view.
        let rig =
            SPECTRAL.split("[[lights]]").next().unwrap().to_string() + "[[objects]]\nmesh = \"sphere\"\n";
        let mut scene = parse_with(&rig, None, &ParseOptions::default()).unwrap();
        scene.set_camera(scene.camera);
        assert!(scene.lights.len() == 2 && scene.lights.iter().all(|l| l.spectra.is_some()));
    }

    #[test]
    fn an_rgb_scene_is_as_before_and_refuses_spectra() {
        let rgb = SPECTRAL.replace("color_model = \"spectral\"", "color_model = \"rgb\"");
        let e = parse(&rgb, Some(Path::new("s.toml"))).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "s.toml:4:13: ambient.intensity: `{ illuminant = \"D65\" }` is a spectrum, which needs \
             `[shading] color_model = \"spectral\"`"
            ),
            "{e}"
        );
        let scene =
            parse_with(&SCENE.replace("elevation = 95\n", ""), None, &ParseOptions::default()).unwrap();
        assert!(scene.ambient_spectrum.is_none() && scene.materials.iter().all(|m| m.spectra.is_none()));
    }

    #[test]
    fn bad_spectra_name_their_file_line_and_key() {
        let cases = [
            (
                "intensity = { illuminant = \"A\" }",
                "intensity = { illuminant = \"D66\" }",
                8,
                "lights[0].intensity.illuminant",
                "unknown illuminant `D66`; known: D65",
            ),
            (
                "ambient = 0.1",
                "ambient = { spectrum = [[400, 1], [400, 2]] }",
                9,
                "lights[0].ambient.spectrum[1]",
                "does not increase",
            ),
            (
                "ambient = 0.1",
                "ambient = { spectrum = [[400, 1]] }",
                9,
                "lights[0].ambient.spectrum",
                "at least 2",
            ),
            (
                "ambient = 0.1",
                "ambient = { spectrum = [[400, 1], [500, -2]] }",
                9,
                "lights[0].ambient.spectrum[1]",
                "value -2",
            ),
            (
                "color = { colorchecker = \"orange\" }",
                "color = { colorchecker = \"ornage\" }",
                12,
                "materials.m.color.colorchecker",
                "unknown ColorChecker patch",
            ),
            (
                "color = { colorchecker = \"orange\" }",
                "color = { illuminant = \"A\" }",
                12,
                "materials.m.color.illuminant",
                "describes a light",
            ),
        ];
        for (old, new, line, key, needle) in cases {
            let text = SPECTRAL.replace(old, new);
            let Error::Input(e) = parse(&text, Some(Path::new("s.toml"))).unwrap_err() else {
                panic!("{new}")
            };
            assert_eq!((e.key.as_deref(), e.line), (Some(key), Some(line)), "{new}: {e}");
            assert!(e.message.contains(needle), "{new}: {e}");
            assert_eq!(e.to_string().lines().count(), 1, "{e}");
        }
    }

    #[test]
    fn a_spectral_scene_refuses_vertex_colours_it_would_use() {
        let text = |vertex_color: &str| {
            format!(
                "[shading]\ncolor_model = \"spectral\"\n[materials.m]\nvertex_color = \"{vertex_color}\"\n\
                 [[objects]]\nmesh = \"tests/data/ply/cube-colors.ply\"\nmaterial = \"m\"\n"
            )
        };
        let Error::Input(e) = parse(&text("diffuse"), Some(Path::new("s.toml"))).unwrap_err() else {
            panic!()
        };
        assert_eq!((e.key.as_deref(), e.line), (Some("objects[0].material"), Some(7)), "{e}");
        assert!(
            e.message.contains("has vertex colours") && e.message.contains("vertex_color = \"ignore\""),
            "{e}"
        );
        assert!(parse(&text("ignore"), None).is_ok());
    }
}
