//! Why spectral shading matters, as one labelled sheet: two paints that are metamers under
//! daylight ([`crate::spectral::metamers`]: the ColorChecker's "neutral 6.5" and that grey plus
//! a metameric black of D65), rendered under D65, illuminant A (tungsten) and F11 (a
//! tri-band fluorescent tube), a column each; in `color_model = "spectral"` (top row), where
//! they match under D65 and part under the others, and in `"rgb"` (bottom row), where each is
//! its colour under D65 and so they can never differ.
//!
//! The scene is `examples/metamers.toml` ([`SCENE_TOML`]: two evenly lit patches), or any
//! spectral scene:
//! [`relit`] gives each light and `I_La` the column's illuminant at the luminance the scene
//! gave it, and [`Scene::set_color_model`] makes the RGB row. Each panel's second label is the
//! CIEDE2000 difference of the pixels at the centres of the first two objects, as displayed
//! (linear sRGB to CIELAB, D65 white). The binary's `explain` command writes the sheet.

use std::sync::Arc;

use glam::Vec3;
use image::RgbaImage;

use crate::error::{InputError, Result};
use crate::frame::{Frame, RenderOptions};
use crate::output::sheet::{ContactSheet, SheetLayout};
use crate::scene::Scene;
use crate::shading::ColorModel;
use crate::shading::light::Intensity;
use crate::spectral::{self, Spectrum};

/// The demo's scene: the two paints as patches side by side, under a D65 light and ambient.
pub const SCENE_TOML: &str = include_str!("../../examples/metamers.toml");

/// The columns, left to right, by the names [`Spectrum::illuminant`] takes.
pub const ILLUMINANTS: [&str; 3] = ["D65", "A", "F11"];

/// The rows, top to bottom.
pub const MODELS: [ColorModel; 2] = [ColorModel::Spectral, ColorModel::Rgb];

/// Label lines under each panel: the column and row, then the difference of the two paints.
const LABEL_LINES: u32 = 2;

/// The demo's scene ([`SCENE_TOML`]) at `size`, if given.
pub fn scene(size: Option<(u32, u32)>) -> Scene {
    let options = crate::scene::parse::ParseOptions { size, ..Default::default() };
    crate::scene::parse::parse_with(SCENE_TOML, None, &options).expect("examples/metamers.toml is valid")
}

/// `scene` (spectral) with every light's intensities and `I_La` replaced by `illuminant`, each
/// at the luminance (Y) it had, so that the picture stays as bright and only the light's
/// spectrum changes.
pub fn relit(scene: &Scene, illuminant: &Spectrum) -> Scene {
    let mut scene = scene.clone();
    let like = |s: &Spectrum| illuminant.scaled(s.luminance().max(0.0)).expect("a luminance is finite");
    if let Some(ambient) = &scene.ambient_spectrum {
        let s = like(ambient);
        scene.ambient = spectral::emission_rgb(&s);
        scene.ambient_spectrum = Some(Arc::new(s));
    }
    for light in &mut scene.lights {
        let Some(spectra) = light.spectra.clone() else { continue };
        for (which, s) in [
            (Intensity::Ambient, &spectra.ambient),
            (Intensity::Diffuse, &spectra.diffuse),
            (Intensity::Specular, &spectra.specular),
        ] {
            let s = like(s);
            light.set(which, spectral::emission_rgb(&s), Some(s));
        }
    }
    scene
}

