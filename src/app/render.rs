//! `vkshade render`: one image, or a job of many (views × sweeps), from a scene file, a mesh or
//! the demo, with the scene's `[views]`, `[[sweep]]` and `[output]` or the flags below.

use std::path::PathBuf;
use std::time::Instant;

use vkshade::camera::{CameraSpec, Intrinsics, ProjectionKind, Up, UpAxis, View};
use vkshade::error::{Error, InputError, Result};
use vkshade::frame::Passes;
use vkshade::job::{self, CallerNames, Event, Job, JobError, JobSource, Note, RunOptions, Shard, ViewsSpec};
use vkshade::renderer::Renderer;
use vkshade::shading::Interpolation;

use super::progress::Progress;
use super::{DeviceArgs, fail_on_validation, mode_arg, parse_size};

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Scene file (.toml) or mesh (.obj, .ply, .stl, or sphere / plane / cube); none: the demo scene.
    pub input: Option<String>,
    /// Output file, .png (8-bit), .exr (linear, unclamped float; several passes as layers) or
    /// .npy (one pass); for many frames a template: {view:03}, {frame}, {mesh}, {name}, {pass}
    /// and the last key of each swept path, e.g. 'out/{view:03}-{shininess}.png'. Default: the
    /// scene's [output] path, else vkshade.png.
    #[arg(short, long)]
    pub output: Option<String>,
    /// Passes to write, comma-separated: color, depth, distance, normal, position, object_id,
    /// material_id, mask, emissive, ambient, diffuse, specular. Several go to one .exr, or to
    /// one file each with {pass} in the output path. Default: the scene's [output] passes, else
    /// color.
    #[arg(long, value_name = "PASS,...", value_parser = super::parse_passes)]
    pub passes: Option<Passes>,
    /// Also write a false-colour PNG of each ID pass (a stable palette), to look at.
    #[arg(long)]
    pub id_preview: bool,
    /// Interpolation mode (overrides the scene's).
    #[arg(long, value_parser = mode_arg())]
    pub mode: Option<Interpolation>,
    /// Image size, WIDTHxHEIGHT (overrides the scene's).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Samples per pixel (overrides the scene's).
    #[arg(long, value_parser = ["1", "4"])]
    pub samples: Option<String>,
    #[command(flatten)]
    pub device: DeviceArgs,
    /// Treat warnings (unresolved materials, missing MTL files) as errors.
    #[arg(long)]
    pub strict: bool,
    /// Render with the CPU reference instead of Vulkan (one image).
    #[arg(long)]
    pub cpu: bool,
    #[command(flatten)]
    pub camera: CameraArgs,
    #[command(flatten)]
    pub views: ViewArgs,
    /// Sweep a scene value: KEY=V1,V2,... (KEY as in the scene file: materials.NAME.shininess,
    /// lights[0].intensity, shading.interpolation, ...). Repeatable; the values multiply.
    #[arg(long = "sweep", value_name = "KEY=V1,V2,...")]
    pub sweeps: Vec<String>,
    /// Write one JSON line per finished frame here (a shard's gets .shard-I-of-N in its name).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    /// Write the frames' cameras here in nerfstudio's transforms.json format.
    #[arg(long)]
    pub transforms: Option<PathBuf>,
    /// Write a contact sheet here: one labelled panel per frame.
    #[arg(long)]
    pub sheet: Option<PathBuf>,
    /// Write an animated PNG of the frames here.
    #[arg(long)]
    pub animation: Option<PathBuf>,
    /// Let the scene file's [output] paths write outside its folder and the working
    /// directory (by default they must stay inside: a scene file may be someone else's).
    #[arg(long)]
    pub output_anywhere: bool,
    #[command(flatten)]
    pub run: RunArgs,
    /// Print each view's camera as a [camera] block (with its K and [R|t]) to stdout.
    #[arg(long)]
    pub print_camera: bool,
}

