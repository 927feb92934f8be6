//! The rendering thread of a run: it submits frames (up to [`RunOptions::frames_in_flight`]),
//! waits for the oldest, shows it to the caller and queues it for an encoder, and records what
//! the encoders report, in the manifest and the [`Summary`].

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, SyncSender, channel, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use super::collect::Collectors;
use super::encode::{Done, Work, encode_loop};
use super::record::{Listing, camera_record, frame_values};
use super::resume::Plan;
use super::{Event, RunOptions, Summary};
use crate::error::Result;
use crate::job::manifest::{Manifest, ManifestLine};
use crate::job::{FrameSpec, Job, JobError};
use crate::renderer::{GpuScene, Renderer};
use crate::scene::Scene;
use crate::scene::keys::MeshCache;
use crate::vulkan::shader::Program;

/// What a run has to render, and where its frames go.
pub(super) struct Frames<'a> {
    pub(super) job: &'a Job,
    pub(super) options: &'a RunOptions,
    pub(super) plan: &'a Plan,
    pub(super) collectors: &'a Arc<Collectors>,
}

/// How the run is going: its summary and its manifest.
pub(super) struct Tally {
    pub(super) summary: Summary,
    pub(super) manifest: Option<Manifest>,
}

impl Frames<'_> {
    /// Renders the plan's frames with `renderer`, the encoders on threads of their own, until
    /// every frame is written, has failed, or the run stops (cancelled, or a failure without
    /// `keep_going`).
    pub(super) fn render(
        &self,
        renderer: &mut Renderer,
        meshes: MeshCache,
        tally: &mut Tally,
        on_event: &mut dyn FnMut(Event),
    ) {
        let encoders = self.options.encoders.max(1);
        let (work_tx, work_rx) = sync_channel::<Work>(encoders);
        let work_rx = Arc::new(Mutex::new(work_rx));
        let (done_tx, done_rx) = channel::<Done>();
        std::thread::scope(|s| {
            for _ in 0..encoders {
                let (rx, tx, collectors) = (work_rx.clone(), done_tx.clone(), self.collectors.clone());
                s.spawn(move || encode_loop(&rx, &tx, &collectors));
            }
            drop(done_tx);
            self.load_done(&work_tx);
            let job = self.job;
            let mut render = Render {
                job,
                renderer,
                work: &work_tx,
                listed: &self.plan.listed,
                scenes: Vec::new(),
                meshes,
            };
            self.submit_all(&mut render, &done_rx, tally, on_event);
            drop(render);
            drop(work_tx);
            for d in done_rx {
                tally.report(d, on_event);
            }
        });
    }

    /// Hands the frames an earlier run wrote to the encoders, to be read back for the sheet
    /// and the animation.
    fn load_done(&self, work: &SyncSender<Work>) {
        if self.collectors.sheet.is_none() && self.collectors.animation.is_none() {
            return;
        }
        for &k in self.plan.all.iter().filter(|k| self.plan.done.contains(k)) {
            if let Some(path) = self.job.path_for(&self.job.frame(k)) {
                let _ = work.send(Work::Load { frame: k, path: PathBuf::from(path) });
            }
        }
    }

    /// Submits the frames to render in order, keeping at most `frames_in_flight` on the GPU,
    /// and finishes those still in flight when it stops.
    fn submit_all(
        &self,
        render: &mut Render,
        done: &Receiver<Done>,
        tally: &mut Tally,
        on_event: &mut dyn FnMut(Event),
    ) {
        let options = self.options;
        let mut in_flight = VecDeque::new();
        for &k in &self.plan.todo {
            if options.cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed)) {
                tally.summary.cancelled = true;
                break;
            }
            let stop = !options.keep_going && !tally.summary.failed.is_empty();
            if stop {
                break;
            }
            match render.submit(k) {
                Ok(pending) => in_flight.push_back(pending),
                Err(e) => tally.report(Done::Failed(k, e), on_event),
            }
            while in_flight.len() >= options.frames_in_flight.max(1) {
                let pending = in_flight.pop_front().expect("not empty");
                if let Err(failed) = render.finish(pending, on_event) {
                    tally.report(failed, on_event);
                }
            }
            while let Ok(d) = done.try_recv() {
                tally.report(d, on_event);
            }
        }
        while let Some(pending) = in_flight.pop_front() {
            if let Err(failed) = render.finish(pending, on_event) {
                tally.report(failed, on_event);
            }
        }
    }
}

