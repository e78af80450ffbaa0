//! What a renderer is made for: the host's attachments and render mode, the output encoding,
//! the depth test, the quality; the geometry path of a frame.

use ash::vk;
use std::sync::{Arc, Mutex};

/// A choice with a name: on the command line, in presets, in object names. The CLI's value
/// lists are made from these, so the names live here only.
pub trait Named: Copy + Send + Sync + 'static {
    /// Every value, in order.
    const ALL: &'static [Self];
    /// The name.
    fn name(self) -> &'static str;
    /// The value of a name.
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.name() == name)
    }
}

impl Named for Geometry {
    const ALL: &'static [Self] = &[Geometry::Tessellated, Geometry::Mesh];
    fn name(self) -> &'static str {
        Geometry::name(self)
    }
}

impl Named for Quality {
    const ALL: &'static [Self] = &[Quality::Default, Quality::Reference];
    fn name(self) -> &'static str {
        Quality::name(self)
    }
}

impl Named for crate::core::push::View {
    const ALL: &'static [Self] = &crate::core::push::View::ALL;
    fn name(self) -> &'static str {
        crate::core::push::View::name(self)
    }
}

impl Named for crate::core::params::ColorMode {
    const ALL: &'static [Self] = &crate::core::params::ColorMode::ALL;
    fn name(self) -> &'static str {
        crate::core::params::ColorMode::name(self)
    }
}

/// The formats of the attachments the crystal is drawn into. With a render pass they describe
/// the subpass's attachments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TargetFormat {
    /// Colour attachment format: `_SRGB` (the hardware encodes), UNORM (the shaders encode
    /// sRGB themselves) or float (linear light, unclamped: HDR). See [`OutputEncoding`].
    pub color: vk::Format,
    /// Depth attachment format; UNDEFINED for none (no depth test).
    pub depth: vk::Format,
    /// Stencil attachment format (the depth format again for a combined depth/stencil
    /// format); UNDEFINED for none. The crystal neither tests nor writes stencil.
    pub stencil: vk::Format,
    /// Samples per pixel of the colour and depth attachments.
    pub samples: vk::SampleCountFlags,
}

impl TargetFormat {
    /// A colour and a depth attachment (no stencil) with `samples` per pixel.
    pub fn new(color: vk::Format, depth: vk::Format, samples: vk::SampleCountFlags) -> Self {
        Self {
            color,
            depth,
            stencil: vk::Format::UNDEFINED,
            samples,
        }
    }
}

/// How the host renders: the pipelines are made for one of these.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RenderMode {
    /// Dynamic rendering (Vulkan 1.3 `dynamicRendering`): draw between the host's
    /// `vkCmdBeginRendering` and `vkCmdEndRendering` with attachments of the
    /// [`TargetFormat`].
    #[default]
    DynamicRendering,
    /// A subpass of the host's render pass, whose attachments are those of the
    /// [`TargetFormat`]. The pipelines are compatible with any render pass compatible with
    /// this one.
    RenderPass {
        /// The render pass (it must outlive the renderer's pipeline creation).
        render_pass: vk::RenderPass,
        /// The subpass index.
        subpass: u32,
    },
}

/// What the fragment stages write to the colour attachment (the value of their
/// `OUTPUT_ENCODING` specialisation constant).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputEncoding {
    /// Linear light: for `_SRGB` attachments (the hardware encodes on write and blends in
    /// linear light) and float attachments (HDR; values above 1 are kept).
    Linear = 0,
    /// sRGB-encoded values: for UNORM attachments, which store what they are given. Blending
    /// then happens on encoded values, which differs slightly where the crystal is
    /// transparent.
    Srgb = 1,
}

impl OutputEncoding {
    /// The encoding a colour format needs: [`OutputEncoding::Linear`] for `_SRGB` and float
    /// formats, [`OutputEncoding::Srgb`] for every other (UNORM) format.
    pub fn for_format(format: vk::Format) -> Self {
        let name = format!("{format:?}");
        if name.contains("SRGB") || name.contains("FLOAT") {
            OutputEncoding::Linear
        } else {
            OutputEncoding::Srgb
        }
    }
}

