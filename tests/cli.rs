//! End-to-end tests of the `vkshade` binary: it renders what it is given, and bad input gets a
//! one-line error naming the file, line or key, a non-zero exit, no panic, and leaves an
//! existing output file untouched.

mod common;

use std::path::{Path, PathBuf};

use common::{stderr, vkshade};

/// Runs a successful render with validation on; returns the decoded PNG.
fn render_ok(args: &[&str], dir: &Path, out: &str) -> image::RgbaImage {
    let mut all = vec!["render", "--validate", "-o", out];
    all.extend_from_slice(args);
    let o = vkshade(&all, dir);
    assert!(o.status.success(), "vkshade {all:?} failed: {}", stderr(&o));
    assert!(!stderr(&o).contains("vulkan:"), "validation messages: {}", stderr(&o));
    image::open(dir.join(out)).expect("a readable PNG").to_rgba8()
}

#[test]
fn renders_the_demo_scene_with_no_input() {
    let dir = common::scratch("cli-demo");
    let img = render_ok(&[], &dir, "demo.png");
    assert_eq!(img.dimensions(), (960, 540));
    let distinct: std::collections::HashSet<_> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 1000, "a real picture, not a flat fill");
}

#[test]
fn renders_a_mesh_in_each_mode_at_the_requested_size() {
    let dir = common::scratch("cli-mesh");
    let bunny = common::data("meshes/stanford-bunny.obj");
    let bunny = bunny.to_str().unwrap();
    let mut images = Vec::new();
    for mode in ["faceted", "gouraud", "phong"] {
        let img =
            render_ok(&[bunny, "--mode", mode, "--size", "160x120", "--samples", "4"], &dir, "bunny.png");
        assert_eq!(img.dimensions(), (160, 120));
        images.push(img);
    }
    assert!(images[0] != images[1] && images[1] != images[2], "the modes differ");
}

#[test]
fn renders_a_scene_file_with_meshes_relative_to_it() {
    let dir = common::scratch("cli-scene");
    let sub = dir.join("scenes");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::copy(common::data("obj/two_materials.obj"), sub.join("two.obj")).unwrap();
    std::fs::copy(common::data("obj/two_materials.mtl"), sub.join("two_materials.mtl")).unwrap();
    std::fs::write(sub.join("s.toml"), "[image]\nwidth = 40\nheight = 20\n[[objects]]\nmesh = \"two.obj\"\n")
        .unwrap();
    let img = render_ok(&["scenes/s.toml"], &dir, "s.png");
    assert_eq!(img.dimensions(), (40, 20));
}

#[test]
fn exr_output_is_linear_and_unclamped() {
    let dir = common::scratch("cli-exr");
    std::fs::write(
        dir.join("bright.toml"),
        "[image]\nwidth = 9\nheight = 9\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n\
         [materials.hot]\nemissive = [2.5, 0.5, 0.25]\nambient = 0\ndiffuse = 0\nspecular = 0\n\
         [[objects]]\nmesh = \"plane\"\nmaterial = \"hot\"\nscale = 4\n",
    )
    .unwrap();
    let o = vkshade(&["render", "bright.toml", "-o", "bright.exr", "--validate"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(dir.join("bright.exr")).unwrap().to_rgba32f();
    assert_eq!(img.get_pixel(4, 4).0, [2.5, 0.5, 0.25, 1.0]);
}

#[test]
fn lists_devices_and_prints_the_demo_scene() {
    let dir = common::scratch("cli-devices");
    let o = vkshade(&["devices"], &dir);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("llvmpipe") && out.contains('*'), "{out}");
    let o = vkshade(&["demo-scene"], &dir);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(vkshade::scene::parse(&text, None).is_ok());
    // The annotated scene of docs/scene-files.md, comments and all, is what `demo-scene` prints.
    let readme = include_str!("../docs/scene-files.md");
    let marker = "(`vkshade demo-scene`):\n\n```toml\n";
    let start = readme.find(marker).expect("docs/scene-files.md shows the demo") + marker.len();
    let block = &readme[start..start + readme[start..].find("```\n").unwrap()];
    assert!(text.ends_with(block), "docs/scene-files.md's demo block differs from `vkshade demo-scene`");
    assert!(block.contains("# default 800"), "the printed scene carries its defaults");
}

#[test]
fn the_version_names_the_shader_compiler() {
    let dir = common::scratch("cli-version");
    let o = vkshade(&["--version"], &dir);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out.lines().find(|l| l.starts_with("shaders compiled by ")).unwrap_or_else(|| panic!("{out}"));
    // The default build links the shaderc crate; `--no-default-features` uses glslc.
    let expected = if cfg!(feature = "shaderc") { "the shaderc crate (" } else { "glslc (" };
    assert!(line.contains(expected), "{line}");
}

#[test]
fn the_bench_runs_small_with_its_batch_section() {
    // What CI can afford: one run of each stage, a tiny frame, three views in the batch.
    let dir = common::scratch("cli-bench");
    let args =
        ["bench", "sphere", "--size", "64x48", "--runs", "1", "--mode", "faceted", "--batch-views", "3"];
    let o = vkshade(&args, &dir);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}\n{out}", stderr(&o));
    for needle in
        ["faceted:", "batch: 3 orbit views at 64x48", "3 processes, one view each", "speed-up over 3"]
    {
        assert!(out.contains(needle), "no `{needle}` in:\n{out}");
    }
}

// ---- bad input -------------------------------------------------------------------------

/// Runs `render` with `args` over an existing `out.png`, expects failure with one line
/// containing every `needle`, and checks the output file is untouched and no temp file left.
fn fails(dir: &Path, args: &[&str], needles: &[&str]) {
    fails_with_env(dir, args, needles, &[]);
}

