//! Materials: the coefficients `k_e`, `k_a`, `k_d`, `k_s`, `n_s` of the shading model, the
//! lecture's presets, and the mapping from Wavefront MTL.

use std::sync::Arc;

use glam::Vec3;

use crate::spectral::{Spectrum, SpectrumError};

/// The coefficients of one surface, per RGB channel, and in a spectral scene per wavelength too.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name, for messages (`[materials.NAME]`, an MTL `newmtl`).
    pub name: String,
    /// `k_e`, light the surface emits.
    pub emissive: Vec3,
    /// `k_a`, reflectance for ambient light.
    pub ambient: Vec3,
    /// `k_d`, Lambertian reflectance.
    pub diffuse: Vec3,
    /// `k_s`, specular reflectance.
    pub specular: Vec3,
    /// `n_s >= 0`, the specular exponent; 0 makes `S_j = 1`.
    pub shininess: f32,
    /// What a mesh's vertex colours ([`crate::mesh::Mesh::colors`]) replace where this
    /// material draws it; a mesh without colours is drawn with the coefficients above.
    pub vertex_color: VertexColor,
    /// The coefficients as spectra: `Some` in a spectral scene (every material has them there),
    /// `None` in an RGB scene. The RGB fields above then hold each value's colour: the RGB it
    /// was given as, or a spectrum's colour under D65 (`k_e`: its colour as light), which is
    /// what the value becomes when the scene is turned to RGB
    /// ([`crate::scene::Scene::set_color_model`]).
    pub spectra: Option<Arc<MaterialSpectra>>,
}

/// A material's coefficients as functions of wavelength ([`crate::spectral`]): `k_e` a light
/// (emission), the others reflectances.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialSpectra {
    /// `k_e`, the light the surface emits.
    pub emissive: Spectrum,
    /// `k_a`.
    pub ambient: Spectrum,
    /// `k_d`.
    pub diffuse: Spectrum,
    /// `k_s`.
    pub specular: Spectrum,
}

/// One of a material's colour coefficients, as the scene keys name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coefficient {
    /// `emissive`, `k_e`.
    Emissive,
    /// `ambient`, `k_a`.
    Ambient,
    /// `diffuse`, `k_d`.
    Diffuse,
    /// `specular`, `k_s`.
    Specular,
}

impl Coefficient {
    /// All four, in the equation's order.
    pub const ALL: [Coefficient; 4] =
        [Coefficient::Emissive, Coefficient::Ambient, Coefficient::Diffuse, Coefficient::Specular];

    /// The scene key.
    pub fn key(self) -> &'static str {
        match self {
            Coefficient::Emissive => "emissive",
            Coefficient::Ambient => "ambient",
            Coefficient::Diffuse => "diffuse",
            Coefficient::Specular => "specular",
        }
    }

    /// Whether it is light (`k_e`) rather than a reflectance.
    pub fn is_emission(self) -> bool {
        self == Coefficient::Emissive
    }
}

impl MaterialSpectra {
    /// The spectrum of coefficient `c`.
    pub fn get_mut(&mut self, c: Coefficient) -> &mut Spectrum {
        match c {
            Coefficient::Emissive => &mut self.emissive,
            Coefficient::Ambient => &mut self.ambient,
            Coefficient::Diffuse => &mut self.diffuse,
            Coefficient::Specular => &mut self.specular,
        }
    }

    /// The RGB coefficients of `m` upsampled: `k_e` with [`Spectrum::emission_from_rgb`], the
    /// reflectances with [`Spectrum::reflectance_from_rgb`], so that each has its RGB as its
    /// colour (under D65).
    pub fn from_rgb(m: &Material) -> Result<MaterialSpectra, SpectrumError> {
        Ok(MaterialSpectra {
            emissive: Spectrum::emission_from_rgb(m.emissive)?,
            ambient: Spectrum::reflectance_from_rgb(m.ambient)?,
            diffuse: Spectrum::reflectance_from_rgb(m.diffuse)?,
            specular: Spectrum::reflectance_from_rgb(m.specular)?,
        })
    }
}

