//! The Vulkan renderer: a [`Scene`] in, a [`Frame`] out.
//!
//! [`Renderer::new`] opens a device; [`Renderer::prepare`] uploads a scene (vertex, index,
//! light and material buffers through staging, and its descriptor set) into a [`GpuScene`];
//! [`Renderer::draw`] renders a prepared scene and reads the pixels back. Render passes,
//! targets and pipelines are created on first use and kept, so drawing again is cheap.
//! [`Renderer::render`] does both steps for a one-off image.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use ash::vk;

use crate::draw::{self, Draw, DrawList, frame_uniforms, gpu_lights, gpu_materials};
use crate::error::{Error, Result};
use crate::frame::{Frame, PixelFormat, RenderOptions};
use crate::gpu_types::ShaderConstants;
use crate::scene::{ImageSettings, Scene};
use crate::shading::{Cull, Interpolation};
use crate::vulkan::adapter::{self, AdapterInfo};
use crate::vulkan::commands::Commands;
use crate::vulkan::conv::{map_bytes_per_pixel, map_color_format};
use crate::vulkan::debug::ValidationLog;
use crate::vulkan::descriptors::SceneDescriptors;
use crate::vulkan::device::Device;
use crate::vulkan::instance::{Instance, InstanceDesc};
use crate::vulkan::memory::{Buffer, BufferDesc};
use crate::vulkan::pipeline::{Pipeline, PipelineDesc, PipelineLayout};
use crate::vulkan::pipeline_cache::{CacheLocation, PipelineCache};
use crate::vulkan::readback;
use crate::vulkan::render_pass::{RenderPass, RenderPassDesc};
use crate::vulkan::shader::PipelineKind;
use crate::vulkan::target::{RenderTarget, TargetDesc};
use crate::vulkan::upload::{Upload, upload};

/// How to open the renderer.
#[derive(Debug, Clone, Default)]
pub struct RendererDesc {
    /// Device by index or name substring (see [`adapter::select`]); `None` picks a GPU if
    /// there is one, else lavapipe.
    pub device: Option<String>,
    /// Enable `VK_LAYER_KHRONOS_validation`, recording its messages.
    pub validation: bool,
    /// Print validation messages to stderr too.
    pub echo_validation: bool,
    /// Where the pipeline cache is kept.
    pub pipeline_cache: CacheLocation,
    /// A Vulkan loader library to use instead of the system's.
    pub loader: Option<PathBuf>,
}

impl RendererDesc {
    /// Settings from the environment: `VKSHADE_DEVICE` (selector), `VKSHADE_VALIDATION=1`,
    /// `VKSHADE_VULKAN_LOADER` (path of a loader library).
    pub fn from_env() -> RendererDesc {
        let var = |k| std::env::var(k).ok().filter(|v| !v.is_empty());
        RendererDesc {
            device: var("VKSHADE_DEVICE"),
            validation: var("VKSHADE_VALIDATION").is_some_and(|v| v != "0"),
            echo_validation: false,
            pipeline_cache: CacheLocation::UserCache,
            loader: var("VKSHADE_VULKAN_LOADER").map(PathBuf::from),
        }
    }
}

/// A device with everything needed to draw scenes on it.
pub struct Renderer {
    // Declared child-first: fields drop in this order, after `Drop::drop` waited for the GPU.
    readback: Option<Buffer>,
    depth_readback: Option<Buffer>,
    target: Option<RenderTarget>,
    pipelines: HashMap<PipelineDesc, Pipeline>,
    passes: HashMap<RenderPassDesc, RenderPass>,
    cache: PipelineCache,
    layout: PipelineLayout,
    commands: Commands,
    device: Arc<Device>,
}

/// A scene uploaded to the device, ready to draw any number of times.
pub struct GpuScene {
    descriptors: SceneDescriptors,
    geometries: Vec<GpuGeometry>,
    _frame: Buffer,
    _lights: Buffer,
    _materials: Buffer,
    _light_products: Buffer,
    draws: Vec<Draw>,
    /// With `FLAG_CLAMP` set; [`shader_constants`] clears it for float output.
    constants: ShaderConstants,
    /// The mode it was prepared for (faceted needs its own vertex data).
    pub interpolation: Interpolation,
    pub image: ImageSettings,
    pub cull: Cull,
}

struct GpuGeometry {
    vertices: Buffer,
    indices: Buffer,
    faceted: Option<Buffer>,
}

