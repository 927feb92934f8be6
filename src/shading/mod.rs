//! The shading equation, per RGB channel:
//!
//! ```text
//! I = k_e + k_a·I_La + Σ_j f_att,j · f_spot,j · [ k_a·I_a,j + B_j·( k_d·I_d,j·(N·L_j) + k_s·I_s,j·S_j ) ]
//! ```
//!
//! Twin: `glsl/shading.glsl`. Same functions, same term names, same order of floating-point
//! operations: the CPU reference evaluates this file and is held to the GPU's output, so an edit
//! here is an edit there. All vectors are in world space; `n` and `v` are unit vectors.
//!
//! The products of a material's coefficients with the intensities (`k_e + k_a·I_La`, and per
//! light `k_a·I_a,j`, `k_d·I_d,j`, `k_s·I_s,j`) are formed once per material, here, by
//! [`Environment::products`], as OpenGL's `gl_FrontLightModelProduct` and
//! `gl_FrontLightProduct` are; the GPU reads the same numbers from its buffers.
//!
//! In a spectral scene ([`ColorModel::Spectral`]) [`Environment::products`] integrates each
//! product of two spectra into linear sRGB instead ([`crate::spectral::product_rgb`]); nothing
//! else changes, since the rest of the equation is scalar weights that do not depend on λ. The
//! equation evaluated literally per wavelength, for the reference to check that by, is
//! [`Environment::shade_terms_per_wavelength`] (`literal.rs` beside this file).
//!
//! A vertex colour `c` replaces coefficients per point ([`VertexColorUse`]): `k_d` and `k_a`
//! (its material's row then holds the products with `k_d = k_a = 1`, the intensities
//! themselves, and the colour multiplies them here: `c·I_d,j` is the `k_d·I_d,j` of a material
//! with `k_d = c`, to the bit), or `k_e`.
//!
//! How to shade — the mode, the specular factor, the viewer, culling, the terms, the colour
//! model, what a vertex colour replaces ([`Shading`] and its parts) — is in `options.rs`
//! beside this file, re-exported here; this file is the equation.

pub(crate) mod defines;
#[allow(unsafe_code)] // two x86 intrinsics of llvmpipe's float model, and the MXCSR read
pub(crate) mod fmath;
pub(crate) mod light;
pub(crate) mod material;

mod literal;
mod options;

use std::sync::Arc;

use glam::Vec3;

use crate::shading::defines::{
    FLAG_SPECULAR_PHONG, FLAG_TWO_SIDED, FLAG_VIEWER_INFINITE, TERM_AMBIENT, TERM_DIFFUSE, TERM_EMISSIVE,
    TERM_SPECULAR,
};
use crate::spectral::{self, Spectrum};

/// How the driver's `pow` tests for a zero base ([`Environment::pow_zero_test`]).
pub use crate::shading::fmath::ZeroTest;
pub use light::{Attenuation, AttenuationError, Intensity, Light, LightKind, LightSpectra, SpotCone};
pub use material::{Coefficient, Material, MaterialSpectra, Preset, VertexColor};
pub use options::{ColorModel, Cull, Interpolation, Shading, SpecularModel, Terms, VertexColorUse, Viewer};

/// A material with the light intensities multiplied in: what the equation reads of a surface.
/// The twin of GLSL's `Material` and its row of `light_products[]`.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialProducts {
    /// `k_e + k_a·I_La`, each only if its term is on (`gl_FrontLightModelProduct.sceneColor`).
    pub scene_color: Vec3,
    /// `k_e` if its term is on (the emissive pass).
    pub emissive: Vec3,
    /// `k_a·I_La` if its term is on (the ambient pass starts from it).
    pub scene_ambient: Vec3,
    /// `n_s`.
    pub shininess: f32,
    /// One per light, in order (`gl_FrontLightProduct[j]`).
    pub lights: Vec<LightProduct>,
}

impl MaterialProducts {
    /// The row from its parts: `k_e` and `k_a·I_La` (each 0 where its term is off), whose sum
    /// is the light-independent scene colour, `n_s`, and the products with each light.
    fn new(
        emissive: Vec3,
        scene_ambient: Vec3,
        shininess: f32,
        lights: Vec<LightProduct>,
    ) -> MaterialProducts {
        MaterialProducts { scene_color: emissive + scene_ambient, emissive, scene_ambient, shininess, lights }
    }
}

