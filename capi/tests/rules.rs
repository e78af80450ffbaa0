//! The header's rules, called as C calls them (through the library's own symbols): every
//! option struct's `struct_size` at each boundary, the create info's values refused before any
//! Vulkan call (and a Vulkan device's limits as VKC_ERROR_UNSUPPORTED), `*out` left NULL on a
//! failure, `vkc_result_string`, and messages that name the header's parameters and fields.

use std::ffi::{c_char, CStr};
use std::sync::atomic::{AtomicBool, Ordering};
use vkcrystal::ash::vk;
use vkcrystal_capi::*;

fn last_error() -> String {
    // SAFETY: never NULL, NUL-terminated, valid until this thread's next call.
    unsafe { CStr::from_ptr(vkc_last_error()) }
        .to_string_lossy()
        .into_owned()
}

/// The seed's properties.
fn properties() -> *mut VkcProperties {
    let mut out = std::ptr::null_mut();
    // SAFETY: NULL preset (the defaults), a writable out.
    let result = unsafe { vkc_properties_create(std::ptr::null(), &mut out) };
    assert_eq!(result, VkcResult::VKC_SUCCESS);
    out
}

/// A create info for the device of `ctx` (its handles and its loader), the rest the defaults.
fn info_on(ctx: &vkcrystal::host::headless::Context) -> VkcRendererCreateInfo {
    let instance = ctx.device.instance();
    VkcRendererCreateInfo {
        instance: instance.raw().handle(),
        physical_device: ctx.device.physical(),
        device: ctx.device.raw().handle(),
        get_instance_proc_addr: Some(
            instance
                .entry()
                .expect("the loader's entry")
                .static_fn()
                .get_instance_proc_addr,
        ),
        ..Default::default()
    }
}

/// `vkc_render_rgba8` of `props` at 4 x 4 with the default options.
fn render_tiny(props: *const VkcProperties) -> VkcResult {
    let options = VkcHeadlessOptions {
        width: 4,
        height: 4,
        ..Default::default()
    };
    let mut pixels = [0u8; 64];
    // SAFETY: live properties, a full struct, 64 writable bytes.
    unsafe { vkc_render_rgba8(props, &options, pixels.as_mut_ptr(), 64) }
}

/// A struct of a later header: this library's, then fields it does not know.
#[repr(C)]
#[derive(Clone, Copy)]
struct Later<T> {
    known: T,
    unknown: [u8; 8],
}

/// Each struct_size of VkcHeadlessOptions: smaller than every header's (refused, naming
/// `options->struct_size`), this library's (read: the call goes on to refuse the 0 width),
/// larger with the later fields zero (read) or set (refused).
#[test]
fn headless_options_struct_size_at_each_boundary() {
    let props = properties();
    let mut pixels = [0u8; 16];
    let mut call = |options: *const VkcHeadlessOptions| {
        // SAFETY: live properties, a struct of its struct_size bytes, a writable buffer.
        let result = unsafe { vkc_render_rgba8(props, options, pixels.as_mut_ptr(), 16) };
        (result, last_error())
    };
    let ours = std::mem::size_of::<VkcHeadlessOptions>() as u32;
    let mut options = VkcHeadlessOptions {
        width: 0,
        ..Default::default()
    };
    for size in [0, 4, ours - 4, ours - 1] {
        options.struct_size = size;
        let (result, message) = call(&options);
        assert_eq!(
            result,
            VkcResult::VKC_ERROR_INVALID_ARGUMENT,
            "{size}: {message}"
        );
        assert!(
            message.contains("options->struct_size")
                && message.contains("vkc_headless_options_default"),
            "{size}: {message}"
        );
    }
    options.struct_size = ours;
    let (result, message) = call(&options);
    assert_eq!(result, VkcResult::VKC_ERROR_BAD_INPUT, "{message}");
    assert!(
        message.contains("0x"),
        "read, then the width refused: {message}"
    );
    let mut later = Later {
        known: VkcHeadlessOptions {
            struct_size: ours + 8,
            width: 0,
            ..Default::default()
        },
        unknown: [0; 8],
    };
    let (result, message) = call(&later.known);
    assert_eq!(
        result,
        VkcResult::VKC_ERROR_BAD_INPUT,
        "zero later fields: {message}"
    );
    later.unknown[3] = 1;
    let (result, message) = call(&later.known);
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT, "{message}");
    assert!(message.contains("cannot honour"), "{message}");
    // SAFETY: from vkc_properties_create.
    unsafe { vkc_properties_destroy(props) };
}