impl Renderer {
    /// Loads Vulkan, picks and opens a device.
    pub fn new(desc: &RendererDesc) -> Result<Renderer> {
        let instance = Instance::new(&InstanceDesc {
            validation: desc.validation,
            echo_validation: desc.echo_validation,
            loader: desc.loader.clone(),
        })?;
        let adapters = AdapterInfo::enumerate(&instance)?;
        let adapter = adapter::select(&adapters, desc.device.as_deref())?;
        let device = Device::new(&instance, adapter)?;
        Ok(Renderer {
            readback: None,
            depth_readback: None,
            target: None,
            pipelines: HashMap::new(),
            passes: HashMap::new(),
            cache: PipelineCache::new(&device, &desc.pipeline_cache)?,
            layout: PipelineLayout::new(&device)?,
            commands: Commands::new(&device)?,
            device,
        })
    }

    /// The device this renderer draws on.
    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// What the device is.
    pub fn adapter(&self) -> &AdapterInfo {
        &self.device.info
    }

    /// The validation layer's messages (when validation is on); keep the `Arc` past the
    /// renderer's drop to see messages about destruction too.
    pub fn validation_log(&self) -> Option<Arc<ValidationLog>> {
        self.device.instance.validation_log()
    }

    /// Bytes of pipeline cache found on disk when the renderer opened (0: cold cache).
    pub fn pipeline_cache_loaded_bytes(&self) -> usize {
        self.cache.loaded_bytes()
    }

    /// Uploads `scene` and renders it.
    pub fn render(&mut self, scene: &Scene, options: &RenderOptions) -> Result<Frame> {
        let gpu = self.prepare(scene)?;
        self.draw(&gpu, options)
    }

    /// Checks that the device can render `image` into `format`.
    pub fn check_image(&self, image: &ImageSettings, format: PixelFormat) -> Result<()> {
        let info = &self.device.info;
        let max = info.max_image_side();
        if image.width > max || image.height > max {
            return Err(Error::Unsupported(format!(
                "image {}x{} is larger than {}'s limit of {max} pixels per side (maxImageDimension2D)",
                image.width, image.height, info.name
            )));
        }
        if !info.supports_samples(image.samples) {
            return Err(Error::Unsupported(format!(
                "{} cannot render {} samples per pixel",
                info.name, image.samples
            )));
        }
        let bytes = target_bytes(image, format);
        if info.device_local_bytes > 0 && bytes > info.device_local_bytes {
            return Err(Error::OutOfDeviceMemory {
                what: format!(
                    "a {}x{} render target with {} samples",
                    image.width, image.height, image.samples
                ),
                bytes,
                device: info.name.clone(),
            });
        }
        Ok(())
    }

    /// Uploads `scene`'s geometry, lights and materials.
    pub fn prepare(&mut self, scene: &Scene) -> Result<GpuScene> {
        let list = DrawList::new(scene, scene.shading.interpolation);
        let lights = gpu_lights(scene);
        let constants = draw::shader_constants(scene, true);
        let frame = frame_uniforms(scene);
        let (materials, light_products) = gpu_materials(scene);
        let lights_bytes = storage_bytes(&lights);
        let materials_bytes = storage_bytes(&materials);
        let light_products_bytes = storage_bytes(&light_products);
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let mut uploads = vec![
            Upload {
                name: "frame uniforms",
                bytes: bytemuck::bytes_of(&frame),
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
            },
            Upload { name: "lights", bytes: &lights_bytes, usage: storage },
            Upload { name: "materials", bytes: &materials_bytes, usage: storage },
            Upload { name: "light products", bytes: &light_products_bytes, usage: storage },
        ];
        for g in &list.geometries {
            uploads.push(Upload {
                name: "vertices",
                bytes: bytemuck::cast_slice(&g.vertices),
                usage: vk::BufferUsageFlags::VERTEX_BUFFER,
            });
            uploads.push(Upload {
                name: "indices",
                bytes: bytemuck::cast_slice(&g.indices),
                usage: vk::BufferUsageFlags::INDEX_BUFFER,
            });
            if !g.faceted.is_empty() {
                uploads.push(Upload {
                    name: "faceted vertices",
                    bytes: bytemuck::cast_slice(&g.faceted),
                    usage: vk::BufferUsageFlags::VERTEX_BUFFER,
                });
            }
        }
        let mut buffers = upload(&self.device, &mut self.commands, &uploads)?.into_iter();
        let frame = buffers.next().expect("uploaded");
        let lights = buffers.next().expect("uploaded");
        let materials = buffers.next().expect("uploaded");
        let light_products = buffers.next().expect("uploaded");
        let geometries = list
            .geometries
            .iter()
            .map(|g| GpuGeometry {
                vertices: buffers.next().expect("uploaded"),
                indices: buffers.next().expect("uploaded"),
                faceted: if g.faceted.is_empty() { None } else { buffers.next() },
            })
            .collect();
        let descriptors = SceneDescriptors::new(
            &self.device,
            &self.layout,
            [&frame, &lights, &materials, &light_products],
        )?;
        Ok(GpuScene {
            descriptors,
            geometries,
            _frame: frame,
            _lights: lights,
            _materials: materials,
            _light_products: light_products,
            draws: list.draws,
            constants,
            interpolation: scene.shading.interpolation,
            image: scene.image,
            cull: scene.shading.cull,
        })
    }