/// A material's coefficients times one light's intensities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightProduct {
    /// `k_a·I_a,j`.
    pub ambient: Vec3,
    /// `k_d·I_d,j`.
    pub diffuse: Vec3,
    /// `k_s·I_s,j`.
    pub specular: Vec3,
}

/// Light j's parts before they are summed (GLSL's `LightParts`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightParts {
    /// `f_att·f_spot`.
    pub f: f32,
    /// `k_a·I_a,j`.
    pub ambient: Vec3,
    /// `B_j·k_d·I_d,j·(N·L_j)`.
    pub diffuse: Vec3,
    /// `B_j·k_s·I_s,j·S_j`.
    pub specular: Vec3,
}

impl LightParts {
    /// Light j's term, `f_att·f_spot·[k_a·I_a,j + B_j·(k_d·I_d,j·(N·L_j) + k_s·I_s,j·S_j)]`.
    pub fn term(&self) -> Vec3 {
        self.f * (self.ambient + (self.diffuse + self.specular))
    }
}

/// Each term's sum over the lights (GLSL's `Terms`): what the term passes hold.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TermSums {
    /// `k_e`.
    pub emissive: Vec3,
    /// `k_a·I_La + Σ f·k_a·I_a,j`.
    pub ambient: Vec3,
    /// `Σ f·B·k_d·I_d,j·(N·L)`.
    pub diffuse: Vec3,
    /// `Σ f·B·k_s·I_s,j·S`.
    pub specular: Vec3,
}

impl TermSums {
    /// The four sums, in the equation's order.
    pub fn to_array(self) -> [Vec3; 4] {
        [self.emissive, self.ambient, self.diffuse, self.specular]
    }
}

/// Everything the equation reads besides the surface: the twin of GLSL's `Frame` + `lights[]`.
#[derive(Debug, Clone, Copy)]
pub struct Environment<'a> {
    /// `I_La`.
    pub ambient: Vec3,
    /// `I_La` as a spectrum, in a spectral scene: then the products are integrated from the
    /// materials' and lights' spectra, which must all be there.
    pub ambient_spectrum: Option<&'a Spectrum>,
    /// The lights, summed in order.
    pub lights: &'a [Light],
    /// `TERM_*` / `FLAG_*` bits, as [`Shading::flags`].
    pub flags: u32,
    /// Eye position, for the local viewer.
    pub eye: Vec3,
    /// Unit vector towards the viewer, for the infinite viewer.
    pub view_back: Vec3,
    /// How the driver's `pow` tests for a zero base: not the scene's but the driver's, set by
    /// the reference from its profile (`reference::profile`).
    pub pow_zero_test: ZeroTest,
}

