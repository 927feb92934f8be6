//! Running a job: one device, pipelines made once, each distinct geometry uploaded once, up to
//! [`RunOptions::frames_in_flight`] frames on the GPU while the CPU records the next, and the
//! files encoded on worker threads. Memory is bounded: frames wait for an encoder in a queue of
//! fixed length, and when it is full the renderer waits (back-pressure), so at most
//! `frames_in_flight + 2 × encoders` frames exist at once.
//!
//! The manifest is written by the rendering thread alone, one line per frame once all its files
//! are in place. Cancelling ([`RunOptions::cancel`], set by Ctrl-C in the binary) stops
//! submitting; the frames already submitted are finished and written, so the manifest stays
//! consistent and no file is left half-written (every file is written atomically).
//!
//! A run in pieces, each in its file: which frames it renders and which an earlier run finished
//! (`resume.rs`), the rendering thread submitting frames and reporting them (`schedule.rs`), the
//! encoder threads writing their files (`encode.rs`), the sheet and the animation that need every
//! frame (`collect.rs`), and what the manifest and transforms.json record of a frame
//! (`record.rs`).

mod collect;
mod encode;
mod record;
mod resume;
mod schedule;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::manifest::{Manifest, ManifestLine};
use super::{FrameSpec, Job, JobError, Shard, transforms};
use crate::error::{Error, Result};
use crate::frame::PixelView;
use crate::renderer::{RenderedFrame, Renderer};
use crate::scene::Scene;
use crate::scene::keys::MeshCache;

pub use encode::{make_output_dirs, write_files};
pub use resume::resumed_frames;

/// How to run a job.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Which of the job's frames this process renders.
    pub shard: Shard,
    /// Skip frames that an earlier run's manifest records complete and whose files exist.
    pub resume: bool,
    /// Go on after a frame fails (it is reported, and the run fails at the end).
    pub keep_going: bool,
    /// Frames submitted to the GPU before the oldest is waited for (at least 1).
    pub frames_in_flight: usize,
    /// Threads encoding and writing files (at least 1).
    pub encoders: usize,
    /// Set to stop: frames in flight are finished, no new one is started.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Default for RunOptions {
    fn default() -> Self {
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        RunOptions {
            shard: Shard::ALL,
            resume: false,
            keep_going: false,
            frames_in_flight: 2,
            encoders: cores.clamp(1, 8),
            cancel: None,
        }
    }
}

/// What happens during a run, in order, on the thread that called [`run`].
pub enum Event<'a> {
    /// Before the first frame: the frames this run renders, and those skipped as done.
    Started {
        /// The frames this run renders (this shard's, less those already done).
        total: usize,
        /// Frames skipped because a resumed run found them finished.
        skipped: usize,
    },
    /// A frame's pixels, before they are encoded (in memory, read in place from the GPU's
    /// readback buffer), and the whole frame for its other passes ([`RenderedFrame::pass`]).
    Rendered {
        /// Which frame: its view and sweep values.
        frame: &'a FrameSpec,
        /// The scene as this frame drew it, sweeps and view applied.
        scene: &'a Scene,
        /// The colour pixels, borrowed in place; valid only during the event.
        pixels: PixelView<'a>,
        /// Everything the render produced, for the other passes.
        rendered: &'a RenderedFrame,
    },
    /// A frame is finished: its files are written and its manifest line appended.
    Written {
        /// What was written for it, as the manifest records it.
        line: &'a ManifestLine,
    },
    /// A frame failed.
    Failed {
        /// The frame's index in the whole job ([`FrameSpec::index`]).
        frame: usize,
        /// Why.
        error: &'a Error,
    },
    /// Something the user should know that is not a failure (a sheet not made, say).
    Note(&'a Note),
}

/// Something a run tells its caller that is not a failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Note {
    /// Frames a resumed run found recorded as done but renders again, and why, in a line.
    #[error("{0}")]
    Stale(String),
    /// A sharded run makes no sheet or animation.
    #[error(
        "the contact sheet and the animation need every frame: a sharded run skips them \
         (resume the whole job afterwards to make them from the shards' files)"
    )]
    ShardedRunSkipsCollectors,
    /// Frames of different sizes make no animation.
    #[error("the frames differ in size: no animation")]
    SizesDiffer,
    /// Frames failed or were not rendered, so the animation was dropped.
    #[error("frames are missing: the animation was not written")]
    AnimationIncomplete,
}

/// How a run went.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Frames rendered and written by this run.
    pub written: usize,
    /// Frames skipped because an earlier run finished them.
    pub skipped: usize,
    /// Frames that failed, with why.
    pub failed: Vec<(usize, String)>,
    /// Whether the run was cancelled before every frame was started.
    pub cancelled: bool,
}

impl Summary {
    /// An error if any frame failed or the run was cancelled.
    pub fn into_result(self) -> Result<Summary> {
        if let Some((frame, why)) = self.failed.first() {
            let (frame, why, more) = (*frame, why.clone(), self.failed.len() - 1);
            return Err(JobError::FramesFailed { frame, why, more }.into());
        }
        if self.cancelled {
            return Err(JobError::Cancelled { written: self.written }.into());
        }
        Ok(self)
    }
}

/// Renders `job`'s frames of `options.shard`, calling `on_event` as it goes.
pub fn run(
    renderer: &mut Renderer,
    job: &Job,
    options: &RunOptions,
    on_event: &mut dyn FnMut(Event),
) -> Result<Summary> {
    let mut meshes = MeshCache::default();
    job.check_with(&mut meshes, &options.shard)?;
    let plan = resume::Plan::new(job, options, &mut meshes, on_event)?;
    let manifest = open_outputs(job, &plan)?;
    let summary = Summary { skipped: plan.skipped(), ..Summary::default() };
    on_event(Event::Started { total: plan.todo.len(), skipped: summary.skipped });
    if let Some(path) = &job.outputs.transforms {
        transforms::save(path, &record::transforms_views(job, &mut meshes)?)?;
    }
    let (collectors, animation_thread) = collect::collectors(job, options, on_event)?;
    let collectors = Arc::new(collectors);
    let mut tally = schedule::Tally { summary, manifest };
    let frames = schedule::Frames { job, options, plan: &plan, collectors: &collectors };
    frames.render(renderer, meshes, &mut tally, on_event);
    let summary = tally.summary;
    let collectors = Arc::try_unwrap(collectors).ok().expect("the encoders have finished");
    let incomplete = !summary.failed.is_empty() || summary.cancelled;
    collect::finish(collectors, animation_thread, incomplete, on_event)?;
    Ok(summary)
}

/// Makes the folders the job-wide outputs go in (and a single image's, so that one that cannot
/// be made is the run's error before it renders), and starts the manifest with the lines of the
/// frames already done.
fn open_outputs(job: &Job, plan: &resume::Plan) -> Result<Option<Manifest>> {
    if job.frame_count() == 1 {
        make_output_dirs(job, &plan.todo)?;
    }
    let outputs = &job.outputs;
    for path in
        [&plan.manifest_path, &outputs.transforms, &outputs.sheet, &outputs.animation].into_iter().flatten()
    {
        encode::make_parent(path)?;
    }
    plan.manifest_path.as_ref().map(|path| Manifest::create(path, &plan.kept)).transpose()
}
