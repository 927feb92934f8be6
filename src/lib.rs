//! # vkshade
//!
//! The classic local shading model — emissive, ambient, Lambertian diffuse, Phong and
//! Blinn-Phong specular, many lights with distance attenuation and spotlights, per RGB
//! channel or per wavelength — rendered offscreen on Vulkan in three interpolation modes
//! (faceted, Gouraud, Phong), with a CPU reference implementation of the same pipeline to hold
//! it to.
//!
//! ```no_run
//! use vkshade::frame::RenderOptions;
//! use vkshade::renderer::{Renderer, RendererDesc};
//! use vkshade::scene::Scene;
//!
//! # fn main() -> vkshade::Result<()> {
//! let mut scene = Scene::from_mesh("tests/data/meshes/teapot.obj", 640, 480)?;
//! scene.shading.interpolation = vkshade::shading::Interpolation::Gouraud;
//! let mut renderer = Renderer::new(&RendererDesc::default())?;
//! let frame = renderer.render(&scene, &RenderOptions::default())?;
//! vkshade::output::save(&frame.color, "teapot.png".as_ref())?;
//! # Ok(())
//! # }
//! ```
//!
//! ## The house, in tiers
//!
//! A folder per concern, arrows pointing down only (`tools/module-graph.py` measures it and
//! CI refuses a loop among the rooms). From the bottom:
//!
//! | tier | rooms | what |
//! |---|---|---|
//! | base | [`error`], `input`, [`terminal`], [`spectral`] | the one `Error`, bounded reads, echoed text, spectra |
//! | the model | [`shading`], [`camera`] | the equation (twin of `glsl/shading.glsl`), its options, lights, materials, llvmpipe's float built-ins; the one clip convention |
//! | what is drawn | [`mesh`], [`scene`] | OBJ, PLY, STL, normals; the scene file, checked once |
//! | what a frame holds | [`frame`] | pixels, then attachments, then passes |
//! | what both renderers read | `draw` | the scene's draws, the view's data, the GPU layouts (twin of `glsl/interface.glsl`) |
//! | files | [`output`] | PNG, EXR, npy, atomic temp files, contact sheets, animations |
//! | the two renderers | [`vulkan`] and [`renderer`]; [`mod@reference`] | the device path, one file per Vulkan object; the CPU path, one program per mode |
//! | above them | [`check`], [`job`], [`figures`] | conformance and image comparison; many images from one run; the lecture's sheets |
//!
//! The binary (`src/main.rs`, `src/app/`) is a client of this face, and maps the library's
//! errors to the command-line flags that caused them: the library names no flag.
//!
//! ## The public face
//!
//! Each room keeps its files crate-private and re-exports what a user needs: render a scene
//! ([`renderer::Renderer`], [`scene::Scene`], [`frame::RenderOptions`], [`frame::Frame`]), run a
//! job ([`job::load`], [`job::run`]), place a camera ([`camera::Camera`],
//! [`camera::CameraSpec`]), ask for passes ([`frame::Passes`]), render on the CPU
//! ([`reference::render`]), check one against the other ([`check::check`],
//! [`check::compare`]), write files ([`output::save`]), and, below the renderer, the Vulkan
//! objects ([`vulkan`]). All errors are [`Error`] (or a typed error of the call that can fail
//! only one way); the one way out to `ash` is the `unsafe` [`vulkan::ash_device`].
//!
//! ## Design decisions
//!
//! - **The equation exists twice, as twins**: [`shading`] in Rust and `glsl/shading.glsl`,
//!   term by term under the same names and in the same floating-point order. Lighting happens
//!   in **world space**.
//! - **One clip convention**, stated in [`camera`]: Vulkan's, y down and z in 0..1;
//!   counter-clockwise triangles (as seen) are front faces.
//! - **Both renderers draw the same bytes**: `draw::DrawList` is built once from a
//!   [`scene::Scene`] and read by the Vulkan path ([`renderer`]) and by the CPU reference
//!   ([`mod@reference`]); the GPU-visible layouts are in `draw/gpu_types.rs`, twin of
//!   `glsl/interface.glsl`.
//! - **One program per mode** ([`mod@reference`]): each interpolation mode's vertex stage,
//!   varyings and fragment stage are held together (`reference/program/`, the way euc's
//!   `Pipeline` is), and one `match` picks the program, as one table picks its shaders
//!   (`vulkan/shader.rs`): a new mode is one file in Rust and its shaders in GLSL.
//! - **Types by lifetime** ([`renderer`]): the device's (`Renderer`: pipelines, passes,
//!   cache), the scene's (`GpuScene`: only mesh buffers), the view's (camera, lights, materials
//!   and draws, built per frame on the CPU and written into a frame slot) and the frame's (a
//!   pool of slots: command buffer, fence, target, readback; `submit` returns at once). One
//!   upload draws any number of views.
//! - **Spectral shading costs the GPU nothing** ([`spectral`], [`shading::ColorModel`]): per
//!   wavelength every term of the equation is a product of two spectra times weights that do
//!   not depend on λ, so each product is integrated into linear sRGB once per material and light
//!   on the CPU (`Environment::products`) and the shaders read products as in RGB; the
//!   reference can evaluate every wavelength bin instead, to check that
//!   ([`reference::render_per_wavelength`]).
//! - **Passes from the same draw** ([`frame::Passes`]): a set of passes travels with the render
//!   options into the render pass (which colour attachments), the target (their images) and
//!   the readback (their buffers); labels and geometry are never averaged (the first covered
//!   sample), colour and the terms are resolved.
//! - **Many images from one run** ([`job`]): views × sweeps of scene values by key path, frames
//!   in flight, encoding on worker threads with a bounded queue, a manifest, resumable and
//!   sharded (Slurm arrays, Kubernetes Indexed Jobs).
//! - **The Vulkan objects are visible**: [`vulkan`] has one file per object in lifecycle order;
//!   every wrapper destroys its handle on drop and holds an `Arc` of its parent. All `unsafe`
//!   lives there (recording too, through its safe encoder), but for the CPU intrinsics of the
//!   reference's float model (`shading/fmath.rs`) and glibc's `malloc_trim` after a large
//!   mesh load: the crate root denies `unsafe_code` and those three places allow it. The rest
//!   of the API is safe.
//! - **Inputs are checked once, at the door**: the scene file is parsed once into the whole
//!   job (scene, views, sweeps, outputs), every caller's override travels in
//!   [`job::JobSource`] before anything is resolved, and a bare mesh is a scene built in code.
//!   A [`scene::Scene`] that exists is valid, and bad input is an [`InputError`] naming its
//!   file, line and key. Vulkan failures name the
//!   call that failed. Bugs panic; inputs never do.
//! - **Outputs are written atomically** ([`output`]).

#![deny(unsafe_code, unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod camera;
pub mod check;
pub(crate) mod draw;
pub mod error;
pub mod figures;
pub mod frame;
pub(crate) mod input;
pub mod job;
pub mod mesh;
pub mod output;
pub mod reference;
pub mod renderer;
pub mod scene;
pub mod shading;
pub mod spectral;
pub mod terminal;
#[allow(unsafe_code)] // the Vulkan calls: every wrapper's `unsafe` is here
pub mod vulkan;

pub use error::{Error, InputError, Result};

/// The book's Rust examples (README.md and docs/), compiled as doc tests so they cannot drift.
#[cfg(doctest)]
mod book;
