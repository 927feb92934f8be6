//! End-to-end tests of `vkshade explain`: the sheet of the demo at the default size, a sweep's
//! column groups, and one-line errors that leave nothing written.

mod common;

use std::path::Path;

use common::{stderr, vkshade};
use vkshade::figures::explain::{self, MODES, ROWS};
use vkshade::output::SHEET_GAP as GAP;

/// The size of a sheet of `groups` column groups of `panel`-sized panels.
fn sheet_size(groups: usize, swept: bool, panel: (u32, u32)) -> (u32, u32) {
    let l = explain::layout(groups, swept, panel);
    let cell = panel.1 + l.label_lines * l.line_height();
    (l.columns * panel.0 + (l.columns + 1) * GAP, l.rows * cell + (l.rows + 1) * GAP)
}

/// Runs `vkshade explain ARGS` with validation on, expecting success; returns the sheet.
fn explain_ok(args: &[&str], dir: &Path, out: &str) -> image::RgbaImage {
    let mut all = vec!["explain", "--validate", "-o", out];
    all.extend_from_slice(args);
    let o = vkshade(&all, dir);
    assert!(o.status.success(), "vkshade {all:?} failed: {}", stderr(&o));
    assert!(!stderr(&o).contains("vulkan:"), "validation messages: {}", stderr(&o));
    image::open(dir.join(out)).expect("a readable PNG").to_rgba8()
}

/// Runs `vkshade explain ARGS`, expecting a one-line error containing `says`.
fn explain_fails(args: &[&str], dir: &Path, says: &str) {
    let mut all = vec!["explain"];
    all.extend_from_slice(args);
    let o = vkshade(&all, dir);
    let err = stderr(&o);
    assert!(!o.status.success(), "vkshade {all:?} succeeded");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: ") && err.contains(says), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// The files in `dir` besides the pipeline cache.
fn written(dir: &Path) -> Vec<String> {
    let names =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned());
    names.filter(|n| n != "cache").collect()
}

#[test]
fn explains_the_demo_at_the_default_panel_size() {
    let dir = common::scratch("explain-demo");
    let sheet = explain_ok(&[], &dir, "e.png");
    assert_eq!(sheet.dimensions(), sheet_size(1, false, (256, 256)));
    assert_eq!((ROWS.len(), MODES.len()), (7, 3));
    let l = explain::layout(1, false, (256, 256));
    let panel = |row: usize, column: usize| {
        let (x, y) = l.panel_origin(row * 3 + column);
        image::imageops::crop_imm(&sheet, x, y, 256, 256).to_image()
    };
    // The demo has no emissive term, but ambient, diffuse and specular show.
    let distinct = |p: &image::RgbaImage| p.pixels().collect::<std::collections::HashSet<_>>().len();
    for column in 0..3 {
        assert!(distinct(&panel(3, column)) > 100, "mode {column}: a real picture");
        assert_ne!(panel(2, column), panel(3, column), "mode {column}: the specular adds highlights");
    }
    assert_ne!(panel(3, 0), panel(3, 2), "faceted is not Phong");
}

#[test]
fn a_sweep_of_two_values_doubles_the_columns() {
    let dir = common::scratch("explain-sweep");
    let sweep = "--sweep=materials.red-plastic.shininess=5,80";
    let sheet = explain_ok(&["--size", "64x48", sweep], &dir, "s.png");
    assert_eq!(sheet.dimensions(), sheet_size(2, true, (64, 48)));
    assert_eq!(explain::layout(2, true, (64, 48)).columns, 2 * explain::layout(1, false, (64, 48)).columns);
}

#[test]
fn a_bad_sweep_key_is_a_one_line_error_and_writes_nothing() {
    let dir = common::scratch("explain-bad-sweep");
    explain_fails(&["-o", "x.png", "--sweep", "materials.nope.shininess=5,20"], &dir, "--sweep");
    explain_fails(&["-o", "x.png", "--sweep", "materials.gold.shininess=abc"], &dir, "--sweep");
    assert!(written(&dir).is_empty(), "nothing written: {:?}", written(&dir));
}

#[test]
fn a_jpg_output_is_a_one_line_error_naming_it_and_writes_nothing() {
    let dir = common::scratch("explain-jpg");
    explain_fails(&["-o", "sheet.jpg"], &dir, "sheet.jpg");
    assert!(written(&dir).is_empty(), "nothing written: {:?}", written(&dir));
}

#[test]
fn the_metamers_sheet_has_a_column_per_illuminant_and_a_row_per_colour_model() {
    let dir = common::scratch("explain-metamers");
    let sheet = explain_ok(&["--metamers", "--size", "96x60"], &dir, "m.png");
    let layout = vkshade::output::SheetLayout::for_frames(6, 3, 96, 60, 2);
    let cell = 60 + 2 * layout.line_height();
    assert_eq!(sheet.dimensions(), (3 * 96 + 4 * GAP, 2 * cell + 3 * GAP));
    // Under A (the middle column) the two patches differ in the spectral row, not in the RGB one.
    let patches = |row: usize| {
        let (x, y) = layout.panel_origin(row * 3 + 1);
        let at = |fx: f32| sheet.get_pixel(x + (fx * 96.0) as u32, y + 30).0;
        (at(0.33), at(0.67))
    };
    let (left, right) = patches(0);
    assert_ne!(left, right, "spectral: the metamer turns red under A");
    let (left, right) = patches(1);
    assert_eq!(left, right, "RGB: one colour");
    // The demo wants a spectral scene; an RGB one is a one-line error.
    std::fs::write(dir.join("rgb.toml"), "[[objects]]\nmesh = \"sphere\"\n[[objects]]\nmesh = \"cube\"\n")
        .unwrap();
    explain_fails(&["--metamers", "rgb.toml", "-o", "x.png"], &dir, "color_model = \"spectral\"");
    explain_fails(&["--metamers", "--sweep", "materials.paint.shininess=1,2"], &dir, "--sweep");
    assert!(!dir.join("x.png").exists());
}
