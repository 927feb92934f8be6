//! The frame lifetime: a frame slot holds what one frame in flight needs — its command buffer
//! and fence, the render target, the readback buffers, the view buffer with the descriptor
//! set pointing into it, and the timestamps between the parts of its draws. The renderer
//! keeps a pool of idle slots. Submitting takes one (or makes one), records and submits, and
//! hands it out as a [`SubmittedFrame`]; waiting turns that into a [`RenderedFrame`], whose
//! pixels are read straight from the mapped readback memory (no copy) — or, where the device
//! allows it, from the target's linear colour and pass images themselves (no copy on the GPU
//! either); dropping it returns the slot to the pool, from any thread.
//!
//! There are as many slots as frames held at once, so whoever holds them bounds the memory:
//! the job runner keeps a fixed number in flight and a bounded queue of frames to encode.

use std::sync::{Arc, Mutex};

use ash::vk;

use super::scene::SceneGeometry;
use crate::draw::MAX_PARTS;
use crate::draw::view::ViewData;
use crate::error::{Error, Result};
use crate::frame::attachments::{ColorFormat, DEPTH_BYTES, PassAttachment};
use crate::frame::passes::{Attachments, Pass, PassImage, Passes, Viewpoint, all_present};
use crate::frame::{Frame, PixelView};
use crate::vulkan::commands::CommandBuffer;
use crate::vulkan::descriptors::{ViewDescriptors, ViewRegions};
use crate::vulkan::device::Device;
use crate::vulkan::memory::{Buffer, BufferDesc, MemoryUse};
use crate::vulkan::pipeline::PipelineLayout;
use crate::vulkan::query::TimestampQueries;
use crate::vulkan::render_pass::{RenderPass, Role};
use crate::vulkan::target::{RenderTarget, TargetDesc};

/// Idle frame slots, shared with the frames handed out so that they can come back.
pub(crate) type SlotPool = Mutex<Vec<Box<FrameSlot>>>;

/// What a slot last rendered: enough to read it back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FrameShape {
    pub width: u32,
    pub height: u32,
    pub format: ColorFormat,
    pub depth: bool,
    /// The depth buffer was read back (asked for, or the coverage of single-sample terms).
    pub depth_kept: bool,
    pub samples: u32,
    /// The background is transparent: the colour is turned to straight alpha once read back.
    pub straight_alpha: bool,
    /// The passes asked for.
    pub passes: Passes,
    pub viewpoint: Viewpoint,
}

/// Where the host reads the final values of the colour or a pass attachment.
pub(crate) enum Readback {
    /// From a readback buffer the image is copied into.
    Copied(Buffer),
    /// From the target's linear image itself ([`RenderTarget::output`]); `packed` holds its
    /// rows packed where the image pads them (filled when the frame is waited for), and is
    /// empty where it does not.
    InPlace { packed: Vec<u8> },
}

impl Readback {
    /// Read in place, or copied into a readback buffer of `size` bytes named after `what`.
    fn new(device: &Arc<Device>, what: &str, size: u64, in_place: bool) -> Result<Readback> {
        Ok(if in_place {
            Readback::InPlace { packed: Vec::new() }
        } else {
            Readback::Copied(Buffer::new(device, &BufferDesc::readback(&format!("{what} readback"), size))?)
        })
    }

    /// Whether this reads an image of `size` bytes the way `in_place` asks.
    fn fits(&self, size: u64, in_place: bool) -> bool {
        match self {
            Readback::Copied(b) => !in_place && b.size == size,
            Readback::InPlace { .. } => in_place,
        }
    }
}

/// Everything one frame in flight uses. Fields are declared child-first.
pub(crate) struct FrameSlot {
    /// The geometry the recorded draws read, kept alive until the fence has signalled.
    pub(crate) geometry: Option<Arc<SceneGeometry>>,
    pub(crate) descriptors: ViewDescriptors,
    /// The view buffer, and the regions `descriptors` points at in it (none yet).
    view: Option<(Buffer, Option<ViewRegions>)>,
    /// Where the colour is read.
    pub(crate) color: Option<Readback>,
    pub(crate) depth: Option<Buffer>,
    /// Where each pass attachment of the target is read, in location order.
    pub(crate) pass_readback: Vec<(PassAttachment, Readback)>,
    pub(crate) target: Option<RenderTarget>,
    /// Where the device draws a frame in parts, the timestamps written between them.
    pub(crate) part_ends: Option<TimestampQueries>,
    pub(crate) commands: CommandBuffer,
    pub(crate) shape: Option<FrameShape>,
}

