//! Spectral shading end to end: the equation evaluated per wavelength by the CPU reference
//! against the products the GPU reads, and the colorimetry of what the GPU renders (validation
//! on): a white diffuser under D65 and under A, the ColorChecker under D65, and RGB values
//! rendered spectrally under white light. tests/conformance.rs holds the GPU to the reference
//! in spectral scenes too; tests/cli.rs has the bad-input cases.

mod common;

use glam::{Vec2, Vec3};
use vkshade::frame::{Frame, PixelFormat, Pixels, RenderOptions};
use vkshade::frame::{Pass, Passes};
use vkshade::scene::Scene;
use vkshade::shading::{ColorModel, Interpolation, SpecularModel, Terms, Viewer};
use vkshade::spectral::{self, Spectrum};

use common::with_renderer;

const MODES: [Interpolation; 3] = [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong];

/// One LSB: the per-wavelength evaluation sums the same products as the fast path in another
/// order of f32 roundings (a few 10⁻⁷ relative), which can move a value across an 8-bit
/// rounding boundary, never further.
const PER_WAVELENGTH_LSB: u8 = 1;

/// A white diffuser under D65 is (1, 1, 1) to f32 rounding (the spectral module's
/// `a_white_diffuser_under_d65_is_srgb_white`); the GPU's sRGB encoder rounds that to 255, or
/// one below where the rounding falls under 1.
const WHITE_LSB: u8 = 1;

/// The chromaticity of A from an unclamped float render: f32 roundings of the product and of
/// the XYZ ↔ sRGB matrices (the table's own precision is the spectral module's test).
const FLOAT_CHROMATICITY: f32 = 1e-5;

/// From an 8-bit sRGB render of A at half its intensity (inside the gamut): half a step of
/// the sRGB encoding on each channel, the blue one near 0.16 linear, moves xy by less than
/// this.
const SRGB8_CHROMATICITY: f32 = 2e-3;

/// Mesa's sRGB encoder is a table within 0.6 of a step of the exact curve (explain.rs), so a
/// rendered byte may be one off `round(255·encode(x))`.
const ENCODER_LSB: u8 = 1;

/// A rendered patch against its published sRGB: the spectral module's bound for the
/// integrated colour ([`spectral::COLORCHECKER_DE2000`]) plus the render's own 8-bit
/// encoding, which moves a patch by up to half a step per channel (measured over the chart:
/// at most 0.5 ΔE00 from its exact colour).
const RENDERED_PATCH_DE2000: f32 = spectral::COLORCHECKER_DE2000 + 0.7;

/// RGB values rendered spectrally under grey (D65-coloured) lights: every product is
/// `k(λ)·g·D65(λ)`, whose colour is `g·k` to the upsampling's round trip (1.5·10⁻⁸, the spectral
/// module), far below a step; the rest is the f32 rounding of the products in another order.
const RGB_ROUND_TRIP_LSB: u8 = 1;

fn scene_file(name: &str) -> Scene {
    let path = common::data(&format!("scenes/{name}"));
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The largest difference of two 8-bit frames, per channel.
fn max_difference(a: &Frame, b: &Frame) -> u8 {
    let (a, b) = (a.color.as_rgba8().unwrap(), b.color.as_rgba8().unwrap());
    assert_eq!(a.dimensions(), b.dimensions());
    a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| x.abs_diff(*y)).max().unwrap()
}

/// The variants of the spectral scene the per-wavelength check runs: every term and light
/// kind, some terms off, Phong's specular with the infinite viewer, two-sided.
fn variants() -> Vec<(&'static str, Scene)> {
    let base = scene_file("spectral-lights.toml");
    let mut some_terms = base.clone();
    some_terms.shading.terms = Terms { ambient: true, specular: true, ..Terms::NONE };
    let mut phong = base.clone();
    (phong.shading.specular, phong.shading.viewer) = (SpecularModel::Phong, Viewer::Infinite);
    let mut two_sided = base.clone();
    two_sided.shading.two_sided = true;
    two_sided.image.color = vkshade::scene::ColorEncoding::Srgb;
    vec![
        ("all-terms", base),
        ("ambient-specular", some_terms),
        ("phong-infinite", phong),
        ("two-sided-srgb", two_sided),
    ]
}

