//! Shared by the GPU tests: a renderer on lavapipe with the validation layer on (any message
//! fails the test), scenes from TOML text, and pixel access. No test skips: a machine without
//! Vulkan fails them, with the error saying what to install.

#![allow(dead_code)] // each test binary uses a different part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use vkshade::frame::{Frame, RenderOptions};
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::scene::Scene;
use vkshade::vulkan::CacheLocation;

/// The device the tests run on: `VKSHADE_TEST_DEVICE`, default lavapipe.
pub fn test_device() -> String {
    std::env::var("VKSHADE_TEST_DEVICE").unwrap_or_else(|_| "llvmpipe".to_string())
}

/// The settings of [`renderer`].
pub fn renderer_desc() -> RendererDesc {
    RendererDesc {
        device: Some(test_device()),
        validation: true,
        echo_validation: true,
        pipeline_cache: CacheLocation::Off,
        loader: None,
        staged_uploads: false,
        copied_readback: false,
    }
}

/// A renderer with validation on; panics (fails the test) if there is none.
pub fn renderer() -> Renderer {
    renderer_from(&renderer_desc())
}

/// A renderer of `desc`; panics (fails the test) if there is none.
pub fn renderer_from(desc: &RendererDesc) -> Renderer {
    Renderer::new(desc).unwrap_or_else(|e| panic!("no Vulkan renderer for the tests: {e}"))
}

/// Runs `f` with a fresh validated renderer, then drops it and fails on any validation message
/// (including leaks, which the layer reports at vkDestroyDevice) or if the device outlived
/// the renderer (a wrapper kept alive, so its handle never reached vkDestroy*).
pub fn with_renderer<T>(f: impl FnOnce(&mut Renderer) -> T) -> T {
    with_renderer_from(&renderer_desc(), f)
}

/// [`with_renderer`] with a renderer of `desc` (validation on).
pub fn with_renderer_from<T>(desc: &RendererDesc, f: impl FnOnce(&mut Renderer) -> T) -> T {
    let mut r = renderer_from(desc);
    let log = r.validation_log().expect("validation is on");
    let device = std::sync::Arc::downgrade(r.device());
    let out = f(&mut r);
    drop(r);
    assert!(device.upgrade().is_none(), "the device outlived its renderer: a Vulkan object was leaked");
    let messages = log.messages();
    assert!(messages.is_empty(), "validation layer reported:\n{}", messages.join("\n"));
    out
}

/// Renders `scene` to RGBA8 on the test device.
pub fn render(scene: &Scene) -> Frame {
    render_with(scene, &RenderOptions::default())
}

/// Renders `scene` with `options` on the test device.
pub fn render_with(scene: &Scene, options: &RenderOptions) -> Frame {
    with_renderer(|r| r.render(scene, options).unwrap_or_else(|e| panic!("render failed: {e}")))
}

/// `tests/data/...`.
pub fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(path)
}

/// A scene from TOML text whose mesh paths resolve in `tests/data/obj`.
pub fn scene(toml: &str) -> Scene {
    vkshade::scene::parse_with_base(toml, None, Some(&data("obj")))
        .unwrap_or_else(|e| panic!("test scene does not parse: {e}\n{toml}"))
}

/// RGBA8 pixel (x, y).
pub fn pixel(frame: &Frame, x: u32, y: u32) -> [u8; 4] {
    frame.color.as_rgba8().expect("8-bit frame").get_pixel(x, y).0
}

/// A scratch directory for one test, emptied first.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the `vkshade` binary in `dir` on the test device, with a pipeline cache of its own.
pub fn vkshade(args: &[&str], dir: &Path) -> Output {
    vkshade_command(args, dir).output().expect("vkshade runs")
}

/// The command [`vkshade`] runs, to add to (environment, stdio) before running it.
pub fn vkshade_command(args: &[&str], dir: &Path) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_vkshade"));
    cmd.args(args)
        .current_dir(dir)
        .env("VKSHADE_DEVICE", test_device())
        .env("VKSHADE_CACHE_DIR", dir.join("cache"));
    cmd
}

/// What a run printed on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts that a run `what` failed as bad input must: exit status 1 (2 for a malformed
/// command line, where `usage` allows it), no panic, and one `error: ` line (warnings aside)
/// holding every needle; its stderr.
pub fn assert_one_error(o: &Output, what: &str, usage: bool, needles: &[&str]) -> String {
    let err = stderr(o);
    let code = o.status.code();
    assert!(code == Some(1) || usage && code == Some(2), "{what} must fail: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(lines.len(), 1, "one line: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    for n in needles {
        assert!(lines[0].contains(n), "`{n}` missing from: {}", lines[0]);
    }
    err
}