impl FrameSlot {
    /// An empty slot; its target and buffers are made for the first frame it renders.
    pub fn new(device: &Arc<Device>, layout: &PipelineLayout) -> Result<Box<FrameSlot>> {
        Ok(Box::new(FrameSlot {
            geometry: None,
            descriptors: ViewDescriptors::new(device, layout)?,
            view: None,
            color: None,
            depth: None,
            pass_readback: Vec::new(),
            target: None,
            part_ends: match device.info.draws_in_parts() {
                true => Some(TimestampQueries::new(device, "frame part ends", MAX_PARTS - 1)?),
                false => None,
            },
            commands: CommandBuffer::new(device, "frame commands")?,
            shape: None,
        }))
    }

    /// Makes the target and readback buffers fit `desc` (a slot is reused at one size and
    /// format as long as they stay the same).
    pub fn fit(
        &mut self,
        device: &Arc<Device>,
        pass: &RenderPass,
        desc: &TargetDesc,
        pick_layout: vk::DescriptorSetLayout,
    ) -> Result<()> {
        if self.target.as_ref().map(|t| t.desc) != Some(*desc) {
            self.target = None;
            let target = RenderTarget::new(device, pass, desc, Some(pick_layout)).map_err(|e| match e {
                // Name the frame, not only the attachment that did not fit.
                Error::OutOfDeviceMemory { what, bytes, device } => Error::OutOfDeviceMemory {
                    what: format!(
                        "the {what} of a {}x{} frame with {} sample(s)",
                        desc.width, desc.height, desc.pass.samples
                    ),
                    bytes,
                    device,
                },
                e => e,
            })?;
            self.target = Some(target);
        }
        let pixels = u64::from(desc.width) * u64::from(desc.height);
        let color_bytes = pixels * desc.pass.color_format.bytes_per_pixel();
        let color_in_place = desc.pass.color_in_place;
        if !self.color.as_ref().is_some_and(|r| r.fits(color_bytes, color_in_place)) {
            self.color = None;
            self.color = Some(Readback::new(device, "colour", color_bytes, color_in_place)?);
        }
        if desc.pass.keep_depth {
            fit_buffer(device, &mut self.depth, "depth readback", pixels * DEPTH_BYTES)?;
        }
        let attachments = desc.pass.groups.attachments();
        let size = |a: PassAttachment| pixels * a.bytes_per_pixel();
        let in_place = desc.pass.passes_in_place;
        let fits = self.pass_readback.len() == attachments.len()
            && self
                .pass_readback
                .iter()
                .zip(&attachments)
                .all(|((a, r), &want)| *a == want && r.fits(size(want), in_place));
        if !fits {
            self.pass_readback.clear();
            for a in attachments {
                self.pass_readback.push((a, Readback::new(device, a.name(), size(a), in_place)?));
            }
        }
        Ok(())
    }

    /// Packs the rows of the images read in place whose rows the device pads (once the frame
    /// has completed).
    fn pack_in_place(&mut self) {
        let Some(target) = self.target.as_ref() else { return };
        let height = target.desc.height as usize;
        let color = self.color.iter_mut().map(|r| (Role::Color, r));
        let passes = self.pass_readback.iter_mut().map(|(a, r)| (Role::Pass(*a), r));
        for (role, readback) in color.chain(passes) {
            let Readback::InPlace { packed } = readback else { continue };
            let (bytes, pitch) = target.output(role).mapped_rows();
            pack_rows(bytes, pitch, row_bytes(target, role), height, packed);
        }
    }

    /// The readback of `role` (`Color` or `Pass`), if the target has it.
    fn readback(&self, role: Role) -> Option<&Readback> {
        match role {
            Role::Color => self.color.as_ref(),
            Role::Pass(a) => self.pass_readback.iter().find(|(b, _)| *b == a).map(|(_, r)| r),
            _ => None,
        }
    }

    /// The bytes of `role`'s final values (`Color` or `Pass`), rows packed, if the target has
    /// them.
    fn output_bytes(&self, role: Role) -> Option<&[u8]> {
        Some(match self.readback(role)? {
            Readback::Copied(buffer) => buffer.mapped(),
            Readback::InPlace { packed } if !packed.is_empty() => packed,
            Readback::InPlace { .. } => {
                let target = self.target.as_ref().expect("a slot reading in place has its target");
                let (bytes, _) = target.output(role).mapped_rows();
                &bytes[..row_bytes(target, role) * target.desc.height as usize]
            }
        })
    }

