//! A gem's environment on the GPU: vkcrystal's own maps (the built-in `studio`, files) in a
//! storage buffer, or a host's image and sampler, each behind a descriptor set that the gem's
//! pipelines read; the current one last, the others kept for frames in flight until released.

use super::CrystalRenderer;
use crate::core::environment::Environment;
use crate::core::params::EnvironmentSource;
use crate::error::Error;
use crate::vk::{vk, Buffer, DescriptorSet, PipelineLayout, SetContents};
use std::sync::Arc;

/// An environment on the GPU: the descriptor set the gem's pipelines read it through (for
/// vkcrystal's own maps the set owns the storage buffer it points at; see `gem.glsl`).
pub(super) struct GpuEnvironment {
    /// Where the map came from: None for a host's image.
    pub(super) source: Option<EnvironmentSource>,
    pub(super) set: DescriptorSet,
}

/// A host's own environment for gem frames: an equirectangular image (linear light, +Y up, the
/// image's centre facing -Z, 2:1, as a file given to `environment` would be) that the host
/// made, uploaded and keeps, read through its own sampler. A sampler with linear filtering,
/// `addressModeU = REPEAT` and `addressModeV = CLAMP_TO_EDGE` filters it as vkcrystal filters
/// its own maps; the shaders read mip level 0.
#[derive(Debug, Clone, Copy)]
pub struct HostEnvironment {
    /// A 2D view of the image (a colour format the device can sample; the red, green and blue
    /// channels are read).
    pub view: vk::ImageView,
    /// The sampler the gem's fragment stages read the view through.
    pub sampler: vk::Sampler,
    /// The image's layout whenever a command buffer that draws a gem with it executes:
    /// `SHADER_READ_ONLY_OPTIMAL` (or `GENERAL`, `READ_ONLY_OPTIMAL`).
    pub layout: vk::ImageLayout,
}

/// The width of the built-in `studio` environment the renderer makes (its height is half).
pub const STUDIO_WIDTH: u32 = 512;