impl Environment<'_> {
    fn has_flag(&self, flag: u32) -> bool {
        self.flags & flag != 0
    }

    /// `V`: towards the viewer, from the point (local) or the camera's backward axis (infinite).
    pub fn view_vector(&self, p: Vec3) -> Vec3 {
        if self.has_flag(FLAG_VIEWER_INFINITE) {
            return self.view_back;
        }
        normalize(self.eye - p)
    }

    /// `m` with this environment's intensities multiplied in, one f32 product per channel (the
    /// GPU reads these very numbers); in a spectral environment, each product integrated from
    /// the spectra ([`Self::spectral_products`]).
    pub fn products(&self, m: &Material) -> MaterialProducts {
        if let Some(ambient) = self.ambient_spectrum {
            return self.spectral_products(m, ambient);
        }
        let emissive = if self.has_flag(TERM_EMISSIVE) { m.emissive } else { Vec3::ZERO };
        let ambient = if self.has_flag(TERM_AMBIENT) { m.ambient * self.ambient } else { Vec3::ZERO };
        let lights = self
            .lights
            .iter()
            .map(|light| LightProduct {
                ambient: m.ambient * light.ambient,
                diffuse: m.diffuse * light.diffuse,
                specular: m.specular * light.specular,
            })
            .collect();
        MaterialProducts::new(emissive, ambient, m.shininess, lights)
    }

    /// The products of `m`'s spectra with this environment's, each integrated once into linear
    /// sRGB ([`spectral::product_rgb`]; `k_e` alone by [`spectral::emission_rgb`]): per
    /// wavelength every term of the equation is such a product times weights that do not
    /// depend on λ, so the pixel's colour is the same weighted sum of these colours.
    ///
    /// # Panics
    /// If `m` or a light has no spectra (a spectral scene gives every one of them spectra).
    pub fn spectral_products(&self, m: &Material, ambient: &Spectrum) -> MaterialProducts {
        let k = m.spectra.as_deref().expect("a spectral scene's materials have spectra");
        let emissive =
            if self.has_flag(TERM_EMISSIVE) { spectral::emission_rgb(&k.emissive) } else { Vec3::ZERO };
        let ambient =
            if self.has_flag(TERM_AMBIENT) { spectral::product_rgb(&k.ambient, ambient) } else { Vec3::ZERO };
        let lights = self
            .lights
            .iter()
            .map(|light| {
                let i = light.spectra.as_deref().expect("a spectral scene's lights have spectra");
                LightProduct {
                    ambient: spectral::product_rgb(&k.ambient, &i.ambient),
                    diffuse: spectral::product_rgb(&k.diffuse, &i.diffuse),
                    specular: spectral::product_rgb(&k.specular, &i.specular),
                }
            })
            .collect();
        MaterialProducts::new(emissive, ambient, m.shininess, lights)
    }

    /// The row of `m` a draw whose vertex colours replace `k_d` and `k_a` is shaded with: the
    /// products with `k_d = k_a = 1`, i.e. `I_La`, `I_a,j`, `I_d,j` themselves, which
    /// [`with_vertex_color`] and [`Self::shade_terms`] multiply by the colour.
    pub fn vertex_diffuse_products(&self, m: &Material) -> MaterialProducts {
        let one = || Spectrum::constant(1.0).expect("1 is a reflectance");
        let spectra = m
            .spectra
            .as_ref()
            .map(|k| Arc::new(MaterialSpectra { ambient: one(), diffuse: one(), ..(**k).clone() }));
        self.products(&Material { ambient: Vec3::ONE, diffuse: Vec3::ONE, spectra, ..m.clone() })
    }

    /// The unclamped intensity `I` of material `m` at point `p` with unit normal `n` and unit
    /// view vector `v`, with the vertex colour `c` used as `vertex_color` says.
    pub fn shade(
        &self,
        m: &MaterialProducts,
        vertex_color: VertexColorUse,
        c: Vec3,
        p: Vec3,
        n: Vec3,
        v: Vec3,
    ) -> Vec3 {
        self.shade_terms(m, vertex_color, c, p, n, v).0
    }

    /// [`Self::shade`], and each term's part of it (the term passes).
    pub fn shade_terms(
        &self,
        m: &MaterialProducts,
        vertex_color: VertexColorUse,
        c: Vec3,
        p: Vec3,
        n: Vec3,
        v: Vec3,
    ) -> (Vec3, TermSums) {
        let mut color = m.scene_color; // k_e + k_a·I_La
        let mut terms = TermSums { emissive: m.emissive, ambient: m.scene_ambient, ..TermSums::default() };
        match vertex_color {
            VertexColorUse::None => {}
            VertexColorUse::Diffuse => {
                // k_a = c: the row's scene_ambient is 1·I_La.
                terms.ambient = c * m.scene_ambient;
                color = m.emissive + terms.ambient;
            }
            VertexColorUse::Emissive => {
                // k_e = c. The GLSL adds the constant 0.0 when the term is off, which NIR
                // drops (keeping a −0 that the addition would make +0).
                if self.has_flag(TERM_EMISSIVE) {
                    terms.emissive = c;
                    color = c + m.scene_ambient;
                } else {
                    terms.emissive = Vec3::ZERO;
                    color = m.scene_ambient;
                }
            }
        }
        // Summed in order; the GLSL unrolls the first lights, which changes nothing here.
        for (i, (light, k)) in self.lights.iter().zip(&m.lights).enumerate() {
            let k = with_vertex_color(k, vertex_color, c);
            let j = self.light_parts(light, &k, m.shininess, p, n, v);
            // add_light
            color += j.term();
            terms.ambient += j.f * j.ambient;
            if i == 0 {
                // The GLSL starts these sums at the constant 0.0, and NIR folds `0.0 + x` to
                // `x`, which keeps a −0 that the addition would make +0.
                (terms.diffuse, terms.specular) = (j.f * j.diffuse, j.f * j.specular);
            } else {
                terms.diffuse += j.f * j.diffuse;
                terms.specular += j.f * j.specular;
            }
        }
        (color, terms)
    }

    /// Light j's parts before they are summed: `f = f_att·f_spot` and the bracket's terms.
    pub fn light_parts(
        &self,
        light: &Light,
        k: &LightProduct,
        shininess: f32,
        p: Vec3,
        n: Vec3,
        v: Vec3,
    ) -> LightParts {
        let (l, d) = to_light(light, p);
        let n_dot_l = dot(n, l);
        // The GLSL skips reading `k.ambient` for a light whose `I_a,j` is zero (LIGHT_AMBIENT);
        // the product is then +0 and adding it changes no bit, so the twin simply adds it.
        let ambient = if self.has_flag(TERM_AMBIENT) { k.ambient } else { Vec3::ZERO };
        let mut diffuse = Vec3::ZERO;
        let mut specular = Vec3::ZERO;
        if n_dot_l > 0.0 {
            // B_j
            if self.has_flag(TERM_DIFFUSE) {
                diffuse = k.diffuse * n_dot_l;
            }
            if self.has_flag(TERM_SPECULAR) {
                specular = k.specular * self.specular_factor(n, l, v, n_dot_l, shininess);
            }
        }
        let f = attenuation(light, d) * self.spot(light, l);
        LightParts { f, ambient, diffuse, specular }
    }

    /// `S_j`: Blinn-Phong `max(N·H, 0)^n_s`, or Phong `max(V·R, 0)^n_s`, `R = 2(N·L)N − L`.
    pub fn specular_factor(&self, n: Vec3, l: Vec3, v: Vec3, n_dot_l: f32, shininess: f32) -> f32 {
        if self.has_flag(FLAG_SPECULAR_PHONG) {
            let r = (2.0 * n_dot_l) * n - l;
            let v_dot_r = dot(v, r);
            return self.power(v_dot_r.max(0.0), shininess);
        }
        let h = normalize(l + v);
        let n_dot_h = dot(n, h);
        self.power(n_dot_h.max(0.0), shininess)
    }

    /// `f_spot`: `max(−L·D, 0)^e` inside the cone, 0 outside; 1 for other lights.
    pub fn spot(&self, light: &Light, l: Vec3) -> f32 {
        let LightKind::Spot { direction, cone, .. } = light.kind else {
            return 1.0;
        };
        let cos_angle = dot(-l, direction);
        if cos_angle < cone.cos_cutoff {
            return 0.0;
        }
        self.power(cos_angle.max(0.0), cone.exponent)
    }

    /// `x^e` for `x >= 0`, with `0^0 = 1` (GLSL leaves `pow(0, 0)` undefined); `pow` is
    /// llvmpipe's `exp2(log2(x)·e)` polynomials (`fmath::pow`).
    pub fn power(&self, x: f32, e: f32) -> f32 {
        if e == 0.0 { 1.0 } else { fmath::pow(x, e, self.pow_zero_test) }
    }

    /// Whether back faces get their own, flipped-normal colour.
    pub fn two_sided(&self) -> bool {
        self.has_flag(FLAG_TWO_SIDED)
    }
}

