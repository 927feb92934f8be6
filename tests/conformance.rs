//! The conformance suite: a matrix of scenes, every cell rendered on the Vulkan device
//! (validation on) and by the CPU reference, in all three interpolation modes, and judged by
//! `vkshade::check::check` — the tolerant gates everywhere, bit-exactness on a lavapipe
//! the reference has a profile of (`vkshade::check::select`, which says on stderr which
//! tier ran and why). A failing cell writes `<cell>-expected.png`, `-actual.png` and
//! `-diff.png` under `target/tmp/conformance/`, and every group writes a report there, one line
//! per cell with its measurements (`.ci/plant-bugs` reads them).
//! `VKSHADE_CONFORMANCE_IMAGES=1` writes the images of passing cells too, to look at.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use glam::Vec3;
use vkshade::camera::Pose;
use vkshade::check as conformance;
use vkshade::frame::{PixelFormat, RenderOptions};
use vkshade::mesh::{MaterialGroup, Mesh, NormalSource};
use vkshade::scene::{ColorEncoding, Object, Scene, Transform};
use vkshade::shading::{Cull, Interpolation, SpecularModel, Viewer};

const MODES: [Interpolation; 3] = [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong];

struct Cell {
    name: String,
    scene: Scene,
    options: RenderOptions,
}

fn cell(name: &str, scene: Scene) -> Cell {
    Cell { name: name.to_string(), scene, options: RenderOptions::default() }
}

/// Writes `line` to stderr once per test binary, past the test harness's capture (which
/// takes only `eprintln!`'s output), so that every run says which tier it held the device to.
fn say_once(line: &str) {
    use std::io::Write;
    static SAID: std::sync::Once = std::sync::Once::new();
    SAID.call_once(|| {
        let _ = writeln!(std::io::stderr(), "{line}");
    });
}

/// Runs every cell of a group in every mode; fails listing each failing cell and metric.
fn run(group: &str, cells: Vec<Cell>) {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("conformance");
    std::fs::create_dir_all(&out).unwrap();
    let mut report = Vec::new();
    let mut failures = Vec::new();
    let all_images = std::env::var_os("VKSHADE_CONFORMANCE_IMAGES").is_some();
    common::with_renderer(|renderer| {
        let selection = conformance::select(renderer.adapter());
        say_once(&format!("conformance: {selection}"));
        for mut c in cells {
            for mode in MODES {
                c.scene.shading.interpolation = mode;
                let name = format!("{group}-{}-{}", c.name, format!("{mode:?}").to_lowercase());
                let result = conformance::check(renderer, &c.scene, &c.options, &selection)
                    .unwrap_or_else(|e| panic!("{name}: render failed: {e}"));
                if result.passed() {
                    if all_images {
                        result.write_images(&out, &name).unwrap();
                    }
                    report.push(format!("PASS {name}: {result}"));
                } else {
                    result.write_images(&out, &name).unwrap();
                    let why = result.failures.join("; ");
                    report.push(format!("FAIL {name}: {why}: {result}"));
                    failures.push(format!("{name}: {why}\n    {result}"));
                }
            }
        }
    });
    std::fs::write(out.join(format!("{group}.txt")), report.join("\n") + "\n").unwrap();
    assert!(
        failures.is_empty(),
        "{} of the {group} cells failed (images in {}):\n{}",
        failures.len(),
        out.display(),
        failures.join("\n")
    );
}

fn mesh_scene(mesh: &str, w: u32, h: u32) -> Scene {
    let path = if mesh.ends_with(".obj") { common::data(&format!("meshes/{mesh}")) } else { mesh.into() };
    let mut s = Scene::from_mesh(path.to_str().unwrap(), w, h).unwrap();
    s.image.color = ColorEncoding::Linear;
    s
}

