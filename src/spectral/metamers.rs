//! A pair of metamers for the demo: two reflectances that look the same under D65 and differ
//! under illuminant A and FL11.
//!
//! The first is a real paint, the ColorChecker's "neutral 6.5". The second is that paint plus a
//! metameric black: a function `b(λ)` with no colour under D65 (`Σ_i b_i·D65_i·w_i = 0`, made by
//! removing from `g(λ) = A(λ)·x̄(λ)` its projection onto the three D65-weighted colour-matching
//! functions), so adding it changes nothing under D65, but under A, whose X it was built
//! from, it adds X: the grey turns red. It is scaled as far as keeps the reflectance in
//! 0.05..=0.95.

use glam::DVec3;

use super::grid::{self, BINS};
use super::spectrum::Spectrum;

/// Two reflectances that are metamers under D65.
#[derive(Debug, Clone)]
pub struct Metamers {
    /// The ColorChecker's "neutral 6.5", as measured.
    pub paint: Spectrum,
    /// `paint` plus a metameric black for D65: the same colour under D65, redder under A.
    pub metamer: Spectrum,
}

/// The demo's pair (module doc). Measured, as displayed (linear sRGB, CIELAB with D65 white):
/// under D65 both are 8-bit sRGB (161, 162, 161), 3·10⁻⁸ apart in linear sRGB; under A
/// (212, 149, 82) and (235, 133, 90), ΔE₀₀ 12.3; under FL11 (188, 156, 121) and
/// (216, 137, 114), ΔE₀₀ 14.4.
pub fn metamers() -> Metamers {
    let paint = Spectrum::colorchecker("neutral 6.5").expect("the patch is in the table");
    let d65 = Spectrum::illuminant("D65").expect("D65 is in the table");
    let a = Spectrum::illuminant("A").expect("A is in the table");
    let weights = grid::bin_weights();
    // m_i: bin i's contribution to XYZ under D65; the black is orthogonal to all three.
    let m: Vec<DVec3> = (0..BINS).map(|i| weights[i] * d65.samples()[i] as f64).collect();
    let g: Vec<f64> = (0..BINS).map(|i| a.samples()[i] as f64 * weights[i].x).collect();
    let gram =
        m.iter().fold(glam::DMat3::ZERO, |s, v| s + glam::DMat3::from_cols(*v * v.x, *v * v.y, *v * v.z));
    let m_dot_g = (0..BINS).fold(DVec3::ZERO, |s, i| s + m[i] * g[i]);
    let coefficients = gram.inverse() * m_dot_g;
    let black: Vec<f64> = (0..BINS).map(|i| g[i] - m[i].dot(coefficients)).collect();
    let (low, high) = (0.05, 0.95);
    let base = |i: usize| paint.samples()[i] as f64;
    let amplitude = (0..BINS)
        .map(|i| match black[i] {
            b if b > 0.0 => (high - base(i)) / b,
            b if b < 0.0 => (low - base(i)) / b,
            _ => f64::INFINITY,
        })
        .fold(f64::INFINITY, f64::min);
    let metamer = Spectrum::from_fn(|i| base(i) + amplitude * black[i]);
    Metamers { paint, metamer }
}
