//! vkcrystal for C and C++: `libvkcrystal_capi.a` / `libvkcrystal_capi.so` and the header
//! `include/vkcrystal.h`, generated from this file by cbindgen (`capi/cbindgen.toml`; the test
//! `header` fails when the committed header is stale, and `VKCRYSTAL_BLESS=1` rewrites it).
//!
//! # The rules every function keeps
//!
//! - Every call returns a [`VkcResult`]; [`vkc_last_error`] gives the message of the calling
//!   thread's last failure, the same text the `vkcrystal` command prints.
//! - A null or invalid argument is [`VkcResult::VKC_ERROR_INVALID_ARGUMENT`], never a crash;
//!   every value is checked before any Vulkan call, and an `out` parameter is NULL after any
//!   failure. [`VkcResult`] says which failure is which; [`vkc_result_string`] names a code.
//! - No panic crosses the boundary: one is caught and returned as
//!   [`VkcResult::VKC_ERROR_INTERNAL`] with its message.
//! - Nothing the caller gave is destroyed, freed or waited on.
//!
//! # An ABI that can grow
//!
//! Option structs begin with `struct_size`, which the caller sets to `sizeof` the struct it
//! was compiled with (the `*_default` functions do). The library takes the size of its own
//! struct and of every earlier header version's (the fields that version had; the defaults
//! for fields added since), so a field added at the end in a later release leaves old callers
//! working; a larger size (a later header's) is taken when every byte past the library's
//! fields is zero, and refused when one is set (a field it cannot honour); any other size is
//! refused (header 0.2 added `geometry` and `view_mode` to `VkcFrame` and `allocator` to
//! `VkcRendererCreateInfo`: a 0.1 caller's structs still work, with those fields' defaults). Within 0.x, a minor version
//! may add functions, result codes and fields at the end of option structs; it never changes
//! or removes what is there (the shared library's SONAME is `libvkcrystal_capi.so.0`).
//! [`vkc_version`] gives the library's version, `VKC_VERSION` the header's.
//!
//! This crate's `unsafe` is the boundary itself (raw pointers from C); each block says what it
//! relies on. Everything behind it is the Rust crate's safe API.

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
mod embed;
mod logging;
pub use embed::*;
pub use logging::*;

use vkcrystal::core::params::CrystalParams;
use vkcrystal::host::headless::HeadlessOptions;

/// The header's major version.
pub const VKC_VERSION_MAJOR: u32 = 0;
/// The header's minor version.
pub const VKC_VERSION_MINOR: u32 = 2;
/// The header's patch version.
pub const VKC_VERSION_PATCH: u32 = 0;
/// The header's version as `vkc_version` encodes it: major << 22 | minor << 12 | patch.
pub const VKC_VERSION: u32 =
    (VKC_VERSION_MAJOR << 22) | (VKC_VERSION_MINOR << 12) | VKC_VERSION_PATCH;

/// What a call did. Zero is success; every failure also sets `vkc_last_error`, and leaves an
/// `out` parameter NULL. One rule sorts the failures:
/// - VKC_ERROR_INVALID_ARGUMENT: the call itself is malformed, whatever the device and the
///   crystal (a NULL, a struct_size, an enum or VkBool32 out of its range, a format of the
///   wrong kind for its field, a buffer too small);
/// - VKC_ERROR_BAD_INPUT: a property, preset or option value vkcrystal refuses on any device
///   (out of its range, malformed TOML, an environment file that cannot be read);
/// - VKC_ERROR_UNSUPPORTED: a valid request this device cannot do (a format without the
///   features needed, a sample count its framebuffers do not take, a Vulkan version);
/// - VKC_ERROR_VULKAN, VKC_ERROR_DEVICE_LOST, VKC_ERROR_IO: what failed at run time;
/// - VKC_ERROR_INTERNAL: a bug in vkcrystal.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
pub enum VkcResult {
    /// It worked.
    VKC_SUCCESS = 0,
    /// The call is malformed (a NULL, a string that is not UTF-8, a buffer too small, a
    /// struct_size no header version has, an enum or VkBool32 out of its range, a format of
    /// the wrong kind): nothing was done.
    VKC_ERROR_INVALID_ARGUMENT = 1,
    /// A property, preset or option is invalid (the command line's exit code 2); the message
    /// names it.
    VKC_ERROR_BAD_INPUT = 2,
    /// Valid, but this device cannot do it (formats, sample counts, Vulkan version).
    VKC_ERROR_UNSUPPORTED = 3,
    /// A Vulkan call failed (the message names the call and the object, and gives advice
    /// where there is some).
    VKC_ERROR_VULKAN = 4,
    /// The device was lost.
    VKC_ERROR_DEVICE_LOST = 5,
    /// A file could not be read or written.
    VKC_ERROR_IO = 6,
    /// A bug in vkcrystal (a caught panic, leaked GPU memory): please report the message.
    VKC_ERROR_INTERNAL = 7,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    // A message with a NUL inside (from a path, say) is cut there rather than lost.
    let message = message.split('\0').next().unwrap_or_default();
    let text = CString::new(message).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = text);
}