/// A scene from TOML with mesh paths in tests/data/meshes.
fn toml_scene(text: &str) -> Scene {
    vkshade::scene::parse_with_base(text, None, Some(&common::data("meshes")))
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn meshes() {
    let mut cells = Vec::new();
    for mesh in [
        "sphere",
        "plane",
        "cube",
        "stanford-bunny.obj",
        "teapot.obj",
        "suzanne.obj",
        "spot.obj",
        "fandisk.obj",
        "cow.obj",
    ] {
        let mut s = mesh_scene(mesh, 160, 120);
        if mesh == "plane" {
            s.shading.two_sided = true; // seen edge-on from the default view's elevation
        }
        cells.push(cell(mesh.trim_end_matches(".obj"), s));
    }
    let text = "[image]\nwidth = 160\nheight = 120\ncolor = \"linear\"\n[[objects]]\nmesh = \"fandisk.obj\"\ncrease_angle = 30\n";
    cells.push(cell("fandisk-crease30", toml_scene(text)));
    // 208 k triangles in three draws of two geometries (one mirrored), overlapping in depth:
    // lavapipe draws them in four parts, cut inside the draws (AdapterInfo::draws_in_parts;
    // 512x512, the fewest pixels drawn in parts: draw::MIN_PART_PIXELS).
    let bunnies = "[image]\nwidth = 512\nheight = 512\ncolor = \"linear\"\n\
        [materials.gold]\npreset = \"metal\"\ncolor = [1.0, 0.76, 0.33]\n\
        [materials.red]\npreset = \"plastic\"\ncolor = [0.85, 0.12, 0.1]\n\
        [[objects]]\nmesh = \"stanford-bunny.obj\"\nmaterial = \"gold\"\ntranslate = [-0.06, 0, 0]\n\
        [[objects]]\nmesh = \"stanford-bunny.obj\"\nmaterial = \"red\"\nscale = [-1, 1, 1]\ntranslate = [0, 0, -0.04]\n\
        [[objects]]\nmesh = \"stanford-bunny.obj\"\ntranslate = [0.06, 0, 0.02]\n";
    cells.push(cell("bunnies-drawn-in-parts", toml_scene(bunnies)));
    // The same with 4 samples and every pass: the parts in the first subpass, then the pick.
    let mut c = cell("bunnies-drawn-in-parts-msaa4-passes", toml_scene(bunnies));
    c.scene.image.samples = 4;
    c.options.passes = vkshade::frame::Passes::all();
    cells.push(c);
    run("meshes", cells);
}

/// The sphere and a floor under `lights` (TOML `[[lights]]` tables), seen from the front.
fn lit_scene(lights: &str) -> Scene {
    toml_scene(&format!(
        "[image]\nwidth = 160\nheight = 120\ncolor = \"linear\"\n\
         [camera]\neye = [0.5, 1.5, 4.5]\ntarget = [0, 0.3, 0]\nfov_y = 45\n\
         [ambient]\nintensity = 0.3\n\
         [materials.shiny]\npreset = \"plastic\"\ncolor = [0.9, 0.5, 0.3]\nshininess = 60\n\
         [materials.floor]\npreset = \"planet\"\ncolor = 0.6\n\
         [[objects]]\nmesh = \"sphere\"\nmaterial = \"shiny\"\ntranslate = [0, 0.8, 0]\n\
         [[objects]]\nmesh = \"plane\"\nmaterial = \"floor\"\nrotate = [-90, 0, 0]\nscale = 3\ntranslate = [0, -0.2, 0]\n\
         {lights}"
    ))
}

/// The eye and target of `scene`'s look-at camera, to move them.
fn aim(scene: &mut Scene) -> (&mut Vec3, &mut Vec3) {
    match &mut scene.camera.pose {
        Pose::LookAt { eye, target, .. } => (eye, target),
        Pose::WorldToCamera(_) | Pose::CameraToWorld { .. } => panic!("a look-at camera"),
    }
}

fn light(kind: &str, rest: &str) -> String {
    format!("[[lights]]\nkind = \"{kind}\"\n{rest}\n")
}

#[test]
fn lights() {
    let directional = light("directional", "direction = [-0.5, -1, -0.6]\nintensity = 0.9");
    let point = light("point", "position = [1.5, 2.0, 1.5]\nintensity = 2.5\nattenuation = [0.3, 0.4, 0.3]");
    let spot = light(
        "spot",
        "position = [0, 3, 0.5]\ndirection = [0, -1, -0.1]\ncutoff = 25\nexponent = 6\nintensity = 1.5",
    );
    let colours: String = (0..10)
        .map(|i| {
            let a = i as f32 * 0.628;
            let colour = format!("[{:.2}, {:.2}, {:.2}]", 0.3 + 0.3 * a.sin(), 0.3 + 0.3 * a.cos(), 0.2 + 0.02 * i as f32);
            match i % 3 {
                0 => light("directional", &format!("direction = [{:.2}, -1, {:.2}]\nintensity = {colour}", a.cos(), a.sin())),
                1 => light("point", &format!("position = [{:.2}, 1.5, {:.2}]\nintensity = {colour}\nattenuation = [1, 0.2, 0.1]", 2.0 * a.cos(), 2.0 * a.sin())),
                _ => light("spot", &format!("position = [{:.2}, 2.5, 1]\ndirection = [0, -1, -0.3]\ncutoff = 40\nexponent = 2\nintensity = {colour}", a.cos())),
            }
        })
        .collect();
    // Past the 16 lights compiled into the pipeline: the rest come from the plain loop (one of
    // those with an ambient intensity, which the plain loop always reads).
    let many: String = (0..24)
        .map(|i| {
            let ambient = if i == 20 { "\nambient = [0.1, 0.1, 0.05]" } else { "" };
            light(
                "point",
                &format!(
                    "position = [{}, 2, {}]\nintensity = 0.12{ambient}",
                    (i % 5) as f32 - 2.0,
                    (i / 5) as f32 - 2.0
                ),
            )
        })
        .collect();
    // The second light has an ambient intensity and the first none: the pipeline reads k_a·I_a,j
    // only for lights whose I_a,j is not zero.
    let per_light_ambient = light("directional", "direction = [-0.5, -1, -0.4]\nintensity = 0.3")
        + &light("point", "position = [1, 2, 2]\nintensity = 0.8\nambient = [0.4, 0.2, 0.1]");
    let bright = light("point", "position = [0.5, 1.8, 1.2]\nintensity = 4\n");
    let directional_attenuation =
        light("directional", "direction = [0.3, -1, -0.8]\nintensity = 0.8\nattenuation = [0.5, 0.3, 0.2]");
    run(
        "lights",
        vec![
            cell("directional", lit_scene(&directional)),
            cell("point-attenuated", lit_scene(&point)),
            cell("spot-cone-edge", lit_scene(&spot)),
            cell("ten-coloured", lit_scene(&colours)),
            cell("twenty-four", lit_scene(&many)),
            cell("per-light-ambient", lit_scene(&per_light_ambient)),
            cell("bright-unclamped-vertices", lit_scene(&bright)),
            cell("directional-with-attenuation", lit_scene(&directional_attenuation)),
            cell("none", Scene { lights: Vec::new(), ..lit_scene(&directional) }),
        ],
    );
}

#[test]
fn options() {
    let base = || {
        lit_scene(&light(
            "point",
            "position = [1.2, 2.0, 1.8]\nintensity = 1.8\nattenuation = [1, 0.1, 0.05]",
        ))
    };
    let mut cells = Vec::new();
    let mut s = base();
    s.shading.specular = SpecularModel::Phong;
    cells.push(cell("phong-specular", s));
    let mut s = base();
    s.shading.viewer = Viewer::Infinite;
    cells.push(cell("infinite-viewer", s));
    let mut s = base();
    s.shading.viewer = Viewer::Infinite;
    s.shading.specular = SpecularModel::Phong;
    cells.push(cell("infinite-viewer-phong", s));
    // Two-sided lighting and culling: the floor seen from below, lit from below, with the
    // sphere above it (hidden by the floor unless the floor is culled).
    let below = || {
        let mut s = lit_scene(&light("point", "position = [0.8, -1.5, 1.0]\nintensity = 2"));
        let (eye, target) = aim(&mut s);
        (*eye, *target) = (Vec3::new(0.6, -2.0, 3.5), Vec3::new(0.0, 0.2, 0.0));
        s
    };
    for (name, two_sided, cull) in [
        ("one-sided-from-below", false, Cull::None),
        ("two-sided-from-below", true, Cull::None),
        ("cull-back-from-below", false, Cull::Back),
        ("two-sided-cull-back-from-below", true, Cull::Back),
    ] {
        let mut s = below();
        s.shading.two_sided = two_sided;
        s.shading.cull = cull;
        cells.push(cell(name, s));
    }
    let mut s = base();
    s.image.color = ColorEncoding::Srgb;
    cells.push(cell("srgb", s));
    for (name, color) in [("msaa4-linear", ColorEncoding::Linear), ("msaa4-srgb", ColorEncoding::Srgb)] {
        let mut s = base();
        s.image.samples = 4;
        s.image.color = color;
        cells.push(cell(name, s));
    }
    let mut s = base();
    s.camera.projection = vkshade::camera::Projection::Orthographic { height: 3.0 };
    cells.push(cell("orthographic", s));
    let mut c = cell("float", base());
    c.options.format = PixelFormat::Rgba32Float;
    cells.push(c);
    let mut s = base();
    s.objects[0].transform = Transform {
        translate: Vec3::new(0.2, 0.9, 0.1),
        rotate_degrees: Vec3::new(20.0, 35.0, -10.0),
        scale: Vec3::new(1.3, 0.6, 0.9),
    };
    cells.push(cell("non-uniform-scale", s));
    let mut s = base();
    s.objects[0].transform.scale = Vec3::new(-1.0, 1.0, 1.0);
    s.shading.cull = Cull::Back;
    cells.push(cell("mirrored", s));
    run("options", cells);
}

/// A mesh from raw triangles (normals +z unless given), one material.
fn raw_mesh(name: &str, positions: Vec<Vec3>, indices: Vec<u32>) -> Arc<Mesh> {
    let n = positions.len();
    let count = indices.len() as u32;
    Arc::new(Mesh {
        name: name.to_string(),
        normals: vec![Vec3::Z; n],
        colors: None,
        positions,
        indices,
        groups: vec![MaterialGroup { first: 0, count, material: None }],
        materials: Vec::new(),
        normal_source: NormalSource::File,
    })
}

/// A scene holding `mesh` with one material, an orthographic camera looking down −z that maps
/// [−1, 1]² onto a `size`×`size` image, and a point light close in front.
fn flat_scene(mesh: Arc<Mesh>, size: u32) -> Scene {
    let mut s = toml_scene(&format!(
        "[image]\nwidth = {size}\nheight = {size}\ncolor = \"linear\"\n\
         [camera]\nprojection = \"orthographic\"\nheight = 2\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nnear = 1\nfar = 5\n\
         [[lights]]\nkind = \"point\"\nposition = [0.3, -0.2, 0.4]\nintensity = 0.9\n\
         [[objects]]\nmesh = \"plane\"\n"
    ));
    s.objects = vec![Object { mesh, transform: Transform::default(), materials: vec![0].into() }];
    s
}

/// A `n`×`n` grid of quads over [−1, 1]², its vertices at `offset(i, j)`, with alternating
/// diagonals.
fn grid(n: usize, offset: impl Fn(usize, usize) -> Vec3) -> (Vec<Vec3>, Vec<u32>) {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push(offset(i, j));
        }
    }
    let mut indices = Vec::new();
    let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if (i + j) % 2 == 0 {
                indices.extend([a, b, c, a, c, d])
            } else {
                indices.extend([a, b, d, b, c, d])
            }
        }
    }
    (positions, indices)
}

