//! The lecture's build-up of the local shading model as one labelled sheet: a column per
//! interpolation mode (faceted, Gouraud, Phong), a row per iteration of the model — emissive,
//! `+ ambient`, `+ diffuse`, `+ specular` — then each term alone; with a [`Sweep`], the mode
//! columns repeat once per value of one scene key, so the sheet shows what `n_s`, `k_s` or
//! `k_d` does. `vkshade explain` writes it; `examples/terms.rs` makes its strip from
//! [`ROWS`] and [`compose`], so the example and the sheet cannot drift apart.
//!
//! **One draw per mode.** Each mode is rendered once with the four term passes
//! ([`render_options`]); every panel of that mode is a sum of those passes, made on the
//! host by [`compose`]. The term passes are evaluated where the mode evaluates the model
//! (per triangle, per vertex, per pixel), so the sum of all four is the linear, unclamped
//! colour.
//!
//! **Like the render.** A panel is encoded as the scene's colour would be: the summed terms
//! over the background where a pixel is not (fully) covered — the `mask` pass weights the
//! two, which is exactly how a 4-sample resolve averages covered and uncovered samples —
//! clamped to [0, 1], then `round(255·x)` for `color = "linear"` or the sRGB curve (Mesa's
//! table encoder, `srgb8_encode_table`, within 0.6 of a step of the exact curve) for
//! `color = "srgb"`. So the `+ specular (= the image)` row is the rendered 8-bit image,
//! except where something clamps: faceted and Gouraud clamp the colour per vertex (per
//! triangle) before it is interpolated, and a 4-sample render clamps each sample before the
//! resolve, while a panel clamps the interpolated, resolved sum. Where nothing clamps, the two
//! differ only by rounding (the tests hold all three modes to one LSB).

use image::RgbaImage;

use crate::error::Result;
use crate::frame::passes::{Pass, Passes};
use crate::frame::{Frame, PixelFormat, RenderOptions};
use crate::job::{parse_sweep_arg, value_text};
use crate::output::sheet::{ContactSheet, SheetLayout};
use crate::reference::output::{srgb8_encode_table, unorm8};
use crate::scene::keys::{MeshCache, SceneKey};
use crate::scene::{ColorEncoding, Scene};
use crate::shading::Interpolation;

/// One row of the sheet: the term passes its panels sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Row {
    /// The row's title, as the panels' label shows it.
    pub label: &'static str,
    /// The terms summed, in the equation's order.
    pub terms: &'static [Pass],
}

const E: Pass = Pass::Emissive;
const A: Pass = Pass::Ambient;
const D: Pass = Pass::Diffuse;
const S: Pass = Pass::Specular;

/// The rows, top to bottom: the lecture's four iterations ([`BUILD_UP`] of them), then each
/// term but the emissive alone (the emissive alone is the first row).
pub const ROWS: [Row; 7] = [
    Row { label: "emissive", terms: &[E] },
    Row { label: "+ ambient", terms: &[E, A] },
    Row { label: "+ diffuse", terms: &[E, A, D] },
    Row { label: "+ specular (= the image)", terms: &[E, A, D, S] },
    Row { label: "ambient alone", terms: &[A] },
    Row { label: "diffuse alone", terms: &[D] },
    Row { label: "specular alone", terms: &[S] },
];

/// How many of [`ROWS`] build the model up, term by term.
pub const BUILD_UP: usize = 4;

/// The mode columns, left to right.
pub const MODES: [Interpolation; 3] = Interpolation::ALL;

/// The one render each mode (and sweep value) gets: the four term passes and the coverage
/// (`mask`, to lay the terms over the background as a resolve does), with a linear float
/// colour, which nothing clamps.
pub fn render_options() -> RenderOptions {
    let passes = Pass::TERMS.into_iter().chain([Pass::Mask]).collect::<Passes>();
    RenderOptions { format: PixelFormat::Rgba32Float, read_depth: false, passes }
}

