//! A scene: image settings, camera, shading options, lights, materials and objects.
//!
//! Scenes come from TOML files ([`Scene::load`], format in docs/scene-files.md and [`parse`]), from a
//! bare mesh ([`Scene::from_mesh`]: auto-framed and lit by [`default_lights`]), or from the
//! built-in demo ([`Scene::demo`]). Every value has been checked by the time a `Scene`
//! exists, so renderers never see NaNs, zero-length directions or impossible attenuation.

pub(crate) mod check;
pub(crate) mod color;
pub(crate) mod error;
pub(crate) mod in_view;
pub(crate) mod keys;
pub(crate) mod locate;
pub(crate) mod parse;
pub(crate) mod schema;
pub(crate) mod sections;

pub use error::{ColorModelError, KeyError, VertexColorsError};
pub use in_view::{NothingInView, nothing_in_view};
pub use keys::{MeshCache, SceneKey};
pub use parse::{DEFAULT_SIZE, parse, parse_with_base};

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3, Vec4};

use crate::camera::Camera;
use crate::error::Result;
use crate::mesh::Mesh;
use crate::shading::light::{Light, LightKind, LightSpectra};
use crate::shading::material::{Material, MaterialSpectra, VertexColor};
use crate::shading::{ColorModel, Shading};
use crate::spectral::Spectrum;

/// The built-in demo scene: the lecture's three materials side by side.
pub const DEMO_TOML: &str = include_str!("demo.toml");

/// Everything a renderer needs to draw one image.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Size, samples, background and colour encoding of the output.
    pub image: ImageSettings,
    /// The view; [`Scene::set_camera`] changes it (and turns a camera-fixed light rig with it).
    pub camera: Camera,
    /// Interpolation, specular model, viewer, faces, terms and the colour model.
    pub shading: Shading,
    /// `I_La`, the global ambient intensity (in a spectral scene its colour on a white
    /// diffuser).
    pub ambient: Vec3,
    /// `I_La` as a spectrum: `Some` exactly when the scene is spectral
    /// (`shading.color_model`), as are every material's and light's `spectra`
    /// ([`Scene::set_color_model`] keeps them so).
    pub ambient_spectrum: Option<Arc<Spectrum>>,
    /// Summed in order, in world space.
    pub lights: Vec<Light>,
    /// Where the lights come from: the scene's own, or the default rig fixed to the camera.
    pub light_rig: LightRig,
    /// Every material an object uses; [`Object::materials`] indexes this.
    pub materials: Vec<Material>,
    /// Drawn in order; each places one mesh in the world.
    pub objects: Vec<Object>,
    /// Things that are not errors but that a user should hear about (an unresolved
    /// `usemtl`, a missing MTL file).
    pub warnings: Vec<String>,
    /// The files its meshes were read from (each mesh file and an OBJ's MTL files), so that
    /// a job can refuse to write over them.
    pub files: Vec<PathBuf>,
}

/// Where a scene's lights come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightRig {
    /// `[[lights]]` as written, fixed in the world.
    Scene,
    /// The scene names no lights: [`default_lights`], fixed to the camera, so they turn with
    /// every view ([`Scene::set_camera`]).
    Camera,
}

/// The output image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageSettings {
    /// Pixels, at least 1.
    pub width: u32,
    /// Pixels, at least 1.
    pub height: u32,
    /// 1 or 4 samples per pixel.
    pub samples: u32,
    /// Clear colour, linear RGBA (encoded like every other colour).
    pub background: Vec4,
    /// How shaded values become 8-bit pixels (EXR output is always linear).
    pub color: ColorEncoding,
}

impl ImageSettings {
    /// Whether the background is (partly) transparent: then the frame's alpha is coverage
    /// and its colour is straight, not premultiplied ([`ImageSettings::clear_color`]).
    pub fn transparent(&self) -> bool {
        self.background.w < 1.0
    }

    /// The value the colour target is cleared to: the background premultiplied by its alpha,
    /// so that a 4-sample resolve averages premultiplied colours; the frame is then turned
    /// back to straight alpha (`crate::frame::attachments::ColorFormat::unpremultiply`). An opaque
    /// background is cleared to as it is.
    pub fn clear_color(&self) -> Vec4 {
        if self.transparent() {
            (self.background.truncate() * self.background.w).extend(self.background.w)
        } else {
            self.background
        }
    }
}