#[test]
fn geometry() {
    let mut cells = Vec::new();
    // Shared edges through pixel centres: a 64-pixel image, vertices every 4.5 pixels on the
    // half-pixel lattice, so many edges pass exactly through pixel centres (fill-rule ties).
    let px = 2.0 / 64.0;
    let (p, i) = grid(12, |i, j| {
        Vec3::new(-1.0 + px * (4.5 * i as f32 + 3.5), -1.0 + px * (4.5 * j as f32 + 3.5), 0.0)
    });
    cells.push(cell("shared-edges-on-pixel-centres", flat_scene(raw_mesh("grid", p, i), 64)));
    // Jittered shared edges: watertight at arbitrary sub-pixel positions.
    let (p, i) = grid(9, |i, j| {
        let h = ((i * 7919 + j * 104729) % 97) as f32 / 97.0 - 0.5;
        let edge = i == 0 || j == 0 || i == 9 || j == 9;
        let jitter = if edge { 0.0 } else { 0.06 * h };
        Vec3::new(-0.9 + 0.2 * i as f32 + jitter, -0.9 + 0.2 * j as f32 - jitter, 0.0)
    });
    cells.push(cell("shared-edges-jittered", flat_scene(raw_mesh("jittered grid", p, i), 96)));
    // Sub-pixel triangles: 0.25 px quads.
    let (p, i) = grid(40, |i, j| Vec3::new(-0.15 + 0.0078 * i as f32, -0.1 + 0.0078 * j as f32, 0.0));
    cells.push(cell("sub-pixel-triangles", flat_scene(raw_mesh("fine grid", p, i), 64)));
    // Degenerate triangles: repeated and collinear vertices among good ones.
    let positions = vec![
        Vec3::new(-0.8, -0.8, 0.0),
        Vec3::new(0.8, -0.7, 0.0),
        Vec3::new(0.1, 0.9, 0.0),
        Vec3::new(-0.2, -0.2, 0.0),
        Vec3::new(0.2, 0.2, 0.0),
        Vec3::new(0.6, 0.6, 0.0),
    ];
    let indices = vec![0, 1, 2, 0, 0, 1, 3, 4, 5, 2, 2, 2, 3, 5, 4];
    cells.push(cell("degenerate-triangles", flat_scene(raw_mesh("degenerates", positions, indices), 48)));
    // Triangles much larger than the screen (and than the guard band): the floor seen from
    // just above it.
    let mut s = lit_scene(&light("point", "position = [1.5, 3, 2]\nintensity = 1.5"));
    s.objects[1].transform.scale = Vec3::splat(5000.0);
    *aim(&mut s).0 = Vec3::new(0.0, 0.05, 2.0);
    s.camera.near = 0.01;
    s.camera.far = 100.0;
    cells.push(cell("triangles-larger-than-the-screen", s));
    // The camera inside the bunny's bounding box: the near plane cuts the mesh.
    let mut s = mesh_scene("stanford-bunny.obj", 160, 120);
    let (center, radius) = s.bounding_sphere();
    let (eye, target) = aim(&mut s);
    (*eye, *target) = (center + Vec3::new(0.1, 0.05, 0.25) * radius, center);
    s.camera.near = 0.05 * radius;
    s.shading.two_sided = true;
    cells.push(cell("camera-inside-the-bounding-box", s));
    // Objects behind the camera: entirely (nothing drawn) and partly.
    let mut s = mesh_scene("sphere", 96, 72);
    let (eye, target) = aim(&mut s);
    let back = *eye + (*eye - *target);
    s.objects[0].transform.translate = back;
    cells.push(cell("object-behind-the-camera", s));
    let mut s = mesh_scene("cow.obj", 96, 72);
    let (eye, target) = aim(&mut s);
    *eye = *target + (*eye - *target) * 0.15;
    s.camera.near = 0.01;
    s.shading.two_sided = true;
    cells.push(cell("object-partly-behind-the-camera", s));
    run("geometry", cells);
}

