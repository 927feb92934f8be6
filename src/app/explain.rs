//! `vkshade explain`: the lecture's build-up of the shading model as one labelled sheet
//! ([`vkshade::figures::explain`]): faceted, Gouraud and Phong columns, a row per iteration and per
//! term alone, optionally a column group per value of one swept key. `--metamers`: the
//! spectral demo instead ([`vkshade::figures::metamers`]), two metameric paints under D65, A and F11,
//! spectral and RGB.

use std::path::PathBuf;
use std::time::Instant;

use vkshade::error::{InputError, Result};
use vkshade::figures::explain::{self, Sweep};
use vkshade::frame::{Pixels, RenderOptions};
use vkshade::renderer::Renderer;

use super::{DeviceArgs, fail_on_validation, parse_size};

#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// Scene file (.toml) or mesh (.obj, .ply, .stl, or sphere / plane / cube); none: the demo scene
    /// (with --metamers: examples/metamers.toml, built in).
    pub input: Option<String>,
    /// The sheet to write (.png); default explain.png, with --metamers metamers.png.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Size of each panel, WIDTHxHEIGHT (the scene is rendered at this size); default 256x256,
    /// with --metamers the scene's own.
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Sweep one scene value, KEY=V1,V2,... (KEY as in the scene file: materials.NAME.shininess,
    /// materials.NAME.specular, lights[0].intensity, ...): the mode columns repeat per value.
    #[arg(long, value_name = "KEY=V1,V2,...")]
    pub sweep: Option<String>,
    /// Instead of the terms: why spectral shading matters. Two paints that match under daylight
    /// (a spectral scene's first two objects), rendered under D65, illuminant A and F11
    /// (columns), in color_model = "spectral" and "rgb" (rows), each panel labelled with the
    /// two paints' colour difference (CIEDE2000).
    #[arg(long, conflicts_with = "sweep")]
    pub metamers: bool,
    /// Render with the CPU reference instead of Vulkan.
    #[arg(long)]
    pub cpu: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
}

/// The panel size of the terms sheet when `--size` is not given.
const PANEL: (u32, u32) = (256, 256);

/// `vkshade explain --metamers`: the sheet of [`vkshade::figures::metamers`].
fn metamers(args: &ExplainArgs, output: &std::path::Path, start: Instant) -> Result<()> {
    let scene = match &args.input {
        Some(_) => vkshade::job::scene(args.input.as_deref(), args.size)?,
        None => vkshade::figures::metamers::scene(args.size),
    };
    for w in &scene.warnings {
        vkshade::terminal::warn(w);
    }
    let (sheet, device) = if args.cpu {
        let cpu = |s: &_, o: &RenderOptions| Ok(vkshade::reference::render(s, o));
        (vkshade::figures::metamers::sheet(cpu, &scene)?, "the CPU reference".to_string())
    } else {
        let mut renderer = Renderer::new(&args.device.renderer_desc())?;
        renderer.check_image(&scene.image, vkshade::frame::PixelFormat::Rgba8)?;
        let sheet = vkshade::figures::metamers::sheet(|s: &_, o: &_| renderer.render(s, o), &scene)?;
        fail_on_validation(&renderer)?;
        (sheet, renderer.adapter().name.clone())
    };
    let (w, h) = sheet.dimensions();
    vkshade::output::save(&Pixels::Rgba8(sheet), output)?;
    eprintln!(
        "wrote {}: {w}x{h}, {} illuminants × {} colour models of {}x{} panels, {device}, {:.2} s",
        vkshade::terminal::line(&output.display().to_string()),
        vkshade::figures::metamers::ILLUMINANTS.len(),
        vkshade::figures::metamers::MODELS.len(),
        scene.image.width,
        scene.image.height,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Runs `vkshade explain`.
pub fn run(args: &ExplainArgs) -> Result<()> {
    let start = Instant::now();
    let default = if args.metamers { "metamers.png" } else { "explain.png" };
    let output = args.output.clone().unwrap_or_else(|| PathBuf::from(default));
    let is_png = output.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        let message = format!("{}: the sheet is a PNG: name it .png", output.display());
        return Err(InputError::new(message).key("--output").into());
    }
    if args.metamers {
        return metamers(args, &output, start);
    }
    let size = args.size.unwrap_or(PANEL);
    let scene = vkshade::job::scene(args.input.as_deref(), Some(size))?;
    for w in &scene.warnings {
        vkshade::terminal::warn(w);
    }
    let sweep = match &args.sweep {
        Some(text) => {
            Some(Sweep::parse(text, &scene).map_err(|e| InputError::new(e.to_string()).key("--sweep"))?)
        }
        None => None,
    };
    let sweep = sweep.as_ref();
    let (sheet, device) = if args.cpu {
        let sheet = explain::sheet(
            |s: &_, o: &RenderOptions| Ok(vkshade::reference::render(s, o)),
            &scene,
            sweep,
            size,
        )?;
        (sheet, "the CPU reference".to_string())
    } else {
        let mut renderer = Renderer::new(&args.device.renderer_desc())?;
        renderer.check_image(&scene.image, explain::render_options().format)?;
        let sheet = explain::sheet(|s: &_, o: &_| renderer.render(s, o), &scene, sweep, size)?;
        fail_on_validation(&renderer)?;
        (sheet, renderer.adapter().name.clone())
    };
    let (w, h) = sheet.dimensions();
    vkshade::output::save(&Pixels::Rgba8(sheet), &output)?;
    let groups = sweep.map_or(1, |s| s.values().len());
    eprintln!(
        "wrote {}: {w}x{h}, {} rows × {} columns of {}x{} panels, {device}, {:.2} s",
        vkshade::terminal::line(&output.display().to_string()),
        explain::ROWS.len(),
        groups * explain::MODES.len(),
        size.0,
        size.1,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