/// Why a sweep of the explain sheet cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// `KEY=V1,V2,...` is malformed.
    #[error("{0}")]
    Arg(#[from] crate::job::SweepArgError),
    /// The key names nothing in the scene.
    #[error("{0}")]
    Key(#[from] crate::scene::KeyError),
    /// The interpolation mode is swept: it is the sheet's columns already.
    #[error("the interpolation mode is the sheet's columns already: sweep another key")]
    Interpolation,
    /// A value the key refuses.
    #[error("{label}: {error}")]
    Value {
        /// `KEY=V`, the value as the sheet labels it.
        label: String,
        /// Why the key refuses it.
        #[source]
        error: crate::scene::KeyError,
    },
}

/// One swept scene key and its values: the sheet's column groups.
#[derive(Debug, Clone)]
pub struct Sweep {
    key: SceneKey,
    values: Vec<toml::Value>,
}

impl Sweep {
    /// Parses `KEY=V1,V2,...` (a scene key and its values, as a job's sweep) against `scene`, and checks
    /// every value by setting it, so a bad key or value fails before anything is rendered.
    /// The interpolation mode cannot be swept: it is the sheet's columns already.
    pub fn parse(text: &str, scene: &Scene) -> std::result::Result<Sweep, SweepError> {
        let (path, values) = parse_sweep_arg(text)?;
        let key = SceneKey::parse(&path, scene)?;
        if path == "shading.interpolation" {
            return Err(SweepError::Interpolation);
        }
        let sweep = Sweep { key, values };
        sweep.scenes(scene)?;
        Ok(sweep)
    }

    /// The key path as written.
    pub fn key(&self) -> &str {
        self.key.path()
    }

    /// The values, in order.
    pub fn values(&self) -> &[toml::Value] {
        &self.values
    }

    /// The column group's label of value `i`: `KEY=V`.
    pub fn label(&self, i: usize) -> String {
        self.label_of(&self.values[i])
    }

    /// [`Self::label`], or where that is longer than `chars`, the last key's (`shininess=80`),
    /// so a narrow panel still shows the value.
    pub fn label_within(&self, i: usize, chars: u32) -> String {
        let full = self.label(i);
        if full.chars().count() <= chars as usize {
            return full;
        }
        format!("{}={}", self.key.name(), value_text(&self.values[i]))
    }

    /// `scene` with each value set, in order.
    fn scenes(&self, scene: &Scene) -> std::result::Result<Vec<Scene>, SweepError> {
        let mut meshes = MeshCache::default();
        self.values
            .iter()
            .map(|value| {
                let mut s = scene.clone();
                self.key
                    .set(&mut s, value, &mut meshes)
                    .map_err(|error| SweepError::Value { label: self.label_of(value), error })?;
                Ok(s)
            })
            .collect()
    }

    fn label_of(&self, value: &toml::Value) -> String {
        format!("{}={}", self.key.path(), value_text(value))
    }
}

/// The sheet's grid for `groups` column groups (1 without a sweep) of `panel`-sized panels:
/// [`ROWS`] rows, three mode columns per group, and label lines for the mode, the row and
/// (with a sweep) the value.
pub fn layout(groups: usize, swept: bool, panel: (u32, u32)) -> SheetLayout {
    SheetLayout {
        columns: (MODES.len() * groups.max(1)).try_into().unwrap_or(u32::MAX),
        rows: ROWS.len() as u32,
        panel_width: panel.0,
        panel_height: panel.1,
        label_lines: if swept { 3 } else { 2 },
    }
}

/// The labels of the panel of `row`, `mode` and, with a sweep, its value's `KEY=V`.
pub fn labels(row: &Row, mode: Interpolation, group: Option<String>) -> Vec<String> {
    let mode = match mode {
        Interpolation::Faceted => "faceted",
        Interpolation::Gouraud => "Gouraud",
        Interpolation::Phong => "Phong",
    };
    [mode.to_string(), row.label.to_string()].into_iter().chain(group).collect()
}

/// The explain sheet of `scene`: each mode of each sweep value (or of the scene alone)
/// rendered once by `render` with [`render_options`], each panel [`compose`]d from that
/// frame, shrunk or letterboxed into `panel` pixels. `render` may be the GPU renderer or the
/// CPU reference: `|s, o| Ok(vkshade::reference::render(s, o))`.
pub fn sheet<F>(mut render: F, scene: &Scene, sweep: Option<&Sweep>, panel: (u32, u32)) -> Result<RgbaImage>
where
    F: FnMut(&Scene, &RenderOptions) -> Result<Frame>,
{
    let scenes = match sweep {
        // Every value was set once by `Sweep::parse`; a failure now is still the input's.
        Some(sweep) => sweep.scenes(scene).map_err(|e| crate::error::InputError::new(e.to_string()))?,
        None => vec![scene.clone()],
    };
    let layout = layout(scenes.len(), sweep.is_some(), panel);
    let mut sheet = ContactSheet::new(layout)?;
    let options = render_options();
    for (group, mut scene) in scenes.into_iter().enumerate() {
        for (m, mode) in MODES.into_iter().enumerate() {
            scene.shading.interpolation = mode;
            let frame = render(&scene, &options)?;
            let column = group * MODES.len() + m;
            for (r, row) in ROWS.iter().enumerate() {
                let image = compose(&frame, &scene, row.terms);
                let labels = labels(row, mode, sweep.map(|s| s.label_within(group, layout.chars_per_line())));
                let (w, h) = image.dimensions();
                sheet.set_panel(r * layout.columns as usize + column, image.as_raw(), w, h, &labels);
            }
        }
    }
    Ok(sheet.finish())
}

/// The 8-bit image of the sum of `terms` of `frame` (rendered with [`render_options`] from
/// `scene`), laid over the scene's background by the `mask` pass, clamped and encoded as the
/// scene's colour is.
///
/// # Panics
/// If `frame` lacks a term of `terms` or the mask: it was not rendered with [`render_options`].
pub fn compose(frame: &Frame, scene: &Scene, terms: &[Pass]) -> RgbaImage {
    let pass = |p: Pass| frame.pass(p).unwrap_or_else(|| panic!("the frame has no {p} pass"));
    let mask = pass(Pass::Mask);
    let terms: Vec<&[f32]> = terms.iter().map(|&p| pass(p).f32s()).collect();
    let background = scene.image.background;
    let encode = match scene.image.color {
        ColorEncoding::Linear => unorm8,
        ColorEncoding::Srgb => srgb8_encode_table,
    };
    let pixels = mask.f32s().iter().enumerate().flat_map(|(i, &covered)| {
        let uncovered = 1.0 - covered;
        let rgb = [0, 1, 2].map(|c| {
            let sum = terms.iter().fold(0.0f32, |sum, t| sum + t[3 * i + c]);
            encode((sum + uncovered * background[c]).clamp(0.0, 1.0))
        });
        let alpha = unorm8((covered + uncovered * background.w).clamp(0.0, 1.0));
        [rgb[0], rgb[1], rgb[2], alpha]
    });
    RgbaImage::from_raw(mask.width, mask.height, pixels.collect()).expect("one pixel per mask value")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;

    /// A lit sphere whose colour stays well below 1 everywhere: nothing clamps.
    const DIM: &str = r#"
        [image]
        width = 40
        height = 30
        samples = 1
        background = [0.1, 0.2, 0.3, 1.0]
        color = "linear"
        [ambient]
        intensity = 0.2
        [[lights]]
        kind = "point"
        position = [2.0, 3.0, 4.0]
        intensity = 0.4
        [materials.m]
        emissive = [0.05, 0.02, 0.0]
        ambient = [0.3, 0.3, 0.3]
        diffuse = [0.5, 0.4, 0.3]
        specular = [0.3, 0.3, 0.3]
        shininess = 20
        [[objects]]
        mesh = "sphere"
        material = "m"
    "#;

    fn scene(toml: &str) -> Scene {
        crate::scene::parse::parse(toml, None).unwrap_or_else(|e| panic!("{e}"))
    }

    fn cpu(scene: &Scene, options: &RenderOptions) -> Result<Frame> {
        Ok(reference::render(scene, options))
    }

    /// Panel `(row, column)` of a sheet of `layout`, cut out.
    fn panel(sheet: &RgbaImage, layout: SheetLayout, row: usize, column: usize) -> RgbaImage {
        let (x, y) = layout.panel_origin(row * layout.columns as usize + column);
        image::imageops::crop_imm(sheet, x, y, layout.panel_width, layout.panel_height).to_image()
    }

    /// The largest channel difference between two images of the same size.
    fn max_diff(a: &RgbaImage, b: &RgbaImage) -> u8 {
        assert_eq!(a.dimensions(), b.dimensions());
        a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
    }

    #[test]
    fn the_grid_is_the_rows_by_the_modes_and_every_panel_is_labelled() {
        let scene = scene(DIM);
        let l = layout(1, false, (40, 30));
        assert_eq!((l.rows, l.columns, l.label_lines), (7, 3, 2));
        let image = sheet(cpu, &scene, None, (40, 30)).unwrap();
        let cell = 30 + 2 * l.line_height();
        let gap = crate::output::sheet::GAP;
        assert_eq!(image.dimensions(), (3 * 40 + 4 * gap, 7 * cell + 8 * gap));
        assert_eq!(ROWS.iter().filter(|r| r.label.contains("alone")).count(), 3);
        assert_eq!(labels(&ROWS[3], Interpolation::Gouraud, None), ["Gouraud", "+ specular (= the image)"]);
        // Every panel has text under it: some label pixels in the strip below each panel.
        for index in 0..21 {
            let (x, y) = l.panel_origin(index);
            let strip = image::imageops::crop_imm(&image, x, y + 30, 40, 2 * l.line_height()).to_image();
            assert!(strip.pixels().any(|p| *p == crate::output::sheet::TEXT), "panel {index} is labelled");
        }
    }

    #[test]
    fn a_sweep_repeats_the_mode_columns_once_per_value() {
        let scene = scene(DIM);
        let sweep = Sweep::parse("materials.m.shininess=5,80", &scene).unwrap();
        assert_eq!(sweep.label(1), "materials.m.shininess=80");
        assert_eq!(sweep.label_within(1, 24), "materials.m.shininess=80");
        assert_eq!(sweep.label_within(1, 23), "shininess=80");
        let l = layout(sweep.values().len(), true, (40, 30));
        assert_eq!((l.rows, l.columns, l.label_lines), (7, 6, 3));
        let image = sheet(cpu, &scene, Some(&sweep), (40, 30)).unwrap();
        assert_eq!(image.width(), 6 * 40 + 7 * crate::output::sheet::GAP);
        // The specular alone differs between n_s = 5 and 80; the diffuse alone does not.
        let phong = |group: usize, row: usize| panel(&image, l, row, group * 3 + 2);
        assert_ne!(phong(0, 6), phong(1, 6));
        assert_eq!(phong(0, 5), phong(1, 5));
    }

    #[test]
    fn bad_sweeps_are_refused_before_rendering() {
        let scene = scene(DIM);
        for (text, says) in [
            ("materials.nope.shininess=5", "no material `nope`"),
            ("materials.m.shininess=abc", "materials.m.shininess=abc"),
            ("shading.interpolation=phong", "columns already"),
            ("materials.m.shininess", "KEY=VALUE"),
        ] {
            let e = Sweep::parse(text, &scene).unwrap_err().to_string();
            assert!(e.contains(says), "{text}: {e}");
        }
    }

    #[test]
    fn the_full_sum_is_the_rendered_image_where_nothing_clamps() {
        // One LSB: the colour sums the terms in another order than the panel, and each is
        // rounded to 8 bits once; with 4 samples the render rounds each sample before the
        // resolve and the panel rounds the resolved sum, still within one LSB.
        const LSB: u8 = 1;
        for (color, samples) in [("linear", 1), ("srgb", 1), ("linear", 4)] {
            let text = DIM.replace("color = \"linear\"", &format!("color = \"{color}\""));
            let mut scene = scene(&text.replace("samples = 1", &format!("samples = {samples}")));
            let l = layout(1, false, (40, 30));
            let image = sheet(cpu, &scene, None, (40, 30)).unwrap();
            for (column, mode) in MODES.into_iter().enumerate() {
                scene.shading.interpolation = mode;
                let float = reference::render(&scene, &render_options());
                let crate::frame::Pixels::Rgba32F(f) = &float.color else { panic!("float colour") };
                let bright = f.pixels().flat_map(|p| p.0[..3].to_vec()).fold(0.0f32, f32::max);
                assert!(bright < 0.9, "the test scene clamps nowhere: {bright}");
                let rendered = reference::render(&scene, &RenderOptions::default());
                let expected = rendered.color.as_rgba8().unwrap();
                let d = max_diff(expected, &panel(&image, l, 3, column));
                assert!(d <= LSB, "{mode:?}, {color}, {samples} sample(s): off by {d}");
                let composed = compose(&float, &scene, ROWS[3].terms);
                assert_eq!(max_diff(expected, &composed), d, "the panel is compose's");
            }
        }
    }

    #[test]
    fn the_emissive_row_of_an_emissive_only_scene_is_k_e() {
        // Away from ties of 255·k_e: Gouraud interpolates the constant, which may move it by
        // an ulp (0.1 would give 25.5 − ε in one mode and 26 in another).
        let k_e = [0.6f32, 0.25, 0.12];
        let text = DIM
            .replace("emissive = [0.05, 0.02, 0.0]", &format!("emissive = {k_e:?}"))
            .replace("ambient = [0.3, 0.3, 0.3]", "ambient = 0")
            .replace("diffuse = [0.5, 0.4, 0.3]", "diffuse = 0")
            .replace("specular = [0.3, 0.3, 0.3]", "specular = 0");
        let scene = scene(&text);
        let l = layout(1, false, (40, 30));
        let image = sheet(cpu, &scene, None, (40, 30)).unwrap();
        let expected = k_e.map(|k| (255.0 * k).round_ties_even() as u8);
        let bg = scene.image.background;
        let bg = [bg.x, bg.y, bg.z].map(|k| (255.0 * k).round_ties_even() as u8);
        for column in 0..3 {
            for row in [0, 3] {
                let p = panel(&image, l, row, column);
                assert_eq!(
                    p.get_pixel(20, 15).0,
                    [expected[0], expected[1], expected[2], 255],
                    "{row}, {column}"
                );
                assert_eq!(p.get_pixel(0, 0).0, [bg[0], bg[1], bg[2], 255], "the background, round(255·bg)");
            }
            for row in 4..7 {
                assert_eq!(panel(&image, l, row, column).get_pixel(20, 15).0, [0, 0, 0, 255]);
            }
        }
    }
}