/// The teapot on a floor, lit by the default rig (so the lights turn with the camera), seen
/// by `camera` (a `[camera]` table's keys); `z_up` turns the scene so that +z is up.
fn camera_scene(camera: &str, z_up: bool) -> Scene {
    let turn = if z_up { "rotate = [90, 0, 0]\n" } else { "" };
    let floor = if z_up { "[0, 0, 0]" } else { "[-90, 0, 0]" };
    toml_scene(&format!(
        "[image]\nwidth = 160\nheight = 120\ncolor = \"linear\"\n\
         [camera]\n{camera}\n\
         [materials.shiny]\npreset = \"plastic\"\ncolor = [0.9, 0.5, 0.3]\nshininess = 60\n\
         [[objects]]\nmesh = \"teapot.obj\"\nmaterial = \"shiny\"\nscale = 0.4\n{turn}\
         [[objects]]\nmesh = \"plane\"\nrotate = {floor}\nscale = 3\n"
    ))
}

#[test]
fn cameras() {
    use vkshade::camera::{Camera, Intrinsics, Projection};
    // OpenCV extrinsics of a camera at (0.8, 1.6, 4.2) looking at (0, 0.4, 0), with an
    // off-centre principal point and fx != fy, or orthographic: `[camera]` keys as
    // `Camera::to_toml` prints them.
    let (eye, target) = (Vec3::new(0.8, 1.6, 4.2), Vec3::new(0.0, 0.4, 0.0));
    let rt =
        Camera::look_at(Projection::Perspective { fov_y_degrees: 40.0 }, eye, target, Vec3::Y, 0.5, 20.0)
            .world_to_camera_opencv();
    let k = Intrinsics { fx: 190.0, fy: 150.0, cx: 70.3, cy: 68.9 };
    let opencv = Camera::from_opencv(k, rt, 0.5, 20.0);
    let keys = |c: Camera| c.to_toml().trim_start_matches("[camera]\n").to_string();
    let ortho_rt = keys(Camera { projection: Projection::Orthographic { height: 3.2 }, ..opencv });
    let opencv = keys(opencv);
    run(
        "cameras",
        vec![
            cell(
                "look-at",
                camera_scene(
                    "eye = [0.5, 1.5, 4.5]\ntarget = [0, 0.3, 0]\nup = [0.2, 1, 0]\nfov_y = 40",
                    false,
                ),
            ),
            cell(
                "orthographic",
                camera_scene(
                    "projection = \"orthographic\"\nheight = 3\neye = [-2, 2, 3]\ntarget = [0, 0.3, 0]",
                    false,
                ),
            ),
            cell("view-iso-z-up", camera_scene("view = \"iso\"\nup = \"+z\"", true)),
            cell("view-top-z-up", camera_scene("view = \"top\"\nup = \"+z\"", true)),
            cell("orbit", camera_scene("azimuth = 30\nelevation = 20\ndistance = 1.2", false)),
            cell("opencv-off-centre", camera_scene(&opencv, false)),
            cell("opencv-orthographic", camera_scene(&ortho_rt, false)),
            cell(
                "pinhole-orbit",
                camera_scene(
                    "intrinsics = { fx = 170, fy = 200, cx = 90.5, cy = 50.25 }\nazimuth = -60\nelevation = 35",
                    false,
                ),
            ),
        ],
    );
}