    /// The colour's bytes, rows packed, writable.
    fn color_bytes_mut(&mut self) -> &mut [u8] {
        match self.color.as_mut().expect("a rendered frame has colour") {
            Readback::Copied(buffer) => buffer.mapped_mut(),
            Readback::InPlace { packed } if !packed.is_empty() => packed,
            Readback::InPlace { .. } => {
                let target = self.target.as_mut().expect("a slot reading in place has its target");
                let size = row_bytes(target, Role::Color) * target.desc.height as usize;
                &mut target.output_mut(Role::Color).mapped_rows_mut().0[..size]
            }
        }
    }

    /// Writes `view` into the view buffer (grown if needed) and points the set at it.
    pub fn write_view(&mut self, device: &Arc<Device>, view: &ViewData) -> Result<()> {
        let bytes = view.binding_bytes();
        let regions = ViewRegions::packed(bytes.map(|b| b.len() as u64));
        view.check_fits(device.info.max_storage_buffer_range, &device.info.name)?;
        let fits = self.view.as_ref().is_some_and(|(b, _)| b.size >= regions.total());
        if !fits {
            self.view = None;
            let desc = BufferDesc {
                name: "view data",
                size: regions.total(),
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
                memory: MemoryUse::Upload,
            };
            self.view = Some((Buffer::new(device, &desc)?, None));
        }
        let (buffer, pointed) = self.view.as_mut().expect("made above");
        if *pointed != Some(regions) {
            self.descriptors.point_at(buffer, &regions);
            *pointed = Some(regions);
        }
        let offsets = [regions.frame, regions.lights, regions.material_rows, regions.light_products];
        for (region, bytes) in offsets.iter().zip(bytes) {
            buffer.write_at(region.offset, bytes);
        }
        Ok(())
    }
}

/// The bytes of one row of `role`'s final values (`Color` or `Pass`).
fn row_bytes(target: &RenderTarget, role: Role) -> usize {
    let bytes_per_pixel = match role {
        Role::Pass(a) | Role::PassSingle(a) => a.bytes_per_pixel(),
        _ => target.desc.pass.color_format.bytes_per_pixel(),
    };
    target.desc.width as usize * bytes_per_pixel as usize
}

/// Fills `packed` with the `height` rows of `row` bytes that lie `pitch` bytes apart in
/// `bytes`, or leaves it empty where they are packed already (`pitch == row`).
fn pack_rows(bytes: &[u8], pitch: usize, row: usize, height: usize, packed: &mut Vec<u8>) {
    packed.clear();
    if pitch != row {
        packed.extend((0..height).flat_map(|y| &bytes[y * pitch..y * pitch + row]));
    }
}

/// Keeps `buffer` a readback buffer of exactly `size` bytes.
fn fit_buffer(device: &Arc<Device>, buffer: &mut Option<Buffer>, name: &str, size: u64) -> Result<()> {
    if buffer.as_ref().map(|b| b.size) != Some(size) {
        *buffer = None;
        *buffer = Some(Buffer::new(device, &BufferDesc::readback(name, size))?);
    }
    Ok(())
}

/// A frame submitted to the GPU. [`SubmittedFrame::wait`] gives its pixels; dropping it
/// waits for the GPU and returns its slot.
pub struct SubmittedFrame {
    slot: Option<Box<FrameSlot>>,
    pool: Arc<SlotPool>,
}

/// A rendered frame whose pixels are in mapped readback memory. Dropping it returns its slot to
/// the renderer (it may be sent to another thread, encoded there and dropped there).
pub struct RenderedFrame {
    slot: Option<Box<FrameSlot>>,
    pool: Arc<SlotPool>,
    /// Which pixels a triangle covers, found once for all the passes made from this frame.
    coverage: std::sync::OnceLock<Vec<bool>>,
}

impl SubmittedFrame {
    pub(crate) fn new(slot: Box<FrameSlot>, pool: Arc<SlotPool>) -> SubmittedFrame {
        SubmittedFrame { slot: Some(slot), pool }
    }

