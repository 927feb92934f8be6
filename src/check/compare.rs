//! Image comparison of a GPU frame against the CPU reference: coverage inside and outside
//! the edge band, colour error in 8-bit steps (LSB), the gates each mode is held to, and a
//! heat map for failures.
//!
//! *Covered* means a triangle wrote the pixel. The reference knows its coverage
//! ([`crate::reference::Rendered::coverage`]); for the GPU frame, unless told, a pixel is
//! covered when it differs from the background (read off a pixel the reference left
//! uncovered) or equals the reference's pixel. A covered pixel that differs from the
//! reference but happens to equal the background then counts as uncovered: that can only add
//! mismatches, never hide one.

use std::fmt;

use image::{Rgba, RgbaImage};

use crate::frame::passes::{Pass, PassData, PassImage};
use crate::frame::{Frame, Pixels};
use crate::reference::{Mask, Rendered};
use crate::shading::Interpolation;

/// What a comparison knows besides the two images.
#[derive(Debug, Clone, Copy)]
pub struct Masks<'a> {
    /// Pixels the reference covered.
    pub expected_coverage: &'a Mask,
    /// Pixels the GPU covered, if known (else: differs from the background).
    pub actual_coverage: Option<&'a Mask>,
    /// Pixels whose centre is near a triangle edge, where coverage may differ.
    pub edge_band: Option<&'a Mask>,
}

impl<'a> Masks<'a> {
    /// The masks of a reference render.
    pub fn of(reference: &'a Rendered) -> Masks<'a> {
        Masks {
            expected_coverage: &reference.coverage,
            actual_coverage: None,
            edge_band: Some(&reference.edge_band),
        }
    }
}

/// The distance between two frames.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Metrics {
    /// Pixels looked at: every pixel of the frame, whatever its class.
    pub pixels: usize,
    /// Pixels covered in one image and not the other, inside the edge band.
    pub coverage_mismatch_in_band: usize,
    /// Pixels covered in one image and not the other, outside the edge band.
    pub coverage_mismatch_outside_band: usize,
    /// RGB channels compared: pixels covered in both, outside the band.
    pub channels: usize,
    /// Largest per-channel difference, in 8-bit steps (float frames: `|Δ|·255`).
    pub max_lsb: f64,
    /// Mean per-channel difference, in 8-bit steps.
    pub mean_lsb: f64,
    /// Fractions of the compared channels that differ by at least 1, 2 and 3 steps.
    pub at_least: [f64; 3],
}

/// An acceptance bound on [`Metrics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gate {
    /// Largest allowed per-channel difference, in 8-bit steps.
    pub max_lsb: f64,
    /// Largest allowed fraction of channels at 3 steps or more.
    pub max_fraction_at_3: f64,
    /// Largest allowed mean difference, in 8-bit steps.
    pub max_mean_lsb: f64,
    /// Largest allowed number of coverage mismatches outside the edge band.
    pub max_coverage_outside_band: usize,
}

/// Faceted: one colour per triangle, computed in the vertex stage with the same operations in
/// the same order and converted with the same rounding: exact.
pub const FACETED: Gate =
    Gate { max_lsb: 0.0, max_fraction_at_3: 0.0, max_mean_lsb: 0.0, max_coverage_outside_band: 0 };

/// Gouraud: one LSB — an interpolated colour that differs from the GPU's by a few hundred ULP
/// (reordered sums, FMA mismatch) can land on the other side of a rounding boundary.
pub const GOURAUD: Gate =
    Gate { max_lsb: 1.0, max_fraction_at_3: 0.0, max_mean_lsb: 1.0, max_coverage_outside_band: 0 };

/// Phong: two LSB, with at most 1e-4 of channels at three — per-fragment `pow` at high
/// shininess amplifies ULP-level differences in `N·H` into specular peaks; the mean bound
/// (0.05 LSB) catches systematic shifts that stay under the per-channel bound, such as a
/// wrong ambient term.
pub const PHONG: Gate =
    Gate { max_lsb: 3.0, max_fraction_at_3: 1e-4, max_mean_lsb: 0.05, max_coverage_outside_band: 0 };

