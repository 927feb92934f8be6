//! The Vulkan renderer, split by how long things live:
//!
//! - **device** ([`Renderer`]): instance, device, the pipeline layout, render passes, pipelines
//!   and their cache (`pipelines`), the command buffer for uploads, the pool of frame slots;
//! - **scene** ([`GpuScene`], `scene`): the geometry of a scene's meshes, uploaded once;
//! - **view** (`view::ViewData`): camera, lights, materials and draws of one frame,
//!   built from a [`Scene`] on the CPU and written into a frame slot — so one prepared scene
//!   draws any number of cameras, light rigs and material values without re-uploading a mesh;
//! - **frame** (`frames`): a slot per frame in flight (command buffer, fence, target,
//!   readback and view buffers). [`Renderer::submit`] returns at once with a
//!   [`SubmittedFrame`]; the CPU can record the next frame, or encode the last one, while the
//!   GPU renders.
//!
//! [`Renderer::render`] and [`Renderer::draw`] do it all for one image and wait.
//! `capabilities` says what a device can render before anything is made.

pub(crate) mod capabilities;
pub(crate) mod frames;
pub(crate) mod pipelines;
pub(crate) mod scene;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use crate::draw;
use crate::draw::Piece;
use crate::draw::gpu_types::FacetedVertex;
use crate::draw::view::ViewData;
use crate::error::{Error, Result};
use crate::frame::attachments::{ColorFormat, DEPTH_CLEAR, PassAttachment, PassGroups};
use crate::frame::passes::{Pass, Viewpoint};
use crate::frame::{Frame, PixelFormat, RenderOptions};
use crate::scene::{ImageSettings, Scene};
use crate::shading::Interpolation;
use crate::vulkan::adapter::{self, AdapterInfo};
use crate::vulkan::commands::CommandBuffer;
use crate::vulkan::debug::ValidationLog;
use crate::vulkan::descriptors::ViewDescriptors;
use crate::vulkan::device::Device;
use crate::vulkan::encoder::{Clear, Encoder, PassEncoder};
use crate::vulkan::instance::{Instance, InstanceDesc};
use crate::vulkan::memory::{Buffer, writes_in_place};
use crate::vulkan::pick::PickPipeline;
use crate::vulkan::pipeline::{PipelineDesc, PipelineLayout};
use crate::vulkan::pipeline_cache::CacheLocation;
use crate::vulkan::query::TimestampQueries;
use crate::vulkan::render_pass::{RenderPassDesc, Role};
use crate::vulkan::shader::Program;
use crate::vulkan::target::{RenderTarget, TargetDesc};
use crate::vulkan::upload::UploadPath;

pub use frames::{RenderedFrame, SubmittedFrame};
pub use scene::GpuScene;

use frames::{FrameShape, FrameSlot, Readback, SlotPool};
use pipelines::{Bound, Pipelines};
use scene::{GpuGeometry, SceneGeometry};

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
    /// Fill vertex and index buffers through a staging buffer even where the device lets the
    /// CPU write them in place (`crate::vulkan::memory::writes_in_place`): the path of a
    /// discrete GPU without resizable BAR, for testing it anywhere.
    pub staged_uploads: bool,
    /// Copy the colour and pass images into readback buffers even where the host could read
    /// them in place ([`AdapterInfo::reads_color_in_place`]): a discrete GPU's path, for
    /// testing it anywhere.
    pub copied_readback: bool,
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
            staged_uploads: false,
            copied_readback: false,
        }
    }
}

