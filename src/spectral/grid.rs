//! The integration grid: 360–830 nm at 1 nm, the CIE 1931 2° table's own wavelengths, and the
//! one rule that integrates a spectrum on it into CIE XYZ.
//!
//! `XYZ = Σ_i v_i·w_i`, with the per-bin weights `w_i = t_i·(x̄_i, ȳ_i, z̄_i) / Σ_k t_k·ȳ_k` and the
//! trapezoid factors `t_i` (½ at both ends, 1 elsewhere; the step is 1 nm). The division makes a
//! constant spectrum of 1 have Y = 1 (the module's "equal energy is 1"). Sums are in f64, in bin
//! order, so a result depends only on the values, not on how they were made.

use std::sync::LazyLock;

use glam::{DVec3, Vec3};

use super::colorimetry;
use super::tables::CMF;

/// The first wavelength of the grid, nm.
pub const START_NM: f32 = 360.0;
/// The last wavelength of the grid, nm.
pub const END_NM: f32 = 830.0;
/// The spacing of the grid, nm.
pub const STEP_NM: f32 = 1.0;
/// How many wavelengths the grid has: `(END_NM - START_NM) / STEP_NM + 1`.
pub const BINS: usize = 471;

/// The wavelength of bin `bin`, nm.
pub fn wavelength_nm(bin: usize) -> f32 {
    assert!(bin < BINS, "bin {bin} is past the grid's {BINS}");
    START_NM + bin as f32 * STEP_NM
}

/// The grid's wavelengths, nm, in bin order.
pub fn wavelengths_nm() -> impl ExactSizeIterator<Item = f32> {
    (0..BINS).map(wavelength_nm)
}

/// The per-bin XYZ weights `w_i` (module doc): `XYZ = Σ_i v_i·w_i`.
pub fn bin_weights() -> &'static [DVec3] {
    &WEIGHTS[..]
}

static WEIGHTS: LazyLock<Vec<DVec3>> = LazyLock::new(|| {
    assert_eq!(CMF.len(), BINS, "the CMF table is the grid");
    let trapezoid = |i: usize| if i == 0 || i == BINS - 1 { 0.5 } else { 1.0 };
    let y_integral: f64 = CMF.iter().enumerate().map(|(i, r)| trapezoid(i) * r[2]).sum();
    CMF.iter()
        .enumerate()
        .map(|(i, r)| {
            assert_eq!(r[0] as f32, wavelength_nm(i), "CMF row {i}");
            DVec3::new(r[1], r[2], r[3]) * (trapezoid(i) / y_integral)
        })
        .collect()
});

/// `Σ_i value(i)·w_i` in f64 (the step, 1 nm, cancels in `w_i`), in bin order: the one integration everything here goes through.
pub(super) fn integrate(value: impl Fn(usize) -> f64) -> DVec3 {
    WEIGHTS.iter().enumerate().fold(DVec3::ZERO, |sum, (i, w)| sum + value(i) * *w)
}

/// CIE XYZ of per-bin values (a spectrum on the grid, e.g. a per-wavelength shading result), as
/// light: a constant 1 gives Y = 1.
///
/// # Panics
/// If `values` does not hold [`BINS`] values (a bug: values on the grid always do).
pub fn spectrum_to_xyz(values: &[f32]) -> Vec3 {
    assert_eq!(values.len(), BINS, "values on the grid");
    integrate(|i| values[i] as f64).as_vec3()
}

/// Linear sRGB of per-bin values: [`spectrum_to_xyz`] then [`colorimetry::xyz_to_linear_srgb`],
/// the matrix applied in f64 before the one rounding to f32.
///
/// # Panics
/// If `values` does not hold [`BINS`] values.
pub fn spectrum_to_rgb(values: &[f32]) -> Vec3 {
    assert_eq!(values.len(), BINS, "values on the grid");
    colorimetry::xyz_to_linear_srgb_f64(integrate(|i| values[i] as f64)).as_vec3()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_the_cmf_table_and_a_constant_one_has_y_one() {
        assert_eq!(wavelengths_nm().len(), BINS);
        assert_eq!(wavelength_nm(BINS - 1), END_NM);
        let xyz = spectrum_to_xyz(&[1.0; BINS]);
        assert!((xyz.y - 1.0).abs() < 1e-6, "{xyz}");
        // Illuminant E: X = Y = Z by the CMFs' construction, to the 1 nm table's digits (its
        // integrals are 106.865, 106.857, 106.892: 3.3·10⁻⁴ apart).
        assert!((xyz - Vec3::ONE).abs().max_element() < 5e-4, "{xyz}");
    }
}