/// Everything a [`crate::CrystalRenderer`] is made for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RendererOptions {
    /// Dynamic rendering or a render pass.
    pub mode: RenderMode,
    /// The attachments' formats and samples.
    pub format: TargetFormat,
    /// What the fragment stages write; None: [`OutputEncoding::for_format`] of the colour
    /// format.
    pub encoding: Option<OutputEncoding>,
    /// The depth test (with a depth attachment): `LESS_OR_EQUAL` for a depth buffer cleared
    /// to 1, `GREATER_OR_EQUAL` for reverse-Z (cleared to 0; the orbit camera then reverses
    /// its depth too).
    pub depth_compare: vk::CompareOp,
    /// Whether the crystal writes depth (it tests it either way).
    pub depth_write: bool,
    /// Default or reference quality.
    pub quality: Quality,
}

impl RendererOptions {
    /// Dynamic rendering into `format`, sRGB-correct output, depth `LESS_OR_EQUAL` with
    /// writes, default quality.
    pub fn new(format: TargetFormat) -> Self {
        Self {
            mode: RenderMode::DynamicRendering,
            format,
            encoding: None,
            depth_compare: vk::CompareOp::LESS_OR_EQUAL,
            depth_write: true,
            quality: Quality::Default,
        }
    }

    /// The output encoding in effect.
    pub fn output_encoding(&self) -> OutputEncoding {
        self.encoding
            .unwrap_or_else(|| OutputEncoding::for_format(self.format.color))
    }

    /// Whether depth is reversed (a `GREATER`-style compare).
    pub fn reverse_z(&self) -> bool {
        matches!(
            self.depth_compare,
            vk::CompareOp::GREATER | vk::CompareOp::GREATER_OR_EQUAL
        )
    }
}

/// The optional device features the host enabled on its device. Without `tessellation` only
/// [`Geometry::Mesh`] can be drawn; without `fill_mode_non_solid` no wireframe view. Read it
/// from the struct the device was created with ([`DeviceFeatures::from_vk`]) rather than
/// keeping it in step by hand.
pub use crate::vk::DeviceFeatures;

impl DeviceFeatures {
    /// The optional features vkcrystal uses, as enabled in `enabled` (the
    /// `VkDeviceCreateInfo::pEnabledFeatures` the host created its device with).
    pub fn from_vk(enabled: &vk::PhysicalDeviceFeatures) -> Self {
        Self {
            tessellation: enabled.tessellation_shader == vk::TRUE,
            fill_mode_non_solid: enabled.fill_mode_non_solid == vk::TRUE,
            pipeline_statistics: enabled.pipeline_statistics_query == vk::TRUE,
        }
    }

    /// As [`DeviceFeatures::from_vk`], for a host that enabled its features through a
    /// `VkPhysicalDeviceFeatures2` chain (its core 1.0 `features`; vkcrystal uses nothing
    /// further down the chain).
    pub fn from_vk2(enabled: &vk::PhysicalDeviceFeatures2<'_>) -> Self {
        Self::from_vk(&enabled.features)
    }

    /// The features to enable: `base` (what the host enables for itself) with every
    /// optional feature vkcrystal uses turned on where `supported` (from
    /// `vkGetPhysicalDeviceFeatures`) offers it. See [`requirements`].
    pub fn enable_usable(
        supported: &vk::PhysicalDeviceFeatures,
        base: vk::PhysicalDeviceFeatures,
    ) -> vk::PhysicalDeviceFeatures {
        let on = |offered: vk::Bool32, wanted: vk::Bool32| {
            if offered == vk::TRUE {
                vk::TRUE
            } else {
                wanted
            }
        };
        vk::PhysicalDeviceFeatures {
            tessellation_shader: on(supported.tessellation_shader, base.tessellation_shader),
            fill_mode_non_solid: on(supported.fill_mode_non_solid, base.fill_mode_non_solid),
            pipeline_statistics_query: on(
                supported.pipeline_statistics_query,
                base.pipeline_statistics_query,
            ),
            ..base
        }
    }
}

