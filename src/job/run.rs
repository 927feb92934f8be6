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

use std::collections::{BTreeMap, HashSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, SyncSender, channel, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use super::manifest::{self, Manifest, ManifestLine};
use super::transforms::{self, TransformsView};
use super::{FrameFile, FrameSpec, Job, JobError, Shard};
use crate::camera::Projection;
use crate::error::{Error, InputError, Result};
use crate::frame::attachments::srgb_encode;
use crate::frame::passes::{Pass, PassImage, Passes};
use crate::frame::{PixelFormat, PixelView};
use crate::output::OutputKind;
use crate::output::animation::ApngWriter;
use crate::output::sheet::{ContactSheet, SheetLayout};
use crate::renderer::{GpuScene, RenderedFrame, Renderer};
use crate::scene::keys::MeshCache;
use crate::scene::{ColorEncoding, Scene};
use crate::vulkan::shader::Program;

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

/// A frame handed to an encoder.
enum Work {
    /// Encode and write a rendered frame; `line` is its manifest line so far.
    Encode { rendered: RenderedFrame, encoding: ColorEncoding, files: Vec<FrameFile>, line: ManifestLine },
    /// A frame an earlier run wrote: read its image back for the sheet and the animation.
    Load { frame: usize, path: PathBuf },
}

/// What an encoder reports.
enum Done {
    Written(ManifestLine),
    Failed(usize, Error),
}

/// The outputs that need every frame's pixels, shared by the encoders.
struct Collectors {
    /// The sheet, where it goes, and each frame's panel labels.
    sheet: Option<(Mutex<ContactSheet>, PathBuf, Vec<Vec<String>>)>,
    animation: Option<SyncSender<(usize, Option<Vec<u8>>)>>,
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
    let all: Vec<usize> = (0..job.frame_count()).filter(|&k| options.shard.owns(k)).collect();
    let manifest_path = job.outputs.manifest.as_ref().map(|m| options.shard.file_name(m));
    let listed = Listing::new(manifest_path.as_deref());
    let done = if options.resume {
        let (done, stale) = finished_frames(job, manifest_path.as_deref(), &listed, &mut meshes)?;
        if let Some(note) = stale.note() {
            on_event(Event::Note(&Note::Stale(note)));
        }
        done
    } else {
        Vec::new()
    };
    let done_set: HashSet<usize> = done.iter().map(|l| l.frame).collect();
    let kept: Vec<ManifestLine> = done.iter().filter(|l| options.shard.owns(l.frame)).cloned().collect();
    let todo: Vec<usize> = all.iter().copied().filter(|k| !done_set.contains(k)).collect();
    if job.frame_count() == 1 {
        // One image: a folder that cannot be made is the run's error, before it renders.
        make_output_dirs(job, &todo)?;
    }
    for path in [&manifest_path, &job.outputs.transforms, &job.outputs.sheet, &job.outputs.animation]
        .into_iter()
        .flatten()
    {
        make_parent(path)?;
    }
    let mut manifest = match &manifest_path {
        Some(path) => Some(Manifest::create(path, &kept)?),
        None => None,
    };
    let mut summary = Summary { skipped: all.len() - todo.len(), ..Summary::default() };
    on_event(Event::Started { total: todo.len(), skipped: summary.skipped });
    if let Some(path) = &job.outputs.transforms {
        transforms::save(path, &transforms_views(job, &mut meshes)?)?;
    }

    let (collectors, animation_thread) = collectors(job, options, on_event)?;
    let collectors = Arc::new(collectors);
    let encoders = options.encoders.max(1);
    let (work_tx, work_rx) = sync_channel::<Work>(encoders);
    let work_rx = Arc::new(Mutex::new(work_rx));
    let (done_tx, done_rx) = channel::<Done>();
    std::thread::scope(|s| {
        for _ in 0..encoders {
            let (rx, tx, collectors) = (work_rx.clone(), done_tx.clone(), collectors.clone());
            s.spawn(move || encode_loop(&rx, &tx, &collectors));
        }
        drop(done_tx);
        if collectors.sheet.is_some() || collectors.animation.is_some() {
            for &k in all.iter().filter(|k| done_set.contains(k)) {
                if let Some(path) = job.path_for(&job.frame(k)) {
                    let _ = work_tx.send(Work::Load { frame: k, path: PathBuf::from(path) });
                }
            }
        }
        let mut render =
            Render { job, renderer, work: &work_tx, listed: &listed, scenes: Vec::new(), meshes };
        let mut in_flight = VecDeque::new();
        for &k in &todo {
            if options.cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed)) {
                summary.cancelled = true;
                break;
            }
            let stop = !options.keep_going && !summary.failed.is_empty();
            if stop {
                break;
            }
            match render.submit(k) {
                Ok(pending) => in_flight.push_back(pending),
                Err(e) => report(Done::Failed(k, e), &mut summary, &mut manifest, on_event),
            }
            while in_flight.len() >= options.frames_in_flight.max(1) {
                let pending = in_flight.pop_front().expect("not empty");
                if let Err(failed) = render.finish(pending, on_event) {
                    report(failed, &mut summary, &mut manifest, on_event);
                }
            }
            while let Ok(d) = done_rx.try_recv() {
                report(d, &mut summary, &mut manifest, on_event);
            }
        }
        while let Some(pending) = in_flight.pop_front() {
            if let Err(failed) = render.finish(pending, on_event) {
                report(failed, &mut summary, &mut manifest, on_event);
            }
        }
        drop(render);
        drop(work_tx);
        for d in done_rx {
            report(d, &mut summary, &mut manifest, on_event);
        }
    });
    let collectors = Arc::try_unwrap(collectors).ok().expect("the encoders have finished");
    finish_collectors(
        collectors,
        animation_thread,
        !summary.failed.is_empty() || summary.cancelled,
        on_event,
    )?;
    Ok(summary)
}

