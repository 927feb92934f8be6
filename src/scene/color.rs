//! Colour values of a scene file ([`RawColor`]) checked and turned into what the equation reads:
//! the RGB a value is in an RGB scene, and in a spectral one its spectrum as well.
//!
//! Which forms a key takes depends on its [`Role`]:
//!
//! | form                               | reflectance (`k_a`, `k_d`, `k_s`, `color`) | light (`k_e`, `I_La`, `I_a,j`, `I_d,j`, `I_s,j`) |
//! |------------------------------------|-----------------------|----------------------------|
//! | `0.8`, `[r, g, b]`                 | [`Spectrum::reflectance_from_rgb`] | [`Spectrum::emission_from_rgb`] |
//! | `{ spectrum = [[nm, v], ...] }`    | yes                   | yes                        |
//! | `{ colorchecker = "dark skin" }`   | yes                   | no                         |
//! | `{ illuminant = "D65" }`           | no                    | yes                        |
//! | `{ blackbody = 2856.0 }`           | no                    | yes                        |
//!
//! each table with an optional `scale`. In an RGB scene only the first row is allowed (a table
//! needs `[shading] color_model = "spectral"`). Both the scene file's parser and the sweeps of a
//! job ([`super::keys`]) come through here.

use std::sync::LazyLock;

use glam::Vec3;

use super::check;
use super::schema::{RawColor, RawSpectrum, Rgb};
use crate::shading::ColorModel;
use crate::spectral::{self, Spectrum};

/// What a colour key describes, which decides the forms it takes and how RGB is upsampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A coefficient of a surface: `k_a`, `k_d`, `k_s` and a preset's `color`.
    Reflectance,
    /// Light: `k_e`, `I_La` and a light's intensities.
    Emission,
}

/// A checked colour value: its RGB, and in a spectral scene its spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct Color {
    /// As given, for an RGB value; a spectrum's colour (under D65, for a reflectance), for a
    /// spectrum.
    pub rgb: Vec3,
    /// `Some` exactly in a spectral scene.
    pub spectrum: Option<Spectrum>,
}

/// What is wrong with a colour value, and where inside it (`spectrum[2]`, `illuminant`), for the
/// caller to append to the key's path.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorError {
    /// Keys below the value's own, `["spectrum", "2"]` for its third sample; empty for the value.
    pub inner: Vec<InnerKey>,
    /// What is wrong, in words.
    pub message: String,
}

/// One step below a colour value's key.
#[derive(Debug, Clone, PartialEq)]
pub enum InnerKey {
    /// A key of the table.
    Key(&'static str),
    /// An index into its `spectrum` array.
    Index(usize),
}

impl ColorError {
    fn at(inner: Vec<InnerKey>, message: impl std::fmt::Display) -> ColorError {
        ColorError { inner, message: message.to_string() }
    }

    /// `message`, with the inner keys in front where there are any (`spectrum[2]: ...`): for
    /// callers that have no file to point into (a sweep's value).
    pub fn describe(&self) -> String {
        let mut at = String::new();
        for k in &self.inner {
            match k {
                InnerKey::Key(k) if at.is_empty() => at.push_str(k),
                InnerKey::Key(k) => at.push_str(&format!(".{k}")),
                InnerKey::Index(i) => at.push_str(&format!("[{i}]")),
            }
        }
        if at.is_empty() { self.message.clone() } else { format!("{at}: {}", self.message) }
    }
}

/// Normalised D65, the light a reflectance's RGB is its colour under.
static D65: LazyLock<Spectrum> = LazyLock::new(|| Spectrum::illuminant("D65").expect("D65 is in the table"));

/// `raw` checked and resolved as a `role` value of a scene in `model`.
pub fn resolve(raw: &RawColor, role: Role, model: ColorModel) -> Result<Color, ColorError> {
    match raw {
        RawColor::Rgb(Rgb(c)) => {
            let rgb = check::rgb(*c).map_err(|m| ColorError::at(Vec::new(), m))?;
            from_rgb(rgb, role, model).map_err(|m| ColorError::at(Vec::new(), m))
        }
        RawColor::Spectrum(table) => {
            if model == ColorModel::Rgb {
                let message = format!(
                    "{} is a spectrum, which needs `[shading] color_model = \"spectral\"` (this scene's \
                     colour model is RGB: give a number or [r, g, b])",
                    table.form()
                );
                return Err(ColorError::at(Vec::new(), message));
            }
            let spectrum = spectrum(table, role)?;
            Ok(Color { rgb: colour_of(&spectrum, role), spectrum: Some(spectrum) })
        }
    }
}

/// The checked RGB `rgb` as a `role` value of a scene in `model` (upsampled in a spectral one).
pub fn from_rgb(rgb: Vec3, role: Role, model: ColorModel) -> Result<Color, spectral::SpectrumError> {
    let spectrum = match model {
        ColorModel::Rgb => None,
        ColorModel::Spectral => Some(upsample(rgb, role)?),
    };
    Ok(Color { rgb, spectrum })
}

/// `rgb` as a spectrum of `role`: a reflectance, or that times normalised D65.
pub fn upsample(rgb: Vec3, role: Role) -> Result<Spectrum, spectral::SpectrumError> {
    match role {
        Role::Reflectance => Spectrum::reflectance_from_rgb(rgb),
        Role::Emission => Spectrum::emission_from_rgb(rgb),
    }
}

/// The linear sRGB that stands for `spectrum` in the RGB fields: a reflectance's colour under
/// D65, a light's colour on a white diffuser.
pub fn colour_of(spectrum: &Spectrum, role: Role) -> Vec3 {
    match role {
        Role::Reflectance => spectral::product_rgb(spectrum, &D65),
        Role::Emission => spectral::emission_rgb(spectrum),
    }
}

impl RawSpectrum {
    /// The forms it gives, by key, in the table's order of [`RawSpectrum`].
    fn kinds(&self) -> Vec<&'static str> {
        let given = [
            ("spectrum", self.spectrum.is_some()),
            ("illuminant", self.illuminant.is_some()),
            ("blackbody", self.blackbody.is_some()),
            ("colorchecker", self.colorchecker.is_some()),
        ];
        given.iter().filter(|(_, g)| *g).map(|(k, _)| *k).collect()
    }

