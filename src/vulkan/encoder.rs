//! Recording commands, safely: an [`Encoder`] for a command buffer being recorded and, inside a
//! render pass, a [`PassEncoder`]. They take vkshade's wrappers rather than raw handles, check
//! every range against the buffer it reads, and pair each begin with its end, so the rest of the
//! crate records without `unsafe`.
//!
//! What an encoder cannot check is lifetime on the GPU: whatever it records must stay alive
//! until the submission completes. The renderer keeps that promise by construction: pipelines,
//! render passes and the layout live as long as the renderer, which waits for the GPU before
//! dropping them; a frame slot owns its target, readback and view buffers and holds the
//! scene's geometry until its fence has signalled. That is why these types are crate-private.

use ash::vk;

use super::descriptors::ViewDescriptors;
use super::memory::{Buffer, Image};
use super::pick::{PickInputs, PickPipeline};
use super::pipeline::{Pipeline, PipelineLayout};
use super::query::TimestampQueries;
use super::render_pass::{PassClear, RenderPass, Role};
use super::target::RenderTarget;
use crate::draw::gpu_types::{MaterialRowBlock, VertexColor};

/// Clear values of a render pass: the colour (linear RGBA) and the depth.
#[derive(Debug, Clone, Copy)]
pub struct Clear {
    /// Linear RGBA, premultiplied when transparent ([`crate::scene::ImageSettings::clear_color`]).
    pub color: [f32; 4],
    /// Window z, 0..1: 1.0 is the far plane.
    pub depth: f32,
}

/// Records into a command buffer between begin and end (see `CommandBuffer::record`).
pub struct Encoder<'a> {
    device: &'a ash::Device,
    cmd: vk::CommandBuffer,
}

impl<'a> Encoder<'a> {
    pub(super) fn new(device: &'a ash::Device, cmd: vk::CommandBuffer) -> Self {
        Encoder { device, cmd }
    }

    /// Resets every query of `queries` (outside a render pass, before they are written).
    pub fn reset_queries(&mut self, queries: &TimestampQueries) {
        // SAFETY: recording outside a render pass; the range is the whole pool.
        unsafe { self.device.cmd_reset_query_pool(self.cmd, queries.raw, 0, queries.count) };
    }

    /// Records the render pass `pass` into all of `target`: clears, sets the viewport and scissor
    /// to the whole target, lets `draw` record the draws, ends the pass.
    pub fn render_pass<T>(
        &mut self,
        pass: &RenderPass,
        target: &RenderTarget,
        clear: Clear,
        draw: impl FnOnce(&mut PassEncoder) -> T,
    ) -> T {
        assert_eq!(target.desc.pass, pass.desc, "the target was made for this render pass");
        let (w, h) = (target.desc.width, target.desc.height);
        // Values of attachments the load op does not clear are ignored.
        let color = vk::ClearValue { color: vk::ClearColorValue { float32: clear.color } };
        let clear: Vec<_> = pass
            .desc
            .roles()
            .into_iter()
            .map(|role| match role {
                Role::Color => color,
                Role::Depth => vk::ClearValue {
                    depth_stencil: vk::ClearDepthStencilValue { depth: clear.depth, stencil: 0 },
                },
                Role::Pass(a) if pass.desc.pass_clear(a) == PassClear::AsColor => color,
                _ => vk::ClearValue { color: vk::ClearColorValue { uint32: [0; 4] } },
            })
            .collect();
        let area =
            vk::Rect2D { offset: vk::Offset2D { x: 0, y: 0 }, extent: vk::Extent2D { width: w, height: h } };
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(pass.raw)
            .framebuffer(target.framebuffer())
            .render_area(area)
            .clear_values(&clear);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: w as f32,
            height: h as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: recording (the encoder exists only between begin and end); the framebuffer
        // was made for this pass (asserted above) and the clear values match its attachments.
        unsafe {
            self.device.cmd_begin_render_pass(self.cmd, &begin, vk::SubpassContents::INLINE);
            self.device.cmd_set_viewport(self.cmd, 0, &[viewport]);
            self.device.cmd_set_scissor(self.cmd, 0, &[area]);
        }
        if pass.desc.color_cleared_in_pass() {
            let attachment = [vk::ClearAttachment {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                color_attachment: 0,
                clear_value: color,
            }];
            let rect = [vk::ClearRect { rect: area, base_array_layer: 0, layer_count: 1 }];
            // SAFETY: inside the render pass begun above, whose colour slot 0 is the colour
            // attachment; the rectangle is the whole framebuffer's single layer.
            unsafe { self.device.cmd_clear_attachments(self.cmd, &attachment, &rect) };
        }
        let mut encoder = PassEncoder {
            device: self.device,
            cmd: self.cmd,
            vertices: 0,
            indices: 0,
            push: 0,
            colors: u64::MAX,
            subpasses_left: pass.desc.picks() as u32,
        };
        let out = draw(&mut encoder);
        assert_eq!(encoder.subpasses_left, 0, "every subpass recorded");
        // SAFETY: the pass begun above.
        unsafe { self.device.cmd_end_render_pass(self.cmd) };
        out
    }