/// A failure on its way to C: the code and the message.
struct Failure(VkcResult, String);

impl From<vkcrystal::Error> for Failure {
    fn from(e: vkcrystal::Error) -> Self {
        use vkcrystal::Error as E;
        let code = match &e {
            E::Param(_) | E::Input(_) => VkcResult::VKC_ERROR_BAD_INPUT,
            E::Unsupported(_) => VkcResult::VKC_ERROR_UNSUPPORTED,
            E::Usage(_) => VkcResult::VKC_ERROR_INVALID_ARGUMENT,
            E::Vulkan(v) if v.is_device_lost() => VkcResult::VKC_ERROR_DEVICE_LOST,
            E::Vulkan(_) => VkcResult::VKC_ERROR_VULKAN,
            E::Io { .. } | E::Encode { .. } => VkcResult::VKC_ERROR_IO,
            _ => VkcResult::VKC_ERROR_INTERNAL,
        };
        let message = match e.advice() {
            Some(advice) => format!("{e} ({advice})"),
            None => e.to_string(),
        };
        Failure(code, message)
    }
}

impl From<vkcrystal::ParamError> for Failure {
    fn from(e: vkcrystal::ParamError) -> Self {
        Failure(VkcResult::VKC_ERROR_BAD_INPUT, e.to_string())
    }
}

fn invalid(what: impl Into<String>) -> Failure {
    Failure(VkcResult::VKC_ERROR_INVALID_ARGUMENT, what.into())
}

/// Runs `f` with panics caught; sets the thread's last error on failure.
fn guard(f: impl FnOnce() -> Result<(), Failure>) -> VkcResult {
    let outcome = catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".into());
        Err(Failure(
            VkcResult::VKC_ERROR_INTERNAL,
            format!("internal error (a bug in vkcrystal; please report it): {what}"),
        ))
    });
    match outcome {
        Ok(()) => VkcResult::VKC_SUCCESS,
        Err(Failure(code, message)) => {
            set_last_error(&message);
            code
        }
    }
}

/// A C string argument as UTF-8, or the failure naming `name`.
///
/// # Safety
/// `s` is null or points to a NUL-terminated string that lives for `'a`.
unsafe fn text<'a>(s: *const c_char, name: &str) -> Result<&'a str, Failure> {
    if s.is_null() {
        return Err(invalid(format!("{name} is NULL")));
    }
    // SAFETY: not null, and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(s) }
        .to_str()
        .map_err(|_| invalid(format!("{name} is not UTF-8")))
}

/// The library's version: major << 22 | minor << 12 | patch (compare with `VKC_VERSION`).
#[no_mangle]
pub extern "C" fn vkc_version() -> u32 {
    VKC_VERSION
}

/// The name of a result code ("VKC_ERROR_BAD_INPUT"), for logs; "VKC_RESULT_UNKNOWN" for a
/// value no version of the header defines. Never NULL; the string is static.
#[no_mangle]
pub extern "C" fn vkc_result_string(result: i32) -> *const c_char {
    let name: &'static CStr = match result {
        0 => c"VKC_SUCCESS",
        1 => c"VKC_ERROR_INVALID_ARGUMENT",
        2 => c"VKC_ERROR_BAD_INPUT",
        3 => c"VKC_ERROR_UNSUPPORTED",
        4 => c"VKC_ERROR_VULKAN",
        5 => c"VKC_ERROR_DEVICE_LOST",
        6 => c"VKC_ERROR_IO",
        7 => c"VKC_ERROR_INTERNAL",
        _ => c"VKC_RESULT_UNKNOWN",
    };
    name.as_ptr()
}