/// What the vertex colours `c` of a mesh that has them do (the scene key `vertex_color`).
/// The default follows OpenGL's `glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE)`.
/// Faceted lights a triangle once, at its centroid, with the mean of its three vertex colours
/// (the colour there), not the provoking vertex's as OpenGL's flat shading would.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VertexColor {
    /// `k_d = c` and `k_a = c` per vertex; `k_e`, `k_s`, `n_s` stay the material's.
    #[default]
    Diffuse,
    /// `k_e = c` per vertex, for unlit renders of the colours (with the shading terms set to
    /// `["emissive"]`, or a material whose other coefficients are 0); the rest stay.
    Emissive,
    /// The colours are not used.
    Ignore,
}

impl VertexColor {
    /// The names of the scene key's values, in the enum's order.
    pub const NAMES: [&str; 3] = ["diffuse", "emissive", "ignore"];

    /// Parses a scene key's value.
    pub fn from_name(name: &str) -> Option<VertexColor> {
        match name {
            "diffuse" => Some(VertexColor::Diffuse),
            "emissive" => Some(VertexColor::Emissive),
            "ignore" => Some(VertexColor::Ignore),
            _ => None,
        }
    }
}

/// The lecture's material table. Each is a function of a base colour `c`; every preset keeps
/// `k_a` small (0.1·c) and `k_d + k_s < 1`:
///
/// | preset    | `k_a`  | `k_d`  | `k_s`           | `n_s` |
/// |-----------|--------|--------|-----------------|-------|
/// | `metal`   | 0.1·c  | 0.2·c  | 0.7·c (coloured) | 100   |
/// | `plastic` | 0.1·c  | 0.6·c  | 0.3 (white)      | 20    |
/// | `planet`  | 0.1·c  | 0.9·c  | 0                | 0     |
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// Large `n_s`, small `k_d` and large `k_s`, both of the metal's colour.
    Metal,
    /// Medium `n_s`, medium `k_d` of the plastic's colour, medium white `k_s`.
    Plastic,
    /// `n_s = 0`, `k_s = 0`: a matte, Lambertian body.
    Planet,
}

impl Preset {
    /// Parses a preset name.
    pub fn from_name(name: &str) -> Option<Preset> {
        match name {
            "metal" => Some(Preset::Metal),
            "plastic" => Some(Preset::Plastic),
            "planet" => Some(Preset::Planet),
            _ => None,
        }
    }

    /// The preset's material for base colour `color`.
    pub fn material(self, name: &str, color: Vec3) -> Material {
        let (diffuse, specular, shininess) = match self {
            Preset::Metal => (0.2 * color, 0.7 * color, 100.0),
            Preset::Plastic => (0.6 * color, Vec3::splat(0.3), 20.0),
            Preset::Planet => (0.9 * color, Vec3::ZERO, 0.0),
        };
        Material {
            name: name.to_string(),
            emissive: Vec3::ZERO,
            ambient: 0.1 * color,
            diffuse,
            specular,
            shininess,
            vertex_color: VertexColor::default(),
            spectra: None,
        }
    }

    /// The preset's coefficients for a base colour that is a reflectance spectrum: the table's
    /// factors applied per wavelength (`k_d = 0.6·c(λ)`, ...), the white `k_s` of plastic a
    /// constant 0.3.
    pub fn spectra(self, color: &Spectrum) -> MaterialSpectra {
        let times = |f: f32| color.scaled(f).expect("the presets' factors are finite and >= 0");
        let constant = |v: f32| Spectrum::constant(v).expect("a constant >= 0");
        let (diffuse, specular) = match self {
            Preset::Metal => (times(0.2), times(0.7)),
            Preset::Plastic => (times(0.6), constant(0.3)),
            Preset::Planet => (times(0.9), Spectrum::zero()),
        };
        MaterialSpectra { emissive: Spectrum::zero(), ambient: times(0.1), diffuse, specular }
    }
}