    /// Makes the render pass's attachment writes (resolves and picks included) visible to the
    /// host, which reads pass images in place (left in `GENERAL` by the render pass). The
    /// transfer stage is waited for too, to chain with the render pass's dependency to the
    /// transfers, which orders its final layout transitions.
    pub fn attachments_to_host(&mut self) {
        let barrier = [vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ)];
        // SAFETY: recording outside a render pass.
        unsafe {
            self.device.cmd_pipeline_barrier(
                self.cmd,
                vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT | vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                &barrier,
                &[],
                &[],
            )
        };
    }

    /// Copies the whole single-sample `image` (left in `TRANSFER_SRC_OPTIMAL` by the render
    /// pass) into `buffer`, rows tightly packed, and makes the bytes visible to the host.
    pub fn read_back(
        &mut self,
        image: &Image,
        buffer: &Buffer,
        aspect: vk::ImageAspectFlags,
        bytes_per_pixel: u64,
    ) {
        let size = u64::from(image.width) * u64::from(image.height) * bytes_per_pixel;
        assert!(buffer.size >= size, "readback buffer of {} bytes for {size}", buffer.size);
        let region = [vk::BufferImageCopy::default()
            .image_subresource(vk::ImageSubresourceLayers {
                aspect_mask: aspect,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            })
            .image_extent(vk::Extent3D { width: image.width, height: image.height, depth: 1 })];
        let barrier = [vk::BufferMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(buffer.raw)
            .size(vk::WHOLE_SIZE)];
        // SAFETY: recording outside a render pass; the buffer holds the whole image (asserted).
        unsafe {
            self.device.cmd_copy_image_to_buffer(
                self.cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw,
                &region,
            );
            self.device.cmd_pipeline_barrier(
                self.cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                &[],
                &barrier,
                &[],
            );
        }
    }

    /// Copies `size` bytes from `src` at `src_offset` to the start of `dst`.
    pub fn copy_buffer(&mut self, src: &Buffer, src_offset: u64, dst: &Buffer, size: u64) {
        assert!(src_offset + size <= src.size && size <= dst.size, "copy within both buffers");
        if size == 0 {
            return;
        }
        let region = [vk::BufferCopy { src_offset, dst_offset: 0, size }];
        // SAFETY: recording outside a render pass; the region lies inside both (asserted).
        unsafe { self.device.cmd_copy_buffer(self.cmd, src.raw, dst.raw, &region) };
    }

    /// Makes earlier transfers visible to vertex input, uniform and storage reads.
    pub fn transfers_to_shader_reads(&mut self) {
        let barrier =
            [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::TRANSFER_WRITE).dst_access_mask(
                vk::AccessFlags::VERTEX_ATTRIBUTE_READ
                    | vk::AccessFlags::INDEX_READ
                    | vk::AccessFlags::SHADER_READ
                    | vk::AccessFlags::UNIFORM_READ,
            )];
        // SAFETY: recording outside a render pass.
        unsafe {
            self.device.cmd_pipeline_barrier(
                self.cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::VERTEX_INPUT
                    | vk::PipelineStageFlags::VERTEX_SHADER
                    | vk::PipelineStageFlags::FRAGMENT_SHADER,
                vk::DependencyFlags::empty(),
                &barrier,
                &[],
                &[],
            )
        };
    }
}

/// Records inside a render pass: binds and draws.
pub struct PassEncoder<'a> {
    device: &'a ash::Device,
    cmd: vk::CommandBuffer,
    /// Vertices in the bound vertex buffer, indices in the bound index buffer, bytes of push
    /// constants the bound pipeline's layout takes: what the draws are checked against.
    vertices: u64,
    indices: u64,
    push: u32,
    /// Vertex colours in the buffer bound at binding 1 (`u64::MAX`: one for every vertex).
    colors: u64,
    /// Subpasses after the current one.
    subpasses_left: u32,
}