/// How computed values become 8-bit pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorEncoding {
    /// Values are linear; the sRGB curve encodes them on output (an `_SRGB` attachment).
    Srgb,
    /// Values are written as computed, as OpenGL 1.x did (a `_UNORM` attachment).
    Linear,
}

/// One mesh placed in the world.
#[derive(Debug, Clone)]
pub struct Object {
    /// Object-space geometry, shared between objects that load the same file with the same
    /// options.
    pub mesh: Arc<Mesh>,
    /// Object space → world space.
    pub transform: Transform,
    /// One entry per [`Mesh::groups`]: the index into [`Scene::materials`] it is drawn with;
    /// shared, like the mesh, between the objects that draw it with the same materials.
    pub materials: Arc<[usize]>,
}

/// Object → world: scale, then rotate about x, then y, then z (degrees), then translate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// World-space offset, scene units, applied last.
    pub translate: Vec3,
    /// Degrees about x, then y, then z (right-handed), applied after scale.
    pub rotate_degrees: Vec3,
    /// Per-axis factor, non-zero; negative mirrors (triangles are then re-wound).
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform { translate: Vec3::ZERO, rotate_degrees: Vec3::ZERO, scale: Vec3::ONE }
    }
}

impl Transform {
    /// The model matrix `T · Rz · Ry · Rx · S`.
    pub fn matrix(&self) -> Mat4 {
        let r = self.rotate_degrees;
        Mat4::from_translation(self.translate)
            * Mat4::from_rotation_z(r.z.to_radians())
            * Mat4::from_rotation_y(r.y.to_radians())
            * Mat4::from_rotation_x(r.x.to_radians())
            * Mat4::from_scale(self.scale)
    }

    /// The normal matrix: the inverse transpose of the model matrix's upper 3×3, so that
    /// normals stay perpendicular to surfaces under non-uniform scale.
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.matrix()).inverse().transpose()
    }

    /// Whether the transform mirrors (negative determinant): such objects have their
    /// triangles re-wound for rasterisation so that outside faces stay front-facing.
    pub fn mirrors(&self) -> bool {
        self.scale.x * self.scale.y * self.scale.z < 0.0
    }
}

impl Scene {
    /// Loads a TOML scene file; meshes are resolved relative to its directory.
    pub fn load(path: &Path) -> Result<Scene> {
        Scene::load_sized(path, None)
    }

    /// Loads a TOML scene file at `size` instead of its `[image]` size, if given.
    pub fn load_sized(path: &Path, size: Option<(u32, u32)>) -> Result<Scene> {
        let text =
            std::fs::read_to_string(path).map_err(|e| crate::error::InputError::cannot_read(path, &e))?;
        let options = parse::ParseOptions { base: path.parent(), size, ..Default::default() };
        parse::parse_with(&text, Some(path), &options)
    }

    /// The built-in demo scene.
    pub fn demo() -> Scene {
        Scene::demo_sized(None)
    }

    /// The built-in demo scene at `size` instead of its own, if given.
    pub fn demo_sized(size: Option<(u32, u32)>) -> Scene {
        parse::parse_with(DEMO_TOML, None, &parse::ParseOptions { size, ..Default::default() })
            .expect("the built-in demo scene is valid")
    }

    /// A scene of one mesh (OBJ path or built-in name), auto-framed and lit by
    /// [`default_lights`], at `width`×`height`.
    pub fn from_mesh(mesh: &str, width: u32, height: u32) -> Result<Scene> {
        // The mesh path is relative to the working directory, like any command-line path.
        parse::mesh_scene(mesh, (width, height), &parse::ParseOptions::default()).map(|p| p.scene)
    }