fn fails_with_env(dir: &Path, args: &[&str], needles: &[&str], env: &[(&str, &str)]) {
    let out = dir.join("out.png");
    std::fs::write(&out, b"precious").unwrap();
    let mut all = vec!["render", "-o", "out.png"];
    all.extend_from_slice(args);
    let mut cmd = common::vkshade_command(&all, dir);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().unwrap();
    common::assert_one_error(&o, &format!("vkshade {all:?}"), true, needles);
    assert_eq!(std::fs::read(&out).unwrap(), b"precious", "the existing output is untouched");
    let leftovers: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// A scratch dir holding `scene.toml` with `text`.
fn with_scene(name: &str, text: &str) -> PathBuf {
    let dir = common::scratch(name);
    std::fs::write(dir.join("scene.toml"), text).unwrap();
    dir
}

const OBJECT: &str = "[[objects]]\nmesh = \"sphere\"\n";

#[test]
fn missing_scene_file() {
    let dir = common::scratch("bad-missing");
    // The same words as a missing mesh (below).
    fails(&dir, &["nope.toml"], &["nope.toml: cannot read: no such file"]);
}

#[test]
fn an_output_directory_that_cannot_be_made_is_named_before_rendering() {
    let dir = common::scratch("bad-out-dir");
    std::fs::write(dir.join("file"), "in the way").unwrap();
    let needle = "cannot create the output directory `file`: a file of that name (or above it) is in the way";
    for args in
        [&["render", "sphere", "-o", "file/x.png"][..], &["render", "sphere", "--cpu", "-o", "file/x.png"]]
    {
        let o = vkshade(args, &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(needle), "{err}");
        assert_eq!(err.lines().filter(|l| l.starts_with("error")).count(), 1, "one line: {err}");
    }
}

#[test]
fn an_interrupted_write_leaves_neither_a_temporary_file_nor_a_broken_output() {
    let dir = common::scratch("interrupted-write");
    std::fs::write(dir.join("big.exr"), b"the previous output").unwrap();
    let mut child =
        common::vkshade_command(&["render", "sphere", "--cpu", "--size", "3000x3000", "-o", "big.exr"], &dir)
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
    // SIGINT as soon as the temporary file of the write exists (the render before it takes a
    // second or two; the EXR write itself most of a second).
    let temp = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .any(|e| e.file_name().to_string_lossy().starts_with(".vkshade-"))
    };
    let start = std::time::Instant::now();
    while !temp() && child.try_wait().unwrap().is_none() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_micros(200));
    }
    let sent =
        std::process::Command::new("sh").args(["-c", &format!("kill -INT {}", child.id())]).status().unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["big.exr"], "nothing left behind");
    let bytes = std::fs::read(dir.join("big.exr")).unwrap();
    // Either the write was cut short (exit 130, the old file intact) or it had just finished.
    if status.code() == Some(130) {
        assert_eq!(bytes, b"the previous output");
    } else {
        assert!(status.success() && bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]), "{status}: a whole EXR");
    }
}

#[test]
fn a_tampered_pipeline_cache_is_not_trusted_and_is_rewritten() {
    let dir = common::scratch("cache-tampered");
    let render =
        || assert!(vkshade(&["render", "sphere", "--size", "16x16", "-o", "a.png"], &dir).status.success());
    render();
    let cache_file =
        || std::fs::read_dir(dir.join("cache")).unwrap().flatten().next().expect("a cache file").path();
    let good = std::fs::read(cache_file()).unwrap();
    assert!(good.starts_with(b"vkshpc01"), "vkshade's own header");
    let mut padded = good.clone();
    padded.extend_from_slice(&[0xa5; 1 << 20]);
    std::fs::write(cache_file(), &padded).unwrap();
    render();
    assert_eq!(std::fs::read(cache_file()).unwrap(), good, "rewritten, garbage gone");
}

#[test]
fn a_job_of_too_many_frames_is_refused_before_anything_is_made() {
    let dir = common::scratch("bad-too-many-frames");
    fails(&dir, &["sphere", "--orbit", "4294967295"], &["orbit.count must be in 1..=1000000"]);
    let shininess: Vec<String> = (1..=501).map(|v| v.to_string()).collect();
    let sweep = format!("materials.default.shininess={}", shininess.join(","));
    let modes = "shading.interpolation=faceted,gouraud";
    let args = ["sphere", "--orbit", "1000", "--sweep", modes, "--sweep", &sweep];
    // `fails` checks that nothing was written.
    fails(&dir, &args, &["a job of 1000 × 2 × 501 frames is more than the 1000000 one job renders"]);
}

