//! XYZ, linear sRGB, CIELAB and colour differences: the colorimetry around the grid.
//!
//! The XYZ → linear sRGB matrix is derived, not copied: the IEC 61966-2-1 primaries (x, y) =
//! R (0.64, 0.33), G (0.30, 0.60), B (0.15, 0.06), scaled so that they sum to the white point,
//! and the white point is D65 as this module's grid integrates it (Y = 1). So a white diffuser
//! under D65 is (1, 1, 1) to float rounding, as the standard means it to be. The standard's own
//! four-decimal matrix ([`XYZ_TO_LINEAR_SRGB_IEC`]) is within 4·10⁻⁴ of it per entry, and maps
//! that white to (1.00001, 1.00008, 0.99983).

use std::sync::LazyLock;

use glam::{DMat3, DVec2, DVec3, Mat3, Vec2, Vec3};

use super::grid;
use super::spectrum::Spectrum;

/// The XYZ → linear sRGB matrix as IEC 61966-2-1 prints it (four decimals, rows R, G, B in the
/// comments; glam stores columns). For comparison: [`xyz_to_linear_srgb`] uses the matrix derived
/// from the same primaries and this grid's D65, which differs by less than 4·10⁻⁴ per entry.
pub const XYZ_TO_LINEAR_SRGB_IEC: Mat3 = Mat3::from_cols_array(&[
    3.2406, -0.9689, 0.0557, // column X
    -1.5372, 1.8758, -0.2040, // column Y
    -0.4986, 0.0415, 1.0570, // column Z
]);

/// The IEC 61966-2-1 (sRGB) primaries' chromaticities, R, G, B.
const SRGB_PRIMARIES: [DVec2; 3] = [DVec2::new(0.64, 0.33), DVec2::new(0.30, 0.60), DVec2::new(0.15, 0.06)];

struct Matrices {
    xyz_to_rgb: DMat3,
    rgb_to_xyz: DMat3,
    /// D65 on the grid, normalised: the XYZ of a white diffuser lit by it, and CIELAB's white.
    d65_white: DVec3,
}

static MATRICES: LazyLock<Matrices> = LazyLock::new(|| {
    let d65 = Spectrum::illuminant("D65").expect("D65 is in the table");
    let d65_white = grid::integrate(|i| d65.samples()[i] as f64);
    let primary = |p: DVec2| DVec3::new(p.x / p.y, 1.0, (1.0 - p.x - p.y) / p.y);
    let unscaled =
        DMat3::from_cols(primary(SRGB_PRIMARIES[0]), primary(SRGB_PRIMARIES[1]), primary(SRGB_PRIMARIES[2]));
    let scale = unscaled.inverse() * d65_white;
    let rgb_to_xyz = unscaled * DMat3::from_diagonal(scale);
    Matrices { xyz_to_rgb: rgb_to_xyz.inverse(), rgb_to_xyz, d65_white }
});

/// Linear sRGB of CIE XYZ (D65 white, Y = 1 for white; module doc for the matrix).
pub fn xyz_to_linear_srgb(xyz: Vec3) -> Vec3 {
    xyz_to_linear_srgb_f64(xyz.as_dvec3()).as_vec3()
}

pub(super) fn xyz_to_linear_srgb_f64(xyz: DVec3) -> DVec3 {
    MATRICES.xyz_to_rgb * xyz
}

/// CIE XYZ of linear sRGB, the inverse of [`xyz_to_linear_srgb`].
pub fn linear_srgb_to_xyz(rgb: Vec3) -> Vec3 {
    linear_srgb_to_xyz_f64(rgb.as_dvec3()).as_vec3()
}

pub(super) fn linear_srgb_to_xyz_f64(rgb: DVec3) -> DVec3 {
    MATRICES.rgb_to_xyz * rgb
}

/// The XYZ of a white diffuser under normalised D65: linear sRGB (1, 1, 1), CIELAB's white here.
pub(super) fn d65_white() -> DVec3 {
    MATRICES.d65_white
}

/// The chromaticity (x, y) of XYZ; (0, 0) for black.
pub fn chromaticity(xyz: Vec3) -> Vec2 {
    let sum = xyz.x + xyz.y + xyz.z;
    if sum == 0.0 { Vec2::ZERO } else { Vec2::new(xyz.x / sum, xyz.y / sum) }
}

/// CIELAB (CIE 1976 L*a*b*) of XYZ relative to the white `white` (e.g. the XYZ of the
/// illuminant on a white diffuser).
pub fn xyz_to_lab(xyz: Vec3, white: Vec3) -> Vec3 {
    lab_f64(xyz.as_dvec3(), white.as_dvec3()).as_vec3()
}

pub(super) fn lab_f64(xyz: DVec3, white: DVec3) -> DVec3 {
    const DELTA: f64 = 6.0 / 29.0;
    let f = |t: f64| if t > DELTA.powi(3) { t.cbrt() } else { t / (3.0 * DELTA * DELTA) + 4.0 / 29.0 };
    let (fx, fy, fz) = (f(xyz.x / white.x), f(xyz.y / white.y), f(xyz.z / white.z));
    DVec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
}

/// CIE 1976 ΔE*ab: the Euclidean distance of two CIELAB colours.
pub fn delta_e_76(lab1: Vec3, lab2: Vec3) -> f32 {
    lab1.distance(lab2)
}

/// CIEDE2000 ΔE₀₀ of two CIELAB colours (Sharma, Wu and Dalal 2005; kL = kC = kH = 1).
pub fn delta_e_2000(lab1: Vec3, lab2: Vec3) -> f32 {
    delta_e_2000_f64(lab1.as_dvec3(), lab2.as_dvec3()) as f32
}

