//! `vkshade explain`: the lecture's build-up of the shading model as one labelled sheet
//! ([`vkshade::explain`]): faceted, Gouraud and Phong columns, a row per iteration and per
//! term alone, optionally a column group per value of one swept key.

use std::path::PathBuf;
use std::time::Instant;

use vkshade::error::{InputError, Result};
use vkshade::explain::{self, Sweep};
use vkshade::frame::{Pixels, RenderOptions};
use vkshade::renderer::Renderer;

use super::{DeviceArgs, fail_on_validation, parse_size};

#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// Scene file (.toml) or mesh (.obj, .ply, .stl, or sphere / plane / cube); none: the demo scene.
    pub input: Option<String>,
    /// The sheet to write (.png).
    #[arg(short, long, default_value = "explain.png")]
    pub output: PathBuf,
    /// Size of each panel, WIDTHxHEIGHT (the scene is rendered at this size).
    #[arg(long, value_parser = parse_size, default_value = "256x256")]
    pub size: (u32, u32),
    /// Sweep one scene value, KEY=V1,V2,... (KEY as in the scene file: materials.NAME.shininess,
    /// materials.NAME.specular, lights[0].intensity, ...): the mode columns repeat per value.
    #[arg(long, value_name = "KEY=V1,V2,...")]
    pub sweep: Option<String>,
    /// Render with the CPU reference instead of Vulkan.
    #[arg(long)]
    pub cpu: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
}

/// Runs `vkshade explain`.
pub fn run(args: &ExplainArgs) -> Result<()> {
    let start = Instant::now();
    let is_png = args.output.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        let message = format!("{}: the sheet is a PNG: name it .png", args.output.display());
        return Err(InputError::new(message).key("--output").into());
    }
    let scene = vkshade::job::load::scene(args.input.as_deref(), Some(args.size))?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let sweep = match &args.sweep {
        Some(text) => Some(Sweep::parse(text, &scene).map_err(|m| InputError::new(m).key("--sweep"))?),
        None => None,
    };
    let sweep = sweep.as_ref();
    let (sheet, device) = if args.cpu {
        let sheet = explain::sheet(
            |s: &_, o: &RenderOptions| Ok(vkshade::reference::render(s, o)),
            &scene,
            sweep,
            args.size,
        )?;
        (sheet, "the CPU reference".to_string())
    } else {
        let mut renderer = Renderer::new(&args.device.renderer_desc())?;
        renderer.check_image(&scene.image, explain::render_options().format)?;
        let sheet = explain::sheet(|s: &_, o: &_| renderer.render(s, o), &scene, sweep, args.size)?;
        fail_on_validation(&renderer)?;
        (sheet, renderer.adapter().name.clone())
    };
    let (w, h) = sheet.dimensions();
    vkshade::output::save(&Pixels::Rgba8(sheet), &args.output)?;
    let groups = sweep.map_or(1, |s| s.values().len());
    eprintln!(
        "wrote {}: {w}x{h}, {} rows × {} columns of {}x{} panels, {device}, {:.2} s",
        args.output.display(),
        explain::ROWS.len(),
        groups * explain::MODES.len(),
        args.size.0,
        args.size.1,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