    /// Creates (once) the render pass, target and pipeline that drawing `scene` needs.
    /// Returns the key of the pipeline it made ready.
    pub fn warm(
        &mut self,
        scene: &GpuScene,
        options: &RenderOptions,
        kind: PipelineKind,
    ) -> Result<PipelineDesc> {
        self.check_image(&scene.image, options.format)?;
        let pass = pass_desc(&scene.image, options);
        if !self.passes.contains_key(&pass) {
            self.passes.insert(pass, RenderPass::new(&self.device, &pass)?);
        }
        let target = TargetDesc { width: scene.image.width, height: scene.image.height, pass };
        if self.target.as_ref().map(|t| t.desc) != Some(target) {
            self.target = None;
            self.target = Some(RenderTarget::new(&self.device, &self.passes[&pass], &target)?);
        }
        let pipeline =
            PipelineDesc { kind, cull: scene.cull, constants: shader_constants(scene, options), pass };
        if !self.pipelines.contains_key(&pipeline) {
            let p = Pipeline::new(&self.device, &self.layout, &self.passes[&pass], &self.cache, &pipeline)?;
            self.pipelines.insert(pipeline, p);
            if let Err(e) = self.cache.save() {
                eprintln!("warning: pipeline cache not saved: {e}");
            }
        }
        let pixel_bytes = u64::from(scene.image.width) * u64::from(scene.image.height);
        let color_bytes = pixel_bytes * map_bytes_per_pixel(pass.color_format);
        if self.readback.as_ref().map(|b| b.size) != Some(color_bytes) {
            self.readback = None;
            self.readback =
                Some(Buffer::new(&self.device, &BufferDesc::readback("colour readback", color_bytes))?);
        }
        if pass.keep_depth && self.depth_readback.as_ref().map(|b| b.size) != Some(pixel_bytes * 4) {
            self.depth_readback = None;
            self.depth_readback =
                Some(Buffer::new(&self.device, &BufferDesc::readback("depth readback", pixel_bytes * 4))?);
        }
        Ok(pipeline)
    }

    /// Renders a prepared scene in the mode it was prepared for.
    pub fn draw(&mut self, scene: &GpuScene, options: &RenderOptions) -> Result<Frame> {
        self.draw_with(scene, options, scene.interpolation.into())
    }

    /// Renders a prepared scene with pipeline `kind` (faceted only if prepared faceted).
    pub fn draw_with(
        &mut self,
        scene: &GpuScene,
        options: &RenderOptions,
        kind: PipelineKind,
    ) -> Result<Frame> {
        assert!(
            !kind.faceted_vertices() || scene.interpolation == Interpolation::Faceted,
            "the faceted pipeline needs a scene prepared for faceted interpolation"
        );
        let key = self.warm(scene, options, kind)?;
        let pass = key.pass;
        let pipeline = self.pipelines[&key].raw;
        let render_pass = self.passes[&pass].raw;
        let target = self.target.as_ref().expect("warmed");
        let color = self.readback.as_ref().expect("warmed");
        let depth = if pass.keep_depth { self.depth_readback.as_ref() } else { None };
        let (w, h) = (scene.image.width, scene.image.height);
        let layout = self.layout.raw;
        self.commands.run(|d, cmd| {
            record_pass(d, cmd, render_pass, target, pipeline, layout, scene, kind);
            readback::record_copy(d, cmd, target.output(), color, (w, h), vk::ImageAspectFlags::COLOR);
            if let Some(depth) = depth {
                readback::record_copy(d, cmd, &target.depth, depth, (w, h), vk::ImageAspectFlags::DEPTH);
            }
        })?;
        Ok(Frame {
            color: readback::read_pixels(color, w, h, options.format == PixelFormat::Rgba32Float),
            depth: depth.map(|b| readback::read_depth(b, w, h)),
        })
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let _ = self.device.wait_idle();
    }
}

