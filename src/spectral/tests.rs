//! The module's properties, each against a published number or an exact identity.

use glam::{Vec2, Vec3};

use super::grid::{self, BINS};
use super::tables::CHECKER_COLORIMETRY;
use super::*;

fn d65() -> Spectrum {
    Spectrum::illuminant("D65").unwrap()
}

fn white() -> Spectrum {
    Spectrum::constant(1.0).unwrap()
}

/// CIELAB of linear sRGB, D65 white (how the images are viewed).
fn lab(rgb: Vec3) -> Vec3 {
    xyz_to_lab(linear_srgb_to_xyz(rgb), linear_srgb_to_xyz(Vec3::ONE))
}

fn srgb8(rgb: Vec3) -> [u8; 3] {
    rgb.to_array().map(|c| (srgb_encode(c.clamp(0.0, 1.0)) * 255.0).round() as u8)
}

#[test]
fn a_white_diffuser_under_d65_is_srgb_white() {
    // The matrix is derived from this D65 (colorimetry.rs): what is left is f32 rounding.
    const WHITE_TOLERANCE: f32 = 1e-6;
    let rgb = product_rgb(&white(), &d65());
    assert!((rgb - Vec3::ONE).abs().max_element() < WHITE_TOLERANCE, "{rgb}");
    assert_eq!(srgb8(rgb), [255, 255, 255]);
    // The standard's own four-decimal matrix, for the record (colorimetry.rs's module doc).
    let iec = XYZ_TO_LINEAR_SRGB_IEC * product_xyz(&white(), &d65());
    assert!((iec - Vec3::new(1.00001, 1.00008, 0.99983)).abs().max_element() < 2e-5, "{iec}");
}

#[test]
fn a_white_diffuser_under_a_has_the_chromaticity_of_a() {
    // CIE 015:2018, Table 5: A at (0.44758, 0.40745) for the 2° observer. Ours interpolates the
    // 5 nm table linearly to 1 nm, which moves the fifth decimal.
    const CHROMATICITY_TOLERANCE: f32 = 5e-5;
    let xyz = product_xyz(&white(), &Spectrum::illuminant("A").unwrap());
    assert!((xyz.y - 1.0).abs() < 1e-6, "normalised: {xyz}");
    let xy = chromaticity(xyz);
    assert!((xy - Vec2::new(0.44758, 0.40745)).abs().max_element() < CHROMATICITY_TOLERANCE, "{xy}");
}

#[test]
fn every_illuminant_loads_normalised_and_answers_to_its_aliases() {
    for name in illuminant_names() {
        let s = Spectrum::illuminant(name).unwrap();
        assert!((s.luminance() - 1.0).abs() < 1e-6, "{name}: Y = {}", s.luminance());
        assert_eq!(Spectrum::illuminant(&name.to_lowercase()).unwrap(), s, "{name}, lower case");
    }
    assert_eq!(Spectrum::illuminant("F11").unwrap(), Spectrum::illuminant("FL11").unwrap());
    assert_eq!(Spectrum::illuminant(" led-b3 ").unwrap(), Spectrum::illuminant("LED-B3").unwrap());
    // The D65 chromaticity the matrix's white is: CIE 015:2018 gives (0.31272, 0.32903).
    let xy = chromaticity(d65().xyz());
    assert!((xy - Vec2::new(0.31272, 0.32903)).abs().max_element() < 2e-5, "{xy}");
}

#[test]
fn a_blackbody_at_2856_k_is_a_and_at_6504_k_is_near_d65() {
    let a = chromaticity(Spectrum::blackbody(2856.0).unwrap().xyz());
    let table_a = chromaticity(Spectrum::illuminant("A").unwrap().xyz());
    // A is defined as this blackbody; the table ends at 780 nm (flat beyond, where Planck rises
    // on): measured 2.2·10⁻⁵ apart.
    assert!((a - table_a).abs().max_element() < 5e-5, "{a} vs {table_a}");
    // D65's correlated colour temperature is 6504 K, but it lies off the Planckian locus
    // (measured Δuv 0.0032, Δxy 0.0055).
    let bb = chromaticity(Spectrum::blackbody(6504.0).unwrap().xyz());
    let d = chromaticity(d65().xyz());
    let uv = |xy: Vec2| Vec2::new(4.0 * xy.x, 6.0 * xy.y) / (-2.0 * xy.x + 12.0 * xy.y + 3.0);
    let duv = uv(bb).distance(uv(d));
    assert!((0.002..0.004).contains(&duv), "Δuv = {duv}: {bb} vs {d}");
    assert!(bb.distance(d) < 0.006, "{bb} vs {d}");
}

