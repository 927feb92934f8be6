//! Jobs end to end through the binary: views and sweeps into templated files, the manifest and
//! transforms.json, shards whose union is the whole job byte for byte, resuming, failing
//! frames, Ctrl-C, and the one-line errors of bad job input.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::{scratch, stderr, vkshade};

/// Runs `vkshade render ARGS` in `dir` with validation on; panics with stderr if it fails.
fn render(dir: &Path, args: &[&str]) -> String {
    let mut all = vec!["render", "--validate"];
    all.extend_from_slice(args);
    let o = vkshade(&all, dir);
    let err = stderr(&o);
    assert!(o.status.success(), "vkshade {all:?} failed: {err}");
    assert!(!err.contains("vulkan:"), "validation messages: {err}");
    err
}

/// Every file under `dir` (relative path → bytes), temporary files included.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            out.extend(files(&path).into_iter().map(|(k, v)| (format!("{name}/{k}"), v)));
        } else {
            out.insert(name, std::fs::read(&path).unwrap());
        }
    }
    out
}

/// The manifest's lines, parsed.
fn manifest(path: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l}: {e}"))).collect()
}

const ORBIT: &[&str] = &["cube", "--orbit", "6", "--elevation", "25", "--size", "64x48"];

#[test]
fn an_orbit_writes_every_view_with_its_manifest_and_transforms() {
    let dir = scratch("job-orbit");
    let mut args = ORBIT.to_vec();
    args.extend(["-o", "out/{view:03}.png", "--manifest", "out/m.jsonl", "--transforms", "out/t.json"]);
    let err = render(&dir, &args);
    assert!(err.contains("wrote 6 frame(s)"), "{err}");
    let out = files(&dir.join("out"));
    let images: Vec<&String> = out.keys().filter(|k| k.ends_with(".png")).collect();
    assert_eq!(images, ["000.png", "001.png", "002.png", "003.png", "004.png", "005.png"]);
    assert_ne!(out["000.png"], out["001.png"], "the views differ");
    let lines = manifest(&dir.join("out/m.jsonl"));
    assert_eq!(lines.len(), 6);
    let frames: Vec<u64> = {
        let mut f: Vec<u64> = lines.iter().map(|l| l["frame"].as_u64().unwrap()).collect();
        f.sort();
        f
    };
    assert_eq!(frames, [0, 1, 2, 3, 4, 5]);
    for line in &lines {
        let k = line["frame"].as_u64().unwrap();
        assert_eq!(line["files"], serde_json::json!([format!("{k:03}.png")]), "relative to the manifest");
        assert_eq!(line["complete"], true);
        let camera = &line["camera"];
        assert_eq!((camera["width"].as_u64(), camera["height"].as_u64()), (Some(64), Some(48)));
        assert_eq!(camera["K"][2], serde_json::json!([0.0, 0.0, 1.0]));
        assert_eq!(camera["world_to_camera"].as_array().unwrap().len(), 3);
        assert!(camera["near"].as_f64().unwrap() > 0.0 && line["render_ms"].as_f64().unwrap() > 0.0);
    }
    let t: serde_json::Value = serde_json::from_slice(&out["t.json"]).unwrap();
    let frames = t["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 6);
    assert_eq!(frames[2]["file_path"], "002.png");
    assert_eq!((t["w"].as_u64(), t["h"].as_u64()), (Some(64), Some(48)));
}

#[test]
fn what_vkshade_writes_as_transforms_json_it_renders_again_to_the_same_pixels() {
    let dir = scratch("job-transforms");
    let mut first = ORBIT.to_vec();
    first.extend(["-o", "a/{view:03}.png", "--transforms", "a/transforms.json"]);
    render(&dir, &first);
    render(
        &dir,
        &[
            "cube",
            "--views-file",
            "a/transforms.json",
            "-o",
            "b/{view:03}.png",
            "--transforms",
            "b/transforms.json",
        ],
    );
    let (a, b) = (files(&dir.join("a")), files(&dir.join("b")));
    for k in 0..6 {
        let name = format!("{k:03}.png");
        assert!(a[&name] == b[&name], "{name}: the same pixels from the cameras read back");
    }
    assert!(a["transforms.json"] == b["transforms.json"], "and the same cameras written again");
}

#[test]
fn shards_write_disjoint_files_whose_union_is_the_whole_job() {
    let dir = scratch("job-shards");
    let mut whole = ORBIT.to_vec();
    whole.extend([
        "-o",
        "whole/{view:03}.png",
        "--manifest",
        "whole/m.jsonl",
        "--transforms",
        "whole/t.json",
    ]);
    render(&dir, &whole);
    for shard in ["0/4", "1/4", "2/4", "3/4"] {
        let mut args = ORBIT.to_vec();
        args.extend([
            "-o",
            "shards/{view:03}.png",
            "--manifest",
            "shards/m.jsonl",
            "--transforms",
            "shards/t.json",
        ]);
        args.extend(["--shard", shard]);
        render(&dir, &args);
    }
    let (whole, shards) = (files(&dir.join("whole")), files(&dir.join("shards")));
    let images = |f: &BTreeMap<String, Vec<u8>>| -> BTreeMap<String, Vec<u8>> {
        f.iter().filter(|(k, _)| k.ends_with(".png")).map(|(k, v)| (k.clone(), v.clone())).collect()
    };
    let (a, b) = (images(&whole), images(&shards));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "the same files");
    assert!(a == b, "byte for byte");
    assert!(whole["t.json"] == shards["t.json"], "every shard writes the whole job's transforms");
    let mut listed = Vec::new();
    for i in 0..4 {
        let lines = manifest(&dir.join(format!("shards/m.shard-{i}-of-4.jsonl")));
        for l in lines {
            let k = l["frame"].as_u64().unwrap();
            assert_eq!(k % 4, i, "frame {k} belongs to shard {}", k % 4);
            listed.push(k);
        }
    }
    listed.sort();
    assert_eq!(listed, [0, 1, 2, 3, 4, 5], "every frame once");
    assert!(!shards.contains_key("m.jsonl"), "no whole-job manifest from shards");
}