#[test]
fn the_equation_per_wavelength_is_the_products_within_one_lsb() {
    let options = RenderOptions::default();
    let mut worst = (0, String::new());
    for (name, mut scene) in variants() {
        for mode in MODES {
            scene.shading.interpolation = mode;
            let fast = vkshade::reference::render(&scene, &options);
            let literal = vkshade::reference::render_per_wavelength(&scene, &options);
            let d = max_difference(&fast, &literal);
            assert!(d <= PER_WAVELENGTH_LSB, "{name}, {mode}: {d} LSB apart");
            if d >= worst.0 {
                worst = (d, format!("{name}, {mode}"));
            }
        }
    }
    // The float colours, unclamped: how far apart the two are before 8-bit rounding.
    let float = RenderOptions { format: PixelFormat::Rgba32Float, ..options };
    let mut scene = scene_file("spectral-lights.toml");
    let mut largest = 0.0f32;
    for mode in MODES {
        scene.shading.interpolation = mode;
        let (Pixels::Rgba32F(a), Pixels::Rgba32F(b)) = (
            vkshade::reference::render(&scene, &float).color,
            vkshade::reference::render_per_wavelength(&scene, &float).color,
        ) else {
            panic!("float frames")
        };
        let d = a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
        largest = largest.max(d);
    }
    assert!(largest < 1e-5, "{largest}");
    eprintln!("per wavelength vs products: at most {} LSB ({}), {largest:.1e} in float", worst.0, worst.1);
}

#[test]
fn a_scene_in_rgb_renders_as_before_per_wavelength_or_not() {
    let scene = Scene::demo_sized(Some((96, 54)));
    let options = RenderOptions::default();
    assert_eq!(
        vkshade::reference::render(&scene, &options).color.as_rgba8(),
        vkshade::reference::render_per_wavelength(&scene, &options).color.as_rgba8()
    );
}

/// A plane facing the camera, filling an orthographic `size`² view, lit head-on by a
/// directional light of `intensity`, its `diffuse` as given, only the diffuse term on.
fn head_on(diffuse: &str, intensity: &str, size: u32) -> Scene {
    common::scene(&format!(
        "[image]\nwidth = {size}\nheight = {size}\n\
         [camera]\nprojection = \"orthographic\"\nheight = 2\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nnear = 1\nfar = 5\n\
         [shading]\ncolor_model = \"spectral\"\nterms = [\"diffuse\"]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0, 0, -1]\nintensity = {intensity}\n\
         [materials.m]\ndiffuse = {diffuse}\n\
         [[objects]]\nmesh = \"plane\"\nmaterial = \"m\"\nscale = 3\n"
    ))
}

const WHITE: &str = "{ spectrum = [[360, 1], [830, 1]] }";

/// Linear sRGB of an sRGB-encoded 8-bit pixel.
fn linear(p: [u8; 4]) -> Vec3 {
    Vec3::from_array([p[0], p[1], p[2]].map(|c| spectral::srgb_decode(c as f32 / 255.0)))
}

/// CIELAB of linear sRGB, D65 white (as the image is viewed).
fn lab(rgb: Vec3) -> Vec3 {
    spectral::xyz_to_lab(spectral::linear_srgb_to_xyz(rgb), spectral::linear_srgb_to_xyz(Vec3::ONE))
}