/// Spectral scenes: the products are integrated on the CPU and read by the same pipelines, so
/// the GPU is held to the reference's fast path bit for bit, as in RGB (tests/spectral.rs holds
/// that path to the equation evaluated per wavelength). Every kind of spectrum and light, some
/// terms off, 4 samples with sRGB, every pass, and the demo's RGB values upsampled.
#[test]
fn spectral() {
    let lights =
        || Scene::load(&common::data("scenes/spectral-lights.toml")).unwrap_or_else(|e| panic!("{e}"));
    let mut cells = vec![cell("lights-and-spectra", lights())];
    let mut s = lights();
    s.shading.terms =
        vkshade::shading::Terms { emissive: true, diffuse: true, ..vkshade::shading::Terms::NONE };
    cells.push(cell("emissive-diffuse-only", s));
    let mut s = lights();
    s.image.samples = 4;
    s.image.color = ColorEncoding::Srgb;
    cells.push(cell("msaa4-srgb", s));
    let mut c = cell("passes", lights());
    c.options.passes = vkshade::frame::Passes::all();
    cells.push(c);
    let mut demo = Scene::demo_sized(Some((160, 90)));
    demo.set_color_model(vkshade::shading::ColorModel::Spectral).unwrap();
    cells.push(cell("demo-upsampled", demo));
    run("spectral", cells);
}

