//! How to shade, apart from the equation itself ([`crate::shading`]): where it is evaluated
//! ([`Interpolation`]), which specular factor and view vector, which faces and terms, the
//! colour model, and what a vertex colour replaces — the options a scene file's `[shading]`
//! and its materials choose, and the `TERM_*`, `FLAG_*` and `VERTEX_COLOR_*` bits the shaders
//! read of them.

use crate::shading::defines::{
    FLAG_SPECULAR_PHONG, FLAG_TWO_SIDED, FLAG_VIEWER_INFINITE, TERM_AMBIENT, TERM_DIFFUSE, TERM_EMISSIVE,
    TERM_SPECULAR, VERTEX_COLOR_DIFFUSE, VERTEX_COLOR_EMISSIVE, VERTEX_COLOR_NONE,
};

/// How the model is evaluated: which terms, which specular, which viewer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shading {
    /// Where the model is evaluated: per triangle, per vertex or per pixel.
    pub interpolation: Interpolation,
    /// Blinn-Phong `(N·H)^n_s` (default) or Phong `(V·R)^n_s`.
    pub specular: SpecularModel,
    /// Where V points: to the eye from each point (default) or along the camera's back axis.
    pub viewer: Viewer,
    /// Light back faces with the flipped normal.
    pub two_sided: bool,
    /// Which faces are discarded before rasterisation.
    pub cull: Cull,
    /// Which terms are summed.
    pub terms: Terms,
    /// Per RGB channel (default) or per wavelength.
    pub color_model: ColorModel,
}

/// What the coefficients and intensities are functions of (`[shading] color_model`).
///
/// In both models the GPU and the reference's fast path read linear sRGB products, formed once
/// per material and light by [`crate::shading::Environment::products`]; only how those are formed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ColorModel {
    /// Three numbers per value, one per channel, multiplied channel by channel (OpenGL's model).
    #[default]
    Rgb,
    /// A spectrum per value ([`crate::spectral`]): each product `k·I` is integrated over
    /// wavelength into linear sRGB, which is exactly the equation evaluated per wavelength,
    /// because its weights (`f_att`, `f_spot`, `B`, `N·L`, `S`) do not depend on λ.
    Spectral,
}

impl ColorModel {
    /// Both models, RGB first.
    pub const ALL: [ColorModel; 2] = [ColorModel::Rgb, ColorModel::Spectral];

    /// The name a scene file uses.
    pub fn name(self) -> &'static str {
        match self {
            ColorModel::Rgb => "rgb",
            ColorModel::Spectral => "spectral",
        }
    }
}

impl std::fmt::Display for ColorModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The three interpolation modes, one graphics pipeline each: the one type for the mode, from
/// the scene file (`interpolation = "gouraud"`) and the command line to the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// Each triangle lit once, at its centroid, with its geometric normal: one colour per
    /// triangle.
    Faceted,
    /// Lit per vertex with the vertex normal; clamped colours interpolated perspective-correctly.
    Gouraud,
    /// Position and normal interpolated, the normal renormalised and the model evaluated per
    /// fragment.
    Phong,
}

impl Interpolation {
    /// Every mode, in the lecture's order.
    pub const ALL: [Interpolation; 3] =
        [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong];

    /// The name a scene file and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Faceted => "faceted",
            Interpolation::Gouraud => "gouraud",
            Interpolation::Phong => "phong",
        }
    }
}

impl std::fmt::Display for Interpolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Interpolation {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        crate::error::UnknownName::lookup(
            s,
            &Interpolation::ALL,
            Interpolation::name,
            "interpolation",
            "known",
        )
    }
}

/// The specular factor `S_j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecularModel {
    /// `max(N·H, 0)^n_s`, `H = normalize(L + V)`.
    BlinnPhong,
    /// `max(V·R, 0)^n_s`, `R = 2(N·L)N − L`.
    Phong,
}

/// The view vector `V`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Viewer {
    /// From the shaded point to the eye.
    Local,
    /// The camera's backward axis, the same at every point (OpenGL's default).
    Infinite,
}

