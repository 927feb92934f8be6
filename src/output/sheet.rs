//! Contact sheet: every frame of a job as a small labelled panel in one image, to compare a
//! sweep at a glance.
//!
//! Panels fill the grid row by row: frame `i` lands in row `i / columns`, column
//! `i % columns`, so a job that orders its frames view by view, sweep value by sweep value,
//! gets a row per view and a column per value. Only the sheet is kept in memory, never the
//! frames: each frame is shrunk into its panel as it arrives.
//!
//! Text is the public-domain 8×8 bitmap font of the `font8x8` crate (Daniel Hepper's
//! `font8x8_basic.h`), scaled by a whole number so it stays crisp; no system font is read.

use font8x8::legacy::BASIC_LEGACY;
use image::{Rgba, RgbaImage};

use crate::error::{InputError, Result};

/// Around and between the panels, in pixels.
pub const GAP: u32 = 4;
/// The sheet behind the panels and labels.
pub const BACKGROUND: Rgba<u8> = Rgba([48, 48, 48, 255]);
/// A panel's bars where the frame's aspect ratio differs from the panel's, and what a
/// frame's transparent pixels are composited over.
pub const LETTERBOX: Rgba<u8> = Rgba([0, 0, 0, 255]);
/// The labels.
pub const TEXT: Rgba<u8> = Rgba([235, 235, 235, 255]);
/// Labels get at least this many characters a line, when the panel is 256 pixels or wider;
/// the text grows by whole factors above that.
pub const MIN_CHARS_PER_LINE: u32 = 32;
/// The most label lines a panel may have.
pub const MAX_LABEL_LINES: u32 = 16;
/// The largest sheet: 1 GiB of RGBA8, well inside the machines vkshade runs on.
pub const MAX_SHEET_PIXELS: u64 = 1 << 28;

const GLYPH: u32 = 8;

/// The grid of a contact sheet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SheetLayout {
    /// Panels across; frame `i` is in column `i % columns`.
    pub columns: u32,
    /// Panels down, as many as the frames need.
    pub rows: u32,
    /// The frame's area of a panel; labels go below it.
    pub panel_width: u32,
    /// The frame's area of a panel, pixels high, labels not included.
    pub panel_height: u32,
    /// Label lines below each panel (0: none).
    pub label_lines: u32,
}

impl SheetLayout {
    /// As many rows as `frames` need at `columns` a row.
    pub fn for_frames(
        frames: usize,
        columns: u32,
        panel_width: u32,
        panel_height: u32,
        label_lines: u32,
    ) -> Self {
        let rows = frames.div_ceil(columns.max(1) as usize).try_into().unwrap_or(u32::MAX);
        SheetLayout { columns, rows, panel_width, panel_height, label_lines }
    }

    /// The integer factor the 8×8 glyphs are drawn at.
    pub fn text_scale(&self) -> u32 {
        (self.panel_width / (MIN_CHARS_PER_LINE * GLYPH)).max(1)
    }

    /// The height of one label line: the glyph with one scaled pixel above and below.
    pub fn line_height(&self) -> u32 {
        (GLYPH + 2) * self.text_scale()
    }

    /// How many characters fit on a label line.
    pub fn chars_per_line(&self) -> u32 {
        self.panel_width / (GLYPH * self.text_scale())
    }

    fn cell_height(&self) -> u64 {
        u64::from(self.panel_height) + u64::from(self.label_lines) * u64::from(self.line_height())
    }

    fn size_u64(&self) -> (u64, u64) {
        let across = |n: u32, cell: u64| u64::from(n) * cell + (u64::from(n) + 1) * u64::from(GAP);
        (across(self.columns, self.panel_width.into()), across(self.rows, self.cell_height()))
    }

    /// The top-left corner of panel `index`'s frame area.
    pub fn panel_origin(&self, index: usize) -> (u32, u32) {
        let (column, row) = ((index % self.columns as usize) as u32, (index / self.columns as usize) as u32);
        let cell_height = self.cell_height() as u32;
        (GAP + column * (self.panel_width + GAP), GAP + row * (cell_height + GAP))
    }
}

/// A contact sheet being filled.
pub struct ContactSheet {
    layout: SheetLayout,
    image: RgbaImage,
}

