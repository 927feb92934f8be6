//! `vkshade bench`: times each stage of rendering a mesh, per interpolation mode, in one run
//! (so ratios between stages are meaningful on a noisy machine). Medians over `--runs`.
//!
//! Stages: setup (instance + device), pipeline creation with a cold and a warm pipeline
//! cache, mesh load (OBJ, PLY or STL parse + normals), upload, steady-state frame (render + readback) next
//! to an unlit pipeline drawing the same mesh and to the same frame with every pass (and the
//! time to make the pass images from its readback) and to the same scene in
//! `color_model = "spectral"` (its RGB upsampled: the same pipelines, other products), the CPU
//! reference rendering the same frame, PNG encode, and the whole `vkshade render` command as a
//! child process; the CPU cost of the spectral products and of the RGB upsampling fits; then a
//! batch of orbit views written as PNGs by one job and by one process per view ([`batch`]);
//! then every pass of a made-up frame written as EXR, `.npy` and PNG ([`files`]); then the
//! computed normals of meshes with one position of very high valence ([`normals`]).

mod batch;
mod files;
mod normals;
mod soak;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use super::errors::{self, BenchError};
use vkshade::error::{Error, Result};
use vkshade::frame::RenderOptions;
use vkshade::frame::{Pass, Passes};
use vkshade::output;
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::scene::Scene;
use vkshade::shading::{ColorModel, Interpolation};
use vkshade::vulkan::CacheLocation;
use vkshade::vulkan::Program;

/// The bench's mesh: the bunny docs/performance.md's numbers are measured on, where the repository
/// this binary was built from still has it, else a built-in mesh, so that the bench runs
/// anywhere.
fn default_mesh() -> String {
    let bunny = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes/stanford-bunny.obj");
    if bunny.is_file() { bunny.display().to_string() } else { "sphere".to_string() }
}

/// Arguments of `vkshade bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Mesh to render (.obj, .ply, .stl or a built-in name); default: the Stanford bunny of
    /// the repository vkshade was built from, or the built-in sphere where that is gone.
    #[arg(default_value_t = default_mesh())]
    pub mesh: String,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, value_parser = super::parse_size, default_value = "1920x1080")]
    pub size: (u32, u32),
    /// Repetitions of each timed stage (the median is reported).
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    /// Only these modes (default: all three).
    #[arg(long, value_parser = super::mode_arg())]
    pub mode: Vec<Interpolation>,
    /// Views in the batch section (an orbit written as PNGs by one job, and by one process per
    /// view); 0 skips it.
    #[arg(long, default_value_t = 50)]
    pub batch_views: usize,
    /// Instead of timing: the soak (resident set over `--soak-frames` frames in one renderer,
    /// then `--soak-lifetimes` renderers created, used and dropped, at `--size`); a non-zero
    /// exit when it grows by more than `--soak-max-growth` KiB after the warm-up.
    #[arg(long)]
    pub soak: bool,
    /// Frames of the soak.
    #[arg(long, default_value_t = 10_000, requires = "soak")]
    pub soak_frames: usize,
    /// Renderer lifetimes of the soak.
    #[arg(long, default_value_t = 1_000, requires = "soak")]
    pub soak_lifetimes: usize,
    /// Allowed growth of the resident set in each soak phase after its warm-up (a tenth of it),
    /// in KiB.
    #[arg(long, default_value_t = 2048, requires = "soak")]
    pub soak_max_growth: u64,
    #[command(flatten)]
    pub device: super::DeviceArgs,
}

/// Runs the benchmark with this executable as the `vkshade` for the whole-command timing.
pub fn run(args: &BenchArgs) -> errors::Result<()> {
    let exe = std::env::current_exe().map_err(|e| Error::io("current executable", e))?;
    run_with(args, &exe)
}

