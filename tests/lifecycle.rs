//! Object lifetimes on the Vulkan path: renderers created and dropped in a loop without a
//! validation message (the layer reports leaks at vkDestroyDevice), a prepared scene drawn
//! many times, the pipeline cache persisted, and real device-memory exhaustion as a typed error.

mod common;

use vkshade::frame::Passes;
use vkshade::frame::{PixelFormat, RenderOptions};
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::vulkan::CacheLocation;
use vkshade::vulkan::Program;
use vkshade::vulkan::{Buffer, BufferDesc};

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
fn a_warm_up_makes_the_pipeline_of_the_frame_and_changes_none_of_its_bytes() {
    // The bunny-like case of `vkshade render MESH`: one image of a scene of a mesh, in each
    // mode and with every pass; the warm-up draws the built-in cube in its place.
    let mut scene = common::scene(&format!(
        "[image]\nwidth = 48\nheight = 32\n[[objects]]\nmesh = \"{}\"\n",
        common::data("meshes/suzanne.obj").display()
    ));
    for (mode, passes) in
        [("faceted", "color"), ("gouraud", "color"), ("phong", "color,normal,object_id,diffuse")]
    {
        scene.shading.interpolation = mode.parse().unwrap();
        let options =
            RenderOptions { passes: Passes::parse_list(passes).unwrap(), ..RenderOptions::default() };
        let fresh = common::with_renderer(|r| r.render(&scene, &options).unwrap());
        common::with_renderer(|r| {
            r.warm_up(&scene, &options).unwrap();
            let made = r.pipeline_count();
            assert!(made >= 1, "{mode}: the warm-up made its pipelines");
            assert_eq!(r.render(&scene, &options).unwrap(), fresh, "{mode}: same bytes");
            assert_eq!(r.pipeline_count(), made, "{mode}: the frame found its pipeline made");
        });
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
            let exr = RenderOptions { format: PixelFormat::Rgba32Float, ..RenderOptions::default() };
            let depth = RenderOptions { read_depth: true, ..png };
            let first = r.draw(&gpu, &scene, &png).unwrap();
            for _ in 0..5 {
                assert_eq!(r.draw(&gpu, &scene, &png).unwrap(), first);
                assert!(r.draw(&gpu, &scene, &exr).unwrap().color.as_rgba8().is_none());
            }
            let e = r.draw(&gpu, &scene, &depth).expect_err("no depth buffer with 4 samples");
            assert!(e.to_string().contains("`depth` pass"), "{e}");
            scene.image.samples = 1;
            let d = r.draw(&gpu, &scene, &depth).unwrap().depth.expect("depth read back");
            assert!(d.iter().any(|&z| z < 1.0) && d.contains(&1.0), "sphere over cleared depth");
            scene.image.samples = 4;
        }
    });
}

#[test]
fn one_upload_draws_many_views_the_same_as_fresh_renders() {
    // The camera, the camera-fixed default lights, a material value and the mode change between
    // views; the geometry is uploaded once (for both modes). Each frame equals a render that
    // uploads its scene anew.
    let base = common::scene(
        "[image]\nwidth = 40\nheight = 30\n[[objects]]\nmesh = \"cube\"\nrotate = [20, 30, 0]\n",
    );
    let modes = [vkshade::shading::Interpolation::Faceted, vkshade::shading::Interpolation::Phong];
    let views: Vec<_> = (0..4)
        .map(|k| {
            let mut s = base.clone();
            let turn = vkshade::camera::CameraSpec { azimuth: Some(25.0 * k as f32), ..Default::default() };
            s.set_camera(turn.resolve(s.bounding_sphere(), 40, 30).unwrap());
            s.materials[0].shininess = 5.0 + 20.0 * k as f32;
            s.shading.interpolation = modes[k % 2];
            s
        })
        .collect();
    let fresh: Vec<_> = views.iter().map(common::render).collect();
    assert_ne!(fresh[0], fresh[2], "the views differ");
    assert_ne!(views[0].lights, views[1].lights, "the default rig turns with the camera");
    common::with_renderer(|r| {
        let gpu = r.prepare_for(&base, &modes).unwrap();
        for (view, expected) in views.iter().zip(&fresh) {
            assert_eq!(&r.draw(&gpu, view, &RenderOptions::default()).unwrap(), expected);
        }
    });
}