#[test]
fn a_white_diffuser_under_d65_renders_white_and_under_a_the_chromaticity_of_a() {
    let a_xy = spectral::chromaticity(Spectrum::illuminant("A").unwrap().xyz());
    let float = RenderOptions { format: PixelFormat::Rgba32Float, ..RenderOptions::default() };
    let (white, a_float, a_srgb8) = with_renderer(|r| {
        let mut render = |scene: &Scene, options: &RenderOptions| r.render(scene, options).unwrap();
        let white = render(&head_on(WHITE, "{ illuminant = \"D65\" }", 8), &RenderOptions::default());
        let a = head_on(WHITE, "{ illuminant = \"A\" }", 8);
        let a_float = render(&a, &float);
        let a_half = head_on(WHITE, "{ illuminant = \"A\", scale = 0.5 }", 8);
        (white, a_float, render(&a_half, &RenderOptions::default()))
    });
    for p in white.color.as_rgba8().unwrap().pixels() {
        assert!(p.0[..3].iter().all(|&c| c >= 255 - WHITE_LSB), "{:?}", p.0);
    }
    let Pixels::Rgba32F(img) = &a_float.color else { panic!("float") };
    let rgb = Vec3::from_slice(&img.get_pixel(4, 4).0[..3]);
    let xyz = spectral::linear_srgb_to_xyz(rgb);
    assert!((xyz.y - 1.0).abs() < 1e-5, "Y = 1 at intensity 1: {xyz}");
    let xy = spectral::chromaticity(xyz);
    assert!((xy - a_xy).abs().max_element() < FLOAT_CHROMATICITY, "{xy} vs A's {a_xy}");
    let p = a_srgb8.color.as_rgba8().unwrap().get_pixel(4, 4).0;
    let xy8 = spectral::chromaticity(spectral::linear_srgb_to_xyz(linear(p)));
    assert!((xy8 - a_xy).abs().max_element() < SRGB8_CHROMATICITY, "{p:?}: {xy8} vs A's {a_xy}");
    assert!(xy8.distance(Vec2::new(0.3127, 0.3290)) > 0.1, "A is far from white");
}

#[test]
fn each_colorchecker_patch_under_d65_renders_its_published_srgb() {
    let names = spectral::colorchecker_names();
    let frames: Vec<Frame> = with_renderer(|r| {
        names
            .iter()
            .map(|name| {
                let scene =
                    head_on(&format!("{{ colorchecker = \"{name}\" }}"), "{ illuminant = \"D65\" }", 4);
                r.render(&scene, &RenderOptions::default()).unwrap()
            })
            .collect()
    });
    let d65 = Spectrum::illuminant("D65").unwrap();
    let (mut worst, mut worst_encoding) = ((0.0, ""), 0.0f32);
    for (name, frame) in names.iter().zip(&frames) {
        let p = frame.color.as_rgba8().unwrap().get_pixel(2, 2).0;
        // The render is the patch's colour, integrated, clamped and encoded.
        let exact =
            spectral::product_rgb(&Spectrum::colorchecker(name).unwrap(), &d65).clamp(Vec3::ZERO, Vec3::ONE);
        let expected = exact.to_array().map(|c| (spectral::srgb_encode(c) * 255.0).round() as u8);
        for c in 0..3 {
            assert!(
                p[c].abs_diff(expected[c]) <= ENCODER_LSB,
                "{name}: rendered {p:?}, integrated {expected:?}"
            );
        }
        worst_encoding = worst_encoding.max(spectral::delta_e_2000(lab(linear(p)), lab(exact)));
        let published = spectral::colorchecker_srgb8(name).unwrap();
        let de = spectral::delta_e_2000(
            lab(linear(p)),
            lab(linear([published[0], published[1], published[2], 255])),
        );
        assert!(de < RENDERED_PATCH_DE2000, "{name}: rendered {p:?}, published {published:?}: ΔE00 {de}");
        if de > worst.0 {
            worst = (de, name);
        }
    }
    eprintln!(
        "ColorChecker under D65, rendered: worst ΔE00 {:.2} ({}) from the published sRGB; the 8-bit encoding \
         alone at most {worst_encoding:.2}",
        worst.0, worst.1
    );
}

/// The sphere and floor of the conformance suite's lit scene with grey lights (numbers: D65
/// in a spectral scene) and coloured materials.
fn grey_lit() -> Scene {
    common::scene(
        "[image]\nwidth = 128\nheight = 96\n\
         [camera]\neye = [0.5, 1.5, 4.5]\ntarget = [0, 0.3, 0]\nfov_y = 45\n\
         [ambient]\nintensity = 0.3\n\
         [[lights]]\nkind = \"point\"\nposition = [1.2, 2.0, 1.8]\nintensity = 1.8\nattenuation = [1, 0.1, 0.05]\nambient = 0.1\n\
         [[lights]]\nkind = \"spot\"\nposition = [0, 3, 0.5]\ndirection = [0, -1, -0.1]\ncutoff = 25\nexponent = 6\nintensity = 0.7\n\
         [materials.shiny]\npreset = \"plastic\"\ncolor = [0.9, 0.5, 0.3]\nshininess = 60\nemissive = [0.02, 0.0, 0.05]\n\
         [materials.floor]\npreset = \"planet\"\ncolor = [0.2, 0.6, 0.4]\n\
         [[objects]]\nmesh = \"sphere\"\nmaterial = \"shiny\"\ntranslate = [0, 0.8, 0]\n\
         [[objects]]\nmesh = \"plane\"\nmaterial = \"floor\"\nrotate = [-90, 0, 0]\nscale = 3\ntranslate = [0, -0.2, 0]\n",
    )
}

