//! A scene's values by their key path in the scene file — `materials.gold.shininess`,
//! `lights[0].intensity`, `shading.interpolation` — so that a job can sweep any of them. A
//! [`SceneKey`] is parsed against a scene (an unknown path is an error listing what exists) and
//! sets a value of the checked [`Scene`] directly, through the same checks as the file parser
//! ([`super::check`], [`super::color`]). Setting a value never touches a mesh, except
//! `objects[i].crease_angle`, which reloads that mesh with the new angle.
//!
//! Colour keys take what the scene file takes in the scene's colour model: in a spectral scene
//! an RGB value is upsampled as the parser upsamples it, and spectrum tables
//! (`{ illuminant = "A" }`) are accepted; `shading.color_model` turns the whole scene
//! ([`Scene::set_color_model`]).

use std::collections::HashMap;
use std::fmt;
use std::path::Path;
use std::sync::Arc;

use serde::de::DeserializeOwned;

use super::check;
use super::color::{self, Color, Role};
use super::error::KeyError;
use super::schema::{RawColor, Rgb, Rgba};
use super::{LightRig, Scene};
use crate::mesh::{self, Mesh, builtin};
use crate::shading::light::{Attenuation, Intensity, LightKind, SpotCone};
use crate::shading::material::Coefficient;
use crate::shading::{ColorModel, Cull, Interpolation, SpecularModel, Terms, Viewer};

/// A settable value of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneKey {
    /// The path as written.
    path: String,
    target: Target,
}