#[test]
fn the_shard_comes_from_a_slurm_array_or_a_kubernetes_indexed_job() {
    let dir = scratch("job-shard-env");
    let run = |env: &[(&str, &str)], out: &str| {
        let mut args = vec!["render"];
        args.extend_from_slice(ORBIT);
        args.extend(["-o", out]);
        let mut cmd = common::vkshade_command(&args, &dir);
        for (k, v) in env {
            cmd.env(k, v);
        }
        cmd.output().unwrap()
    };
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "12"),
        ("SLURM_ARRAY_TASK_MIN", "10"),
        ("SLURM_ARRAY_TASK_MAX", "13"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ];
    let o = run(&slurm, "slurm/{view}.png");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("shard 2/4 from the Slurm array"), "{}", stderr(&o));
    assert_eq!(files(&dir.join("slurm")).keys().collect::<Vec<_>>(), ["2.png"]);
    let k8s = [("JOB_COMPLETION_INDEX", "1"), ("VKSHADE_SHARDS", "3")];
    let o = run(&k8s, "k8s/{view}.png");
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files(&dir.join("k8s")).keys().collect::<Vec<_>>(), ["1.png", "4.png"]);
    let stepped = [
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_MIN", "0"),
        ("SLURM_ARRAY_TASK_MAX", "8"),
        ("SLURM_ARRAY_TASK_COUNT", "5"),
        ("SLURM_ARRAY_TASK_STEP", "2"),
    ];
    let o = run(&stepped, "stepped/{view}.png");
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("needs a dense array"), "{}", stderr(&o));
    assert!(!dir.join("stepped").exists(), "nothing rendered");
    let o = run(&[("JOB_COMPLETION_INDEX", "0")], "none/{view}.png");
    assert!(stderr(&o).contains("VKSHADE_SHARDS is not"), "{}", stderr(&o));
}

