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
//! ## Design decisions
//!
//! - **The equation exists twice, as twins**: [`shading`] in Rust and `glsl/shading.glsl`,
//!   term by term under the same names and in the same floating-point order. Lighting happens
//!   in **world space**.
//! - **One clip convention**, stated in [`camera`]: Vulkan's, y down and z in 0..1;
//!   counter-clockwise triangles (as seen) are front faces.
//! - **Both renderers draw the same bytes**: `draw::DrawList` is built once from a
//!   [`scene::Scene`] and read by the Vulkan path ([`renderer`]) and by the CPU reference
//!   ([`mod@reference`]); the GPU-visible layouts are in `gpu_types`, twin of
//!   `glsl/interface.glsl`.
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
//! - **Passes from the same draw** (`frame::passes`): a set of passes travels with the render
//!   options into the render pass (which colour attachments), the target (their images) and
//!   the readback (their buffers); labels and geometry are never averaged (the first covered
//!   sample), colour and the terms are resolved.
//! - **Many images from one run** ([`job`]): views × sweeps of scene values by key path, frames
//!   in flight, encoding on worker threads with a bounded queue, a manifest, resumable and
//!   sharded (Slurm arrays, Kubernetes Indexed Jobs).
//! - **The Vulkan objects are visible**: [`vulkan`] has one file per object in lifecycle order;
//!   every wrapper destroys its handle on drop and holds an `Arc` of its parent. All `unsafe`
//!   lives there (recording too, through its safe encoder), but for two CPU intrinsics of the
//!   reference's float model (`fmath`); the rest of the API is safe. The command line is a
//!   client of the library, in the binary (`src/app/`).
//! - **Inputs are checked once, at the door**: a [`scene::Scene`] that exists is valid, and
//!   bad input is an [`InputError`] naming its file, line and key. Vulkan failures name the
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
