//! Outputs that never destroy, through the binary: FIFOs, devices and standard output written
//! into (never replaced), a scene file's outputs kept inside its folder, collisions between
//! outputs and with inputs refused before anything renders, and `--resume` counting a frame
//! done only when it is still this job's.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use common::{scratch, stderr, vkshade};

/// Every file under `dir` but the pipeline cache (relative path → bytes; a link as its target).
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, prefix: &str, out: &mut BTreeMap<String, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = format!("{prefix}{}", path.file_name().unwrap().to_string_lossy());
            let meta = std::fs::symlink_metadata(&path).unwrap();
            if name == "cache" {
                continue;
            } else if meta.file_type().is_symlink() {
                out.insert(name, std::fs::read_link(&path).unwrap().to_string_lossy().as_bytes().to_vec());
            } else if meta.is_dir() {
                walk(&path, &format!("{name}/"), out);
            } else if meta.is_file() {
                out.insert(name, std::fs::read(&path).unwrap());
            } else {
                out.insert(name, b"(special)".to_vec());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, "", &mut out);
    out
}

fn run(dir: &Path, args: &[&str]) -> Output {
    let mut all = vec!["render", "--validate", "--size", "16x16"];
    all.extend_from_slice(args);
    vkshade(&all, dir)
}

/// Runs `render ARGS` in `dir`, which must succeed without validation messages; its stderr.
fn ok(dir: &Path, args: &[&str]) -> String {
    let o = run(dir, args);
    let err = stderr(&o);
    assert!(o.status.success(), "vkshade {args:?} failed: {err}");
    assert!(!err.contains("vulkan:"), "validation messages: {err}");
    err
}

/// Runs `render ARGS` in `dir`, which must fail with one error line holding every needle and
/// leave every file under `dir` as it was.
fn refused(dir: &Path, args: &[&str], needles: &[&str]) -> String {
    let before = snapshot(dir);
    let err = common::assert_one_error(&run(dir, args), &format!("vkshade {args:?}"), false, needles);
    assert_eq!(snapshot(dir), before, "{args:?} changed files: {err}");
    err
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    let img = image::load_from_memory(bytes).expect("a whole PNG");
    (img.width(), img.height())
}

fn is_char_device(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path).unwrap().file_type().is_char_device()
}

// ---- 1. a path that is not a regular file is written into or refused, never replaced ----

#[test]
fn a_fifo_is_written_into_and_stays_a_fifo() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("out-fifo");
    let fifo = dir.join("f.png");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    ok(&dir, &["cube", "-o", "f.png"]);
    assert_eq!(png_size(&reader.join().unwrap()), (16, 16));
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "still a FIFO");
}

#[test]
fn a_device_is_written_into_a_full_one_fails_and_neither_is_replaced() {
    let dir = scratch("out-devices");
    std::os::unix::fs::symlink("/dev/null", dir.join("null.png")).unwrap();
    std::os::unix::fs::symlink("/dev/full", dir.join("full.png")).unwrap();
    ok(&dir, &["cube", "-o", "null.png"]);
    refused(&dir, &["cube", "-o", "full.png"], &["full.png", "No space left on device"]);
    // A copy of /dev/full's node, as root can make one: written into, never replaced.
    let copy = dir.join("full-copy");
    let made = std::process::Command::new("mknod").arg(&copy).args(["c", "1", "7"]).status();
    if made.is_ok_and(|s| s.success()) {
        refused(&dir, &["cube", "-o", "full-copy"], &["full-copy", "No space left on device"]);
        assert!(is_char_device(&copy), "still a device");
    }
    for (link, to) in [("null.png", "/dev/null"), ("full.png", "/dev/full")] {
        assert_eq!(std::fs::read_link(dir.join(link)).unwrap(), Path::new(to));
        assert!(is_char_device(Path::new(to)), "{to} is still a device");
    }
    let e =
        refused(&dir, &["cube", "--orbit", "2", "-o", "full.png", "--manifest", "m.jsonl"], &["same file"]);
    assert!(e.contains("frames 0 and 1"), "{e}");
}

