//! The three interpolation modes, and the pipeline state around them (two-sided lighting,
//! culling, sRGB, multisampling), on the Vulkan path.

mod common;

use std::collections::HashSet;

use common::{pixel, render, scene};

/// A 2-triangle plane under a point light right above its centre, seen from the front; the
/// image is 65×65 so that pixel (32, 32) looks at the centre exactly.
fn plane_scene(mode: &str, extra: &str) -> String {
    format!(
        "[image]\nwidth = 65\nheight = 65\ncolor = \"linear\"\nbackground = [0, 0, 0, 1]\n\
         [camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nfov_y = 60\n\
         [shading]\ninterpolation = \"{mode}\"\n{extra}\n\
         [ambient]\nintensity = 0.2\n\
         [[lights]]\nkind = \"point\"\nposition = [0, 0, 0.6]\nintensity = 1.0\n\
         [materials.shiny]\nambient = 0.1\ndiffuse = 0.3\nspecular = 0.7\nshininess = 200\n\
         [[objects]]\nmesh = \"plane\"\nmaterial = \"shiny\"\nscale = 1.5\n"
    )
}

fn covered_colors(frame: &vkshade::frame::Frame) -> HashSet<[u8; 4]> {
    let img = frame.color.as_rgba8().unwrap();
    img.pixels().map(|p| p.0).filter(|&p| p != [0, 0, 0, 255]).collect()
}

#[test]
fn faceted_gives_one_colour_per_triangle() {
    // Off the diagonal, so the two triangles' centroids see the light differently.
    let off_diagonal =
        |mode| plane_scene(mode, "").replace("position = [0, 0, 0.6]", "position = [0.5, -0.3, 0.6]");
    let frame = render(&scene(&off_diagonal("faceted")));
    let colors = covered_colors(&frame);
    assert_eq!(colors.len(), 2, "two triangles, two colours: {colors:?}");
    // The smooth modes vary across the same triangles.
    for mode in ["gouraud", "phong"] {
        let n = covered_colors(&render(&scene(&off_diagonal(mode)))).len();
        assert!(n > 2, "{mode}: {n} colours");
    }
}

#[test]
fn faceted_sphere_has_at_most_one_colour_per_triangle() {
    let toml = "[image]\nwidth = 96\nheight = 96\n[shading]\ninterpolation = \"faceted\"\n\
                [[objects]]\nmesh = \"sphere\"\n";
    let s = scene(toml);
    let triangles = s.triangle_count();
    let n = covered_colors(&render(&s)).len();
    assert!(n > 100 && n <= triangles, "{n} colours for {triangles} triangles");
}

#[test]
fn gouraud_misses_a_highlight_inside_a_large_triangle_and_phong_shows_it() {
    let spec = "terms = [\"specular\"]";
    let phong = pixel(&render(&scene(&plane_scene("phong", spec))), 32, 32);
    let gouraud = pixel(&render(&scene(&plane_scene("gouraud", spec))), 32, 32);
    // Right under the light: N·H = 1, so Phong shows k_s·I_s = 0.7 (178); the vertices see
    // the light at a grazing angle, so their interpolated highlight is nearly zero.
    assert!((f64::from(phong[0]) - 0.7 * 255.0).abs() <= 1.0, "phong {phong:?}");
    assert!(gouraud[0] < 5, "gouraud {gouraud:?}");
}

/// The plane seen from behind, with the light behind it too.
fn back_scene(mode: &str, extra: &str) -> String {
    plane_scene(mode, extra)
        .replace("eye = [0, 0, 3]", "eye = [0, 0, -3]")
        .replace("position = [0, 0, 0.6]", "position = [0, 0, -0.6]")
}

#[test]
fn two_sided_lighting_lights_back_faces_with_the_flipped_normal() {
    for mode in ["faceted", "gouraud", "phong"] {
        let terms = "terms = [\"ambient\", \"diffuse\"]";
        let one = pixel(&render(&scene(&back_scene(mode, terms))), 32, 32);
        let two = pixel(&render(&scene(&back_scene(mode, &format!("{terms}\ntwo_sided = true")))), 32, 32);
        // One-sided: the front normal faces away from the light, so only ambient (0.1·0.2).
        assert!((i32::from(one[0]) - 5).abs() <= 1, "{mode} one-sided {one:?}");
        assert!(two[0] > one[0] + 20, "{mode} two-sided {two:?} vs {one:?}");
    }
}

#[test]
fn cull_back_removes_back_faces_only() {
    for mode in ["faceted", "gouraud", "phong"] {
        let back = render(&scene(&back_scene(mode, "cull = \"back\"")));
        assert!(covered_colors(&back).is_empty(), "{mode}: back faces culled");
        let front = render(&scene(&plane_scene(mode, "cull = \"back\"")));
        assert!(!covered_colors(&front).is_empty(), "{mode}: front faces kept");
    }
}