/// Set when anything asks the stand-in loader for a Vulkan function.
static LOADER_ASKED: AtomicBool = AtomicBool::new(false);

/// A loader entry point that gives nothing: a create call refused before any Vulkan call never
/// asks it.
unsafe extern "system" fn no_loader(
    _instance: vk::Instance,
    _name: *const c_char,
) -> vk::PFN_vkVoidFunction {
    LOADER_ASKED.store(true, Ordering::SeqCst);
    None
}

/// A create info with handles that are not NULL but reach no device.
fn stand_in_info() -> VkcRendererCreateInfo {
    VkcRendererCreateInfo {
        instance: vk::Handle::from_raw(1),
        physical_device: vk::Handle::from_raw(2),
        device: vk::Handle::from_raw(3),
        get_instance_proc_addr: Some(no_loader),
        ..Default::default()
    }
}

/// The create info's values that are wrong on every device, each refused before any Vulkan
/// call (the loader is never asked) with VKC_ERROR_INVALID_ARGUMENT naming `info->FIELD` and
/// its value; `*out` is NULL afterwards; its struct_size keeps the same rule.
#[test]
fn create_info_values_are_refused_before_vulkan() {
    type Change = Box<dyn Fn(&mut VkcRendererCreateInfo)>;
    let cases: Vec<(&str, Change)> = vec![
        (
            "info->color_format is VK_FORMAT_D32_SFLOAT (126)",
            Box::new(|i| i.color_format = vk::Format::D32_SFLOAT),
        ),
        (
            "info->color_format is VK_FORMAT_UNDEFINED (0)",
            Box::new(|i| i.color_format = vk::Format::UNDEFINED),
        ),
        (
            "info->depth_format is VK_FORMAT_R8G8B8A8_UNORM (37)",
            Box::new(|i| i.depth_format = vk::Format::R8G8B8A8_UNORM),
        ),
        (
            "info->stencil_format",
            Box::new(|i| {
                i.depth_format = vk::Format::D32_SFLOAT;
                i.stencil_format = vk::Format::D24_UNORM_S8_UINT;
            }),
        ),
        (
            "info->samples is 3",
            Box::new(|i| i.samples = vk::SampleCountFlags::from_raw(3)),
        ),
        (
            "info->depth_compare is 12345",
            Box::new(|i| i.depth_compare = vk::CompareOp::from_raw(12345)),
        ),
        ("info->depth_write is 2", Box::new(|i| i.depth_write = 2)),
        ("info->quality is 5", Box::new(|i| i.quality = 5)),
        ("info->struct_size is 8", Box::new(|i| i.struct_size = 8)),
    ];
    for (expected, change) in cases {
        let mut info = stand_in_info();
        change(&mut info);
        let mut out: *mut VkcRenderer = std::ptr::NonNull::dangling().as_ptr();
        LOADER_ASKED.store(false, Ordering::SeqCst);
        // SAFETY: a create info of its struct_size bytes (or more); the handles are never used
        // when the call refuses the values first, which is what this checks.
        let result = unsafe { vkc_renderer_create(&info, &mut out) };
        let message = last_error();
        assert_eq!(
            result,
            VkcResult::VKC_ERROR_INVALID_ARGUMENT,
            "{expected}: {message}"
        );
        assert!(message.contains(expected), "{expected}: {message}");
        assert!(
            out.is_null(),
            "{expected}: *out is not NULL after the failure"
        );
        assert!(
            !LOADER_ASKED.load(Ordering::SeqCst),
            "{expected}: Vulkan was reached"
        );
    }
}

/// A frame's area: 16 x 16 pixels at the origin.
const AREA: vk::Rect2D = vk::Rect2D {
    offset: vk::Offset2D { x: 0, y: 0 },
    extent: vk::Extent2D {
        width: 16,
        height: 16,
    },
};