/// What a host's device needs for vkcrystal, and what vkcrystal uses where it is there.
///
/// - Vulkan [`requirements::API_VERSION`] (1.3): the crystal's pipelines set the cull mode
///   as dynamic state.
/// - For [`RenderMode::DynamicRendering`], `VkPhysicalDeviceVulkan13Features::dynamicRendering`
///   ([`requirements::vulkan13_features`]); nothing for [`RenderMode::RenderPass`].
///   `maintenance4` (every 1.3 device has it) keeps the validation layers quiet about the
///   outputs a gem's fragment stage leaves unread.
/// - Device extensions: none ([`requirements::DEVICE_EXTENSIONS`]).
/// - Optional core features ([`requirements::OPTIONAL_FEATURES`], [`DeviceFeatures`]):
///   `tessellationShader` (the [`Geometry::Tessellated`] path; else [`Geometry::Mesh`]),
///   `fillModeNonSolid` (the wireframe view), `pipelineStatisticsQuery` (counted only by
///   vkcrystal's own benchmark).
/// - Instance extensions, optional: `VK_EXT_debug_utils`
///   ([`requirements::OPTIONAL_INSTANCE_EXTENSIONS`]): with it vkcrystal names every object
///   and labels every draw ([`HostDevice::debug_utils`]).
pub mod requirements {
    use super::RenderMode;
    use ash::vk;
    use std::ffi::CStr;

    /// The lowest Vulkan version the device (and the instance's `apiVersion`) must offer.
    pub const API_VERSION: u32 = vk::API_VERSION_1_3;

    /// Device extensions vkcrystal needs: none.
    pub const DEVICE_EXTENSIONS: &[&CStr] = &[];

    /// Instance extensions vkcrystal uses where they are enabled.
    pub const OPTIONAL_INSTANCE_EXTENSIONS: &[&CStr] = &[ash::ext::debug_utils::NAME];

    /// The optional core features vkcrystal uses (Vulkan's names), each with what it gives.
    pub const OPTIONAL_FEATURES: &[(&str, &str)] = &[
        ("tessellationShader", "the tessellated geometry path"),
        ("fillModeNonSolid", "the wireframe view"),
        (
            "pipelineStatisticsQuery",
            "primitive counts in vkcrystal's own benchmark",
        ),
    ];

    /// The Vulkan 1.3 features to chain into `VkDeviceCreateInfo` for `mode`:
    /// `dynamicRendering` for [`RenderMode::DynamicRendering`], and `maintenance4`, which
    /// every Vulkan 1.3 device has (a gem's fragment stage leaves some of the tessellated
    /// path's outputs unread; without maintenance4 the validation layers report each as a
    /// performance warning).
    pub fn vulkan13_features(mode: RenderMode) -> vk::PhysicalDeviceVulkan13Features<'static> {
        vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(mode == RenderMode::DynamicRendering)
            .maintenance4(true)
    }
}

/// The host's Vulkan objects a [`crate::CrystalRenderer`] is made on. It never destroys them,
/// never submits to a queue and never waits on the device.
#[derive(Clone, Copy)]
pub struct HostDevice<'a> {
    /// The host's instance.
    pub instance: &'a ash::Instance,
    /// The physical device of `device`.
    pub physical: vk::PhysicalDevice,
    /// The host's logical device (Vulkan 1.3; `dynamicRendering` for
    /// [`RenderMode::DynamicRendering`]).
    pub device: &'a ash::Device,
    /// The optional features the host enabled: [`DeviceFeatures::from_vk`] of the struct it
    /// created the device with.
    pub features: DeviceFeatures,
    /// Whether the host enabled `VK_EXT_debug_utils` on its instance: vkcrystal then names
    /// every object it creates and labels what it records.
    pub debug_utils: bool,
    /// A pipeline cache of the host's to create pipelines with (null: none).
    pub pipeline_cache: vk::PipelineCache,
}

/// Where a [`crate::CrystalRenderer`] takes its (few, small) buffers' memory from: its own
/// gpu-allocator or the host's. (Named so as not to clash with `gpu_allocator`'s `Allocator`
/// in a file that uses both.)
#[derive(Clone, Default)]
pub enum AllocatorChoice {
    /// A gpu-allocator of vkcrystal's own on the host's device.
    #[default]
    Own,
    /// The host's gpu-allocator (made for the same device). vkcrystal locks it only while
    /// creating or freeing a buffer.
    Shared(Arc<Mutex<gpu_allocator::vulkan::Allocator>>),
    /// The host's own allocator (VMA, a C callback table, ...), asked for the memory of every
    /// buffer and image vkcrystal makes, and told when each is freed.
    Host(Arc<dyn crate::vk::HostMemory>),
}

impl std::fmt::Debug for AllocatorChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            AllocatorChoice::Own => "Own",
            AllocatorChoice::Shared(_) => "Shared",
            AllocatorChoice::Host(_) => "Host",
        })
    }
}

/// How the sphere is subdivided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Geometry {
    /// Hardware tessellation of 20 icosahedron patches.
    #[default]
    Tessellated,
    /// A CPU-subdivided icosphere displaced in the vertex shader (the original's approach).
    Mesh,
}