    /// How the table reads in a message: `{ illuminant = "A" }`, `{ spectrum = [...] }`.
    fn form(&self) -> String {
        let value = match (&self.spectrum, &self.illuminant, self.blackbody, &self.colorchecker) {
            (Some(_), ..) => "spectrum = [...]".to_string(),
            (_, Some(name), ..) => format!("illuminant = \"{name}\""),
            (_, _, Some(k), _) => format!("blackbody = {k}"),
            (.., Some(name)) => format!("colorchecker = \"{name}\""),
            _ => "scale = ...".to_string(),
        };
        format!("`{{ {value} }}`")
    }
}

/// The spectrum `table` describes, checked against `role`.
fn spectrum(table: &RawSpectrum, role: Role) -> Result<Spectrum, ColorError> {
    let kinds = table.kinds();
    let kind = match kinds.as_slice() {
        [kind] => *kind,
        [] => {
            return Err(ColorError::at(
                Vec::new(),
                "a spectrum table gives one of `spectrum`, `illuminant`, `blackbody`, `colorchecker`",
            ));
        }
        [_, second, ..] => {
            let message = format!("gives both `{}` and `{second}`: a spectrum table gives one", kinds[0]);
            return Err(ColorError::at(vec![InnerKey::Key(second)], message));
        }
    };
    let allowed: &[&str] = match role {
        Role::Reflectance => &["spectrum", "colorchecker"],
        Role::Emission => &["spectrum", "illuminant", "blackbody"],
    };
    if !allowed.contains(&kind) {
        let message = match role {
            Role::Reflectance => format!(
                "`{kind}` describes a light; a reflectance (k_a, k_d, k_s, color) takes a number, [r, g, b], \
                 {{ spectrum = ... }} or {{ colorchecker = ... }}"
            ),
            Role::Emission => format!(
                "`{kind}` describes a reflectance; a light (intensity, I_La, k_e) takes a number, [r, g, b], \
                 {{ spectrum = ... }}, {{ illuminant = ... }} or {{ blackbody = ... }}"
            ),
        };
        return Err(ColorError::at(vec![InnerKey::Key(kind)], message));
    }
    let err = |e: spectral::SpectrumError, inner: Vec<InnerKey>| ColorError::at(inner, e.to_string());
    let key = vec![InnerKey::Key(kind)];
    let s = if let Some(samples) = &table.spectrum {
        Spectrum::tabulated(samples).map_err(|e| {
            let index = match e {
                spectral::SpectrumError::WavelengthNotFinite { index, .. }
                | spectral::SpectrumError::WavelengthNotIncreasing { index, .. }
                | spectral::SpectrumError::BadValue { index, .. } => Some(index),
                _ => None,
            };
            let mut inner = key.clone();
            inner.extend(index.map(InnerKey::Index));
            err(e, inner)
        })?
    } else if let Some(name) = &table.illuminant {
        Spectrum::illuminant(name).map_err(|e| err(e, key.clone()))?
    } else if let Some(kelvin) = table.blackbody {
        Spectrum::blackbody(kelvin).map_err(|e| err(e, key.clone()))?
    } else {
        let name = table.colorchecker.as_deref().expect("one kind is given");
        Spectrum::colorchecker(name).map_err(|e| err(e, key.clone()))?
    };
    match table.scale {
        Some(f) => s.scaled(f).map_err(|e| err(e, vec![InnerKey::Key("scale")])),
        None => Ok(s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(text: &str) -> RawColor {
        #[derive(serde::Deserialize)]
        struct V {
            v: RawColor,
        }
        toml::from_str::<V>(&format!("v = {text}")).unwrap().v
    }

    fn spectral(text: &str, role: Role) -> Result<Color, ColorError> {
        resolve(&raw(text), role, ColorModel::Spectral)
    }

    #[test]
    fn rgb_scenes_take_numbers_and_refuse_tables() {
        let c = resolve(&raw("[0.1, 0.2, 0.3]"), Role::Reflectance, ColorModel::Rgb).unwrap();
        assert_eq!(c, Color { rgb: Vec3::new(0.1, 0.2, 0.3), spectrum: None });
        let e = resolve(&raw("{ illuminant = \"A\", scale = 0.8 }"), Role::Emission, ColorModel::Rgb);
        let message = e.unwrap_err().message;
        assert!(
            message.starts_with("`{ illuminant = \"A\" }` is a spectrum, which needs `[shading]"),
            "{message}"
        );
    }

    #[test]
    fn spectral_scenes_upsample_rgb_and_read_every_form() {
        let c = spectral("0.5", Role::Reflectance).unwrap();
        assert_eq!(c.spectrum, Some(Spectrum::constant(0.5).unwrap()));
        let light = spectral("2", Role::Emission).unwrap();
        assert_eq!(light.spectrum, Some(D65.scaled(2.0).unwrap()));
        let a = spectral("{ illuminant = \"A\", scale = 0.8 }", Role::Emission).unwrap();
        assert_eq!(a.spectrum, Some(Spectrum::illuminant("A").unwrap().scaled(0.8).unwrap()));
        assert!((a.rgb - spectral::emission_rgb(a.spectrum.as_ref().unwrap())).length() == 0.0);
        let patch = spectral("{ colorchecker = \"dark skin\" }", Role::Reflectance).unwrap();
        assert!(patch.rgb.x > patch.rgb.z, "dark skin is reddish: {}", patch.rgb);
        let table = spectral("{ spectrum = [[400, 0.2], [700, 0.6]] }", Role::Reflectance).unwrap();
        assert_eq!(table.spectrum.unwrap().value_at(550.0), 0.4);
        assert!(spectral("{ blackbody = 2856 }", Role::Emission).is_ok());
    }

    #[test]
    fn bad_tables_name_the_inner_key() {
        let cases = [
            ("{ spectrum = [[500, 1]] }", Role::Emission, "spectrum", "at least 2"),
            ("{ spectrum = [[500, 1], [400, 1]] }", Role::Emission, "spectrum[1]", "does not increase"),
            ("{ spectrum = [[400, 1], [500, -1]] }", Role::Reflectance, "spectrum[1]", "value -1"),
            ("{ illuminant = \"D66\" }", Role::Emission, "illuminant", "unknown illuminant `D66`"),
            ("{ colorchecker = \"teal\" }", Role::Reflectance, "colorchecker", "unknown ColorChecker patch"),
            ("{ illuminant = \"A\" }", Role::Reflectance, "illuminant", "describes a light"),
            ("{ blackbody = 3000 }", Role::Reflectance, "blackbody", "describes a light"),
            ("{ colorchecker = \"orange\" }", Role::Emission, "colorchecker", "describes a reflectance"),
            ("{ illuminant = \"A\", blackbody = 3000 }", Role::Emission, "blackbody", "gives both"),
            ("{ scale = 2 }", Role::Emission, "", "gives one of"),
            ("{ illuminant = \"A\", scale = -1 }", Role::Emission, "scale", "scale -1"),
            ("[0.5, -1, 0]", Role::Emission, "", ">= 0"),
        ];
        for (text, role, at, needle) in cases {
            let e = spectral(text, role).unwrap_err();
            let described = e.describe();
            assert!(
                described.starts_with(&format!("{at}{}", if at.is_empty() { "" } else { ": " })),
                "{text}: {described}"
            );
            assert!(e.message.contains(needle), "{text}: {described}");
        }
    }

    #[test]
    fn an_unknown_key_in_a_table_is_a_syntax_error() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct V {
            v: RawColor,
        }
        let e = toml::from_str::<V>("v = { illuminat = \"A\" }").unwrap_err();
        assert!(e.message().contains("unknown field `illuminat`"), "{e}");
        let e = toml::from_str::<V>("v = \"red\"").unwrap_err();
        assert!(e.message().contains("a spectrum table"), "{e}");
    }
}