#[test]
fn the_demo_scene() {
    run("demo", vec![cell("as-shipped", Scene::demo())]);
}

/// Every pass from the same draw, held to the reference's (bit for bit on lavapipe 22.3, IDs and
/// depth included): single-sample, 4 samples (terms and mask resolved, geometry and IDs picked
/// from the first covered sample), float colour, two-sided back faces, clipping, orthographic.
#[test]
fn passes() {
    let all = |name: &str, scene: Scene| {
        let mut c = cell(name, scene);
        c.options.passes = vkshade::frame::Passes::all();
        c
    };
    let base = || {
        lit_scene(&light(
            "point",
            "position = [1.2, 2.0, 1.8]\nintensity = 1.8\nattenuation = [1, 0.1, 0.05]",
        ))
    };
    let mut cells = vec![all("lit", base()), all("demo", Scene::demo())];
    let mut s = base();
    s.image.samples = 4;
    cells.push(all("msaa4", s));
    let mut c = all("float", base());
    c.options.format = PixelFormat::Rgba32Float;
    cells.push(c);
    let mut s = lit_scene(&light("point", "position = [0.8, -1.5, 1.0]\nintensity = 2"));
    let (eye, target) = aim(&mut s);
    (*eye, *target) = (Vec3::new(0.6, -2.0, 3.5), Vec3::new(0.0, 0.2, 0.0));
    s.shading.two_sided = true;
    cells.push(all("two-sided-from-below", s.clone()));
    s.image.samples = 4;
    cells.push(all("two-sided-from-below-msaa4", s));
    let mut s = mesh_scene("cow.obj", 96, 72);
    let (eye, target) = aim(&mut s);
    *eye = *target + (*eye - *target) * 0.15;
    s.camera.near = 0.01;
    s.shading.two_sided = true;
    cells.push(all("clipped", s));
    let mut s = base();
    s.camera.projection = vkshade::camera::Projection::Orthographic { height: 3.0 };
    cells.push(all("orthographic", s));
    // Only some passes: one group of attachments without the other.
    let mut c = cell("geometry-only", base());
    c.options.passes = vkshade::frame::Passes::parse_list("depth,object_id").unwrap();
    cells.push(c);
    let mut c = cell("terms-only", base());
    c.options.passes = vkshade::frame::Passes::parse_list("diffuse,specular").unwrap();
    cells.push(c);
    run("passes", cells);
}

