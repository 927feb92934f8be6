//! The `vkshade` command line: argument definitions and what each subcommand does.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};

use crate::error::{Error, InputError, Result};
use crate::frame::RenderOptions;
use crate::output::{self, OutputKind};
use crate::renderer::{Renderer, RendererDesc};
use crate::scene::{DEMO_TOML, Scene};
use crate::shading::Interpolation;
use crate::vulkan::adapter::{self, AdapterInfo};
use crate::vulkan::instance::{Instance, InstanceDesc};

/// Renders the classic local shading model (emissive, ambient, Lambert, Phong/Blinn-Phong)
/// on Vulkan, offscreen, to PNG or EXR.
#[derive(Debug, Parser)]
#[command(name = "vkshade", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene (.toml), a mesh (.obj or a built-in: sphere, plane, cube), or, with no
    /// input, the built-in demo scene.
    Render(RenderArgs),
    /// List the Vulkan devices (`*` marks the one picked by default).
    Devices(DevicesArgs),
    /// Print the built-in demo scene (a starting point for your own scene file).
    DemoScene,
    /// Time each stage of a render (setup, upload, frame, encode, whole command).
    Bench(crate::bench::BenchArgs),
}

/// The interpolation mode, as a flag.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    Faceted,
    Gouraud,
    Phong,
}

impl From<Mode> for Interpolation {
    fn from(m: Mode) -> Self {
        match m {
            Mode::Faceted => Interpolation::Faceted,
            Mode::Gouraud => Interpolation::Gouraud,
            Mode::Phong => Interpolation::Phong,
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Scene file (.toml) or mesh (.obj, or sphere / plane / cube); none: the demo scene.
    pub input: Option<String>,
    /// Output file: .png (8-bit) or .exr (linear, unclamped float).
    #[arg(short, long, default_value = "vkshade.png")]
    pub output: PathBuf,
    /// Interpolation mode (overrides the scene's).
    #[arg(long, value_enum)]
    pub mode: Option<Mode>,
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
}

/// Flags that choose and configure the Vulkan device.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct DeviceArgs {
    /// Vulkan device, by index or name substring (`vkshade devices`); default: a GPU if
    /// there is one, else lavapipe.
    #[arg(long)]
    pub device: Option<String>,
    /// Enable the Vulkan validation layer and print its messages; any message fails the run.
    #[arg(long)]
    pub validate: bool,
}

#[derive(Debug, clap::Args)]
pub struct DevicesArgs {
    #[command(flatten)]
    pub device: DeviceArgs,
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> std::result::Result<(u32, u32), String> {
    let (w, h) =
        s.split_once(['x', 'X']).ok_or_else(|| format!("`{s}` is not WIDTHxHEIGHT (e.g. 1920x1080)"))?;
    let parse = |v: &str, what: &str| match v.trim().parse::<u32>() {
        Ok(0) => Err(format!("{what} must be at least 1")),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("{what} `{v}` is not a whole number")),
    };
    Ok((parse(w, "width")?, parse(h, "height")?))
}

impl DeviceArgs {
    /// Renderer settings from these flags and the environment.
    pub fn renderer_desc(&self) -> RendererDesc {
        let mut desc = RendererDesc::from_env();
        desc.device = self.device.clone().or(desc.device);
        desc.validation |= self.validate;
        desc.echo_validation = desc.validation;
        desc
    }
}

/// Runs the command line; the error is printed by `main`.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => render(&args),
        Command::Devices(args) => devices(&args),
        Command::DemoScene => {
            print!("{DEMO_TOML}");
            Ok(())
        }
        Command::Bench(args) => crate::bench::run(&args),
    }
}

/// Loads what the `render` input names, with the flags' overrides applied.
pub fn load_input(input: Option<&str>, size: Option<(u32, u32)>) -> Result<Scene> {
    let Some(input) = input else { return Ok(Scene::demo_sized(size)) };
    let path = Path::new(input);
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("toml") => Scene::load_sized(path, size),
        _ if ext.as_deref() == Some("obj") || crate::mesh::builtin::builtin(input).is_some() => {
            if !path.exists() && ext.is_some() {
                return Err(InputError::new("cannot read: no such file").in_file(path).into());
            }
            let (w, h) = size.unwrap_or(crate::scene::parse::DEFAULT_SIZE);
            Scene::from_mesh(input, w, h)
        }
        _ => Err(InputError::new(format!(
            "{input}: not a scene (.toml), a mesh (.obj) or a built-in mesh (sphere, plane, cube)"
        ))
        .into()),
    }
}

fn render(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let kind = OutputKind::for_path(&args.output)?;
    let mut scene = load_input(args.input.as_deref(), args.size)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    if args.strict && !scene.warnings.is_empty() {
        return Err(InputError::new(format!("{} warning(s) with --strict", scene.warnings.len())).into());
    }
    if let Some(mode) = args.mode {
        scene.shading.interpolation = mode.into();
    }
    if let Some(samples) = &args.samples {
        scene.image.samples = samples.parse().expect("clap allows only 1 and 4");
    }
    let options = RenderOptions { format: kind.pixel_format(), read_depth: false };
    let desc = args.device.renderer_desc();
    let mut renderer = Renderer::new(&desc)?;
    renderer.check_image(&scene.image, options.format).map_err(|e| size_context(e, args))?;
    let frame = renderer.render(&scene, &options)?;
    output::save(&frame.color, &args.output)?;
    let name = renderer.adapter().name.clone();
    fail_on_validation(&renderer)?;
    eprintln!(
        "wrote {}: {}x{}, {:?}, {} sample(s), {} triangles, {name}, {:.2} s",
        args.output.display(),
        scene.image.width,
        scene.image.height,
        scene.shading.interpolation,
        scene.image.samples,
        scene.triangle_count(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Names where an unsupported size came from.
fn size_context(e: Error, args: &RenderArgs) -> Error {
    match (&e, args.size) {
        (Error::Unsupported(m), Some(_)) => InputError::new(m.clone()).key("--size").into(),
        _ => e,
    }
}

/// With validation on, any message from the layer is an error.
pub fn fail_on_validation(renderer: &Renderer) -> Result<()> {
    let Some(log) = renderer.validation_log() else { return Ok(()) };
    let n = log.messages().len();
    if n > 0 {
        return Err(Error::Unsupported(format!(
            "the validation layer reported {n} message(s) (printed above)"
        )));
    }
    Ok(())
}

fn devices(args: &DevicesArgs) -> Result<()> {
    let desc = args.device.renderer_desc();
    let instance = Instance::new(&InstanceDesc {
        validation: desc.validation,
        echo_validation: true,
        loader: desc.loader,
    })?;
    let adapters = AdapterInfo::enumerate(&instance)?;
    let chosen = adapter::select(&adapters, desc.device.as_deref()).ok().map(|a| a.index);
    for a in &adapters {
        let mark = if Some(a.index) == chosen { '*' } else { ' ' };
        println!("{mark} {a}");
    }
    Ok(())
}