#[test]
fn mirrored_objects_stay_front_facing_and_lit_the_same() {
    let plain = render(&scene(&plane_scene("faceted", "cull = \"back\"")));
    let mirrored = render(&scene(
        &plane_scene("faceted", "cull = \"back\"").replace("scale = 1.5", "scale = [-1.5, 1.5, 1.5]"),
    ));
    assert_eq!(pixel(&plain, 20, 40), pixel(&mirrored, 44, 40), "mirror image of a symmetric scene");
    assert!(pixel(&mirrored, 44, 40) != [0, 0, 0, 255]);
    let smooth = |mode| {
        render(&scene(
            &plane_scene(mode, "cull = \"back\"").replace("scale = 1.5", "scale = [-1.5, 1.5, 1.5]"),
        ))
    };
    for mode in ["gouraud", "phong"] {
        assert!(pixel(&smooth(mode), 44, 40) != [0, 0, 0, 255], "{mode}: mirrored and visible");
    }
}

#[test]
fn srgb_output_encodes_linear_values() {
    let toml = "[image]\nwidth = 16\nheight = 16\ncolor = \"COLOR\"\n\
                [camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n\
                [[objects]]\nmesh = \"plane\"\nmaterial = \"lit\"\nscale = 4\n\
                [materials.lit]\nemissive = [0.05, 0.2, 0.5]\nambient = 0\ndiffuse = 0\nspecular = 0\n";
    let linear = pixel(&render(&scene(&toml.replace("COLOR", "linear"))), 8, 8);
    let srgb = pixel(&render(&scene(&toml.replace("COLOR", "srgb"))), 8, 8);
    let encode = |c: f64| if c <= 0.0031308 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    for (c, v) in [0.05, 0.2, 0.5].into_iter().enumerate() {
        assert!((f64::from(linear[c]) - v * 255.0).abs() <= 1.0, "linear {linear:?}");
        assert!((f64::from(srgb[c]) - encode(v) * 255.0).abs() <= 1.0, "srgb {srgb:?}");
    }
}

#[test]
fn four_samples_antialias_edges() {
    let toml = |samples| {
        format!(
            "[image]\nwidth = 48\nheight = 48\nsamples = {samples}\ncolor = \"linear\"\nbackground = [0, 0, 0, 1]\n\
             [camera]\neye = [0, 0, 3]\ntarget = [0.3, 0.2, 0]\nfov_y = 60\n[shading]\ninterpolation = \"faceted\"\n\
             [materials.white]\nemissive = 1\nambient = 0\ndiffuse = 0\nspecular = 0\n\
             [[objects]]\nmesh = \"plane\"\nmaterial = \"white\"\nrotate = [0, 0, 20]\n"
        )
    };
    let partial = |samples| {
        let frame = render(&scene(&toml(samples)));
        frame.color.as_rgba8().unwrap().pixels().filter(|p| p.0[0] > 0 && p.0[0] < 255).count()
    };
    assert_eq!(partial(1), 0, "one sample: every pixel is in or out");
    assert!(partial(4) > 40, "four samples: edge pixels are blended");
}

#[test]
fn many_lights_sum_with_no_fixed_limit() {
    let base = "[image]\nwidth = 16\nheight = 16\ncolor = \"linear\"\n\
                [camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n[shading]\nterms = [\"diffuse\"]\n\
                [materials.m]\ndiffuse = 0.8\n[[objects]]\nmesh = \"plane\"\nmaterial = \"m\"\nscale = 4\n";
    let light = |intensity: f64| {
        format!("[[lights]]\nkind = \"directional\"\ndirection = [0, 0, -1]\nintensity = {intensity}\n")
    };
    let one = pixel(&render(&scene(&format!("{base}{}", light(0.75)))), 8, 8);
    for count in [64, 300] {
        let many: String = (0..count).map(|_| light(0.75 / f64::from(count))).collect();
        let sum = pixel(&render(&scene(&format!("{base}{many}"))), 8, 8);
        assert!((i32::from(sum[0]) - i32::from(one[0])).abs() <= 1, "{count} lights: {sum:?} vs {one:?}");
    }
    assert_eq!(one[0], 153, "0.8 · 0.75 = 0.6");
}

#[test]
fn mesh_with_several_materials_draws_each_range_with_its_own() {
    let toml = "[image]\nwidth = 64\nheight = 32\ncolor = \"linear\"\n\
                [camera]\neye = [0, 0, 2]\ntarget = [0, 0, 0]\nfov_y = 60\n\
                [ambient]\nintensity = 0\n\
                [[lights]]\nkind = \"directional\"\ndirection = [0, 0, -1]\nintensity = 1\n\
                [[objects]]\nmesh = \"two_materials.obj\"\n";
    let frame = render(&scene(toml));
    // Left quad: illum 0, Kd as a constant colour. Right: illum 1, Kd 0.5 Lambert, no specular.
    assert_eq!(pixel(&frame, 16, 16), [204, 26, 51, 255]);
    assert_eq!(pixel(&frame, 48, 16), [128, 128, 128, 255]);
}

