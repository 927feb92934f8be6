//! The scene file's schema, as serde sees it: every section and key, nothing checked beyond
//! types. Unknown keys are errors (`deny_unknown_fields`): a typo must not be ignored.
//! [`super::parse`] turns this into a checked [`super::Scene`].

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};

use crate::camera::CameraSpec;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    pub image: Option<RawImage>,
    /// `[camera]`: its keys are [`crate::camera::CameraSpec`]'s.
    pub camera: Option<CameraSpec>,
    pub shading: Option<RawShading>,
    pub ambient: Option<RawAmbient>,
    pub lights: Option<Vec<RawLight>>,
    #[serde(default)]
    pub materials: BTreeMap<String, RawMaterial>,
    #[serde(default)]
    pub objects: Vec<RawObject>,
    /// `[views]`, `[[sweep]]` and `[output]` belong to a job ([`crate::job::load()`]), which
    /// reads and checks them; a scene ignores them.
    pub views: Option<toml::Value>,
    pub sweep: Option<toml::Value>,
    pub output: Option<toml::Value>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawImage {
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub samples: Option<u32>,
    pub background: Option<Rgba>,
    pub color: Option<RawColorEncoding>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawColorEncoding {
    Srgb,
    Linear,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawShading {
    pub interpolation: Option<crate::shading::Interpolation>,
    pub specular: Option<RawSpecular>,
    pub viewer: Option<RawViewer>,
    pub two_sided: Option<bool>,
    pub cull: Option<RawCull>,
    pub terms: Option<Vec<String>>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawSpecular {
    BlinnPhong,
    Phong,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawViewer {
    Local,
    Infinite,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawCull {
    None,
    Back,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAmbient {
    pub intensity: Option<Rgb>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLight {
    pub kind: RawLightKind,
    pub direction: Option<[f32; 3]>,
    pub position: Option<[f32; 3]>,
    pub intensity: Option<Rgb>,
    pub ambient: Option<Rgb>,
    pub diffuse: Option<Rgb>,
    pub specular: Option<Rgb>,
    pub attenuation: Option<[f32; 3]>,
    pub cutoff: Option<f32>,
    pub exponent: Option<f32>,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawLightKind {
    Directional,
    Point,
    Spot,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    pub preset: Option<String>,
    pub color: Option<Rgb>,
    pub emissive: Option<Rgb>,
    pub ambient: Option<Rgb>,
    pub diffuse: Option<Rgb>,
    pub specular: Option<Rgb>,
    pub shininess: Option<f32>,
    /// `"diffuse"`, `"emissive"` or `"ignore"`: [`crate::material::VertexColor`].
    pub vertex_color: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObject {
    pub mesh: String,
    pub material: Option<String>,
    pub translate: Option<[f32; 3]>,
    pub rotate: Option<[f32; 3]>,
    pub scale: Option<Rgb>,
    pub crease_angle: Option<f32>,
    pub weld: Option<bool>,
}

/// Three numbers, or one number meaning all three (a grey, a uniform scale).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgb(pub [f32; 3]);

/// Four numbers, or three with alpha 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgba(pub [f32; 4]);

impl<'de> Deserialize<'de> for Rgb {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_any(NumbersVisitor { allowed: &[1, 3] })?;
        Ok(Rgb(if v.len() == 1 { [v[0]; 3] } else { [v[0], v[1], v[2]] }))
    }
}

impl<'de> Deserialize<'de> for Rgba {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_seq(NumbersVisitor { allowed: &[3, 4] })?;
        Ok(Rgba([v[0], v[1], v[2], v.get(3).copied().unwrap_or(1.0)]))
    }
}

/// Accepts a number or an array of numbers whose length is in `allowed` (1 = a bare number).
struct NumbersVisitor {
    allowed: &'static [usize],
}

impl NumbersVisitor {
    fn expected(&self) -> String {
        let lengths: Vec<String> = self.allowed.iter().filter(|&&n| n > 1).map(|n| n.to_string()).collect();
        let array = format!("an array of {} numbers", lengths.join(" or "));
        if self.allowed.contains(&1) { format!("a number or {array}") } else { array }
    }
}

impl<'de> Visitor<'de> for NumbersVisitor {
    type Value = Vec<f32>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.expected())
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        if self.allowed.contains(&1) {
            Ok(vec![v as f32])
        } else {
            Err(E::invalid_type(de::Unexpected::Float(v), &self))
        }
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        if self.allowed.contains(&1) {
            Ok(vec![v as f32])
        } else {
            Err(E::invalid_type(de::Unexpected::Signed(v), &self))
        }
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        self.visit_i64(v.min(i64::MAX as u64) as i64)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut values = Vec::new();
        while let Some(v) = seq.next_element::<f32>()? {
            values.push(v);
        }
        if values.len() > 1 && self.allowed.contains(&values.len()) {
            Ok(values)
        } else {
            Err(de::Error::invalid_length(values.len(), &self))
        }
    }
}
