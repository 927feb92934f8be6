//! The `vkshade` command line: a client of the library. Argument definitions, and what each
//! subcommand does, one file per subcommand beside this one.

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand, ValueEnum};

mod bench;
pub mod errors;
mod explain;
mod progress;
mod render;
pub mod signals;

use errors::{AppError, ArgError, Difference};
use vkshade::error::{Error, InputError, Result};
use vkshade::frame::Passes;
use vkshade::frame::PassesError;
use vkshade::frame::RenderOptions;
use vkshade::output;
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::scene::DEMO_TOML;
use vkshade::shading::Interpolation;
use vkshade::vulkan::{self, AdapterInfo};
use vkshade::vulkan::{Instance, InstanceDesc};

/// `vkshade --version`: the version and the GLSL compiler the shaders were built with.
const LONG_VERSION: &str =
    concat!(env!("CARGO_PKG_VERSION"), "\nshaders compiled by ", env!("VKSHADE_SHADER_COMPILER"));

/// Renders the classic local shading model (emissive, ambient, Lambert, Phong/Blinn-Phong)
/// on Vulkan, offscreen, to PNG or EXR.
#[derive(Debug, Parser)]
#[command(name = "vkshade", version, long_version = LONG_VERSION, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene (.toml), a mesh (.obj, .ply, .stl or a built-in: sphere, plane, cube), or, with no
    /// input, the built-in demo scene.
    Render(Box<render::RenderArgs>),
    /// List the Vulkan devices (`*` marks the one picked by default).
    Devices(DevicesArgs),
    /// Print the built-in demo scene (a starting point for your own scene file).
    DemoScene,
    /// Compare two images (PNG): coverage and colour metrics, and a heat map; the exit status
    /// says whether they pass the gate.
    Compare(CompareArgs),
    /// Render a scene (or mesh) on the GPU and with the CPU reference, compare, and write
    /// expected / actual / diff images: the conformance suite applied to your own scene.
    Check(CheckArgs),
    /// Time each stage of a render (setup, upload, frame, encode, whole command).
    Bench(bench::BenchArgs),
    /// Explain the shading model in one labelled sheet: faceted, Gouraud and Phong columns;
    /// rows emissive, + ambient, + diffuse, + specular, then each term alone (--sweep: per value).
    Explain(explain::ExplainArgs),
}

/// `--mode`: an interpolation mode by its scene-file name.
pub fn mode_arg() -> impl clap::builder::TypedValueParser<Value = Interpolation> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(Interpolation::ALL.map(Interpolation::name))
        .map(|s| s.parse::<Interpolation>().expect("a possible value"))
}

#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The expected image (8-bit PNG; EXR and 16-bit PNGs are refused: the gates are in 8-bit
    /// LSBs).
    pub expected: PathBuf,
    /// The image to judge (8-bit PNG), same size.
    pub actual: PathBuf,
    /// Write a heat map of the differences here (PNG).
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// Which bounds to apply: a mode's gate, or exact.
    #[arg(long, value_enum, default_value = "phong")]
    pub gate: GateArg,
    /// The background colour, R,G,B,A in 0..255 (default: the expected image's top-left pixel);
    /// a pixel of another colour counts as covered.
    #[arg(long, value_parser = parse_rgba)]
    pub background: Option<[u8; 4]>,
}

/// The gate `vkshade compare` applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GateArg {
    Exact,
    Faceted,
    Gouraud,
    Phong,
}

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Scene file (.toml) or mesh (.obj, .ply, .stl, or sphere / plane / cube); none: the demo scene.
    pub input: Option<String>,
    /// Interpolation modes to check (repeatable; default: the scene's).
    #[arg(long, value_parser = mode_arg())]
    pub mode: Vec<Interpolation>,
    /// Where to write `<scene>-<mode>-expected.png`, `-actual.png` and `-diff.png`.
    #[arg(long, default_value = "vkshade-check")]
    pub out: PathBuf,
    /// Image size, WIDTHxHEIGHT (overrides the scene's).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Render passes to compare too (as `render --passes`: depth,normal,object_id,...|all).
    #[arg(long, value_name = "PASS,...", value_parser = parse_passes)]
    pub passes: Option<Passes>,
    #[command(flatten)]
    pub device: DeviceArgs,
}

