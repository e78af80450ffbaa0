//! Window presentation: the surface, the swapchain and semaphores.

use super::device::Device;
use super::instance::Instance;
use super::{call, Semaphore, VkError, VkResult};
use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle, RawDisplayHandle};
use std::ffi::CStr;
use std::sync::Arc;

/// The instance extensions a window on `display` needs.
pub fn window_extensions(display: RawDisplayHandle) -> VkResult<Vec<&'static CStr>> {
    let names =
        ash_window::enumerate_required_extensions(display).map_err(|result| VkError::Call {
            what: "ash_window::enumerate_required_extensions",
            object: String::new(),
            result,
            injected: None,
        })?;
    // SAFETY: ash-window returns pointers to static NUL-terminated extension names.
    Ok(names
        .iter()
        .map(|&p| unsafe { CStr::from_ptr(p) })
        .collect())
}

/// A window the surface keeps alive.
pub trait SurfaceWindow: HasWindowHandle + HasDisplayHandle + Send + Sync {}
impl<T: HasWindowHandle + HasDisplayHandle + Send + Sync> SurfaceWindow for T {}

/// A window surface. It holds the window, so the window outlives it.
pub struct Surface {
    instance: Arc<Instance>,
    loader: ash::khr::surface::Instance,
    raw: vk::SurfaceKHR,
    _window: Arc<dyn SurfaceWindow>,
}

impl Surface {
    /// Creates a surface for `window`; the instance must have [`window_extensions`].
    pub fn new(instance: &Arc<Instance>, window: Arc<dyn SurfaceWindow>) -> VkResult<Self> {
        let Some(entry) = instance.entry.as_ref() else {
            return Err(VkError::NoDevice(
                "a host's instance: vkcrystal makes no surfaces on it".into(),
            ));
        };
        let display = window
            .display_handle()
            .map_err(|e| VkError::NoDevice(format!("no display handle: {e}")))?
            .as_raw();
        let handle = window
            .window_handle()
            .map_err(|e| VkError::NoDevice(format!("no window handle: {e}")))?
            .as_raw();
        let raw = call("vkCreate*SurfaceKHR", "window surface", || {
            // SAFETY: the handles belong to `window`, which the surface keeps alive; the
            // instance was created with the surface extensions for this display.
            unsafe { ash_window::create_surface(entry, &instance.raw, display, handle, None) }
        })?;
        Ok(Self {
            instance: instance.clone(),
            loader: ash::khr::surface::Instance::new(entry, &instance.raw),
            raw,
            _window: window,
        })
    }

    /// Whether the device's graphics queue can present to this surface.
    pub fn supported_by(&self, device: &Device) -> VkResult<bool> {
        call(
            "vkGetPhysicalDeviceSurfaceSupportKHR",
            "window surface",
            || {
                // SAFETY: the physical device and the surface belong to the same instance.
                unsafe {
                    self.loader.get_physical_device_surface_support(
                        device.physical,
                        device.queue_family,
                        self.raw,
                    )
                }
            },
        )
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: swapchains hold an Arc<Surface>, so none is alive.
        unsafe { self.loader.destroy_surface(self.raw, None) };
        let _ = &self.instance;
    }
}

/// What acquiring an image gave.
pub enum Acquired {
    /// An image index; `suboptimal` asks for a recreation after presenting.
    Image {
        /// Index into [`Swapchain::images`].
        index: u32,
        /// The swapchain no longer matches the surface exactly.
        suboptimal: bool,
    },
    /// The swapchain must be recreated before drawing.
    OutOfDate,
}

/// A swapchain with its images, views and one render-finished semaphore per image.
pub struct Swapchain {
    device: Arc<Device>,
    surface: Arc<Surface>,
    loader: ash::khr::swapchain::Device,
    raw: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    views: Vec<vk::ImageView>,
    render_finished: Vec<Semaphore>,
    format: vk::Format,
    extent: vk::Extent2D,
    present_mode: vk::PresentModeKHR,
    usage: vk::ImageUsageFlags,
}