/// The camera, over the scene's [camera]: the keys of that table as flags.
#[derive(Debug, Default, clap::Args)]
pub struct CameraArgs {
    /// Look-at: the eye, X,Y,Z (world units).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<[f32; 3]>,
    /// Look-at: the point looked at, X,Y,Z (default: the bounding sphere's centre).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<[f32; 3]>,
    /// A named view: front, back, left, right, top, bottom, iso.
    #[arg(long, value_parser = clap::value_parser!(View))]
    pub view: Option<View>,
    /// The world's up axis: +y (default), +z (STL and CAD files), -y, -z, +x, -x; or, for
    /// look-at, an up vector X,Y,Z.
    #[arg(long, value_parser = parse_up, allow_hyphen_values = true)]
    pub up: Option<Up>,
    /// Orbit: degrees around the up axis from the front view (with --orbit: of the first view).
    #[arg(long, allow_hyphen_values = true)]
    pub azimuth: Option<f32>,
    /// Orbit: degrees above the equator, -90..90.
    #[arg(long, allow_hyphen_values = true)]
    pub elevation: Option<f32>,
    /// A factor of the framing distance (default 1).
    #[arg(long)]
    pub distance: Option<f32>,
    /// OpenCV extrinsics [R|t], world to camera: 12 numbers, row by row (r11,r12,r13,t1,...).
    #[arg(long, value_name = "R11,...,T3", value_parser = parse_world_to_camera, allow_hyphen_values = true)]
    pub world_to_camera: Option<[[f32; 4]; 3]>,
    /// Perspective: the vertical field of view, degrees (default 30).
    #[arg(long)]
    pub fov_y: Option<f32>,
    /// Orthographic projection (its height fitted to the scene unless --ortho-height).
    #[arg(long)]
    pub ortho: bool,
    /// Orthographic: the visible height in world units.
    #[arg(long)]
    pub ortho_height: Option<f32>,
    /// OpenCV intrinsics in pixels: FX,FY,CX,CY ((0, 0) is the centre of the top-left pixel).
    #[arg(long, value_name = "FX,FY,CX,CY", value_parser = parse_intrinsics)]
    pub intrinsics: Option<Intrinsics>,
    /// The near and far planes' distances (default: the bounding sphere's, seen from the eye).
    #[arg(long)]
    pub near: Option<f32>,
    #[arg(long)]
    pub far: Option<f32>,
}

impl CameraArgs {
    /// The camera keys these flags give (placement by orbit aside, which `source` sets).
    fn spec(&self) -> CameraSpec {
        let ortho = self.ortho || self.ortho_height.is_some();
        CameraSpec {
            eye: self.eye,
            target: self.target,
            view: self.view,
            up: self.up,
            distance: self.distance,
            world_to_camera: self.world_to_camera,
            fov_y: self.fov_y,
            projection: ortho.then_some(ProjectionKind::Orthographic),
            height: self.ortho_height,
            intrinsics: self.intrinsics,
            near: self.near,
            far: self.far,
            ..CameraSpec::default()
        }
    }
}

/// `n` comma-separated numbers.
fn numbers<const N: usize>(s: &str, what: &str) -> std::result::Result<[f32; N], String> {
    let values: Vec<f32> = s
        .split(',')
        .map(|v| v.trim().parse::<f32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("`{s}` is not {what}"))?;
    <[f32; N]>::try_from(values).map_err(|_| format!("`{s}` is not {what}"))
}

fn parse_vec3(s: &str) -> std::result::Result<[f32; 3], String> {
    numbers(s, "X,Y,Z (three numbers)")
}

fn parse_up(s: &str) -> std::result::Result<Up, String> {
    match s.parse::<UpAxis>() {
        Ok(axis) => Ok(Up::Axis(axis)),
        Err(_) if s.contains(',') => parse_vec3(s).map(Up::Vector),
        Err(e) => Err(e.to_string()),
    }
}

fn parse_intrinsics(s: &str) -> std::result::Result<Intrinsics, String> {
    let [fx, fy, cx, cy] = numbers(s, "FX,FY,CX,CY (four numbers, pixels)")?;
    Ok(Intrinsics { fx, fy, cx, cy })
}

fn parse_world_to_camera(s: &str) -> std::result::Result<[[f32; 4]; 3], String> {
    let m: [f32; 12] = numbers(s, "12 numbers, [R|t] row by row")?;
    Ok([[m[0], m[1], m[2], m[3]], [m[4], m[5], m[6], m[7]], [m[8], m[9], m[10], m[11]]])
}