#[test]
fn colorchecker_under_d65_matches_its_published_colorimetry() {
    // Ours: the measured reflectance under D65, integrated. Theirs: BabelColor's xyY under D50,
    // adapted to D65 with Bradford and rounded to 8-bit sRGB (data/…_srgb.csv): the bound's
    // doc says what it bounds.
    const PATCH_DE2000: f32 = COLORCHECKER_DE2000;
    let mut worst = (0.0, "");
    for (name, published) in colorchecker_names().iter().zip(CHECKER_COLORIMETRY.iter()) {
        assert_eq!(colorchecker_srgb8(name), Ok(published.srgb8));
        // Clamped as a render is: "cyan" is outside sRGB (red < 0), its published 8 bits too.
        let ours = product_rgb(&Spectrum::colorchecker(name).unwrap(), &d65()).clamp(Vec3::ZERO, Vec3::ONE);
        let theirs = Vec3::from(published.srgb8.map(|c| srgb_decode(c as f32 / 255.0)));
        let de = delta_e_2000(lab(ours), lab(theirs));
        if de > worst.0 {
            worst = (de, name);
        }
    }
    assert!(worst.0 < PATCH_DE2000, "worst patch {} at ΔE00 {}", worst.1, worst.0);
}

#[test]
fn colorchecker_under_d50_reproduces_its_published_xyy() {
    // The same data set's two halves agree: its spectra under D50 give its xyY under D50, to the
    // published four decimals (plus the 10 nm table's interpolation).
    const XY_TOLERANCE: f32 = 1.5e-3;
    let d50 = Spectrum::illuminant("D50").unwrap();
    for (name, published) in colorchecker_names().iter().zip(CHECKER_COLORIMETRY.iter()) {
        let xyz = product_xyz(&Spectrum::colorchecker(name).unwrap(), &d50);
        let [x, y, big_y] = published.xyy_d50.map(|v| v as f32);
        let xy = chromaticity(xyz);
        assert!((xy - Vec2::new(x, y)).abs().max_element() < XY_TOLERANCE, "{name}: {xy} vs ({x}, {y})");
        assert!((xyz.y - big_y).abs() < 2e-3, "{name}: Y {} vs {big_y}", xyz.y);
    }
}

#[test]
fn patch_names_are_case_insensitive_and_accept_the_full_name() {
    let a = Spectrum::colorchecker("Dark Skin").unwrap();
    assert_eq!(a, Spectrum::colorchecker("dark skin").unwrap());
    assert_eq!(
        Spectrum::colorchecker("white 9.5 (.05 D)").unwrap(),
        Spectrum::colorchecker("White 9.5").unwrap()
    );
    assert_eq!(colorchecker_names().len(), 24);
}

#[test]
fn per_bin_integration_gives_the_products_numbers() {
    let k = Spectrum::colorchecker("orange").unwrap();
    let light = Spectrum::illuminant("FL11").unwrap().scaled(0.7).unwrap();
    let product = k.product(&light);
    assert_eq!(product_rgb(&k, &light), spectrum_to_rgb(product.samples()));
    assert_eq!(product_rgb(&light, &k), product_rgb(&k, &light));
    assert_eq!(product_xyz(&k, &light), spectrum_to_xyz(product.samples()));
    assert_eq!(emission_rgb(&product), product_rgb(&white(), &product));
    // A weighted sum per bin, then integrated, is the weighted sum of the products' colours: the
    // equation's structure. Only the order of the f32 roundings differs.
    let k2 = Spectrum::reflectance_from_rgb(Vec3::new(0.2, 0.5, 0.1)).unwrap();
    let light2 = Spectrum::blackbody(3200.0).unwrap();
    let (f1, f2) = (0.37f32, 1.9f32);
    let per_bin: Vec<f32> = (0..BINS)
        .map(|i| f1 * (k.samples()[i] * light.samples()[i]) + f2 * (k2.samples()[i] * light2.samples()[i]))
        .collect();
    let summed = f1 * product_rgb(&k, &light) + f2 * product_rgb(&k2, &light2);
    let diff = (spectrum_to_rgb(&per_bin) - summed).abs().max_element();
    assert!(diff < 1e-6, "{diff}");
}

