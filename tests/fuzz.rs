//! A fuzzer on stable Rust: mutated OBJ, MTL, PLY, STL and TOML (scene and job) inputs fed to
//! vkshade's loaders, which must return `Ok` or `Err` — never panic, never hang — and whose
//! `Ok` meshes must hold the invariants every renderer relies on (`Mesh::check`).
//!
//! - Every file in `tests/fuzz/regressions/` (inputs that once failed, and the reproducers of
//!   the hardening audit) runs every time.
//! - Then mutants of `tests/fuzz/corpus/` and `tests/data/` files, for `VKSHADE_FUZZ_SECONDS`
//!   seconds (default 5; `.ci/fuzz` runs several minutes), from the seed `VKSHADE_FUZZ_SEED`
//!   (default: fixed, so a plain `cargo test` is deterministic). A failing input is written to
//!   the target directory's `fuzz-failures/` with the seed, to be copied into `regressions/`.
//!
//! Mutations: byte flips, inserted and deleted ranges, duplicated lines, lines spliced from
//! another file of the kind, numbers replaced by hostile ones (NaN, ±inf, 1e39, huge
//! integers, negative counts), truncation.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The most one input may take before it counts as a hang (the loaders are linear or
/// n log n; the largest corpus file loads in milliseconds).
const HANG: Duration = Duration::from_secs(10);
/// Mutants are cut to this many bytes, so that each loads in well under a millisecond.
const MAX_INPUT: usize = 64 << 10;

/// What a file is fed to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Obj,
    Mtl,
    Ply,
    Stl,
    Toml,
}

impl Kind {
    fn of(path: &Path) -> Option<Kind> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "obj" => Some(Kind::Obj),
            "mtl" => Some(Kind::Mtl),
            "ply" => Some(Kind::Ply),
            "stl" => Some(Kind::Stl),
            "toml" => Some(Kind::Toml),
            _ => None,
        }
    }
}

/// splitmix64: small, fixed forever, so a seed reproduces its run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 { 0 } else { (self.next() % n as u64) as usize }
    }
}

const HOSTILE: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "1e39",
    "-1e39",
    "1e-45",
    "0",
    "-1",
    "-0",
    "4294967295",
    "4294967296",
    "2147483648",
    "-2147483649",
    "99999999999999999999",
    "1e308",
    "0x10",
];

fn mutate(rng: &mut Rng, input: &[u8], donor: &[u8]) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = out.len();
        match rng.below(8) {
            0 if len > 0 => {
                let i = rng.below(len);
                out[i] ^= 1 << rng.below(8);
            }
            1 => {
                let i = rng.below(len + 1);
                let bytes: Vec<u8> = (0..1 + rng.below(8)).map(|_| rng.next() as u8).collect();
                out.splice(i..i, bytes);
            }
            2 if len > 0 => {
                let i = rng.below(len);
                let n = 1 + rng.below((len - i).min(64));
                out.drain(i..i + n);
            }
            3 => {
                // Duplicate a line (more vertices, faces, elements than announced).
                let lines: Vec<&[u8]> = out.split(|&b| b == b'\n').collect();
                let line = lines[rng.below(lines.len())].to_vec();
                let at = rng.below(lines.len());
                let mut joined: Vec<Vec<u8>> = lines.iter().map(|l| l.to_vec()).collect();
                for _ in 0..1 + rng.below(3) {
                    joined.insert(at, line.clone());
                }
                out = joined.join(&b'\n');
            }
            4 if !donor.is_empty() => {
                let lines: Vec<&[u8]> = donor.split(|&b| b == b'\n').collect();
                let line = lines[rng.below(lines.len())];
                let i = rng.below(len + 1);
                let mut spliced = line.to_vec();
                spliced.push(b'\n');
                out.splice(i..i, spliced);
            }
            5 | 6 => {
                // A number token replaced by a hostile one.
                let starts: Vec<usize> = (0..len)
                    .filter(|&i| out[i].is_ascii_digit() && (i == 0 || !out[i - 1].is_ascii_alphanumeric()))
                    .collect();
                if !starts.is_empty() {
                    let s = starts[rng.below(starts.len())];
                    let e = (s..len)
                        .find(|&i| !(out[i].is_ascii_digit() || b".eE+-".contains(&out[i])))
                        .unwrap_or(len);
                    out.splice(s..e, HOSTILE[rng.below(HOSTILE.len())].bytes());
                }
            }
            _ if len > 0 => out.truncate(rng.below(len)),
            _ => {}
        }
    }
    out.truncate(MAX_INPUT);
    out
}