#[test]
fn each_mode_uploads_what_it_reads_in_place_or_staged_with_the_same_bytes() {
    // A mirrored object (re-wound indices) beside a plain one, with vertex colours on one mesh
    // (so every geometry carries colour buffers).
    use vkshade::shading::Interpolation::{Faceted, Gouraud, Phong};
    let mut scene = common::scene(
        "[image]\nwidth = 40\nheight = 30\n[[objects]]\nmesh = \"sphere\"\nscale = [-1, 1, 1]\n\
         translate = [-0.6, 0, 0]\n[[objects]]\nmesh = \"cube\"\nscale = 0.5\ntranslate = [0.6, 0, 0]\n",
    );
    let mut mesh = (*scene.objects[1].mesh).clone();
    mesh.colors = Some(mesh.positions.iter().map(|p| 0.5 + 0.5 * *p).collect());
    scene.objects[1].mesh = std::sync::Arc::new(mesh);
    let in_mode = |mode| {
        let mut s = scene.clone();
        s.shading.interpolation = mode;
        s
    };
    let expected: Vec<_> = [Faceted, Gouraud, Phong].map(|m| common::render(&in_mode(m))).into();
    let [sphere, cube] = [0, 1].map(|i| &*scene.objects[i].mesh);
    let vec3s = |n: usize| (n * 12) as u64;
    // Drawn in place on a device that imports host memory: the sphere's positions and normals
    // (its indices are re-wound: mirrored), the cube's positions, normals, indices and colours.
    let own = vec3s(2 * sphere.positions.len() + 3 * cube.positions.len()) + 4 * cube.indices.len() as u64;
    for staged in [false, true] {
        let desc = RendererDesc { staged_uploads: staged, ..common::renderer_desc() };
        common::with_renderer_from(&desc, |r| {
            let imports = r.adapter().host_import_alignment.is_some() && !staged;
            let lavapipe_imports = r.adapter().host_import_alignment.is_some() || !r.adapter().is_lavapipe();
            assert!(lavapipe_imports, "lavapipe (22.3 and later) has VK_EXT_external_memory_host");
            let lavapipe_in_parts = r.adapter().draws_in_parts() || !r.adapter().is_lavapipe();
            assert!(lavapipe_in_parts, "lavapipe writes timestamps: its frames are drawn in parts");
            let faceted = r.prepare(&in_mode(Faceted)).unwrap();
            assert_eq!(faceted.in_place_bytes(), 0, "faceted vertices are made, not a mesh's own");
            assert!(faceted.has_faceted() && !faceted.has_smooth(), "faceted uploads only its own vertices");
            assert!(!faceted.can_draw(&in_mode(Phong), Program::Shaded(Phong)));
            assert_eq!(r.draw(&faceted, &in_mode(Faceted), &RenderOptions::default()).unwrap(), expected[0]);
            let phong = r.prepare(&in_mode(Phong)).unwrap();
            assert!(
                phong.has_smooth() && !phong.has_faceted(),
                "the smooth modes upload no faceted vertices"
            );
            assert!(phong.can_draw(&in_mode(Gouraud), Program::Unlit));
            assert_eq!(phong.in_place_bytes(), if imports { own } else { 0 }, "staged: {staged}");
            let all = r.prepare_for(&scene, &[Faceted, Phong]).unwrap();
            for (mode, expected) in [Faceted, Gouraud, Phong].into_iter().zip(&expected) {
                let from_one = if mode == Faceted { &faceted } else { &phong };
                let s = in_mode(mode);
                assert_eq!(&r.draw(from_one, &s, &RenderOptions::default()).unwrap(), expected, "{mode:?}");
                assert_eq!(&r.draw(&all, &s, &RenderOptions::default()).unwrap(), expected, "{mode:?}, both");
            }
        });
    }
}

#[test]
fn frames_in_flight_come_back_in_order_and_outlive_their_scene() {
    common::with_renderer(|r| {
        let mut scene = small_scene();
        let gpu = r.prepare(&scene).unwrap();
        let mut expected = Vec::new();
        let mut submitted = Vec::new();
        for k in 0..3 {
            scene.image.background = glam::Vec4::new(0.1 * k as f32, 0.0, 0.0, 1.0);
            expected.push(r.draw(&gpu, &scene, &RenderOptions::default()).unwrap());
            submitted.push(r.submit(&gpu, &scene, &RenderOptions::default()).unwrap());
        }
        drop(gpu); // the frames on the GPU keep its buffers alive
        let rendered: Vec<_> = submitted.into_iter().map(|f| f.wait().unwrap()).collect();
        for (frame, expected) in rendered.iter().zip(&expected) {
            assert_eq!(&frame.to_frame(), expected);
        }
        // Sent to another thread and dropped there, a frame's slot goes back to the renderer.
        std::thread::scope(|s| {
            for frame in rendered {
                s.spawn(move || assert_eq!(frame.dimensions(), (32, 24)));
            }
        });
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
    let _fence = unsafe { vkshade::vulkan::ash_device(r.device()).create_fence(&info, None) }.unwrap();
    drop(r);
    let messages = log.messages();
    assert!(messages.iter().any(|m| m.contains("VkFence")), "no leak report: {messages:?}");
}