impl ContactSheet {
    /// An empty sheet; fails on an empty grid, zero-sized panels, too many label lines or a
    /// sheet over `MAX_SHEET_PIXELS`.
    pub fn new(layout: SheetLayout) -> Result<Self> {
        let SheetLayout { columns, rows, panel_width, panel_height, label_lines } = layout;
        if columns == 0 || rows == 0 || panel_width == 0 || panel_height == 0 {
            return Err(InputError::new(format!(
                "a contact sheet needs at least one row and column of panels of at least 1×1 pixels \
                 (got {columns} columns, {rows} rows of {panel_width}×{panel_height})"
            ))
            .into());
        }
        if label_lines > MAX_LABEL_LINES {
            let message = format!("a panel has at most {MAX_LABEL_LINES} label lines (got {label_lines})");
            return Err(InputError::new(message).into());
        }
        let (width, height) = layout.size_u64();
        if width * height > MAX_SHEET_PIXELS {
            return Err(InputError::new(format!(
                "a contact sheet of {width}×{height} pixels is too large (at most {MAX_SHEET_PIXELS} pixels): \
                 use smaller panels"
            ))
            .into());
        }
        Ok(ContactSheet { layout, image: RgbaImage::from_pixel(width as u32, height as u32, BACKGROUND) })
    }

    /// The grid it was made with.
    #[cfg(test)]
    pub fn layout(&self) -> SheetLayout {
        self.layout
    }

    /// Shrinks (or enlarges) the `width`×`height` RGBA8 frame into panel `index`, keeping its
    /// aspect ratio, and writes `labels` below it, one a line: lines past
    /// [`SheetLayout::label_lines`] and characters past [`SheetLayout::chars_per_line`] are
    /// dropped, and characters outside printable ASCII show as `?`. Setting a panel again
    /// replaces it; a 0×0 frame leaves it empty.
    ///
    /// # Panics
    /// If `index` is outside the grid or `rgba8` is not `width * height * 4` bytes: the job
    /// that calls this made the frames and the grid.
    pub fn set_panel(&mut self, index: usize, rgba8: &[u8], width: u32, height: u32, labels: &[String]) {
        let l = self.layout;
        assert!(
            index < l.columns as usize * l.rows as usize,
            "panel {index} is outside the {}×{} grid",
            l.columns,
            l.rows
        );
        assert_eq!(
            rgba8.len() as u64,
            u64::from(width) * u64::from(height) * 4,
            "a {width}×{height} RGBA8 frame"
        );
        let (x0, y0) = l.panel_origin(index);
        fill(&mut self.image, x0, y0, l.panel_width, l.panel_height, LETTERBOX);
        fill(
            &mut self.image,
            x0,
            y0 + l.panel_height,
            l.panel_width,
            l.cell_height() as u32 - l.panel_height,
            BACKGROUND,
        );
        if width > 0 && height > 0 {
            let (fit_w, fit_h) = fit(width, height, l.panel_width, l.panel_height);
            let (ox, oy) = (x0 + (l.panel_width - fit_w) / 2, y0 + (l.panel_height - fit_h) / 2);
            for ty in 0..fit_h {
                for tx in 0..fit_w {
                    let pixel = box_average(rgba8, width, height, tx, ty, fit_w, fit_h);
                    self.image.put_pixel(ox + tx, oy + ty, pixel);
                }
            }
        }
        let scale = l.text_scale();
        for (line, label) in labels.iter().take(l.label_lines as usize).enumerate() {
            let y = y0 + l.panel_height + line as u32 * l.line_height() + scale;
            draw_text(&mut self.image, x0, y, label, scale, l.chars_per_line());
        }
    }

    /// The sheet, opaque RGBA8.
    pub fn finish(self) -> RgbaImage {
        self.image
    }
}

/// The largest `w`×`h` of the frame's aspect ratio inside the panel, at least 1×1.
fn fit(width: u32, height: u32, panel_w: u32, panel_h: u32) -> (u32, u32) {
    let (w, h, pw, ph) = (u64::from(width), u64::from(height), u64::from(panel_w), u64::from(panel_h));
    if w * ph >= h * pw {
        (panel_w, ((h * pw + w / 2) / w).clamp(1, ph) as u32)
    } else {
        (((w * ph + h / 2) / h).clamp(1, pw) as u32, panel_h)
    }
}

