//! The lecture's build-up, one term at a time: emissive, + ambient, + diffuse, + specular,
//! side by side into `terms.png` — the first rows of `vkshade explain`, made by the same code
//! ([`vkshade::figures::explain`]) from one render of the four term passes.
//!
//! `cargo run --release --example terms [MESH.obj]`

use image::{GenericImage, RgbaImage};
use vkshade::figures::explain::{self, BUILD_UP, ROWS};
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::scene::Scene;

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
    let mesh = std::env::args().nth(1).unwrap_or_else(|| "tests/data/meshes/spot.obj".into());
    let mut scene = Scene::from_mesh(&mesh, 320, 320)?;
    for m in &mut scene.materials {
        m.emissive = glam::Vec3::new(0.05, 0.02, 0.0);
    }
    let mut renderer = Renderer::new(&RendererDesc::default())?;
    let frame = renderer.render(&scene, &explain::render_options())?;
    let mut strip = RgbaImage::new(320 * BUILD_UP as u32, 320);
    for (i, row) in ROWS[..BUILD_UP].iter().enumerate() {
        let panel = explain::compose(&frame, &scene, row.terms);
        strip.copy_from(&panel, 320 * i as u32, 0).expect("fits");
    }
    vkshade::output::save(&vkshade::frame::Pixels::Rgba8(strip), "terms.png".as_ref())?;
    let labels: Vec<&str> = ROWS[..BUILD_UP].iter().map(|r| r.label).collect();
    println!("wrote terms.png: {}", labels.join(" | "));
    Ok(())
}