/// The message of the calling thread's last failed call ("" if none failed yet): valid until
/// the thread's next vkcrystal call. Never NULL.
#[no_mangle]
pub extern "C" fn vkc_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// A crystal's properties (every property of `vkcrystal --set`), opaque.
pub struct VkcProperties {
    params: CrystalParams,
}

fn make_properties(params: CrystalParams, out: *mut *mut VkcProperties) {
    let boxed = Box::into_raw(Box::new(VkcProperties { params }));
    // SAFETY: the callers checked `out` is not null; the caller's contract makes it writable.
    unsafe { *out = boxed };
}

/// New properties from a built-in preset's name ("seed", "diamond", ...) or a preset file's
/// path; NULL for `seed`'s. Free them with `vkc_properties_destroy`.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (out is NULL, preset not UTF-8),
/// VKC_ERROR_BAD_INPUT (no such preset, a preset file that cannot be read or is
/// malformed).
///
/// # Safety
/// `preset` is NULL or a NUL-terminated string; `out` points to writable storage for a
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn vkc_properties_create(
    preset: *const c_char,
    out: *mut *mut VkcProperties,
) -> VkcResult {
    guard(|| {
        if out.is_null() {
            return Err(invalid("vkc_properties_create: out is NULL"));
        }
        // SAFETY: checked not null; writable by the contract. NULL unless the call succeeds.
        unsafe { *out = std::ptr::null_mut() };
        let params = if preset.is_null() {
            CrystalParams::default()
        } else {
            // SAFETY: not null; NUL-terminated by the contract above.
            let name = unsafe { text(preset, "vkc_properties_create: preset") }?;
            vkcrystal::core::presets::resolve(name)?.params
        };
        make_properties(params, out);
        Ok(())
    })
}

/// New properties from a preset's TOML text (what a preset file holds), applied over
/// `seed`'s values; errors name `origin` (for example the file it came from; NULL: "TOML").
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, not UTF-8),
/// VKC_ERROR_BAD_INPUT (malformed TOML, a value out of its range).
///
/// # Safety
/// `toml` and `origin` (if not NULL) are NUL-terminated strings; `out` points to writable
/// storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn vkc_properties_from_toml(
    toml: *const c_char,
    origin: *const c_char,
    out: *mut *mut VkcProperties,
) -> VkcResult {
    guard(|| {
        if out.is_null() {
            return Err(invalid("vkc_properties_from_toml: out is NULL"));
        }
        // SAFETY: checked not null; writable by the contract. NULL unless the call succeeds.
        unsafe { *out = std::ptr::null_mut() };
        // SAFETY: the contract above.
        let toml = unsafe { text(toml, "vkc_properties_from_toml: toml") }?;
        let origin = if origin.is_null() {
            "TOML"
        } else {
            // SAFETY: not null; the contract above.
            unsafe { text(origin, "vkc_properties_from_toml: origin") }?
        };
        let preset =
            vkcrystal::core::presets::parse_preset(toml, origin, &CrystalParams::default())?;
        make_properties(preset.params, out);
        Ok(())
    })
}

/// Sets one property by key and value, with the rules and messages of `vkcrystal --set
/// KEY=VALUE` (for example "displacement", "0.3"; "base_color", "#ff8040"). On failure the
/// properties are unchanged.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, not UTF-8),
/// VKC_ERROR_BAD_INPUT (an unknown key, a value it does not take).
///
/// # Safety
/// `properties` is NULL or from `vkc_properties_create` / `vkc_properties_from_toml` and
/// not destroyed; `key` and `value` are NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn vkc_properties_set(
    properties: *mut VkcProperties,
    key: *const c_char,
    value: *const c_char,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or a live VkcProperties, not aliased during the call (contract above).
        let properties = unsafe { properties.as_mut() }
            .ok_or_else(|| invalid("vkc_properties_set: properties is NULL"))?;
        // SAFETY: the contract above.
        let key = unsafe { text(key, "vkc_properties_set: key") }?;
        // SAFETY: the contract above.
        let value = unsafe { text(value, "vkc_properties_set: value") }?;
        let mut params = properties.params.clone();
        params
            .apply(
                key,
                &vkcrystal::core::properties::Value::Text(value.to_string()),
            )
            .map_err(|e| e.at(&format!("vkc_properties_set({key}, {value})")))?;
        properties.params = params;
        Ok(())
    })
}