impl PassEncoder<'_> {
    /// Binds `pipeline`, made with `layout`.
    pub fn bind_pipeline(&mut self, pipeline: &Pipeline, layout: &PipelineLayout) {
        // SAFETY: recording inside the pass.
        unsafe { self.device.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw) };
        self.push = layout.push_bytes;
    }

    /// Binds the view's descriptor set through `layout`, its `MaterialRow` at material row
    /// `row` (which the view buffer holds: the set's caller wrote it).
    pub fn bind_view(&mut self, layout: &PipelineLayout, set: &ViewDescriptors, row: u32) {
        let offset = u64::from(row) * MaterialRowBlock::STRIDE;
        let offset = u32::try_from(offset).expect("material rows within 4 GiB of the view buffer");
        // SAFETY: recording inside the pass; `layout`'s set 0 the descriptor set was allocated
        // for, whose one dynamic descriptor takes the offset.
        unsafe {
            self.device.cmd_bind_descriptor_sets(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout.raw,
                0,
                &[set.set],
                &[offset],
            );
        }
    }

    /// Binds `buffer` as vertex binding 0, whose vertices are `stride` bytes apart: the
    /// faceted vertices, or the positions of the smooth pipelines' vertices.
    pub fn bind_vertices(&mut self, buffer: &Buffer, stride: u64) {
        // SAFETY: recording inside the pass; the buffer was made with VERTEX_BUFFER usage.
        unsafe { self.device.cmd_bind_vertex_buffers(self.cmd, 0, &[buffer.raw], &[buffer.offset]) };
        self.vertices = buffer.size / stride;
    }

    /// Binds `buffer` as vertex binding 2, the smooth pipelines' normals (`vec3`, one per
    /// vertex, as many as the positions at binding 0; indexed draws only).
    pub fn bind_normals(&mut self, buffer: &Buffer) {
        // SAFETY: recording inside the pass; the buffer was made with VERTEX_BUFFER usage.
        unsafe { self.device.cmd_bind_vertex_buffers(self.cmd, 2, &[buffer.raw], &[buffer.offset]) };
    }

    /// Binds `buffer` as vertex binding 1, the vertex colours: one per vertex if `per_vertex`,
    /// else one for all (a pipeline whose binding 1 has stride 0).
    pub fn bind_vertex_colors(&mut self, buffer: &Buffer, per_vertex: bool) {
        // SAFETY: recording inside the pass; the buffer was made with VERTEX_BUFFER usage.
        unsafe { self.device.cmd_bind_vertex_buffers(self.cmd, 1, &[buffer.raw], &[buffer.offset]) };
        self.colors = if per_vertex { buffer.size / size_of::<VertexColor>() as u64 } else { u64::MAX };
    }

    /// Binds `buffer` as the `u32` index buffer.
    pub fn bind_indices(&mut self, buffer: &Buffer) {
        // SAFETY: recording inside the pass; the buffer was made with INDEX_BUFFER usage.
        unsafe {
            self.device.cmd_bind_index_buffer(self.cmd, buffer.raw, buffer.offset, vk::IndexType::UINT32)
        };
        self.indices = buffer.size / 4;
    }

    /// Sets the push constants of the vertex and fragment stages to `value`.
    pub fn push_constants<T: bytemuck::Pod>(&mut self, layout: &PipelineLayout, value: &T) {
        assert!(size_of::<T>() as u32 <= self.push, "push constants within the layout's range");
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        // SAFETY: recording inside the pass; the range lies within the layout's (asserted).
        unsafe { self.device.cmd_push_constants(self.cmd, layout.raw, stages, 0, bytemuck::bytes_of(value)) };
    }

    /// Moves to the pick subpass and records it: one fullscreen triangle reading `inputs`.
    pub fn pick(&mut self, pipeline: &PickPipeline, layout: &PipelineLayout, inputs: &PickInputs) {
        assert!(self.subpasses_left > 0, "the render pass has a pick subpass");
        self.subpasses_left -= 1;
        // SAFETY: recording inside the pass, which has a next subpass (asserted); the pipeline
        // was made for it with `layout`, whose set 0 `inputs` was allocated for; the fullscreen
        // triangle reads no vertex buffer.
        unsafe {
            self.device.cmd_next_subpass(self.cmd, vk::SubpassContents::INLINE);
            self.device.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
            self.device.cmd_bind_descriptor_sets(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout.raw,
                0,
                &[inputs.set],
                &[],
            );
            self.device.cmd_draw(self.cmd, 3, 1, 0, 0);
        }
    }

    /// Draws `count` vertices of the bound vertex buffer from `first`.
    pub fn draw(&mut self, first: u32, count: u32) {
        let end = u64::from(first) + u64::from(count);
        assert!(end <= self.vertices.min(self.colors), "draw within the vertex buffers");
        // SAFETY: recording inside the pass with a pipeline bound; the range is in bounds.
        unsafe { self.device.cmd_draw(self.cmd, count, 1, first, 0) };
    }

    /// Writes a timestamp into query `query` of `queries` once the commands before it have
    /// completed (reset since its last write: [`Encoder::reset_queries`]).
    pub fn write_timestamp(&mut self, queries: &TimestampQueries, query: u32) {
        assert!(query < queries.count, "query {query} of a pool of {}", queries.count);
        // SAFETY: recording; the query is in the pool (asserted). One not reset since its last
        // write is a validation error, not a fault.
        unsafe {
            self.device.cmd_write_timestamp(
                self.cmd,
                vk::PipelineStageFlags::BOTTOM_OF_PIPE,
                queries.raw,
                query,
            )
        };
    }

    /// Draws `count` indices of the bound index buffer from `first`.
    pub fn draw_indexed(&mut self, first: u32, count: u32) {
        assert!(u64::from(first) + u64::from(count) <= self.indices, "draw within the index buffer");
        // SAFETY: recording inside the pass with a pipeline bound; the range is in bounds, and
        // every index was checked against the mesh's vertex count when the mesh was loaded.
        unsafe { self.device.cmd_draw_indexed(self.cmd, count, 1, first, 0, 0) };
    }
}