/// The gate of an interpolation mode.
pub fn gate(interpolation: Interpolation) -> Gate {
    match interpolation {
        Interpolation::Faceted => FACETED,
        Interpolation::Gouraud => GOURAUD,
        Interpolation::Phong => PHONG,
    }
}

impl Metrics {
    /// Whether the metrics pass `gate`; the error names every bound that failed.
    pub fn check(&self, gate: &Gate) -> Result<(), GateFailures> {
        let mut failures = Vec::new();
        if self.coverage_mismatch_outside_band > gate.max_coverage_outside_band {
            failures.push(Bound::CoverageOutsideBand {
                got: self.coverage_mismatch_outside_band,
                allowed: gate.max_coverage_outside_band,
            });
        }
        if self.max_lsb > gate.max_lsb {
            failures.push(Bound::MaxLsb { got: self.max_lsb, allowed: gate.max_lsb });
        }
        if self.at_least[2] > gate.max_fraction_at_3 {
            failures.push(Bound::FractionAt3 { got: self.at_least[2], allowed: gate.max_fraction_at_3 });
        }
        if self.mean_lsb > gate.max_mean_lsb {
            failures.push(Bound::MeanLsb { got: self.mean_lsb, allowed: gate.max_mean_lsb });
        }
        if failures.is_empty() { Ok(()) } else { Err(GateFailures(failures)) }
    }
}

/// The bounds of a [`Gate`] that [`Metrics`] failed, at least one; shown `; `-separated.
#[derive(Debug, Clone, PartialEq)]
pub struct GateFailures(pub Vec<Bound>);

impl fmt::Display for GateFailures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, bound) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{bound}")?;
        }
        Ok(())
    }
}

impl std::error::Error for GateFailures {}

/// One bound of a [`Gate`] that failed, with the value and what the gate allows.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Bound {
    /// [`Gate::max_coverage_outside_band`].
    #[error("{got} coverage mismatches outside the edge band (allowed {allowed})")]
    CoverageOutsideBand {
        /// Mismatches found.
        got: usize,
        /// Mismatches allowed.
        allowed: usize,
    },
    /// [`Gate::max_lsb`].
    #[error("max |Δ| {got} LSB (allowed {allowed})")]
    MaxLsb {
        /// The largest difference, 8-bit steps.
        got: f64,
        /// The largest allowed.
        allowed: f64,
    },
    /// [`Gate::max_fraction_at_3`].
    #[error("{got:.2e} of channels ≥ 3 LSB (allowed {allowed:.0e})")]
    FractionAt3 {
        /// The fraction of channels 3 steps or more off.
        got: f64,
        /// The largest fraction allowed.
        allowed: f64,
    },
    /// [`Gate::max_mean_lsb`].
    #[error("mean |Δ| {got:.4} LSB (allowed {allowed})")]
    MeanLsb {
        /// The mean difference, 8-bit steps.
        got: f64,
        /// The largest mean allowed.
        allowed: f64,
    },
}

impl fmt::Display for Metrics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "coverage mismatches: {} in band, {} outside; colour over {} channels: max {} LSB, \
             mean {:.5} LSB, ≥1: {:.2e}, ≥2: {:.2e}, ≥3: {:.2e}",
            self.coverage_mismatch_in_band,
            self.coverage_mismatch_outside_band,
            self.channels,
            self.max_lsb,
            self.mean_lsb,
            self.at_least[0],
            self.at_least[1],
            self.at_least[2]
        )
    }
}