/// VkcFrame's struct_size and fields are checked as the others are, before the renderer is
/// used.
#[test]
fn frame_rules_name_the_frame() {
    let props = properties();
    let mut frame = VkcFrame {
        struct_size: 4,
        properties: props,
        area: AREA,
        ..Default::default()
    };
    // SAFETY: a frame of at least its struct_size bytes; the renderer is never reached.
    let result = unsafe { vkc_renderer_prepare(std::ptr::null_mut(), &frame) };
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    assert!(
        last_error().contains("frame->struct_size is 4"),
        "{}",
        last_error()
    );
    frame.struct_size = std::mem::size_of::<VkcFrame>() as u32;
    frame.properties = std::ptr::null();
    // SAFETY: as above.
    let result = unsafe { vkc_renderer_prepare(std::ptr::null_mut(), &frame) };
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    assert!(
        last_error().contains("frame->properties is NULL"),
        "{}",
        last_error()
    );
    frame.properties = props;
    // SAFETY: as above.
    let result = unsafe { vkc_renderer_prepare(std::ptr::null_mut(), &frame) };
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    assert!(
        last_error().contains("renderer is NULL"),
        "{}",
        last_error()
    );
    // SAFETY: from vkc_properties_create.
    unsafe { vkc_properties_destroy(props) };
}

/// Every result code has its name; a value no header defines has one too.
#[test]
fn every_result_code_has_its_name() {
    for (code, name) in [
        (VkcResult::VKC_SUCCESS, "VKC_SUCCESS"),
        (
            VkcResult::VKC_ERROR_INVALID_ARGUMENT,
            "VKC_ERROR_INVALID_ARGUMENT",
        ),
        (VkcResult::VKC_ERROR_BAD_INPUT, "VKC_ERROR_BAD_INPUT"),
        (VkcResult::VKC_ERROR_UNSUPPORTED, "VKC_ERROR_UNSUPPORTED"),
        (VkcResult::VKC_ERROR_VULKAN, "VKC_ERROR_VULKAN"),
        (VkcResult::VKC_ERROR_DEVICE_LOST, "VKC_ERROR_DEVICE_LOST"),
        (VkcResult::VKC_ERROR_IO, "VKC_ERROR_IO"),
        (VkcResult::VKC_ERROR_INTERNAL, "VKC_ERROR_INTERNAL"),
    ] {
        // SAFETY: static, NUL-terminated.
        let text = unsafe { CStr::from_ptr(vkc_result_string(code as i32)) };
        assert_eq!(text.to_str().unwrap(), name);
    }
    // SAFETY: as above.
    let unknown = unsafe { CStr::from_ptr(vkc_result_string(99)) };
    assert_eq!(unknown.to_str().unwrap(), "VKC_RESULT_UNKNOWN");
}

/// On a real device (lavapipe, validation on: any message fails the test): what this device
/// cannot do is VKC_ERROR_UNSUPPORTED naming the device and the field, and nothing reaches
/// the validation layer; the defaults then make a renderer.
#[test]
fn what_the_device_cannot_do_is_unsupported() {
    let ctx = vkcrystal::host::headless::Context::new(true).expect("a Vulkan device");
    let base = info_on(&ctx);
    let name = ctx.device.info().name.clone();
    let supported = ctx.device.info().sample_counts;
    let mut cases: Vec<(VkcRendererCreateInfo, &str)> = vec![(
        VkcRendererCreateInfo {
            color_format: vk::Format::R32G32B32A32_UINT,
            ..base
        },
        "info->color_format",
    )];
    if !supported.contains(vk::SampleCountFlags::TYPE_64) {
        cases.push((
            VkcRendererCreateInfo {
                samples: vk::SampleCountFlags::TYPE_64,
                ..base
            },
            "info->samples is 64",
        ));
    }
    for (info, field) in cases {
        let mut out = std::ptr::null_mut();
        // SAFETY: live handles of one device and its loader.
        let result = unsafe { vkc_renderer_create(&info, &mut out) };
        let message = last_error();
        assert_eq!(
            result,
            VkcResult::VKC_ERROR_UNSUPPORTED,
            "{field}: {message}"
        );
        assert!(
            message.contains(field) && message.contains(&name),
            "{field}: {message}"
        );
        assert!(out.is_null());
    }
    let mut out = std::ptr::null_mut();
    // SAFETY: as above.
    let result = unsafe { vkc_renderer_create(&base, &mut out) };
    assert_eq!(result, VkcResult::VKC_SUCCESS, "{}", last_error());
    // SAFETY: from vkc_renderer_create; nothing was recorded.
    unsafe { vkc_renderer_destroy(out) };
    let messages = ctx.messages();
    drop(ctx);
    assert_eq!(messages.total(), 0, "validation messages");
}