#[test]
fn rgb_values_rendered_spectrally_under_grey_lights_are_the_rgb_render() {
    let options = RenderOptions::default();
    let differences = with_renderer(|r| {
        let mut pairs = Vec::new();
        for (name, rgb) in
            [("grey lights", grey_lit()), ("the demo's coloured lights", Scene::demo_sized(Some((192, 108))))]
        {
            for mode in MODES {
                let mut rgb = rgb.clone();
                rgb.shading.interpolation = mode;
                let mut spectral = rgb.clone();
                spectral.set_color_model(ColorModel::Spectral).unwrap();
                let (a, b) = (r.render(&rgb, &options).unwrap(), r.render(&spectral, &options).unwrap());
                pairs.push((name, mode, max_difference(&a, &b)));
            }
        }
        pairs
    });
    for &(name, mode, d) in &differences {
        if name == "grey lights" {
            assert!(d <= RGB_ROUND_TRIP_LSB, "{name}, {mode}: {d} LSB");
        }
    }
    // Coloured lights: a product of two upsampled spectra is not the product of their RGBs, so
    // the demo differs (what spectral shading is for); measured, not bounded.
    eprintln!("RGB vs spectral renders of RGB values (max LSB): {differences:?}");
}

/// The four term passes and the float colour add the same products in another order (see
/// tests/passes.rs); relative to the terms' magnitudes, since in a spectral scene a product
/// outside the sRGB gamut has negative components and the terms may partly cancel.
const TERM_SUM_REL: f32 = 1e-5;
/// [`TERM_SUM_REL`] for Gouraud, where the colour and each term are interpolated apart: a thin
/// triangle's plane setup (near a silhouette) scales the vertices' roundings by how fast the
/// value changes across it (tests/vertex_colors.rs has the same bound; measured here 2.3·10⁻⁵,
/// faceted and Phong 7.3·10⁻⁷).
const GOURAUD_TERM_SUM_REL: f32 = 5e-5;
/// The floor under [`TERM_SUM_REL`], six orders of magnitude below one 8-bit step.
const TERM_SUM_ABS: f32 = 1e-8;

#[test]
fn a_spectral_scenes_term_passes_add_up_to_its_colour() {
    let options =
        RenderOptions { format: PixelFormat::Rgba32Float, read_depth: false, passes: Passes::all() };
    let frames = with_renderer(|r| {
        MODES.map(|mode| {
            let mut scene = scene_file("spectral-lights.toml");
            scene.shading.interpolation = mode;
            r.render(&scene, &options).unwrap()
        })
    });
    for (mode, frame) in MODES.into_iter().zip(&frames) {
        let Pixels::Rgba32F(color) = &frame.color else { panic!("a float frame") };
        let terms = Pass::TERMS.map(|t| frame.pass(t).expect("asked for").f32s());
        for (i, c) in color.pixels().enumerate() {
            for k in 0..3 {
                let parts = terms.map(|t| t[3 * i + k]);
                let sum: f32 = parts.iter().sum();
                let size: f32 = parts.iter().map(|v| v.abs()).sum();
                let rel = if mode == Interpolation::Gouraud { GOURAUD_TERM_SUM_REL } else { TERM_SUM_REL };
                let bound = rel * size + TERM_SUM_ABS;
                assert!(
                    (sum - c.0[k]).abs() <= bound,
                    "{mode}: pixel {i} channel {k}: {parts:?} vs {}",
                    c.0[k]
                );
            }
        }
        for (t, values) in Pass::TERMS.iter().zip(terms) {
            assert!(values.iter().any(|&v| v > 1e-3), "{mode}: {t} is empty");
        }
    }
}