/// One pixel of either kind of frame, as floats in 8-bit steps (so 8-bit frames are exact).
fn pixel_lsb(p: &Pixels, x: u32, y: u32) -> [f64; 4] {
    match p {
        Pixels::Rgba8(i) => i.get_pixel(x, y).0.map(|c| c as f64),
        Pixels::Rgba32F(i) => i.get_pixel(x, y).0.map(|c| c as f64 * 255.0),
    }
}

/// What each pixel of a comparison is.
enum PixelClass {
    /// Covered in exactly one image; `in_band` says whether that is allowed.
    CoverageMismatch { in_band: bool },
    /// Covered in both, outside the band: the largest RGB difference, in LSB.
    Compared { deltas: [f64; 3] },
    /// Covered in both, inside the band: not held to the colour gates (only to exactness).
    InBand { deltas: [f64; 3] },
    /// Uncovered in both.
    Ignored,
}

/// Walks every pixel of the two frames and classifies it.
fn classify<'a>(
    expected: &'a Frame,
    actual: &'a Frame,
    masks: &'a Masks<'a>,
) -> impl Iterator<Item = (u32, u32, PixelClass)> + 'a {
    let (w, h) = expected.color.dimensions();
    assert_eq!((w, h), actual.color.dimensions(), "frames of different sizes");
    let cov = masks.expected_coverage;
    let background =
        cov.bits.iter().position(|&c| !c).map(|i| pixel_lsb(&expected.color, i as u32 % w, i as u32 / w));
    (0..h).flat_map(move |y| (0..w).map(move |x| (x, y))).map(move |(x, y)| {
        let e = pixel_lsb(&expected.color, x, y);
        let a = pixel_lsb(&actual.color, x, y);
        let expected_covered = cov.get(x, y);
        let actual_covered = match masks.actual_coverage {
            Some(m) => m.get(x, y),
            // A pixel equal to the reference's cannot be told apart from it, whatever it is.
            None => (expected_covered && a == e) || background.is_none_or(|b| a != b),
        };
        let in_band = masks.edge_band.is_some_and(|b| b.get(x, y));
        let class = if expected_covered != actual_covered {
            PixelClass::CoverageMismatch { in_band }
        } else if expected_covered {
            let deltas = [0, 1, 2].map(|c| (e[c] - a[c]).abs());
            if in_band { PixelClass::InBand { deltas } } else { PixelClass::Compared { deltas } }
        } else {
            PixelClass::Ignored
        };
        (x, y, class)
    })
}

/// Compares a GPU frame (`actual`) with the reference (`expected`).
pub fn compare(expected: &Frame, actual: &Frame, masks: &Masks) -> Metrics {
    let mut m = Metrics::default();
    let mut sum = 0.0;
    let mut counts = [0usize; 3];
    for (_, _, class) in classify(expected, actual, masks) {
        m.pixels += 1;
        match class {
            PixelClass::CoverageMismatch { in_band: true } => m.coverage_mismatch_in_band += 1,
            PixelClass::CoverageMismatch { in_band: false } => m.coverage_mismatch_outside_band += 1,
            PixelClass::Compared { deltas } => {
                for d in deltas {
                    m.channels += 1;
                    sum += d;
                    m.max_lsb = m.max_lsb.max(d);
                    for (k, count) in counts.iter_mut().enumerate() {
                        if d >= (k + 1) as f64 {
                            *count += 1;
                        }
                    }
                }
            }
            PixelClass::InBand { .. } | PixelClass::Ignored => {}
        }
    }
    if m.channels > 0 {
        m.mean_lsb = sum / m.channels as f64;
        m.at_least = counts.map(|c| c as f64 / m.channels as f64);
    }
    m
}

/// Exact equality: pixels whose colour bytes (or float bits) differ anywhere, band included,
/// and depth values whose bits differ (when both frames carry depth).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ExactDiff {
    /// Pixels whose RGBA differs in any bit.
    pub pixels: usize,
    /// Depth values whose bits differ; 0 unless both frames carry depth.
    pub depth_values: usize,
}

