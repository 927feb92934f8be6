//! The batch section of `vkshade bench`: an orbit of `--batch-views` views of the mesh, each
//! written as a PNG file, made three ways, one after the other in each run so that a change in
//! the machine's load affects all three alike:
//!
//! - **one job through the library**: `job::load` + `job::run` on a renderer made for it, so
//!   device setup and mesh load count;
//! - **one job as a process**: `vkshade render MESH --orbit N -o 'DIR/{view:03}.png'`, so the
//!   process start, the Vulkan loader and the driver's own start count too;
//! - **N processes**: `vkshade render MESH --orbit N --shard k/N` for k = 0..N, one after the
//!   other, as a shell loop would run them.
//!
//! The library run is judged against N steady-state frames (render + readback, one prepared
//! scene drawn again and again on the bench's renderer), drawn just before it; each ratio is
//! taken within one run, then the median over runs is reported. Beside wall-clock time the
//! table gives CPU time (this process and its children), which a shared machine's other load
//! moves less.

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use super::super::errors::{BenchError, Result};
use vkshade::error::Error;
use vkshade::frame::RenderOptions;
use vkshade::job::OrbitSpec;
use vkshade::job::{self, JobSource, RunOptions, ViewsSpec};
use vkshade::renderer::{GpuScene, Renderer, RendererDesc};
use vkshade::scene::Scene;

use super::median_of;

/// The job must be at least this many times faster than one process per view (issue 7).
const MIN_SPEED_UP: f64 = 2.9;
/// The job may take at most this many times N steady-state frames: what setup, the files and
/// the frames' varying coverage may add (issue 7).
const MAX_OVERHEAD: f64 = 1.25;

/// What the batch section renders, and with what.
pub struct Batch<'a> {
    pub exe: &'a Path,
    pub mesh: &'a str,
    pub size: (u32, u32),
    pub views: usize,
    /// The renderer of the library run (the bench's: no pipeline cache).
    pub desc: &'a RendererDesc,
    /// `--device`, passed on to the processes.
    pub device: Option<&'a str>,
    pub scratch: &'a Path,
}

/// What one way cost: wall-clock time, and the CPU time of this process and its children
/// (`None` where `/proc` does not say). On a shared machine the CPU time moves less with the
/// other users' load than the wall-clock time does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Cost {
    pub wall: Duration,
    pub cpu: Option<Duration>,
}

/// The section's results: medians over the runs, and the ratios taken run by run (each from
/// times measured within seconds of each other), then their medians.
#[derive(Debug, Clone, Copy)]
pub struct BatchTimes {
    /// One steady-state frame (render + readback), from [`STEADY_DRAWS`] drawn just before
    /// each library run.
    pub frame: Cost,
    pub library: Cost,
    pub library_parts: LibraryParts,
    pub process: Cost,
    pub processes: Cost,
    /// N processes over one job process.
    pub speed_up: f64,
    /// N processes over the library run.
    pub speed_up_library: f64,
    /// N processes over one job process, in CPU time.
    pub speed_up_cpu: Option<f64>,
    /// The library run over N steady-state frames, in wall-clock and in CPU time.
    pub overhead: f64,
    pub overhead_cpu: Option<f64>,
}

/// The library run in parts: renderer, job load (mesh included), and the frames.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct LibraryParts {
    pub setup: Duration,
    pub load: Duration,
    pub frames: Duration,
}

/// One run of the section: the three ways and the steady-state frame drawn just before.
struct Run {
    frame: Cost,
    library: Cost,
    library_parts: LibraryParts,
    process: Cost,
    processes: Cost,
}

/// Steady-state frames drawn just before each library run.
const STEADY_DRAWS: usize = 10;

