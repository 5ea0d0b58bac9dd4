//! Shader hot reload's renderer side: once `crate::shaders` holds new code for some shaders,
//! the passes that use them get new pipelines between two frames, made from the same
//! declarations as the old ones. The environment's maps, made once by their own frame, are
//! made again when one of their shaders changed (and the main frame then built again, as its
//! passes bind those maps).

use super::graph::Graph;
use super::passes::environment as environment_pass;
use super::{environment, frame, Renderer};
use crate::vk::pipeline::PipelineLayoutDesc;
use crate::vk::VkResult;

impl Renderer {
    /// Makes again the pipelines of every pass that uses one of `shaders` (names under
    /// `shaders_glsl/`, whose code `crate::shaders::replace` has just changed). On an error
    /// every pass keeps the pipelines it had. Returns the passes remade.
    pub fn reload_shaders(&mut self, shaders: &[String]) -> VkResult<Vec<&'static str>> {
        let uses = |layout: &PipelineLayoutDesc| layout.shaders.iter().any(|s| shaders.iter().any(|c| c == s));
        // The shadow cache was drawn by the old shaders.
        if let Some(c) = &mut self.shadow_cache {
            c.invalidate();
        }
        let atlas = self.overlay.as_ref().map(super::Overlay::image);
        if !uses(&environment_pass::LAYOUT) {
            let (plan, _) = frame::plan(&self.features, &self.environment.views, atlas);
            return self.graph.remake_passes(&self.cache, plan, |decl| decl.layout.is_some_and(uses));
        }
        let environment = environment::Environment::new(
            &self.gpu,
            &self.cache,
            self.sun.direction,
            self.settings.sky_size,
            self.features.sky,
            self.features.ibl,
        )?;
        let (plan, targets) = frame::plan(&self.features, &environment.views, atlas);
        let external = !self.features.offscreen();
        let mut graph = Graph::build(&self.gpu, &self.cache, Some(&self.slots.layout), plan, self.extent(), external)?;
        if !(external && self.outputs.is_empty()) {
            graph.bind(&self.outputs)?;
        }
        // The old maps and passes are destroyed once the frames using them finish.
        self.environment = environment;
        self.graph = graph;
        self.targets = targets;
        let mut remade = vec![environment_pass::NAME];
        remade.extend(self.graph.pass_names());
        Ok(remade)
    }

    /// Saves the driver's pipeline cache for the next run, unless hot reload replaced shaders:
    /// pipelines of edited code would only grow the file, with nothing ever removing them.
    pub(super) fn save_pipeline_cache(&self) {
        if crate::shaders::replaced_names().is_empty() {
            self.cache.save();
        }
    }
}