/// Runs the benchmark, timing `exe render ...` for the whole command.
pub fn run_with(args: &BenchArgs, exe: &Path) -> errors::Result<()> {
    let runs = args.runs.max(1);
    let desc = RendererDesc { pipeline_cache: CacheLocation::Off, ..args.device.renderer_desc() };
    if args.soak {
        let soak = soak::Soak {
            frames: args.soak_frames,
            lifetimes: args.soak_lifetimes,
            max_growth_kib: args.soak_max_growth,
        };
        return soak::run(&soak, &desc, &Scene::from_mesh(&args.mesh, args.size.0, args.size.1)?);
    }
    let scratch = std::env::temp_dir().join(format!("vkshade-bench-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).map_err(|e| Error::io(&scratch, e))?;
    let bench = Bench { args, exe, desc, scratch, runs };
    let (mut renderer, mut scene) = bench.setup_and_load()?;
    let modes: Vec<Interpolation> =
        if args.mode.is_empty() { Interpolation::ALL.to_vec() } else { args.mode.clone() };
    // A job renders in the scene's own mode: the batch compares with that mode's frame.
    let job_mode = scene.shading.interpolation;
    for mode in modes {
        scene.shading.interpolation = mode;
        bench.mode_times(&mut renderer, &scene)?.print(mode);
    }
    spectral_costs(&scene, runs);
    if args.batch_views > 0 {
        scene.shading.interpolation = job_mode;
        bench.batch(&mut renderer, &scene)?;
    }
    bench.files_and_normals()?;
    let _ = std::fs::remove_dir_all(&bench.scratch);
    Ok(())
}

/// What every stage of one benchmark run shares.
struct Bench<'a> {
    args: &'a BenchArgs,
    /// The `vkshade` the whole command and the batch's processes run.
    exe: &'a Path,
    /// The renderer's settings (no pipeline cache, unless a stage times one).
    desc: RendererDesc,
    /// Where the stages write their files; removed at the end.
    scratch: PathBuf,
    /// Repetitions of each timed stage, at least 1.
    runs: usize,
}

/// One mode's medians ([`Bench::mode_times`]).
struct ModeTimes {
    /// Pipeline creation with an empty pipeline cache, and with the one it filled.
    pipeline: (Duration, Duration),
    upload: Duration,
    /// Bytes on the device, and those of them the mesh's own memory drawn in place.
    uploaded_bytes: (u64, u64),
    frames: FrameTimes,
    pass_images: Duration,
    reference: Duration,
    encode: Duration,
    whole: Duration,
}

impl Bench<'_> {
    /// Times the setup and the mesh load, prints them under the header, and returns a renderer
    /// and the scene for the other stages.
    fn setup_and_load(&self) -> Result<(Renderer, Scene)> {
        let (runs, (w, h), mesh) = (self.runs, self.args.size, &self.args.mesh);
        let setup = median(runs, || Renderer::new(&self.desc).map(drop))?;
        let load = median(runs, || Scene::from_mesh(mesh, w, h).map(drop))?;
        let scene = Scene::from_mesh(mesh, w, h)?;
        let renderer = Renderer::new(&self.desc)?;
        println!(
            "vkshade bench: {mesh} ({} triangles) at {w}x{h}, {runs} runs per stage, median; device: {}",
            scene.triangle_count(),
            renderer.adapter().name
        );
        println!("setup (instance + device)        {}", ms(setup));
        // Throughput over the file's bytes (a built-in mesh has none).
        let bytes = std::fs::metadata(mesh).map_or(0, |m| m.len());
        let throughput = if bytes > 0 {
            format!("  ({:.1} MB, {:.0} MB/s)", bytes as f64 / 1e6, bytes as f64 / 1e6 / load.as_secs_f64())
        } else {
            String::new()
        };
        println!("mesh load (parse + normals)      {}{throughput}", ms(load));
        Ok((renderer, scene))
    }

    /// Every stage of `scene` in its mode.
    fn mode_times(&self, renderer: &mut Renderer, scene: &Scene) -> errors::Result<ModeTimes> {
        let (runs, options) = (self.runs, RenderOptions::default());
        let mode = scene.shading.interpolation;
        let mut spectral = scene.clone();
        spectral
            .set_color_model(ColorModel::Spectral)
            .map_err(|e| vkshade::InputError::new(e.to_string()))?;
        let upload = median(runs, || renderer.prepare(scene).map(drop))?;
        let gpu = renderer.prepare(scene)?;
        let pipeline =
            pipeline_times(&self.desc, scene, &options, &self.scratch.join(format!("{mode:?}")), runs)?;
        let frames = interleaved(runs, renderer, &gpu, scene, &spectral, &options)?;
        let pass_images =
            median_of((0..runs).map(|_| pass_images(renderer, &gpu, scene)).collect::<Result<_>>()?);
        let reference = median(runs, || {
            vkshade::reference::render(scene, &options);
            Ok::<(), Error>(())
        })?;
        let pixels = renderer.draw(&gpu, scene, &options)?.color;
        let png = self.scratch.join("frame.png");
        let encode = median(runs, || output::encode(pixels.view(), &png).map(drop))?;
        let whole = median(runs, || whole_command(self.exe, self.args, mode, &self.scratch))?;
        let uploaded_bytes = (gpu.bytes(), gpu.in_place_bytes());
        Ok(ModeTimes { pipeline, upload, uploaded_bytes, frames, pass_images, reference, encode, whole })
    }

    /// The batch section: the orbit by one job and by one process per view.
    fn batch(&self, renderer: &mut Renderer, scene: &Scene) -> errors::Result<()> {
        let batch = batch::Batch {
            exe: self.exe,
            mesh: &self.args.mesh,
            size: self.args.size,
            views: self.args.batch_views,
            desc: &self.desc,
            device: self.args.device.device.as_deref(),
            scratch: &self.scratch,
        };
        let gpu = renderer.prepare(scene)?;
        let times = batch.measure(self.runs, renderer, &gpu, scene)?;
        batch::print_table(&times, &batch, self.runs);
        Ok(())
    }

    /// The file writes of a made-up frame's passes, and the computed normals.
    fn files_and_normals(&self) -> Result<()> {
        let (w, h) = self.args.size;
        println!("file writes (synthetic passes, encode + atomic write):");
        for (what, time) in files::file_writes(w, h, self.runs, &self.scratch)? {
            println!("  {what:<38}{}", ms(time));
        }
        println!("computed normals (crease 60°, positions of very high valence; the grid is ordinary):");
        for (what, time) in normals::normals_times(self.runs)? {
            println!("  {what:<44}{}", ms(time));
        }
        Ok(())
    }
}