impl Batch<'_> {
    /// Runs the three ways `runs` times each, one after the other, each library run just after
    /// [`STEADY_DRAWS`] steady-state frames of `scene` (prepared as `gpu`) on `renderer`.
    pub fn measure(
        &self,
        runs: usize,
        renderer: &mut Renderer,
        gpu: &GpuScene,
        scene: &Scene,
    ) -> Result<BatchTimes> {
        let options = RenderOptions::default();
        renderer.draw(gpu, scene, &options)?;
        let mut runs_seen = Vec::new();
        for _ in 0..runs.max(1) {
            // Wall-clock: the median draw; CPU time: the mean, as it counts in 10 ms ticks.
            let mut walls = Vec::with_capacity(STEADY_DRAWS);
            let all = cost(|| {
                for _ in 0..STEADY_DRAWS {
                    walls.push(cost(|| renderer.draw(gpu, scene, &options).map(drop))?.wall);
                }
                Ok::<(), Error>(())
            })?;
            let frame = Cost { wall: median_of(walls), cpu: all.cpu.map(|c| c / STEADY_DRAWS as u32) };
            let mut library_parts = LibraryParts::default();
            let library = cost(|| self.library_run().map(|p| library_parts = p))?;
            let process = cost(|| self.process_run())?;
            let processes = cost(|| self.processes_run())?;
            runs_seen.push(Run { frame, library, library_parts, process, processes });
        }
        let n = self.views as f64;
        let ratio = |f: &dyn Fn(&Run) -> f64| median_of(runs_seen.iter().map(f).collect());
        let cpu = |c: Cost| c.cpu.map(secs);
        // a / (times × b) in CPU time, where it is known.
        let cpu_ratio = |a: fn(&Run) -> Cost, b: fn(&Run) -> Cost, times: f64| {
            let known = runs_seen.iter().all(|r| cpu(a(r)).is_some() && cpu(b(r)).is_some());
            known.then(|| ratio(&|r| cpu(a(r)).expect("known") / (times * cpu(b(r)).expect("known"))))
        };
        let overhead_cpu = cpu_ratio(|r| r.library, |r| r.frame, n);
        let speed_up_cpu = cpu_ratio(|r| r.processes, |r| r.process, 1.0);
        // The median library run whole, so that its parts add up to its time.
        let mut by_library: Vec<_> = runs_seen.iter().map(|r| (r.library, r.library_parts)).collect();
        by_library.sort();
        let (library, library_parts) = by_library[by_library.len() / 2];
        Ok(BatchTimes {
            frame: median_of(runs_seen.iter().map(|r| r.frame).collect()),
            library,
            library_parts,
            process: median_of(runs_seen.iter().map(|r| r.process).collect()),
            processes: median_of(runs_seen.iter().map(|r| r.processes).collect()),
            speed_up: ratio(&|r| secs(r.processes.wall) / secs(r.process.wall)),
            speed_up_library: ratio(&|r| secs(r.processes.wall) / secs(r.library.wall)),
            speed_up_cpu,
            overhead: ratio(&|r| secs(r.library.wall) / (n * secs(r.frame.wall))),
            overhead_cpu,
        })
    }

    /// The job through the library, from a new renderer to the last file written.
    fn library_run(&self) -> Result<LibraryParts> {
        let dir = self.fresh_dir("library")?;
        let start = Instant::now();
        let mut renderer = Renderer::new(self.desc)?;
        let setup = start.elapsed();
        let source = JobSource {
            input: Some(self.mesh.to_string()),
            size: Some(self.size),
            views: Some(ViewsSpec {
                orbit: Some(OrbitSpec { count: self.views, ..OrbitSpec::default() }),
                ..ViewsSpec::default()
            }),
            path: Some(template(&dir)),
            ..JobSource::default()
        };
        let job = job::load(&source)?;
        let load = start.elapsed() - setup;
        let summary = job::run(&mut renderer, &job, &RunOptions::default(), &mut |_| {})?.into_result()?;
        drop(renderer);
        let total = start.elapsed();
        if summary.written != self.views {
            return Err(BenchError::JobFramesMissing { written: summary.written, views: self.views }.into());
        }
        self.check_files(&dir)?;
        Ok(LibraryParts { setup, load, frames: total - setup - load })
    }

    /// The job as one `vkshade render` process.
    fn process_run(&self) -> Result<()> {
        let dir = self.fresh_dir("process")?;
        self.render(&dir, None)?;
        self.check_files(&dir)
    }

    /// One process per view, one after the other.
    fn processes_run(&self) -> Result<()> {
        let dir = self.fresh_dir("processes")?;
        for k in 0..self.views {
            self.render(&dir, Some(k))?;
        }
        self.check_files(&dir)
    }

    /// Runs `vkshade render` on the orbit into `dir`: every view, or shard `k` of N.
    fn render(&self, dir: &Path, shard: Option<usize>) -> Result<()> {
        let mut cmd = super::render_command(self.exe, self.mesh, self.size, self.device);
        cmd.arg("--orbit").arg(self.views.to_string()).arg("-o").arg(template(dir)).arg("--quiet");
        if let Some(k) = shard {
            cmd.arg("--shard").arg(format!("{k}/{}", self.views));
        }
        let status = cmd.stderr(Stdio::null()).status().map_err(|e| Error::io(self.exe, e))?;
        if !status.success() {
            let args = format!(" ... --orbit {}", self.views);
            return Err(BenchError::RenderFailed { exe: self.exe.to_path_buf(), args }.into());
        }
        Ok(())
    }

    /// An empty directory for one way's files.
    fn fresh_dir(&self, name: &str) -> Result<std::path::PathBuf> {
        let dir = self.scratch.join(format!("batch-{name}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(dir)
    }

    /// Fails unless `dir` holds one PNG per view (a way that wrote less would look fast).
    fn check_files(&self, dir: &Path) -> Result<()> {
        let pngs = std::fs::read_dir(dir)
            .map_err(|e| Error::io(dir, e))?
            .filter_map(|e| e.ok())
            .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
            .count();
        if pngs != self.views {
            return Err(
                BenchError::BatchFilesMissing { pngs, dir: dir.to_path_buf(), views: self.views }.into()
            );
        }
        Ok(())
    }
}

/// Prints the batch table.
pub fn print_table(t: &BatchTimes, batch: &Batch, runs: usize) {
    let n = batch.views as f64;
    let (w, h) = batch.size;
    println!("batch: {} orbit views at {w}x{h} written as PNG, median of {runs}:", batch.views);
    println!("  {:<40} {:>9} {:>9} {:>10} {:>10}", "", "total", "images/s", "per image", "CPU/image");
    let row = |name: &str, c: Cost, images: f64| {
        let s = secs(c.wall);
        let cpu = c.cpu.map_or("-".to_string(), |d| format!("{:.1} ms", secs(d) / images * 1e3));
        println!("  {name:<40} {s:>7.2} s {:>9.1} {:>7.1} ms {cpu:>10}", images / s, s / images * 1e3);
    };
    row("steady-state frame (render + readback)", t.frame, 1.0);
    row("one job, library (setup included)", t.library, n);
    row("one job, one `vkshade render` process", t.process, n);
    row(&format!("{} processes, one view each", batch.views), t.processes, n);
    let p = t.library_parts;
    println!(
        "  library run: setup {:.0} ms, job load {:.0} ms, frames {:.0} ms ({:.1} ms each)",
        secs(p.setup) * 1e3,
        secs(p.load) * 1e3,
        secs(p.frames) * 1e3,
        secs(p.frames) / n * 1e3
    );
    let cpu = t.speed_up_cpu.map_or(String::new(), |o| format!(" (CPU {o:.2}x)"));
    println!(
        "  speed-up over {} processes: {:.2}x as one process{cpu}, {:.2}x in the library; target >= \
         {MIN_SPEED_UP}x: {}",
        batch.views,
        t.speed_up,
        t.speed_up_library,
        verdict(t.speed_up >= MIN_SPEED_UP)
    );
    let cpu = t.overhead_cpu.map_or(String::new(), |o| format!(" (CPU {o:.2})"));
    println!(
        "  library job / {} steady-state frames: {:.2}{cpu}; target <= {MAX_OVERHEAD}: {}",
        batch.views,
        t.overhead,
        verdict(t.overhead <= MAX_OVERHEAD)
    );
}

fn verdict(met: bool) -> &'static str {
    if met { "met" } else { "MISSED" }
}

/// The output template of the files in `dir`.
fn template(dir: &Path) -> String {
    dir.join("{view:03}.png").to_string_lossy().into_owned()
}

/// What `f` cost.
fn cost<E>(f: impl FnOnce() -> std::result::Result<(), E>) -> std::result::Result<Cost, E> {
    let (start, cpu) = (Instant::now(), cpu_time());
    f()?;
    let wall = start.elapsed();
    Ok(Cost { wall, cpu: cpu.zip(cpu_time()).map(|(a, b)| b.saturating_sub(a)) })
}

/// CPU time of this process and of its children waited for: utime, stime, cutime and cstime
/// of `/proc/self/stat`, in clock ticks of 1/100 s (`USER_HZ` on every Linux port).
fn cpu_time() -> Option<Duration> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name (which may hold spaces) in parentheses; utime is 14th.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks: u64 = fields.get(11..15)?.iter().map(|f| f.parse::<u64>().ok()).sum::<Option<u64>>()?;
    Some(Duration::from_millis(ticks * 10))
}

fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}
