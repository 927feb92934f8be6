//! [`Spectrum`]: a function of wavelength on the grid, and the products the equation reads.

use std::fmt;
use std::ops::RangeInclusive;
use std::sync::LazyLock;

use glam::{DVec3, Vec3};

use super::grid::{self, BINS, wavelength_nm};
use super::tables::{self, Table};
use super::{SpectrumError, colorimetry, upsample};

/// The blackbody temperatures [`Spectrum::blackbody`] accepts, K: from a candle's flame to a
/// blue sky's, the range CIE 015 tabulates correlated colour temperatures over.
pub const BLACKBODY_KELVIN: RangeInclusive<f32> = 1000.0..=40000.0;

/// Planck's second radiation constant `c₂ = hc/k`, m·K, as CIE 015:2018 defines illuminant A
/// with (ITS-90).
const PLANCK_C2: f64 = 1.4388e-2;

/// A spectrum on the grid (`grid`): one value per bin, 360–830 nm at 1 nm. A reflectance
/// (unitless, `k_e` aside every coefficient) or a light (`I_La`, `I_a,j`, `I_d,j`, `I_s,j`, and
/// `k_e`), in the module's units: a constant 1 lighting a white diffuser gives Y = 1.
///
/// Every constructor checks its input and resamples it once; a `Spectrum` that exists holds
/// finite values ≥ 0 (arithmetic on it saturates at `f32::MAX`).
#[derive(Clone, PartialEq)]
pub struct Spectrum {
    samples: Box<[f32; BINS]>,
}

impl Spectrum {
    /// `f(bin)` on every bin, rounded to f32 once, saturating at `f32::MAX` (a product of two
    /// huge spectra stays finite). The callers' values are ≥ 0 and not NaN.
    pub(super) fn from_fn(f: impl Fn(usize) -> f64) -> Spectrum {
        let samples: Box<[f32; BINS]> = Box::new(std::array::from_fn(|i| (f(i) as f32).min(f32::MAX)));
        debug_assert!(samples.iter().all(|v| v.is_finite() && *v >= 0.0), "{samples:?}");
        Spectrum { samples }
    }

    /// Zero everywhere (black; no light).
    pub fn zero() -> Spectrum {
        Spectrum::from_fn(|_| 0.0)
    }

    /// `value` everywhere: a grey reflectance, or as a light `value` times illuminant E.
    pub fn constant(value: f32) -> Result<Spectrum, SpectrumError> {
        if !(value.is_finite() && value >= 0.0) {
            return Err(SpectrumError::BadValue { index: 0, nm: grid::START_NM, value });
        }
        Ok(Spectrum::from_fn(|_| value as f64))
    }

    /// Tabulated `[nm, value]` samples, linearly interpolated onto the grid and flat beyond the
    /// first and last. Needs at least 2 samples, wavelengths finite and strictly increasing, values
    /// finite and ≥ 0; the error names the first sample that is not. Samples that all lie outside
    /// the grid (a UV table at 100–300 nm) are refused: flat, their end value would be the whole
    /// visible spectrum.
    pub fn tabulated(samples: &[[f32; 2]]) -> Result<Spectrum, SpectrumError> {
        if samples.len() < 2 {
            return Err(SpectrumError::TooFewSamples { count: samples.len() });
        }
        for (index, &[nm, value]) in samples.iter().enumerate() {
            if !nm.is_finite() {
                return Err(SpectrumError::WavelengthNotFinite { index, nm });
            }
            if index > 0 && nm <= samples[index - 1][0] {
                return Err(SpectrumError::WavelengthNotIncreasing {
                    index,
                    nm,
                    previous: samples[index - 1][0],
                });
            }
            if !(value.is_finite() && value >= 0.0) {
                return Err(SpectrumError::BadValue { index, nm, value });
            }
        }
        let (first, last) = (samples[0][0], samples[samples.len() - 1][0]);
        if last < grid::START_NM || first > grid::END_NM {
            return Err(SpectrumError::OutsideGrid { first, last });
        }
        Ok(Spectrum::from_fn(|i| interpolate(samples, wavelength_nm(i) as f64)))
    }