#[test]
fn resume_renders_exactly_the_frames_not_done() {
    let dir = scratch("job-resume");
    let mut args = ORBIT.to_vec();
    args.extend(["-o", "out/{view:03}.png", "--manifest", "out/m.jsonl"]);
    render(&dir, &args);
    let before = files(&dir.join("out"));
    let kept = std::fs::metadata(dir.join("out/000.png")).unwrap().modified().unwrap();
    std::fs::remove_file(dir.join("out/002.png")).unwrap();
    std::fs::remove_file(dir.join("out/005.png")).unwrap();
    args.push("--resume");
    let err = render(&dir, &args);
    assert!(err.contains("4 frame(s) already done, 2 to render"), "{err}");
    assert!(err.contains("wrote 2 frame(s), skipped 4 done"), "{err}");
    assert_eq!(files(&dir.join("out")).len(), before.len());
    for k in ["002.png", "005.png"] {
        assert!(files(&dir.join("out"))[k] == before[k], "{k} rendered again, the same");
    }
    assert_eq!(
        std::fs::metadata(dir.join("out/000.png")).unwrap().modified().unwrap(),
        kept,
        "000 not rewritten"
    );
    assert_eq!(manifest(&dir.join("out/m.jsonl")).len(), 6, "the manifest lists each frame once");
    let err = render(&dir, &args);
    assert!(err.contains("wrote 0 frame(s), skipped 6 done"), "{err}");
}

#[test]
fn a_failing_frame_is_reported_by_index_and_keep_going_renders_the_rest() {
    let dir = scratch("job-fail");
    std::fs::create_dir_all(dir.join("out")).unwrap();
    std::fs::write(dir.join("out/back"), b"a file where frame 1 wants a folder").unwrap();
    let args = ["render", "cube", "--views", "front,back,top", "--size", "32x24", "-o", "out/{name}/x.png"];
    let o = vkshade(&args, &dir);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("error: frame 1:"), "{}", stderr(&o));
    let mut keep = args.to_vec();
    keep.push("--keep-going");
    let o = vkshade(&keep, &dir);
    assert_eq!(o.status.code(), Some(1), "a failed frame fails the run");
    let err = stderr(&o);
    assert!(err.contains("error: frame 1:") && err.contains("frame 1 failed"), "{err}");
    assert!(
        dir.join("out/front/x.png").is_file() && dir.join("out/top/x.png").is_file(),
        "the others are written"
    );
}