/// The orbit camera's matrices from C are the ones the renderer draws the orbit camera with
/// (projection × view is its world-to-clip matrix, bit for bit), and `vkc_perspective` is the
/// crate's `perspective`; bad values are refused naming them.
#[test]
fn the_orbit_camera_and_perspective_from_c() {
    let mut props = std::ptr::null_mut();
    // SAFETY: a NUL-terminated name, a writable out.
    let result = unsafe { vkc_properties_create(c"amethyst".as_ptr(), &mut props) };
    assert_eq!(result, VkcResult::VKC_SUCCESS);
    let params = vkcrystal::core::presets::builtin("amethyst")
        .unwrap()
        .params;
    let orbit = vkcrystal::core::camera::OrbitCamera::from_params(&params);
    let radius = vkcrystal::core::params::crystal_radius(&params);
    for reverse_z in [false, true] {
        let (mut view, mut projection, mut model) = ([0f32; 16], [0f32; 16], [0f32; 16]);
        // SAFETY: live properties, three arrays of 16 floats.
        let result = unsafe {
            vkc_orbit_camera(
                props,
                1.5,
                reverse_z as u32,
                view.as_mut_ptr(),
                projection.as_mut_ptr(),
                model.as_mut_ptr(),
            )
        };
        assert_eq!(result, VkcResult::VKC_SUCCESS, "{}", last_error());
        let (view, projection, model) = (
            vkcrystal::glam::Mat4::from_cols_array(&view),
            vkcrystal::glam::Mat4::from_cols_array(&projection),
            vkcrystal::glam::Mat4::from_cols_array(&model),
        );
        assert_eq!(
            projection * view * model,
            orbit.view_proj_depth(1.5, radius, reverse_z)
        );
        assert_eq!(model, vkcrystal::glam::Mat4::IDENTITY);
    }
    let mut out = [0f32; 16];
    // SAFETY: 16 floats.
    let result = unsafe { vkc_perspective(1.0, 1.25, 0.1, 50.0, 1, out.as_mut_ptr()) };
    assert_eq!(result, VkcResult::VKC_SUCCESS);
    assert_eq!(
        vkcrystal::glam::Mat4::from_cols_array(&out),
        vkcrystal::perspective(1.0, 1.25, 0.1, 50.0, true)
    );
    // SAFETY: as above.
    let result = unsafe { vkc_perspective(1.0, 1.25, 5.0, 1.0, 0, out.as_mut_ptr()) };
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    assert!(
        last_error().contains("near 5 and far 1"),
        "{}",
        last_error()
    );
    // SAFETY: live properties; a NULL matrix is refused before any write.
    let result = unsafe {
        vkc_orbit_camera(
            props,
            0.0,
            0,
            out.as_mut_ptr(),
            out.as_mut_ptr(),
            std::ptr::null_mut(),
        )
    };
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    // SAFETY: from vkc_properties_create.
    unsafe { vkc_properties_destroy(props) };
}

/// The headless call's options, in the header's words: a sample count or a supersampling
/// factor it does not take names `options->FIELD`.
#[test]
fn headless_options_values_name_their_fields() {
    let props = properties();
    let mut pixels = [0u8; 64];
    for (options, expected) in [
        (
            VkcHeadlessOptions {
                width: 4,
                height: 4,
                samples: 3,
                ..Default::default()
            },
            "options->samples is 3",
        ),
        (
            VkcHeadlessOptions {
                width: 4,
                height: 4,
                supersample: 9,
                ..Default::default()
            },
            "options->supersample is 9",
        ),
    ] {
        // SAFETY: live properties, a full struct, 64 writable bytes.
        let result = unsafe { vkc_render_rgba8(props, &options, pixels.as_mut_ptr(), 64) };
        assert_eq!(result, VkcResult::VKC_ERROR_BAD_INPUT);
        assert!(last_error().contains(expected), "{}", last_error());
    }
    // SAFETY: from vkc_properties_create.
    unsafe { vkc_properties_destroy(props) };
}