#[derive(Debug, Clone, PartialEq)]
enum Target {
    Background,
    Samples,
    Ambient,
    Shading(ShadingKey),
    /// Every material of this name (a scene's `[materials.NAME]`, a mesh's MTL `newmtl NAME`,
    /// or `default`, the grey of groups without a material).
    Material(String, MaterialKey),
    Light(usize, LightKey),
    Object(usize, ObjectKey),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum ShadingKey {
    Interpolation,
    Specular,
    Viewer,
    TwoSided,
    Cull,
    Terms,
    ColorModel,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum MaterialKey {
    Emissive,
    Ambient,
    Diffuse,
    Specular,
    Shininess,
    VertexColor,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum LightKey {
    Intensity,
    Ambient,
    Diffuse,
    Specular,
    Position,
    Direction,
    Attenuation,
    Cutoff,
    Exponent,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum ObjectKey {
    Translate,
    Rotate,
    Scale,
    Material,
    CreaseAngle,
}

/// Meshes reloaded for new crease angles, by (file, angle, welded), so each is loaded once per
/// run.
#[derive(Debug, Default)]
pub struct MeshCache {
    meshes: HashMap<(String, u32, bool), Arc<Mesh>>,
}

const SHADING: &[(&str, ShadingKey)] = &[
    ("interpolation", ShadingKey::Interpolation),
    ("specular", ShadingKey::Specular),
    ("viewer", ShadingKey::Viewer),
    ("two_sided", ShadingKey::TwoSided),
    ("cull", ShadingKey::Cull),
    ("terms", ShadingKey::Terms),
    ("color_model", ShadingKey::ColorModel),
];
const MATERIAL: &[(&str, MaterialKey)] = &[
    ("emissive", MaterialKey::Emissive),
    ("ambient", MaterialKey::Ambient),
    ("diffuse", MaterialKey::Diffuse),
    ("specular", MaterialKey::Specular),
    ("shininess", MaterialKey::Shininess),
    ("vertex_color", MaterialKey::VertexColor),
];
const LIGHT: &[(&str, LightKey)] = &[
    ("intensity", LightKey::Intensity),
    ("ambient", LightKey::Ambient),
    ("diffuse", LightKey::Diffuse),
    ("specular", LightKey::Specular),
    ("position", LightKey::Position),
    ("direction", LightKey::Direction),
    ("attenuation", LightKey::Attenuation),
    ("cutoff", LightKey::Cutoff),
    ("exponent", LightKey::Exponent),
];
const OBJECT: &[(&str, ObjectKey)] = &[
    ("translate", ObjectKey::Translate),
    ("rotate", ObjectKey::Rotate),
    ("scale", ObjectKey::Scale),
    ("material", ObjectKey::Material),
    ("crease_angle", ObjectKey::CreaseAngle),
];

/// One step of a key path.
#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

fn key(s: &Segment) -> Option<&str> {
    match s {
        Segment::Key(k) => Some(k),
        Segment::Index(_) => None,
    }
}

fn index(s: &Segment) -> Option<usize> {
    match s {
        Segment::Index(i) => Some(*i),
        Segment::Key(_) => None,
    }
}

impl SceneKey {
    /// The key at `path` in `scene`, or what is wrong with the path.
    pub fn parse(path: &str, scene: &Scene) -> Result<SceneKey, KeyError> {
        let segments = segments(path)?;
        let target = match segments.as_slice() {
            [a, b] if key(a) == Some("image") && key(b) == Some("background") => Target::Background,
            [a, b] if key(a) == Some("image") && key(b) == Some("samples") => Target::Samples,
            [a, b] if key(a) == Some("ambient") && key(b) == Some("intensity") => Target::Ambient,
            [a, b] if key(a) == Some("shading") => Target::Shading(field("shading", SHADING, key(b))?),
            [a, name, f] if key(a) == Some("materials") => {
                let name = key(name).ok_or(KeyError::MaterialUnnamed)?;
                if !scene.materials.iter().any(|m| m.name == name) {
                    let mut has: Vec<String> = scene.materials.iter().map(|m| m.name.clone()).collect();
                    has.dedup();
                    return Err(KeyError::NoMaterial { name: name.to_string(), has });
                }
                Target::Material(name.to_string(), field("materials.NAME", MATERIAL, key(f))?)
            }
            [a, i, f] if key(a) == Some("lights") && index(i).is_some() => {
                let i = index(i).expect("matched");
                if scene.light_rig == LightRig::Camera {
                    return Err(KeyError::NoLights);
                }
                if i >= scene.lights.len() {
                    return Err(KeyError::LightIndex { count: scene.lights.len() });
                }
                Target::Light(i, field("lights[i]", LIGHT, key(f))?)
            }
            [a, i, f] if key(a) == Some("objects") && index(i).is_some() => {
                let i = index(i).expect("matched");
                if i >= scene.objects.len() {
                    return Err(KeyError::ObjectIndex { count: scene.objects.len() });
                }
                Target::Object(i, field("objects[i]", OBJECT, key(f))?)
            }
            _ => {
                return Err(KeyError::NotSettable { path: path.to_string() });
            }
        };
        Ok(SceneKey { path: path.to_string(), target })
    }

    /// The path as written.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The last key of the path (`shininess` for `materials.gold.shininess`): its name in
    /// output templates.
    pub fn name(&self) -> &str {
        self.path.rsplit(['.', ']']).next().unwrap_or(&self.path)
    }

    /// Whether setting it changes a mesh (so the geometry must be uploaded again).
    pub fn changes_geometry(&self) -> bool {
        matches!(self.target, Target::Object(_, ObjectKey::CreaseAngle))
    }

    /// Sets it to `value` in `scene`, checked as the scene file's parser checks it.
    pub fn set(
        &self,
        scene: &mut Scene,
        value: &toml::Value,
        meshes: &mut MeshCache,
    ) -> Result<(), KeyError> {
        match &self.target {
            Target::Background => scene.image.background = check::background(decode::<Rgba>(value)?.0)?,
            Target::Samples => scene.image.samples = check::samples(decode(value)?)?,
            Target::Ambient => {
                let c = color_value(scene, value, Role::Emission)?;
                scene.ambient = c.rgb;
                scene.ambient_spectrum = c.spectrum.map(Arc::new);
            }
            Target::Shading(key) => set_shading(scene, *key, value)?,
            Target::Material(name, key) => {
                let coefficient = match key {
                    MaterialKey::Emissive => Coefficient::Emissive,
                    MaterialKey::Ambient => Coefficient::Ambient,
                    MaterialKey::Diffuse => Coefficient::Diffuse,
                    MaterialKey::Specular => Coefficient::Specular,
                    MaterialKey::Shininess => {
                        let n = check::exponent(decode(value)?)?;
                        scene.materials.iter_mut().filter(|m| &m.name == name).for_each(|m| m.shininess = n);
                        return Ok(());
                    }
                    MaterialKey::VertexColor => return set_vertex_color(scene, name, value),
                };
                let role = if coefficient.is_emission() { Role::Emission } else { Role::Reflectance };
                let c = color_value(scene, value, role)?;
                for m in scene.materials.iter_mut().filter(|m| &m.name == name) {
                    m.set(coefficient, c.rgb, c.spectrum.clone());
                }
            }
            Target::Light(i, key) => set_light(scene, *i, *key, value)?,
            Target::Object(i, key) => set_object(scene, *i, *key, value, meshes)?,
        }
        Ok(())
    }
}

impl fmt::Display for SceneKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.path)
    }
}

/// `materials.NAME.vertex_color`, refused (and the scene left as it was) where a spectral
/// scene would then use a mesh's vertex colours.
fn set_vertex_color(scene: &mut Scene, name: &str, value: &toml::Value) -> Result<(), KeyError> {
    let use_ = check::vertex_color(&decode::<String>(value)?)?;
    let before: Vec<_> = scene.materials.iter().map(|m| m.vertex_color).collect();
    scene.materials.iter_mut().filter(|m| m.name == name).for_each(|m| m.vertex_color = use_);
    if let Err(e) = scene.check_spectral() {
        scene.materials.iter_mut().zip(before).for_each(|(m, v)| m.vertex_color = v);
        return Err(e.into());
    }
    Ok(())
}

fn set_shading(scene: &mut Scene, key: ShadingKey, value: &toml::Value) -> Result<(), KeyError> {
    if key == ShadingKey::ColorModel {
        return Ok(scene.set_color_model(decode::<ColorModel>(value)?)?);
    }
    let s = &mut scene.shading;
    match key {
        ShadingKey::Interpolation => s.interpolation = decode::<Interpolation>(value)?,
        ShadingKey::Specular => s.specular = decode::<SpecularModel>(value)?,
        ShadingKey::Viewer => s.viewer = decode::<Viewer>(value)?,
        ShadingKey::TwoSided => s.two_sided = decode(value)?,
        ShadingKey::Cull => s.cull = decode::<Cull>(value)?,
        ShadingKey::ColorModel => unreachable!("set above"),
        ShadingKey::Terms => {
            let mut terms = Terms::NONE;
            for name in decode::<Vec<String>>(value)? {
                if !terms.enable(&name) {
                    return Err(KeyError::UnknownTerm { name });
                }
            }
            s.terms = terms;
        }
    }
    Ok(())
}

fn set_light(scene: &mut Scene, i: usize, key: LightKey, value: &toml::Value) -> Result<(), KeyError> {
    let intensity = match key {
        LightKey::Intensity | LightKey::Ambient | LightKey::Diffuse | LightKey::Specular => {
            Some(color_value(scene, value, Role::Emission)?)
        }
        _ => None,
    };
    let light = &mut scene.lights[i];
    let kind = match light.kind {
        LightKind::Directional { .. } => "directional",
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
    };
    let inapplicable =
        || KeyError::Inapplicable { kind, key: LIGHT.iter().find(|(_, k)| *k == key).expect("known").0 };
    match key {
        LightKey::Intensity => {
            let c = intensity.expect("a colour");
            light.set(Intensity::Diffuse, c.rgb, c.spectrum.clone());
            light.set(Intensity::Specular, c.rgb, c.spectrum);
        }
        LightKey::Ambient => {
            let c = intensity.expect("a colour");
            light.set(Intensity::Ambient, c.rgb, c.spectrum);
        }
        LightKey::Diffuse => {
            let c = intensity.expect("a colour");
            light.set(Intensity::Diffuse, c.rgb, c.spectrum);
        }
        LightKey::Specular => {
            let c = intensity.expect("a colour");
            light.set(Intensity::Specular, c.rgb, c.spectrum);
        }
        LightKey::Attenuation => {
            let [a, b, c] = decode::<[f32; 3]>(value)?;
            let att = Attenuation { a, b, c };
            att.check()?;
            light.attenuation = att;
        }
        LightKey::Position => {
            let p = check::point(decode(value)?)?;
            match &mut light.kind {
                LightKind::Point { position } | LightKind::Spot { position, .. } => *position = p,
                LightKind::Directional { .. } => return Err(inapplicable()),
            }
        }
        LightKey::Direction => {
            let d = check::direction(decode(value)?)?;
            match &mut light.kind {
                LightKind::Directional { direction } | LightKind::Spot { direction, .. } => *direction = d,
                LightKind::Point { .. } => return Err(inapplicable()),
            }
        }
        LightKey::Cutoff | LightKey::Exponent => {
            let LightKind::Spot { cone, .. } = &mut light.kind else { return Err(inapplicable()) };
            let v: f32 = decode(value)?;
            *cone = match key {
                LightKey::Cutoff => SpotCone::new(check::cutoff(v)?, cone.exponent),
                _ => SpotCone::new(cone.cutoff_degrees, check::exponent(v)?),
            };
        }
    }
    Ok(())
}

fn set_object(
    scene: &mut Scene,
    i: usize,
    key: ObjectKey,
    value: &toml::Value,
    meshes: &mut MeshCache,
) -> Result<(), KeyError> {
    match key {
        ObjectKey::Translate => scene.objects[i].transform.translate = check::point(decode(value)?)?,
        ObjectKey::Rotate => scene.objects[i].transform.rotate_degrees = check::point(decode(value)?)?,
        ObjectKey::Scale => scene.objects[i].transform.scale = check::scale(decode::<Rgb>(value)?.0)?,
        ObjectKey::Material => {
            let name: String = decode(value)?;
            let index = scene
                .materials
                .iter()
                .position(|m| m.name == name)
                .ok_or_else(|| KeyError::UnknownMaterial { name: name.clone() })?;
            let object = &mut scene.objects[i];
            let before =
                std::mem::replace(&mut object.materials, vec![index; object.mesh.groups.len()].into());
            if let Err(e) = scene.check_spectral() {
                scene.objects[i].materials = before;
                return Err(e.into());
            }
        }
        ObjectKey::CreaseAngle => {
            let crease = check::crease_angle(decode(value)?)?;
            let object = &mut scene.objects[i];
            object.mesh = meshes.reload(&object.mesh, crease)?;
        }
    }
    Ok(())
}

impl MeshCache {
    /// `mesh` with its normals computed at `crease` degrees.
    fn reload(&mut self, mesh: &Mesh, crease: f32) -> Result<Arc<Mesh>, KeyError> {
        if builtin::builtin(&mesh.name).is_some() {
            return Err(KeyError::BuiltinMesh { name: mesh.name.clone() });
        }
        let options = mesh.normal_source.reload_options(crease);
        let key = (mesh.name.clone(), crease.to_bits(), options.weld);
        if let Some(m) = self.meshes.get(&key) {
            return Ok(m.clone());
        }
        let loaded = mesh::load(Path::new(&mesh.name), &options)
            .map_err(|e| KeyError::Reload { message: e.to_string() })?;
        let loaded = Arc::new(loaded.mesh);
        self.meshes.insert(key, loaded.clone());
        Ok(loaded)
    }
}

/// `value` as a colour of `role` in `scene`'s colour model.
fn color_value(scene: &Scene, value: &toml::Value, role: Role) -> Result<Color, KeyError> {
    color::resolve(&decode::<RawColor>(value)?, role, scene.shading.color_model).map_err(KeyError::Color)
}

/// The field called `name` of a table, or an error listing the known ones.
fn field<T: Copy>(
    table: &'static str,
    known: &[(&'static str, T)],
    name: Option<&str>,
) -> Result<T, KeyError> {
    let found = name.and_then(|n| known.iter().find(|(k, _)| *k == n).map(|(_, v)| *v));
    found.ok_or_else(|| KeyError::UnknownField {
        table,
        name: name.map(str::to_string),
        known: known.iter().map(|(n, _)| *n).collect(),
    })
}

/// `value` as a `T`, or what it should have been.
fn decode<T: DeserializeOwned>(value: &toml::Value) -> Result<T, KeyError> {
    value
        .clone()
        .try_into()
        .map_err(|e: toml::de::Error| KeyError::Type { message: e.message().trim().to_string() })
}

/// `materials.gold.shininess` → keys; `lights[2].cutoff` → key, index, key; `materials."a.b".x`
/// for names with dots.
fn segments(path: &str) -> Result<Vec<Segment>, KeyError> {
    let bad = |why: &'static str| KeyError::NotAKeyPath { path: path.to_string(), why };
    let mut out = Vec::new();
    let mut rest = path;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix('[') {
            let (n, tail) = after.split_once(']').ok_or_else(|| bad("unclosed `[`"))?;
            out.push(Segment::Index(n.trim().parse().map_err(|_| bad("an index is a whole number"))?));
            rest = tail;
        } else if let Some(after) = rest.strip_prefix('"') {
            let (name, tail) = after.split_once('"').ok_or_else(|| bad("unclosed `\"`"))?;
            out.push(Segment::Key(name.to_string()));
            rest = tail;
        } else {
            let end = rest.find(['.', '[']).unwrap_or(rest.len());
            if end == 0 {
                return Err(bad("an empty key"));
            }
            out.push(Segment::Key(rest[..end].to_string()));
            rest = &rest[end..];
        }
        if let Some(tail) = rest.strip_prefix('.') {
            if tail.is_empty() {
                return Err(bad("it ends with `.`"));
            }
            rest = tail;
        } else if !rest.is_empty() && !rest.starts_with('[') {
            return Err(bad("keys are separated by `.`"));
        }
    }
    if out.is_empty() {
        return Err(bad("it is empty"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(text: &str) -> toml::Value {
        toml::from_str::<toml::Table>(&format!("v = {text}")).unwrap()["v"].clone()
    }

    fn set(scene: &mut Scene, path: &str, v: &str) -> Result<(), KeyError> {
        SceneKey::parse(path, scene)?.set(scene, &value(v), &mut MeshCache::default())
    }

    /// What setting `path` to `v` fails with, in words.
    fn fails(scene: &mut Scene, path: &str, v: &str) -> String {
        set(scene, path, v).unwrap_err().to_string()
    }

    #[test]
    fn sets_materials_lights_shading_and_objects() {
        let mut scene = Scene::demo();
        set(&mut scene, "materials.gold.shininess", "10").unwrap();
        let gold = scene.materials.iter().find(|m| m.name == "gold").unwrap();
        assert_eq!(gold.shininess, 10.0);
        set(&mut scene, "materials.red-plastic.diffuse", "[0.1, 0.2, 0.3]").unwrap();
        let red = scene.materials.iter().find(|m| m.name == "red-plastic").unwrap();
        assert_eq!(red.diffuse.to_array(), [0.1, 0.2, 0.3]);
        set(&mut scene, "lights[0].intensity", "0.5").unwrap();
        assert_eq!(scene.lights[0].diffuse, glam::Vec3::splat(0.5));
        assert_eq!(scene.lights[0].specular, glam::Vec3::splat(0.5));
        set(&mut scene, "lights[2].cutoff", "20").unwrap();
        let LightKind::Spot { cone, .. } = scene.lights[2].kind else {
            panic!("the demo's third light is a spot")
        };
        assert_eq!((cone.cutoff_degrees, cone.exponent), (20.0, 8.0));
        set(&mut scene, "shading.interpolation", "\"gouraud\"").unwrap();
        assert_eq!(scene.shading.interpolation, Interpolation::Gouraud);
        set(&mut scene, "shading.terms", "[\"diffuse\"]").unwrap();
        assert_eq!(scene.shading.terms, Terms { diffuse: true, ..Terms::NONE });
        set(&mut scene, "objects[1].translate", "[1, 2, 3]").unwrap();
        assert_eq!(scene.objects[1].transform.translate.to_array(), [1.0, 2.0, 3.0]);
        set(&mut scene, "objects[1].material", "\"gold\"").unwrap();
        assert!(scene.objects[1].materials.iter().all(|&m| scene.materials[m].name == "gold"));
        set(&mut scene, "ambient.intensity", "[0.1, 0.1, 0.2]").unwrap();
        set(&mut scene, "image.background", "[0, 0, 0, 0]").unwrap();
        assert_eq!(scene.image.background.w, 0.0);
    }

    #[test]
    fn a_bare_mesh_has_its_default_material() {
        let mut scene = Scene::from_mesh("sphere", 8, 8).unwrap();
        set(&mut scene, "materials.default.shininess", "100").unwrap();
        assert_eq!(scene.materials[0].shininess, 100.0);
        let err = fails(&mut scene, "lights[0].intensity", "1");
        assert!(err.contains("default rig follows the camera"), "{err}");
    }

    #[test]
    fn unknown_paths_and_bad_values_say_what_is_wrong() {
        let mut scene = Scene::demo();
        let cases = [
            ("materials.silver.shininess", "1", "no material `silver`"),
            ("materials.gold.shine", "1", "no key `shine` (known: emissive"),
            ("lights[7].intensity", "1", "has 3 light(s)"),
            ("lights[0].cutoff", "10", "a point light has no cutoff"),
            ("objects[0].crease_angle", "10", "built-in mesh"),
            ("camera.fov_y", "10", "not a value a sweep can set"),
            ("materials.gold.shininess", "-1", "must be a finite number >= 0"),
            ("materials.gold.shininess", "\"shiny\"", "invalid type"),
            ("shading.interpolation", "\"smooth\"", "unknown variant `smooth`"),
            ("lights[0].attenuation", "[0, 0, 0]", "`a` must be positive"),
            ("image.samples", "2", "must be 1 or 4"),
            ("lights[x].intensity", "1", "an index is a whole number"),
            ("materials..x", "1", "an empty key"),
        ];
        for (path, v, needle) in cases {
            let err = fails(&mut scene, path, v);
            assert!(err.contains(needle), "{path} = {v}: {err}");
        }
    }

    #[test]
    fn a_crease_angle_reloads_the_mesh_once_per_angle() {
        let mut scene = Scene::from_mesh("tests/data/meshes/fandisk.obj", 8, 8).unwrap();
        let key = SceneKey::parse("objects[0].crease_angle", &scene).unwrap();
        let mut cache = MeshCache::default();
        let before = scene.objects[0].mesh.clone();
        key.set(&mut scene, &value("10"), &mut cache).unwrap();
        let sharp = scene.objects[0].mesh.clone();
        assert!(!Arc::ptr_eq(&before, &sharp));
        assert!(sharp.positions.len() > before.positions.len(), "a smaller angle splits more vertices");
        key.set(&mut scene, &value("10"), &mut cache).unwrap();
        assert!(Arc::ptr_eq(&sharp, &scene.objects[0].mesh), "loaded once");
    }

    #[test]
    fn a_spectral_scene_sweeps_spectra_and_upsampled_rgb() {
        use crate::spectral::Spectrum;
        let mut scene = Scene::demo();
        let e = fails(&mut scene, "lights[0].intensity", "{ illuminant = \"A\" }");
        assert!(e.contains("needs `[shading] color_model = \"spectral\"`"), "{e}");
        set(&mut scene, "shading.color_model", "\"spectral\"").unwrap();
        assert!(scene.materials.iter().all(|m| m.spectra.is_some()) && scene.ambient_spectrum.is_some());
        set(&mut scene, "lights[0].intensity", "{ illuminant = \"A\", scale = 0.8 }").unwrap();
        let a = Spectrum::illuminant("A").unwrap().scaled(0.8).unwrap();
        let spectra = scene.lights[0].spectra.clone().unwrap();
        assert_eq!((&spectra.diffuse, &spectra.specular), (&a, &a));
        set(&mut scene, "materials.gold.diffuse", "[0.2, 0.4, 0.6]").unwrap();
        let gold = scene.materials.iter().find(|m| m.name == "gold").unwrap();
        assert_eq!(
            gold.spectra.as_ref().unwrap().diffuse,
            Spectrum::reflectance_from_rgb(gold.diffuse).unwrap()
        );
        set(&mut scene, "ambient.intensity", "{ blackbody = 3000 }").unwrap();
        assert_eq!(scene.ambient_spectrum.as_deref(), Some(&Spectrum::blackbody(3000.0).unwrap()));
        let e = fails(&mut scene, "materials.gold.diffuse", "{ illuminant = \"A\" }");
        assert!(e.starts_with("illuminant: `illuminant` describes a light"), "{e}");
        let e = fails(&mut scene, "lights[1].ambient", "{ spectrum = [[400, 1], [390, 1]] }");
        assert!(e.starts_with("spectrum[1]: sample 1: wavelength 390 nm does not increase"), "{e}");
        // Back to RGB: each value keeps its colour, and loses its spectrum.
        set(&mut scene, "shading.color_model", "\"rgb\"").unwrap();
        assert!(scene.lights.iter().all(|l| l.spectra.is_none()) && scene.ambient_spectrum.is_none());
        assert_eq!(scene.lights[0].diffuse, crate::spectral::emission_rgb(&a));
    }

    #[test]
    fn a_spectral_scene_refuses_a_material_that_would_use_vertex_colours() {
        let mut scene = Scene::demo();
        let mut mesh = (*scene.objects[0].mesh).clone();
        mesh.colors = Some(vec![glam::Vec3::ONE; mesh.positions.len()]);
        scene.objects[0].mesh = Arc::new(mesh);
        let gold = scene.materials.iter().position(|m| m.name == "gold").unwrap();
        scene.materials[gold].vertex_color = crate::shading::material::VertexColor::Ignore;
        set(&mut scene, "shading.color_model", "\"spectral\"").unwrap();
        let before = scene.objects[0].materials.clone();
        let e = fails(&mut scene, "objects[0].material", "\"floor\"");
        assert!(e.contains("has vertex colours"), "{e}");
        assert_eq!(scene.objects[0].materials, before, "left as it was");
        set(&mut scene, "shading.color_model", "\"rgb\"").unwrap();
        set(&mut scene, "objects[0].material", "\"floor\"").unwrap();
        let e = fails(&mut scene, "shading.color_model", "\"spectral\"");
        assert!(e.contains("has vertex colours"), "{e}");
        assert!(scene.shading.color_model == ColorModel::Rgb && scene.materials[gold].spectra.is_none());
    }

    #[test]
    fn vertex_color_is_a_key_checked_as_the_file_checks_it() {
        let mut scene = Scene::demo();
        set(&mut scene, "materials.gold.vertex_color", "\"emissive\"").unwrap();
        let gold = scene.materials.iter().position(|m| m.name == "gold").unwrap();
        assert_eq!(scene.materials[gold].vertex_color, crate::shading::material::VertexColor::Emissive);
        let e = fails(&mut scene, "materials.gold.vertex_color", "\"bright\"");
        assert!(e.contains("unknown vertex_color `bright` (known: diffuse, emissive, ignore)"), "{e}");
        // A spectral scene of a mesh with colours takes "ignore" only, and is left as it was.
        let mut mesh = (*scene.objects[0].mesh).clone();
        mesh.colors = Some(vec![glam::Vec3::ONE; mesh.positions.len()]);
        scene.objects[0].mesh = Arc::new(mesh);
        let used = scene.objects[0].materials[0];
        let name = scene.materials[used].name.clone();
        set(&mut scene, &format!("materials.{name}.vertex_color"), "\"ignore\"").unwrap();
        set(&mut scene, "shading.color_model", "\"spectral\"").unwrap();
        let e = fails(&mut scene, &format!("materials.{name}.vertex_color"), "\"diffuse\"");
        assert!(e.contains("has vertex colours"), "{e}");
        assert_eq!(scene.materials[used].vertex_color, crate::shading::material::VertexColor::Ignore);
    }

    #[test]
    fn names_and_geometry() {
        let scene = Scene::demo();
        let key = SceneKey::parse("materials.gold.shininess", &scene).unwrap();
        assert_eq!((key.name(), key.changes_geometry()), ("shininess", false));
        assert_eq!(SceneKey::parse("lights[1].direction", &scene).unwrap().name(), "direction");
        assert!(SceneKey::parse("objects[0].crease_angle", &scene).unwrap().changes_geometry());
    }
}
