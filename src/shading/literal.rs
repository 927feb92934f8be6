//! The equation evaluated literally, per wavelength, at one point:
//!
//! ```text
//! I(λ) = k_e(λ) + k_a(λ)·I_La(λ) + Σ_j f_att,j·f_spot,j·[ k_a(λ)·I_a,j(λ)
//!        + B_j·( k_d(λ)·I_d,j(λ)·(N·L_j) + k_s(λ)·I_s,j(λ)·S_j ) ]
//! ```
//!
//! on every bin of the grid ([`crate::spectral::grid`]), then integrated into linear sRGB
//! ([`spectral::spectrum_to_rgb`]). The fast path ([`Environment::spectral_products`]) integrates
//! each product once instead and lets the ordinary RGB equation weight them; the two differ by
//! the order of f32 roundings only, which the reference's literal mode measures
//! (`reference::render_per_wavelength`). The scalar weights come from the same functions as
//! the RGB equation's.

use glam::Vec3;

use super::{Environment, TermSums, attenuation, dot, to_light};
use crate::shading::defines::{TERM_AMBIENT, TERM_DIFFUSE, TERM_EMISSIVE, TERM_SPECULAR};
use crate::shading::light::LightSpectra;
use crate::shading::material::MaterialSpectra;
use crate::spectral::{self, BINS};

/// Light j's weights, none of which depends on λ.
struct Weights<'a> {
    /// `f_att·f_spot`.
    f: f32,
    /// `B·(N·L)`, 0 where the diffuse term is off.
    diffuse: f32,
    /// `B·S`, 0 where the specular term is off.
    specular: f32,
    /// The light's intensities.
    light: &'a LightSpectra,
}