/// Counts every pixel and depth value that is not bit-identical.
pub fn exact_diff(expected: &Frame, actual: &Frame) -> ExactDiff {
    let pixels = match (&expected.color, &actual.color) {
        (Pixels::Rgba8(e), Pixels::Rgba8(a)) => e.pixels().zip(a.pixels()).filter(|(e, a)| e != a).count(),
        (Pixels::Rgba32F(e), Pixels::Rgba32F(a)) => {
            e.pixels().zip(a.pixels()).filter(|(e, a)| e.0.map(f32::to_bits) != a.0.map(f32::to_bits)).count()
        }
        _ => panic!("frames of different formats"),
    };
    let depth_values = match (&expected.depth, &actual.depth) {
        (Some(e), Some(a)) => e.iter().zip(a).filter(|(e, a)| e.to_bits() != a.to_bits()).count(),
        _ => 0,
    };
    ExactDiff { pixels, depth_values }
}

/// Largest depth difference where both frames carry depth and the reference covered the
/// pixel outside the edge band (D32 values, both in 0..1).
pub fn max_depth_difference(expected: &Frame, actual: &Frame, masks: &Masks) -> Option<f32> {
    let (e, a) = (expected.depth.as_ref()?, actual.depth.as_ref()?);
    let w = masks.expected_coverage.width as usize;
    let max = (0..e.len())
        .filter(|&i| {
            let (x, y) = ((i % w) as u32, (i / w) as u32);
            masks.expected_coverage.get(x, y) && !masks.edge_band.is_some_and(|b| b.get(x, y))
        })
        .map(|i| (e[i] - a[i]).abs())
        .fold(0.0, f32::max);
    Some(max)
}

/// Depth tolerance of the tolerant tier: measured differences are 1.7e-5 with clipping and
/// up to 8.6e-5 with an FMA mismatch between the reference and the driver
/// (`shared/research/lavapipe-conformance.md` §4.3); 2e-4 bounds both with margin.
pub const DEPTH_TOLERANCE: f32 = 2e-4;

/// How one pass of two frames differs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassDiff {
    /// Which pass.
    pub pass: Pass,
    /// Values (channels) that are not bit-identical, anywhere.
    pub values: usize,
    /// Pixels the reference covered, outside the edge band, that differ beyond the tolerant
    /// tier's bound for the pass (`pass_tolerance`).
    pub beyond_tolerance: usize,
    /// Pixels the reference covered outside the edge band.
    pub compared: usize,
    /// The largest difference there (IDs: 1 if any differs).
    pub max: f32,
}

impl PassDiff {
    /// Whether the tolerant gate holds: at most `PASS_OUTLIERS` of the compared pixels beyond
    /// the bound (a depth-test tie between two surfaces can flip a label or a position).
    pub fn within_tolerance(&self) -> bool {
        self.beyond_tolerance as f64 <= PASS_OUTLIERS * self.compared as f64
    }
}

impl fmt::Display for PassDiff {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} values differ, {} of {} pixels beyond tolerance, max {:.2e}",
            self.pass, self.values, self.beyond_tolerance, self.compared, self.max
        )
    }
}

/// Share of compared pixels a pass may have beyond its bound in the tolerant tier.
pub const PASS_OUTLIERS: f64 = 1e-3;

/// The tolerant tier's bound on `|expected − actual|` for a value `expected` of `pass`: IDs
/// and the mask exact; positions, depth and distance 1e-4 relative (floats of a few ULP after
/// a transform; scene units); normals 1e-3; terms 2e-3 relative, a 1/255 LSB over a range of 0..2.
pub fn pass_tolerance(pass: Pass, expected: f32) -> f32 {
    let relative = |r: f32| r * expected.abs().max(1.0);
    match pass {
        Pass::ObjectId | Pass::MaterialId | Pass::Mask | Pass::Color => 0.0,
        Pass::Depth | Pass::Distance | Pass::Position => relative(1e-4),
        Pass::Normal => 1e-3,
        Pass::Emissive | Pass::Ambient | Pass::Diffuse | Pass::Specular => relative(2e-3),
    }
}