/// A device with everything needed to draw scenes on it.
pub struct Renderer {
    // Declared child-first: fields drop in this order, after `Drop::drop` waited for the GPU.
    slots: Arc<SlotPool>,
    uploads: CommandBuffer,
    pipelines: Pipelines,
    device: Arc<Device>,
    staged_uploads: bool,
    copied_readback: bool,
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
            slots: Arc::new(Mutex::new(Vec::new())),
            uploads: CommandBuffer::new(&device, "upload commands")?,
            pipelines: Pipelines::new(&device, &desc.pipeline_cache)?,
            device,
            staged_uploads: desc.staged_uploads,
            copied_readback: desc.copied_readback,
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
        self.pipelines.cache_loaded_bytes()
    }

    /// How many graphics pipelines the renderer holds: one per pipeline description (mode,
    /// compiled-in scene options, render pass) it has drawn with, kept for its lifetime.
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.count()
    }

    /// Checks that the device can render `image` into `format`.
    pub fn check_image(&self, image: &ImageSettings, format: PixelFormat) -> Result<()> {
        let color = ColorFormat::new(format, image.color);
        capabilities::check_image(&self.device.info, image, color)
    }

    /// Makes the pipelines `scene` needs for `options` and draws `scene` once into a small
    /// target, with its meshes replaced by a stand-in (the built-in cube), so that the first
    /// real frame finds them ready: lavapipe compiles its shader variants at a pipeline's first
    /// draw, which is 25-30 ms of a single 1080p image (the Stanford bunny's). Worth it only
    /// where something else runs meanwhile: `vkshade render` warms up while a mesh loads. It
    /// changes no later output (the pipelines are what the frame would make itself); a
    /// stand-in differs from the real scene only where the meshes decide the pipeline (vertex
    /// colours), and then the real frame makes its own.
    pub fn warm_up(&mut self, scene: &Scene, options: &RenderOptions) -> Result<()> {
        let mut stand_in = scene.clone();
        let cube = Arc::new(crate::mesh::builtin::builtin("cube").expect("the cube is built in"));
        for object in &mut stand_in.objects {
            object.mesh = cube.clone();
        }
        stand_in.image.width = stand_in.image.width.min(16);
        stand_in.image.height = stand_in.image.height.min(16);
        self.render(&stand_in, options).map(drop)
    }

    /// Uploads `scene` and renders it: one image, waited for.
    pub fn render(&mut self, scene: &Scene, options: &RenderOptions) -> Result<Frame> {
        let gpu = self.prepare(scene)?;
        self.draw(&gpu, scene, options)
    }

    /// Uploads the geometry of `scene` for its own interpolation mode.
    pub fn prepare(&mut self, scene: &Scene) -> Result<GpuScene> {
        self.prepare_for(scene, &[scene.shading.interpolation])
    }

    /// Uploads the geometry of `scene` for drawing in any of `modes`: faceted reads vertex
    /// data of its own and the other modes (and the unlit baseline) another, each made only
    /// if one of its modes is asked for.
    pub fn prepare_for(&mut self, scene: &Scene, modes: &[Interpolation]) -> Result<GpuScene> {
        let path = if self.staged_uploads || !writes_in_place(&self.device) {
            UploadPath::Staged
        } else {
            UploadPath::InPlace
        };
        scene::prepare(&self.device, &mut self.uploads, scene, modes, path)
    }

    /// Renders `scene` (its camera, lights, materials and mode) with the geometry `gpu`
    /// prepared from it, and waits for the pixels.
    pub fn draw(&mut self, gpu: &GpuScene, scene: &Scene, options: &RenderOptions) -> Result<Frame> {
        Ok(self.submit(gpu, scene, options)?.wait()?.to_frame())
    }

    /// Records and submits a frame of `scene` drawn with `gpu`; returns without waiting.
    pub fn submit(
        &mut self,
        gpu: &GpuScene,
        scene: &Scene,
        options: &RenderOptions,
    ) -> Result<SubmittedFrame> {
        self.submit_program(gpu, scene, options, Program::Shaded(scene.shading.interpolation))
    }

    /// [`Self::submit`] with the pipeline's `program` chosen by the caller (the benchmarks
    /// draw the unlit baseline). Panics if `gpu` was not prepared for `scene` and `program`
    /// ([`GpuScene::can_draw`]).
    pub fn submit_program(
        &mut self,
        gpu: &GpuScene,
        scene: &Scene,
        options: &RenderOptions,
        program: Program,
    ) -> Result<SubmittedFrame> {
        assert!(
            gpu.can_draw(scene, program),
            "the scene's meshes, and the vertices its pipeline reads, must be those prepared"
        );
        let image = &scene.image;
        if options.read_depth && image.samples > 1 {
            return Err(Error::DepthNotResolved { samples: image.samples });
        }
        let format = ColorFormat::new(options.format, image.color);
        capabilities::check_image(&self.device.info, image, format)?;
        let view = ViewData::new(scene, &gpu.geometry.keys, format);
        let samples = image.samples;
        let desc = self.pipeline_desc(scene, options, program);
        debug_assert_eq!(desc.constants, view.constants);
        let pass = desc.pass;
        let target = TargetDesc { width: image.width, height: image.height, pass };
        let mut slot = self.take_slot()?;
        let clear = Clear { color: image.clear_color().to_array(), depth: DEPTH_CLEAR };
        let recorded = self.record(&mut slot, gpu, &view, &desc, &target, clear);
        match recorded.and_then(|()| slot.commands.submit()) {
            Ok(()) => {
                slot.geometry = Some(gpu.geometry.clone());
                let shape = FrameShape {
                    width: image.width,
                    height: image.height,
                    format,
                    depth: options.read_depth && samples == 1,
                    depth_kept: pass.keep_depth,
                    samples,
                    straight_alpha: image.transparent(),
                    passes: options.passes.with(Pass::Color),
                    viewpoint: Viewpoint::of(&scene.camera),
                };
                slot.shape = Some(shape);
                Ok(SubmittedFrame::new(slot, self.slots.clone()))
            }
            Err(e) => {
                self.slots.lock().unwrap_or_else(|e| e.into_inner()).push(slot);
                Err(e)
            }
        }
    }

    /// Makes (once) the render pass and pipeline that drawing `scene` into `options` needs, so
    /// that the first frame does not pay for compiling them.
    pub fn warm(&mut self, scene: &Scene, options: &RenderOptions) -> Result<()> {
        let program = Program::Shaded(scene.shading.interpolation);
        let desc = self.pipeline_desc(scene, options, program);
        self.pipelines.get(&self.device, &desc).map(drop)
    }

    /// An idle frame slot: one given back, or a new one.
    fn take_slot(&mut self) -> Result<Box<FrameSlot>> {
        let idle = self.slots.lock().unwrap_or_else(|e| e.into_inner()).pop();
        match idle {
            Some(slot) => Ok(slot),
            None => FrameSlot::new(&self.device, &self.pipelines.layout),
        }
    }

    /// Fits `slot` to the frame, writes the view and records the frame: the render pass (the
    /// shaded draws, then the pick subpass where there is one), then the readback.
    fn record(
        &mut self,
        slot: &mut FrameSlot,
        gpu: &GpuScene,
        view: &ViewData,
        desc: &PipelineDesc,
        target: &TargetDesc,
        clear: Clear,
    ) -> Result<()> {
        let device = &self.device;
        let pick_layout = self.pipelines.pick_layout.set_layout;
        let Bound { pipeline, pass, layout, pick } = self.pipelines.get(device, desc)?;
        slot.fit(device, pass, target, pick_layout)?;
        slot.write_view(device, view)?;
        let part_ends = slot.part_ends.as_ref();
        let pixels = u64::from(target.width) * u64::from(target.height);
        let parts = part_ends.map_or(1, |_| draw::parts_for(draw::triangles(&view.draws), pixels));
        let draws = ShadedDraws {
            layout,
            descriptors: &slot.descriptors,
            geometry: &gpu.geometry,
            view,
            pieces: draw::pieces(&view.draws, parts),
            faceted: desc.program.faceted_vertices(),
            shaded: matches!(desc.program, Program::Shaded(_)),
            colors: desc.reads_vertex_colors(),
            part_ends,
        };
        let rt = slot.target.as_ref().expect("fitted");
        let readback = FrameReadback {
            target: rt,
            color: slot.color.as_ref().expect("fitted"),
            passes: &slot.pass_readback,
            depth: slot.depth.as_ref().filter(|_| desc.pass.keep_depth),
            color_bytes_per_pixel: desc.pass.color_format.bytes_per_pixel(),
        };
        slot.commands.record(|encoder| {
            if let Some(queries) = part_ends.filter(|_| parts > 1) {
                encoder.reset_queries(queries);
            }
            encoder.render_pass(pass, rt, clear, |p| {
                p.bind_pipeline(pipeline, layout);
                draws.record(p);
                if let Some((pipeline, layout)) = pick {
                    record_pick(p, pipeline, layout, rt);
                }
            });
            readback.record(encoder);
        })
    }

    /// The pipeline that draws `scene` into `options` with `program`.
    fn pipeline_desc(&self, scene: &Scene, options: &RenderOptions, program: Program) -> PipelineDesc {
        let device = &self.device.info;
        let in_place = !self.copied_readback;
        let image = &scene.image;
        let format = ColorFormat::new(options.format, image.color);
        // The unlit baseline draws colour only.
        let groups = match program {
            Program::Shaded(_) => options.passes.groups(),
            Program::Unlit => PassGroups::NONE,
        };
        let keep_depth = image.samples == 1 && (options.read_depth || groups.coverage_from_depth());
        let passes_in_place =
            in_place && groups != PassGroups::NONE && device.reads_passes_in_place(image.width, image.height);
        let color_in_place = in_place && device.reads_color_in_place(image.width, image.height);
        let pass = RenderPassDesc {
            color_format: format,
            samples: image.samples,
            keep_depth,
            groups,
            passes_in_place,
            color_in_place,
        };
        let constants = crate::draw::view::shader_constants(scene, format.clamps());
        PipelineDesc { program, cull: scene.shading.cull, constants, pass }
    }
}