#[test]
fn an_image_that_would_be_all_background_is_a_warning_and_with_strict_an_error() {
    let dir = common::scratch("all-background");
    std::fs::write(dir.join("flat.obj"), "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap();
    let o = vkshade(&["render", "flat.obj", "--size", "16x16", "-o", "a.png"], &dir);
    assert!(
        o.status.success()
            && stderr(&o).contains("warning: the image will be all background: every triangle has zero area"),
        "{}",
        stderr(&o)
    );
    let behind =
        ["render", "sphere", "--eye", "0,0,5", "--target", "0,0,10", "--size", "16x16", "-o", "b.png"];
    let o = vkshade(&behind, &dir);
    assert!(
        o.status.success() && stderr(&o).contains("every triangle is outside the view"),
        "{}",
        stderr(&o)
    );
    let mut strict = behind.to_vec();
    strict.push("--strict");
    assert_eq!(vkshade(&strict, &dir).status.code(), Some(1));
    let o = vkshade(&["render", "sphere", "--size", "16x16", "-o", "c.png"], &dir);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn a_cpu_render_larger_than_memory_is_refused_up_front() {
    let dir = common::scratch("bad-cpu-memory");
    fails(
        &dir,
        &["sphere", "--cpu", "--size", "60000x60000"],
        &["--cpu: the CPU reference would need about", "MiB are available"],
    );
    fails(
        &dir,
        &["sphere", "--cpu", "--size", "100000x100000"],
        &["--cpu: a 100000x100000 image", "2^32 samples"],
    );
}

#[test]
fn compare_refuses_float_images() {
    let dir = common::scratch("bad-compare-exr");
    assert!(vkshade(&["render", "sphere", "--size", "16x16", "-o", "a.exr"], &dir).status.success());
    let o = vkshade(&["compare", "a.exr", "a.exr"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("a.exr: compare judges 8-bit images (PNG)"), "{err}");
}

#[test]
fn a_missing_material_with_none_defined_says_so() {
    let dir = with_scene("bad-no-materials", "[[objects]]\nmesh = \"sphere\"\nmaterial = \"gold\"\n");
    fails(
        &dir,
        &["scene.toml"],
        &["objects[0].material: no material `gold`: the scene defines no [materials]"],
    );
}

#[test]
fn missing_mesh_file() {
    let dir = common::scratch("bad-missing-mesh");
    fails(&dir, &["nope.obj"], &["nope.obj: cannot read: no such file"]);
    std::fs::write(dir.join("scene.toml"), "[[objects]]\nmesh = \"gone.obj\"\n").unwrap();
    fails(&dir, &["scene.toml"], &["scene.toml:2:8", "objects[0].mesh", "gone.obj"]);
}

#[test]
fn unreadable_file() {
    let dir = common::scratch("bad-unreadable");
    std::fs::create_dir_all(dir.join("dir.toml")).unwrap();
    fails(&dir, &["dir.toml"], &["dir.toml"]);
}

#[test]
fn malformed_obj() {
    let dir = common::scratch("bad-obj");
    std::fs::write(dir.join("m.obj"), "v 0 0 0\nv 1 0 0\nv 0 one 0\nf 1 2 3\n").unwrap();
    fails(&dir, &["m.obj"], &["m.obj:3"]);
}

#[test]
fn out_of_range_face_index() {
    let dir = common::scratch("bad-face");
    std::fs::write(dir.join("m.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n").unwrap();
    fails(&dir, &["m.obj"], &["m.obj:5", "9"]);
}

#[test]
fn empty_mesh() {
    let dir = common::scratch("bad-empty");
    std::fs::write(dir.join("m.obj"), "# nothing\nv 0 0 0\n").unwrap();
    fails(&dir, &["m.obj"], &["m.obj", "no triangles"]);
}

#[test]
fn malformed_mtl_and_the_single_value_kd_that_tobj_panics_on() {
    let dir = common::scratch("bad-mtl");
    std::fs::write(dir.join("m.obj"), "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n")
        .unwrap();
    std::fs::write(dir.join("m.mtl"), "newmtl a\nKd 0.5\n").unwrap();
    let o = vkshade(&["render", "m.obj", "-o", "ok.png", "--size", "8x8"], &dir);
    assert!(o.status.success(), "Kd 0.5 is legal MTL: {}", stderr(&o));
    std::fs::write(dir.join("m.mtl"), "newmtl a\nKd spectral file.rfl\n").unwrap();
    fails(&dir, &["m.obj"], &["m.mtl:2"]);
}

#[test]
fn toml_syntax_error_names_line_and_column() {
    let dir = with_scene("bad-syntax", "[image]\nwidth = = 3\n");
    fails(&dir, &["scene.toml"], &["scene.toml:2:"]);
}

#[test]
fn toml_type_error_names_line_and_column() {
    let dir = with_scene("bad-type", &format!("[image]\nwidth = \"big\"\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:2:9", "string"]);
}

#[test]
fn unknown_key_is_an_error() {
    let dir = with_scene("bad-key", &format!("[image]\nwidht = 3\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:2:1", "widht"]);
    let dir = with_scene(
        "bad-key-light",
        &format!("[[lights]]\nkind = \"point\"\nposition = [0, 1, 0]\ncolour = 1\n{OBJECT}"),
    );
    fails(&dir, &["scene.toml"], &["scene.toml:4:", "colour"]);
}

#[test]
fn nan_and_infinity_are_rejected() {
    let dir = with_scene("bad-nan", &format!("[materials.m]\nshininess = nan\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:2:13", "materials.m.shininess"]);
    let dir =
        with_scene("bad-inf", &format!("[[lights]]\nkind = \"point\"\nposition = [0, inf, 0]\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:3:12", "lights[0].position", "finite"]);
}

#[test]
fn negative_shininess() {
    let dir = with_scene("bad-shininess", &format!("[materials.m]\nshininess = -4\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:2:13", "materials.m.shininess", ">= 0"]);
}

#[test]
fn cutoff_outside_0_to_90() {
    let dir = with_scene(
        "bad-cutoff",
        &format!(
            "[[lights]]\nkind = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ncutoff = 120\n{OBJECT}"
        ),
    );
    fails(&dir, &["scene.toml"], &["scene.toml:5:10", "lights[0].cutoff", "0..=90"]);
}

#[test]
fn attenuation_zero_or_negative_at_some_distance() {
    // Zero at d = 0; zero at d = 2; negative around d = 1.5.
    for (att, needle) in [("[0, 0, 1]", "d = 0"), ("[1, -0.5, 0]", "zero at d = 2"), ("[1, -3, 1]", "is -")] {
        let dir = with_scene(
            "bad-attenuation",
            &format!("[[lights]]\nkind = \"point\"\nposition = [0, 2, 0]\nattenuation = {att}\n{OBJECT}"),
        );
        fails(&dir, &["scene.toml"], &["scene.toml:4:15", "lights[0].attenuation", needle]);
    }
}

#[test]
fn zero_length_direction() {
    let dir = with_scene(
        "bad-direction",
        &format!("[[lights]]\nkind = \"directional\"\ndirection = [0, 0, 0]\n{OBJECT}"),
    );
    fails(&dir, &["scene.toml"], &["scene.toml:3:13", "lights[0].direction", "zero-length"]);
}

#[test]
fn eye_equal_to_target() {
    let dir = with_scene("bad-eye", &format!("[camera]\neye = [1, 2, 3]\ntarget = [1, 2, 3]\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:2:7", "camera.eye", "same point"]);
}

#[test]
fn zero_width_or_height() {
    let dir = with_scene("bad-zero", &format!("[image]\nheight = 0\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:2:10", "image.height", "at least 1"]);
    fails(&dir, &["sphere", "--size", "0x10"], &["--size", "width must be at least 1"]);
}

#[test]
fn size_above_the_devices_max_image_dimension() {
    let dir = common::scratch("bad-size");
    fails(&dir, &["sphere", "--size", "20000x100"], &["--size", "20000x100", "16384", "maxImageDimension2D"]);
}

#[test]
fn size_above_the_devices_memory() {
    let dir = common::scratch("bad-memory");
    fails(
        &dir,
        &["sphere", "--size", "16384x16384", "--samples", "4"],
        &["out of device memory", "16384x16384", "MiB", "--samples 1"],
    );
}

#[test]
fn light_products_above_the_devices_storage_buffer_range() {
    // 150 materials × 20,000 lights × 48 bytes = 137 MiB of light products, over lavapipe's
    // (and many GPUs') 128 MiB maxStorageBufferRange: vkshade's error, not the driver's.
    let dir = common::scratch("bad-light-products");
    let mut scene = String::from("[image]\nwidth = 16\nheight = 16\n");
    for m in 0..150 {
        scene +=
            &format!("[[objects]]\nmesh = \"cube\"\nmaterial = \"m{m}\"\n[materials.m{m}]\ndiffuse = 0.5\n");
    }
    for i in 0..20_000 {
        scene += &format!("[[lights]]\nkind = \"point\"\nposition = [{}, 3, 4]\nintensity = 0.001\n", i % 7);
    }
    std::fs::write(dir.join("many.toml"), scene).unwrap();
    fails(
        &dir,
        &["many.toml"],
        &["150 material row(s) × 20000 light(s)", "maxStorageBufferRange", "fewer lights"],
    );
}

#[test]
fn no_vulkan_loader() {
    let dir = common::scratch("bad-loader");
    let env = [("VKSHADE_VULKAN_LOADER", "/nonexistent/libvulkan.so.1")];
    fails_with_env(
        &dir,
        &["sphere"],
        &["no Vulkan loader", "apt-get install mesa-vulkan-drivers libvulkan1"],
        &env,
    );
}

#[test]
fn no_vulkan_driver() {
    let dir = common::scratch("bad-driver");
    let none = dir.join("none.json");
    let none = none.to_str().unwrap();
    let env = [("VK_ICD_FILENAMES", none), ("VK_DRIVER_FILES", none)];
    fails_with_env(
        &dir,
        &["sphere"],
        &["no Vulkan device", "apt-get install mesa-vulkan-drivers libvulkan1"],
        &env,
    );
}

#[test]
fn unknown_device_selector() {
    let dir = common::scratch("bad-device");
    // The library names no flag; the binary adds the ones that choose the device.
    fails(&dir, &["sphere", "--device", "voodoo"], &["voodoo", "llvmpipe", "(--device, or VKSHADE_DEVICE)"]);
}

#[test]
fn unknown_output_type() {
    let dir = common::scratch("bad-ext");
    let o = vkshade(&["render", "-o", "out.jpg"], &dir);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("out.jpg: unsupported output type"), "{}", stderr(&o));
}

#[test]
fn unknown_input_type() {
    let dir = common::scratch("bad-input");
    fails(&dir, &["model.fbx"], &["model.fbx", "not a scene"]);
}

#[test]
fn attenuation_on_a_directional_light_is_a_warning_and_an_error_with_strict() {
    let dir = with_scene(
        "warn-directional-attenuation",
        &format!(
            "[[lights]]\nkind = \"directional\"\ndirection = [0, -1, 0]\nattenuation = [1, 0.5, 0]\n{OBJECT}"
        ),
    );
    let o = vkshade(&["render", "scene.toml", "-o", "ok.png", "--size", "8x8"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: scene.toml:4:15: lights[0].attenuation: has no effect"),
        "{}",
        stderr(&o)
    );
    fails(&dir, &["scene.toml", "--strict"], &["--strict"]);
}

#[test]
fn cpu_render_matches_the_device_and_check_writes_its_images() {
    let dir = common::scratch("cli-cpu-check");
    let gpu = render_ok(&["sphere", "--size", "48x36", "--mode", "gouraud"], &dir, "gpu.png");
    let o = vkshade(
        &["render", "sphere", "--size", "48x36", "--mode", "gouraud", "--cpu", "-o", "cpu.png"],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cpu = image::open(dir.join("cpu.png")).unwrap().to_rgba8();
    assert_eq!(cpu, gpu, "the reference reproduces lavapipe bit for bit");
    let o = vkshade(
        &[
            "check",
            "sphere",
            "--size",
            "48x36",
            "--mode",
            "faceted",
            "--mode",
            "phong",
            "--out",
            "chk",
            "--validate",
        ],
        &dir,
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    assert!(out.contains("Faceted: PASS") && out.contains("Phong: PASS"), "{out}");
    for mode in ["faceted", "phong"] {
        for what in ["expected", "actual", "diff"] {
            assert!(dir.join(format!("chk/sphere-{mode}-{what}.png")).is_file(), "{mode} {what}");
        }
    }
}

#[test]
fn compare_passes_equal_images_and_fails_different_ones() {
    let dir = common::scratch("cli-compare");
    render_ok(&["sphere", "--size", "40x30", "--mode", "phong"], &dir, "phong.png");
    render_ok(&["sphere", "--size", "40x30", "--mode", "gouraud"], &dir, "gouraud.png");
    let o = vkshade(&["compare", "phong.png", "phong.png", "--gate", "exact"], &dir);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("PASS"), "{}", stderr(&o));
    let o = vkshade(&["compare", "phong.png", "gouraud.png", "--diff", "heat.png"], &dir);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("images differ beyond the phong gate"), "{}", stderr(&o));
    // Only the gate's name is lower-cased, not the bounds (`|Δ|`, `LSB`).
    assert!(stderr(&o).contains(" LSB (allowed ") && !stderr(&o).contains("lsb"), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("max "), "metrics are printed");
    assert_eq!(image::open(dir.join("heat.png")).unwrap().to_rgba8().dimensions(), (40, 30));
    render_ok(&["sphere", "--size", "20x30"], &dir, "small.png");
    let o = vkshade(&["compare", "phong.png", "small.png"], &dir);
    assert!(stderr(&o).contains("small.png: is 20x30, but the expected image is 40x30"), "{}", stderr(&o));
}

#[test]
fn bad_camera_keys_name_the_key() {
    let rt = "world_to_camera = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5]]";
    let k = "intrinsics = { fx = 10, fy = 800, cx = 1, cy = 1 }";
    let cases = [
        // Intrinsics: focal lengths > 0, everything finite.
        (
            "intrinsics = { fx = 0, fy = 800, cx = 1, cy = 1 }".to_string(),
            vec!["2:21", "camera.intrinsics.fx", "> 0"],
        ),
        (
            "intrinsics = { fx = 10, fy = 800, cx = 1, cy = nan }".into(),
            vec!["2:48", "camera.intrinsics.cy", "finite"],
        ),
        // Extrinsics: a rotation, within the stated tolerance, and not a reflection.
        (
            "world_to_camera = [[1, 0, 0, 0], [0, 1, 0.1, 0], [0, 0, 1, 5]]".into(),
            vec!["2:19", "camera.world_to_camera", "not orthonormal", "1e-4"],
        ),
        (
            "world_to_camera = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 5]]".into(),
            vec!["2:19", "camera.world_to_camera", "reflection"],
        ),
        // Wrong shapes.
        (
            "world_to_camera = [[1, 0, 0, 0], [0, 1, 0, 0]]".into(),
            vec!["2:19", "world_to_camera as 3 rows of 4"],
        ),
        (
            "world_to_camera = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]".into(),
            vec!["2:20", "world_to_camera as 3 rows of 4"],
        ),
        ("up = [0, 1]".into(), vec!["2:6", "up as a vector [x, y, z] or an axis name"]),
        // Forms that conflict.
        (format!("fov_y = 40\n{k}"), vec!["2:9", "camera.fov_y", "intrinsics"]),
        (format!("projection = \"orthographic\"\n{k}"), vec!["3:14", "camera.intrinsics", "orthographic"]),
        (format!("eye = [0, 0, 5]\n{rt}"), vec!["3:19", "camera.world_to_camera", "`eye`"]),
        ("eye = [0, 0, 5]\nview = \"top\"".into(), vec!["3:8", "camera.view", "`eye`"]),
        ("view = \"top\"\nazimuth = 30".into(), vec!["3:11", "camera.azimuth", "`view`"]),
        (format!("{rt}\nup = \"+z\""), vec!["3:6", "camera.up", "orientation"]),
        ("view = \"iso\"\nup = [0, 0, 1]".into(), vec!["3:6", "camera.up", "axis"]),
        ("eye = [0, 0, 5]\ndistance = 2".into(), vec!["3:12", "camera.distance", "eye is given"]),
        // Unknown names, values out of range.
        ("view = \"sideways\"".into(), vec!["2:8", "unknown view `sideways`", "iso"]),
        ("up = \"upwards\"".into(), vec!["2:6", "unknown up axis `upwards`", "+z"]),
        ("azimuth = 10\nelevation = 95".into(), vec!["3:13", "camera.elevation", "-90..=90"]),
        ("view = \"iso\"\ndistance = 0".into(), vec!["3:12", "camera.distance", "positive"]),
        ("view = \"iso\"\ndistance = -1".into(), vec!["3:12", "camera.distance", "positive"]),
    ];
    for (keys, needles) in cases {
        let dir = with_scene("bad-camera", &format!("[camera]\n{keys}\n{OBJECT}"));
        let needles: Vec<String> = needles
            .iter()
            .map(|n| if n.contains(':') { format!("scene.toml:{n}") } else { n.to_string() })
            .collect();
        fails(&dir, &["scene.toml"], &needles.iter().map(String::as_str).collect::<Vec<_>>());
    }
}

#[test]
fn bad_spectra_name_file_line_and_key() {
    let spectral = "[shading]\ncolor_model = \"spectral\"\n";
    let light = |intensity: &str| {
        format!("[[lights]]\nkind = \"directional\"\ndirection = [0, 0, -1]\nintensity = {intensity}\n")
    };
    let material = |diffuse: &str| {
        format!("[materials.m]\ndiffuse = {diffuse}\n[[objects]]\nmesh = \"sphere\"\nmaterial = \"m\"\n")
    };
    let cases = [
        // A spectrum where the scene is RGB.
        (
            format!("{}{OBJECT}", light("{ illuminant = \"A\", scale = 0.8 }")),
            vec!["scene.toml:4:13", "lights[0].intensity", "needs `[shading] color_model = \"spectral\"`"],
        ),
        // Wavelengths not increasing, a negative value, too few samples.
        (
            format!("{spectral}{}", material("{ spectrum = [[400, 0.5], [380, 0.5]] }")),
            vec!["scene.toml:4:37", "materials.m.diffuse.spectrum[1]", "does not increase"],
        ),
        (
            format!("{spectral}{}", material("{ spectrum = [[400, 0.5], [500, -0.1]] }")),
            vec![
                "scene.toml:4:37",
                "materials.m.diffuse.spectrum[1]",
                "value -0.1 is not a finite number >= 0",
            ],
        ),
        (
            format!("{spectral}{}", material("{ spectrum = [[400, 0.5]] }")),
            vec!["scene.toml:4:24", "materials.m.diffuse.spectrum", "at least 2"],
        ),
        // Unknown names, and a kind where it does not belong.
        (
            format!("{spectral}{}{OBJECT}", light("{ illuminant = \"D66\" }")),
            vec!["scene.toml:6:28", "lights[0].intensity.illuminant", "unknown illuminant `D66`; known: D65"],
        ),
        (
            format!("{spectral}{}", material("{ colorchecker = \"teal\" }")),
            vec![
                "scene.toml:4:28",
                "materials.m.diffuse.colorchecker",
                "unknown ColorChecker patch `teal`; known: dark skin",
            ],
        ),
        (
            format!("{spectral}{}", material("{ blackbody = 3000 }")),
            vec!["materials.m.diffuse.blackbody", "describes a light"],
        ),
        (
            format!("{spectral}{}{OBJECT}", light("{ blackbody = 100 }")),
            vec!["lights[0].intensity.blackbody", "outside 1000..=40000 K"],
        ),
        (
            format!("{spectral}{}{OBJECT}", light("{ illuminat = \"A\" }")),
            vec!["scene.toml:6", "unknown field `illuminat`"],
        ),
        // Vertex colours a spectral scene would have to use.
        (
            format!("{spectral}[[objects]]\nmesh = \"{}\"\n", common::data("ply/cube-colors.ply").display()),
            vec!["objects[0].mesh", "has vertex colours", "vertex_color = \"ignore\""],
        ),
    ];
    for (text, needles) in cases {
        let dir = with_scene("bad-spectra", &text);
        fails(&dir, &["scene.toml"], &needles);
    }
    // A sweep of a spectrum over an RGB scene, and of a bad one over a spectral scene.
    let dir = with_scene("bad-spectra-sweep", &format!("{}{OBJECT}", light("1")));
    fails(
        &dir,
        &["scene.toml", "--sweep", "lights[0].intensity={ illuminant = \"A\" },1"],
        &["needs `[shading] color_model = \"spectral\"`"],
    );
    let dir = with_scene("bad-spectra-sweep", &format!("{spectral}{}{OBJECT}", light("1")));
    fails(
        &dir,
        &["scene.toml", "--sweep", "lights[0].intensity={ illuminant = \"E\" },{ illuminant = \"X\" }"],
        &["unknown illuminant `X`"],
    );
}

#[test]
fn every_camera_form_renders() {
    let dir = common::scratch("cli-cameras");
    for keys in [
        "view = \"iso\"\nup = \"+z\"",
        "view = \"top\"",
        "azimuth = 30\nelevation = 20\ndistance = 1.2",
        "intrinsics = { fx = 20, fy = 24, cx = 8, cy = 7 }\nworld_to_camera = [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 4]]",
        "projection = \"orthographic\"\nview = \"right\"",
    ] {
        std::fs::write(
            dir.join("scene.toml"),
            format!("[image]\nwidth = 16\nheight = 12\n[camera]\n{keys}\n{OBJECT}"),
        )
        .unwrap();
        let img = render_ok(&["scene.toml"], &dir, "out.png");
        let distinct: std::collections::HashSet<_> = img.pixels().map(|p| p.0).collect();
        assert!(distinct.len() > 3, "{keys}: the sphere is in view");
    }
}

// ---- render passes -------------------------------------------------------------------------

/// The channels of an EXR file: name and whether it holds UINT samples.
fn exr_channels(path: &Path) -> Vec<(String, bool)> {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).expect("a readable EXR");
    let layer = &image.layer_data[0];
    layer
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), matches!(c.sample_data, FlatSamples::U32(_))))
        .collect()
}