/// `scene` with object `i`'s mesh given a colour per vertex that varies in every channel.
fn with_vertex_colors(mut scene: Scene, i: usize) -> Scene {
    let mut mesh = (*scene.objects[i].mesh).clone();
    let color = |p: Vec3| (0.5 * p + 0.5).clamp(Vec3::ZERO, Vec3::ONE) * Vec3::new(0.9, 0.7, 1.0);
    mesh.colors = Some(mesh.positions.iter().map(|&p| color(p)).collect());
    scene.objects[i].mesh = Arc::new(mesh);
    scene
}

/// Vertex colours replacing `k_d`, `k_a` (the default) or `k_e`: on the lit sphere, next to the
/// floor without colours (drawn by the same pipeline with none); with 4 samples; with the term
/// and ID passes; unlit; both uses in one scene; a coloured PLY file.
#[test]
fn vertex_colors() {
    use vkshade::shading::VertexColor;
    let lit = || {
        let s = lit_scene(&light(
            "point",
            "position = [1.2, 2.0, 1.8]\nintensity = 1.8\nattenuation = [1, 0.1, 0.05]",
        ));
        with_vertex_colors(s, 0)
    };
    let shiny =
        |s: &Scene| s.materials.iter().position(|m| m.name == "shiny").expect("the sphere's material");
    let using = |mut s: Scene, use_: VertexColor| {
        let i = shiny(&s);
        s.materials[i].vertex_color = use_;
        s
    };
    let mut cells = vec![cell("diffuse", lit()), cell("emissive", using(lit(), VertexColor::Emissive))];
    for (name, use_) in [("diffuse-msaa4", VertexColor::Diffuse), ("emissive-msaa4", VertexColor::Emissive)] {
        let mut s = using(lit(), use_);
        s.image.samples = 4;
        cells.push(cell(name, s));
    }
    for (name, use_) in [("diffuse-passes", VertexColor::Diffuse), ("emissive-passes", VertexColor::Emissive)]
    {
        let mut c = cell(name, using(lit(), use_));
        c.options.passes = vkshade::frame::Passes::all();
        cells.push(c);
    }
    let mut s = using(lit(), VertexColor::Emissive);
    s.shading.terms = vkshade::shading::Terms { emissive: true, ..vkshade::shading::Terms::NONE };
    cells.push(cell("unlit", s));
    // The floor coloured too, its colours replacing k_e, the sphere's k_d and k_a.
    let mut s = with_vertex_colors(lit(), 1);
    let floor = s.materials.iter().position(|m| m.name == "floor").unwrap();
    s.materials[floor].vertex_color = VertexColor::Emissive;
    s.shading.two_sided = true;
    cells.push(cell("both-uses-two-sided", s));
    let mut s = mesh_scene(common::data("ply/cube-colors.ply").to_str().unwrap(), 160, 120);
    s.image.samples = 4;
    cells.push(cell("ply-cube-msaa4", s));
    run("vertex-colors", cells);
}