#[test]
fn ctrl_c_finishes_the_frames_in_flight_and_leaves_a_consistent_manifest() {
    let dir = scratch("job-interrupt");
    let args = [
        "render",
        "cube",
        "--orbit",
        "400",
        "--size",
        "256x192",
        "-o",
        "out/{view:03}.png",
        "--manifest",
        "out/m.jsonl",
    ];
    let child = common::vkshade_command(&args, &dir).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let m = dir.join("out/m.jsonl");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while std::fs::read_to_string(&m).map_or(0, |t| t.lines().count()) < 5 {
        assert!(std::time::Instant::now() < deadline, "the job did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // The shell's kill sends SIGINT, as a terminal does on Ctrl-C (no procps needed).
    let sent =
        std::process::Command::new("sh").args(["-c", &format!("kill -INT {}", child.id())]).status().unwrap();
    assert!(sent.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let lines = manifest(&m);
    assert!(lines.len() < 400, "stopped early");
    let out = files(&dir.join("out"));
    assert!(out.keys().all(|k| !k.ends_with(".tmp")), "no partial file");
    assert_eq!(out.len(), lines.len() + 1, "exactly the manifest's frames are written");
    for l in &lines {
        let name = l["files"][0].as_str().unwrap();
        assert!(image::load_from_memory(&out[name]).is_ok(), "{name} is a whole PNG");
    }
}

#[test]
fn print_camera_gives_a_camera_block_that_renders_the_same_image() {
    let dir = scratch("job-print-camera");
    let args =
        ["render", "cube", "--size", "48x40", "--view", "iso", "--up", "+z", "--print-camera", "-o", "a.png"];
    let o = vkshade(&args, &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let printed = String::from_utf8(o.stdout).unwrap();
    assert!(printed.contains("# K = ") || printed.contains("# K"), "{printed}");
    assert!(printed.contains("[camera]"), "{printed}");
    let scene = format!("[image]\nwidth = 48\nheight = 40\n{printed}\n[[objects]]\nmesh = \"cube\"\n");
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    render(&dir, &["scene.toml", "-o", "b.png"]);
    assert!(
        std::fs::read(dir.join("a.png")).unwrap() == std::fs::read(dir.join("b.png")).unwrap(),
        "the same image"
    );
}

#[test]
fn a_scene_file_job_sweeps_its_values_into_a_sheet_and_an_animation() {
    let dir = scratch("job-scene-file");
    let scene = r#"[image]
width = 48
height = 32

[materials.shiny]
preset = "plastic"
color = [0.8, 0.2, 0.2]

[[objects]]
mesh = "sphere"
material = "shiny"

[views]
named = ["front", "top"]

[[sweep]]
key = "materials.shiny.shininess"
range = { from = 10, to = 100, count = 3 }

[output]
path = "out/{name}-{shininess}.png"
manifest = "out/manifest.jsonl"
sheet = "out/sheet.png"
animation = "out/anim.png"
fps = 4
"#;
    std::fs::create_dir_all(dir.join("job")).unwrap();
    std::fs::write(dir.join("job/scene.toml"), scene).unwrap();
    render(&dir, &["job/scene.toml"]);
    let out = files(&dir.join("job/out"));
    for name in ["front-10.png", "front-55.png", "front-100.png", "top-10.png", "top-55.png", "top-100.png"] {
        assert!(out.contains_key(name), "{name} in {:?}", out.keys().collect::<Vec<_>>());
    }
    let sheet = image::load_from_memory(&out["sheet.png"]).unwrap();
    assert!(
        sheet.width() > 3 * 32 && sheet.height() > 2 * 20,
        "a 3 x 2 grid: {}x{}",
        sheet.width(),
        sheet.height()
    );
    let decoder = png::Decoder::new(std::io::Cursor::new(&out["anim.png"]));
    let reader = decoder.read_info().unwrap();
    let animation = reader.info().animation_control().expect("an animated PNG");
    assert_eq!(animation.num_frames, 6);
}

/// Runs `render` with `args` in `dir`, expects a one-line error holding every needle and
/// nothing rendered.
fn fails(dir: &Path, args: &[&str], needles: &[&str]) {
    let mut all = vec!["render"];
    all.extend_from_slice(args);
    let o = vkshade(&all, dir);
    let err = stderr(&o);
    assert!(matches!(o.status.code(), Some(1 | 2)), "{all:?} must fail: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {err}");
    for n in needles {
        assert!(lines[0].contains(n), "`{n}` missing from: {}", lines[0]);
    }
    assert!(!dir.join("out").exists(), "nothing rendered");
}

fn job_scene(dir: &Path, job: &str) -> PathBuf {
    let text = format!(
        "[image]\nwidth = 16\nheight = 16\n[materials.gold]\npreset = \"metal\"\n[[objects]]\nmesh = \"sphere\"\nmaterial = \"gold\"\n{job}"
    );
    std::fs::write(dir.join("scene.toml"), text).unwrap();
    dir.join("scene.toml")
}

#[test]
fn bad_job_input_is_one_line_naming_where() {
    let dir = scratch("job-bad");
    let cases: &[(&str, &[&str])] = &[
        (
            "[[sweep]]\nkey = \"materials.silver.shininess\"\nvalues = [1]\n[output]\npath = \"out/{frame}.png\"\n",
            &["scene.toml:10:7: sweep[0].key: the scene has no material `silver`"],
        ),
        (
            "[[sweep]]\nkey = \"materials.gold.shininess\"\nvalues = []\n[output]\npath = \"out/{frame}.png\"\n",
            &["scene.toml:9: sweep[0]", "`values` is empty"],
        ),
        (
            "[[sweep]]\nkey = \"materials.gold.shininess\"\nvalues = [1, \"shiny\"]\n[output]\npath = \"out/{frame}.png\"\n",
            &["scene.toml:9: sweep[0]: values[1] = \"shiny\"", "invalid type"],
        ),
        (
            "[[sweep]]\nkey = \"materials.gold.shininess\"\nvalues = [1, 2]\n[output]\npath = \"out/x.png\"\n",
            &["writes frames 0 and 1 to the same file"],
        ),
        (
            "[views]\norbit = { count = 3 }\nnamed = [\"front\"]\n[output]\npath = \"out/{view}.png\"\n",
            &["scene.toml:9:1: views: give exactly one of"],
        ),
        ("[views]\nnamed = [\"sideways\"]\n[output]\npath = \"out/{view}.png\"\n", &["views", "sideways"]),
        ("[views]\nfile = \"missing.json\"\n[output]\npath = \"out/{view}.png\"\n", &["missing.json"]),
        (
            "[output]\npath = \"out/{frame}.png\"\nfps = 0\n",
            &["scene.toml:11:7: output.fps: must be in (0, 1000]"],
        ),
        (
            "[output]\npath = \"out/{frame}.png\"\ncolour = 1\n",
            &["scene.toml:11:1", "unknown field `colour`"],
        ),
    ];
    for (job, needles) in cases {
        job_scene(&dir, job);
        fails(&dir, &["scene.toml"], needles);
    }
    std::fs::write(dir.join("bad.json"), "{\"frames\": [").unwrap();
    fails(&dir, &["cube", "--views-file", "bad.json", "-o", "out/{view}.png"], &["bad.json:1:"]);
    fails(
        &dir,
        &["cube", "--orbit", "3", "-o", "out/{view}.png", "--shard", "3/3"],
        &["--shard", "out of range"],
    );
    fails(
        &dir,
        &["cube", "--sweep", "materials.default.shininess=1,-2", "-o", "out/{shininess}.png"],
        &["--sweep: values[1] = -2"],
    );
    fails(
        &dir,
        &["cube", "--sweep", "lights[0].intensity=1,2", "-o", "out/{intensity}.png"],
        &["--sweep", "default rig"],
    );
    fails(&dir, &["cube", "--azimuth", "10", "--elevation", "95", "-o", "out/a.png"], &["--elevation"]);
    fails(&dir, &["cube", "--orbit", "3", "-o", "out/{frame}.jpg"], &["unsupported output type"]);
}

#[test]
fn every_camera_form_is_a_flag_too_and_renders_as_the_scene_files_camera() {
    let dir = scratch("job-camera-flags");
    let forms: &[(&[&str], &str)] = &[
        (
            &[
                "--eye", "1,2,4", "--target", "0,0.2,0", "--up", "0,1,0.1", "--fov-y", "40", "--near", "0.5",
                "--far", "20",
            ],
            "eye = [1, 2, 4]\ntarget = [0, 0.2, 0]\nup = [0, 1, 0.1]\nfov_y = 40\nnear = 0.5\nfar = 20\n",
        ),
        (
            &["--ortho", "--view", "top", "--up", "+z"],
            "projection = \"orthographic\"\nview = \"top\"\nup = \"+z\"\n",
        ),
        (&["--ortho-height", "3"], "projection = \"orthographic\"\nheight = 3\n"),
        (
            &["--azimuth", "30", "--elevation", "-20", "--distance", "1.5"],
            "azimuth = 30\nelevation = -20\ndistance = 1.5\n",
        ),
        (
            &["--intrinsics", "60,50,30.5,20", "--world-to-camera", "1,0,0,0,0,-1,0,0,0,0,-1,4"],
            "intrinsics = { fx = 60, fy = 50, cx = 30.5, cy = 20 }\nworld_to_camera = [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 4]]\n",
        ),
    ];
    let mut images = Vec::new();
    for (i, (flags, camera)) in forms.iter().enumerate() {
        let a = format!("flags-{i}.png");
        let mut args = vec!["cube", "--size", "64x48", "-o", &a];
        args.extend_from_slice(flags);
        render(&dir, &args);
        let scene =
            format!("[image]\nwidth = 64\nheight = 48\n[camera]\n{camera}[[objects]]\nmesh = \"cube\"\n");
        std::fs::write(dir.join("scene.toml"), scene).unwrap();
        let b = format!("file-{i}.png");
        render(&dir, &["scene.toml", "-o", &b]);
        let (a, b) = (std::fs::read(dir.join(&a)).unwrap(), std::fs::read(dir.join(&b)).unwrap());
        assert!(a == b, "form {i}: {flags:?} renders as [camera] {camera:?}");
        assert!(!images.contains(&a), "form {i} differs from the others");
        images.push(a);
    }
    for (flags, needle) in [
        (&["--intrinsics", "0,50,30,20"][..], "--intrinsics"),
        (&["--ortho", "--fov-y", "30"][..], "--fov-y"),
        (&["--world-to-camera", "2,0,0,0,0,1,0,0,0,0,1,4"][..], "--world-to-camera"),
        (&["--eye", "1,2"][..], "--eye"),
    ] {
        let mut args = vec!["render", "cube", "-o", "out/x.png"];
        args.extend_from_slice(flags);
        let o = vkshade(&args, &dir);
        let err = stderr(&o);
        assert!(matches!(o.status.code(), Some(1 | 2)) && err.lines().count() == 1, "{flags:?}: {err}");
        assert!(err.contains(needle), "{flags:?}: {err}");
    }
}

#[test]
fn an_orbit_with_passes_writes_each_pass_and_lists_depth_and_mask_for_nerfstudio() {
    let dir = scratch("job-passes");
    let mut args = ORBIT.to_vec();
    args.extend([
        "-o",
        "out/{view:03}-{pass}.npy",
        "--passes",
        "color,depth,mask",
        "--transforms",
        "out/t.json",
    ]);
    render(&dir, &args);
    let out = files(&dir.join("out"));
    assert_eq!(out.keys().filter(|k| k.ends_with(".npy")).count(), 18, "{:?}", out.keys());
    let t: serde_json::Value = serde_json::from_slice(&out["t.json"]).unwrap();
    let frame = &t["frames"][2];
    assert_eq!(frame["file_path"], "002-color.npy");
    assert_eq!(frame["depth_file_path"], "002-depth.npy");
    assert!(frame.get("mask_path").is_none(), "nerfstudio reads masks as images: a .npy mask is not listed");
    // Shards write the same files, byte for byte.
    let whole = out;
    let sharded = scratch("job-passes-shards");
    for i in 0..2 {
        let mut a = args.clone();
        let shard = format!("{i}/2");
        a.extend(["--shard", shard.as_str()]);
        render(&sharded, &a);
    }
    let parts = files(&sharded.join("out"));
    for (name, bytes) in whole.iter().filter(|(k, _)| k.ends_with(".npy")) {
        assert!(parts.get(name) == Some(bytes), "{name} differs between the whole job and its shards");
    }
}

#[test]
fn vertex_color_sweeps_as_each_value_renders_alone() {
    // One job switches the pipeline's vertex-colour code in and out between frames; each frame
    // is the image of a job of that value alone.
    let dir = scratch("jobs-vertex-color-sweep");
    let mesh = common::data("ply/cube-colors.ply");
    let mesh = mesh.to_str().unwrap();
    let key = "materials.default.vertex_color";
    render(
        &dir,
        &[
            mesh,
            "--size",
            "48x40",
            "--sweep",
            &format!("{key}=diffuse,emissive,ignore"),
            "-o",
            "all/{vertex_color}.png",
        ],
    );
    let all = files(&dir.join("all"));
    assert_eq!(all.len(), 3, "{:?}", all.keys());
    for value in ["diffuse", "emissive", "ignore"] {
        render(
            &dir,
            &[mesh, "--size", "48x40", "--sweep", &format!("{key}={value}"), "-o", "one/{vertex_color}.png"],
        );
        assert_eq!(all[&format!("{value}.png")], files(&dir.join("one"))[&format!("{value}.png")], "{value}");
    }
    assert_ne!(all["diffuse.png"], all["ignore.png"], "the colours show");
    assert_ne!(all["diffuse.png"], all["emissive.png"]);
}