    /// Values on the grid as they are, one per bin (e.g. [`Spectrum::samples`] of another).
    pub fn from_bins(values: &[f32]) -> Result<Spectrum, SpectrumError> {
        if values.len() != BINS {
            return Err(SpectrumError::WrongBinCount { count: values.len() });
        }
        if let Some(index) = values.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(SpectrumError::BadValue { index, nm: wavelength_nm(index), value: values[index] });
        }
        Ok(Spectrum::from_fn(|i| values[i] as f64))
    }

    /// A CIE illuminant by name ([`illuminant_names`]; case-insensitive, and CIE 15:2004's `F2`,
    /// `F7`, `F11` for CIE 015:2018's `FL2`, `FL7`, `FL11`), normalised to Y = 1.
    pub fn illuminant(name: &str) -> Result<Spectrum, SpectrumError> {
        let wanted = name.trim();
        let wanted = match wanted.to_ascii_uppercase().as_str() {
            "F2" | "F7" | "F11" => format!("FL{}", &wanted[1..]),
            _ => wanted.to_string(),
        };
        let table = tables::ILLUMINANTS.iter().find(|t| t.name.eq_ignore_ascii_case(&wanted));
        let table = table.ok_or_else(|| SpectrumError::UnknownIlluminant {
            name: name.to_string(),
            known: illuminant_names(),
        })?;
        Ok(unit_luminance(|i| interpolate(&table.samples, wavelength_nm(i) as f64)))
    }

    /// A blackbody (Planck's law, `c₂` = 1.4388·10⁻² m·K) at `kelvin`, in [`BLACKBODY_KELVIN`],
    /// normalised to Y = 1. At 2856 K it is illuminant A.
    pub fn blackbody(kelvin: f32) -> Result<Spectrum, SpectrumError> {
        if !BLACKBODY_KELVIN.contains(&kelvin) {
            return Err(SpectrumError::BadTemperature { kelvin });
        }
        let t = kelvin as f64;
        Ok(unit_luminance(|i| {
            let m = wavelength_nm(i) as f64 * 1e-9;
            // Radiance up to the factor 2hc², which the normalisation removes; in 1000..=40000 K
            // and 360..=830 nm the exponent is 0.43..40, so every term is finite and > 0.
            1.0 / (m.powi(5) * ((PLANCK_C2 / (m * t)).exp() - 1.0))
        }))
    }

    /// A ColorChecker Classic patch's reflectance by name ([`colorchecker_names`]; case-insensitive,
    /// e.g. `"dark skin"`, `"neutral 5"`): BabelColor's average of 30 charts, 380–730 nm at 10 nm.
    pub fn colorchecker(name: &str) -> Result<Spectrum, SpectrumError> {
        let wanted = name.trim();
        let patch = tables::CHECKER
            .iter()
            .zip(colorchecker_names())
            .find(|(t, short)| short.eq_ignore_ascii_case(wanted) || t.name.eq_ignore_ascii_case(wanted));
        let (table, _) = patch.ok_or_else(|| SpectrumError::UnknownPatch {
            name: name.to_string(),
            known: colorchecker_names(),
        })?;
        Ok(Spectrum::from_fn(|i| interpolate(&table.samples, wavelength_nm(i) as f64)))
    }

    /// A smooth reflectance whose colour under D65 is the linear sRGB `rgb` (Jakob and Hanika
    /// 2019, `upsample`): `s·S(c₀t² + c₁t + c₂)` fitted to `rgb / s`, with `s = max(1, max
    /// component)`, so `[2, 2, 2]` works; black is zero and a grey is that constant exactly.
    pub fn reflectance_from_rgb(rgb: Vec3) -> Result<Spectrum, SpectrumError> {
        if !rgb.to_array().iter().all(|c| c.is_finite() && *c >= 0.0) {
            return Err(SpectrumError::BadRgb { rgb: rgb.to_array() });
        }
        let scale = rgb.max_element().max(1.0) as f64;
        let fit = upsample::fit(rgb.as_dvec3() / scale);
        Ok(Spectrum::from_fn(|i| scale * fit.eval(i)))
    }

    /// A light whose colour on a white diffuser is the linear sRGB `rgb`:
    /// [`Spectrum::reflectance_from_rgb`] times normalised D65, so `[1, 1, 1]` is D65 and a
    /// light `[r, g, b]` lighting a white diffuser gives `(r, g, b)`.
    pub fn emission_from_rgb(rgb: Vec3) -> Result<Spectrum, SpectrumError> {
        let reflectance = Spectrum::reflectance_from_rgb(rgb)?;
        Ok(reflectance.product(&D65))
    }

    /// The value in each bin, in bin order ([`grid::wavelengths_nm`]).
    pub fn samples(&self) -> &[f32] {
        &self.samples[..]
    }

    /// The value at `nm`, linearly interpolated between bins and flat beyond the grid.
    pub fn value_at(&self, nm: f32) -> f32 {
        let x = ((nm - grid::START_NM) / grid::STEP_NM).clamp(0.0, (BINS - 1) as f32);
        let i = (x.floor() as usize).min(BINS - 2);
        let f = x - i as f32;
        self.samples[i] * (1.0 - f) + self.samples[i + 1] * f
    }

    /// This spectrum times `factor` (a light's intensity scale).
    pub fn scaled(&self, factor: f32) -> Result<Spectrum, SpectrumError> {
        if !(factor.is_finite() && factor >= 0.0) {
            return Err(SpectrumError::BadScale { scale: factor });
        }
        Ok(Spectrum::from_fn(|i| (self.samples[i] * factor) as f64))
    }

    /// The per-bin product, one f32 multiplication per bin (what [`product_rgb`] integrates).
    pub fn product(&self, other: &Spectrum) -> Spectrum {
        Spectrum::from_fn(|i| (self.samples[i] * other.samples[i]) as f64)
    }

    /// CIE XYZ of this spectrum as light: of a white diffuser lit by it head-on.
    pub fn xyz(&self) -> Vec3 {
        grid::spectrum_to_xyz(self.samples())
    }

    /// Y of this spectrum as light ([`Spectrum::xyz`]'s y).
    pub fn luminance(&self) -> f32 {
        self.xyz().y
    }

    /// This light scaled to Y = 1, as the named illuminants are (for a tabulated light).
    pub fn normalized(&self) -> Result<Spectrum, SpectrumError> {
        let y = grid::integrate(|i| self.samples[i] as f64).y;
        if y <= 0.0 {
            return Err(SpectrumError::NoLuminance);
        }
        Ok(Spectrum::from_fn(|i| self.samples[i] as f64 / y))
    }
}