/// Records what an encoder (or the renderer) reports: the manifest line of a written frame, or
/// the failure.
fn report(
    done: Done,
    summary: &mut Summary,
    manifest: &mut Option<Manifest>,
    on_event: &mut dyn FnMut(Event),
) {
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

/// Writes a frame's `files` (each atomically, its directory made if needed) from its colour
/// and its other passes (`pass`); `encoding` is the colour's, for 8-bit term files.
pub fn write_files(
    files: &[FrameFile],
    color: PixelView,
    pass: &dyn Fn(Pass) -> Option<PassImage>,
    encoding: ColorEncoding,
) -> Result<()> {
    for file in files {
        let path = Path::new(&file.path);
        make_parent(path)?;
        let bytes = if file.preview {
            let id = file.passes.iter().next().and_then(pass).ok_or_else(|| Error::Encode {
                path: path.to_path_buf(),
                message: "the ID pass was not rendered".into(),
            })?;
            let preview = crate::output::palette::id_preview(&id);
            let view =
                PixelView::new(preview.width(), preview.height(), PixelFormat::Rgba8, preview.as_raw());
            crate::output::encode(view, path)?
        } else {
            crate::output::encode_passes(file.kind, file.passes, color, pass, encoding, path)?
        };
        crate::output::write(path, &bytes)?;
    }
    Ok(())
}

/// An encoder thread: takes work until the queue closes.
fn encode_loop(work: &Mutex<Receiver<Work>>, done: &Sender<Done>, collectors: &Collectors) {
    loop {
        let next = work.lock().unwrap_or_else(|e| e.into_inner()).recv();
        let Ok(item) = next else { return };
        match item {
            Work::Encode { rendered, encoding, files, mut line } => {
                let started = Instant::now();
                let frame = line.frame;
                let pixels = rendered.color();
                let written = write_files(&files, pixels, &|p| rendered.pass(p), encoding);
                if written.is_ok() {
                    collectors.add(frame, pixels, encoding);
                }
                drop(rendered);
                line.encode_ms = started.elapsed().as_secs_f64() * 1e3;
                let _ = done.send(match written {
                    Ok(()) => Done::Written(line),
                    Err(e) => Done::Failed(frame, e),
                });
            }
            Work::Load { frame, path } => {
                if let Ok(img) = image::open(&path) {
                    let img = img.to_rgba8();
                    let view = PixelView::new(img.width(), img.height(), PixelFormat::Rgba8, img.as_raw());
                    collectors.add(frame, view, ColorEncoding::Linear);
                }
            }
        }
    }
}

impl Collectors {
    /// Adds frame `frame`'s pixels to the sheet and the animation.
    fn add(&self, frame: usize, pixels: PixelView, encoding: ColorEncoding) {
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

/// What a manifest line records of its frame's settings: each swept key's value.
fn frame_values(job: &Job, frame: &FrameSpec) -> BTreeMap<String, serde_json::Value> {
    job.sweeps
        .iter()
        .zip(&frame.values)
        .map(|(s, &v)| (s.key.path().to_string(), serde_json::to_value(&s.values[v]).unwrap_or_default()))
        .collect()
}

/// Why manifest lines of an earlier run do not count as done for this one: the frames whose
/// recorded settings differ from what this job would render, by what differs.
#[derive(Debug, Default)]
struct Stale {
    /// `(what differs, how many frames)`, in the order first met.
    reasons: Vec<(String, usize)>,
}

impl Stale {
    fn add(&mut self, why: String) {
        match self.reasons.iter_mut().find(|(r, _)| *r == why) {
            Some((_, n)) => *n += 1,
            None => self.reasons.push((why, 1)),
        }
    }

    /// One line for the user, if any frame is rendered again.
    fn note(&self) -> Option<String> {
        if self.reasons.is_empty() {
            return None;
        }
        let total: usize = self.reasons.iter().map(|(_, n)| n).sum();
        let mut reasons: Vec<String> =
            self.reasons.iter().take(4).map(|(why, n)| format!("{why} ({n} frame(s))")).collect();
        if self.reasons.len() > 4 {
            reasons.push(format!("and {} more differences", self.reasons.len() - 4));
        }
        Some(format!(
            "{total} frame(s) the manifest records as done were made with other settings or their files changed, \
             and are rendered again: {}",
            reasons.join("; ")
        ))
    }
}

/// Why `line` does not describe what `job` renders now as frame `line.frame`, if it does not:
/// its size, camera and swept values must equal this job's, and each of its files be there
/// at that size.
fn stale_reason(job: &Job, line: &ManifestLine, listed: &Listing, meshes: &mut MeshCache) -> Option<String> {
    let frame = job.frame(line.frame);
    if line.values != frame_values(job, &frame) {
        return Some("other swept values".into());
    }
    let Ok(scene) = job.scene_for(&frame, meshes) else { return Some("a scene that no longer loads".into()) };
    let camera = camera_record(&scene);
    let size = |c: &serde_json::Value| (c["width"].as_u64(), c["height"].as_u64());
    let (was, now) = (size(&line.camera), size(&camera));
    if was != now {
        let text = |(w, h): (Option<u64>, Option<u64>)| format!("{}x{}", w.unwrap_or(0), h.unwrap_or(0));
        return Some(format!("size {}, now {}", text(was), text(now)));
    }
    if line.camera != camera {
        return Some("another camera".into());
    }
    let expected = now.0.zip(now.1).map(|(w, h)| (w as u32, h as u32));
    for file in &line.files {
        let path = listed.dir.join(file);
        if !path.is_file() {
            return Some("a file missing".into());
        }
        if crate::output::dimensions(&path) != expected {
            return Some("a file of another size (or not an image vkshade wrote)".into());
        }
    }
    None
}

/// The frames of `shard` a resumed run of `job` would skip, as recorded done in its manifest
/// (and its shards' manifests beside it) and still this job's, and a note on the recorded ones
/// it renders again (other settings, files changed); what [`run`] does with
/// [`RunOptions::resume`], without rendering anything.
pub fn resumed_frames(job: &Job, shard: &Shard) -> Result<(Vec<usize>, Option<String>)> {
    let manifest_path = job.outputs.manifest.as_ref().map(|m| shard.file_name(m));
    let listed = Listing::new(manifest_path.as_deref());
    let (done, stale) = finished_frames(job, manifest_path.as_deref(), &listed, &mut MeshCache::default())?;
    Ok((done.iter().map(|l| l.frame).filter(|&k| shard.owns(k)).collect(), stale.note()))
}

/// The frames done according to the manifest at `path` and, for a whole-job run, its shards'
/// manifests beside it (so that a run after a job array makes the sheet from their files): the
/// lines of this job's frames whose settings are still this job's ([`stale_reason`]), and why
/// the others are not.
fn finished_frames(
    job: &Job,
    path: Option<&Path>,
    listed: &Listing,
    meshes: &mut MeshCache,
) -> Result<(Vec<ManifestLine>, Stale)> {
    let Some(path) = path else {
        return Err(JobError::ResumeWithoutManifest.into());
    };
    let mut files = vec![path.to_path_buf()];
    if let (Some(dir), Some(stem)) = (path.parent(), path.file_stem()) {
        let prefix = format!("{}.shard-", stem.to_string_lossy());
        if let Ok(entries) = std::fs::read_dir(if dir.as_os_str().is_empty() { Path::new(".") } else { dir })
        {
            let mut shards: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p != path && p.file_name().is_some_and(|n| n.to_string_lossy().starts_with(&prefix))
                })
                .collect();
            shards.sort();
            files.extend(shards);
        }
    }
    let mut lines = BTreeMap::new();
    for file in files {
        for line in manifest::read(&file)? {
            // A line counts only for the frame of this job it describes: same index, same files.
            let current = line.frame < job.frame_count()
                && line.files
                    == job
                        .files_for(&job.frame(line.frame))
                        .iter()
                        .map(|f| listed.name(&f.path))
                        .collect::<Vec<_>>();
            if current && line.complete {
                lines.insert(line.frame, line);
            }
        }
    }
    let mut stale = Stale::default();
    lines.retain(|_, line| match stale_reason(job, line, listed, meshes) {
        Some(why) => {
            stale.add(why);
            false
        }
        None => true,
    });
    Ok((lines.into_values().collect(), stale))
}

/// How the manifest names a frame's files: relative to its own directory, as transforms.json
/// does, so that the output folder can move.
struct Listing {
    dir: PathBuf,
}

impl Listing {
    fn new(manifest: Option<&Path>) -> Listing {
        let dir = manifest.and_then(Path::parent).map(Path::to_path_buf).unwrap_or_default();
        Listing { dir: std::path::absolute(&dir).unwrap_or(dir) }
    }

    fn name(&self, path: &str) -> String {
        let absolute = std::path::absolute(path).unwrap_or_else(|_| PathBuf::from(path));
        transforms::relative_path(&absolute, &self.dir).unwrap_or_else(|| path.to_string())
    }
}

/// Makes the directory `path` goes in, as a job writes into folders of its own.
fn make_parent(path: &Path) -> Result<()> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir)
            .map_err(|source| Error::OutputDirectory { dir: dir.to_path_buf(), source }),
        None => Ok(()),
    }
}