#[test]
fn standard_output_gets_the_image_and_the_manifest_lines() {
    let dir = scratch("out-stdout");
    for out in ["-", "/dev/stdout"] {
        let o = run(&dir, &["cube", "-o", out]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(png_size(&o.stdout), (16, 16), "-o {out}");
    }
    assert!(stderr(&run(&dir, &["cube", "-o", "-"])).contains("wrote standard output: 16x16"));
    let o = run(&dir, &["cube", "--orbit", "2", "-o", "o/{view}.png", "--manifest", "-", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> =
        String::from_utf8(o.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 2);
    assert!(lines.iter().all(|l| l["complete"] == true));
    refused(&dir, &["cube", "-o", "-", "--sheet", "/dev/stdout"], &["--sheet", "same file"]);
    refused(
        &dir,
        &["cube", "--orbit", "2", "-o", "o/{view}.png", "--manifest", "-", "--resume"],
        &["not a regular file"],
    );
}

#[test]
fn a_directory_or_a_socket_is_refused() {
    let dir = scratch("out-nodes");
    std::fs::create_dir(dir.join("d.png")).unwrap();
    refused(&dir, &["cube", "-o", "d.png"], &["d.png", "is a directory"]);
    let _socket = std::os::unix::net::UnixListener::bind(dir.join("s.png")).unwrap();
    refused(&dir, &["cube", "-o", "s.png"], &["s.png", "is a socket"]);
    refused(&dir, &["cube", "--orbit", "2", "-o", "o/{view}.png", "--sheet", "s.png"], &["is a socket"]);
}

// ---- 2. a scene file's outputs stay inside its folder ----------------------------------

/// `dir/a/b/scene.toml` with `output` as its `[output]` table.
fn scene_with_output(dir: &Path, output: &str) -> PathBuf {
    let folder = dir.join("a/b");
    std::fs::create_dir_all(&folder).unwrap();
    let text = format!(
        "[image]\nwidth = 16\nheight = 16\n[views]\norbit = {{ count = 2 }}\n[[objects]]\nmesh = \"cube\"\n\
         [output]\npath = \"out/{{view}}.png\"\n{output}\n"
    );
    std::fs::write(folder.join("scene.toml"), text).unwrap();
    folder
}

#[test]
fn a_scene_file_writes_only_inside_its_folder_or_the_working_directory() {
    let dir = scratch("out-scene-paths");
    let elsewhere = scratch("out-scene-paths-elsewhere");
    std::fs::write(dir.join("victim.txt"), b"keep").unwrap();
    let absolute = elsewhere.join("file.json");
    let hostile = [
        ("manifest = \"../../victim.txt\"", "[output] manifest"),
        (&*format!("transforms = \"{}\"", absolute.display()), "[output] transforms"),
        ("sheet = \"../../../x.png\"", "[output] sheet"),
        ("animation = \"out/../../../y.png\"", "[output] animation"),
    ];
    for (output, key) in hostile {
        let folder = scene_with_output(&dir, output);
        // Run from the scene's folder: its parents are outside the working directory too.
        refused(&folder, &["scene.toml"], &[key, "is outside the scene file's folder", "--output-anywhere"]);
        assert!(!absolute.exists());
    }
    // The frames' template is the scene's `path`.
    let folder = scene_with_output(&dir, "");
    std::fs::write(
        folder.join("scene.toml"),
        std::fs::read_to_string(folder.join("scene.toml"))
            .unwrap()
            .replace("out/{view}.png", "../../{view}.png"),
    )
    .unwrap();
    refused(&folder, &["scene.toml"], &["frame 0's file", "[output] path", "is outside"]);
    // A symbolic link inside the folder that leads out of it.
    let folder = scene_with_output(&dir, "sheet = \"link/sheet.png\"");
    std::os::unix::fs::symlink(&elsewhere, folder.join("link")).unwrap();
    refused(&folder, &["scene.toml"], &["[output] sheet", "is outside"]);
    // The user's own choices: the flag, or --output-anywhere.
    ok(&folder, &["scene.toml", "--sheet", "link/sheet.png"]);
    assert!(elsewhere.join("sheet.png").is_file());
    let folder = scene_with_output(&dir, "manifest = \"../../victim.txt\"");
    ok(&folder, &["scene.toml", "--output-anywhere"]);
    assert!(std::fs::read_to_string(dir.join("victim.txt")).unwrap().contains("\"complete\":true"));
    // Inside the working directory: a project's scenes/ writing to its renders/.
    let folder = scene_with_output(&dir, "sheet = \"../../renders/sheet.png\"");
    ok(&dir, &[folder.join("scene.toml").to_str().unwrap()]);
    assert!(dir.join("renders/sheet.png").is_file() && folder.join("out/1.png").is_file());
}

#[test]
fn a_transforms_json_file_path_keeps_its_folders_in_name_and_may_not_climb() {
    let dir = scratch("out-file-paths");
    let frame = |path: &str| {
        format!(r#"{{"file_path": "{path}", "transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,4],[0,0,0,1]]}}"#)
    };
    let views = |paths: &[&str]| {
        let frames: Vec<String> = paths.iter().map(|p| frame(p)).collect();
        format!(r#"{{"camera_angle_x": 0.6, "w": 16, "h": 16, "frames": [{}]}}"#, frames.join(","))
    };
    std::fs::write(dir.join("good.json"), views(&["./images/0001.png", "train/r_1"])).unwrap();
    ok(&dir, &["cube", "--views-file", "good.json", "-o", "o/{name}.png"]);
    assert!(dir.join("o/images/0001.png").is_file() && dir.join("o/train/r_1.png").is_file());
    for bad in ["../../x.png", "/etc/x.png", "a/../../x"] {
        std::fs::write(dir.join("bad.json"), views(&["ok.png", bad])).unwrap();
        refused(
            &dir,
            &["cube", "--views-file", "bad.json", "-o", "o/{name}.png"],
            &["view 1's file_path", bad, "absolute or has a `..`"],
        );
    }
    // Without {name}, the file paths name nothing that is written.
    ok(&dir, &["cube", "--views-file", "bad.json", "-o", "p/{view}.png"]);
}

// ---- 3. outputs that collide with each other or with an input --------------------------

#[test]
fn outputs_that_are_one_file_or_an_input_are_refused_before_anything_renders() {
    let dir = scratch("out-collisions");
    std::fs::write(dir.join("m.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
    let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
    std::fs::write(dir.join("tri.obj"), obj).unwrap();
    std::fs::write(dir.join("scene.toml"), "[[objects]]\nmesh = \"tri.obj\"\n").unwrap();
    std::fs::create_dir(dir.join("real")).unwrap();
    std::os::unix::fs::symlink("real", dir.join("link")).unwrap();
    let orbit = ["cube", "--orbit", "3", "-o", "a/{view}.png"];
    let cases: [(&[&str], &[&str]); 7] = [
        (
            &["--sheet", "a/0.png"],
            &["frame 0's file `a/0.png` (--output `a/{view}.png`)", "--sheet `a/0.png`"],
        ),
        (&["--manifest", "a/./2.png"], &["frame 2's file", "--manifest `a/./2.png`"]),
        (&["--manifest", "t.json", "--transforms", "x/../t.json"], &["--manifest", "--transforms"]),
        (&["--sheet", "s.png", "--animation", "link/../s.png"], &["--sheet", "--animation"]),
        (&["--sheet", "real/s.png", "--animation", "link/s.png"], &["--sheet", "--animation"]),
        (&["--transforms", "tri.obj"], &["would write over the mesh `tri.obj`"]),
        (&["--manifest", "m.mtl"], &["would write over the material library `m.mtl`"]),
    ];
    for (args, needles) in cases {
        let mut all = orbit.to_vec();
        if args[1].ends_with(".obj") || args[1].ends_with(".mtl") {
            all[0] = "scene.toml";
        }
        all.extend_from_slice(args);
        refused(&dir, &all, needles);
    }
    refused(&dir, &["scene.toml", "--manifest", "scene.toml"], &["would write over the scene file"]);
    // A views file written over by --transforms would lose its own keys.
    ok(&dir, &["cube", "--orbit", "2", "-o", "v/{view}.png", "--transforms", "views.json"]);
    refused(
        &dir,
        &["cube", "--views-file", "views.json", "-o", "w/{view}.png", "--transforms", "./views.json"],
        &["--transforms `./views.json` would write over --views-file `views.json`"],
    );
}

#[test]
fn a_file_name_too_long_for_the_file_system_is_refused_before_the_first_frame() {
    let dir = scratch("out-long-names");
    refused(
        &dir,
        &["cube", "--orbit", "2", "-o", "o/{view:0252}.png"],
        &["frame 0's file", "256 bytes, more than the 255 a file name may have"],
    );
    ok(&dir, &["cube", "--orbit", "2", "-o", "o/{view:0251}.png"]);
}

// ---- 4. --resume keeps only the frames this job would render ---------------------------

#[test]
fn resume_renders_again_the_frames_of_another_size_camera_or_value() {
    let dir = scratch("out-resume");
    let job = |extra: &[&str]| {
        let mut args =
            vec!["cube", "--orbit", "2", "-o", "o/{view}.png", "--manifest", "o/m.jsonl", "--resume"];
        args.extend_from_slice(extra);
        args.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let resume = |extra: &[&str]| {
        let args = job(extra);
        let mut all = vec!["render", "--validate"];
        all.extend(args.iter().map(String::as_str));
        let o = vkshade(&all, &dir);
        let err = stderr(&o);
        assert!(o.status.success(), "{err}");
        err
    };
    let size = |name: &str| png_size(&std::fs::read(dir.join("o").join(name)).unwrap());
    resume(&["--size", "16x16"]);
    let err = resume(&["--size", "32x32"]);
    assert!(err.contains("rendered again: size 16x16, now 32x32 (2 frame(s))"), "{err}");
    assert_eq!((size("0.png"), size("1.png")), ((32, 32), (32, 32)));
    assert!(resume(&["--size", "32x32"]).contains("2 frame(s) already done, 0 to render"));
    let err = resume(&["--size", "32x32", "--elevation", "20"]);
    assert!(err.contains("another camera (2 frame(s))"), "{err}");
    let sweep = ["--size", "32x32", "--elevation", "20", "--sweep", "materials.default.shininess=5"];
    resume(&sweep);
    let other = ["--size", "32x32", "--elevation", "20", "--sweep", "materials.default.shininess=50"];
    assert!(resume(&other).contains("other swept values (2 frame(s))"));
    // A frame's file replaced by another image: that frame only.
    let small = image::RgbaImage::new(8, 8);
    small.save(dir.join("o/1.png")).unwrap();
    let err = resume(&other);
    assert!(err.contains("a file of another size (or not an image vkshade wrote) (1 frame(s))"), "{err}");
    assert_eq!(size("1.png"), (32, 32));
}

// ---- messages about what was written ---------------------------------------------------

#[test]
fn a_one_frame_views_file_reports_the_size_it_rendered() {
    let dir = scratch("out-one-view");
    let views = r#"{"camera_angle_x": 0.6, "w": 16, "h": 12, "frames": [{"file_path": "a.png",
        "transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,4],[0,0,0,1]]}]}"#;
    std::fs::write(dir.join("t.json"), views).unwrap();
    let o = vkshade(&["render", "cube", "--views-file", "t.json", "-o", "o/0.png"], &dir);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("wrote o/0.png: 16x12,"), "{err}");
    assert_eq!(png_size(&std::fs::read(dir.join("o/0.png")).unwrap()), (16, 12));
    // The camera printed on standard output would corrupt an image written there.
    refused(&dir, &["cube", "-o", "-", "--print-camera"], &["--print-camera", "--output writes"]);
}