impl fmt::Debug for Spectrum {
    /// Every 50 nm, not all 471 bins.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut list = f.debug_map();
        for i in (0..BINS).step_by(50) {
            list.entry(&format_args!("{} nm", wavelength_nm(i)), &self.samples[i]);
        }
        list.finish()
    }
}

/// Normalised D65, which [`Spectrum::emission_from_rgb`] multiplies.
static D65: LazyLock<Spectrum> = LazyLock::new(|| Spectrum::illuminant("D65").expect("D65 is in the table"));

/// `f` on the grid, scaled so that Y = 1 (f64 before the one rounding). `f` has luminance.
fn unit_luminance(f: impl Fn(usize) -> f64) -> Spectrum {
    let y = grid::integrate(&f).y;
    assert!(y > 0.0, "a named light has luminance");
    Spectrum::from_fn(|i| f(i) / y)
}

/// Linear interpolation of checked samples at `nm`, flat beyond the ends.
fn interpolate(samples: &[[f32; 2]], nm: f64) -> f64 {
    let (first, last) = (samples[0], samples[samples.len() - 1]);
    if nm <= first[0] as f64 {
        return first[1] as f64;
    }
    if nm >= last[0] as f64 {
        return last[1] as f64;
    }
    // The first sample past nm; 1..len because of the checks above.
    let k = samples.partition_point(|s| (s[0] as f64) <= nm);
    let ([x0, y0], [x1, y1]) = (samples[k - 1].map(f64::from), samples[k].map(f64::from));
    y0 + (y1 - y0) * (nm - x0) / (x1 - x0)
}