impl Environment<'_> {
    /// The colour (unclamped) of a surface with spectra `k` and exponent `shininess` at `p`,
    /// unit normal `n`, unit view vector `v`, and each term's part of it, from the equation
    /// evaluated on every wavelength bin and then integrated.
    ///
    /// # Panics
    /// If the environment or a light has no spectra (a spectral scene's all have).
    pub fn shade_terms_per_wavelength(
        &self,
        k: &MaterialSpectra,
        shininess: f32,
        p: Vec3,
        n: Vec3,
        v: Vec3,
    ) -> (Vec3, TermSums) {
        let i_la = self.ambient_spectrum.expect("a spectral environment has I_La's spectrum").samples();
        let weights: Vec<Weights> = self
            .lights
            .iter()
            .map(|light| {
                let (l, d) = to_light(light, p);
                let n_dot_l = dot(n, l);
                let b = n_dot_l > 0.0;
                Weights {
                    f: attenuation(light, d) * self.spot(light, l),
                    diffuse: if b && self.has_flag(TERM_DIFFUSE) { n_dot_l } else { 0.0 },
                    specular: if b && self.has_flag(TERM_SPECULAR) {
                        self.specular_factor(n, l, v, n_dot_l, shininess)
                    } else {
                        0.0
                    },
                    light: light.spectra.as_deref().expect("a spectral scene's lights have spectra"),
                }
            })
            .collect();
        let (emissive_on, ambient_on) = (self.has_flag(TERM_EMISSIVE), self.has_flag(TERM_AMBIENT));
        let (k_e, k_a, k_d, k_s) =
            (k.emissive.samples(), k.ambient.samples(), k.diffuse.samples(), k.specular.samples());
        // Per bin: each term, and the whole equation.
        let mut terms = [[0.0f32; BINS]; 4];
        let mut color = [0.0f32; BINS];
        for i in 0..BINS {
            let emissive = if emissive_on { k_e[i] } else { 0.0 };
            let mut ambient = if ambient_on { k_a[i] * i_la[i] } else { 0.0 };
            let (mut diffuse, mut specular) = (0.0, 0.0);
            for w in &weights {
                let (i_a, i_d, i_s) =
                    (w.light.ambient.samples(), w.light.diffuse.samples(), w.light.specular.samples());
                if ambient_on {
                    ambient += w.f * (k_a[i] * i_a[i]);
                }
                diffuse += w.f * (w.diffuse * (k_d[i] * i_d[i]));
                specular += w.f * (w.specular * (k_s[i] * i_s[i]));
            }
            for (t, value) in terms.iter_mut().zip([emissive, ambient, diffuse, specular]) {
                t[i] = value;
            }
            color[i] = emissive + ambient + diffuse + specular;
        }
        let [emissive, ambient, diffuse, specular] = terms.map(|t| spectral::spectrum_to_rgb(&t));
        (spectral::spectrum_to_rgb(&color), TermSums { emissive, ambient, diffuse, specular })
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::shading::light::{Light, LightKind, SpotCone};
    use crate::shading::material::Material;
    use crate::shading::{VertexColorUse, ZeroTest};
    use crate::spectral::Spectrum;

    #[test]
    fn per_wavelength_and_per_product_agree_to_float_rounding() {
        let spectra = |light: &mut Light, s: LightSpectra| light.spectra = Some(Arc::new(s));
        let mut a = Light::new(LightKind::Point { position: Vec3::new(1.0, 2.0, 3.0) }, Vec3::ONE);
        a.attenuation = crate::shading::light::Attenuation { a: 1.0, b: 0.2, c: 0.1 };
        let illuminant = |name: &str, f: f32| Spectrum::illuminant(name).unwrap().scaled(f).unwrap();
        spectra(
            &mut a,
            LightSpectra {
                ambient: illuminant("D65", 0.1),
                diffuse: illuminant("A", 0.9),
                specular: illuminant("F11", 0.7),
            },
        );
        let cone = SpotCone::new(40.0, 3.0);
        let mut b = Light::new(
            LightKind::Spot {
                position: Vec3::new(-1.0, 1.0, 2.0),
                direction: Vec3::new(0.4, -0.4, -0.8).normalize(),
                cone,
            },
            Vec3::ONE,
        );
        let bb = Spectrum::blackbody(4000.0).unwrap();
        spectra(&mut b, LightSpectra { ambient: Spectrum::zero(), diffuse: bb.clone(), specular: bb });
        let lights = [a, b];
        let ambient = illuminant("D50", 0.3);
        let all = TERM_EMISSIVE | TERM_AMBIENT | TERM_DIFFUSE | TERM_SPECULAR;
        let env = Environment {
            ambient: Vec3::ZERO,
            ambient_spectrum: Some(&ambient),
            lights: &lights,
            flags: all,
            eye: Vec3::new(0.0, 0.0, 5.0),
            view_back: Vec3::Z,
            pow_zero_test: ZeroTest::default(),
        };
        let k = MaterialSpectra {
            emissive: illuminant("D65", 0.05),
            ambient: Spectrum::colorchecker("orange").unwrap(),
            diffuse: Spectrum::colorchecker("purple").unwrap(),
            specular: Spectrum::reflectance_from_rgb(Vec3::new(0.6, 0.5, 0.2)).unwrap(),
        };
        let m = Material { spectra: Some(Arc::new(k.clone())), shininess: 12.0, ..Material::default_grey() };
        let (p, n) = (Vec3::new(0.1, 0.2, 0.0), Vec3::new(0.1, 0.3, 0.9).normalize());
        let v = env.view_vector(p);
        let fast = env.shade_terms(&env.products(&m), VertexColorUse::None, Vec3::ONE, p, n, v);
        let literal = env.shade_terms_per_wavelength(&k, 12.0, p, n, v);
        // f32 roundings in another order over a few terms of size ~1.
        const ROUNDING: f32 = 1e-5;
        assert!((fast.0 - literal.0).abs().max_element() < ROUNDING, "{} vs {}", fast.0, literal.0);
        for (a, b) in fast.1.to_array().into_iter().zip(literal.1.to_array()) {
            assert!((a - b).abs().max_element() < ROUNDING, "{a} vs {b}");
        }
        assert!(
            literal.1.specular.max_element() > 0.01 && literal.1.diffuse.max_element() > 0.1,
            "{literal:?}"
        );
    }
}