    /// Waits until the frame has been rendered and read back.
    pub fn wait(mut self) -> Result<RenderedFrame> {
        let mut slot = self.slot.take().expect("a submitted frame has its slot");
        let waited = slot.commands.wait();
        slot.geometry = None;
        if let (Ok(()), Some(shape)) = (&waited, slot.shape) {
            slot.pack_in_place();
            if shape.straight_alpha {
                shape.format.unpremultiply(slot.color_bytes_mut());
            }
        }
        let rendered =
            RenderedFrame { slot: Some(slot), pool: self.pool.clone(), coverage: std::sync::OnceLock::new() };
        waited.map(|()| rendered)
    }
}

impl Drop for SubmittedFrame {
    fn drop(&mut self) {
        if let Some(mut slot) = self.slot.take() {
            let _ = slot.commands.wait();
            slot.geometry = None;
            give_back(&self.pool, slot);
        }
    }
}

impl RenderedFrame {
    fn shape(&self) -> FrameShape {
        self.slot.as_ref().and_then(|s| s.shape).expect("a rendered frame has its shape")
    }

    /// Width and height in pixels.
    pub fn dimensions(&self) -> (u32, u32) {
        let s = self.shape();
        (s.width, s.height)
    }

    /// The colour pixels, read in place from the readback buffer or the colour image.
    pub fn color(&self) -> PixelView<'_> {
        let shape = self.shape();
        let bytes = self.slot.as_ref().and_then(|s| s.output_bytes(Role::Color));
        PixelView::new(
            shape.width,
            shape.height,
            shape.format.pixel_format(),
            bytes.expect("a rendered frame has colour"),
        )
    }

    /// The D32 depth values, row-major, row 0 at the top (when they were asked for).
    pub fn depth(&self) -> Option<Vec<f32>> {
        let slot = self.slot.as_ref()?;
        slot.shape?
            .depth
            .then(|| bytemuck::pod_collect_to_vec(slot.depth.as_ref().expect("read back").mapped()))
    }

    /// The pass attachments' mapped values, ready to be made into passes.
    fn attachments(&self) -> Attachments<'_> {
        let shape = self.shape();
        let slot = self.slot.as_ref().expect("a rendered frame has its slot");
        let floats =
            |a: PassAttachment| slot.output_bytes(Role::Pass(a)).map(bytemuck::cast_slice::<u8, f32>);
        let words = |a: PassAttachment| slot.output_bytes(Role::Pass(a)).map(bytemuck::cast_slice::<u8, u32>);
        let depth = slot
            .depth
            .as_ref()
            .filter(|_| shape.depth_kept)
            .map(|b| bytemuck::cast_slice::<u8, f32>(b.mapped()));
        Attachments {
            width: shape.width,
            height: shape.height,
            samples: shape.samples,
            viewpoint: shape.viewpoint,
            depth,
            coverage: &self.coverage,
            geometry: all_present(PassAttachment::GEOMETRY.map(words)),
            terms: all_present(PassAttachment::TERMS.map(floats)),
        }
    }

    /// The passes asked for.
    pub fn passes_asked(&self) -> Passes {
        self.shape().passes
    }

    /// The image of `pass` (not colour: see [`Self::color`]), if it was asked for.
    pub fn pass(&self, pass: Pass) -> Option<PassImage> {
        self.shape().passes.contains(pass).then(|| self.attachments().pass(pass)).flatten()
    }

    /// An owned copy of the pixels and passes.
    pub fn to_frame(&self) -> Frame {
        let passes = self.attachments().passes(self.shape().passes);
        Frame { color: self.color().to_pixels(), depth: self.depth(), passes }
    }
}

impl Drop for RenderedFrame {
    fn drop(&mut self) {
        if let Some(slot) = self.slot.take() {
            give_back(&self.pool, slot);
        }
    }
}

/// Returns an idle slot to the pool.
fn give_back(pool: &SlotPool, slot: Box<FrameSlot>) {
    pool.lock().unwrap_or_else(|e| e.into_inner()).push(slot);
}

#[cfg(test)]
mod tests {
    use super::pack_rows;

    #[test]
    fn padded_rows_are_packed_and_packed_rows_left_alone() {
        // Two rows of 3 bytes, 5 apart (the last row unpadded, as a linear image may end).
        let bytes = [1, 2, 3, 0, 0, 4, 5, 6];
        let mut packed = vec![9];
        pack_rows(&bytes, 5, 3, 2, &mut packed);
        assert_eq!(packed, [1, 2, 3, 4, 5, 6]);
        pack_rows(&bytes[..6], 3, 3, 2, &mut packed);
        assert!(packed.is_empty());
    }
}