impl ModeTimes {
    /// The mode's lines of the table.
    fn print(&self, mode: Interpolation) {
        let (frames, frame) = (&self.frames, self.frames.color);
        let name = format!("{mode:?}").to_lowercase();
        println!("{name}:");
        println!("  pipeline, cold cache           {}", ms(self.pipeline.0));
        println!("  pipeline, warm cache           {}", ms(self.pipeline.1));
        let mb = |bytes: u64| bytes as f64 / 1e6;
        println!(
            "  upload                         {}  ({:.1} MB, {:.1} MB of it the mesh's own memory, drawn in place)",
            ms(self.upload),
            mb(self.uploaded_bytes.0),
            mb(self.uploaded_bytes.1)
        );
        match frames.unlit {
            Some(c) => println!(
                "  frame (render + readback)      {}   unlit pipeline {}   ratio {:.2}",
                ms(frame),
                ms(c),
                frame.as_secs_f64() / c.as_secs_f64()
            ),
            None => println!("  frame (render + readback)      {}", ms(frame)),
        }
        println!(
            "  frame, all passes              {}   ratio to colour only {:.2}",
            ms(frames.all_passes),
            frames.all_passes.as_secs_f64() / frame.as_secs_f64()
        );
        println!(
            "  frame, color_model = spectral  {}   ratio to RGB {:.3}",
            ms(frames.spectral),
            frames.spectral.as_secs_f64() / frame.as_secs_f64()
        );
        println!("  pass images from the readback  {}", ms(self.pass_images));
        println!(
            "  CPU reference frame            {}   ratio to the device's frame {:.2}",
            ms(self.reference),
            self.reference.as_secs_f64() / frame.as_secs_f64()
        );
        println!("  PNG encode                     {}", ms(self.encode));
        println!("  whole `vkshade render`         {}", ms(self.whole));
    }
}

