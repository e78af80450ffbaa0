//! The Vulkan entry, instance and debug messenger.

use super::debug::{self, MessageCounts};
use super::{call, VkError, VkResult};
use ash::vk;
use std::ffi::{c_char, CStr};
use std::sync::Arc;

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How to create the instance.
#[derive(Debug, Clone, Default)]
pub struct InstanceOptions {
    /// Enable the Khronos validation layer with synchronization validation. Fails with
    /// [`VkError::NoValidationLayer`] where the layer is missing.
    pub validation: bool,
    /// Print every message the messenger receives to stderr.
    pub print_messages: bool,
    /// Instance extensions a window system needs (the viewer asks its window for them).
    pub extra_extensions: Vec<&'static CStr>,
    /// Validation features beyond synchronization validation (with `validation`), e.g.
    /// `BEST_PRACTICES` or `GPU_ASSISTED`.
    pub extra_validation: Vec<vk::ValidationFeatureEnableEXT>,
}

/// Owns the loader, the instance and the debug messenger.
pub struct Instance {
    /// The loader (None for a host's instance: vkcrystal makes no surfaces on it).
    pub(crate) entry: Option<ash::Entry>,
    pub(crate) raw: ash::Instance,
    pub(crate) debug_utils: Option<ash::ext::debug_utils::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
    counts: Arc<MessageCounts>,
    validation: bool,
    pub(crate) surface: bool,
    owned: bool,
}

impl Instance {
    /// Loads libvulkan, creates the instance (API 1.3) and, with validation, the messenger.
    pub fn new(options: InstanceOptions) -> VkResult<Arc<Self>> {
        // SAFETY: loading the system loader library; ash checks it exports vkGetInstanceProcAddr.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| VkError::Loader(e.to_string()))?;

        let layers = call("vkEnumerateInstanceLayerProperties", "", || {
            // SAFETY: a plain enumeration call on a loaded entry.
            unsafe { entry.enumerate_instance_layer_properties() }
        })?;
        let has_layer = layers
            .iter()
            .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
        if options.validation && !has_layer {
            return Err(VkError::NoValidationLayer);
        }
        let extensions = call("vkEnumerateInstanceExtensionProperties", "", || {
            // SAFETY: a plain enumeration call on a loaded entry.
            unsafe { entry.enumerate_instance_extension_properties(None) }
        })?;
        let has_ext = |name: &CStr| {
            extensions
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(name))
        };
        // The validation layer provides debug utils itself; without it, use it where offered
        // so object names reach external tools.
        let debug_utils = options.validation || has_ext(ash::ext::debug_utils::NAME);

        let mut ext_names: Vec<*const c_char> = Vec::new();
        if debug_utils {
            ext_names.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        if options.validation {
            ext_names.push(ash::ext::validation_features::NAME.as_ptr());
        }
        for ext in &options.extra_extensions {
            ext_names.push(ext.as_ptr());
        }
        let layer_names: Vec<*const c_char> = if options.validation {
            vec![VALIDATION_LAYER.as_ptr()]
        } else {
            Vec::new()
        };

        let counts = MessageCounts::new(options.print_messages);
        let app = vk::ApplicationInfo::default()
            .application_name(c"vkcrystal")
            .application_version(vk::make_api_version(0, 0, 1, 0))
            .engine_name(c"vkcrystal")
            .api_version(vk::API_VERSION_1_3);
        let mut enables = vec![vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        enables.extend(options.extra_validation.iter().copied());
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(debug::severities())
            .message_type(debug::types())
            .pfn_user_callback(Some(debug::callback))
            .user_data(Arc::as_ptr(&counts) as *mut std::ffi::c_void);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_extension_names(&ext_names)
            .enabled_layer_names(&layer_names);
        if options.validation {
            // Messages during vkCreateInstance/vkDestroyInstance reach the counter too.
            info = info.push_next(&mut features).push_next(&mut messenger_info);
        }
        let raw = call("vkCreateInstance", "vkcrystal", || {
            // SAFETY: every pointer in `info` refers to locals that outlive the call.
            unsafe { entry.create_instance(&info, None) }
        })?;

        let debug_utils = debug_utils.then(|| ash::ext::debug_utils::Instance::new(&entry, &raw));
        let mut messenger = vk::DebugUtilsMessengerEXT::null();
        if options.validation {
            if let Some(du) = &debug_utils {
                let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
                    .message_severity(debug::severities())
                    .message_type(debug::types())
                    .pfn_user_callback(Some(debug::callback))
                    .user_data(Arc::as_ptr(&counts) as *mut std::ffi::c_void);
                let created = call("vkCreateDebugUtilsMessengerEXT", "messenger", || {
                    // SAFETY: the user-data pointer stays valid: `counts` lives in `Self`,
                    // which destroys the messenger before dropping it.
                    unsafe { du.create_debug_utils_messenger(&info, None) }
                });
                messenger = match created {
                    Ok(m) => m,
                    Err(e) => {
                        // SAFETY: nothing else was created from the instance yet.
                        unsafe { raw.destroy_instance(None) };
                        return Err(e);
                    }
                };
            }
        }
        Ok(Arc::new(Self {
            entry: Some(entry),
            raw,
            debug_utils,
            messenger,
            counts,
            validation: options.validation,
            surface: options.extra_extensions.contains(&ash::khr::surface::NAME),
            owned: true,
        }))
    }

    /// Refers to an instance a host created and will destroy itself: no messenger (the host
    /// has its own, so the counts stay zero), no loader, no surfaces.
    ///
    /// # Safety
    /// `raw` must be a live instance of API version 1.3 or later that outlives the returned
    /// value and everything created through it.
    pub(crate) unsafe fn of_host(raw: ash::Instance) -> Arc<Self> {
        Arc::new(Self {
            entry: None,
            raw,
            debug_utils: None,
            messenger: vk::DebugUtilsMessengerEXT::null(),
            counts: MessageCounts::new(false),
            validation: false,
            surface: false,
            owned: false,
        })
    }

    /// The validation message counts (all zero without validation).
    pub fn messages(&self) -> Arc<MessageCounts> {
        self.counts.clone()
    }

    /// Whether the validation layer is on.
    pub fn validation(&self) -> bool {
        self.validation
    }

    /// The ash entry (for hosts that create surfaces); None for a host's instance.
    pub fn entry(&self) -> Option<&ash::Entry> {
        self.entry.as_ref()
    }

    /// The ash instance (for hosts that create surfaces).
    pub fn raw(&self) -> &ash::Instance {
        &self.raw
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.owned {
            return;
        }
        if let Some(du) = &self.debug_utils {
            if self.messenger != vk::DebugUtilsMessengerEXT::null() {
                // SAFETY: the messenger was created from this instance and is destroyed once.
                unsafe { du.destroy_debug_utils_messenger(self.messenger, None) };
            }
        }
        // SAFETY: every child object holds an Arc<Instance> (through Device), so none is alive.
        unsafe { self.raw.destroy_instance(None) };
    }
}