/// `vkc_enable_device_features` turns on what the device offers of what vkcrystal uses, and
/// dynamicRendering and maintenance4 in the chain's 1.3 struct, leaving the host's own
/// choices; a chain without the 1.3 struct is refused, naming it.
#[test]
fn the_device_features_to_enable_from_c() {
    let ctx = vkcrystal::host::headless::Context::new(false).expect("a Vulkan device");
    let instance = ctx.device.instance();
    let gipa = instance
        .entry()
        .expect("the loader's entry")
        .static_fn()
        .get_instance_proc_addr;
    // SAFETY: a live physical device of the instance.
    let supported = unsafe {
        instance
            .raw()
            .get_physical_device_features(ctx.device.physical())
    };
    let mut vulkan13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut features = vk::PhysicalDeviceFeatures2::default();
    features.features.robust_buffer_access = vk::TRUE;
    features.p_next = (&mut vulkan13 as *mut vk::PhysicalDeviceVulkan13Features).cast();
    // SAFETY: live handles of one instance; a chain of valid structures.
    let result = unsafe {
        vkc_enable_device_features(
            instance.raw().handle(),
            ctx.device.physical(),
            Some(gipa),
            vk::TRUE,
            (&mut features as *mut vk::PhysicalDeviceFeatures2).cast(),
        )
    };
    assert_eq!(result, VkcResult::VKC_SUCCESS, "{}", last_error());
    let f = features.features;
    assert_eq!(f.tessellation_shader, supported.tessellation_shader);
    assert_eq!(f.fill_mode_non_solid, supported.fill_mode_non_solid);
    assert_eq!(
        f.robust_buffer_access,
        vk::TRUE,
        "the host's own choice kept"
    );
    assert_eq!(f.sample_rate_shading, vk::FALSE, "nothing else turned on");
    assert_eq!(vulkan13.dynamic_rendering, vk::TRUE);
    assert_eq!(vulkan13.maintenance4, vk::TRUE);
    let mut bare = vk::PhysicalDeviceFeatures2::default();
    // SAFETY: as above, a chain of none.
    let result = unsafe {
        vkc_enable_device_features(
            instance.raw().handle(),
            ctx.device.physical(),
            Some(gipa),
            vk::FALSE,
            (&mut bare as *mut vk::PhysicalDeviceFeatures2).cast(),
        )
    };
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    assert!(
        last_error().contains("VkPhysicalDeviceVulkan13Features"),
        "{}",
        last_error()
    );
}