/// The illuminants [`Spectrum::illuminant`] knows, as CIE 015:2018 keys them.
pub fn illuminant_names() -> &'static [&'static str] {
    static NAMES: LazyLock<Vec<&'static str>> =
        LazyLock::new(|| tables::ILLUMINANTS.iter().map(|t: &Table| t.name).collect());
    &NAMES
}

/// The ColorChecker patches [`Spectrum::colorchecker`] knows, in chart order (row by row from
/// the top left): the data set's names without the neutrals' densities (`"white 9.5"`, not
/// `"white 9.5 (.05 D)"`, which is accepted too).
pub fn colorchecker_names() -> &'static [&'static str] {
    static NAMES: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
        tables::CHECKER.iter().map(|t| t.name.split(" (").next().expect("split yields one")).collect()
    });
    &NAMES
}

/// The published 8-bit sRGB of a ColorChecker patch ([`colorchecker_names`]): BabelColor's
/// xyY under D50, adapted to D65 (Bradford) and encoded, as `data/colorchecker_babelcolor_average_srgb.csv`
/// holds it. A patch's reflectance under D65, as integrated here, is within
/// [`COLORCHECKER_DE2000`] of it.
pub fn colorchecker_srgb8(name: &str) -> Result<[u8; 3], SpectrumError> {
    let wanted = name.trim();
    let index = colorchecker_names()
        .iter()
        .zip(tables::CHECKER.iter())
        .position(|(short, t)| short.eq_ignore_ascii_case(wanted) || t.name.eq_ignore_ascii_case(wanted))
        .ok_or_else(|| SpectrumError::UnknownPatch { name: name.to_string(), known: colorchecker_names() })?;
    Ok(tables::CHECKER_COLORIMETRY[index].srgb8)
}

/// How far (CIEDE2000, as displayed: CIELAB of linear sRGB with the D65 white) a ColorChecker
/// patch under D65, integrated here and clamped to sRGB, may be from its published sRGB
/// ([`colorchecker_srgb8`]): the published values come from D50 measurements adapted to D65
/// with Bradford, whose error against real D65 light, plus the 8-bit rounding, is measured at
/// most 1.42 ("light skin"; "cyan" 1.41), 0.26..0.58 on the neutrals.
pub const COLORCHECKER_DE2000: f32 = 1.6;

/// CIE XYZ of the product `reflectance × light` (either order gives the same numbers: the
/// product is per bin). The light carries the units: a white diffuser (`reflectance` 1) under
/// a named illuminant has Y = 1.
pub fn product_xyz(reflectance: &Spectrum, light: &Spectrum) -> Vec3 {
    grid::integrate(|i| (reflectance.samples[i] * light.samples[i]) as f64).as_vec3()
}

/// Linear sRGB of the product `reflectance × light`: one of the equation's `k_a·I_La`,
/// `k_a·I_a,j`, `k_d·I_d,j`, `k_s·I_s,j`, integrated on the grid. The same numbers, to the bit,
/// as [`grid::spectrum_to_rgb`] of `reflectance.product(light).samples()`.
pub fn product_rgb(reflectance: &Spectrum, light: &Spectrum) -> Vec3 {
    let xyz: DVec3 = grid::integrate(|i| (reflectance.samples[i] * light.samples[i]) as f64);
    colorimetry::xyz_to_linear_srgb_f64(xyz).as_vec3()
}

/// Linear sRGB of an emission seen directly (`k_e`): the same as [`product_rgb`] with a white
/// diffuser, and as [`grid::spectrum_to_rgb`] of its samples.
pub fn emission_rgb(emission: &Spectrum) -> Vec3 {
    grid::spectrum_to_rgb(emission.samples())
}