/// Compares every pass of `expected` (other than colour) with the same pass of `actual`.
/// Panics if `actual` lacks one.
pub fn pass_diffs(expected: &Frame, actual: &Frame, masks: &Masks) -> Vec<PassDiff> {
    let w = masks.expected_coverage.width as usize;
    let outside_band = |i: usize| {
        let (x, y) = ((i % w) as u32, (i / w) as u32);
        masks.expected_coverage.get(x, y) && !masks.edge_band.is_some_and(|b| b.get(x, y))
    };
    expected
        .passes
        .iter()
        .map(|e| {
            let a = actual.pass(e.pass).unwrap_or_else(|| panic!("the {} pass was not rendered", e.pass));
            let c = e.channels();
            let (ev, av) = (values_of(e), values_of(a));
            let values = ev.iter().zip(&av).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
            let mut diff = PassDiff { pass: e.pass, values, beyond_tolerance: 0, compared: 0, max: 0.0 };
            for i in (0..ev.len() / c).filter(|&i| outside_band(i)) {
                diff.compared += 1;
                let (x, y) = (&ev[i * c..(i + 1) * c], &av[i * c..(i + 1) * c]);
                let mut beyond = false;
                for (x, y) in x.iter().zip(y) {
                    let d = if x == y { 0.0 } else { (x - y).abs() };
                    let d = if d.is_nan() { f32::INFINITY } else { d };
                    diff.max = diff.max.max(d);
                    beyond |= d > pass_tolerance(e.pass, *x);
                }
                diff.beyond_tolerance += beyond as usize;
            }
            diff
        })
        .collect()
}

/// A pass's values as f64-free floats (IDs converted exactly: they stay below 2^24).
fn values_of(image: &PassImage) -> Vec<f32> {
    match &image.data {
        PassData::F32(v) => v.clone(),
        PassData::U32(v) => v.iter().map(|&u| u as f32).collect(),
    }
}

/// Colours of the heat map.
pub mod heat {
    /// Coverage differs outside the edge band: a failure.
    pub const COVERAGE_OUTSIDE_BAND: [u8; 4] = [255, 0, 255, 255];
    /// Coverage differs inside the edge band: allowed.
    pub const COVERAGE_IN_BAND: [u8; 4] = [110, 0, 110, 255];
    /// Colour differences of 1, 2, 3 and ≥ 4 LSB.
    pub const DELTA: [[u8; 4]; 4] =
        [[0, 90, 255, 255], [0, 200, 0, 255], [255, 230, 0, 255], [255, 0, 0, 255]];
    /// Colour differences inside the edge band (allowed by the colour gates, not by
    /// exactness): the same ramp, dimmed.
    pub const DELTA_IN_BAND: [[u8; 4]; 4] =
        [[0, 45, 128, 255], [0, 100, 0, 255], [128, 115, 0, 255], [128, 0, 0, 255]];
}

/// A picture of where the frames differ: equal pixels as a dim grey copy of the reference,
/// colour differences on a blue–green–yellow–red ramp (1, 2, 3, ≥ 4 LSB; dimmed inside the
/// edge band), coverage mismatches in magenta (bright outside the band, dark inside).
pub fn heat_map(expected: &Frame, actual: &Frame, masks: &Masks) -> RgbaImage {
    let (w, h) = expected.color.dimensions();
    let mut out = RgbaImage::new(w, h);
    for (x, y, class) in classify(expected, actual, masks) {
        let color = match class {
            PixelClass::CoverageMismatch { in_band: false } => heat::COVERAGE_OUTSIDE_BAND,
            PixelClass::CoverageMismatch { in_band: true } => heat::COVERAGE_IN_BAND,
            PixelClass::Compared { deltas } if deltas.iter().any(|&d| d >= 1.0) => ramp(&heat::DELTA, deltas),
            PixelClass::InBand { deltas } if deltas.iter().any(|&d| d >= 1.0) => {
                ramp(&heat::DELTA_IN_BAND, deltas)
            }
            _ => {
                let e = pixel_lsb(&expected.color, x, y);
                let grey = ((e[0] + e[1] + e[2]) / 12.0).clamp(0.0, 255.0) as u8;
                [grey, grey, grey, 255]
            }
        };
        out.put_pixel(x, y, Rgba(color));
    }
    out
}