/// A frame of header 0.1's size (before `geometry` and `view_mode`) is read with their
/// defaults; a size between the two headers' is refused; values outside the enums are refused
/// naming the field; on a renderer made without `tessellationShader` or `fillModeNonSolid`,
/// the tessellated path and the wireframe view are VKC_ERROR_UNSUPPORTED, the mesh path and
/// every other view prepare.
#[test]
fn frame_geometry_and_view_from_c() {
    let props = properties();
    let prepare = |renderer: *mut VkcRenderer, frame: &VkcFrame| {
        // SAFETY: NULL or a live renderer; a frame of at least its struct_size bytes.
        let result = unsafe { vkc_renderer_prepare(renderer, frame) };
        (result, last_error())
    };
    let old = std::mem::offset_of!(VkcFrame, geometry) as u32;
    let frame = VkcFrame {
        struct_size: old,
        properties: props,
        area: AREA,
        geometry: 7,
        ..Default::default()
    };
    // Read as 0.1's: the 7 past its size is never seen; the NULL renderer is what fails.
    let (result, message) = prepare(std::ptr::null_mut(), &frame);
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    assert!(message.contains("renderer is NULL"), "{message}");
    let (_, message) = prepare(
        std::ptr::null_mut(),
        &VkcFrame {
            struct_size: old + 4,
            ..frame
        },
    );
    assert!(message.contains("frame->struct_size is"), "{message}");
    let full = VkcFrame {
        struct_size: std::mem::size_of::<VkcFrame>() as u32,
        ..frame
    };
    let (_, message) = prepare(std::ptr::null_mut(), &full);
    assert!(message.contains("frame->geometry is 7"), "{message}");
    let (_, message) = prepare(
        std::ptr::null_mut(),
        &VkcFrame {
            geometry: 0,
            view_mode: 9,
            ..full
        },
    );
    assert!(message.contains("frame->view_mode is 9"), "{message}");
    let (_, message) = prepare(
        std::ptr::null_mut(),
        &VkcFrame {
            geometry: 0,
            area: vk::Rect2D::default(),
            ..full
        },
    );
    assert!(message.contains("frame->area.extent is 0x0"), "{message}");

    let ctx = vkcrystal::host::headless::Context::new(true).expect("a Vulkan device");
    // enabled_features NULL: none of the optional features.
    let info = info_on(&ctx);
    let mut renderer = std::ptr::null_mut();
    // SAFETY: live handles of one device and its loader.
    let result = unsafe { vkc_renderer_create(&info, &mut renderer) };
    assert_eq!(result, VkcResult::VKC_SUCCESS, "{}", last_error());
    let frame = |geometry: VkcGeometry, view: VkcView| VkcFrame {
        properties: props,
        area: vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: vk::Extent2D {
                width: 16,
                height: 16,
            },
        },
        geometry: geometry as u32,
        view_mode: view as u32,
        ..Default::default()
    };
    use VkcGeometry::*;
    use VkcView::*;
    for (geometry, view, expected) in [
        (
            VKC_GEOMETRY_TESSELLATED,
            VKC_VIEW_SHADED,
            VkcResult::VKC_ERROR_UNSUPPORTED,
        ),
        (
            VKC_GEOMETRY_MESH,
            VKC_VIEW_WIREFRAME,
            VkcResult::VKC_ERROR_UNSUPPORTED,
        ),
        (VKC_GEOMETRY_MESH, VKC_VIEW_SHADED, VkcResult::VKC_SUCCESS),
        (
            VKC_GEOMETRY_DEVICE_BEST,
            VKC_VIEW_NOISE,
            VkcResult::VKC_SUCCESS,
        ),
        (VKC_GEOMETRY_MESH, VKC_VIEW_NORMALS, VkcResult::VKC_SUCCESS),
    ] {
        let (result, message) = prepare(renderer, &frame(geometry, view));
        assert_eq!(result, expected, "{geometry:?} {view:?}: {message}");
        // The header's words, not the Rust crate's.
        if expected != VkcResult::VKC_SUCCESS {
            assert!(
                message.contains("frame->") && !message.contains("Frame::"),
                "{message}"
            );
        }
    }
    // A tessellation level above the device's: unsupported here, named as the property.
    let high = properties();
    // SAFETY: live properties, NUL-terminated strings.
    let result = unsafe { vkc_properties_set(high, c"tessellation".as_ptr(), c"255".as_ptr()) };
    assert_eq!(result, VkcResult::VKC_SUCCESS);
    let (result, message) = prepare(
        renderer,
        &VkcFrame {
            properties: high,
            ..frame(VKC_GEOMETRY_MESH, VKC_VIEW_SHADED)
        },
    );
    assert_eq!(result, VkcResult::VKC_ERROR_UNSUPPORTED, "{message}");
    assert!(message.contains("tessellation 255"), "{message}");
    // SAFETY: from vkc_properties_create.
    unsafe { vkc_properties_destroy(high) };
    // SAFETY: from vkc_renderer_create; nothing was recorded.
    unsafe { vkc_renderer_destroy(renderer) };
    let messages = ctx.messages();
    drop(ctx);
    assert_eq!(messages.total(), 0, "validation messages");
    // SAFETY: from vkc_properties_create.
    unsafe { vkc_properties_destroy(props) };
}

/// Messages received by [`collect`].
static LOGGED: std::sync::Mutex<Vec<(u32, String)>> = std::sync::Mutex::new(Vec::new());

unsafe extern "C" fn collect(level: u32, message: *const c_char, user: *mut std::ffi::c_void) {
    assert_eq!(user as usize, 42, "the user pointer comes back");
    // SAFETY: NUL-terminated for the call.
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    LOGGED.lock().unwrap().push((level, text));
}