/// Median steady-state frame times (submit, render, read back, wait: no copy out of the
/// readback memory), of each kind of frame a mode can draw.
struct FrameTimes {
    /// The scene's pipeline, colour only.
    color: Duration,
    /// The unlit pipeline (colour only) drawing the same mesh: the baseline of the smooth
    /// modes, none for faceted.
    unlit: Option<Duration>,
    /// The scene's pipeline with every pass.
    all_passes: Duration,
    /// The scene's pipeline, colour only, the scene spectral.
    spectral: Duration,
}

/// [`FrameTimes`], the kinds of frame drawn in turn so that a change in the machine's load
/// affects them all alike.
fn interleaved(
    runs: usize,
    renderer: &mut Renderer,
    gpu: &vkshade::renderer::GpuScene,
    scene: &Scene,
    spectral: &Scene,
    options: &RenderOptions,
) -> Result<FrameTimes> {
    let shaded = Program::Shaded(scene.shading.interpolation);
    let all = RenderOptions { passes: Passes::all(), ..*options };
    let mut kinds = vec![(shaded, *options, scene), (shaded, all, scene), (shaded, *options, spectral)];
    if scene.shading.interpolation != Interpolation::Faceted {
        kinds.push((Program::Unlit, *options, scene));
    }
    let mut draw = |(program, options, scene): (Program, RenderOptions, &Scene)| {
        renderer.submit_program(gpu, scene, &options, program)?.wait().map(drop)
    };
    let mut times = vec![Vec::with_capacity(runs); kinds.len()];
    for _ in 0..runs {
        for (&kind, times) in kinds.iter().zip(&mut times) {
            // The renderer reuses one frame slot, which remakes its target and readback
            // buffers when the attachments change: an untimed frame first refits it, so that
            // the timed one is steady-state.
            draw(kind)?;
            let start = Instant::now();
            draw(kind)?;
            times.push(start.elapsed());
        }
    }
    let mut medians = times.into_iter().map(median_of);
    let (color, all_passes) = (medians.next().expect("colour"), medians.next().expect("all passes"));
    let spectral = medians.next().expect("spectral");
    Ok(FrameTimes { color, unlit: medians.next(), all_passes, spectral })
}

/// The CPU side of spectral shading: the products of one material with one light (three
/// integrations over the 471 bins), against the RGB products, and one Jakob–Hanika fit of an
/// RGB colour (at load, once per value). Sixteen coloured lights and a coloured material, so
/// that no product is a constant's.
fn spectral_costs(scene: &Scene, runs: usize) {
    use vkshade::shading::Material;
    use vkshade::shading::{Environment, ZeroTest};
    use vkshade::shading::{Light, LightKind};
    const LIGHTS: usize = 16;
    let colour = |i: usize| glam::Vec3::new(0.2 + 0.05 * i as f32, 0.7 - 0.03 * i as f32, 0.4);
    let mut rgb = scene.clone();
    rgb.lights = (0..LIGHTS)
        .map(|i| Light::new(LightKind::Directional { direction: glam::Vec3::NEG_Z }, colour(i)))
        .collect();
    rgb.materials = vec![Material { diffuse: colour(3), specular: colour(7), ..Material::default_grey() }];
    let mut spectral = rgb.clone();
    spectral.set_color_model(ColorModel::Spectral).expect("valid colours");
    fn env(s: &Scene) -> Environment<'_> {
        Environment {
            ambient: s.ambient,
            ambient_spectrum: s.ambient_spectrum.as_deref(),
            lights: &s.lights,
            flags: s.shading.flags(),
            eye: s.camera.eye(),
            view_back: s.camera.backward(),
            pow_zero_test: ZeroTest::default(),
        }
    }
    let per_pair = |s: &Scene| {
        let (e, m) = (env(s), &s.materials[0]);
        let reps = 200;
        let time = median(runs, || {
            for _ in 0..reps {
                std::hint::black_box(e.products(std::hint::black_box(m)));
            }
            Ok::<(), Error>(())
        })
        .expect("timing cannot fail");
        time / (reps * LIGHTS as u32)
    };
    let (rgb_cost, spectral_cost) = (per_pair(&rgb), per_pair(&spectral));
    let colours: Vec<glam::Vec3> =
        (0..32).map(|i| colour(i % 12) * glam::Vec3::new(1.0, 1.0, 0.5 + i as f32 / 64.0)).collect();
    let fit = median(runs, || {
        for &c in &colours {
            std::hint::black_box(vkshade::spectral::Spectrum::reflectance_from_rgb(c).expect("a colour"));
        }
        Ok::<(), Error>(())
    })
    .expect("timing cannot fail")
        / colours.len() as u32;
    println!("spectral products (CPU, once per view):");
    println!(
        "  per material x light           {:8.2} us   RGB {:.3} us",
        spectral_cost.as_secs_f64() * 1e6,
        rgb_cost.as_secs_f64() * 1e6
    );
    println!(
        "  RGB upsampling, one fit        {:8.2} us   (once per value, at load)",
        fit.as_secs_f64() * 1e6
    );
}