/// Makes every directory the files of `frames` go in, before anything is rendered, so that an
/// output path that cannot be written fails at once, naming the directory. (A job of several
/// frames makes each frame's as it writes it, so that with `keep_going` one bad folder fails
/// one frame.)
pub fn make_output_dirs(job: &Job, frames: &[usize]) -> Result<()> {
    let dirs: std::collections::BTreeSet<PathBuf> = frames
        .iter()
        .flat_map(|&k| job.files_for(&job.frame(k)))
        .filter_map(|f| Path::new(&f.path).parent().map(Path::to_path_buf))
        .collect();
    dirs.iter().try_for_each(|dir| make_parent(&dir.join("x")))
}

/// The sheet and the animation, if the job asks for them and this run can make them.
fn collectors(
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
fn finish_collectors(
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

/// The manifest's record of a frame's camera: image size, K (pixels, OpenCV), world_to_camera
/// (OpenCV axes), near and far.
fn camera_record(scene: &Scene) -> serde_json::Value {
    let (w, h) = (scene.image.width, scene.image.height);
    let camera = &scene.camera;
    let k = camera.intrinsics(w, h).map(|k| [[k.fx, 0.0, k.cx], [0.0, k.fy, k.cy], [0.0, 0.0, 1.0]]);
    serde_json::json!({
        "width": w,
        "height": h,
        "K": k,
        "world_to_camera": camera.world_to_camera_opencv(),
        "near": camera.near,
        "far": camera.far,
    })
}

/// Every frame of the job as a transforms.json camera, its image path relative to the file.
fn transforms_views(job: &Job, meshes: &mut MeshCache) -> Result<Vec<TransformsView>> {
    let Some(file) = &job.outputs.transforms else { return Ok(Vec::new()) };
    let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut views = Vec::new();
    for k in 0..job.frame_count() {
        let frame = job.frame(k);
        let scene = job.scene_for(&frame, meshes)?;
        let (w, h) = (scene.image.width, scene.image.height);
        let k_camera = scene.camera.intrinsics(w, h).ok_or_else(|| {
            InputError::new("transforms.json holds pinhole cameras: an orthographic camera has none")
        })?;
        let image = job
            .path_for(&frame)
            .ok_or_else(|| InputError::new("transforms needs [output] path: the images it lists"))?;
        let relative = |path: String| transforms::relative_path(Path::new(&path), &dir).unwrap_or(path);
        let file_path = relative(image);
        // nerfstudio reads a depth `.npy` in scene units and a mask image beside each frame.
        let files = job.files_for(&frame);
        let single = |pass: Pass, kind: OutputKind| {
            let f =
                files.iter().find(|f| f.passes == Passes::NONE.with(pass) && f.kind == kind && !f.preview)?;
            Some(relative(f.path.clone())).filter(|p| *p != file_path)
        };
        let (depth_file_path, mask_path) =
            (single(Pass::Depth, OutputKind::Npy), single(Pass::Mask, OutputKind::Png));
        let c2w = scene.camera.camera_to_world_opengl().transpose().to_cols_array_2d();
        views.push(TransformsView {
            file_path,
            fx: f64::from(k_camera.fx),
            fy: f64::from(k_camera.fy),
            cx: f64::from(k_camera.cx),
            cy: f64::from(k_camera.cy),
            width: w,
            height: h,
            camera_to_world: c2w.map(|row| row.map(f64::from)),
            fov_y_degrees: match scene.camera.projection {
                Projection::Perspective { fov_y_degrees } => Some(f64::from(fov_y_degrees)),
                _ => None,
            },
            depth_file_path,
            mask_path,
        });
    }
    Ok(views)
}
