//! Vertex colours on the Vulkan path (validation on): what the colour `c` replaces
//! (`vertex_color = "diffuse"`: `k_d` and `k_a`; `"emissive"`: `k_e`; `"ignore"`: nothing),
//! against values worked out here and against renders of the same scene written with
//! materials instead. tests/conformance.rs holds the GPU to the reference with colours too.

mod common;

use std::sync::Arc;

use glam::Vec3;
use vkshade::frame::{Frame, PixelFormat, Pixels, RenderOptions};
use vkshade::frame::{Pass, Passes};
use vkshade::scene::Scene;
use vkshade::shading::Interpolation;
use vkshade::shading::VertexColor;

use common::{render, render_with, scratch, with_renderer};

const MODES: [Interpolation; 3] = [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong];

/// Colour channels a Phong render may differ by where the colour is a constant `c`: the
/// interpolated `c` is `(c·(1/w))(x, y) / (1/w)(x, y)`, a few f32 roundings off `c`, which can
/// move a product across an 8-bit rounding boundary by one step.
const PHONG_CONSTANT_COLOUR_LSB: u8 = 1;

/// See tests/passes.rs: the four term passes and the float colour add the same products in a
/// different order, a few f32 roundings apart.
const TERM_SUM_REL: f32 = 1e-5;
/// [`TERM_SUM_REL`] for Gouraud, where the colour and each term are interpolated apart: a
/// thin triangle's plane setup (near the silhouette) scales the vertices' roundings by how much
/// the value changes across it, and a vertex colour gradient changes it more than a material
/// does (measured on this file's sphere: 1.0e-5 at worst; faceted and Phong 2.3e-7).
const GOURAUD_TERM_SUM_REL: f32 = 5e-5;
/// The absolute floor under [`TERM_SUM_REL`] near 0, six orders below one 8-bit step.
const TERM_SUM_ABS: f32 = 1e-8;

/// A lit sphere over a floor, both with materials that have every coefficient, seen from the
/// front; the sphere's material is `m`, with `vertex_color` set per test.
fn lit_scene(extra: &str) -> Scene {
    common::scene(&format!(
        "[image]\nwidth = 96\nheight = 72\ncolor = \"linear\"\nbackground = [0, 0, 0, 1]\n\
         [camera]\neye = [0.4, 1.2, 4]\ntarget = [0, 0.2, 0]\nfov_y = 40\n\
         [ambient]\nintensity = 0.3\n\
         [[lights]]\nkind = \"point\"\nposition = [1.2, 2, 1.8]\nintensity = 0.8\nambient = [0.1, 0.05, 0]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.5, -1, -0.3]\nintensity = 0.3\n\
         [materials.m]\nemissive = [0.05, 0, 0.02]\nambient = [0.2, 0.3, 0.1]\ndiffuse = [0.5, 0.4, 0.3]\n\
         specular = 0.3\nshininess = 30\n{extra}\n\
         [materials.floor]\npreset = \"planet\"\ncolor = 0.6\n\
         [[objects]]\nmesh = \"sphere\"\nmaterial = \"m\"\ntranslate = [0, 0.5, 0]\n\
         [[objects]]\nmesh = \"plane\"\nmaterial = \"floor\"\nrotate = [-90, 0, 0]\nscale = 3\ntranslate = [0, -0.5, 0]\n"
    ))
}

/// The index of the sphere's material `m` (materials are ordered by name).
fn m(scene: &Scene) -> usize {
    scene.materials.iter().position(|m| m.name == "m").expect("material m")
}

/// `scene` with object `i`'s mesh given the colours `color(position)`.
fn with_colors(mut scene: Scene, i: usize, color: impl Fn(Vec3) -> Vec3) -> Scene {
    let mut mesh = (*scene.objects[i].mesh).clone();
    mesh.colors = Some(mesh.positions.iter().map(|&p| color(p)).collect());
    scene.objects[i].mesh = Arc::new(mesh);
    scene
}

/// A colour that varies over the unit sphere in every channel.
fn gradient(p: Vec3) -> Vec3 {
    (0.5 * p + 0.5).clamp(Vec3::ZERO, Vec3::ONE) * Vec3::new(0.9, 0.8, 1.0)
}

fn rgba8(frame: &Frame) -> &image::RgbaImage {
    frame.color.as_rgba8().expect("an 8-bit frame")
}