/// Writes one property's value as `--set` takes it, NUL-terminated, into `buffer` of
/// `capacity` bytes; `length` (if not NULL) gets the text's length without the NUL, also when
/// the buffer is too small (VKC_ERROR_INVALID_ARGUMENT; call again with length + 1 bytes).
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, the buffer too small:
/// *length says what it needs), VKC_ERROR_BAD_INPUT (an unknown key).
///
/// # Safety
/// `properties` is NULL or live (see `vkc_properties_set`); `key` is a NUL-terminated
/// string; `buffer` is NULL or holds `capacity` writable bytes; `length` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn vkc_properties_get(
    properties: *const VkcProperties,
    key: *const c_char,
    buffer: *mut c_char,
    capacity: usize,
    length: *mut usize,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or a live VkcProperties (contract above).
        let properties = unsafe { properties.as_ref() }
            .ok_or_else(|| invalid("vkc_properties_get: properties is NULL"))?;
        // SAFETY: the contract above.
        let key = unsafe { text(key, "vkc_properties_get: key") }?;
        let value = properties.params.get(key).ok_or_else(|| {
            Failure(
                VkcResult::VKC_ERROR_BAD_INPUT,
                vkcrystal::core::properties::unknown_key_message(key),
            )
        })?;
        if !length.is_null() {
            // SAFETY: not null and writable (contract above).
            unsafe { *length = value.len() };
        }
        if buffer.is_null() || capacity < value.len() + 1 {
            return Err(invalid(format!(
                "vkc_properties_get: {key} needs {} bytes, the buffer holds {capacity}",
                value.len() + 1
            )));
        }
        // SAFETY: `buffer` holds at least value.len() + 1 writable bytes (checked above).
        unsafe {
            std::ptr::copy_nonoverlapping(value.as_ptr(), buffer.cast::<u8>(), value.len());
            *buffer.add(value.len()) = 0;
        }
        Ok(())
    })
}

/// Frees properties (NULL is allowed and does nothing).
///
/// # Safety
/// `properties` is NULL or from `vkc_properties_create` / `vkc_properties_from_toml`, not
/// yet destroyed.
#[no_mangle]
pub unsafe extern "C" fn vkc_properties_destroy(properties: *mut VkcProperties) {
    if !properties.is_null() {
        // SAFETY: made by Box::into_raw in make_properties and not freed yet (contract).
        let properties = unsafe { Box::from_raw(properties) };
        // Nothing to report from a destroy call; a panic still never crosses into C.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(properties)));
    }
}

/// How `vkc_render_rgba8` renders. Fill with `vkc_headless_options_default`, then change
/// what you need.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkcHeadlessOptions {
    /// sizeof(VkcHeadlessOptions) as the caller was compiled.
    pub struct_size: u32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel: 1 or 4 (default 4).
    pub samples: u32,
    /// Each side rendered this many times larger and box-filtered down: 1 to 4 (default 1).
    pub supersample: u32,
    /// Non-zero: a transparent background (straight alpha) instead of the sky.
    pub transparent_background: u32,
    /// Non-zero: the Khronos validation layers on; any message fails the call.
    pub validation: u32,
}

impl Default for VkcHeadlessOptions {
    fn default() -> Self {
        let render = HeadlessOptions::default();
        VkcHeadlessOptions {
            struct_size: std::mem::size_of::<VkcHeadlessOptions>() as u32,
            width: render.width,
            height: render.height,
            samples: render.samples,
            supersample: render.supersample,
            transparent_background: 0,
            validation: 0,
        }
    }
}

/// Fills `options` with the defaults (1024 x 1024, 4 samples, no supersampling, the sky
/// behind, no validation) and its struct_size.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (options is NULL).
///
/// # Safety
/// `options` is NULL or points to a writable VkcHeadlessOptions.
#[no_mangle]
pub unsafe extern "C" fn vkc_headless_options_default(
    options: *mut VkcHeadlessOptions,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or writable (contract above).
        let options = unsafe { options.as_mut() }
            .ok_or_else(|| invalid("vkc_headless_options_default: options is NULL"))?;
        *options = VkcHeadlessOptions::default();
        Ok(())
    })
}