#[test]
fn an_rgb_light_on_a_white_diffuser_gives_its_rgb() {
    for rgb in
        [Vec3::ONE, Vec3::new(2.0, 2.0, 2.0), Vec3::new(1.0, 0.5, 0.25), Vec3::new(3.0, 0.2, 0.9), Vec3::ZERO]
    {
        let light = Spectrum::emission_from_rgb(rgb).unwrap();
        let back = product_rgb(&white(), &light);
        assert!((back - rgb).abs().max_element() < 2e-6 * rgb.max_element().max(1.0), "{rgb}: {back}");
    }
    assert_eq!(Spectrum::emission_from_rgb(Vec3::ONE).unwrap(), d65());
}

#[test]
fn upsampled_rgb_round_trips_over_the_srgb_cube() {
    // Measured over these 729 colours: ΔE00 ≤ 5.8·10⁻⁶, |Δ linear RGB| ≤ 7.5·10⁻⁹ (over 33³
    // colours at steps of 1/32: 9.6·10⁻⁶ and 1.5·10⁻⁸). The fit stops at a CIELAB residual of
    // 10⁻⁷ and the spectrum is stored in f32; the bounds leave an order of magnitude or more
    // for another libm's cbrt and pow.
    const ROUND_TRIP_DE2000: f32 = 1e-4;
    const ROUND_TRIP_RGB: f32 = 1e-6;
    let steps = 8;
    let (mut worst_de, mut worst_rgb) = ((0.0, Vec3::ZERO), (0.0, Vec3::ZERO));
    for r in 0..=steps {
        for g in 0..=steps {
            for b in 0..=steps {
                let encoded = Vec3::new(r as f32, g as f32, b as f32) / steps as f32;
                let rgb = Vec3::from(encoded.to_array().map(srgb_decode));
                let back = product_rgb(&Spectrum::reflectance_from_rgb(rgb).unwrap(), &d65());
                let de = delta_e_2000(lab(rgb), lab(back));
                let e = (back - rgb).abs().max_element();
                if de > worst_de.0 {
                    worst_de = (de, encoded);
                }
                if e > worst_rgb.0 {
                    worst_rgb = (e, encoded);
                }
            }
        }
    }
    assert!(worst_de.0 < ROUND_TRIP_DE2000, "ΔE00 {} at sRGB {}", worst_de.0, worst_de.1);
    assert!(worst_rgb.0 < ROUND_TRIP_RGB, "|Δ| {} at sRGB {}", worst_rgb.0, worst_rgb.1);
}

#[test]
fn upsampled_reflectances_are_reflectances() {
    for rgb in [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.9, 1.0, 1.0),
    ] {
        let s = Spectrum::reflectance_from_rgb(rgb).unwrap();
        assert!(s.samples().iter().all(|v| (0.0..=1.0).contains(v)), "{rgb}: {s:?}");
    }
    let bright = Spectrum::reflectance_from_rgb(Vec3::new(2.0, 1.0, 0.5)).unwrap();
    assert!((product_rgb(&bright, &d65()) - Vec3::new(2.0, 1.0, 0.5)).abs().max_element() < 1e-5);
    assert_eq!(Spectrum::reflectance_from_rgb(Vec3::ZERO).unwrap(), Spectrum::zero());
    assert_eq!(Spectrum::reflectance_from_rgb(Vec3::splat(0.3)).unwrap(), Spectrum::constant(0.3).unwrap());
}

#[test]
fn the_metamers_match_under_d65_and_differ_under_a_and_fl11() {
    // Under D65 the metameric black adds nothing but f32 rounding: the same 8-bit sRGB, and a
    // linear difference far below one LSB. Under A and FL11 the grey paint and its metamer are a
    // ΔE00 of 12.3 and 14.4 apart (as displayed, D65 white); 10 leaves margin.
    const MATCH_RGB: f32 = 1e-5;
    const DIFFER_DE2000: f32 = 10.0;
    let m = metamers();
    assert!(m.metamer.samples().iter().all(|v| (0.05 - 1e-6..=0.95 + 1e-6).contains(v)));
    let (p, q) = (product_rgb(&m.paint, &d65()), product_rgb(&m.metamer, &d65()));
    assert!((p - q).abs().max_element() < MATCH_RGB, "{p} vs {q}");
    assert_eq!(srgb8(p), srgb8(q));
    for name in ["A", "FL11"] {
        let light = Spectrum::illuminant(name).unwrap();
        let (p, q) = (product_rgb(&m.paint, &light), product_rgb(&m.metamer, &light));
        let de = delta_e_2000(lab(p), lab(q));
        assert!(de > DIFFER_DE2000, "{name}: ΔE00 {de}");
    }
}