/// Renders every pass and makes each pass's image from the readback
/// ([`vkshade::renderer::RenderedFrame::pass`]), timing only the making.
fn pass_images(
    renderer: &mut Renderer,
    gpu: &vkshade::renderer::GpuScene,
    scene: &Scene,
) -> Result<Duration> {
    let options = RenderOptions { passes: Passes::all(), ..RenderOptions::default() };
    let frame = renderer.submit(gpu, scene, &options)?.wait()?;
    let start = Instant::now();
    for pass in Passes::all().without(Pass::Color).iter() {
        std::hint::black_box(frame.pass(pass).expect("asked for"));
    }
    Ok(start.elapsed())
}

/// Median pipeline-creation time with an empty cache directory, then with the one it filled.
fn pipeline_times(
    desc: &RendererDesc,
    scene: &Scene,
    options: &RenderOptions,
    dir: &Path,
    runs: usize,
) -> Result<(Duration, Duration)> {
    let desc = RendererDesc { pipeline_cache: CacheLocation::Dir(dir.to_path_buf()), ..desc.clone() };
    let time_once = |clear: bool| -> Result<Duration> {
        if clear {
            let _ = std::fs::remove_dir_all(dir);
        }
        let mut renderer = Renderer::new(&desc)?;
        let start = Instant::now();
        renderer.warm(scene, options)?;
        Ok(start.elapsed())
    };
    let cold = median_of((0..runs).map(|_| time_once(true)).collect::<Result<_>>()?);
    time_once(false)?; // fill the cache
    let warm = median_of((0..runs).map(|_| time_once(false)).collect::<Result<_>>()?);
    Ok((cold, warm))
}

fn whole_command(exe: &Path, args: &BenchArgs, mode: Interpolation, scratch: &Path) -> errors::Result<()> {
    let out: PathBuf = scratch.join("whole.png");
    let mut cmd = render_command(exe, &args.mesh, args.size, args.device.device.as_deref());
    cmd.arg("-o").arg(&out).arg("--mode").arg(mode.name());
    let status = cmd.stderr(std::process::Stdio::null()).status().map_err(|e| Error::io(exe, e))?;
    if !status.success() {
        return Err(BenchError::RenderFailed { exe: exe.to_path_buf(), args: String::new() }.into());
    }
    Ok(())
}

/// `exe render MESH --size WxH [--device D]`, with no batch system's shard variables (they
/// would split the job being timed).
fn render_command(exe: &Path, mesh: &str, (w, h): (u32, u32), device: Option<&str>) -> Command {
    let mut cmd = Command::new(exe);
    cmd.arg("render").arg(mesh).arg("--size").arg(format!("{w}x{h}"));
    cmd.env_remove("SLURM_ARRAY_TASK_ID").env_remove("JOB_COMPLETION_INDEX");
    if let Some(d) = device {
        cmd.arg("--device").arg(d);
    }
    cmd
}

fn median<E>(
    runs: usize,
    mut f: impl FnMut() -> std::result::Result<(), E>,
) -> std::result::Result<Duration, E> {
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        f()?;
        times.push(start.elapsed());
    }
    Ok(median_of(times))
}

fn median_of<T: PartialOrd + Copy>(mut values: Vec<T>) -> T {
    values.sort_by(|a, b| a.partial_cmp(b).expect("no NaN"));
    values[values.len() / 2]
}

fn ms(d: Duration) -> String {
    format!("{:8.2} ms", d.as_secs_f64() * 1e3)
}