/// An ASCII PLY of a square facing +z, its four vertices all of colour `rgb`.
fn uniform_square_ply(rgb: [u8; 3]) -> String {
    let [r, g, b] = rgb;
    let vertex = |x: i32, y: i32| format!("{x} {y} 0 {r} {g} {b}\n");
    format!(
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\n\
         element face 1\nproperty list uchar int vertex_indices\nend_header\n{}{}{}{}4 0 1 2 3\n",
        vertex(-1, -1),
        vertex(1, -1),
        vertex(1, 1),
        vertex(-1, 1),
    )
}

#[test]
fn an_unlit_emissive_vertex_colour_writes_round_255_c() {
    // A PLY file through a scene file: colours as bytes, divided by 255 on load.
    let rgb = [51u8, 102, 230];
    let dir = scratch("vertex-colors-unlit");
    std::fs::write(dir.join("square.ply"), uniform_square_ply(rgb)).unwrap();
    let toml = "[image]\nwidth = 64\nheight = 64\ncolor = \"linear\"\nbackground = [0, 0, 0, 0]\n\
                [camera]\neye = [0.3, -0.4, 3]\ntarget = [0, 0, 0]\nfov_y = 50\n\
                [shading]\nterms = [\"emissive\"]\n\
                [materials.glow]\nvertex_color = \"emissive\"\ndiffuse = 0.7\nambient = 0.5\n\
                [[objects]]\nmesh = \"square.ply\"\nmaterial = \"glow\"\n";
    let mut s = vkshade::scene::parse_with_base(toml, None, Some(&dir)).unwrap();
    for mode in MODES {
        s.shading.interpolation = mode;
        let frame = render(&s);
        let covered: Vec<[u8; 4]> = rgba8(&frame).pixels().map(|p| p.0).filter(|p| p[3] == 255).collect();
        assert!(covered.len() > 1000, "{mode:?}: {} covered", covered.len());
        let want = rgb.map(|b| (255.0 * (b as f32 / 255.0)).round() as u8);
        assert_eq!(want, rgb);
        assert!(
            covered.iter().all(|p| p[..3] == want),
            "{mode:?}: every covered pixel is round(255·c) = {want:?}"
        );
    }
}

#[test]
fn ignore_renders_as_the_material() {
    let plain = lit_scene("vertex_color = \"ignore\"");
    let colored = with_colors(plain.clone(), 0, gradient);
    for mode in MODES {
        let (mut a, mut b) = (plain.clone(), colored.clone());
        (a.shading.interpolation, b.shading.interpolation) = (mode, mode);
        assert_eq!(render(&a).color, render(&b).color, "{mode:?}");
    }
}

#[test]
fn a_mesh_without_colours_renders_the_same_whatever_vertex_color_says() {
    for mode in MODES {
        let mut frames = ["diffuse", "emissive", "ignore"].map(|v| {
            let mut s = lit_scene(&format!("vertex_color = \"{v}\""));
            s.shading.interpolation = mode;
            render(&s).color
        });
        let first = frames[0].clone();
        assert!(frames.iter_mut().all(|f| *f == first), "{mode:?}");
    }
}

/// Largest channel difference between two 8-bit frames.
fn max_difference(a: &Frame, b: &Frame) -> u8 {
    let (a, b) = (rgba8(a), rgba8(b));
    a.pixels().zip(b.pixels()).flat_map(|(p, q)| (0..4).map(move |k| p.0[k].abs_diff(q.0[k]))).max().unwrap()
}

#[test]
fn a_constant_diffuse_vertex_colour_is_the_material_with_k_d_and_k_a_of_it() {
    // Exact in f32 through the faceted mean: 3c and 3c/3 round to nothing.
    let c = Vec3::new(0.5, 0.25, 0.75);
    let colored = with_colors(lit_scene("vertex_color = \"diffuse\""), 0, |_| c);
    let mut as_material = lit_scene("");
    let i = m(&as_material);
    as_material.materials[i].diffuse = c;
    as_material.materials[i].ambient = c;
    for mode in MODES {
        let (mut a, mut b) = (as_material.clone(), colored.clone());
        (a.shading.interpolation, b.shading.interpolation) = (mode, mode);
        let (a, b) = (render(&a), render(&b));
        let bound = if mode == Interpolation::Phong { PHONG_CONSTANT_COLOUR_LSB } else { 0 };
        let d = max_difference(&a, &b);
        assert!(d <= bound, "{mode:?}: {d} LSB apart");
    }
    // Emissive: k_e = c.
    let colored = with_colors(lit_scene("vertex_color = \"emissive\""), 0, |_| c);
    let mut as_material = lit_scene("");
    let i = m(&as_material);
    as_material.materials[i].emissive = c;
    for mode in [Interpolation::Faceted, Interpolation::Gouraud] {
        let (mut a, mut b) = (as_material.clone(), colored.clone());
        (a.shading.interpolation, b.shading.interpolation) = (mode, mode);
        assert_eq!(render(&a).color, render(&b).color, "{mode:?}");
    }
}