/// Loads `bytes` as `kind` from a file in `dir`; `Err` names a panic or a broken invariant.
fn feed(kind: Kind, bytes: &[u8], dir: &Path) -> Result<(), String> {
    let run = || -> Result<(), String> {
        match kind {
            Kind::Toml => {
                // A scene or job file: its meshes are the built-ins or files beside it.
                let path = dir.join("input.toml");
                std::fs::write(&path, bytes).unwrap();
                if let Ok(text) = std::str::from_utf8(bytes) {
                    let _ = vkshade::scene::parse_with_base(text, Some(&path), Some(dir));
                }
                let source =
                    vkshade::job::JobSource { input: Some(path.display().to_string()), ..Default::default() };
                let _ = vkshade::job::load(&source);
                Ok(())
            }
            Kind::Mtl => {
                std::fs::write(dir.join("fuzz.mtl"), bytes).unwrap();
                let obj = dir.join("with-mtl.obj");
                std::fs::write(
                    &obj,
                    "mtllib fuzz.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\nusemtl b\nf 1 3 2\n",
                )
                .unwrap();
                check_mesh(&obj)
            }
            Kind::Obj | Kind::Ply | Kind::Stl => {
                let ext = format!("{kind:?}").to_lowercase();
                let path = dir.join(format!("input.{ext}"));
                std::fs::write(&path, bytes).unwrap();
                check_mesh(&path)
            }
        }
    };
    catch_unwind(AssertUnwindSafe(run)).unwrap_or_else(|panic| {
        let message = panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        Err(format!("panicked: {message}"))
    })
}

fn check_mesh(path: &Path) -> Result<(), String> {
    for weld in [false, true] {
        let options = vkshade::mesh::LoadOptions { crease_angle_degrees: 30.0, weld };
        if let Ok(loaded) = vkshade::mesh::load(path, &options) {
            loaded.mesh.check().map_err(|e| format!("loaded a broken mesh: {e}"))?;
        }
    }
    Ok(())
}

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && Kind::of(p).is_some())
        .collect();
    files.sort();
    files
}