/// An option struct of the header: its name, the function that fills its defaults, and the
/// sizes of every header version that defined it (0.1 is the first: one size so far).
pub(crate) trait OptionStruct: Copy + Default {
    /// The C name.
    const NAME: &'static str;
    /// The `*_default` function that fills it.
    const DEFAULTS: &'static str;
    /// `sizeof` the struct in each header version, oldest first (the last is this library's).
    const SIZES: &'static [usize];
}

impl OptionStruct for VkcHeadlessOptions {
    const NAME: &'static str = "VkcHeadlessOptions";
    const DEFAULTS: &'static str = "vkc_headless_options_default";
    const SIZES: &'static [usize] = &[std::mem::size_of::<VkcHeadlessOptions>()];
}

/// Reads a caller's option struct, `param` of `function`, by its `struct_size`:
/// - the size of this library's struct, or of an earlier header version's (the fields that
///   version had; the defaults for those added since): read;
/// - larger (a later header's struct): read, if every byte past this library's fields is zero
///   (the later fields left unset); otherwise refused, as fields this library cannot honour;
/// - any other size: refused (VKC_ERROR_INVALID_ARGUMENT, naming the field and both sizes).
///
/// # Safety
/// `options` is NULL or points to at least `struct_size` readable bytes (its first field).
pub(crate) unsafe fn read_options<T: OptionStruct>(
    options: *const T,
    function: &str,
    param: &str,
) -> Result<T, Failure> {
    if options.is_null() {
        return Err(invalid(format!("{function}: {param} is NULL")));
    }
    // SAFETY: every option struct begins with a u32 struct_size (contract above).
    let size = unsafe { options.cast::<u32>().read_unaligned() } as usize;
    let ours = std::mem::size_of::<T>();
    let known = T::SIZES.contains(&size);
    if !known && size < ours {
        return Err(invalid(format!(
            "{function}: {param}->struct_size is {size}, but sizeof({}) is {ours} (header \
             {VKC_VERSION_MAJOR}.{VKC_VERSION_MINOR}; earlier headers: {:?}): fill it with {}",
            T::NAME,
            &T::SIZES[..T::SIZES.len() - 1],
            T::DEFAULTS
        )));
    }
    if size > ours {
        // SAFETY: the caller's struct holds `size` readable bytes (contract above).
        let later =
            unsafe { std::slice::from_raw_parts(options.cast::<u8>().add(ours), size - ours) };
        if let Some(at) = later.iter().position(|&b| b != 0) {
            return Err(invalid(format!(
                "{function}: {param}->struct_size is {size}, larger than this library's \
                 sizeof({}) ({ours}), and byte {} past it is set: a later header's field \
                 that this library ({}.{}.{}) cannot honour",
                T::NAME,
                at,
                VKC_VERSION_MAJOR,
                VKC_VERSION_MINOR,
                VKC_VERSION_PATCH
            )));
        }
    }
    let mut out = T::default();
    let n = size.min(ours);
    // SAFETY: the caller's struct holds `size` >= n readable bytes, `out` holds size_of::<T>()
    // >= n; both are plain C data (no invariants beyond their bytes).
    unsafe {
        std::ptr::copy_nonoverlapping(options.cast::<u8>(), (&mut out as *mut T).cast::<u8>(), n)
    };
    Ok(out)
}

/// One headless render with a context of its own; with validation, any message (or leaked
/// object) fails it after teardown, as GPU memory left at teardown always does.
fn render_checked(
    params: &CrystalParams,
    options: &HeadlessOptions,
    validation: bool,
) -> Result<Vec<u8>, Failure> {
    use vkcrystal::host::headless::{Context, HeadlessRenderer};
    let ctx = Context::new(validation)?;
    // What this device cannot draw, in the header's words (before the Rust checks, which
    // speak of its own types): the image size and the tessellation level.
    let info = ctx.device.info();
    let unsupported = |what: String| {
        Err(Failure(
            VkcResult::VKC_ERROR_UNSUPPORTED,
            format!("vkc_render_rgba8: {} {what}", info.name),
        ))
    };
    let side = info.max_image_dimension_2d;
    if options.width > side || options.height > side {
        return unsupported(format!(
            "renders images up to {side}x{side} (maxImageDimension2D); options->width and \
             ->height ask {}x{}",
            options.width, options.height
        ));
    }
    let level = vkcrystal::core::renderer::best_max_level(info);
    if params.tessellation > level {
        return unsupported(format!(
            "draws tessellation up to {level} (maxTessellationGenerationLevel); the properties \
             ask {}",
            params.tessellation
        ));
    }
    let messages = ctx.messages();
    let memory = ctx.device.gpu_memory();
    let image = HeadlessRenderer::new(&ctx.device, options)
        .and_then(|mut r| r.render(params, options))
        .map(|image| image.into_raw());
    drop(ctx);
    let image = image?;
    let report = memory.report();
    if !report.left_at_teardown.is_empty() {
        return Err(vkcrystal::Error::Leak(report.to_string()).into());
    }
    if validation && messages.total() > 0 {
        return Err(Failure(
            VkcResult::VKC_ERROR_INTERNAL,
            format!(
                "validation: {} errors, {} warnings, {} leaks (printed on stderr): a bug in \
                 vkcrystal or in the driver; please report it",
                messages.errors(),
                messages.warnings(),
                messages.leaks()
            ),
        ));
    }
    Ok(image)
}

