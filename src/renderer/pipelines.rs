//! The renderer's pipelines and render passes, made on first use and kept for its lifetime, and
//! the pipeline cache they are compiled through (saved to disk after each new pipeline).

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::sync::Arc;

use crate::error::Result;
use crate::vulkan::device::Device;
use crate::vulkan::pipeline::{Pipeline, PipelineDesc, PipelineLayout};
use crate::vulkan::pipeline_cache::{CacheLocation, PipelineCache};
use crate::vulkan::render_pass::{RenderPass, RenderPassDesc};

/// Every pipeline and render pass made so far, by description.
pub struct Pipelines {
    // Declared child-first: pipelines go before their passes, cache and layout.
    pipelines: HashMap<PipelineDesc, Pipeline>,
    passes: HashMap<RenderPassDesc, RenderPass>,
    cache: PipelineCache,
    pub(crate) layout: PipelineLayout,
}

impl Pipelines {
    /// The shared layout and a cache kept at `location`.
    pub fn new(device: &Arc<Device>, location: &CacheLocation) -> Result<Pipelines> {
        Ok(Pipelines {
            pipelines: HashMap::new(),
            passes: HashMap::new(),
            cache: PipelineCache::new(device, location)?,
            layout: PipelineLayout::new(device)?,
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
    pub fn get(
        &mut self,
        device: &Arc<Device>,
        desc: &PipelineDesc,
    ) -> Result<(&Pipeline, &RenderPass, &PipelineLayout)> {
        self.pass(device, &desc.pass)?;
        if !self.pipelines.contains_key(desc) {
            let pipeline = Pipeline::new(device, &self.layout, &self.passes[&desc.pass], &self.cache, desc)?;
            self.pipelines.insert(*desc, pipeline);
            if let Err(e) = self.cache.save() {
                eprintln!("warning: pipeline cache not saved: {e}");
            }
        }
        Ok((&self.pipelines[desc], &self.passes[&desc.pass], &self.layout))
    }

    /// Bytes of pipeline cache found on disk when the renderer opened (0: cold cache).
    pub fn cache_loaded_bytes(&self) -> usize {
        self.cache.loaded_bytes()
    }
}
