//! The scene lifetime: a scene's geometry on the device — the vertex and index buffers of each
//! distinct mesh it places — uploaded once and drawn from any number of views. No camera,
//! lights or materials live here: those are per view (`view::ViewData`), so changing them never
//! re-uploads a mesh.

use std::sync::Arc;

use ash::vk;

use crate::draw::{Geometries, WHITE};
use crate::error::Result;
use crate::scene::Scene;
use crate::shading::Interpolation;
use crate::vulkan::commands::CommandBuffer;
use crate::vulkan::device::Device;
use crate::vulkan::memory::Buffer;
use crate::vulkan::shader::Program;
use crate::vulkan::upload::{Upload, upload};

/// A scene's meshes uploaded to the device, ready to draw from any view.
pub struct GpuScene {
    pub(crate) geometry: Arc<SceneGeometry>,
}

/// The buffers themselves, shared with every frame slot drawing them until its fence signals,
/// so that dropping a [`GpuScene`] while frames are in flight is safe.
pub(crate) struct SceneGeometry {
    pub(crate) buffers: Vec<GpuGeometry>,
    pub(crate) keys: Geometries,
    /// One white vertex colour, bound with stride 0 by pipelines without
    /// `FLAG_VERTEX_COLORS` (their shaders declare the colour input but never read it).
    pub(crate) white: Buffer,
}

/// One mesh's buffers.
pub(crate) struct GpuGeometry {
    pub(crate) vertices: Buffer,
    pub(crate) indices: Buffer,
    /// One vertex per index, for the faceted pipeline; made only when faceted was asked for.
    pub(crate) faceted: Option<Buffer>,
    /// Vertex colours, one per vertex and one per faceted vertex (`draw::Geometry::colors`,
    /// `faceted_colors`): made where some mesh of the scene has colours.
    pub(crate) colors: Option<Buffer>,
    pub(crate) faceted_colors: Option<Buffer>,
}

impl GpuScene {
    /// Whether this geometry can draw `scene` with `program`: the same meshes (a value that
    /// changes a mesh, such as its crease angle, needs a new upload), and the faceted vertices
    /// if the program is faceted.
    pub fn can_draw(&self, scene: &Scene, program: Program) -> bool {
        let faceted =
            !program.faceted_vertices() || self.geometry.buffers.iter().all(|g| g.faceted.is_some());
        faceted && self.geometry.keys.covers(scene)
    }

    /// Whether it was prepared with the faceted pipeline's vertices.
    pub fn has_faceted(&self) -> bool {
        self.geometry.buffers.iter().all(|g| g.faceted.is_some())
    }
}

/// Uploads the geometry of `scene`, with the faceted vertices if `modes` includes faceted.
pub(crate) fn prepare(
    device: &Arc<Device>,
    commands: &mut CommandBuffer,
    scene: &Scene,
    modes: &[Interpolation],
) -> Result<GpuScene> {
    let keys = Geometries::of(scene);
    let faceted = modes.contains(&Interpolation::Faceted);
    let geometries = keys.build(faceted);
    let colors = keys.have_colors();
    let mut uploads = Vec::new();
    for g in &geometries {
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
        if faceted {
            uploads.push(Upload {
                name: "faceted vertices",
                bytes: bytemuck::cast_slice(&g.faceted),
                usage: vk::BufferUsageFlags::VERTEX_BUFFER,
            });
        }
        if colors {
            uploads.push(Upload {
                name: "vertex colours",
                bytes: bytemuck::cast_slice(&g.colors),
                usage: vk::BufferUsageFlags::VERTEX_BUFFER,
            });
        }
        if colors && faceted {
            uploads.push(Upload {
                name: "faceted vertex colours",
                bytes: bytemuck::cast_slice(&g.faceted_colors),
                usage: vk::BufferUsageFlags::VERTEX_BUFFER,
            });
        }
    }
    uploads.push(Upload {
        name: "white vertex colour",
        bytes: bytemuck::bytes_of(&WHITE),
        usage: vk::BufferUsageFlags::VERTEX_BUFFER,
    });
    let mut buffers = upload(device, commands, &uploads)?.into_iter();
    let mut next = || buffers.next().expect("one buffer per upload");
    let buffers = geometries
        .iter()
        .map(|_| GpuGeometry {
            vertices: next(),
            indices: next(),
            faceted: faceted.then(&mut next),
            colors: colors.then(&mut next),
            faceted_colors: (colors && faceted).then(&mut next),
        })
        .collect();
    let white = next();
    Ok(GpuScene { geometry: Arc::new(SceneGeometry { buffers, keys, white }) })
}