/// Many cameras, one frame each (replacing the scene's [views]).
#[derive(Debug, Default, clap::Args)]
pub struct ViewArgs {
    /// N views evenly around the framing (a turntable), at --elevation and --distance.
    #[arg(long, value_name = "N")]
    pub orbit: Option<usize>,
    /// Named views, comma-separated: front,iso,top.
    #[arg(long, value_delimiter = ',')]
    pub views: Vec<String>,
    /// The cameras of a nerfstudio / instant-ngp transforms.json.
    #[arg(long)]
    pub views_file: Option<PathBuf>,
}

/// How a job runs.
#[derive(Debug, Default, clap::Args)]
pub struct RunArgs {
    /// Render only frames k with k mod N == I (default: from a Slurm job array or a Kubernetes
    /// Indexed Job with VKSHADE_SHARDS, else all).
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Skip frames the manifest records complete and whose files exist.
    #[arg(long)]
    pub resume: bool,
    /// Go on after a frame fails (the exit status still says it failed).
    #[arg(long)]
    pub keep_going: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
    /// Frames on the GPU at once.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=16))]
    pub frames_in_flight: u32,
    /// Threads encoding files (default: one per core, at most 8).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub encoders: Option<u32>,
}

/// Runs `vkshade render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let (loaded, renderer) = load_beside_renderer(args);
    let mut job = loaded?;
    check_warnings(&mut job, args)?;
    if args.print_camera {
        if let Some(key) = writes_to_stdout(&job) {
            let message =
                format!("--print-camera prints to standard output, where {key} writes: use one of them");
            return Err(InputError::new(message).key("--print-camera").into());
        }
        print_cameras(&job);
    }
    if args.cpu {
        for (flag, given) in
            [("--device", args.device.device.is_some()), ("--validate", args.device.validate)]
        {
            if given {
                eprintln!("note: {flag} does not apply to --cpu: the CPU reference renders without Vulkan");
            }
        }
        return render_cpu(&job, start);
    }
    let mut renderer = renderer.expect("made unless --cpu")?;
    render_gpu(&job, &mut renderer, args, start)
}

/// The job the flags describe, loaded while the instance and device are made on another
/// thread (most of a single image's time goes to these two; neither needs the other), and the
/// renderer (`None` with `--cpu`). A bad scene is still the error reported, whatever the
/// device does.
fn load_beside_renderer(args: &RenderArgs) -> (Result<Job>, Option<Result<Renderer>>) {
    let source = source(args);
    let renderer = (!args.cpu).then(|| {
        vkshade::vulkan::keep_drivers_loaded();
        let desc = args.device.renderer_desc();
        let stand_in = source.as_ref().ok().and_then(|source| stand_in(args, source));
        std::thread::spawn(move || -> Result<Renderer> {
            let mut renderer = Renderer::new(&desc)?;
            if let Some(source) = stand_in {
                warm_up(&mut renderer, &source);
            }
            Ok(renderer)
        })
    });
    let loaded = source.and_then(|source| job::load(&source).map_err(|e| camera_flag(e, &source)));
    // Joined before anything returns: a process must not exit with a thread inside the driver.
    let renderer = renderer.map(|r| r.join().expect("making a renderer does not panic"));
    (loaded, renderer)
}

/// Prints the scene's warnings (and, for one image, that nothing is in view); with
/// `--strict`, any is the command's error.
fn check_warnings(job: &mut Job, args: &RenderArgs) -> Result<()> {
    for w in &job.scene.warnings {
        vkshade::terminal::warn(w);
    }
    if !job::is_batch(job) {
        if let Some(why) = vkshade::scene::nothing_in_view(&job.scene) {
            let w = format!("the image will be all background: {}", why.describe());
            vkshade::terminal::warn(&w);
            job.scene.warnings.push(w);
        }
    }
    if args.strict && !job.scene.warnings.is_empty() {
        return Err(InputError::new(format!("{} warning(s) with --strict", job.scene.warnings.len())).into());
    }
    Ok(())
}