/// vkcrystal's log records reach the host's function at the levels it asked for, with its
/// user pointer; NULL stops them; a level outside 1 to 4 is refused.
#[test]
fn log_records_reach_the_hosts_function() {
    let user = 42usize as *mut std::ffi::c_void;
    // SAFETY: a function callable from any thread that does not call vkcrystal.
    let result = unsafe { vkc_set_log_callback(Some(collect), 3, user) };
    assert_eq!(result, VkcResult::VKC_SUCCESS, "{}", last_error());
    // A device's choice is logged at the information level.
    let props = properties();
    assert_eq!(
        render_tiny(props),
        VkcResult::VKC_SUCCESS,
        "{}",
        last_error()
    );
    let logged = LOGGED.lock().unwrap().clone();
    assert!(
        logged
            .iter()
            .any(|(level, m)| *level == 3 && m.contains("using Vulkan device")),
        "{logged:?}"
    );
    assert!(logged.iter().all(|(level, _)| *level <= 3), "{logged:?}");
    // SAFETY: NULL: nobody.
    let result = unsafe { vkc_set_log_callback(None, 4, std::ptr::null_mut()) };
    assert_eq!(result, VkcResult::VKC_SUCCESS);
    LOGGED.lock().unwrap().clear();
    assert_eq!(render_tiny(props), VkcResult::VKC_SUCCESS);
    assert!(LOGGED.lock().unwrap().is_empty());
    // SAFETY: as above.
    let result = unsafe { vkc_set_log_callback(Some(collect), 9, user) };
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    assert!(last_error().contains("max_level is 9"));
    // SAFETY: from vkc_properties_create.
    unsafe { vkc_properties_destroy(props) };
}

/// The host's allocator for `rules`' renderer: one vkAllocateMemory a block, counted.
struct TableAllocator {
    device: vkcrystal::ash::Device,
    types: vk::PhysicalDeviceMemoryProperties,
    made: std::sync::atomic::AtomicUsize,
    freed: std::sync::atomic::AtomicUsize,
}

unsafe extern "C" fn table_allocate(
    user: *mut std::ffi::c_void,
    requirements: *const vk::MemoryRequirements,
    host_visible: vk::Bool32,
    _linear: vk::Bool32,
    block: *mut VkcMemoryBlock,
) -> vk::Result {
    // SAFETY: the TableAllocator the test gave as `user`; a valid requirements struct.
    let (table, requirements) = unsafe { (&*(user as *const TableAllocator), &*requirements) };
    let wanted = if host_visible == vk::TRUE {
        vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT
    } else {
        vk::MemoryPropertyFlags::DEVICE_LOCAL
    };
    let Some(index) = (0..table.types.memory_type_count).find(|&i| {
        requirements.memory_type_bits & (1 << i) != 0
            && table.types.memory_types[i as usize]
                .property_flags
                .contains(wanted)
    }) else {
        return vk::Result::ERROR_FEATURE_NOT_PRESENT;
    };
    let info = vk::MemoryAllocateInfo::default()
        .allocation_size(requirements.size)
        .memory_type_index(index);
    // SAFETY: a valid allocate info on a live device.
    let memory = match unsafe { table.device.allocate_memory(&info, None) } {
        Ok(m) => m,
        Err(e) => return e,
    };
    let mapped = if host_visible == vk::TRUE {
        // SAFETY: host-visible memory just allocated, mapped once, whole.
        match unsafe {
            table
                .device
                .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
        } {
            Ok(p) => p,
            Err(e) => return e,
        }
    } else {
        std::ptr::null_mut()
    };
    table.made.fetch_add(1, Ordering::SeqCst);
    // SAFETY: a writable block (the table's contract).
    unsafe {
        *block = VkcMemoryBlock {
            memory,
            offset: 0,
            size: requirements.size,
            mapped,
            handle: vk::Handle::as_raw(memory),
        }
    };
    vk::Result::SUCCESS
}

unsafe extern "C" fn table_free(user: *mut std::ffi::c_void, block: *const VkcMemoryBlock) {
    // SAFETY: as above; a block `table_allocate` gave.
    let (table, block) = unsafe { (&*(user as *const TableAllocator), &*block) };
    // SAFETY: freed once, its object gone.
    unsafe { table.device.free_memory(block.memory, None) };
    table.freed.fetch_add(1, Ordering::SeqCst);
}