/// The sheet of `scene` (spectral, with at least two objects), each panel rendered by
/// `render` at the scene's size.
pub fn sheet<F>(mut render: F, scene: &Scene) -> Result<RgbaImage>
where
    F: FnMut(&Scene, &RenderOptions) -> Result<Frame>,
{
    if scene.shading.color_model != ColorModel::Spectral {
        return Err(InputError::new(
            "the metamers sheet needs a scene with `[shading] color_model = \"spectral\"`",
        )
        .into());
    }
    if scene.objects.len() < 2 {
        return Err(
            InputError::new("the metamers sheet compares the first two objects: the scene has one").into()
        );
    }
    let (w, h) = (scene.image.width, scene.image.height);
    let layout = SheetLayout::for_frames(
        ILLUMINANTS.len() * MODELS.len(),
        ILLUMINANTS.len() as u32,
        w,
        h,
        LABEL_LINES,
    );
    let mut sheet = ContactSheet::new(layout)?;
    for (column, name) in ILLUMINANTS.into_iter().enumerate() {
        let illuminant = Spectrum::illuminant(name).expect("the columns are known illuminants");
        let lit = relit(scene, &illuminant);
        for (row, model) in MODELS.into_iter().enumerate() {
            let mut s = lit.clone();
            s.set_color_model(model).map_err(|e| InputError::new(e.to_string()))?;
            let frame = render(&s, &RenderOptions::default())?;
            let image = frame.color.as_rgba8().expect("an 8-bit frame");
            let labels = [
                format!("{name}, color_model = \"{model}\""),
                format!("paint vs metamer: dE00 {:.1}", paint_difference(&s, image)),
            ];
            sheet.set_panel(row * ILLUMINANTS.len() + column, image.as_raw(), w, h, &labels);
        }
    }
    Ok(sheet.finish())
}

/// CIEDE2000 (as displayed: D65 white) between the pixels of `image` (rendered from `scene`)
/// at the centres of the scene's first two objects.
pub fn paint_difference(scene: &Scene, image: &RgbaImage) -> f32 {
    let lab = |i: usize| {
        let (x, y) = centre_pixel(scene, i);
        let p = image.get_pixel(x.min(image.width() - 1), y.min(image.height() - 1)).0;
        let rgb = Vec3::from_array([p[0], p[1], p[2]].map(|c| spectral::srgb_decode(c as f32 / 255.0)));
        spectral::xyz_to_lab(spectral::linear_srgb_to_xyz(rgb), spectral::linear_srgb_to_xyz(Vec3::ONE))
    };
    spectral::delta_e_2000(lab(0), lab(1))
}