impl Tally {
    /// Records what an encoder (or the renderer) reports: the manifest line of a written frame, or
    /// the failure.
    fn report(&mut self, done: Done, on_event: &mut dyn FnMut(Event)) {
        let (summary, manifest) = (&mut self.summary, &mut self.manifest);
        let (frame, error) = match done {
            Done::Written(line) => match manifest.as_mut().map_or(Ok(()), |m| m.append(&line)) {
                Ok(()) => {
                    summary.written += 1;
                    on_event(Event::Written { line: &line });
                    return;
                }
                Err(e) => (line.frame, e),
            },
            Done::Failed(frame, e) => (frame, e),
        };
        on_event(Event::Failed { frame, error: &error });
        summary.failed.push((frame, error.to_string()));
    }
}

/// A submitted frame and what its manifest line will say.
struct Pending {
    frame: FrameSpec,
    scene: Scene,
    submitted: crate::renderer::SubmittedFrame,
    started: Instant,
}

/// The rendering side of a run.
struct Render<'a> {
    job: &'a Job,
    renderer: &'a mut Renderer,
    work: &'a SyncSender<Work>,
    listed: &'a Listing,
    /// Geometry uploaded so far; a frame whose meshes differ (a crease angle swept) adds one.
    scenes: Vec<GpuScene>,
    meshes: MeshCache,
}

impl Render<'_> {
    /// Builds frame `k`'s scene and submits it.
    fn submit(&mut self, k: usize) -> Result<Pending> {
        let frame = self.job.frame(k);
        let scene = self.job.scene_for(&frame, &mut self.meshes)?;
        let program = Program::Shaded(scene.shading.interpolation);
        let gpu = match self.scenes.iter().position(|g| g.can_draw(&scene, program)) {
            Some(i) => &self.scenes[i],
            None => {
                const KEPT: usize = 4; // distinct geometries kept uploaded
                if self.scenes.len() == KEPT {
                    self.scenes.remove(0);
                }
                let gpu = self.renderer.prepare_for(&scene, &self.job.modes())?;
                self.scenes.push(gpu);
                self.scenes.last().expect("pushed")
            }
        };
        let options = self.job.render_options();
        let started = Instant::now();
        let submitted = self.renderer.submit(gpu, &scene, &options)?;
        Ok(Pending { frame, scene, submitted, started })
    }

    /// Waits for a frame, shows it to the caller and hands it to an encoder.
    fn finish(&mut self, p: Pending, on_event: &mut dyn FnMut(Event)) -> std::result::Result<(), Done> {
        let index = p.frame.index;
        let rendered = p.submitted.wait().map_err(|e| Done::Failed(index, e))?;
        let render_ms = p.started.elapsed().as_secs_f64() * 1e3;
        on_event(Event::Rendered {
            frame: &p.frame,
            scene: &p.scene,
            pixels: rendered.color(),
            rendered: &rendered,
        });
        let files = self.job.files_for(&p.frame);
        let line = ManifestLine {
            frame: index,
            view: p.frame.view,
            files: files.iter().map(|f| self.listed.name(&f.path)).collect(),
            values: frame_values(self.job, &p.frame),
            camera: camera_record(&p.scene),
            render_ms,
            encode_ms: 0.0,
            complete: true,
        };
        let work = Work::Encode { rendered, encoding: p.scene.image.color, files, line };
        self.work.send(work).map_err(|_| Done::Failed(index, JobError::EncodersStopped.into()))
    }
}
