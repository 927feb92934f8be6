//! The lecture's build-up, one term at a time: emissive, + ambient, + diffuse, + specular,
//! rendered side by side into `terms.png`.
//!
//! `cargo run --release --example terms [MESH.obj]`

use image::{GenericImage, RgbaImage};
use vkshade::frame::RenderOptions;
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::scene::Scene;
use vkshade::shading::Terms;

fn main() -> vkshade::Result<()> {
    let mesh = std::env::args().nth(1).unwrap_or_else(|| "tests/data/meshes/spot.obj".into());
    let mut scene = Scene::from_mesh(&mesh, 320, 320)?;
    for m in &mut scene.materials {
        m.emissive = glam::Vec3::new(0.05, 0.02, 0.0);
    }
    let mut renderer = Renderer::new(&RendererDesc::default())?;
    let stages = [
        Terms { emissive: true, ..Terms::NONE },
        Terms { emissive: true, ambient: true, ..Terms::NONE },
        Terms { emissive: true, ambient: true, diffuse: true, ..Terms::NONE },
        Terms::ALL,
    ];
    let mut strip = RgbaImage::new(320 * stages.len() as u32, 320);
    for (i, terms) in stages.into_iter().enumerate() {
        scene.shading.terms = terms;
        let frame = renderer.render(&scene, &RenderOptions::default())?;
        strip.copy_from(frame.color.as_rgba8().expect("8-bit"), 320 * i as u32, 0).expect("fits");
    }
    vkshade::output::save(&vkshade::frame::Pixels::Rgba8(strip), "terms.png".as_ref())?;
    println!("wrote terms.png: emissive | + ambient | + diffuse | + specular");
    Ok(())
}