/// `L`, the unit vector from `p` towards `light`, and the distance `d` to it (0 for a
/// directional light).
pub fn to_light(light: &Light, p: Vec3) -> (Vec3, f32) {
    match light.kind {
        LightKind::Directional { direction } => (-direction, 0.0),
        LightKind::Point { position } | LightKind::Spot { position, .. } => {
            let to_light = position - p;
            let d = length(to_light);
            (to_light / d, d)
        }
    }
}

/// The products of light `k`'s row with the vertex colour in: `k_d·I_d,j = c·I_d,j` and
/// `k_a·I_a,j = c·I_a,j` where the colour replaces them (the row holds `I_d,j` and `I_a,j`).
pub fn with_vertex_color(k: &LightProduct, vertex_color: VertexColorUse, c: Vec3) -> LightProduct {
    if vertex_color != VertexColorUse::Diffuse {
        return *k;
    }
    LightProduct { ambient: c * k.ambient, diffuse: c * k.diffuse, specular: k.specular }
}

/// `f_att`: `1/(a + b·d + c·d²)` for point and spot lights, 1 for directional lights.
pub fn attenuation(light: &Light, d: f32) -> f32 {
    if let LightKind::Directional { .. } = light.kind {
        return 1.0;
    }
    let k: Attenuation = light.attenuation;
    // The Horner form, as in the GLSL. Written `a + b·d + c·d²`, NIR's `a·b + a·c → a·(b + c)`
    // rule (nir_opt_algebraic) factors out `d` anyway; this form is what lavapipe evaluates
    // (measured: bit-exact; the literal form differs in the last bits).
    1.0 / (k.a + d * (k.b + k.c * d))
}