fn scratch(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("fuzz-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `f`, aborting the process with `what` if it takes longer than [`HANG`]. One watchdog
/// thread for the whole run looks at what is running every 100 ms.
fn watched<T>(what: &str, f: impl FnOnce() -> T) -> T {
    use std::sync::{Mutex, OnceLock};
    static RUNNING: Mutex<Option<(String, Instant)>> = Mutex::new(None);
    static WATCHDOG: OnceLock<()> = OnceLock::new();
    let running = || RUNNING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    WATCHDOG.get_or_init(|| {
        std::thread::spawn(move || {
            loop {
                std::thread::sleep(Duration::from_millis(100));
                let guard = RUNNING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                if let Some((what, since)) = guard.as_ref().filter(|(_, since)| since.elapsed() > HANG) {
                    eprintln!(
                        "fuzz: hang (over {:?}): {what}; the input is the newest file in the scratch folder",
                        since.elapsed()
                    );
                    std::process::abort();
                }
            }
        });
    });
    *running() = Some((what.to_string(), Instant::now()));
    let result = f();
    *running() = None;
    result
}

#[test]
fn regressions_load_or_fail_cleanly() {
    let dir = scratch("regressions");
    let regressions = files_in(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz/regressions"));
    assert!(!regressions.is_empty(), "the regression corpus is in the repository");
    let failures: Vec<String> = regressions
        .iter()
        .filter_map(|path| {
            let bytes = std::fs::read(path).unwrap();
            let kind = Kind::of(path).unwrap();
            let result = watched(&path.display().to_string(), || feed(kind, &bytes, &dir));
            result.err().map(|e| format!("{}: {e}", path.display()))
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn mutants_load_or_fail_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let seconds: u64 = std::env::var("VKSHADE_FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    let seed: u64 = std::env::var("VKSHADE_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed);
    let mut corpus = files_in(&root.join("tests/fuzz/corpus"));
    for sub in ["tests/data/obj", "tests/data/ply", "tests/data/stl"] {
        corpus.extend(
            files_in(&root.join(sub)).into_iter().filter(|p| p.metadata().unwrap().len() < MAX_INPUT as u64),
        );
    }
    let inputs: Vec<(Kind, Vec<u8>)> =
        corpus.iter().map(|p| (Kind::of(p).unwrap(), std::fs::read(p).unwrap())).collect();
    for kind in [Kind::Obj, Kind::Mtl, Kind::Ply, Kind::Stl, Kind::Toml] {
        assert!(inputs.iter().any(|(k, _)| *k == kind), "the corpus has a {kind:?} file");
    }
    let dir = scratch("mutants");
    let failures_dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failures");
    let mut rng = Rng(seed);
    let (start, mut count, mut failures) = (Instant::now(), 0u64, Vec::new());
    while start.elapsed() < Duration::from_secs(seconds) && failures.len() < 10 {
        let (kind, input) = &inputs[rng.below(inputs.len())];
        let same: Vec<&Vec<u8>> = inputs.iter().filter(|(k, _)| k == kind).map(|(_, b)| b).collect();
        let donor = same[rng.below(same.len())];
        let mutant = mutate(&mut rng, input, donor);
        count += 1;
        let what = format!("mutant {count} of seed {seed} ({kind:?})");
        if let Err(e) = watched(&what, || feed(*kind, &mutant, &dir)) {
            std::fs::create_dir_all(&failures_dir).unwrap();
            let ext = format!("{kind:?}").to_lowercase();
            let saved = failures_dir.join(format!("seed-{seed}-{count}.{ext}"));
            std::fs::write(&saved, &mutant).unwrap();
            failures.push(format!("{}: {e}", saved.display()));
        }
    }
    eprintln!("fuzz: {count} inputs in {:.1} s (seed {seed})", start.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{} failing inputs:\n{}", failures.len(), failures.join("\n"));
}

/// Output paths a scene file may give: out of its folder, absolute, through a link that leads
/// out, streams, dotted, too long, the job's own inputs, colliding templates.
const HOSTILE_PATHS: [&str; 18] = [
    "../../victim.txt",
    "/tmp/vkshade-fuzz-absolute/x.png",
    "a/../../b.png",
    "{view}/../../{view}-{shininess}.png",
    "-",
    "/dev/null",
    "./out/./{view}-{shininess}.png",
    "link/x.png",
    "out/{view:0255}.png",
    "scene.toml",
    "out/0-5.png",
    "..",
    "out/{name}-{shininess}.png",
    "out/{frame}.png",
    "out/{view}.png",
    "link/../../x.png",
    "out/../../out/{view}-{shininess}.png",
    "",
];

/// The job the output fuzzer starts from: 3 views × 2 values, every job-wide output.
const OUTPUT_JOB: &str = r#"[image]
width = 8
height = 8
[views]
orbit = { count = 3 }
[[sweep]]
key = "materials.default.shininess"
values = [5, 10]
[[objects]]
mesh = "cube"
[output]
path = "out/{view}-{shininess}.png"
manifest = "out/m.jsonl"
transforms = "t.json"
sheet = "sheet.png"
animation = "a.png"
"#;

/// `path` made absolute with the links of its existing part resolved (the oracle for where a
/// write would land, apart from vkshade's own resolver).
fn landing(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap();
    let parts: Vec<_> = absolute.components().collect();
    for n in (1..=parts.len()).rev() {
        if let Ok(real) = std::fs::canonicalize(parts[..n].iter().collect::<PathBuf>()) {
            let mut out = real;
            for c in &parts[n..] {
                match c {
                    std::path::Component::ParentDir => {
                        out.pop();
                    }
                    std::path::Component::CurDir => {}
                    c => out.push(c),
                }
            }
            return out;
        }
    }
    absolute
}

#[test]
fn mutated_job_outputs_and_manifests_are_kept_in_bounds_or_refused() {
    use vkshade::job::{JobSource, Shard};
    let seconds: u64 = std::env::var("VKSHADE_FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    let seed: u64 = std::env::var("VKSHADE_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed);
    let root = scratch("outputs");
    let dir = root.join("scene");
    let outside = root.join("outside");
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::create_dir_all(&dir).unwrap();
    std::os::unix::fs::symlink(&outside, dir.join("link")).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, OUTPUT_JOB).unwrap();
    // A real run makes the manifest and the frames the mutants resume from.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .args(["render", "scene.toml", "-q"])
        .current_dir(&dir)
        .env("VKSHADE_CACHE_DIR", root.join("cache"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    image::RgbaImage::new(4, 4).save(dir.join("out/1-5.png")).unwrap();
    let manifest = std::fs::read(dir.join("out/m.jsonl")).unwrap();
    let cwd = std::fs::canonicalize(".").unwrap();
    let folder = std::fs::canonicalize(&dir).unwrap();
    let mut rng = Rng(seed ^ 0x0a7b);
    let (start, mut count, mut failures) = (Instant::now(), 0u64, Vec::new());
    let (mut accepted, mut resumed) = (0u64, 0u64);
    while start.elapsed() < Duration::from_secs(seconds) && failures.len() < 10 {
        count += 1;
        let mut text = OUTPUT_JOB.to_string();
        for _ in 0..1 + rng.below(2) {
            let keys = ["path", "manifest", "transforms", "sheet", "animation"];
            let key = keys[rng.below(keys.len())];
            let start = text.find(&format!("\n{key} = \"")).unwrap() + key.len() + 5;
            let end = start + text[start..].find('"').unwrap();
            text.replace_range(start..end, HOSTILE_PATHS[rng.below(HOSTILE_PATHS.len())]);
        }
        let text = if rng.below(3) == 0 { mutate(&mut rng, text.as_bytes(), b"") } else { text.into_bytes() };
        std::fs::write(&scene, &text).unwrap();
        let mutant_manifest =
            if rng.below(2) == 0 { mutate(&mut rng, &manifest, &manifest) } else { manifest.clone() };
        std::fs::write(dir.join("out/m.jsonl"), &mutant_manifest).unwrap();
        let what = format!("output mutant {count} of seed {seed}");
        let result = watched(&what, || {
            catch_unwind(AssertUnwindSafe(|| -> Result<(), String> {
                let (accepted, resumed) = (&mut accepted, &mut resumed);
                let source = JobSource { input: Some(scene.display().to_string()), ..Default::default() };
                let Ok(job) = vkshade::job::load(&source) else { return Ok(()) };
                if job.check().is_err() {
                    return Ok(());
                }
                *accepted += 1;
                let o = &job.outputs;
                let frames =
                    (0..job.frame_count()).flat_map(|k| job.files_for(&job.frame(k))).map(|f| f.path);
                let singles = [&o.manifest, &o.transforms, &o.sheet, &o.animation];
                let singles = singles.into_iter().flatten().map(|p| p.display().to_string());
                let mut seen = std::collections::HashSet::new();
                for path in frames.chain(singles) {
                    let land = landing(Path::new(&path));
                    let stream = path == "-" || land.starts_with("/dev");
                    if !stream && !land.starts_with(&folder) && !land.starts_with(&cwd) {
                        return Err(format!("accepted `{path}`, which lands outside at {}", land.display()));
                    }
                    if !seen.insert(land.clone()) || land == std::fs::canonicalize(&scene).unwrap() {
                        return Err(format!("accepted `{path}`, a second write of {}", land.display()));
                    }
                }
                let Ok((done, _)) = vkshade::job::resumed_frames(&job, &Shard::ALL) else {
                    return Ok(());
                };
                for k in done {
                    *resumed += 1;
                    let frame = job.frame(k);
                    let scene = job.scene_for(&frame, &mut Default::default()).unwrap();
                    let want = (scene.image.width, scene.image.height);
                    for file in job.files_for(&frame) {
                        let size = image::image_dimensions(&file.path).ok();
                        if size != Some(want) {
                            return Err(format!("frame {k} counted done, its `{}` is {size:?}", file.path));
                        }
                    }
                }
                Ok(())
            }))
            .unwrap_or_else(|_| Err("panicked".into()))
        });
        if let Err(e) = result {
            failures.push(format!("{what}: {e}\n{}", String::from_utf8_lossy(&text)));
        }
    }
    eprintln!(
        "fuzz: {count} output mutants in {:.1} s (seed {seed}): {accepted} jobs accepted, {resumed} frames found done",
        start.elapsed().as_secs_f64()
    );
    assert!(accepted > 0 && resumed > 0 || count < 100, "the mutants reach the checks they test");
    assert!(failures.is_empty(), "{} failing mutants:\n{}", failures.len(), failures.join("\n"));
}