/// Renders the crystal of `properties` offscreen with a device of its own (made and
/// destroyed within the call) into `pixels`: width x height RGBA8 in sRGB, rows top to
/// bottom, `pixels_size` >= width * height * 4 bytes. The image is the one `vkcrystal
/// render` writes for the same properties and options.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, options->struct_size,
/// the buffer too small), VKC_ERROR_BAD_INPUT (a property or option value),
/// VKC_ERROR_UNSUPPORTED, VKC_ERROR_VULKAN, VKC_ERROR_DEVICE_LOST, VKC_ERROR_IO (an environment
/// file), VKC_ERROR_INTERNAL (validation messages with options->validation, leaked
/// memory).
///
/// # Safety
/// `properties` is NULL or live (see `vkc_properties_set`); `options` is NULL or points to
/// a VkcHeadlessOptions of at least `options->struct_size` bytes; `pixels` is NULL or holds
/// `pixels_size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn vkc_render_rgba8(
    properties: *const VkcProperties,
    options: *const VkcHeadlessOptions,
    pixels: *mut u8,
    pixels_size: usize,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or live (contract above).
        let properties = unsafe { properties.as_ref() }
            .ok_or_else(|| invalid("vkc_render_rgba8: properties is NULL"))?;
        // SAFETY: the contract above.
        let options = unsafe { read_options(options, "vkc_render_rgba8", "options") }?;
        if !matches!(options.samples, 1 | 4) {
            return Err(Failure(
                VkcResult::VKC_ERROR_BAD_INPUT,
                format!(
                    "vkc_render_rgba8: options->samples is {}: 1 or 4",
                    options.samples
                ),
            ));
        }
        if !(1..=vkcrystal::host::headless::MAX_SUPERSAMPLE).contains(&options.supersample) {
            return Err(Failure(
                VkcResult::VKC_ERROR_BAD_INPUT,
                format!(
                    "vkc_render_rgba8: options->supersample is {}: 1 to {}",
                    options.supersample,
                    vkcrystal::host::headless::MAX_SUPERSAMPLE
                ),
            ));
        }
        if options.width == 0 || options.height == 0 {
            return Err(Failure(
                VkcResult::VKC_ERROR_BAD_INPUT,
                format!(
                    "image size {}x{}: each side must be at least 1",
                    options.width, options.height
                ),
            ));
        }
        if pixels.is_null() {
            return Err(invalid("vkc_render_rgba8: pixels is NULL"));
        }
        let needed = options.width as usize * options.height as usize * 4;
        if pixels_size < needed {
            return Err(invalid(format!(
                "vkc_render_rgba8: {}x{} RGBA8 needs {needed} bytes, pixels holds {pixels_size}",
                options.width, options.height
            )));
        }
        let render = HeadlessOptions {
            width: options.width,
            height: options.height,
            samples: options.samples,
            supersample: options.supersample,
            transparent_background: options.transparent_background != 0,
            ..HeadlessOptions::default()
        };
        vkcrystal::host::headless::check_environment(&properties.params)?;
        let image = render_checked(&properties.params, &render, options.validation != 0)?;
        // SAFETY: `pixels` holds pixels_size >= needed == image.len() writable bytes.
        unsafe { std::ptr::copy_nonoverlapping(image.as_ptr(), pixels, image.len()) };
        Ok(())
    })
}