impl Geometry {
    /// The best path a device with `features` can draw: [`Geometry::Tessellated`] where the
    /// host enabled `tessellationShader`, else [`Geometry::Mesh`]. What a [`crate::Frame`]
    /// whose `geometry` is None draws.
    pub fn for_device(features: &DeviceFeatures) -> Self {
        if features.tessellation {
            Geometry::Tessellated
        } else {
            Geometry::Mesh
        }
    }

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Geometry::Tessellated => "tessellated",
            Geometry::Mesh => "mesh",
        }
    }
}

/// Which shaders draw the crystal: the two qualities, and the benchmark's variants (not part
/// of the public API).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(not(feature = "bench"), allow(dead_code))]
pub(crate) enum Shading {
    /// The default: screen-space adaptive tessellation, the edge distance in each fragment from
    /// the vertex's candidate sites.
    #[default]
    Crystal,
    /// The original's approach: every patch at the `tessellation` level (a fixed mesh) and the
    /// exact noise recomputed in every fragment.
    Reference,
    /// The reference's fragment stage on the default's adaptive tessellation: the benchmark's
    /// measure of what the fragment stage alone gains.
    ReferenceFragments,
    /// A flat colour with the default's geometry and pipeline state: the benchmark's baseline.
    Flat,
}

impl Shading {
    /// The name used in object names and the benchmark.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Shading::Crystal => "crystal",
            Shading::Reference => "reference",
            Shading::ReferenceFragments => "reference fragments",
            Shading::Flat => "flat",
        }
    }
}

/// How exactly the crystal is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Quality {
    /// Adaptive tessellation, the edge distance from the vertices' candidate sites.
    #[default]
    Default,
    /// The original's approach: uniform tessellation at the `tessellation` level and the full
    /// noise in every fragment.
    Reference,
}

impl Quality {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Quality::Default => "default",
            Quality::Reference => "reference",
        }
    }

    /// The fragment shader of this quality.
    pub(crate) fn shading(self) -> Shading {
        match self {
            Quality::Default => Shading::Crystal,
            Quality::Reference => Shading::Reference,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn device_features_come_from_vulkans_structs() {
        let enabled = vk::PhysicalDeviceFeatures::default()
            .tessellation_shader(true)
            .geometry_shader(true);
        let f = DeviceFeatures::from_vk(&enabled);
        assert!(f.tessellation && !f.fill_mode_non_solid && !f.pipeline_statistics);
        let chained = vk::PhysicalDeviceFeatures2::default().features(enabled);
        assert_eq!(
            format!("{:?}", DeviceFeatures::from_vk2(&chained)),
            format!("{f:?}")
        );
        assert_eq!(Geometry::for_device(&f), Geometry::Tessellated);
        assert_eq!(
            Geometry::for_device(&DeviceFeatures::default()),
            Geometry::Mesh
        );
    }

    #[test]
    fn enable_usable_adds_only_what_the_device_offers_to_the_hosts_own() {
        let supported = vk::PhysicalDeviceFeatures::default()
            .tessellation_shader(true)
            .pipeline_statistics_query(true)
            .sampler_anisotropy(true);
        let base = vk::PhysicalDeviceFeatures::default().sampler_anisotropy(true);
        let enabled = DeviceFeatures::enable_usable(&supported, base);
        assert_eq!(enabled.tessellation_shader, vk::TRUE);
        assert_eq!(enabled.pipeline_statistics_query, vk::TRUE);
        assert_eq!(enabled.fill_mode_non_solid, vk::FALSE, "not offered");
        assert_eq!(enabled.sampler_anisotropy, vk::TRUE, "the host's own kept");
        assert_eq!(enabled.geometry_shader, vk::FALSE);
        assert_eq!(requirements::OPTIONAL_FEATURES.len(), 3);
    }

    #[test]
    fn dynamic_rendering_is_asked_for_only_by_that_mode() {
        let dynamic = requirements::vulkan13_features(RenderMode::DynamicRendering);
        assert_eq!(dynamic.dynamic_rendering, vk::TRUE);
        let pass = requirements::vulkan13_features(RenderMode::RenderPass {
            render_pass: vk::RenderPass::null(),
            subpass: 0,
        });
        assert_eq!(pass.dynamic_rendering, vk::FALSE);
        assert!(requirements::DEVICE_EXTENSIONS.is_empty());
    }
}
