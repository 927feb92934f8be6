//! Object lifetimes on the Vulkan path: renderers created and dropped in a loop without a
//! validation message (the layer reports leaks at vkDestroyDevice), a prepared scene drawn
//! many times, the pipeline cache persisted, and real device-memory exhaustion as a typed error.

mod common;

use vkshade::frame::{PixelFormat, RenderOptions};
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::vulkan::memory::{Buffer, BufferDesc};
use vkshade::vulkan::pipeline_cache::CacheLocation;

fn small_scene() -> vkshade::scene::Scene {
    common::scene("[image]\nwidth = 32\nheight = 24\nsamples = 4\n[[objects]]\nmesh = \"sphere\"\n")
}

#[test]
fn renderers_created_and_dropped_in_a_loop_leak_nothing() {
    let scene = small_scene();
    let first = common::render(&scene);
    for _ in 0..15 {
        assert_eq!(common::render(&scene), first, "same scene, same bytes");
    }
}

#[test]
fn a_prepared_scene_draws_many_times_in_every_format() {
    common::with_renderer(|r| {
        let mut scene = small_scene();
        for mode in [vkshade::shading::Interpolation::Faceted, vkshade::shading::Interpolation::Phong] {
            scene.shading.interpolation = mode;
            let gpu = r.prepare(&scene).unwrap();
            let png = RenderOptions::default();
            let exr = RenderOptions { format: PixelFormat::Rgba32Float, read_depth: false };
            let depth = RenderOptions { read_depth: true, ..png };
            let first = r.draw(&gpu, &png).unwrap();
            for _ in 0..5 {
                assert_eq!(r.draw(&gpu, &png).unwrap(), first);
                assert!(r.draw(&gpu, &exr).unwrap().color.as_rgba8().is_none());
            }
            scene.image.samples = 1;
            let single = r.prepare(&scene).unwrap();
            let d = r.draw(&single, &depth).unwrap().depth.expect("depth read back");
            assert!(d.iter().any(|&z| z < 1.0) && d.contains(&1.0), "sphere over cleared depth");
            scene.image.samples = 4;
        }
    });
}

#[test]
fn the_pipeline_cache_is_written_and_read_back() {
    let dir = common::scratch("pipeline-cache");
    let desc = RendererDesc {
        device: Some(common::test_device()),
        validation: true,
        pipeline_cache: CacheLocation::Dir(dir.clone()),
        ..Default::default()
    };
    let mut r = Renderer::new(&desc).unwrap();
    assert_eq!(r.pipeline_cache_loaded_bytes(), 0, "cold");
    r.render(&small_scene(), &RenderOptions::default()).unwrap();
    drop(r);
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let r = Renderer::new(&desc).unwrap();
    assert!(r.pipeline_cache_loaded_bytes() >= 32, "warm: the saved header and data were accepted");
    // A corrupt file is ignored, not fed to the driver.
    drop(r);
    std::fs::write(&files[0], b"garbage").unwrap();
    assert_eq!(Renderer::new(&desc).unwrap().pipeline_cache_loaded_bytes(), 0);
}

#[test]
fn device_out_of_memory_is_a_typed_error() {
    common::with_renderer(|r| {
        let heap = r.adapter().device_local_bytes;
        let desc = BufferDesc::readback("huge readback", heap + (1 << 20));
        match Buffer::new(r.device(), &desc) {
            Err(vkshade::Error::OutOfDeviceMemory { what, .. }) => assert_eq!(what, "huge readback"),
            Err(e) => panic!("expected OutOfDeviceMemory, got {e}"),
            Ok(_) => panic!("a buffer larger than the heap was allocated"),
        }
    });
}

#[test]
fn the_validation_layer_reports_an_object_left_at_device_destruction() {
    // Guards the leak check itself: a fence made behind vkshade's back and never destroyed
    // must be reported when the device goes.
    let r = common::renderer();
    let log = r.validation_log().unwrap();
    let info = ash::vk::FenceCreateInfo::default();
    // SAFETY: a plain object creation on a live device; leaking it is the point.
    let _fence = unsafe { r.device().raw().create_fence(&info, None) }.unwrap();
    drop(r);
    let messages = log.messages();
    assert!(messages.iter().any(|m| m.contains("VkFence")), "no leak report: {messages:?}");
}