/// Renders the job on the device, with progress, and says what it wrote.
fn render_gpu(job: &Job, renderer: &mut Renderer, args: &RenderArgs, start: Instant) -> Result<()> {
    let batch = job::is_batch(job);
    if !batch {
        renderer
            .check_image(&job.scene.image, job.pixel_format())
            .map_err(|e| flag_context(job.size_context(e), args))?;
    }
    let options = run_options(args)?;
    let mut progress = Progress::new(args.run.quiet || !batch);
    // A frame's failure in the user's words (with the flags that change it): printed as it
    // happens in a batch; one image's is the command's error, printed once by main.
    let mut image_failure = None;
    let summary = job::run(renderer, job, &options, &mut |event| {
        if let Event::Failed { frame, error } = &event {
            let text = super::errors::library_line(error, super::errors::Flags::RENDER);
            if batch {
                eprintln!("error: frame {frame}: {}", vkshade::terminal::line(&text));
            } else {
                image_failure.get_or_insert(text);
            }
        }
        if let Event::Note(note) = &event {
            eprintln!("note: {}", vkshade::terminal::line(&note_text(note)));
        }
        progress.event(&event);
    })
    .map_err(|e| flag_context(e, args))?;
    progress.finish();
    fail_on_validation(renderer)?;
    let device = renderer.adapter().name.clone();
    let failed = !summary.failed.is_empty();
    let cancelled = summary.cancelled;
    if let (false, Some((_, why))) = (batch, summary.failed.first()) {
        // One image: its error is the command's, without "frame 0".
        let why = image_failure.unwrap_or_else(|| why.clone());
        return Err(JobError::ImageFailed { why }.into());
    }
    let summary = summary.into_result();
    if cancelled && !failed {
        eprintln!("vkshade: cancelled; the frames in flight were finished (--resume goes on)");
        std::process::exit(130);
    }
    let summary = summary?;
    let seconds = start.elapsed().as_secs_f64();
    if batch {
        eprintln!(
            "wrote {} frame(s){} in {seconds:.2} s ({:.1} images/s), {device}",
            summary.written,
            if summary.skipped > 0 { format!(", skipped {} done", summary.skipped) } else { String::new() },
            summary.written as f64 / seconds.max(1e-9),
        );
    } else if let Some(path) = job.path_for(&job.frame(0)) {
        // The frame's own scene: a views file's one view may have a size of its own.
        let scene = job.scene_for(&job.frame(0), &mut Default::default())?;
        eprintln!("{}", vkshade::terminal::line(&wrote_line(&path, &scene, &device, seconds)));
    }
    Ok(())
}

/// `wrote out.png: 16x16, Phong, 1 sample(s), 12 triangles, DEVICE, 0.15 s`, for one image.
fn wrote_line(path: &str, scene: &vkshade::scene::Scene, device: &str, seconds: f64) -> String {
    let path = if path == vkshade::output::STDOUT { "standard output" } else { path };
    format!(
        "wrote {path}: {}x{}, {:?}, {} sample(s), {} triangles, {device}, {seconds:.2} s",
        scene.image.width,
        scene.image.height,
        scene.shading.interpolation,
        scene.image.samples,
        scene.triangle_count(),
    )
}

/// Which output of `job`, if any, goes to standard output (`-`, `/dev/stdout`).
fn writes_to_stdout(job: &Job) -> Option<&'static str> {
    let stdout = |p: &str| p == vkshade::output::STDOUT || p == "/dev/stdout";
    let o = &job.outputs;
    let frames =
        o.path.as_ref().is_some_and(|_| job.files_for(&job.frame(0)).iter().any(|f| stdout(&f.path)));
    let singles = [
        (&o.manifest, "--manifest"),
        (&o.transforms, "--transforms"),
        (&o.sheet, "--sheet"),
        (&o.animation, "--animation"),
    ];
    let single = singles.into_iter().find(|(p, _)| p.as_ref().is_some_and(|p| stdout(&p.to_string_lossy())));
    if frames { Some("--output") } else { single.map(|(_, key)| key) }
}

/// For a job of a mesh file: the same job with the built-in cube as its mesh, which the
/// renderer draws while the mesh loads ([`warm_up`]). `None` for scene files (their meshes and
/// lights are known only once parsed).
fn stand_in(args: &RenderArgs, source: &JobSource) -> Option<JobSource> {
    let input = std::path::Path::new(args.input.as_deref()?);
    if !vkshade::mesh::is_mesh_file(input) || !input.is_file() {
        return None;
    }
    Some(JobSource { input: Some("cube".into()), ..source.clone() })
}

