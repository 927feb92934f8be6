//! The outputs that need every frame's pixels: the contact sheet, whose panels the encoders
//! fill as frames arrive, and the animation, written in frame order on a thread of its own.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

use super::{Event, Note, RunOptions};
use crate::error::Result;
use crate::frame::attachments::srgb_encode;
use crate::frame::{PixelFormat, PixelView};
use crate::job::Job;
use crate::output::animation::ApngWriter;
use crate::output::sheet::{ContactSheet, SheetLayout};
use crate::scene::ColorEncoding;

/// The outputs that need every frame's pixels, shared by the encoders.
pub(super) struct Collectors {
    /// The sheet, where it goes, and each frame's panel labels.
    pub(super) sheet: Option<(Mutex<ContactSheet>, PathBuf, Vec<Vec<String>>)>,
    pub(super) animation: Option<SyncSender<(usize, Option<Vec<u8>>)>>,
}

impl Collectors {
    /// Adds frame `frame`'s pixels to the sheet and the animation.
    pub(super) fn add(&self, frame: usize, pixels: PixelView, encoding: ColorEncoding) {
        if self.sheet.is_none() && self.animation.is_none() {
            return;
        }
        let rgba8 = to_rgba8(pixels, encoding);
        if let Some((sheet, _, labels)) = &self.sheet {
            let labels = &labels[frame];
            sheet.lock().unwrap_or_else(|e| e.into_inner()).set_panel(
                frame,
                &rgba8,
                pixels.width,
                pixels.height,
                labels,
            );
        }
        if let Some(tx) = &self.animation {
            let _ = tx.send((frame, Some(rgba8)));
        }
    }
}

/// 8-bit pixels for a sheet or an animation: float frames are clamped and encoded as the
/// scene's 8-bit output would be.
fn to_rgba8(pixels: PixelView, encoding: ColorEncoding) -> Vec<u8> {
    match pixels.format {
        PixelFormat::Rgba8 => pixels.bytes.to_vec(),
        PixelFormat::Rgba32Float => {
            let floats: Vec<f32> = bytemuck::pod_collect_to_vec(pixels.bytes);
            floats
                .chunks_exact(4)
                .flat_map(|p| {
                    let encode = |c: f32, i: usize| {
                        let c = c.clamp(0.0, 1.0);
                        let c = if i < 3 && encoding == ColorEncoding::Srgb { srgb_encode(c) } else { c };
                        (c * 255.0).round() as u8
                    };
                    [encode(p[0], 0), encode(p[1], 1), encode(p[2], 2), encode(p[3], 3)]
                })
                .collect()
        }
    }
}

/// The sheet and the animation, if the job asks for them and this run can make them.
pub(super) fn collectors(
    job: &Job,
    options: &RunOptions,
    on_event: &mut dyn FnMut(Event),
) -> Result<(Collectors, Option<std::thread::JoinHandle<Result<()>>>)> {
    let mut c = Collectors { sheet: None, animation: None };
    let wanted = job.outputs.sheet.is_some() || job.outputs.animation.is_some();
    if wanted && !options.shard.is_all() {
        on_event(Event::Note(&Note::ShardedRunSkipsCollectors));
        return Ok((c, None));
    }
    let (w, h) = (job.scene.image.width, job.scene.image.height);
    if let Some(path) = &job.outputs.sheet {
        // Views down and the last sweep's values across, the other sweeps' values down within
        // each view; with no sweep, a square-ish grid of views.
        let columns = match job.sweeps.last() {
            Some(last) => last.values.len() as u32,
            None => (job.frame_count() as f64).sqrt().ceil() as u32,
        };
        let panel_width = 256.min(w).max(1);
        let panel_height = ((u64::from(panel_width) * u64::from(h)).div_ceil(u64::from(w)) as u32).max(1);
        let layout = SheetLayout::for_frames(
            job.frame_count(),
            columns,
            panel_width,
            panel_height,
            1 + job.sweeps.len() as u32,
        );
        let labels = (0..job.frame_count()).map(|k| job.labels(&job.frame(k))).collect();
        c.sheet = Some((Mutex::new(ContactSheet::new(layout)?), path.clone(), labels));
    }
    let mut thread = None;
    if let Some(path) = &job.outputs.animation {
        if job.views.iter().any(|v| v.size.is_some_and(|s| s != (w, h))) {
            on_event(Event::Note(&Note::SizesDiffer));
        } else {
            let writer =
                ApngWriter::create(path, w, h, job.frame_count() as u32, job.outputs.animation_delay_ms)?;
            // Bounded like the encoders' queue: a slow animation holds the encoders back
            // rather than piling up frames.
            let (tx, rx) = sync_channel::<(usize, Option<Vec<u8>>)>(2 * options.encoders.max(1));
            c.animation = Some(tx);
            thread = Some(std::thread::spawn(move || animate(writer, rx)));
        }
    }
    Ok((c, thread))
}

/// The animation thread: frames arrive in any order and are written in frame order (the
/// out-of-order ones wait here: at most the queue and the encoders' worth).
fn animate(mut writer: ApngWriter, frames: Receiver<(usize, Option<Vec<u8>>)>) -> Result<()> {
    let mut waiting = BTreeMap::new();
    let mut next = 0;
    for (k, pixels) in frames {
        waiting.insert(k, pixels);
        while let Some(pixels) = waiting.remove(&next) {
            if let Some(p) = pixels {
                writer.push(&p)?;
            }
            next += 1;
        }
    }
    writer.finish()
}

/// Writes the sheet and finishes the animation; with frames missing (`incomplete`), the
/// animation is dropped (nothing is written) and the sheet keeps empty panels.
pub(super) fn finish(
    c: Collectors,
    animation: Option<std::thread::JoinHandle<Result<()>>>,
    incomplete: bool,
    on_event: &mut dyn FnMut(Event),
) -> Result<()> {
    if let Some((sheet, path, _)) = c.sheet {
        let image = sheet.into_inner().unwrap_or_else(|e| e.into_inner()).finish();
        crate::output::save(&crate::frame::Pixels::Rgba8(image), &path)?;
    }
    drop(c.animation);
    if let Some(thread) = animation {
        let result = thread.join().expect("the animation thread does not panic");
        match result {
            Ok(()) => {}
            Err(_) if incomplete => on_event(Event::Note(&Note::AnimationIncomplete)),
            Err(e) => return Err(e),
        }
    }
    Ok(())
}