#[test]
fn all_passes_go_to_one_multilayer_exr() {
    let dir = common::scratch("cli-passes-exr");
    let o = vkshade(&["render", "--validate", "-o", "all.exr", "--passes", "all", "--size", "96x64"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let channels = exr_channels(&dir.join("all.exr"));
    let names: Vec<&str> = channels.iter().map(|(n, _)| n.as_str()).collect();
    for want in
        ["R", "G", "B", "A", "depth.Z", "distance.Z", "normal.X", "position.Z", "object_id.X", "mask.X"]
    {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    for want in ["emissive.R", "ambient.G", "diffuse.B", "specular.R", "material_id.X"] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    let uint: Vec<&str> = channels.iter().filter(|(_, u)| *u).map(|(n, _)| n.as_str()).collect();
    assert_eq!(uint, ["material_id.X", "object_id.X"], "the IDs are UINT channels, the rest float");
}

/// The shape and dtype of a `.npy` file, and its data bytes.
fn npy(path: &Path) -> (String, Vec<usize>, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00", "npy v1.0 magic");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    let dtype = header.split("'descr': '").nth(1).unwrap().split('\'').next().unwrap().to_string();
    let shape = header.split("'shape': (").nth(1).unwrap().split(')').next().unwrap();
    let shape =
        shape.split(',').filter(|s| !s.trim().is_empty()).map(|s| s.trim().parse().unwrap()).collect();
    (dtype, shape, bytes[10 + len..].to_vec())
}

#[test]
fn a_pass_template_writes_one_npy_per_pass() {
    let dir = common::scratch("cli-passes-npy");
    let args = ["render", "--validate", "-o", "out/{pass}.npy", "--passes", "color,depth,normal,object_id"];
    let o = vkshade(&[&args[..], &["--size", "48x32", "--samples", "4"]].concat(), &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let (dtype, shape, data) = npy(&dir.join("out/depth.npy"));
    assert_eq!((dtype.as_str(), shape.as_slice()), ("<f4", &[32, 48][..]));
    let depth: Vec<f32> = data.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
    assert!(depth.iter().any(|d| d.is_infinite()) && depth.iter().any(|d| d.is_finite() && *d > 0.0));
    let (dtype, shape, _) = npy(&dir.join("out/normal.npy"));
    assert_eq!((dtype.as_str(), shape.as_slice()), ("<f4", &[32, 48, 3][..]));
    let (dtype, shape, data) = npy(&dir.join("out/object_id.npy"));
    assert_eq!((dtype.as_str(), shape.as_slice()), ("<u4", &[32, 48][..]));
    let ids: std::collections::BTreeSet<u32> =
        data.chunks_exact(4).map(|b| u32::from_le_bytes(b.try_into().unwrap())).collect();
    assert!(ids.contains(&0) && ids.len() >= 3, "background and several objects, never blended: {ids:?}");
    assert!(ids.iter().all(|&id| id <= 4), "the demo has four objects: {ids:?}");
    let (_, shape, _) = npy(&dir.join("out/color.npy"));
    assert_eq!(shape, [32, 48, 4], "colour as linear float RGBA");
}

#[test]
fn png_passes_are_16_bit_for_normals_and_ids_with_a_preview() {
    let dir = common::scratch("cli-passes-png");
    let args = ["render", "--validate", "-o", "{pass}.png", "--passes", "color,normal,object_id,mask"];
    let o = vkshade(&[&args[..], &["--size", "48x32", "--id-preview"]].concat(), &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let info = |name: &str| {
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(dir.join(name)).unwrap()));
        let reader = decoder.read_info().unwrap();
        let i = reader.info();
        (i.color_type, i.bit_depth)
    };
    use png::{BitDepth, ColorType};
    assert_eq!(info("color.png"), (ColorType::Rgba, BitDepth::Eight));
    assert_eq!(info("normal.png"), (ColorType::Rgb, BitDepth::Sixteen));
    assert_eq!(info("object_id.png"), (ColorType::Grayscale, BitDepth::Sixteen));
    assert_eq!(info("mask.png"), (ColorType::Grayscale, BitDepth::Sixteen));
    let preview = image::open(dir.join("object_id-preview.png")).unwrap().to_rgba8();
    assert_eq!(preview.dimensions(), (48, 32));
    assert_eq!(preview.get_pixel(0, 0).0, [0, 0, 0, 255], "background is black in the preview");
}

#[test]
fn scene_file_passes_and_the_manifest_lists_every_file() {
    let text = format!(
        "[image]\nwidth = 32\nheight = 24\n{OBJECT}[views]\nnamed = [\"front\", \"top\"]\n[output]\npath = \
         \"f/{{view}}-{{pass}}.npy\"\npasses = [\"depth\", \"object_id\"]\nmanifest = \"f/manifest.jsonl\"\n"
    );
    let dir = with_scene("cli-passes-scene", &text);
    let o = vkshade(&["render", "--validate", "scene.toml", "--quiet"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["0-depth.npy", "0-object_id.npy", "1-depth.npy", "1-object_id.npy"] {
        assert!(dir.join("f").join(f).exists(), "{f}");
    }
    let manifest = std::fs::read_to_string(dir.join("f/manifest.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = manifest.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    // Lines come in the order frames finish, which encoders may swap.
    let first = lines.iter().find(|l| l["frame"] == 0).expect("frame 0 is listed");
    assert_eq!(first["files"], serde_json::json!(["0-depth.npy", "0-object_id.npy"]));
    // Resuming finds every file and renders nothing.
    let o = vkshade(&["render", "scene.toml", "--resume"], &dir);
    assert!(o.status.success() && stderr(&o).contains("skipped 2"), "{}", stderr(&o));
}

#[test]
fn passes_that_cannot_go_where_asked_are_refused_before_rendering() {
    let dir = common::scratch("cli-passes-bad");
    fails(&dir, &["--passes", "color,depth"], &["out.png", "{pass}", "color,depth"]);
    fails(&dir, &["--passes", "object_id,color"], &["cannot share one .png"]);
    fails(&dir, &["--passes", "colour"], &["--passes", "unknown pass `colour`"]);
    fails(&dir, &["--passes", "depth,depth"], &["--passes", "twice"]);
    fails(&dir, &["--passes", "color", "--id-preview"], &["needs the object_id or material_id pass"]);
    // {pass} given, but a PNG cannot hold a metric pass: nothing is written.
    let o = vkshade(&["render", "-o", "p/{pass}.png", "--passes", "color,depth"], &dir);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("the depth pass holds metric floats"), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(!dir.join("p").exists(), "nothing written");
    let scene = with_scene("cli-passes-bad-file", &format!("{OBJECT}[output]\npasses = [\"normals\"]\n"));
    fails(&scene, &["scene.toml"], &["scene.toml:4", "output.passes", "unknown pass `normals`"]);
}

#[test]
fn the_cpu_reference_writes_the_same_pass_files_byte_for_byte() {
    let dir = common::scratch("cli-passes-cpu");
    for (out, extra) in [("gpu.exr", None), ("cpu.exr", Some("--cpu"))] {
        let mut args = vec!["render", "--validate", "-o", out, "--passes", "all", "--size", "96x64"];
        args.extend(extra);
        let o = vkshade(&args, &dir);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let (gpu, cpu) =
        (std::fs::read(dir.join("gpu.exr")).unwrap(), std::fs::read(dir.join("cpu.exr")).unwrap());
    assert_eq!(exr_channels(&dir.join("gpu.exr")), exr_channels(&dir.join("cpu.exr")));
    let tier = common::with_renderer(|r| vkshade::check::Tier::for_device(r.adapter()));
    if tier == vkshade::check::Tier::Exact {
        assert!(gpu == cpu, "lavapipe 22.3 and the reference agree on every pass, 4 samples included");
    } else {
        eprintln!(
            "note: not lavapipe 22.3, so the files are not compared byte for byte (the conformance suite's tolerant tier compares the passes)"
        );
    }
}

#[test]
fn the_same_frame_gives_the_same_exr_bytes_every_time() {
    let dir = common::scratch("cli-exr-deterministic");
    for (name, passes) in [("color", "color"), ("all", "all")] {
        let mut files = Vec::new();
        for run in 0..2 {
            let out = format!("{name}-{run}.exr");
            let o = vkshade(&["render", "-o", &out, "--passes", passes, "--size", "160x96"], &dir);
            assert!(o.status.success(), "{}", stderr(&o));
            files.push(std::fs::read(dir.join(&out)).unwrap());
        }
        assert!(
            files[0] == files[1],
            "{name}: two runs wrote different bytes (shards and --resume rely on them)"
        );
    }
}

#[test]
fn a_term_png_is_encoded_like_the_colour() {
    let dir = common::scratch("cli-term-png");
    for out in ["d.png", "d.npy"] {
        let o = vkshade(&["render", "-o", out, "--passes", "diffuse", "--size", "96x54"], &dir);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let png = image::open(dir.join("d.png")).unwrap().to_rgb8();
    let (_, shape, data) = npy(&dir.join("d.npy"));
    assert_eq!(shape, [54, 96, 3]);
    let linear: Vec<f32> = data.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
    // The demo scene is sRGB: each byte is the exact sRGB curve of the clamped linear value.
    for (byte, &v) in png.as_raw().iter().zip(&linear) {
        let want = (vkshade::spectral::srgb_encode(v.clamp(0.0, 1.0)) * 255.0).round() as i32;
        assert!((*byte as i32 - want).abs() <= 1, "{byte} for {v} (want {want})");
    }
    assert!(linear.iter().any(|&v| v > 0.05 && v < 0.5), "a lit, unclamped range to test on");
}

#[test]
fn check_compares_the_passes_too() {
    let dir = common::scratch("cli-check-passes");
    let o = vkshade(&["check", "--size", "96x54", "--passes", "all", "--out", "chk", "--validate"], &dir);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    for pass in ["depth:", "object_id:", "mask:", "specular:"] {
        assert!(out.contains(pass), "{pass} is compared: {out}");
    }
    let o = vkshade(&["check", "--passes", "normals"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown pass `normals`"), "{}", stderr(&o));
}

// Issue 21, item 6: messages

#[test]
fn echoed_input_cannot_drive_the_terminal_and_long_values_are_cut() {
    // A terminal escape (set the window's title) in an OBJ token, and in a warning.
    let dir = common::scratch("msg-escapes");
    std::fs::write(dir.join("title.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \u{1b}]0;pwned\u{7}3\n").unwrap();
    fails(&dir, &["title.obj"], &["title.obj:4:7", "`\\u{1b}]0;pwned\\u{7}3`"]);
    let o = vkshade(&["render", "title.obj", "-o", "out.png"], &dir);
    assert!(!stderr(&o).contains(['\u{1b}', '\u{7}']), "{:?}", stderr(&o));
    std::fs::write(dir.join("warn.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl \u{1b}[2J\r\nf 1 2 3\n").unwrap();
    let o = vkshade(&["render", "warn.obj", "-o", "warn.png", "--size", "8x8"], &dir);
    let err = stderr(&o);
    assert!(o.status.success() && err.contains("\\u{1b}[2J"), "{err}");
    assert!(!err.contains(['\u{1b}', '\r']), "{err:?}");
    // A 1 MB illuminant name: the line keeps its start, its end and its length.
    let name = "X".repeat(1 << 20);
    let text = format!(
        "[shading]\ncolor_model = \"spectral\"\n[[lights]]\nkind = \"directional\"\n\
         direction = [0, 0, -1]\nintensity = {{ illuminant = \"{name}\" }}\n{OBJECT}"
    );
    let dir = with_scene("msg-long-name", &text);
    fails(
        &dir,
        &["scene.toml"],
        &["scene.toml:6:28", "unknown illuminant `XXX", "(1048576 characters)", "known: D65"],
    );
    let o = vkshade(&["render", "scene.toml", "-o", "out.png"], &dir);
    assert!(stderr(&o).len() < 600, "{} bytes", stderr(&o).len());
}

#[test]
fn utf16_text_inputs_name_their_encoding() {
    let dir = common::scratch("msg-utf16");
    let utf16 = |text: &str, bom: bool, big: bool| -> Vec<u8> {
        let mark = if bom { "\u{feff}" } else { "" };
        let units = format!("{mark}{text}").encode_utf16().collect::<Vec<_>>();
        units.into_iter().flat_map(|u| if big { u.to_be_bytes() } else { u.to_le_bytes() }).collect()
    };
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    for (name, bytes, encoding) in [
        ("le.obj", utf16(obj, true, false), "UTF-16LE"),
        ("be.obj", utf16(obj, true, true), "UTF-16BE"),
        ("bare.obj", utf16(obj, false, false), "UTF-16LE"),
        ("scene.toml", utf16(&format!("[image]\nwidth = 8\n{OBJECT}"), true, false), "UTF-16LE"),
        ("cube.ply", utf16("ply\nformat ascii 1.0\nend_header\n", true, false), "UTF-16LE"),
    ] {
        std::fs::write(dir.join(name), bytes).unwrap();
        fails(&dir, &[name], &[&format!("{name}: cannot read: {encoding} text: save it as UTF-8")]);
    }
    std::fs::write(dir.join("m.obj"), format!("mtllib m.mtl\nusemtl red\n{obj}")).unwrap();
    std::fs::write(dir.join("m.mtl"), utf16("newmtl red\nKd 1 0 0\n", true, false)).unwrap();
    fails(&dir, &["m.obj"], &["m.mtl: cannot read: UTF-16LE text: save it as UTF-8"]);
    std::fs::write(dir.join("views.json"), utf16("{\"frames\": []}", false, false)).unwrap();
    fails(&dir, &["sphere", "--views-file", "views.json"], &["views.json: cannot read: UTF-16LE text"]);
}

#[test]
fn an_eye_too_far_for_f32_names_the_key_that_put_it_there() {
    let dir = common::scratch("msg-far-eye");
    let too_far = "too far for f32 arithmetic (at most 1e19)";
    fails(
        &dir,
        &["sphere", "--eye", "0,0,1e30"],
        &["--eye: the eye is 1.0e30 units from the target", too_far],
    );
    fails(&dir, &["sphere", "--distance", "1e30"], &["--distance: puts the eye", too_far]);
    fails(&dir, &["sphere", "--view", "top", "--distance", "1e30"], &["--distance: puts the eye", too_far]);
    let dir = with_scene("msg-far-eye", &format!("[camera]\nazimuth = 10\ndistance = 1e25\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:3:12", "camera.distance", too_far]);
    let dir = with_scene("msg-far-eye", &format!("[camera]\neye = [0, 0, 1e30]\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &["scene.toml:2:7", "camera.eye", too_far]);
}

#[test]
fn a_swept_value_is_one_value_not_a_toml_document() {
    let dir = common::scratch("msg-sweep");
    fails(
        &dir,
        &["sphere", "--sweep", "materials.default.shininess=5\nbogus = 1"],
        // The newline is a space in the one-line message.
        &["--sweep: `5 bogus = 1` is more than one value", "a swept value is one TOML value"],
    );
    fails(
        &dir,
        &["sphere", "--sweep", "materials.default.shininess=1,[2]\n[x]\ny = 3"],
        &["is more than one value"],
    );
}

#[test]
fn a_spectrum_entirely_outside_the_visible_range_is_refused() {
    let text = format!(
        "[shading]\ncolor_model = \"spectral\"\n[[lights]]\nkind = \"directional\"\n\
         direction = [0, 0, -1]\nintensity = {{ spectrum = [[100, 1], [300, 1]] }}\n{OBJECT}"
    );
    let dir = with_scene("msg-uv-spectrum", &text);
    fails(
        &dir,
        &["scene.toml"],
        &["scene.toml:6:26", "lights[0].intensity.spectrum", "100..=300 nm, all outside the 360–830 nm"],
    );
}

#[test]
fn an_image_too_large_for_the_device_names_the_scene_line_and_key() {
    let limit = ["larger than", "16384 pixels per side", "maxImageDimension2D"];
    let dir = with_scene("msg-wide", &format!("[image]\nwidth = 100000\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &[&["scene.toml:2:9: image.width: image 100000x600"][..], &limit].concat());
    let dir = with_scene("msg-tall", &format!("[image]\nwidth = 10\nheight = 20000\n{OBJECT}"));
    fails(&dir, &["scene.toml"], &[&["scene.toml:3:10: image.height: image 10x20000"][..], &limit].concat());
    // The flag, where it gives the size, over the file's.
    fails(&dir, &["scene.toml", "--size", "20000x10"], &[&["--size: image 20000x10"][..], &limit].concat());
}