    /// Looks through `camera`; the default light rig, if the scene has it, turns with it.
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
        if self.light_rig == LightRig::Camera {
            self.lights = default_lights(&self.camera);
            if self.shading.color_model == ColorModel::Spectral {
                for light in &mut self.lights {
                    let spectra = LightSpectra::from_rgb(light).expect("the rig's intensities are valid");
                    light.spectra = Some(Arc::new(spectra));
                }
            }
        }
    }

    /// Turns the scene to colour model `model`. To RGB: each value keeps its colour (the RGB
    /// fields) and loses its spectrum, so two metamers become the same colour. To spectral:
    /// each RGB value without a spectrum is upsampled ([`MaterialSpectra::from_rgb`],
    /// [`LightSpectra::from_rgb`]); fails where a value cannot be (a negative MTL colour) or
    /// where a mesh's vertex colours would be used ([`Scene::check_spectral`]).
    pub fn set_color_model(&mut self, model: ColorModel) -> std::result::Result<(), ColorModelError> {
        match model {
            ColorModel::Rgb => {
                self.shading.color_model = model;
                self.ambient_spectrum = None;
                self.materials.iter_mut().for_each(|m| m.spectra = None);
                self.lights.iter_mut().for_each(|l| l.spectra = None);
            }
            ColorModel::Spectral => {
                // Into a copy (meshes are shared), so that a failure leaves the scene as it was.
                let mut next = self.clone();
                next.shading.color_model = model;
                if next.ambient_spectrum.is_none() {
                    let s = Spectrum::emission_from_rgb(next.ambient).map_err(ColorModelError::Ambient)?;
                    next.ambient_spectrum = Some(Arc::new(s));
                }
                for m in next.materials.iter_mut().filter(|m| m.spectra.is_none()) {
                    let spectra = MaterialSpectra::from_rgb(m)
                        .map_err(|source| ColorModelError::Material { name: m.name.clone(), source })?;
                    m.spectra = Some(Arc::new(spectra));
                }
                for (j, l) in next.lights.iter_mut().enumerate().filter(|(_, l)| l.spectra.is_none()) {
                    let spectra = LightSpectra::from_rgb(l)
                        .map_err(|source| ColorModelError::Light { index: j, source })?;
                    l.spectra = Some(Arc::new(spectra));
                }
                next.check_spectral()?;
                *self = next;
            }
        }
        Ok(())
    }

    /// In a spectral scene, that no draw uses its mesh's vertex colours: an RGB colour per
    /// vertex is no spectrum, and upsampling it per fragment would be neither cheap nor the
    /// equation per wavelength. The error names the object (its index) and what to do.
    pub fn check_spectral(&self) -> std::result::Result<(), VertexColorsError> {
        if self.shading.color_model != ColorModel::Spectral {
            return Ok(());
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.mesh.colors.is_none() {
                continue;
            }
            let using = o
                .materials
                .iter()
                .map(|&m| &self.materials[m])
                .find(|m| m.vertex_color != VertexColor::Ignore);
            if let Some(m) = using {
                return Err(VertexColorsError {
                    object: i,
                    mesh: o.mesh.name.clone(),
                    material: m.name.clone(),
                });
            }
        }
        Ok(())
    }

    /// Bounding sphere of every object in world space.
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        crate::mesh::bounding_sphere(self.objects.iter().flat_map(|o| {
            let m = o.transform.matrix();
            o.mesh.positions.iter().map(move |&p| m.transform_point3(p))
        }))
    }

    /// `width / height`.
    pub fn aspect(&self) -> f32 {
        self.image.width as f32 / self.image.height as f32
    }

    /// Total triangles over all objects.
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }
}

/// The light rig of a scene that names none: a key light from the upper left and a dimmer
/// fill from the right, both directional and fixed relative to the camera, so a model is
/// never black from any view. Key: intensity 0.9 from (−1, 1.2, 0.6) in camera space (left,
/// up, towards the viewer); fill: 0.25 from (1, −0.3, 0.8).
pub fn default_lights(camera: &Camera) -> Vec<Light> {
    // The camera's own axes. For a look-at camera these are bit for bit the rig's axes before
    // cameras had orientations: `back = (eye − target).normalize()`, `right = up.cross(back)
    // .normalize()` with the given up, `up = back.cross(right)` (the negations are exact).
    let orientation = camera.orientation();
    let (right, up, back) = (orientation.x_axis, orientation.y_axis, orientation.z_axis);
    let from_camera = |x: f32, y: f32, z: f32| (x * right + y * up + z * back).normalize();
    let directional = |towards_light: Vec3, intensity: f32| {
        Light::new(LightKind::Directional { direction: -towards_light }, Vec3::splat(intensity))
    };
    vec![directional(from_camera(-1.0, 1.2, 0.6), 0.9), directional(from_camera(1.0, -0.3, 0.8), 0.25)]
}
