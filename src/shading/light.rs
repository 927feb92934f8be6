//! Lights: directional, point and spot, with OpenGL's per-light ambient, diffuse and specular
//! intensities and distance attenuation `1/(a + b·d + c·d²)`.

use std::sync::Arc;

use glam::Vec3;

use crate::spectral::{Spectrum, SpectrumError};

/// What kind of light, with the geometry that kind needs. All in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// Light from infinitely far away, travelling along the unit vector `direction`.
    Directional {
        /// Unit vector, world space: the way the light travels (from the light to the scene).
        direction: Vec3,
    },
    /// Light from `position` in all directions.
    Point {
        /// World space, scene units.
        position: Vec3,
    },
    /// Light from `position` in a cone about the unit axis `direction`.
    Spot {
        /// The cone's apex, world space, scene units.
        position: Vec3,
        /// Unit vector, world space: the cone's axis, pointing away from the light.
        direction: Vec3,
        /// Its half angle and falloff exponent.
        cone: SpotCone,
    },
}

/// One light.
#[derive(Debug, Clone, PartialEq)]
pub struct Light {
    /// Kind and geometry.
    pub kind: LightKind,
    /// `I_a,j`: the light's ambient intensity (default 0).
    pub ambient: Vec3,
    /// `I_d,j`: the light's diffuse intensity (default: the light's `intensity`).
    pub diffuse: Vec3,
    /// `I_s,j`: the light's specular intensity (default: the light's `intensity`).
    pub specular: Vec3,
    /// `f_att`'s coefficients. Every light has them, as in OpenGL; directional lights ignore
    /// them (`f_att = 1`).
    pub attenuation: Attenuation,
    /// The intensities as spectra: `Some` in a spectral scene (every light has them there),
    /// `None` in an RGB scene. The RGB fields above then hold each intensity's colour on a
    /// white diffuser (as given, for an RGB value).
    pub spectra: Option<Arc<LightSpectra>>,
}

/// A light's intensities as functions of wavelength ([`crate::spectral`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LightSpectra {
    /// `I_a,j`.
    pub ambient: Spectrum,
    /// `I_d,j`.
    pub diffuse: Spectrum,
    /// `I_s,j`.
    pub specular: Spectrum,
}

/// One of a light's intensities, as the scene keys name them (`intensity` sets the last two).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Intensity {
    /// `ambient`, `I_a,j`.
    Ambient,
    /// `diffuse`, `I_d,j`.
    Diffuse,
    /// `specular`, `I_s,j`.
    Specular,
}

impl LightSpectra {
    /// The RGB intensities of `light` upsampled ([`Spectrum::emission_from_rgb`]), so that each
    /// lights a white diffuser with its RGB.
    pub fn from_rgb(light: &Light) -> Result<LightSpectra, SpectrumError> {
        Ok(LightSpectra {
            ambient: Spectrum::emission_from_rgb(light.ambient)?,
            diffuse: Spectrum::emission_from_rgb(light.diffuse)?,
            specular: Spectrum::emission_from_rgb(light.specular)?,
        })
    }
}

/// The coefficients of `f_att = 1/(a + b·d + c·d²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attenuation {
    /// Constant term, `> 0` (1 for no attenuation).
    pub a: f32,
    /// Linear term, per scene unit of distance `d` from the light.
    pub b: f32,
    /// Quadratic term, per scene unit squared.
    pub c: f32,
}

/// A spot light's cone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpotCone {
    /// Half angle of the cone, degrees, in 0..=90.
    pub cutoff_degrees: f32,
    /// `cos(cutoff)`, computed once so that every renderer compares against the same value.
    pub cos_cutoff: f32,
    /// `e` of `max(-L·D, 0)^e`.
    pub exponent: f32,
}

impl Attenuation {
    /// No attenuation: `1/(1 + 0·d + 0·d²)`.
    pub const NONE: Attenuation = Attenuation { a: 1.0, b: 0.0, c: 0.0 };

    /// Checks that `a + b·d + c·d²` is positive for every distance `d >= 0`, so `f_att` is
    /// finite and positive everywhere; the error says where it is not.
    pub fn check(&self) -> Result<(), AttenuationError> {
        let Attenuation { a, b, c } = *self;
        if ![a, b, c].iter().all(|k| k.is_finite()) {
            return Err(AttenuationError::NotFinite);
        }
        if a <= 0.0 {
            return Err(AttenuationError::AtZero { a });
        }
        if c < 0.0 {
            return Err(AttenuationError::NegativeC);
        }
        if c == 0.0 {
            if b < 0.0 {
                return Err(AttenuationError::LinearZero { d: a / -b });
            }
            return Ok(());
        }
        // c > 0: the minimum over d >= 0 is at d* = -b / 2c when b < 0.
        if b < 0.0 {
            let d = -b / (2.0 * c);
            let min = a + b * d + c * d * d;
            if min <= 0.0 {
                return Err(AttenuationError::Minimum { min, d });
            }
        }
        Ok(())
    }
}