/// The mean of the source pixels under target pixel `(tx, ty)`, each composited over
/// [`LETTERBOX`] first, so a transparent pixel's colour cannot bleed into its neighbours.
fn box_average(rgba8: &[u8], width: u32, height: u32, tx: u32, ty: u32, fit_w: u32, fit_h: u32) -> Rgba<u8> {
    let span = |t: u32, fit: u32, size: u32| {
        let (t, fit, size) = (u64::from(t), u64::from(fit), u64::from(size));
        let start = t * size / fit;
        (start, ((t + 1) * size).div_ceil(fit).max(start + 1))
    };
    let ((x0, x1), (y0, y1)) = (span(tx, fit_w, width), span(ty, fit_h, height));
    let mut sum = [0u64; 3];
    for y in y0..y1 {
        let row = (y * u64::from(width)) as usize * 4;
        for px in rgba8[row + x0 as usize * 4..row + x1 as usize * 4].chunks_exact(4) {
            let alpha = u64::from(px[3]);
            for c in 0..3 {
                sum[c] += (u64::from(px[c]) * alpha + u64::from(LETTERBOX[c]) * (255 - alpha) + 127) / 255;
            }
        }
    }
    let n = (x1 - x0) * (y1 - y0);
    let [r, g, b] = sum.map(|s| ((s + n / 2) / n) as u8);
    Rgba([r, g, b, 255])
}

fn fill(image: &mut RgbaImage, x: u32, y: u32, w: u32, h: u32, color: Rgba<u8>) {
    for yy in y..y + h {
        for xx in x..x + w {
            image.put_pixel(xx, yy, color);
        }
    }
}

/// The 8×8 glyph of `c`; bit `i` of row `r` is pixel `(i, r)`.
fn glyph(c: char) -> [u8; 8] {
    let c = if c == ' ' || c.is_ascii_graphic() { c } else { '?' };
    BASIC_LEGACY[c as usize]
}

