//! RGB → spectrum: Jakob and Hanika, "A Low-Dimensional Function Space for Efficient Spectral
//! Upsampling" (Computer Graphics Forum 38(2), 2019).
//!
//! A reflectance is `S(c₀t² + c₁t + c₂)` with the sigmoid `S(x) = ½ + x / (2√(1 + x²))` and
//! `t = (λ − 360 nm) / 470 nm` (0..1 over the grid, for conditioning). The paper precomputes the
//! three coefficients for a 64³ table of colours; vkshade upsamples a handful of material and
//! light colours, so it fits each one directly, with the paper's optimiser: Gauss–Newton on the
//! CIELAB difference (D65 white) between the target and the spectrum's colour under D65, the
//! Jacobian by central differences, plus a backtracking line search. It starts from `c = 0`
//! (a flat 0.5) and converges for every colour of the sRGB cube tried (33³ of them, at
//! sRGB-encoded steps of 1/32, 0 and 1 included) in at most 20 steps; a grey (black and white
//! included) is the constant itself, exactly. Components exactly 0 or 1 need no special case:
//! the sRGB cube lies inside what the sigmoids reach under D65, with finite coefficients.
//!
//! Measured round trip (the stored f32 reflectance → D65 → linear sRGB, against the input):
//! over those 33³ colours, ΔE₀₀ ≤ 1.0·10⁻⁵ and |Δ linear RGB| ≤ 1.5·10⁻⁸ (the test bounds 9³ of
//! them by 10⁻⁴ and 10⁻⁶). One fit takes 0.1–0.2 ms (release, one core of this 2-core machine);
//! fit a scene's colours once, at load, not per frame.

use std::sync::LazyLock;

use glam::DVec3;

use super::colorimetry::{self, lab_f64};
use super::grid::{self, BINS};
use super::spectrum::Spectrum;

/// The most Gauss–Newton steps a fit takes (the sRGB cube needs at most 20).
pub const MAX_ITERATIONS: usize = 64;

/// A fit is done when its CIELAB residual is below this (ΔE*ab units): far below the f32
/// rounding of the stored spectrum.
const TOLERANCE: f64 = 1e-7;

/// A fitted reflectance: a constant (greys) or the sigmoid of a quadratic in `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fit {
    /// The same value at every wavelength.
    Constant(f64),
    /// `S(c₀t² + c₁t + c₂)`, coefficients `[c₀, c₁, c₂]`.
    Sigmoid([f64; 3]),
}

impl Fit {
    /// The reflectance at bin `bin`.
    pub fn eval(&self, bin: usize) -> f64 {
        match *self {
            Fit::Constant(v) => v,
            Fit::Sigmoid(c) => {
                let t = bin as f64 / (BINS - 1) as f64;
                sigmoid(c[0] * t * t + c[1] * t + c[2])
            }
        }
    }
}

/// `S(x) = ½ + x / (2√(1 + x²))`, 0 and 1 at the infinities.
fn sigmoid(x: f64) -> f64 {
    if x.abs() > 1e100 {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 + 0.5 * x / (1.0 + x * x).sqrt()
}

/// The per-bin XYZ weights times normalised D65: `XYZ_D65(R) = Σ R_i·m_i`.
static D65_WEIGHTS: LazyLock<Vec<DVec3>> = LazyLock::new(|| {
    let d65 = Spectrum::illuminant("D65").expect("D65 is in the table");
    let weights = grid::bin_weights();
    (0..BINS).map(|i| weights[i] * d65.samples()[i] as f64).collect()
});

/// The Jakob–Hanika reflectance for linear sRGB `rgb`, each component in 0..=1
/// ([`Spectrum::reflectance_from_rgb`] scales larger colours into the cube).
///
/// # Panics
/// If a component is outside 0..=1 (or NaN).
pub fn fit(rgb: DVec3) -> Fit {
    assert!(rgb.min_element() >= 0.0 && rgb.max_element() <= 1.0, "{rgb} is scaled into the cube");
    if rgb.x == rgb.y && rgb.y == rgb.z {
        return Fit::Constant(rgb.x);
    }
    let white = colorimetry::d65_white();
    let target = lab_f64(colorimetry::linear_srgb_to_xyz_f64(rgb), white);
    let residual = |c: [f64; 3]| {
        let fit = Fit::Sigmoid(c);
        let xyz = D65_WEIGHTS.iter().enumerate().fold(DVec3::ZERO, |s, (i, m)| s + fit.eval(i) * *m);
        lab_f64(xyz, white) - target
    };
    let mut c = [0.0; 3];
    let mut r = residual(c);
    for _ in 0..MAX_ITERATIONS {
        if r.length() < TOLERANCE {
            break;
        }
        let Some(step) = gauss_newton_step(&residual, c, r) else { break };
        // Backtrack until the residual shrinks; a step that cannot is the end.
        let mut next = None;
        let mut alpha = 1.0;
        while alpha > 1e-8 {
            let trial = [c[0] - alpha * step.x, c[1] - alpha * step.y, c[2] - alpha * step.z];
            let rt = residual(trial);
            if rt.length() < r.length() {
                next = Some((trial, rt));
                break;
            }
            alpha *= 0.5;
        }
        let Some((trial, rt)) = next else { break };
        (c, r) = (trial, rt);
    }
    Fit::Sigmoid(c)
}

/// `J⁻¹·r` with the Jacobian of `residual` at `c` by central differences; `None` if singular.
fn gauss_newton_step(residual: &impl Fn([f64; 3]) -> DVec3, c: [f64; 3], r: DVec3) -> Option<DVec3> {
    const H: f64 = 1e-6;
    let column = |k: usize| {
        let (mut plus, mut minus) = (c, c);
        plus[k] += H;
        minus[k] -= H;
        (residual(plus) - residual(minus)) / (2.0 * H)
    };
    let jacobian = glam::DMat3::from_cols(column(0), column(1), column(2));
    let det = jacobian.determinant();
    (det.is_finite() && det != 0.0).then(|| jacobian.inverse() * r)
}