/// `--passes`: a comma-separated list of pass names, or `all`.
pub fn parse_passes(s: &str) -> std::result::Result<Passes, PassesError> {
    Passes::parse_list(s)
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

/// Parses `R,G,B,A` (0..255 each).
pub fn parse_rgba(s: &str) -> std::result::Result<[u8; 4], ArgError> {
    let parts: Vec<&str> = s.split(',').collect();
    let values: Vec<u8> = parts.iter().filter_map(|p| p.trim().parse().ok()).collect();
    <[u8; 4]>::try_from(values).map_err(|_| ArgError::NotRgba { text: s.to_string() })
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> std::result::Result<(u32, u32), ArgError> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| ArgError::NotSize { text: s.to_string() })?;
    let parse = |v: &str, side: &'static str| match v.trim().parse::<u32>() {
        Ok(0) => Err(ArgError::ZeroSide { side }),
        Ok(n) => Ok(n),
        Err(_) => Err(ArgError::SideNotWhole { side, text: v.to_string() }),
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

/// Runs the command line; the error is printed by `main` ([`errors::line`]).
pub fn run(cli: Cli) -> errors::Result<()> {
    match cli.command {
        Command::Render(args) => Ok(render::run(&args)?),
        Command::Devices(args) => Ok(devices(&args)?),
        Command::DemoScene => {
            print!("{DEMO_TOML}");
            Ok(())
        }
        Command::Compare(args) => compare(&args),
        Command::Check(args) => check(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Explain(args) => Ok(explain::run(&args)?),
    }
}

/// With validation on, any message from the layer is an error.
pub fn fail_on_validation(renderer: &Renderer) -> Result<()> {
    let Some(log) = renderer.validation_log() else { return Ok(()) };
    let n = log.messages().len();
    if n > 0 {
        return Err(Error::ValidationMessages { messages: n });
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
    let chosen = vulkan::select_adapter(&adapters, desc.device.as_deref()).ok().map(|a| a.index);
    for a in &adapters {
        let mark = if Some(a.index) == chosen { '*' } else { ' ' };
        println!("{mark} {a}");
    }
    Ok(())
}

fn compare(args: &CompareArgs) -> errors::Result<()> {
    use vkshade::check::{self as cmp, Masks};
    use vkshade::frame::{Frame, Pixels};
    let load = |path: &Path| -> Result<image::RgbaImage> {
        let img = image::open(path)
            .map_err(|e| InputError::new(format!("cannot read image: {e}")).in_file(path))?;
        // The gates count 8-bit LSBs of the encoded colour; a float EXR (linear, unclamped) or
        // a 16-bit pass PNG would be squeezed into 8 bits without its encoding.
        use image::ColorType::{L8, La8, Rgb8, Rgba8};
        if !matches!(img.color(), L8 | La8 | Rgb8 | Rgba8) {
            let why = format!(
                "compare judges 8-bit images (PNG); this one is {:?}: compare float EXR or 16-bit \
                 passes with `vkshade check --passes` or numpy instead",
                img.color()
            );
            return Err(InputError::new(why).in_file(path).into());
        }
        Ok(img.to_rgba8())
    };
    let (expected, actual) = (load(&args.expected)?, load(&args.actual)?);
    if expected.dimensions() != actual.dimensions() {
        let (e, a) = (expected.dimensions(), actual.dimensions());
        let message = format!("is {}x{}, but the expected image is {}x{}", a.0, a.1, e.0, e.1);
        return Err(InputError::new(message).in_file(&args.actual).into());
    }
    let background = args.background.unwrap_or(expected.get_pixel(0, 0).0);
    let (w, h) = expected.dimensions();
    let coverage = vkshade::reference::Mask {
        width: w,
        height: h,
        bits: expected.pixels().map(|p| p.0 != background).collect(),
    };
    let (expected, actual) = (
        Frame { color: Pixels::Rgba8(expected), depth: None, passes: Vec::new() },
        Frame { color: Pixels::Rgba8(actual), depth: None, passes: Vec::new() },
    );
    // Without the scene there is no edge band: every coverage difference counts.
    let masks = Masks { expected_coverage: &coverage, actual_coverage: None, edge_band: None };
    let metrics = cmp::compare(&expected, &actual, &masks);
    println!("{metrics}");
    if let Some(diff) = &args.diff {
        output::save(&Pixels::Rgba8(cmp::heat_map(&expected, &actual, &masks)), diff)?;
    }
    let gate = match args.gate {
        // Exact is the faceted gate (0 LSB outside the band) plus bit-equality, checked below.
        GateArg::Exact | GateArg::Faceted => cmp::FACETED,
        GateArg::Gouraud => cmp::GOURAUD,
        GateArg::Phong => cmp::PHONG,
    };
    let exact = cmp::exact_diff(&expected, &actual);
    let verdict = match metrics.check(&gate) {
        Err(e) => Err(Difference::Gate(e)),
        Ok(()) if args.gate == GateArg::Exact && exact.pixels > 0 => {
            Err(Difference::NotExact { pixels: exact.pixels })
        }
        Ok(()) => Ok(()),
    };
    match verdict {
        Ok(()) => {
            println!("PASS ({:?} gate)", args.gate);
            Ok(())
        }
        Err(why) => Err(AppError::ImagesDiffer { gate: format!("{:?}", args.gate).to_lowercase(), why }),
    }
}

fn check(args: &CheckArgs) -> errors::Result<()> {
    use vkshade::check as conformance;
    let mut scene = vkshade::job::scene(args.input.as_deref(), args.size)?;
    for w in &scene.warnings {
        vkshade::terminal::warn(w);
    }
    let stem = args.input.as_deref().map_or("demo".to_string(), |i| {
        Path::new(i).file_stem().map_or(i.to_string(), |s| s.to_string_lossy().into_owned())
    });
    let modes: Vec<Interpolation> =
        if args.mode.is_empty() { vec![scene.shading.interpolation] } else { args.mode.clone() };
    let mut renderer = Renderer::new(&args.device.renderer_desc())?;
    let selection = conformance::select(renderer.adapter());
    println!("checking {stem} on {} against the CPU reference: {selection}", renderer.adapter().name);
    let mut failed = Vec::new();
    for mode in modes {
        scene.shading.interpolation = mode;
        renderer.check_image(&scene.image, vkshade::frame::PixelFormat::Rgba8)?;
        let options = RenderOptions { passes: args.passes.unwrap_or_default(), ..RenderOptions::default() };
        let result = conformance::check(&mut renderer, &scene, &options, &selection)?;
        let name = format!("{stem}-{}", format!("{mode:?}").to_lowercase());
        result.write_images(&args.out, &name)?;
        let verdict = if result.passed() {
            "PASS".to_string()
        } else {
            format!("FAIL: {}", result.failures.join("; "))
        };
        println!("{mode:?}: {verdict}\n  {result}");
        if !result.passed() {
            failed.push(format!("{mode:?}"));
        }
    }
    fail_on_validation(&renderer)?;
    println!("images in {}", args.out.display());
    if failed.is_empty() {
        Ok(())
    } else {
        Err(AppError::ConformanceFailed { modes: failed, out: args.out.clone() })
    }
}
