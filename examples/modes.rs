//! The three interpolation modes of one scene, side by side into `modes.png`: the geometry is
//! uploaded once for all three, and only the pipeline changes between frames.
//!
//! `cargo run --release --example modes [SCENE.toml | MESH.obj]`

use image::{GenericImage, RgbaImage};
use vkshade::frame::RenderOptions;
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::scene::Scene;
use vkshade::shading::Interpolation;

fn main() -> std::process::ExitCode {
    // Errors as vkshade prints them: one line, not the Debug dump of `main() -> Result`.
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> vkshade::Result<()> {
    let mut scene = match std::env::args().nth(1) {
        Some(path) if path.ends_with(".toml") => Scene::load(path.as_ref())?,
        Some(mesh) => Scene::from_mesh(&mesh, 400, 400)?,
        None => Scene::demo(),
    };
    let (w, h) = (scene.image.width, scene.image.height);
    let mut renderer = Renderer::new(&RendererDesc::default())?;
    let mut strip = RgbaImage::new(3 * w, h);
    let gpu = renderer.prepare_for(&scene, &Interpolation::ALL)?;
    for (i, mode) in Interpolation::ALL.into_iter().enumerate() {
        scene.shading.interpolation = mode;
        let frame = renderer.draw(&gpu, &scene, &RenderOptions::default())?;
        strip.copy_from(frame.color.as_rgba8().expect("8-bit"), w * i as u32, 0).expect("fits");
    }
    vkshade::output::save(&vkshade::frame::Pixels::Rgba8(strip), "modes.png".as_ref())?;
    println!("wrote modes.png: faceted | Gouraud | Phong, on {}", renderer.adapter().name);
    Ok(())
}