impl CrystalRenderer {
    /// Makes `environment` the one gem frames reflect and refract (and show behind the
    /// crystal), recorded as coming from `source`: [`CrystalRenderer::prepare`] loads
    /// `CrystalParams::environment` itself where it differs from the current source, so a
    /// host that has already loaded the file (to check it before any GPU work) hands it over
    /// here. The map goes into a new buffer and descriptor set; the previous ones stay until
    /// [`CrystalRenderer::release_unused_environments`], so frames in flight keep theirs. It
    /// ends a host's environment image (see [`CrystalRenderer::use_host_environment`]).
    pub fn set_environment(
        &mut self,
        source: EnvironmentSource,
        environment: &Environment,
    ) -> Result<(), Error> {
        let words = environment.gpu_words();
        let bytes: &[u8] = bytemuck::cast_slice(&words);
        let limit = self.device.info().max_storage_buffer_range as usize;
        if bytes.len() > limit {
            return Err(Error::Input(format!(
                "environment {source}: {}x{} texels take {} bytes, above this device's limit of \
                 {limit} (maxStorageBufferRange): use a smaller map",
                environment.width(),
                environment.height(),
                bytes.len()
            )));
        }
        let name = format!("environment {source}");
        let buffer = Buffer::with_data(
            &self.device,
            &name,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            bytes,
        )?;
        let set = DescriptorSet::with_storage_buffer(
            &self.device,
            &name,
            &self.environment_layouts[0],
            buffer,
        )?;
        self.environments.push(GpuEnvironment {
            source: Some(source),
            set,
        });
        self.host_environment = false;
        Ok(())
    }
    /// Makes the host's own environment image the one gem frames reflect, refract and show
    /// behind the crystal, whatever their `CrystalParams::environment` says, until
    /// [`CrystalRenderer::use_own_environment`] or [`CrystalRenderer::set_environment`]. The
    /// environment's rotation and intensity still come from the frame's properties. It makes a
    /// new descriptor set; the previous environment stays until
    /// [`CrystalRenderer::release_unused_environments`], so frames in flight keep theirs.
    /// Call [`CrystalRenderer::prepare`] again before recording a gem frame (the image's
    /// pipelines are made there).
    ///
    /// # Safety
    /// - `environment.view` and `environment.sampler` are live handles of the renderer's
    ///   device; the view is a 2D view of an image made with `SAMPLED` usage, in
    ///   `environment.layout` whenever a command buffer that draws a gem with it executes.
    /// - Both outlive every such command buffer's execution and the set's release (destroy
    ///   them only after [`CrystalRenderer::release_unused_environments`] freed it, or after
    ///   dropping the renderer, with no such work pending).
    #[allow(unsafe_code)] // a contract the host holds (# Safety)
    pub unsafe fn use_host_environment(
        &mut self,
        environment: HostEnvironment,
    ) -> Result<(), Error> {
        // SAFETY: forwarded from the caller's contract.
        let set = unsafe {
            DescriptorSet::environment(
                &self.device,
                "host environment",
                &self.environment_layouts[1],
                SetContents::Image {
                    view: environment.view,
                    sampler: environment.sampler,
                    layout: environment.layout,
                },
            )?
        };
        self.environments.push(GpuEnvironment { source: None, set });
        self.host_environment = true;
        Ok(())
    }
    /// Ends a host's environment image: the next [`CrystalRenderer::prepare`] of a gem frame
    /// loads the frame's `CrystalParams::environment` again (the host's set stays until
    /// [`CrystalRenderer::release_unused_environments`]).
    pub fn use_own_environment(&mut self) {
        self.host_environment = false;
    }
    /// Whether gem frames read a host's environment image (see
    /// [`CrystalRenderer::use_host_environment`]).
    pub fn uses_host_environment(&self) -> bool {
        self.environments.last().is_some_and(|e| e.source.is_none())
    }
    /// Frees every environment and gem ray tree (see [`CrystalRenderer::prepare`]) but the
    /// current ones.
    ///
    /// # Safety
    /// No command buffer that recorded this renderer drawing a gem with another environment or
    /// of another shape is pending execution.
    #[allow(unsafe_code)] // a contract the host holds (# Safety)
    pub unsafe fn release_unused_environments(&mut self) {
        self.keep_current_environment();
    }
    pub(super) fn keep_current_environment(&mut self) {
        self.keep_current_ray_tree();
        let n = self.environments.len();
        if n > 1 {
            self.environments.drain(..n - 1);
        }
    }
    /// For vkcrystal's own hosts: frees every environment and ray tree but the current ones,
    /// after waiting for the device if there is any to free.
    #[cfg_attr(not(feature = "headless"), allow(dead_code))]
    pub(crate) fn release_environments_when_idle(&mut self) -> Result<(), Error> {
        if self.environments.len() > 1 || self.ray_trees.len() > 1 {
            self.device.wait_idle()?;
            self.keep_current_environment();
        }
        Ok(())
    }

    /// The crystal's pipeline layout, or (`image`) the one of gems under a host's image.
    pub(super) fn layout_of(&self, image: bool) -> &Arc<PipelineLayout> {
        if image {
            &self.image_layout
        } else {
            &self.layout
        }
    }
    /// Where the current environment came from (None before any gem frame or
    /// [`CrystalRenderer::set_environment`], and while a host's image is current).
    pub fn environment_source(&self) -> Option<&EnvironmentSource> {
        self.environments.last().and_then(|e| e.source.as_ref())
    }
    /// Makes the environment `source` current if it is not: the built-in studio, or (with the
    /// `headless` feature, which reads image files) a file.
    pub(super) fn ensure_environment(&mut self, source: &EnvironmentSource) -> Result<(), Error> {
        if self.host_environment || self.environment_source() == Some(source) {
            return Ok(());
        }
        let environment = match source {
            EnvironmentSource::Studio => Environment::studio(STUDIO_WIDTH),
            #[cfg(feature = "headless")]
            EnvironmentSource::File(path) => Environment::load(path)?,
            #[cfg(not(feature = "headless"))]
            EnvironmentSource::File(path) => {
                return Err(Error::Usage(format!(
                    "environment {}: reading image files needs vkcrystal's `headless` \
                     feature; load the map yourself and give it with \
                     CrystalRenderer::set_environment",
                    path.display()
                )))
            }
        };
        self.set_environment(source.clone(), &environment)
    }
}
