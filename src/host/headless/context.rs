//! [`Context`]: the instance and the device every host of vkcrystal's own starts from.

use crate::error::Error;
use crate::vk::{Device, Instance, InstanceOptions, MessageCounts};
use std::sync::Arc;

/// An instance and a device: what every host starts from.
pub struct Context {
    /// The device (holds the instance).
    pub device: Arc<Device>,
    messages: Arc<MessageCounts>,
}

impl Context {
    /// Creates the instance (with validation if asked) and picks a device.
    pub fn new(validation: bool) -> Result<Self, Error> {
        Self::with_pipeline_cache(validation, None)
    }

    /// As [`Context::new`], with a pipeline cache kept in `cache_file` (see
    /// [`crate::vk::default_cache_path`]); save it with `device.save_pipeline_cache()`.
    pub fn with_pipeline_cache(
        validation: bool,
        cache_file: Option<std::path::PathBuf>,
    ) -> Result<Self, Error> {
        Ok(Self::timed(validation, cache_file)?.0)
    }

    /// As [`Context::with_pipeline_cache`], also returning how long the instance and the device
    /// took to create.
    pub fn timed(
        validation: bool,
        cache_file: Option<std::path::PathBuf>,
    ) -> Result<(Self, [std::time::Duration; 2]), Error> {
        Self::with_options(
            InstanceOptions {
                validation,
                print_messages: validation,
                extra_extensions: Vec::new(),
                extra_validation: Vec::new(),
            },
            cache_file,
        )
    }

    /// As [`Context::timed`] with any instance options (e.g. best-practices or GPU-assisted
    /// validation).
    pub fn with_options(
        options: InstanceOptions,
        cache_file: Option<std::path::PathBuf>,
    ) -> Result<(Self, [std::time::Duration; 2]), Error> {
        let start = std::time::Instant::now();
        let instance = Instance::new(options)?;
        let instance_time = start.elapsed();
        let messages = instance.messages();
        let device = Device::with_pipeline_cache(instance, cache_file)?;
        Ok((
            Self { device, messages },
            [instance_time, start.elapsed() - instance_time],
        ))
    }

    /// Validation message counts. They stay readable after the context is dropped, which is
    /// when leaks are reported.
    pub fn messages(&self) -> Arc<MessageCounts> {
        self.messages.clone()
    }
}