impl Swapchain {
    /// Creates (or recreates, passing the old one) a swapchain of about `extent`.
    /// `present_mode` falls back to FIFO, with a log line, when unsupported.
    pub fn new(
        device: &Arc<Device>,
        surface: &Arc<Surface>,
        extent: vk::Extent2D,
        present_mode: vk::PresentModeKHR,
        old: Option<&Swapchain>,
    ) -> VkResult<Self> {
        let physical = device.physical;
        let (loader, raw) = (&surface.loader, surface.raw);
        let caps = call(
            "vkGetPhysicalDeviceSurfaceCapabilitiesKHR",
            "window surface",
            || {
                // SAFETY: a query on a surface and physical device of one instance.
                unsafe { loader.get_physical_device_surface_capabilities(physical, raw) }
            },
        )?;
        let formats = call(
            "vkGetPhysicalDeviceSurfaceFormatsKHR",
            "window surface",
            || {
                // SAFETY: as above.
                unsafe { loader.get_physical_device_surface_formats(physical, raw) }
            },
        )?;
        let modes = call(
            "vkGetPhysicalDeviceSurfacePresentModesKHR",
            "window surface",
            || {
                // SAFETY: as above.
                unsafe { loader.get_physical_device_surface_present_modes(physical, raw) }
            },
        )?;
        let preferred = [vk::Format::B8G8R8A8_SRGB, vk::Format::R8G8B8A8_SRGB];
        let chosen = preferred
            .iter()
            .find_map(|f| {
                formats
                    .iter()
                    .find(|s| s.format == *f && s.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
            })
            .copied()
            .ok_or_else(|| VkError::NoDevice("the surface offers no sRGB format".into()))?;
        let mode = if modes.contains(&present_mode) {
            present_mode
        } else {
            log::warn!("present mode {present_mode:?} is not supported here; using FIFO");
            vk::PresentModeKHR::FIFO
        };
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: extent
                    .width
                    .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: extent
                    .height
                    .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        // Copies out (screenshots) and blits in (the viewer's scaled previews) where offered.
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT
            | (caps.supported_usage_flags
                & (vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST));
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(count)
            .image_format(chosen.format)
            .image_color_space(chosen.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(mode)
            .clipped(true)
            .old_swapchain(old.map(|o| o.raw).unwrap_or_default());
        let loader = ash::khr::swapchain::Device::new(&device.instance.raw, &device.raw);
        let raw = call("vkCreateSwapchainKHR", "swapchain", || {
            // SAFETY: the surface supports these parameters (queried above); the old
            // swapchain, if any, is retired by this call and destroyed by its owner afterwards.
            unsafe { loader.create_swapchain(&info, None) }
        })?;
        device.name(raw, "swapchain");
        let mut swapchain = Self {
            device: device.clone(),
            surface: surface.clone(),
            loader,
            raw,
            images: Vec::new(),
            views: Vec::new(),
            render_finished: Vec::new(),
            format: chosen.format,
            extent,
            present_mode: mode,
            usage,
        };
        swapchain.images = call("vkGetSwapchainImagesKHR", "swapchain", || {
            // SAFETY: `raw` is a live swapchain.
            unsafe { swapchain.loader.get_swapchain_images(raw) }
        })?;
        for (i, &image) in swapchain.images.clone().iter().enumerate() {
            device.name(image, &format!("swapchain image {i}"));
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(chosen.format)
                .subresource_range(super::memory::Image::range(vk::ImageAspectFlags::COLOR));
            let name = format!("swapchain image {i} view");
            let view = call("vkCreateImageView", &name, || {
                // SAFETY: the image belongs to this swapchain; the view matches its format.
                unsafe { device.raw.create_image_view(&view_info, None) }
            })?;
            device.name(view, &name);
            swapchain.views.push(view);
            swapchain
                .render_finished
                .push(Semaphore::new(device, &format!("render finished {i}"))?);
        }
        Ok(swapchain)
    }

    /// Acquires the next image, signalling `signal` when it is ready.
    pub fn acquire(&self, signal: &Semaphore) -> VkResult<Acquired> {
        let timeout = self.device.wait_timeout();
        let ns = timeout.as_nanos().min(u64::MAX as u128) as u64;
        let acquired = call("vkAcquireNextImageKHR", "swapchain", || {
            // SAFETY: the semaphore is unsignalled with no pending wait (the frame's fence was
            // waited on before reuse).
            unsafe {
                self.loader
                    .acquire_next_image(self.raw, ns, signal.raw(), vk::Fence::null())
            }
        });
        match acquired {
            Ok((index, suboptimal)) => Ok(Acquired::Image { index, suboptimal }),
            Err(VkError::Call {
                result: vk::Result::ERROR_OUT_OF_DATE_KHR,
                ..
            }) => Ok(Acquired::OutOfDate),
            Err(VkError::Call {
                result: vk::Result::TIMEOUT | vk::Result::NOT_READY,
                ..
            }) => {
                self.device.mark_hung(None);
                Err(VkError::Timeout {
                    what: "vkAcquireNextImageKHR",
                    label: "the next swapchain image".into(),
                    seconds: timeout.as_secs_f64(),
                })
            }
            Err(e) => Err(e),
        }
    }

    /// Presents image `index` once its render-finished semaphore is signalled. Returns true
    /// when the swapchain should be recreated (suboptimal or out of date).
    pub fn present(&self, index: u32) -> VkResult<bool> {
        let waits = [self.render_finished[index as usize].raw()];
        let swapchains = [self.raw];
        let indices = [index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        let _queue = self.device.lock_queue();
        let presented = call("vkQueuePresentKHR", "swapchain", || {
            // SAFETY: the image was acquired and its rendering submitted signalling `waits`;
            // the queue lock is held.
            unsafe { self.loader.queue_present(self.device.queue, &info) }
        });
        match presented {
            Ok(suboptimal) => Ok(suboptimal),
            Err(VkError::Call {
                result: vk::Result::ERROR_OUT_OF_DATE_KHR,
                ..
            }) => Ok(true),
            Err(e) => Err(e),
        }
    }

    /// The images.
    pub fn images(&self) -> &[vk::Image] {
        &self.images
    }

    /// The image views.
    pub fn views(&self) -> &[vk::ImageView] {
        &self.views
    }

    /// The semaphore rendering into image `index` signals (one per image).
    pub fn render_finished(&self, index: u32) -> &Semaphore {
        &self.render_finished[index as usize]
    }

    /// The colour format.
    pub fn format(&self) -> vk::Format {
        self.format
    }

    /// The size.
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// The present mode in use.
    pub fn present_mode(&self) -> vk::PresentModeKHR {
        self.present_mode
    }

    /// Whether the images can be blitted into (scaled, with a linear filter) from an image of
    /// their own format: the viewer's previews.
    pub fn can_blit_into(&self) -> bool {
        let features = vk::FormatFeatureFlags::BLIT_SRC
            | vk::FormatFeatureFlags::BLIT_DST
            | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR
            | vk::FormatFeatureFlags::COLOR_ATTACHMENT;
        self.usage.contains(vk::ImageUsageFlags::TRANSFER_DST)
            && self.device.format_has(self.format, features)
    }

    /// Whether the images can be copied from (screenshots).
    pub fn can_copy(&self) -> bool {
        // SAFETY: a query on the swapchain's own surface.
        unsafe {
            self.surface
                .loader
                .get_physical_device_surface_capabilities(self.device.physical, self.surface.raw)
        }
        .map(|c| {
            c.supported_usage_flags
                .contains(vk::ImageUsageFlags::TRANSFER_SRC)
        })
        .unwrap_or(false)
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: the owner waits for the device before dropping a swapchain in use.
        unsafe {
            for &view in &self.views {
                self.device.raw.destroy_image_view(view, None);
            }
            self.loader.destroy_swapchain(self.raw, None);
        }
    }
}
