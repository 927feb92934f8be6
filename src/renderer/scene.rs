//! The scene lifetime: a scene's geometry on the device — the vertex and index buffers of each
//! distinct mesh it places — uploaded once and drawn from any number of views. No camera,
//! lights or materials live here: those are per view (`view::ViewData`), so changing them never
//! re-uploads a mesh.

use std::sync::Arc;

use ash::vk;

use crate::draw::gpu_types::VertexColor;
use crate::draw::{Geometries, Streams, WHITE};
use crate::error::Result;
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::shading::Interpolation;
use crate::vulkan::commands::CommandBuffer;
use crate::vulkan::device::Device;
use crate::vulkan::memory::Buffer;
use crate::vulkan::shader::Program;
use crate::vulkan::upload::{Upload, UploadPath, upload};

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

/// One mesh's buffers: those of the modes it was prepared for.
pub(crate) struct GpuGeometry {
    /// For the smooth pipelines (Gouraud, Phong, unlit): made where one of those modes was
    /// asked for.
    pub(crate) smooth: Option<SmoothBuffers>,
    /// For the faceted pipeline: made where faceted was asked for.
    pub(crate) faceted: Option<FacetedBuffers>,
}

/// Indexed vertices (`draw::Geometry::vertices`, as two arrays, and `indices`): on a device
/// that imports host memory, the mesh's own arrays (indices re-wound for a mirrored draw
/// excepted).
pub(crate) struct SmoothBuffers {
    pub(crate) positions: Buffer,
    pub(crate) normals: Buffer,
    pub(crate) indices: Buffer,
    /// One colour per vertex (`draw::Geometry::colors`): made where some mesh of the scene
    /// has colours.
    pub(crate) colors: Option<Buffer>,
}

/// One vertex per index (`draw::Geometry::faceted`).
pub(crate) struct FacetedBuffers {
    pub(crate) vertices: Buffer,
    /// One colour per faceted vertex (`draw::Geometry::faceted_colors`): made where some mesh
    /// of the scene has colours.
    pub(crate) colors: Option<Buffer>,
}

impl GpuScene {
    /// Whether this geometry can draw `scene` with `program`: the same meshes (a value that
    /// changes a mesh, such as its crease angle, needs a new upload), and the vertex data the
    /// program reads (faceted, or the smooth pipelines').
    pub fn can_draw(&self, scene: &Scene, program: Program) -> bool {
        let buffers = &self.geometry.buffers;
        let streams = if program.faceted_vertices() {
            buffers.iter().all(|g| g.faceted.is_some())
        } else {
            buffers.iter().all(|g| g.smooth.is_some())
        };
        streams && self.geometry.keys.covers(scene)
    }

    /// Bytes of its vertex and index buffers (all the meshes' geometry, written or in place).
    pub fn bytes(&self) -> u64 {
        self.buffers().map(|b| b.size).sum()
    }

    /// Every vertex and index buffer.
    fn buffers(&self) -> impl Iterator<Item = &Buffer> {
        self.geometry.buffers.iter().flat_map(|g| {
            let smooth = g
                .smooth
                .iter()
                .flat_map(|s| [Some(&s.positions), Some(&s.normals), Some(&s.indices), s.colors.as_ref()]);
            let faceted = g.faceted.iter().flat_map(|f| [Some(&f.vertices), f.colors.as_ref()]);
            smooth.chain(faceted).flatten()
        })
    }

    /// Bytes of its buffers that are the meshes' own memory, drawn in place with no copy
    /// (positions, normals, unmirrored indices and vertex colours, on a device that imports
    /// host memory: lavapipe); the rest was written.
    pub fn in_place_bytes(&self) -> u64 {
        let smooth = self.geometry.buffers.iter().filter_map(|g| g.smooth.as_ref());
        let buffers =
            smooth.flat_map(|s| [Some(&s.positions), Some(&s.normals), Some(&s.indices), s.colors.as_ref()]);
        buffers.flatten().filter(|b| b.is_imported()).map(|b| b.size).sum()
    }

    /// Whether it was prepared with the faceted pipeline's vertices.
    pub fn has_faceted(&self) -> bool {
        self.geometry.buffers.iter().all(|g| g.faceted.is_some())
    }

    /// Whether it was prepared with the smooth pipelines' vertices (Gouraud, Phong, unlit).
    pub fn has_smooth(&self) -> bool {
        self.geometry.buffers.iter().all(|g| g.smooth.is_some())
    }
}

/// Uploads the geometry of `scene` for drawing in any of `modes`: the smooth pipelines'
/// vertices if a mode other than faceted is among them, the faceted vertices if faceted is.
/// Each buffer is written straight from the scene's meshes into its memory or, on `path`
/// [`UploadPath::Staged`], into the staging buffer; where the device imports host memory, a
/// buffer whose contents are a mesh's own array is that array ([`Upload::shared`]).
pub(crate) fn prepare(
    device: &Arc<Device>,
    commands: &mut CommandBuffer,
    scene: &Scene,
    modes: &[Interpolation],
    path: UploadPath,
) -> Result<GpuScene> {
    const VERTEX: vk::BufferUsageFlags = vk::BufferUsageFlags::VERTEX_BUFFER;
    let keys = Geometries::of(scene);
    let streams = Streams::for_modes(modes);
    let colors = keys.have_colors();
    let mut uploads = Vec::new();
    for (g, shared) in keys.sources(streams).zip(keys.meshes()) {
        let indices = g.index_count();
        if streams.smooth {
            const INDEX: vk::BufferUsageFlags = vk::BufferUsageFlags::INDEX_BUFFER;
            uploads.push(Upload::shared("positions", shared, |m: &Mesh| &m.positions, VERTEX));
            uploads.push(Upload::shared("normals", shared, |m: &Mesh| &m.normals, VERTEX));
            uploads.push(if g.mirrored {
                Upload::of("indices", indices, INDEX, move |o| g.write_indices(o))
            } else {
                Upload::shared("indices", shared, |m: &Mesh| &m.indices, INDEX)
            });
            if colors {
                uploads.push(if g.mesh.colors.is_some() {
                    Upload::shared(
                        "vertex colours",
                        shared,
                        |m: &Mesh| m.colors.as_deref().unwrap_or(&[]),
                        VERTEX,
                    )
                } else {
                    Upload::of("vertex colours", g.vertex_count(), VERTEX, move |o| g.write_colors(o))
                });
            }
        }
        if streams.faceted {
            uploads.push(Upload::of("faceted vertices", indices, VERTEX, move |o| g.write_faceted(o)));
            if colors {
                let fill = move |o: &mut [VertexColor]| g.write_faceted_colors(o);
                uploads.push(Upload::of("faceted vertex colours", indices, VERTEX, fill));
            }
        }
    }
    uploads.push(Upload::of("white vertex colour", 1, VERTEX, |o: &mut [VertexColor]| o.fill(WHITE)));
    let mut buffers = upload(device, commands, uploads, path)?.into_iter();
    let mut next = || buffers.next().expect("one buffer per upload");
    let buffers = keys
        .sources(streams)
        .map(|_| GpuGeometry {
            smooth: streams.smooth.then(|| SmoothBuffers {
                positions: next(),
                normals: next(),
                indices: next(),
                colors: colors.then(&mut next),
            }),
            faceted: streams
                .faceted
                .then(|| FacetedBuffers { vertices: next(), colors: colors.then(&mut next) }),
        })
        .collect();
    let white = next();
    Ok(GpuScene { geometry: Arc::new(SceneGeometry { buffers, keys, white }) })
}