fn delta_e_2000_f64(lab1: DVec3, lab2: DVec3) -> f64 {
    let (l1, a1, b1) = (lab1.x, lab1.y, lab1.z);
    let (l2, a2, b2) = (lab2.x, lab2.y, lab2.z);
    let pow7 = |c: f64| c.powi(7);
    let c_mean = (a1.hypot(b1) + a2.hypot(b2)) / 2.0;
    let g = 0.5 * (1.0 - (pow7(c_mean) / (pow7(c_mean) + pow7(25.0))).sqrt());
    let (a1p, a2p) = ((1.0 + g) * a1, (1.0 + g) * a2);
    let (c1p, c2p) = (a1p.hypot(b1), a2p.hypot(b2));
    let hue =
        |b: f64, a: f64| if b == 0.0 && a == 0.0 { 0.0 } else { b.atan2(a).to_degrees().rem_euclid(360.0) };
    let (h1p, h2p) = (hue(b1, a1p), hue(b2, a2p));
    let chroma_zero = c1p * c2p == 0.0;
    let dh = h2p - h1p;
    let dhp = match () {
        _ if chroma_zero => 0.0,
        _ if dh.abs() <= 180.0 => dh,
        _ if dh > 180.0 => dh - 360.0,
        _ => dh + 360.0,
    };
    let d_lp = l2 - l1;
    let d_cp = c2p - c1p;
    let d_hp = 2.0 * (c1p * c2p).sqrt() * (dhp.to_radians() / 2.0).sin();
    let lp_mean = (l1 + l2) / 2.0;
    let cp_mean = (c1p + c2p) / 2.0;
    let hp_mean = match () {
        _ if chroma_zero => h1p + h2p,
        _ if (h1p - h2p).abs() <= 180.0 => (h1p + h2p) / 2.0,
        _ if h1p + h2p < 360.0 => (h1p + h2p + 360.0) / 2.0,
        _ => (h1p + h2p - 360.0) / 2.0,
    };
    let cos = |deg: f64| deg.to_radians().cos();
    let t = 1.0 - 0.17 * cos(hp_mean - 30.0) + 0.24 * cos(2.0 * hp_mean) + 0.32 * cos(3.0 * hp_mean + 6.0)
        - 0.20 * cos(4.0 * hp_mean - 63.0);
    let d_theta = 30.0 * (-((hp_mean - 275.0) / 25.0).powi(2)).exp();
    let r_c = 2.0 * (pow7(cp_mean) / (pow7(cp_mean) + pow7(25.0))).sqrt();
    let s_l = 1.0 + 0.015 * (lp_mean - 50.0).powi(2) / (20.0 + (lp_mean - 50.0).powi(2)).sqrt();
    let s_c = 1.0 + 0.045 * cp_mean;
    let s_h = 1.0 + 0.015 * cp_mean * t;
    let r_t = -(2.0 * d_theta).to_radians().sin() * r_c;
    let (l, c, h) = (d_lp / s_l, d_cp / s_c, d_hp / s_h);
    (l * l + c * c + h * h + r_t * c * h).sqrt()
}

/// The sRGB transfer function (IEC 61966-2-1), linear → encoded, for values in 0..=1.
pub fn srgb_encode(linear: f32) -> f32 {
    let v = linear as f64;
    (if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }) as f32
}

/// The sRGB transfer function's inverse, encoded → linear, for values in 0..=1.
pub fn srgb_decode(encoded: f32) -> f32 {
    let v = encoded as f64;
    (if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derived_matrix_is_the_standards_to_its_four_decimals() {
        let derived = MATRICES.xyz_to_rgb.as_mat3();
        // The standard's entries are rounded to 10⁻⁴ (its -0.9689 is 3.7·10⁻⁴ from the exact
        // inverse for its own white), and its D65 is (0.3127, 0.3290) where the CIE table
        // integrates to (0.31272, 0.32903).
        let bound = 4e-4;
        let diff = (derived - XYZ_TO_LINEAR_SRGB_IEC).to_cols_array().map(f32::abs);
        assert!(diff.iter().all(|&d| d < bound), "{derived} vs {XYZ_TO_LINEAR_SRGB_IEC}: {diff:?}");
        let white = xyz_to_linear_srgb(d65_white().as_vec3());
        assert!((white - Vec3::ONE).abs().max_element() < 1e-6, "{white}");
    }

    #[test]
    fn ciede2000_matches_sharma_wu_dalal_test_pairs() {
        // (Lab 1, Lab 2, ΔE₀₀) from Sharma, Wu and Dalal (2005), Table 1 (pairs 1, 7, 17, 25).
        let pairs = [
            ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
            ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
            ([50.0, 2.5, 0.0], [73.0, 25.0, -18.0], 27.1492),
            ([60.2574, -34.0099, 36.2677], [60.4626, -34.1751, 39.4387], 1.2644),
        ];
        for (a, b, expected) in pairs {
            let de = delta_e_2000(Vec3::from(a), Vec3::from(b));
            assert!((de - expected).abs() < 1e-4, "{a:?} {b:?}: {de} vs {expected}");
            assert_eq!(de, delta_e_2000(Vec3::from(b), Vec3::from(a)));
        }
    }

    #[test]
    fn srgb_transfer_round_trips() {
        for i in 0..=255 {
            let e = i as f32 / 255.0;
            assert!((srgb_encode(srgb_decode(e)) - e).abs() < 1e-6, "{i}");
        }
    }
}
