//! The renderer's pipelines and render passes, made on first use and kept for its lifetime, and
//! the pipeline cache they are compiled through (saved to disk after each new pipeline).

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::sync::Arc;

use crate::error::Result;
use crate::vulkan::device::Device;
use crate::vulkan::pick::PickPipeline;
use crate::vulkan::pipeline::{Pipeline, PipelineDesc, PipelineLayout};
use crate::vulkan::pipeline_cache::{CacheLocation, PipelineCache};
use crate::vulkan::render_pass::{RenderPass, RenderPassDesc};

/// Every pipeline and render pass made so far, by description.
pub struct Pipelines {
    // Declared child-first: pipelines go before their passes, cache and layout.
    pipelines: HashMap<PipelineDesc, Pipeline>,
    picks: HashMap<RenderPassDesc, PickPipeline>,
    passes: HashMap<RenderPassDesc, RenderPass>,
    cache: PipelineCache,
    pub(crate) layout: PipelineLayout,
    pub(crate) pick_layout: PipelineLayout,
}

/// What recording a frame needs of [`Pipelines`]: the pipeline, its render pass and layout,
/// and (4 samples with geometry passes) the pick's pipeline and layout.
pub struct Bound<'a> {
    /// The shading pipeline for the frame's program, culling and pass set.
    pub pipeline: &'a Pipeline,
    /// The render pass `pipeline` was built for.
    pub pass: &'a RenderPass,
    /// The shading pipeline's layout, to bind its descriptor set with.
    pub layout: &'a PipelineLayout,
    /// The pick pipeline and its layout, for 4-sample renders with geometry passes; `None`
    /// otherwise.
    pub pick: Option<(&'a PickPipeline, &'a PipelineLayout)>,
}

impl Pipelines {
    /// The shared layout and a cache kept at `location`.
    pub fn new(device: &Arc<Device>, location: &CacheLocation) -> Result<Pipelines> {
        Ok(Pipelines {
            pipelines: HashMap::new(),
            picks: HashMap::new(),
            passes: HashMap::new(),
            cache: PipelineCache::new(device, location)?,
            layout: PipelineLayout::new(device)?,
            pick_layout: PipelineLayout::pick(device)?,
        })
    }

    /// The render pass for `desc`, made if new.
    pub fn pass(&mut self, device: &Arc<Device>, desc: &RenderPassDesc) -> Result<&RenderPass> {
        Ok(match self.passes.entry(*desc) {
            Entry::Occupied(e) => e.into_mut(),
            Entry::Vacant(e) => e.insert(RenderPass::new(device, desc)?),
        })
    }

    /// The pipeline for `desc`, its render pass and the layout, made if new. A new pipeline is saved to
    /// the cache file at once: a later run is then warm even if this one is killed.
    pub fn get(&mut self, device: &Arc<Device>, desc: &PipelineDesc) -> Result<Bound<'_>> {
        self.pass(device, &desc.pass)?;
        let mut made = false;
        if !self.pipelines.contains_key(desc) {
            let pipeline = Pipeline::new(device, &self.layout, &self.passes[&desc.pass], &self.cache, desc)?;
            self.pipelines.insert(*desc, pipeline);
            made = true;
        }
        if desc.pass.picks() && !self.picks.contains_key(&desc.pass) {
            let pick = PickPipeline::new(device, &self.pick_layout, &self.passes[&desc.pass], &self.cache)?;
            self.picks.insert(desc.pass, pick);
            made = true;
        }
        if made {
            if let Err(e) = self.cache.save() {
                crate::terminal::warn(&format!("pipeline cache not saved: {e}"));
            }
        }
        Ok(Bound {
            pipeline: &self.pipelines[desc],
            pass: &self.passes[&desc.pass],
            layout: &self.layout,
            pick: self.picks.get(&desc.pass).map(|p| (p, &self.pick_layout)),
        })
    }

    /// The graphics pipelines made so far (one per [`PipelineDesc`] drawn with).
    pub fn count(&self) -> usize {
        self.pipelines.len()
    }

    /// Bytes of pipeline cache found on disk when the renderer opened (0: cold cache).
    pub fn cache_loaded_bytes(&self) -> usize {
        self.cache.loaded_bytes()
    }
}