/// The pixel where the centre of object `i`'s bounding sphere lands.
fn centre_pixel(scene: &Scene, i: usize) -> (u32, u32) {
    let o = &scene.objects[i];
    let (centre, _) = crate::mesh::bounding_sphere(o.mesh.positions.iter().copied());
    let world = o.transform.matrix().transform_point3(centre);
    let (w, h) = (scene.image.width, scene.image.height);
    let clip = scene.camera.view_proj(w, h) * world.extend(1.0);
    // Vulkan's clip convention: y down, so NDC −1 is the top row.
    let ndc = clip.truncate() / clip.w;
    let to_pixel = |v: f32, size: u32| ((v * 0.5 + 0.5) * size as f32).clamp(0.0, (size - 1) as f32) as u32;
    (to_pixel(ndc.x, w), to_pixel(ndc.y, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::grid;

    /// `spectral::metamers()`'s metamer every 5 nm, as `examples/metamers.toml` writes it:
    /// sampled, then moved (by the least change) so that its linear interpolation has the
    /// metamer's XYZ under D65, which interpolating alone misses by a step in blue.
    fn metamer_every_5_nm() -> Vec<[f64; 2]> {
        use glam::{DMat3, DVec3};
        let m = spectral::metamers();
        let d65 = Spectrum::illuminant("D65").unwrap();
        let weights = grid::bin_weights();
        let mix: Vec<DVec3> = (0..grid::BINS).map(|i| weights[i] * d65.samples()[i] as f64).collect();
        let knots: Vec<usize> = (0..grid::BINS).step_by(5).collect();
        // M_k: the XYZ under D65 of knot k's hat function on the grid.
        let hat = |k: usize, i: usize| (1.0 - (i as f64 - knots[k] as f64).abs() / 5.0).max(0.0);
        let m_k: Vec<DVec3> =
            (0..knots.len()).map(|k| (0..grid::BINS).map(|i| mix[i] * hat(k, i)).sum()).collect();
        let s0: Vec<f64> = knots.iter().map(|&i| m.metamer.samples()[i] as f64).collect();
        let target: DVec3 = (0..grid::BINS).map(|i| mix[i] * m.metamer.samples()[i] as f64).sum();
        let now: DVec3 = (0..knots.len()).map(|k| m_k[k] * s0[k]).sum();
        let gram = m_k.iter().fold(DMat3::ZERO, |g, v| g + DMat3::from_cols(*v * v.x, *v * v.y, *v * v.z));
        let c = gram.inverse() * (target - now);
        let round = |v: f64| (v * 1e5).round() / 1e5;
        knots
            .iter()
            .enumerate()
            .map(|(k, &i)| [grid::wavelength_nm(i) as f64, round(s0[k] + m_k[k].dot(c))])
            .collect()
    }

    #[test]
    fn the_examples_metamer_is_the_spectral_modules() {
        let scene = scene(None);
        let m = spectral::metamers();
        let [paint, metamer] = [0, 1].map(|i| {
            let k = scene.materials[scene.objects[i].materials[0]].spectra.clone().unwrap();
            k.diffuse.scaled(1.0 / 0.9).unwrap() // the planet preset's k_d = 0.9·c
        });
        let expected = metamer_every_5_nm();
        let table: Vec<[f32; 2]> = expected.iter().map(|&[nm, v]| [nm as f32, v as f32]).collect();
        let rows: Vec<String> = expected.iter().map(|[nm, v]| format!("[{nm}, {v:.5}]")).collect();
        let written = Spectrum::tabulated(&table).unwrap();
        let apart =
            (0..grid::BINS).map(|i| (metamer.samples()[i] - written.samples()[i]).abs()).fold(0.0, f32::max);
        // The preset's 0.9 and its inverse round: a few ulps.
        assert!(apart < 1e-6, "examples/metamers.toml's table ({apart} off) is:\n{}", rows.join(", "));
        let d65 = Spectrum::illuminant("D65").unwrap();
        let srgb8 = |s: &Spectrum, light: &Spectrum| {
            spectral::product_rgb(s, light)
                .to_array()
                .map(|c| (spectral::srgb_encode(c.clamp(0.0, 1.0)) * 255.0).round() as u8)
        };
        assert_eq!(srgb8(&paint, &d65), srgb8(&m.paint, &d65));
        // The 5 nm table, interpolated, has the 1 nm metamer's colour under D65 (the paint's),
        // and stays the metamer elsewhere.
        assert_eq!(srgb8(&metamer, &d65), srgb8(&m.metamer, &d65));
        assert_eq!(srgb8(&metamer, &d65), srgb8(&paint, &d65));
        let largest = (0..grid::BINS)
            .map(|i| (metamer.samples()[i] - m.metamer.samples()[i]).abs())
            .fold(0.0, f32::max);
        assert!(largest < 0.02, "{largest}");
    }

    #[test]
    fn the_paints_match_under_d65_and_part_under_a_and_f11_only_when_spectral() {
        let scene = scene(Some((96, 60)));
        let cpu = |s: &Scene, o: &RenderOptions| Ok(crate::reference::render(s, o));
        let sheet = sheet(cpu, &scene).unwrap();
        assert_eq!(sheet.dimensions().0, 3 * 96 + 4 * crate::output::sheet::GAP);
        for (name, differ) in [("D65", false), ("A", true), ("F11", true)] {
            let lit = relit(&scene, &Spectrum::illuminant(name).unwrap());
            let mut rgb = lit.clone();
            rgb.set_color_model(ColorModel::Rgb).unwrap();
            let de = |s: &Scene| {
                paint_difference(
                    s,
                    crate::reference::render(s, &RenderOptions::default()).color.as_rgba8().unwrap(),
                )
            };
            let (spectral, rgb) = (de(&lit), de(&rgb));
            assert_eq!(rgb, 0.0, "{name}: in RGB the two are one colour");
            // Under D65: one LSB at most (0.3 ΔE00 at this grey); under A and F11 the spectral
            // module's 12.3 and 14.4, less the scene's lighting.
            assert!(if differ { spectral > 8.0 } else { spectral < 0.5 }, "{name}: ΔE00 {spectral}");
        }
    }
}