#[test]
fn vertex_colours_show_in_every_mode_and_sample_count() {
    // The gradient runs from dark at −x to bright at +x in red: the sphere's right half is
    // redder than its left under the same light (the front view is symmetric enough).
    for vertex_color in [VertexColor::Diffuse, VertexColor::Emissive] {
        let mut s = with_colors(lit_scene(""), 0, |p| Vec3::new(0.5 + 0.5 * p.x, 0.3, 0.3));
        let i = m(&s);
        s.materials[i].vertex_color = vertex_color;
        for mode in MODES {
            for samples in [1, 4] {
                s.shading.interpolation = mode;
                s.image.samples = samples;
                let frame = render(&s);
                let img = rgba8(&frame);
                let red =
                    |x0: u32, x1: u32| -> u32 { (x0..x1).map(|x| img.get_pixel(x, 26).0[0] as u32).sum() };
                let (left, right) = (red(34, 44), red(52, 62));
                assert!(
                    right > left + 100,
                    "{vertex_color:?} {mode:?} {samples}x: red {left} left, {right} right"
                );
            }
        }
    }
}

#[test]
fn terms_sum_to_the_float_colour_with_vertex_colours() {
    for vertex_color in ["diffuse", "emissive"] {
        let mut base = with_colors(lit_scene(&format!("vertex_color = \"{vertex_color}\"")), 0, gradient);
        // The sphere alone: the floor's two clipped, screen-filling triangles interpolate with
        // errors far above TERM_SUM_REL, colours or not.
        base.objects.truncate(1);
        for mode in MODES {
            let mut s = base.clone();
            s.shading.interpolation = mode;
            let options =
                RenderOptions { format: PixelFormat::Rgba32Float, read_depth: false, passes: Passes::all() };
            let frame = with_renderer(|r| r.render(&s, &options).unwrap());
            let Pixels::Rgba32F(color) = &frame.color else { panic!("a float frame") };
            let terms = Pass::TERMS.map(|t| frame.pass(t).expect("asked for").f32s());
            for (i, c) in color.pixels().enumerate() {
                for k in 0..3 {
                    let sum =
                        terms[0][3 * i + k] + terms[1][3 * i + k] + terms[2][3 * i + k] + terms[3][3 * i + k];
                    let rel =
                        if mode == Interpolation::Gouraud { GOURAUD_TERM_SUM_REL } else { TERM_SUM_REL };
                    let bound = rel * c.0[k].abs() + TERM_SUM_ABS;
                    assert!(
                        (sum - c.0[k]).abs() <= bound,
                        "{vertex_color} {mode:?} pixel {i} channel {k}: terms sum to {sum}, colour {}",
                        c.0[k]
                    );
                }
            }
            // The colour is in the terms it replaces: diffuse in ambient and diffuse, emissive
            // in emissive (the sphere's k_e has no green).
            let green = |t: usize| terms[t].chunks(3).map(|p| p[1]).fold(0.0f32, f32::max);
            match vertex_color {
                "diffuse" => assert!(green(0) == 0.0 && green(1) > 0.0 && green(2) > 0.0, "{mode:?}"),
                _ => assert!(green(0) > 0.1, "{mode:?}: emissive green {}", green(0)),
            }
        }
    }
}

#[test]
fn the_scene_material_id_is_written_whatever_row_is_shaded() {
    // The sphere's diffuse-coloured draws are shaded with the row after the scene's
    // materials; its material_id pass still says its own.
    let s = with_colors(lit_scene(""), 0, gradient);
    let sphere = m(&s) as u32 + 1;
    let options = RenderOptions { passes: Passes::parse_list("material_id").unwrap(), ..Default::default() };
    let frame = render_with(&s, &options);
    let ids = frame.pass(Pass::MaterialId).unwrap();
    assert_eq!(ids.pixel(48, 26)[0] as u32, sphere, "the sphere");
    assert_eq!(ids.pixel(48, 70)[0] as u32, 3 - sphere, "the floor");
}