/// Makes the pipelines of one image of `source` and runs them once on a small target ([`Renderer::warm_up`]): lavapipe compiles its shaders at
/// a pipeline's first draw, which thus happens while the real mesh loads, on the other core.
/// Anything that goes wrong is left for the real frame to meet (and report).
fn warm_up(renderer: &mut Renderer, source: &JobSource) {
    let Ok(job) = job::load(source) else { return };
    if job::is_batch(&job) {
        return; // a job of many frames pays its first frame's compile once
    }
    if let Ok(scene) = job.scene_for(&job.frame(0), &mut Default::default()) {
        let _ = renderer.warm_up(&scene, &job.render_options());
    }
}

/// The job the flags describe over the input.
fn source(args: &RenderArgs) -> Result<JobSource> {
    let c = &args.camera;
    let v = &args.views;
    let mut camera = c.spec();
    let views = if let Some(count) = v.orbit {
        if c.view.is_some() {
            return Err(InputError::new("--view places one camera; --orbit places many: give one of them")
                .key("--view")
                .into());
        }
        let orbit = job::OrbitSpec { count, elevation: c.elevation, start: c.azimuth, distance: c.distance };
        camera.distance = None;
        Some(ViewsSpec { orbit: Some(orbit), ..Default::default() })
    } else {
        camera.azimuth = c.azimuth;
        camera.elevation = c.elevation;
        match (&v.views[..], &v.views_file) {
            ([], None) => None,
            ([], Some(file)) => Some(ViewsSpec { file: Some(file.clone()), ..Default::default() }),
            (names, None) => Some(ViewsSpec { named: Some(names.to_vec()), ..Default::default() }),
            (_, Some(_)) => {
                let message = "--views and --views-file both give the views: use one";
                return Err(InputError::new(message).key("--views").into());
            }
        }
    };
    let camera = (camera != CameraSpec::default()).then_some(camera);
    let sweeps = args
        .sweeps
        .iter()
        .map(|s| job::parse_sweep_arg(s).map_err(|m| InputError::new(m.to_string()).key("--sweep").into()))
        .collect::<Result<Vec<_>>>()?;
    Ok(JobSource {
        input: args.input.clone(),
        size: args.size,
        mode: args.mode,
        samples: args.samples.as_deref().map(|s| s.parse().expect("clap allows only 1 and 4")),
        camera,
        views,
        sweeps,
        path: args.output.clone(),
        manifest: args.manifest.clone(),
        transforms: args.transforms.clone(),
        sheet: args.sheet.clone(),
        animation: args.animation.clone(),
        passes: args.passes,
        id_preview: args.id_preview,
        default_path: Some("vkshade.png".into()),
        output_anywhere: args.output_anywhere,
        names: FLAG_NAMES,
    })
}

/// The run's options: the shard from `--shard`, else from the batch system.
fn run_options(args: &RenderArgs) -> Result<RunOptions> {
    let shard = match args.run.shard {
        Some(s) => s,
        None => {
            match Shard::from_env(|k| std::env::var(k).ok()).map_err(|e| InputError::new(e.to_string()))? {
                Some((shard, from)) => {
                    if !args.run.quiet {
                        eprintln!("vkshade: shard {shard} from the {from}");
                    }
                    shard
                }
                None => Shard::ALL,
            }
        }
    };
    // The first SIGINT or SIGTERM stops the job between frames; a second ends it at once.
    let cancel = super::signals::cancel();
    let mut options = RunOptions {
        shard,
        resume: args.run.resume,
        keep_going: args.run.keep_going,
        frames_in_flight: args.run.frames_in_flight as usize,
        cancel: Some(cancel),
        ..RunOptions::default()
    };
    if let Some(n) = args.run.encoders {
        options.encoders = n as usize;
    }
    Ok(options)
}

/// `--print-camera`: each view's camera as a `[camera]` block a scene file takes, after its
/// K and [R|t] as comments.
fn print_cameras(job: &Job) {
    for (i, view) in job.views.iter().enumerate() {
        let (w, h) = view.size.unwrap_or((job.scene.image.width, job.scene.image.height));
        if job.views.len() > 1 {
            println!("# view {i}: {}", view.name);
        }
        for line in view.camera.opencv_text(w, h).lines() {
            println!("# {line}");
        }
        print!("{}", view.camera.to_toml());
        println!();
    }
}