/// `info->allocator`: every block of a renderer (the report's crystal and a gem, its
/// environment image and ray tree) comes from the host's table and goes back to it when the
/// renderer is destroyed, under validation; a table without its functions is refused.
#[test]
fn the_hosts_allocator_from_c() {
    let ctx = vkcrystal::host::headless::Context::new(true).expect("a Vulkan device");
    let instance = ctx.device.instance();
    // SAFETY: a live physical device of the instance.
    let types = unsafe {
        instance
            .raw()
            .get_physical_device_memory_properties(ctx.device.physical())
    };
    let table = TableAllocator {
        device: ctx.device.raw().clone(),
        types,
        made: Default::default(),
        freed: Default::default(),
    };
    let callbacks = VkcAllocatorCallbacks {
        user: (&table as *const TableAllocator).cast_mut().cast(),
        allocate: Some(table_allocate),
        free: Some(table_free),
        ..Default::default()
    };
    let info = VkcRendererCreateInfo {
        allocator: &callbacks,
        ..info_on(&ctx)
    };
    let mut renderer = std::ptr::null_mut();
    // SAFETY: live handles of one device and its loader; a table that keeps its contract.
    let result = unsafe { vkc_renderer_create(&info, &mut renderer) };
    assert_eq!(result, VkcResult::VKC_SUCCESS, "{}", last_error());
    for preset in [c"amethyst", c"glass"] {
        let mut props = std::ptr::null_mut();
        // SAFETY: a NUL-terminated name, a writable out.
        assert_eq!(
            unsafe { vkc_properties_create(preset.as_ptr(), &mut props) },
            VkcResult::VKC_SUCCESS
        );
        let frame = VkcFrame {
            properties: props,
            area: AREA,
            ..Default::default()
        };
        // SAFETY: a live renderer and frame.
        let result = unsafe { vkc_renderer_prepare(renderer, &frame) };
        assert_eq!(
            result,
            VkcResult::VKC_SUCCESS,
            "{preset:?}: {}",
            last_error()
        );
        // SAFETY: from vkc_properties_create.
        unsafe { vkc_properties_destroy(props) };
    }
    let made = table.made.load(Ordering::SeqCst);
    assert!(made >= 3, "the table gave {made} blocks");
    // SAFETY: from vkc_renderer_create; nothing was recorded.
    unsafe { vkc_renderer_destroy(renderer) };
    assert_eq!(
        table.freed.load(Ordering::SeqCst),
        made,
        "blocks not given back"
    );
    let without_free = VkcAllocatorCallbacks {
        free: None,
        ..callbacks
    };
    let mut out = std::ptr::null_mut();
    // SAFETY: as above; refused before anything is made.
    let result = unsafe {
        vkc_renderer_create(
            &VkcRendererCreateInfo {
                allocator: &without_free,
                ..info
            },
            &mut out,
        )
    };
    assert_eq!(result, VkcResult::VKC_ERROR_INVALID_ARGUMENT);
    assert!(last_error().contains("info->allocator"), "{}", last_error());
    let messages = ctx.messages();
    drop(ctx);
    assert_eq!(messages.total(), 0, "validation messages");
}

/// The headless call on a device that cannot do what the properties or options ask:
/// VKC_ERROR_UNSUPPORTED naming the device's limit, as the renderer's calls do.
#[test]
fn the_headless_call_names_the_devices_limits() {
    let props = properties();
    // SAFETY: live properties, NUL-terminated strings.
    let result = unsafe { vkc_properties_set(props, c"tessellation".as_ptr(), c"255".as_ptr()) };
    assert_eq!(result, VkcResult::VKC_SUCCESS);
    let result = render_tiny(props);
    assert_eq!(result, VkcResult::VKC_ERROR_UNSUPPORTED, "{}", last_error());
    assert!(
        last_error().contains("maxTessellationGenerationLevel"),
        "{}",
        last_error()
    );
    // SAFETY: from vkc_properties_create.
    unsafe { vkc_properties_destroy(props) };
}
