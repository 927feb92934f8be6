//! False-colour previews of the ID passes, in a palette that depends on the ID alone: object 7
//! has the same colour in every image, every frame and every run, so previews of an orbit can
//! be compared by eye.
//!
//! [`id_color`]: 0 (background) is black; ID `k` has hue `frac(k / φ)` (φ the golden ratio) at
//! fixed saturation [`SATURATION`] and value [`VALUE`]. Stepping the hue by `1/φ` of a turn
//! puts consecutive IDs about 137.5° apart, and any set of IDs 1..=n spreads evenly around the
//! circle (the three-gap theorem: the gaps between neighbouring hues take at most three sizes).
//! The arithmetic is IEEE `f64` multiply, floor and round only, so it gives the same bytes on
//! every machine.

use image::{Rgba, RgbaImage};

use crate::frame::passes::PassImage;

/// `1/φ`, the hue step between consecutive IDs, in turns.
pub const HUE_STEP: f64 = 0.618_033_988_749_894_9;
/// Saturation of every ID's colour: strong, but leaving white-ish highlights out.
pub const SATURATION: f64 = 0.75;
/// Value of every ID's colour: bright, so that no ID is mistaken for the black background.
pub const VALUE: f64 = 0.95;

/// The preview colour of ID `id`: black for 0, else `hsv(frac(id / φ), SATURATION, VALUE)`.
pub fn id_color(id: u32) -> Rgba<u8> {
    if id == 0 {
        return Rgba([0, 0, 0, 255]);
    }
    let hue = (id as f64 * HUE_STEP).fract();
    let [r, g, b] = hsv_to_rgb(hue, SATURATION, VALUE);
    let unorm8 = |x: f64| (x * 255.0).round() as u8;
    Rgba([unorm8(r), unorm8(g), unorm8(b), 255])
}

/// A false-colour preview of an ID pass (`object_id` or `material_id`), by [`id_color`].
pub fn id_preview(image: &PassImage) -> RgbaImage {
    assert!(image.pass.is_id(), "{} is not an ID pass", image.pass);
    let ids = image.u32s();
    RgbaImage::from_fn(image.width, image.height, |x, y| {
        id_color(ids[y as usize * image.width as usize + x as usize])
    })
}

/// RGB in 0..=1 of hue `h` in turns (0..1), saturation `s`, value `v`.
fn hsv_to_rgb(h: f64, s: f64, v: f64) -> [f64; 3] {
    let sector = h * 6.0;
    let i = sector.floor();
    let f = sector - i;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    match i as u32 % 6 {
        0 => [v, t, p],
        1 => [q, v, p],
        2 => [p, v, t],
        3 => [p, q, v],
        4 => [t, p, v],
        _ => [v, p, q],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::passes::{Pass, PassData};

    #[test]
    fn the_same_id_has_the_same_colour_in_every_image() {
        let a = PassImage::new(Pass::ObjectId, 3, 1, PassData::U32(vec![0, 5, 9]));
        let b = PassImage::new(Pass::MaterialId, 2, 2, PassData::U32(vec![9, 1, 5, 0]));
        let (a, b) = (id_preview(&a), id_preview(&b));
        assert_eq!(a.get_pixel(1, 0), b.get_pixel(0, 1), "id 5");
        assert_eq!(a.get_pixel(2, 0), b.get_pixel(0, 0), "id 9");
        assert_eq!(*a.get_pixel(0, 0), Rgba([0, 0, 0, 255]), "background");
        assert_eq!(*b.get_pixel(1, 1), Rgba([0, 0, 0, 255]), "background");
    }

    #[test]
    fn ids_up_to_64_are_distinct_and_neighbours_differ_clearly() {
        let colors: Vec<Rgba<u8>> = (1..=64).map(id_color).collect();
        for (i, a) in colors.iter().enumerate() {
            assert_ne!(*a, Rgba([0, 0, 0, 255]), "id {} is not the background", i + 1);
            for b in &colors[i + 1..] {
                assert_ne!(a, b);
            }
        }
        // Neighbouring IDs are ~137.5° apart in hue: some channel differs by at least half
        // the palette's range (VALUE·SATURATION·255 ≈ 182).
        for pair in colors.windows(2) {
            let diff = (0..3).map(|c| pair[0].0[c].abs_diff(pair[1].0[c])).max().unwrap();
            assert!(diff >= 90, "{pair:?}");
        }
    }

    #[test]
    fn the_palette_is_pinned() {
        // Stable across versions too: a preview written today matches one written next year.
        assert_eq!(id_color(1), Rgba([61, 114, 242, 255]));
        assert_eq!(id_color(2), Rgba([167, 242, 61, 255]));
    }
}