/// `--cpu`: the CPU reference renders the one frame.
fn render_cpu(job: &Job, start: Instant) -> Result<()> {
    if job::is_batch(job) {
        return Err(InputError::new("--cpu renders one image: drop the views, sweeps and job outputs")
            .key("--cpu")
            .into());
    }
    job.check()?;
    job::make_output_dirs(job, &[0])?;
    let frame = job.frame(0);
    let scene = job.scene_for(&frame, &mut Default::default())?;
    check_host_memory(&scene, job.render_options().passes.len())?;
    let rendered = vkshade::reference::render(&scene, &job.render_options());
    let path = job.path_for(&frame).expect("render always has an output path");
    let files = job.files_for(&frame);
    job::write_files(&files, rendered.color.view(), &|p| rendered.pass(p).cloned(), scene.image.color)?;
    let seconds = start.elapsed().as_secs_f64();
    eprintln!("{}", vkshade::terminal::line(&wrote_line(&path, &scene, "the CPU reference", seconds)));
    Ok(())
}

/// Refuses a `--cpu` render that would need more memory than the machine has available, as
/// the device path refuses one above its memory, instead of an allocation abort (or the
/// kernel's OOM killer) halfway.
fn check_host_memory(scene: &vkshade::scene::Scene, passes: usize) -> Result<()> {
    let (w, h) = (scene.image.width, scene.image.height);
    if u64::from(w) * u64::from(h) * u64::from(scene.image.samples) > u64::from(u32::MAX) {
        // The reference numbers its samples with 32 bits (as a device numbers its texels).
        return Err(InputError::new(format!(
            "a {w}x{h} image with {} sample(s) has more than 2^32 samples, the most the CPU reference renders",
            scene.image.samples
        ))
        .key("--cpu")
        .into());
    }
    let Some(available) = available_memory() else { return Ok(()) };
    let needed = vkshade::reference::working_memory(scene, passes);
    // Headroom for what the estimate leaves out (meshes, encoders, the process itself).
    if needed > available / 10 * 8 {
        return Err(InputError::new(format!(
            "the CPU reference would need about {} MiB for a {}x{} image with {} sample(s) of {} triangles, \
             and {} MiB are available: a smaller --size or --samples 1, or render on the GPU (without --cpu)",
            needed >> 20,
            scene.image.width,
            scene.image.height,
            scene.image.samples,
            scene.triangle_count(),
            available >> 20
        ))
        .key("--cpu")
        .into());
    }
    Ok(())
}

/// `MemAvailable` of /proc/meminfo, in bytes (Linux; elsewhere no check).
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// How the job's messages name what the flags give over the scene file.
const FLAG_NAMES: CallerNames = CallerNames {
    views: "--orbit/--views/--views-file",
    views_file: "--views-file",
    sweep: "--sweep",
    path: "--output",
    manifest: "--manifest",
    transforms: "--transforms",
    sheet: "--sheet",
    animation: "--animation",
    write_anywhere: "give the path on the command line, or --output-anywhere",
};

/// A library error named by the flag that caused it: a size the device refuses by `--size`,
/// a resume without a manifest by `--resume`.
fn flag_context(e: Error, args: &RenderArgs) -> Error {
    match (&e, args.size) {
        (Error::ImageTooLarge { .. }, Some(_)) => InputError::new(e.to_string()).key("--size").into(),
        (Error::Job(JobError::ResumeWithoutManifest), _) => {
            InputError::new("--resume needs a manifest: set [output] manifest or --manifest").into()
        }
        _ => e,
    }
}

/// An error in a camera key the flags gave (no file, a `camera.KEY` key) named by its flag.
fn camera_flag(e: Error, source: &JobSource) -> Error {
    match e {
        Error::Input(mut e) if e.file.is_none() && source.camera.is_some() => {
            if let Some(key) = e.key.as_deref().and_then(|k| k.strip_prefix("camera.")) {
                let key = key.split('.').next().unwrap_or(key);
                e.key = Some(match key {
                    "height" => "--ortho-height".to_string(),
                    "projection" => "--ortho".to_string(),
                    key => format!("--{}", key.replace('_', "-")),
                });
            }
            Error::Input(e)
        }
        e => e,
    }
}

/// A run's note in the binary's words: how to resume names `--resume`.
fn note_text(note: &Note) -> String {
    match note {
        Note::ShardedRunSkipsCollectors => "the contact sheet and the animation need every frame: a sharded run \
                                            skips them (run the whole job with --resume afterwards to make them \
                                            from the shards' files)"
            .to_string(),
        note => note.to_string(),
    }
}
