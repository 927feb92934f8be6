//! Which frames a run renders: its shard's, less those an earlier run's manifest (and its
//! shards' manifests beside it) records as done, whose settings are still this job's and whose
//! files are still there.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use super::record::{Listing, camera_record, frame_values};
use super::{Event, Note, RunOptions};
use crate::error::Result;
use crate::job::manifest::{self, ManifestLine};
use crate::job::{Job, JobError, Shard};
use crate::scene::keys::MeshCache;

/// What a run renders and what it keeps of an earlier one.
pub(super) struct Plan {
    /// This shard's frames.
    pub(super) all: Vec<usize>,
    /// Frames an earlier run finished (of every shard, for the sheet and the animation).
    pub(super) done: HashSet<usize>,
    /// The manifest lines of this shard's finished frames, which the new manifest starts with.
    pub(super) kept: Vec<ManifestLine>,
    /// The frames to render, in order.
    pub(super) todo: Vec<usize>,
    /// This shard's manifest.
    pub(super) manifest_path: Option<PathBuf>,
    /// How the manifest names files.
    pub(super) listed: Listing,
}

impl Plan {
    /// The plan of `job` run with `options`; a resumed run notes the recorded frames it renders
    /// again.
    pub(super) fn new(
        job: &Job,
        options: &RunOptions,
        meshes: &mut MeshCache,
        on_event: &mut dyn FnMut(Event),
    ) -> Result<Plan> {
        let all: Vec<usize> = (0..job.frame_count()).filter(|&k| options.shard.owns(k)).collect();
        let manifest_path = job.outputs.manifest.as_ref().map(|m| options.shard.file_name(m));
        let listed = Listing::new(manifest_path.as_deref());
        let finished = if options.resume {
            let (done, stale) = finished_frames(job, manifest_path.as_deref(), &listed, meshes)?;
            if let Some(note) = stale.note() {
                on_event(Event::Note(&Note::Stale(note)));
            }
            done
        } else {
            Vec::new()
        };
        let done: HashSet<usize> = finished.iter().map(|l| l.frame).collect();
        let kept = finished.into_iter().filter(|l| options.shard.owns(l.frame)).collect();
        let todo = all.iter().copied().filter(|k| !done.contains(k)).collect();
        Ok(Plan { all, done, kept, todo, manifest_path, listed })
    }

    /// Frames of this shard skipped as done.
    pub(super) fn skipped(&self) -> usize {
        self.all.len() - self.todo.len()
    }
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
/// it renders again (other settings, files changed); what [`run`](super::run()) does with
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