/// The shaded draws of a frame, the first subpass: the view's draws, cut into the pieces the
/// device draws between its part ends, each from its mesh's buffers with its material row and
/// push constants.
struct ShadedDraws<'a> {
    layout: &'a PipelineLayout,
    descriptors: &'a ViewDescriptors,
    geometry: &'a SceneGeometry,
    view: &'a ViewData,
    pieces: Vec<Piece>,
    /// The program reads `FacetedVertex` (unindexed), else smooth vertices (indexed).
    faceted: bool,
    /// The program is shaded (it declares the vertex colour input), not the unlit baseline.
    shaded: bool,
    /// `FLAG_VERTEX_COLORS`: one colour per vertex.
    colors: bool,
    part_ends: Option<&'a TimestampQueries>,
}

impl ShadedDraws<'_> {
    /// Every piece in order, binding what changes between them.
    fn record(&self, p: &mut PassEncoder) {
        let layout = self.layout;
        let (mut bound, mut row, mut pushed, mut ended) = (None, None, None, 0);
        for piece in &self.pieces {
            let draw = &self.view.draws[piece.draw];
            if bound != Some(draw.geometry) {
                self.bind_geometry(p, &self.geometry.buffers[draw.geometry]);
                bound = Some(draw.geometry);
            }
            if row != Some(draw.push.material) {
                p.bind_view(layout, self.descriptors, draw.push.material);
                row = Some(draw.push.material);
            }
            if pushed != Some(piece.draw) {
                p.push_constants(layout, &draw.push);
                pushed = Some(piece.draw);
            }
            if self.faceted {
                p.draw(piece.first, piece.count);
            } else {
                p.draw_indexed(piece.first, piece.count);
            }
            if let (true, Some(queries)) = (piece.ends_part, self.part_ends) {
                p.write_timestamp(queries, ended);
                ended += 1;
            }
        }
    }

    /// Binds the vertex (and index) buffers of one mesh, and its vertex colours or the white.
    fn bind_geometry(&self, p: &mut PassEncoder, g: &GpuGeometry) {
        let vertex_colors = if self.faceted {
            let f = g.faceted.as_ref().expect("prepared faceted");
            p.bind_vertices(&f.vertices, size_of::<FacetedVertex>() as u64);
            &f.colors
        } else {
            let s = g.smooth.as_ref().expect("prepared smooth");
            p.bind_vertices(&s.positions, size_of::<[f32; 3]>() as u64);
            p.bind_normals(&s.normals);
            p.bind_indices(&s.indices);
            &s.colors
        };
        if self.colors {
            // FLAG_VERTEX_COLORS: some mesh of the scene has colours, so all have.
            p.bind_vertex_colors(vertex_colors.as_ref().expect("prepared with colours"), true);
        } else if self.shaded {
            p.bind_vertex_colors(&self.geometry.white, false);
        }
    }
}