fn draw_text(image: &mut RgbaImage, x: u32, y: u32, text: &str, scale: u32, max_chars: u32) {
    for (i, c) in text.chars().take(max_chars as usize).enumerate() {
        let gx = x + i as u32 * GLYPH * scale;
        for (row, bits) in glyph(c).iter().enumerate() {
            for bit in 0..GLYPH {
                if bits & (1 << bit) != 0 {
                    fill(image, gx + bit * scale, y + row as u32 * scale, scale, scale, TEXT);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(width: u32, height: u32, rgba: [u8; 4]) -> Vec<u8> {
        rgba.repeat((width * height) as usize)
    }

    fn layout(columns: u32, rows: u32, label_lines: u32) -> SheetLayout {
        SheetLayout { columns, rows, panel_width: 40, panel_height: 30, label_lines }
    }

    #[test]
    fn the_grid_has_gaps_and_label_strips() {
        let l = SheetLayout::for_frames(7, 3, 256, 100, 2);
        assert_eq!((l.rows, l.text_scale(), l.line_height(), l.chars_per_line()), (3, 1, 10, 32));
        assert_eq!(l.panel_origin(0), (GAP, GAP));
        assert_eq!(l.panel_origin(4), (GAP + 256 + GAP, GAP + 120 + GAP));
        let sheet = ContactSheet::new(l).unwrap().finish();
        assert_eq!(sheet.dimensions(), (3 * 256 + 4 * GAP, 3 * 120 + 4 * GAP));
        let wide = SheetLayout::for_frames(1, 1, 1024, 100, 1);
        assert_eq!((wide.text_scale(), wide.line_height(), wide.chars_per_line()), (4, 40, 32));
        assert_eq!(SheetLayout::for_frames(6, 3, 1, 1, 0).rows, 2);
    }

    #[test]
    fn panels_land_in_their_cells() {
        let mut sheet = ContactSheet::new(layout(2, 2, 0)).unwrap();
        let colours = [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 255]];
        for (i, c) in colours.iter().enumerate() {
            sheet.set_panel(i, &solid(80, 60, *c), 80, 60, &[]);
        }
        let l = sheet.layout();
        let image = sheet.finish();
        for (i, c) in colours.iter().enumerate() {
            let (x, y) = l.panel_origin(i);
            for (dx, dy) in [(0, 0), (39, 29), (20, 15)] {
                assert_eq!(image.get_pixel(x + dx, y + dy).0, *c, "panel {i} at +({dx}, {dy})");
            }
            assert_eq!(*image.get_pixel(x - 1, y), BACKGROUND, "the gap left of panel {i}");
            assert_eq!(*image.get_pixel(x + 40, y + 30), BACKGROUND, "the gap after panel {i}");
        }
    }

    #[test]
    fn other_aspect_ratios_are_letterboxed() {
        let mut sheet = ContactSheet::new(layout(2, 1, 0)).unwrap();
        let red = [255, 0, 0, 255];
        sheet.set_panel(0, &solid(80, 20, red), 80, 20, &[]); // 4:1 into 4:3 → 40×10, bars 10 high
        sheet.set_panel(1, &solid(10, 30, red), 10, 30, &[]); // 1:3 → 10×30, bars 15 wide
        let l = sheet.layout();
        let image = sheet.finish();
        let (x, y) = l.panel_origin(0);
        let column: Vec<bool> = (0..30).map(|dy| image.get_pixel(x + 5, y + dy).0 == red).collect();
        assert_eq!(column, [[false; 10], [true; 10], [false; 10]].concat());
        assert_eq!(*image.get_pixel(x + 5, y), LETTERBOX);
        let (x, y) = l.panel_origin(1);
        let row: Vec<bool> = (0..40).map(|dx| image.get_pixel(x + dx, y + 15).0 == red).collect();
        assert_eq!(row, [vec![false; 15], vec![true; 10], vec![false; 15]].concat());
    }

    #[test]
    fn shrinking_averages_the_bytes() {
        let mut sheet =
            ContactSheet::new(SheetLayout { panel_width: 2, panel_height: 1, ..layout(1, 1, 0) }).unwrap();
        // A 4×2 frame into a 2×1 panel. Left 2×2: a black/white checkerboard (mean 127.5
        // rounds up). Right 2×2: blue above, transparent blue below, which shows the letterbox.
        let frame: Vec<u8> = (0..2)
            .flat_map(|y| (0..4).map(move |x| (x, y)))
            .flat_map(|(x, y)| match (x < 2, (x + y) % 2 == 0, y) {
                (true, true, _) => [255, 255, 255, 255],
                (true, false, _) => [0, 0, 0, 255],
                (false, _, 1) => [0, 0, 255, 0],
                (false, _, _) => [0, 0, 200, 255],
            })
            .collect();
        sheet.set_panel(0, &frame, 4, 2, &[]);
        let image = sheet.finish();
        assert_eq!(image.get_pixel(GAP, GAP).0, [128, 128, 128, 255]);
        assert_eq!(image.get_pixel(GAP + 1, GAP).0, [0, 0, 100, 255], "half blue, half letterbox");
    }

    #[test]
    fn labels_are_the_font_glyphs_below_the_panel() {
        let mut sheet = ContactSheet::new(layout(1, 1, 2)).unwrap();
        let labels = ["A".to_string(), "é".to_string(), "never drawn".to_string()];
        sheet.set_panel(0, &solid(4, 3, [9, 9, 9, 255]), 4, 3, &labels);
        let l = sheet.layout();
        let image = sheet.finish();
        let (x0, y0) = l.panel_origin(0);
        for (line, c) in [(0, 'A'), (1, '?')] {
            let y = y0 + 30 + line * l.line_height() + 1;
            for row in 0..8 {
                for bit in 0..8 {
                    let lit = BASIC_LEGACY[c as usize][row as usize] & (1 << bit) != 0;
                    let expected = if lit { TEXT } else { BACKGROUND };
                    assert_eq!(*image.get_pixel(x0 + bit, y + row), expected, "{c} row {row} bit {bit}");
                }
            }
        }
        let lit = image.pixels().filter(|p| **p == TEXT).count() as u32;
        let glyph_bits = |c: char| BASIC_LEGACY[c as usize].iter().map(|b| b.count_ones()).sum::<u32>();
        assert_eq!(lit, glyph_bits('A') + glyph_bits('?'), "nothing else is drawn");
    }

    #[test]
    fn long_labels_are_cut_at_the_panel_edge() {
        let mut sheet = ContactSheet::new(layout(2, 1, 1)).unwrap();
        sheet.set_panel(0, &solid(1, 1, [0; 4]), 1, 1, &["#".repeat(50)]);
        let l = sheet.layout();
        let image = sheet.finish();
        let (x1, y) = l.panel_origin(1);
        let lit_past_edge =
            (x1 - GAP..image.width()).any(|x| (y..image.height()).any(|y| *image.get_pixel(x, y) == TEXT));
        assert_eq!(l.chars_per_line(), 5);
        assert!(!lit_past_edge, "the label stays inside its own cell");
    }

    #[test]
    fn impossible_sheets_are_refused() {
        for l in [
            layout(0, 1, 0),
            layout(1, 0, 0),
            SheetLayout { panel_width: 0, ..layout(1, 1, 0) },
            layout(1, 1, 17),
        ] {
            assert!(ContactSheet::new(l).is_err(), "{l:?}");
        }
        let huge = SheetLayout::for_frames(100_000, 100, 512, 512, 1);
        let e = ContactSheet::new(huge).err().unwrap().to_string();
        assert!(e.contains("too large"), "{e}");
    }
}