#[test]
fn non_uniform_scale_uses_the_inverse_transpose_normal_matrix() {
    // Object normal (1, 0, 1)/√2, scaled by (3, 1, 1): the world normal is ∝ (1/3, 0, 1).
    // A light travelling against that normal gives N·L = 1, so diffuse = k_d exactly; the
    // model matrix itself would tilt the normal to ∝ (3, 0, 1) and darken it to 0.71·k_d.
    let n = [1.0f64 / 3.0, 0.0, 1.0];
    let toml = format!(
        "[image]\nwidth = 32\nheight = 32\ncolor = \"linear\"\n\
         [camera]\neye = [1, 0, 4]\ntarget = [0, 0, 0]\nfov_y = 30\n[shading]\ninterpolation = \"MODE\"\nterms = [\"diffuse\"]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [{}, 0, {}]\nintensity = 1\n\
         [materials.m]\ndiffuse = 0.8\n\
         [[objects]]\nmesh = \"tilted_triangle.obj\"\nmaterial = \"m\"\nscale = [3, 1, 1]\n",
        -n[0], -n[2]
    );
    for mode in ["faceted", "gouraud", "phong"] {
        let p = pixel(&render(&scene(&toml.replace("MODE", mode))), 16, 16);
        assert!((i32::from(p[0]) - 204).abs() <= 1, "{mode}: {p:?}");
    }
}

#[test]
fn a_bare_mesh_gets_a_camera_and_lights_that_show_it() {
    let s = vkshade::scene::Scene::from_mesh("sphere", 64, 48).unwrap();
    let frame = render(&s);
    let centre = pixel(&frame, 32, 24);
    assert!(centre[0] > 100, "the default rig lights the front: {centre:?}");
    let img = frame.color.as_rgba8().unwrap();
    let background = img.get_pixel(0, 0).0;
    assert!(img.pixels().filter(|p| p.0 != background).count() > 64 * 48 / 4, "the mesh fills the frame");
    for x in [0, 63] {
        for y in [0, 47] {
            assert_eq!(img.get_pixel(x, y).0, background, "framed with a margin");
        }
    }
}

/// A sphere of one unlit colour (emissive only) over a transparent background.
fn unlit_over_transparent(color: &str, samples: u32) -> String {
    format!(
        "[image]\nwidth = 48\nheight = 48\ncolor = \"{color}\"\nsamples = {samples}\nbackground = [0.9, 0.1, 0.1, 0]\n\
         [shading]\nterms = [\"emissive\"]\n\
         [materials.glow]\nemissive = [0.2, 0.4, 0.6]\n\
         [[objects]]\nmesh = \"sphere\"\nmaterial = \"glow\"\n"
    )
}

#[test]
fn a_transparent_background_gives_straight_alpha() {
    for (encoding, samples) in [("linear", 1), ("linear", 4), ("srgb", 4)] {
        let s = scene(&unlit_over_transparent(encoding, samples));
        let frame = render(&s);
        let reference = vkshade::reference::render(&s, &Default::default());
        assert_eq!(frame.color, reference.color, "{encoding} x{samples}: the reference agrees bit for bit");
        let img = frame.color.as_rgba8().unwrap();
        let inside = img.get_pixel(24, 24).0;
        let mut edges = 0;
        for p in img.pixels().map(|p| p.0) {
            match p[3] {
                0 => assert_eq!(p, [0, 0, 0, 0], "nothing where nothing is: {p:?}"),
                255 => assert_eq!(p, inside, "one colour inside"),
                _ => {
                    // Straight: the edge keeps the sphere's colour (premultiplied it would
                    // darken with coverage, and with the background's red mixed in).
                    edges += 1;
                    for c in 0..3 {
                        let d = (p[c] as i32 - inside[c] as i32).abs();
                        assert!(d <= 6, "{encoding} x{samples}: edge {p:?} against {inside:?}");
                    }
                }
            }
        }
        assert_eq!(edges > 0, samples == 4, "partial alpha only at antialiased edges");
    }
}

#[test]
fn unlit_colours_round_trip_exactly() {
    let s = scene(&unlit_over_transparent("linear", 1));
    let img = render(&s).color.as_rgba8().unwrap().clone();
    let want = [0.2f32, 0.4, 0.6].map(|k| (255.0 * k).round() as u8);
    let covered: Vec<[u8; 4]> = img.pixels().map(|p| p.0).filter(|p| p[3] == 255).collect();
    assert!(covered.len() > 500);
    assert!(covered.iter().all(|p| p[..3] == want), "every covered pixel is round(255·k_e) = {want:?}");
}