/// Why `a + b·d + c·d²` is not positive for every distance ([`Attenuation::check`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum AttenuationError {
    /// A coefficient is infinite or NaN.
    #[error("attenuation coefficients must be finite")]
    NotFinite,
    /// `a <= 0`: the value at `d = 0`.
    #[error("a + b·d + c·d² is {a} at d = 0; `a` must be positive")]
    AtZero {
        /// The constant coefficient.
        a: f32,
    },
    /// `c < 0`: negative far away.
    #[error("c < 0 makes a + b·d + c·d² negative at large distances")]
    NegativeC,
    /// `c = 0, b < 0`: the line reaches zero.
    #[error("a + b·d is zero at d = {d}")]
    LinearZero {
        /// Where.
        d: f32,
    },
    /// `c > 0`: the parabola's minimum is not positive.
    #[error("a + b·d + c·d² is {min} at d = {d}")]
    Minimum {
        /// The minimum.
        min: f32,
        /// Where it is.
        d: f32,
    },
}

impl SpotCone {
    /// A cone of half angle `cutoff_degrees` (0..=90) and exponent `exponent` (>= 0).
    pub fn new(cutoff_degrees: f32, exponent: f32) -> SpotCone {
        SpotCone { cutoff_degrees, cos_cutoff: cutoff_degrees.to_radians().cos(), exponent }
    }
}

impl Light {
    /// A light whose ambient is 0 and whose diffuse and specular intensities are `intensity`.
    pub fn new(kind: LightKind, intensity: Vec3) -> Light {
        Light {
            kind,
            ambient: Vec3::ZERO,
            diffuse: intensity,
            specular: intensity,
            attenuation: Attenuation::NONE,
            spectra: None,
        }
    }

    /// Sets intensity `which` to `rgb` and, in a spectral light, to `spectrum`.
    ///
    /// # Panics
    /// If `spectrum` is given to an RGB light or missing for a spectral one (the scene's colour
    /// model decides both).
    pub fn set(&mut self, which: Intensity, rgb: Vec3, spectrum: Option<Spectrum>) {
        *match which {
            Intensity::Ambient => &mut self.ambient,
            Intensity::Diffuse => &mut self.diffuse,
            Intensity::Specular => &mut self.specular,
        } = rgb;
        match (&mut self.spectra, spectrum) {
            (Some(spectra), Some(s)) => {
                let spectra = Arc::make_mut(spectra);
                *match which {
                    Intensity::Ambient => &mut spectra.ambient,
                    Intensity::Diffuse => &mut spectra.diffuse,
                    Intensity::Specular => &mut spectra.specular,
                } = s;
            }
            (None, None) => {}
            _ => panic!("a spectrum for a spectral light, and only for one"),
        }
    }

    /// Whether the light has an ambient intensity `I_a,j` (the shaders read `k_a·I_a,j` only
    /// for those): by its spectrum where it has one, whose colour may be 0 where it is not.
    pub fn has_ambient(&self) -> bool {
        match &self.spectra {
            Some(s) => s.ambient.samples().iter().any(|&v| v != 0.0),
            None => self.ambient != Vec3::ZERO,
        }
    }

    /// The light's position, for point and spot lights.
    pub fn position(&self) -> Option<Vec3> {
        match self.kind {
            LightKind::Directional { .. } => None,
            LightKind::Point { position, .. } | LightKind::Spot { position, .. } => Some(position),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn att(a: f32, b: f32, c: f32) -> Attenuation {
        Attenuation { a, b, c }
    }

    #[test]
    fn attenuation_must_stay_positive_at_every_distance() {
        assert!(att(1.0, 0.0, 0.0).check().is_ok());
        assert!(att(1.0, 0.5, 0.25).check().is_ok());
        assert!(att(1.0, -1.0, 1.0).check().is_ok()); // 1 - d + d² > 0 everywhere
        assert!(att(0.0, 1.0, 0.0).check().is_err()); // zero at d = 0
        assert!(att(1.0, -0.5, 0.0).check().is_err()); // zero at d = 2
        assert!(att(1.0, -3.0, 1.0).check().is_err()); // negative near d = 1.5
        assert!(att(1.0, 0.0, -0.1).check().is_err());
        assert!(att(f32::NAN, 0.0, 0.0).check().is_err());
    }
}
