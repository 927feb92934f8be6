//! Renders scenes with lavapipe and with the CPU reference and prints their distance.
//! `cargo run --release --example ref_vs_gpu -- [filter] [--heat DIR]`

use std::time::Instant;

use vkshade::compare::{self, Masks};
use vkshade::frame::{Frame, PixelFormat, Pixels, RenderOptions};
use vkshade::reference;
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::scene::{ColorEncoding, Scene};
use vkshade::shading::{Cull, Interpolation, SpecularModel, Viewer};

fn exact_diff(a: &Frame, b: &Frame) -> (usize, usize) {
    let (w, h) = a.color.dimensions();
    let mut px = 0;
    for y in 0..h {
        for x in 0..w {
            let differ = match (&a.color, &b.color) {
                (Pixels::Rgba8(i), Pixels::Rgba8(j)) => {
                    let d = i.get_pixel(x, y) != j.get_pixel(x, y);
                    if d && px < 10 && std::env::var("SHOW").is_ok() {
                        println!(
                            "  diff at ({x},{y}): ref {:?} gpu {:?}",
                            i.get_pixel(x, y).0,
                            j.get_pixel(x, y).0
                        );
                    }
                    d
                }
                (Pixels::Rgba32F(i), Pixels::Rgba32F(j)) => {
                    let d = i.get_pixel(x, y).0.map(f32::to_bits) != j.get_pixel(x, y).0.map(f32::to_bits);
                    if d && px < 3 {
                        println!(
                            "  float diff at ({x},{y}): ref {:?} gpu {:?}",
                            i.get_pixel(x, y).0,
                            j.get_pixel(x, y).0
                        );
                    }
                    d
                }
                _ => panic!(),
            };
            px += differ as usize;
        }
    }
    let depth = match (&a.depth, &b.depth) {
        (Some(d), Some(e)) => d.iter().zip(e).filter(|(x, y)| x.to_bits() != y.to_bits()).count(),
        _ => 0,
    };
    (px, depth)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let filter = args.iter().find(|a| !a.starts_with("--")).cloned().unwrap_or_default();
    let heat = args.iter().position(|a| a == "--heat").map(|i| args[i + 1].clone());
    let mut gpu = Renderer::new(&RendererDesc { device: Some("llvmpipe".into()), ..Default::default() })
        .expect("lavapipe");
    let mut cases: Vec<(String, Scene, RenderOptions)> = Vec::new();
    let rgba8 = RenderOptions { format: PixelFormat::Rgba8, read_depth: true };
    let float = RenderOptions { format: PixelFormat::Rgba32Float, read_depth: true };
    for mesh in ["sphere", "tests/data/meshes/suzanne.obj", "tests/data/meshes/teapot.obj"] {
        let short = mesh.rsplit('/').next().unwrap();
        for interp in [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong] {
            let mut s = Scene::from_mesh(mesh, 256, 192).expect("scene");
            s.image.color = ColorEncoding::Linear;
            s.image.samples = 1;
            s.shading.interpolation = interp;
            cases.push((format!("{short} {interp:?} unorm"), s.clone(), rgba8));
            cases.push((format!("{short} {interp:?} float"), s.clone(), float));
            let mut t = s.clone();
            t.shading.two_sided = true;
            t.shading.specular = SpecularModel::Phong;
            t.shading.viewer = Viewer::Infinite;
            t.shading.cull = Cull::Back;
            cases.push((format!("{short} {interp:?} 2sided-phongspec-inf-cull"), t, rgba8));
            let mut t = s.clone();
            t.image.color = ColorEncoding::Srgb;
            cases.push((format!("{short} {interp:?} srgb"), t, rgba8));
            let mut t = s.clone();
            t.image.samples = 4;
            cases.push((format!("{short} {interp:?} msaa4"), t.clone(), rgba8));
            cases.push((format!("{short} {interp:?} msaa4 float"), t.clone(), float));
            t.image.color = ColorEncoding::Srgb;
            cases.push((format!("{short} {interp:?} msaa4 srgb"), t, rgba8));
        }
    }
    let lights = [
        (
            "point",
            "kind = \"point\"\nposition = [-4.0, 5.0, 4.0]\nintensity = 1.4\nattenuation = [1.0, 0.02, 0.01]",
        ),
        ("pointnoatt", "kind = \"point\"\nposition = [-4.0, 5.0, 4.0]\nintensity = 1.4"),
        (
            "spot",
            "kind = \"spot\"\nposition = [0.0, 6.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ncutoff = 35.0\nexponent = 8.0\nintensity = [0.5, 0.45, 0.35]",
        ),
        ("dir", "kind = \"directional\"\ndirection = [1.0, -0.5, -0.6]\nintensity = [0.15, 0.18, 0.25]"),
    ];
    for (lname, light) in lights {
        for xf in ["", "translate = [0.3, 0.6, -0.2]\nscale = [0.8, 1.2, 0.9]\nrotate = [10.0, 20.0, 30.0]"] {
            let text = format!(
                "[image]\nwidth = 400\nheight = 300\ncolor = \"linear\"\n[camera]\neye = [0.0, 2.2, 7.5]\ntarget = [0.0, 0.6, 0.0]\nfov_y = 35.0\nnear = 0.5\nfar = 30.0\n[[lights]]\n{light}\n[[objects]]\nmesh = \"sphere\"\nmaterial = \"gold\"\n{xf}\n[materials.gold]\npreset = \"metal\"\ncolor = [1.0, 0.76, 0.33]\n"
            );
            let base = vkshade::scene::parse::parse(&text, None).expect(&text);
            for interp in [Interpolation::Gouraud, Interpolation::Phong] {
                let mut s = base.clone();
                s.shading.interpolation = interp;
                cases.push((format!("light {lname} xf={} {interp:?}", !xf.is_empty()), s, rgba8));
            }
        }
    }
    let demo = Scene::demo();
    for keep in [vec![0usize], vec![1], vec![2], vec![0, 1], vec![0, 2], vec![1, 2], vec![0, 1, 2]] {
        let mut s = demo.clone();
        s.shading.interpolation = Interpolation::Gouraud;
        s.image.samples = 1;
        s.image.color = ColorEncoding::Linear;
        s.lights = keep.iter().map(|&i| demo.lights[i]).collect();
        cases.push((format!("demolights {keep:?}"), s.clone(), rgba8));
        cases.push((format!("demolights {keep:?} float"), s.clone(), float));
        let mut p = s.clone();
        p.shading.interpolation = Interpolation::Phong;
        cases.push((format!("demolights {keep:?} phongfloat"), p, float));
        for o in 0..demo.objects.len() {
            let mut t = s.clone();
            t.objects = vec![demo.objects[o].clone()];
            cases.push((format!("demolights {keep:?} obj{o}"), t, rgba8));
        }
    }
    for interp in [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong] {
        let mut s = demo.clone();
        s.shading.interpolation = interp;
        s.image.samples = 1;
        s.image.color = ColorEncoding::Linear;
        cases.push((format!("demo {interp:?} unorm"), s.clone(), rgba8));
        let mut t = demo.clone();
        t.shading.interpolation = interp;
        cases.push((format!("demo {interp:?} as-is"), t, rgba8));
    }
    // Clipping stress: the camera close to the mesh, near plane cutting through it.
    for mesh in ["tests/data/meshes/cow.obj", "tests/data/meshes/spot.obj", "tests/data/meshes/fandisk.obj"] {
        let short = mesh.rsplit('/').next().unwrap();
        for interp in [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong] {
            let mut s = Scene::from_mesh(mesh, 320, 240).expect("scene");
            s.image.color = ColorEncoding::Linear;
            s.image.samples = 1;
            s.shading.interpolation = interp;
            s.shading.two_sided = true;
            let c = &mut s.camera;
            c.eye = c.target + (c.eye - c.target) * 0.35;
            c.near = (c.eye - c.target).length() * 0.9;
            cases.push((format!("clipstress {short} {interp:?}"), s.clone(), rgba8));
            cases.push((format!("clipstress {short} {interp:?} float"), s.clone(), float));
            s.image.samples = 4;
            s.image.color = ColorEncoding::Srgb;
            cases.push((format!("clipstress {short} {interp:?} msaa4 srgb"), s, rgba8));
        }
    }
    for interp in [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong] {
        let mut s = Scene::from_mesh("tests/data/meshes/stanford-bunny.obj", 1920, 1080).expect("bunny");
        s.shading.interpolation = interp;
        s.image.samples = 1;
        s.image.color = ColorEncoding::Linear;
        cases.push((format!("bunny1080 {interp:?} unorm"), s, rgba8));
    }
    if args.iter().any(|a| a == "--time") {
        for interp in [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong] {
            let mut s = Scene::from_mesh("tests/data/meshes/stanford-bunny.obj", 1920, 1080).expect("bunny");
            s.shading.interpolation = interp;
            let best = |f: &mut dyn FnMut()| {
                (0..5)
                    .map(|_| {
                        let t = Instant::now();
                        f();
                        t.elapsed().as_secs_f64() * 1e3
                    })
                    .fold(f64::MAX, f64::min)
            };
            let t_gpu = best(&mut || {
                gpu.render(&s, &rgba8).unwrap();
            });
            let prepared = gpu.prepare(&s).unwrap();
            let t_draw = best(&mut || {
                gpu.draw(&prepared, &rgba8).unwrap();
            });
            let t_ref = best(&mut || {
                reference::render(&s, &rgba8);
            });
            println!(
                "bunny 1920x1080 {interp:?} samples={} {:?}: lavapipe render {t_gpu:.1} ms (draw only {t_draw:.1} ms), reference {t_ref:.1} ms, ratio {:.2}",
                s.image.samples,
                s.image.color,
                t_ref / t_gpu
            );
        }
        return;
    }
    for (name, scene, options) in cases {
        if !name.contains(&filter) {
            continue;
        }
        let t0 = Instant::now();
        let actual = gpu.render(&scene, &options).expect("gpu render");
        let t_gpu = t0.elapsed();
        let t0 = Instant::now();
        let r = reference::render_with_masks(&scene, &options);
        let t_ref = t0.elapsed();
        let m = compare::compare(&r.frame, &actual, &Masks::of(&r));
        let gate = compare::gate(scene.shading.interpolation);
        let verdict = match m.check(&gate) {
            Ok(()) => "PASS".to_string(),
            Err(e) => format!("FAIL {e}"),
        };
        let (px, dz) = exact_diff(&r.frame, &actual);
        println!(
            "{name:50} clipped={} diffpx={px} diffz={dz} | {m} | gpu {:.0} ms ref {:.0} ms | {verdict}",
            r.clipped as u8,
            t_gpu.as_secs_f64() * 1e3,
            t_ref.as_secs_f64() * 1e3
        );
        if let Some(dir) = &heat {
            let file = format!("{dir}/{}.png", name.replace(' ', "_"));
            compare::heat_map(&r.frame, &actual, &Masks::of(&r)).save(&file).unwrap();
        }
    }
}
