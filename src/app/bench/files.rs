//! The file-writing section of `vkshade bench`: every pass of a made-up frame
//! ([`output::synthetic_passes`]) encoded and written atomically in each of the
//! forms a render can ask for, so the cost of the files is known apart from rendering.

use std::path::Path;
use std::time::Duration;

use vkshade::error::Result;
use vkshade::frame::{Pass, PassImage};
use vkshade::frame::{PixelFormat, PixelView};
use vkshade::output;

use super::median;

/// Median time (over `runs`) of each way of writing a `width`×`height` frame's passes into
/// `scratch`, labelled with what was written and its size on disk.
pub fn file_writes(width: u32, height: u32, runs: usize, scratch: &Path) -> Result<Vec<(String, Duration)>> {
    let passes = output::synthetic_passes(width, height);
    let png16_passes: Vec<&PassImage> = passes
        .iter()
        .filter(|p| matches!(p.pass, Pass::Normal | Pass::ObjectId | Pass::MaterialId | Pass::Mask))
        .collect();
    let color = passes.iter().find(|p| p.pass == Pass::Color).expect("every pass");
    let color8: Vec<u8> = color.f32s().iter().map(|&x| (x.clamp(0.0, 1.0) * 255.0).round() as u8).collect();

    let npy_names: Vec<String> = passes.iter().map(|p| format!("{}.npy", p.pass)).collect();
    let png16_names: Vec<String> = png16_passes.iter().map(|p| format!("{}.png", p.pass)).collect();
    let exr_name = "passes.exr".to_string();
    let color_name = "color.png".to_string();

    let exr_time =
        median(runs, || output::write_atomic(&scratch.join(&exr_name), &output::encode_exr(&passes)?))?;
    let npy_time = median(runs, || {
        passes
            .iter()
            .zip(&npy_names)
            .try_for_each(|(p, name)| output::write_atomic(&scratch.join(name), &output::encode_npy(p)))
    })?;
    let png16_time = median(runs, || {
        png16_passes
            .iter()
            .zip(&png16_names)
            .try_for_each(|(p, name)| output::write_atomic(&scratch.join(name), &output::encode_png16(p)?))
    })?;
    let png8_time = median(runs, || {
        let view = PixelView::new(width, height, PixelFormat::Rgba8, &color8);
        output::save_view(view, &scratch.join(&color_name))
    })?;

    let size = |names: &[String]| -> String {
        let bytes: u64 =
            names.iter().filter_map(|n| std::fs::metadata(scratch.join(n)).ok()).map(|m| m.len()).sum();
        format!("{:.1} MiB", bytes as f64 / (1 << 20) as f64)
    };
    Ok(vec![
        (format!("EXR, {} passes in one ({})", passes.len(), size(&[exr_name])), exr_time),
        (format!(".npy, {} files ({})", npy_names.len(), size(&npy_names)), npy_time),
        (format!("PNG16, normal+ids+mask ({})", size(&png16_names)), png16_time),
        (format!("PNG8, colour alone ({})", size(&[color_name])), png8_time),
    ])
}