/// The pick subpass of 4-sample renders with geometry passes: each pixel's geometry from its
/// first covered sample (`glsl/pick.frag`).
fn record_pick(p: &mut PassEncoder, pipeline: &PickPipeline, layout: &PipelineLayout, rt: &RenderTarget) {
    p.pick(pipeline, layout, rt.pick.as_ref().expect("a target with a pick subpass has its inputs"));
}

/// What the host reads of a frame: the colour, the pass attachments and (where kept) the
/// depth, each copied into its readback buffer or made visible to the host where it is read
/// in place.
struct FrameReadback<'a> {
    target: &'a RenderTarget,
    color: &'a Readback,
    passes: &'a [(PassAttachment, Readback)],
    /// The depth buffer's readback, where the frame keeps its depth.
    depth: Option<&'a Buffer>,
    color_bytes_per_pixel: u64,
}

impl FrameReadback<'_> {
    /// The copies after the render pass, then the barrier that hands in-place images to the host.
    fn record(&self, encoder: &mut Encoder) {
        let rt = self.target;
        let color_aspect = ash::vk::ImageAspectFlags::COLOR;
        if let Readback::Copied(buffer) = self.color {
            encoder.read_back(rt.output(Role::Color), buffer, color_aspect, self.color_bytes_per_pixel);
        }
        for (a, readback) in self.passes {
            if let Readback::Copied(buffer) = readback {
                encoder.read_back(rt.output(Role::Pass(*a)), buffer, color_aspect, a.bytes_per_pixel());
            }
        }
        let mut readbacks = std::iter::once(self.color).chain(self.passes.iter().map(|(_, r)| r));
        if readbacks.any(|r| matches!(r, Readback::InPlace { .. })) {
            encoder.attachments_to_host();
        }
        if let Some(depth) = self.depth {
            encoder.read_back(
                rt.image(Role::Depth),
                depth,
                ash::vk::ImageAspectFlags::DEPTH,
                crate::frame::attachments::DEPTH_BYTES,
            );
        }
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let _ = self.device.wait_idle();
    }
}