/// Face culling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cull {
    /// Both faces are drawn.
    None,
    /// Faces seen from behind (clockwise in the image) are not drawn.
    Back,
}

/// Which terms of the equation are summed (the lecture builds the model up term by term).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Terms {
    /// `k_e`.
    pub emissive: bool,
    /// `k_a·I_La` and every light's `k_a·I_a,j`.
    pub ambient: bool,
    /// `k_d·I_d,j·(N·L_j)`.
    pub diffuse: bool,
    /// `k_s·I_s,j·S_j`.
    pub specular: bool,
}

impl Terms {
    /// All four terms.
    pub const ALL: Terms = Terms { emissive: true, ambient: true, diffuse: true, specular: true };
    /// No term: everything is black.
    pub const NONE: Terms = Terms { emissive: false, ambient: false, diffuse: false, specular: false };

    /// Names as in a scene file's `terms`.
    pub const NAMES: [&'static str; 4] = ["emissive", "ambient", "diffuse", "specular"];

    /// Turns on the term called `name`; false if there is no such term.
    pub fn enable(&mut self, name: &str) -> bool {
        match name {
            "emissive" => self.emissive = true,
            "ambient" => self.ambient = true,
            "diffuse" => self.diffuse = true,
            "specular" => self.specular = true,
            _ => return false,
        }
        true
    }
}

impl Default for Shading {
    fn default() -> Self {
        Shading {
            interpolation: Interpolation::Phong,
            specular: SpecularModel::BlinnPhong,
            viewer: Viewer::Local,
            two_sided: false,
            cull: Cull::None,
            terms: Terms::ALL,
            color_model: ColorModel::Rgb,
        }
    }
}

impl Shading {
    /// The `TERM_*` and `FLAG_*` bits the shaders read (without `FLAG_CLAMP`, which belongs to
    /// the output format).
    pub fn flags(&self) -> u32 {
        let bit = |on: bool, b: u32| if on { b } else { 0 };
        bit(self.terms.emissive, TERM_EMISSIVE)
            | bit(self.terms.ambient, TERM_AMBIENT)
            | bit(self.terms.diffuse, TERM_DIFFUSE)
            | bit(self.terms.specular, TERM_SPECULAR)
            | bit(self.specular == SpecularModel::Phong, FLAG_SPECULAR_PHONG)
            | bit(self.viewer == Viewer::Infinite, FLAG_VIEWER_INFINITE)
            | bit(self.two_sided, FLAG_TWO_SIDED)
    }
}

/// What a draw's vertex colour `c` replaces (GLSL: `vertex_color`, a `VERTEX_COLOR_*`): a
/// material's [`crate::shading::material::VertexColor`] where its mesh has colours, else nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum VertexColorUse {
    /// No colour: the material's coefficients.
    #[default]
    None,
    /// `k_d = k_a = c`; the material row is the one with `k_d = k_a = 1`.
    Diffuse,
    /// `k_e = c`.
    Emissive,
}

impl VertexColorUse {
    /// The `VERTEX_COLOR_*` code the shaders read.
    pub fn code(self) -> u32 {
        match self {
            VertexColorUse::None => VERTEX_COLOR_NONE,
            VertexColorUse::Diffuse => VERTEX_COLOR_DIFFUSE,
            VertexColorUse::Emissive => VERTEX_COLOR_EMISSIVE,
        }
    }

    /// The use of a `VERTEX_COLOR_*` code. Panics on another number (only [`Self::code`]
    /// makes them).
    pub fn from_code(code: u32) -> VertexColorUse {
        match code {
            VERTEX_COLOR_NONE => VertexColorUse::None,
            VERTEX_COLOR_DIFFUSE => VertexColorUse::Diffuse,
            VERTEX_COLOR_EMISSIVE => VertexColorUse::Emissive,
            _ => panic!("{code} is no VERTEX_COLOR_* code"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_colour_codes_round_trip() {
        for u in [VertexColorUse::None, VertexColorUse::Diffuse, VertexColorUse::Emissive] {
            assert_eq!(VertexColorUse::from_code(u.code()), u);
        }
    }
}