#[test]
fn bad_input_says_what_is_wrong() {
    use SpectrumError as E;
    assert_eq!(Spectrum::tabulated(&[[500.0, 1.0]]), Err(E::TooFewSamples { count: 1 }));
    assert_eq!(
        Spectrum::tabulated(&[[400.0, 1.0], [500.0, 1.0], [500.0, 2.0]]),
        Err(E::WavelengthNotIncreasing { index: 2, nm: 500.0, previous: 500.0 })
    );
    assert_eq!(
        Spectrum::tabulated(&[[400.0, 1.0], [f32::NAN, 1.0]]).unwrap_err().to_string(),
        "sample 1: wavelength NaN nm is not a finite number"
    );
    assert_eq!(
        Spectrum::tabulated(&[[400.0, 1.0], [450.0, -0.5]]),
        Err(E::BadValue { index: 1, nm: 450.0, value: -0.5 })
    );
    // All outside the grid, below or above; touching it or straddling it is a spectrum.
    assert_eq!(
        Spectrum::tabulated(&[[100.0, 1.0], [300.0, 1.0]]),
        Err(E::OutsideGrid { first: 100.0, last: 300.0 })
    );
    assert_eq!(
        Spectrum::tabulated(&[[900.0, 1.0], [1000.0, 1.0]]).unwrap_err().to_string(),
        "its samples lie in 900..=1000 nm, all outside the 360–830 nm that colour is computed over: \
         give samples within 360–830 nm"
    );
    for samples in [[[300.0, 1.0], [360.0, 1.0]], [[830.0, 1.0], [900.0, 1.0]], [[300.0, 1.0], [900.0, 1.0]]]
    {
        assert!(Spectrum::tabulated(&samples).is_ok(), "{samples:?}");
    }
    let e = Spectrum::illuminant("D66").unwrap_err().to_string();
    assert!(e.starts_with("unknown illuminant `D66`; known: D65, D50, A, E, FL2"), "{e}");
    let e = Spectrum::colorchecker("dark skn").unwrap_err().to_string();
    assert!(e.starts_with("unknown ColorChecker patch `dark skn`; known: dark skin, light skin"), "{e}");
    assert_eq!(
        Spectrum::blackbody(500.0).unwrap_err().to_string(),
        "blackbody temperature 500 K is outside 1000..=40000 K"
    );
    assert!(Spectrum::blackbody(f32::NAN).is_err());
    assert_eq!(
        Spectrum::reflectance_from_rgb(Vec3::new(0.5, -0.1, 0.0)),
        Err(E::BadRgb { rgb: [0.5, -0.1, 0.0] })
    );
    assert!(Spectrum::emission_from_rgb(Vec3::new(f32::INFINITY, 0.0, 0.0)).is_err());
    let huge = Spectrum::emission_from_rgb(Vec3::splat(f32::MAX)).unwrap().scaled(f32::MAX).unwrap();
    assert!(huge.samples().iter().all(|v| v.is_finite()), "saturates");
    assert_eq!(Spectrum::from_bins(&[1.0; 3]), Err(E::WrongBinCount { count: 3 }));
    assert_eq!(white().scaled(-1.0), Err(E::BadScale { scale: -1.0 }));
    assert_eq!(Spectrum::zero().normalized(), Err(E::NoLuminance));
}

#[test]
fn tabulated_spectra_interpolate_linearly_and_are_flat_beyond_their_ends() {
    let s = Spectrum::tabulated(&[[400.0, 0.2], [500.0, 0.6], [600.0, 0.1]]).unwrap();
    assert_eq!(s.value_at(360.0), 0.2);
    assert_eq!(s.value_at(450.0), 0.4);
    assert!((s.value_at(550.0) - 0.35).abs() < 1e-6);
    assert_eq!(s.value_at(830.0), 0.1);
    assert_eq!(s.samples().len(), BINS);
    assert_eq!(grid::wavelengths_nm().next(), Some(360.0));
    let n = s.normalized().unwrap();
    assert!((n.luminance() - 1.0).abs() < 1e-6);
}