impl Material {
    /// Sets coefficient `c` to `rgb` and, in a spectral material, to `spectrum`.
    ///
    /// # Panics
    /// If `spectrum` is given to an RGB material or missing for a spectral one (the scene's
    /// colour model decides both; `crate::scene::color`).
    pub fn set(&mut self, c: Coefficient, rgb: Vec3, spectrum: Option<Spectrum>) {
        *match c {
            Coefficient::Emissive => &mut self.emissive,
            Coefficient::Ambient => &mut self.ambient,
            Coefficient::Diffuse => &mut self.diffuse,
            Coefficient::Specular => &mut self.specular,
        } = rgb;
        match (&mut self.spectra, spectrum) {
            (Some(spectra), Some(s)) => *Arc::make_mut(spectra).get_mut(c) = s,
            (None, None) => {}
            _ => panic!("material `{}`: a spectrum for a spectral material, and only for one", self.name),
        }
    }

    /// The material of a surface with no material given: grey plastic.
    pub fn default_grey() -> Material {
        Preset::Plastic.material("default", Vec3::splat(0.8))
    }

    /// Maps a Wavefront MTL material: Ka→k_a, Kd→k_d, Ks→k_s, Ke→k_e, Ns→n_s; a missing field
    /// takes [`Material::default_grey`]'s value. `illum 0` is Kd as a constant colour (it
    /// becomes `k_e`, everything else 0), `illum 1` drops the specular term, `illum 2` and above
    /// use the full model.
    pub fn from_mtl(mtl: &tobj::Material) -> Material {
        let default = Material::default_grey();
        let rgb = |v: Option<[f32; 3]>, d: Vec3| v.map(Vec3::from_array).unwrap_or(d);
        let diffuse = rgb(mtl.diffuse, default.diffuse);
        let mut m = Material {
            name: mtl.name.clone(),
            emissive: rgb(mtl.emissive, default.emissive),
            ambient: rgb(mtl.ambient, default.ambient),
            diffuse,
            specular: rgb(mtl.specular, default.specular),
            shininess: mtl.shininess.unwrap_or(default.shininess),
            vertex_color: VertexColor::default(),
            spectra: None,
        };
        match mtl.illumination_model {
            Some(0) => {
                m.emissive = diffuse;
                m.ambient = Vec3::ZERO;
                m.diffuse = Vec3::ZERO;
                m.specular = Vec3::ZERO;
            }
            Some(1) => m.specular = Vec3::ZERO,
            _ => {}
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_keep_k_d_plus_k_s_below_one() {
        for preset in [Preset::Metal, Preset::Plastic, Preset::Planet] {
            let m = preset.material("x", Vec3::ONE);
            assert!((m.diffuse + m.specular).max_element() < 1.0, "{preset:?}");
            assert!(m.ambient.max_element() <= 0.1 + 1e-6, "{preset:?}");
        }
    }

    #[test]
    fn mtl_illum_models() {
        let mut mtl = tobj::Material {
            diffuse: Some([0.5, 0.25, 1.0]),
            specular: Some([1.0; 3]),
            illumination_model: Some(0),
            ..Default::default()
        };
        let m = Material::from_mtl(&mtl);
        assert_eq!(m.emissive, Vec3::new(0.5, 0.25, 1.0));
        assert_eq!(m.diffuse + m.ambient + m.specular, Vec3::ZERO);
        mtl.illumination_model = Some(1);
        assert_eq!(Material::from_mtl(&mtl).specular, Vec3::ZERO);
        mtl.illumination_model = Some(2);
        assert_eq!(Material::from_mtl(&mtl).specular, Vec3::ONE);
    }
}