/// GLSL `dot` in the order drivers evaluate it: `(x·x' + y·y') + z·z'`.
pub fn dot(a: Vec3, b: Vec3) -> f32 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// GLSL `length`: `sqrt(dot(v, v))`.
pub fn length(v: Vec3) -> f32 {
    dot(v, v).sqrt()
}

/// GLSL `normalize`: `v / sqrt(dot(v, v))`, three true divisions (not glam's `v * (1/len)`).
pub fn normalize(v: Vec3) -> Vec3 {
    v / length(v)
}

/// The final clamp of every channel to [0, 1].
pub fn saturate(color: Vec3) -> Vec3 {
    color.clamp(Vec3::ZERO, Vec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shading::light::{Attenuation, SpotCone};

    fn material() -> Material {
        Material {
            name: "m".into(),
            emissive: Vec3::new(0.1, 0.0, 0.0),
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::new(0.5, 0.6, 0.7),
            specular: Vec3::splat(0.3),
            shininess: 10.0,
            vertex_color: crate::shading::material::VertexColor::Diffuse,
            spectra: None,
        }
    }

    fn env<'a>(lights: &'a [Light], flags: u32) -> Environment<'a> {
        Environment {
            ambient: Vec3::splat(0.5),
            ambient_spectrum: None,
            lights,
            flags,
            eye: Vec3::new(0.0, 0.0, 10.0),
            view_back: Vec3::Z,
            pow_zero_test: ZeroTest::default(),
        }
    }

    fn shade(e: &Environment, m: &Material, p: Vec3, n: Vec3, v: Vec3) -> Vec3 {
        e.shade(&e.products(m), VertexColorUse::None, Vec3::ONE, p, n, v)
    }

    const ALL: u32 = TERM_EMISSIVE | TERM_AMBIENT | TERM_DIFFUSE | TERM_SPECULAR;

    #[test]
    fn light_behind_the_surface_adds_only_its_ambient() {
        let mut light = Light::new(LightKind::Directional { direction: Vec3::Z }, Vec3::ONE);
        light.ambient = Vec3::splat(0.25);
        let lights = [light];
        let e = env(&lights, ALL);
        let c = shade(&e, &material(), Vec3::ZERO, Vec3::Z, Vec3::Z);
        // k_e + k_a·I_La + k_a·I_a: N·L = -1, so B = 0 gates diffuse and specular.
        assert_eq!(c, Vec3::new(0.1, 0.0, 0.0) + Vec3::splat(0.1) + Vec3::splat(0.05));
    }

    #[test]
    fn head_on_light_gives_every_term() {
        let lights = [Light::new(LightKind::Directional { direction: -Vec3::Z }, Vec3::ONE)];
        let m = material();
        let c = shade(&env(&lights, ALL), &m, Vec3::ZERO, Vec3::Z, Vec3::Z);
        let expected = m.emissive + m.ambient * 0.5 + m.diffuse + m.specular;
        assert!((c - expected).abs().max_element() < 1e-6, "{c} vs {expected}");
        let only_diffuse = shade(&env(&lights, TERM_DIFFUSE), &m, Vec3::ZERO, Vec3::Z, Vec3::Z);
        assert_eq!(only_diffuse, m.diffuse);
    }

    #[test]
    fn shininess_zero_is_full_specular_where_lit() {
        let lights = [Light::new(LightKind::Directional { direction: -Vec3::X }, Vec3::ONE)];
        let mut m = material();
        m.shininess = 0.0;
        // Light grazing at 60 degrees from the normal, viewer on the other side.
        let n = Vec3::new(0.5, 0.0, 0.75f32.sqrt());
        let c = shade(&env(&lights, TERM_SPECULAR), &m, Vec3::ZERO, n, -Vec3::X);
        assert_eq!(c, m.specular);
    }

    #[test]
    fn point_light_attenuates_with_distance() {
        let kind = LightKind::Point { position: Vec3::new(0.0, 0.0, 2.0) };
        let mut light = Light::new(kind, Vec3::ONE);
        light.attenuation = Attenuation { a: 1.0, b: 0.5, c: 0.25 };
        let lights = [light];
        let m = material();
        let c = shade(&env(&lights, TERM_DIFFUSE), &m, Vec3::ZERO, Vec3::Z, Vec3::Z);
        // d = 2: 1/(1 + 1 + 1) = 1/3.
        assert!((c - m.diffuse / 3.0).abs().max_element() < 1e-6);
    }

    #[test]
    fn directional_lights_ignore_their_attenuation() {
        let mut light = Light::new(LightKind::Directional { direction: -Vec3::Z }, Vec3::ONE);
        light.attenuation = Attenuation { a: 0.5, b: 1.0, c: 1.0 };
        assert_eq!(attenuation(&light, 3.0), 1.0);
    }

    #[test]
    fn spot_is_zero_outside_its_cone() {
        let cone = SpotCone::new(30.0, 2.0);
        let kind = LightKind::Spot { position: Vec3::new(0.0, 0.0, 1.0), direction: -Vec3::Z, cone };
        let light = Light::new(kind, Vec3::ONE);
        let e = env(&[], 0);
        assert_eq!(e.spot(&light, Vec3::Z), 1.0);
        let inside = Vec3::new(0.3, 0.0, 1.0).normalize(); // 16.7 degrees off axis
        assert!((e.spot(&light, inside) - inside.z * inside.z).abs() < 1e-6);
        let outside = Vec3::new(1.0, 0.0, 1.0).normalize(); // 45 degrees
        assert_eq!(e.spot(&light, outside), 0.0);
    }

    /// Two lights with every intensity, so that each product shows.
    fn coloured_lights() -> [Light; 2] {
        let mut a = Light::new(
            LightKind::Directional { direction: Vec3::new(-0.3, -0.4, -1.0).normalize() },
            Vec3::new(0.9, 0.7, 0.5),
        );
        a.ambient = Vec3::new(0.1, 0.2, 0.3);
        let mut b =
            Light::new(LightKind::Point { position: Vec3::new(1.0, 2.0, 3.0) }, Vec3::new(0.3, 0.6, 0.9));
        b.ambient = Vec3::new(0.05, 0.0, 0.15);
        [a, b]
    }

    #[test]
    fn a_diffuse_vertex_colour_is_k_d_and_k_a_to_the_bit() {
        let lights = coloured_lights();
        let c = Vec3::new(0.3, 0.55, 0.9);
        let n = Vec3::new(0.2, 0.3, 0.9).normalize();
        let p = Vec3::new(0.1, -0.2, 0.3);
        for flags in [ALL, TERM_AMBIENT | TERM_DIFFUSE, TERM_SPECULAR | FLAG_SPECULAR_PHONG] {
            let e = env(&lights, flags);
            let m = material();
            let as_material = Material { diffuse: c, ambient: c, ..m.clone() };
            let v = e.view_vector(p);
            let expected = e.shade_terms(&e.products(&as_material), VertexColorUse::None, Vec3::ONE, p, n, v);
            let row = e.vertex_diffuse_products(&m);
            assert_eq!(e.shade_terms(&row, VertexColorUse::Diffuse, c, p, n, v), expected, "{flags:#b}");
        }
    }

    #[test]
    fn an_emissive_vertex_colour_is_k_e_to_the_bit() {
        let lights = coloured_lights();
        let c = Vec3::new(0.3, 0.55, 0.9);
        let (p, n) = (Vec3::ZERO, Vec3::Z);
        for flags in [ALL, TERM_EMISSIVE, TERM_DIFFUSE] {
            let e = env(&lights, flags);
            let m = material();
            let as_material = Material { emissive: c, ..m.clone() };
            let expected =
                e.shade_terms(&e.products(&as_material), VertexColorUse::None, Vec3::ONE, p, n, Vec3::Z);
            let actual = e.shade_terms(&e.products(&m), VertexColorUse::Emissive, c, p, n, Vec3::Z);
            assert_eq!(actual, expected, "{flags:#b}");
        }
        // Unlit: the colour itself.
        let e = env(&lights, TERM_EMISSIVE);
        assert_eq!(e.shade(&e.products(&material()), VertexColorUse::Emissive, c, p, n, Vec3::Z), c);
    }

    #[test]
    fn phong_and_blinn_agree_at_the_mirror_direction() {
        let lights = [Light::new(LightKind::Directional { direction: -Vec3::Z }, Vec3::ONE)];
        for flags in [TERM_SPECULAR, TERM_SPECULAR | FLAG_SPECULAR_PHONG] {
            let c = shade(&env(&lights, flags), &material(), Vec3::ZERO, Vec3::Z, Vec3::Z);
            assert!((c - Vec3::splat(0.3)).abs().max_element() < 1e-6, "{flags}");
        }
    }
}