/// The ramp colour of the largest of `deltas` (≥ 1 LSB).
fn ramp(colors: &[[u8; 4]; 4], deltas: [f64; 3]) -> [u8; 4] {
    let worst = deltas.iter().copied().fold(0.0, f64::max);
    colors[(worst.min(4.0) as usize).clamp(1, 4) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(pixels: &[[u8; 4]], w: u32) -> Frame {
        let h = pixels.len() as u32 / w;
        let raw = pixels.iter().flatten().copied().collect();
        Frame {
            color: Pixels::Rgba8(RgbaImage::from_raw(w, h, raw).unwrap()),
            depth: None,
            passes: Vec::new(),
        }
    }

    fn mask(bits: &[bool], w: u32) -> Mask {
        Mask { width: w, height: bits.len() as u32 / w, bits: bits.to_vec() }
    }

    const BG: [u8; 4] = [0, 0, 0, 255];

    #[test]
    fn identical_frames_have_zero_distance() {
        let f = frame(&[BG, [10, 20, 30, 255], [40, 50, 60, 255], BG], 2);
        let cov = mask(&[false, true, true, false], 2);
        let m = compare(&f, &f, &Masks { expected_coverage: &cov, actual_coverage: None, edge_band: None });
        assert_eq!(m.channels, 6);
        assert_eq!(m.max_lsb, 0.0);
        assert!(m.check(&FACETED).is_ok());
    }

    #[test]
    fn colour_and_coverage_differences_are_counted_where_they_fall() {
        let cov = mask(&[false, true, true, true], 2);
        let band = mask(&[true, false, false, false], 2);
        let e = frame(&[BG, [10, 20, 30, 255], [40, 50, 60, 255], [1, 1, 1, 255]], 2);
        // Pixel 0: covered on the GPU only, in the band. Pixel 1: +1 in one channel.
        // Pixel 2: +3 in one channel. Pixel 3: the GPU left it background, outside the band.
        let a = frame(&[[9, 9, 9, 255], [11, 20, 30, 255], [40, 53, 60, 255], BG], 2);
        let masks = Masks { expected_coverage: &cov, actual_coverage: None, edge_band: Some(&band) };
        let m = compare(&e, &a, &masks);
        assert_eq!(m.coverage_mismatch_in_band, 1);
        assert_eq!(m.coverage_mismatch_outside_band, 1);
        assert_eq!(m.channels, 6);
        assert_eq!(m.max_lsb, 3.0);
        assert_eq!(m.at_least, [2.0 / 6.0, 1.0 / 6.0, 1.0 / 6.0]);
        assert!((m.mean_lsb - 4.0 / 6.0).abs() < 1e-12);
        let err = m.check(&PHONG).unwrap_err().to_string();
        assert!(err.contains("coverage") && err.contains("≥ 3") && err.contains("mean"), "{err}");
        let heat = heat_map(&e, &a, &masks);
        assert_eq!(heat.get_pixel(0, 0).0, heat::COVERAGE_IN_BAND);
        assert_eq!(heat.get_pixel(1, 0).0, heat::DELTA[0]);
        assert_eq!(heat.get_pixel(0, 1).0, heat::DELTA[2]);
        assert_eq!(heat.get_pixel(1, 1).0, heat::COVERAGE_OUTSIDE_BAND);
    }
}