/// The bytes of a storage buffer holding `items`: a storage buffer cannot be empty, so none
/// (no lights, say) still get one zeroed, unread element.
fn storage_bytes<T: bytemuck::Pod>(items: &[T]) -> Vec<u8> {
    if items.is_empty() { vec![0u8; size_of::<T>()] } else { bytemuck::cast_slice(items).to_vec() }
}

/// The pipeline's specialisation constants for drawing `scene` into `options.format`.
fn shader_constants(scene: &GpuScene, options: &RenderOptions) -> ShaderConstants {
    let mut constants = scene.constants;
    if options.format == PixelFormat::Rgba32Float {
        constants.flags &= !crate::shader_defines::FLAG_CLAMP;
    }
    constants
}

fn pass_desc(image: &ImageSettings, options: &RenderOptions) -> RenderPassDesc {
    RenderPassDesc {
        color_format: map_color_format(options.format, image.color),
        samples: image.samples,
        keep_depth: options.read_depth && image.samples == 1,
    }
}

/// Bytes of the colour (multisampled and resolved), depth and readback memory of a render.
fn target_bytes(image: &ImageSettings, format: PixelFormat) -> u64 {
    let pixels = u64::from(image.width) * u64::from(image.height);
    let color = if format == PixelFormat::Rgba32Float { 16 } else { 4 };
    let samples = u64::from(image.samples);
    pixels * (samples * (color + 4) + if samples > 1 { color } else { 0 } + color)
}

/// Records the render pass: clear, bind, one draw per (object, material group).
#[allow(clippy::too_many_arguments)] // the pieces of one recording, all borrowed
fn record_pass(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    render_pass: vk::RenderPass,
    target: &RenderTarget,
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    scene: &GpuScene,
    kind: PipelineKind,
) {
    let (w, h) = (scene.image.width, scene.image.height);
    let clear = [
        vk::ClearValue { color: vk::ClearColorValue { float32: scene.image.background.to_array() } },
        vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } },
    ];
    let area =
        vk::Rect2D { offset: vk::Offset2D { x: 0, y: 0 }, extent: vk::Extent2D { width: w, height: h } };
    let begin = vk::RenderPassBeginInfo::default()
        .render_pass(render_pass)
        .framebuffer(target.framebuffer())
        .render_area(area)
        .clear_values(&clear);
    let viewport =
        vk::Viewport { x: 0.0, y: 0.0, width: w as f32, height: h as f32, min_depth: 0.0, max_depth: 1.0 };
    // SAFETY: recording into the command buffer `Commands::run` began; every handle is alive
    // until the submission completes (the caller borrows them across `run`).
    unsafe {
        d.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
        d.cmd_set_viewport(cmd, 0, &[viewport]);
        d.cmd_set_scissor(cmd, 0, &[area]);
        d.cmd_bind_descriptor_sets(
            cmd,
            vk::PipelineBindPoint::GRAPHICS,
            layout,
            0,
            &[scene.descriptors.set],
            &[],
        );
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let mut bound = None;
        for draw in &scene.draws {
            let geometry = &scene.geometries[draw.geometry];
            if bound != Some(draw.geometry) {
                if kind.faceted_vertices() {
                    let faceted = geometry.faceted.as_ref().expect("prepared faceted");
                    d.cmd_bind_vertex_buffers(cmd, 0, &[faceted.raw], &[0]);
                } else {
                    d.cmd_bind_vertex_buffers(cmd, 0, &[geometry.vertices.raw], &[0]);
                    d.cmd_bind_index_buffer(cmd, geometry.indices.raw, 0, vk::IndexType::UINT32);
                }
                bound = Some(draw.geometry);
            }
            d.cmd_push_constants(cmd, layout, stages, 0, bytemuck::bytes_of(&draw.push));
            if kind.faceted_vertices() {
                d.cmd_draw(cmd, draw.count, 1, draw.first, 0);
            } else {
                d.cmd_draw_indexed(cmd, draw.count, 1, draw.first, 0, 0);
            }
        }
        d.cmd_end_render_pass(cmd);
    }
}
