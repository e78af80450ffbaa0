/* A C Vulkan host that draws vkcrystal into its own frame: its own instance (validation and
 * synchronization validation on, every message counted), device, images and clear colour;
 * one crystal with dynamic rendering, one in a subpass of its own VkRenderPass, side by side,
 * then a strip of its clear colour. The frame is read back and written as (width, height,
 * RGBA8 rows) for the test to compare with vkcrystal's headless render.
 *
 *   embed_host OUT.rgba SIZE PRESET_LEFT PRESET_MIDDLE [VIEW(16) PROJECTION(16)]
 *
 * With the 32 numbers (column-major), the middle crystal is drawn with the host's camera
 * (VKC_CAMERA_HOST, the model matrix the identity) instead of the orbit camera.
 *
 * The image is 2 * SIZE + STRIP wide and SIZE high, R8G8B8A8_SRGB with a D32_SFLOAT depth
 * buffer, one sample. Exit 0 with no validation message; 1 otherwise. */
#include "vkcrystal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STRIP 16
#define CHECK(call)                                                                      \
    do {                                                                                 \
        VkResult check_result_ = (call);                                                 \
        if (check_result_ != VK_SUCCESS) {                                               \
            fprintf(stderr, "embed_host: %s failed: %d\n", #call, (int)check_result_);   \
            exit(1);                                                                     \
        }                                                                                \
    } while (0)
#define VKC(call)                                                                        \
    do {                                                                                 \
        VkcResult vkc_result_ = (call);                                                  \
        if (vkc_result_ != VKC_SUCCESS) {                                                \
            fprintf(stderr, "embed_host: %s failed (%d): %s\n", #call, (int)vkc_result_, \
                    vkc_last_error());                                                   \
            exit(1);                                                                     \
        }                                                                                \
    } while (0)

static unsigned messages = 0;

static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
    const VkDebugUtilsMessengerCallbackDataEXT *data, void *user) {
    (void)types;
    (void)user;
    if (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) {
        ++messages;
        fprintf(stderr, "[vulkan] %s\n", data->pMessage);
    }
    return VK_FALSE;
}

static uint32_t memory_type(VkPhysicalDevice physical, uint32_t bits, VkMemoryPropertyFlags want) {
    VkPhysicalDeviceMemoryProperties props;
    vkGetPhysicalDeviceMemoryProperties(physical, &props);
    for (uint32_t i = 0; i < props.memoryTypeCount; ++i) {
        if ((bits & (1u << i)) && (props.memoryTypes[i].propertyFlags & want) == want) {
            return i;
        }
    }
    fprintf(stderr, "embed_host: no memory type\n");
    exit(1);
}

typedef struct {
    VkImage image;
    VkDeviceMemory memory;
    VkImageView view;
} Attachment;

static Attachment attachment(VkPhysicalDevice physical, VkDevice device, VkFormat format,
                             VkImageUsageFlags usage, VkImageAspectFlags aspect, uint32_t width,
                             uint32_t height) {
    Attachment a;
    VkImageCreateInfo image = {.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    image.imageType = VK_IMAGE_TYPE_2D;
    image.format = format;
    image.extent.width = width;
    image.extent.height = height;
    image.extent.depth = 1;
    image.mipLevels = 1;
    image.arrayLayers = 1;
    image.samples = VK_SAMPLE_COUNT_1_BIT;
    image.tiling = VK_IMAGE_TILING_OPTIMAL;
    image.usage = usage;
    CHECK(vkCreateImage(device, &image, NULL, &a.image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device, a.image, &req);
    VkMemoryAllocateInfo alloc = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex =
        memory_type(physical, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    CHECK(vkAllocateMemory(device, &alloc, NULL, &a.memory));
    CHECK(vkBindImageMemory(device, a.image, a.memory, 0));
    VkImageViewCreateInfo view = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = a.image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = format;
    view.subresourceRange.aspectMask = aspect;
    view.subresourceRange.levelCount = 1;
    view.subresourceRange.layerCount = 1;
    CHECK(vkCreateImageView(device, &view, NULL, &a.view));
    return a;
}

static void destroy_attachment(VkDevice device, Attachment *a) {
    vkDestroyImageView(device, a->view, NULL);
    vkDestroyImage(device, a->image, NULL);
    vkFreeMemory(device, a->memory, NULL);
}

static void barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                    VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access,
                    VkPipelineStageFlags2 dst_stage, VkAccessFlags2 dst_access,
                    VkImageLayout from, VkImageLayout to) {
    VkImageMemoryBarrier2 b = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = src_stage;
    b.srcAccessMask = src_access;
    b.dstStageMask = dst_stage;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange.aspectMask = aspect;
    b.subresourceRange.levelCount = 1;
    b.subresourceRange.layerCount = 1;
    VkDependencyInfo dep = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

int main(int argc, char **argv) {
    if (argc != 5 && argc != 5 + 32) {
        fprintf(stderr,
                "usage: embed_host OUT.rgba SIZE PRESET_LEFT PRESET_MIDDLE [VIEW(16) "
                "PROJECTION(16)]\n");
        return 2;
    }
    const uint32_t size = (uint32_t)strtoul(argv[2], NULL, 10);
    const uint32_t width = 2 * size + STRIP, height = size;
    const VkFormat color_format = VK_FORMAT_R8G8B8A8_SRGB, depth_format = VK_FORMAT_D32_SFLOAT;

    /* The instance: validation with synchronization validation, and a messenger. */
    const char *layers[] = {"VK_LAYER_KHRONOS_validation"};
    const char *instance_extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
    VkValidationFeatureEnableEXT enables[] = {
        VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features = {.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;
    VkDebugUtilsMessengerCreateInfoEXT messenger_info = {
        .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.pNext = &features;
    messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                     VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = on_message;
    VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "vkcrystal C host";
    app.apiVersion = VK_API_VERSION_1_3;
    VkInstanceCreateInfo instance_info = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    instance_info.pNext = &messenger_info;
    instance_info.pApplicationInfo = &app;
    instance_info.enabledLayerCount = 1;
    instance_info.ppEnabledLayerNames = layers;
    instance_info.enabledExtensionCount = 1;
    instance_info.ppEnabledExtensionNames = instance_extensions;
    VkInstance instance;
    CHECK(vkCreateInstance(&instance_info, NULL, &instance));
    PFN_vkCreateDebugUtilsMessengerEXT create_messenger =
        (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(
            instance, "vkCreateDebugUtilsMessengerEXT");
    PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger =
        (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(
            instance, "vkDestroyDebugUtilsMessengerEXT");
    messenger_info.pNext = NULL;
    VkDebugUtilsMessengerEXT messenger;
    CHECK(create_messenger(instance, &messenger_info, NULL, &messenger));

    /* The first physical device with a graphics queue, and a device with dynamic rendering,
     * synchronization2 and what vkcrystal uses of the rest. */
    uint32_t count = 1;
    VkPhysicalDevice physical;
    VkResult listed = vkEnumeratePhysicalDevices(instance, &count, &physical);
    if ((listed != VK_SUCCESS && listed != VK_INCOMPLETE) || count == 0) {
        fprintf(stderr, "embed_host: no Vulkan device\n");
        return 1;
    }
    uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, NULL);
    VkQueueFamilyProperties *family_props = calloc(families, sizeof *family_props);
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, family_props);
    uint32_t family = 0;
    while (family < families && !(family_props[family].queueFlags & VK_QUEUE_GRAPHICS_BIT)) {
        ++family;
    }
    free(family_props);
    /* The host's own feature (synchronization2), then what vkcrystal uses that the device
     * offers (tessellation, wireframe; dynamicRendering and maintenance4 in the 1.3 struct). */
    VkPhysicalDeviceVulkan13Features v13 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    v13.synchronization2 = VK_TRUE;
    VkPhysicalDeviceFeatures2 enabled = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    enabled.pNext = &v13;
    VKC(vkc_enable_device_features(instance, physical, vkGetInstanceProcAddr, VK_TRUE, &enabled));
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = family;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkDeviceCreateInfo device_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    device_info.pNext = &enabled;
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    VkDevice device;
    CHECK(vkCreateDevice(physical, &device_info, NULL, &device));
    VkQueue queue;
    vkGetDeviceQueue(device, family, 0, &queue);

    /* The host's frame: colour and depth, a render pass for the middle crystal. */
    Attachment color = attachment(physical, device, color_format,
                                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                      VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                      VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, width, height);
    Attachment depth = attachment(physical, device, depth_format,
                                  VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                  VK_IMAGE_ASPECT_DEPTH_BIT, width, height);
    VkAttachmentDescription descriptions[2];
    memset(descriptions, 0, sizeof descriptions);
    descriptions[0].format = color_format;
    descriptions[0].samples = VK_SAMPLE_COUNT_1_BIT;
    descriptions[0].loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    descriptions[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    descriptions[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    descriptions[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    descriptions[0].initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    descriptions[0].finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    descriptions[1] = descriptions[0];
    descriptions[1].format = depth_format;
    descriptions[1].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    descriptions[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    descriptions[1].initialLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    descriptions[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    VkAttachmentReference color_ref = {0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference depth_ref = {1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass;
    memset(&subpass, 0, sizeof subpass);
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &color_ref;
    subpass.pDepthStencilAttachment = &depth_ref;
    VkRenderPassCreateInfo pass_info = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    pass_info.attachmentCount = 2;
    pass_info.pAttachments = descriptions;
    pass_info.subpassCount = 1;
    pass_info.pSubpasses = &subpass;
    VkRenderPass render_pass;
    CHECK(vkCreateRenderPass(device, &pass_info, NULL, &render_pass));
    VkImageView views[2] = {color.view, depth.view};
    VkFramebufferCreateInfo fb_info = {.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fb_info.renderPass = render_pass;
    fb_info.attachmentCount = 2;
    fb_info.pAttachments = views;
    fb_info.width = width;
    fb_info.height = height;
    fb_info.layers = 1;
    VkFramebuffer framebuffer;
    CHECK(vkCreateFramebuffer(device, &fb_info, NULL, &framebuffer));

    /* vkcrystal: two renderers on the host's device, one per render mode. */
    VkcRendererCreateInfo info;
    VKC(vkc_renderer_create_info_default(&info));
    info.instance = instance;
    info.physical_device = physical;
    info.device = device;
    info.get_instance_proc_addr = vkGetInstanceProcAddr;
    info.enabled_features = &enabled.features;
    info.debug_utils = VK_TRUE;
    info.color_format = color_format;
    info.depth_format = depth_format;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    VkcRenderer *dynamic = NULL, *in_pass = NULL;
    VKC(vkc_renderer_create(&info, &dynamic));
    info.render_pass = render_pass;
    info.subpass = 0;
    VKC(vkc_renderer_create(&info, &in_pass));
    VkcProperties *left = NULL, *middle = NULL;
    VKC(vkc_properties_create(argv[3], &left));
    VKC(vkc_properties_create(argv[4], &middle));
    VkcFrame frame_left, frame_middle;
    VKC(vkc_frame_default(&frame_left));
    frame_left.properties = left;
    frame_left.area.extent.width = size;
    frame_left.area.extent.height = size;
    frame_middle = frame_left;
    frame_middle.properties = middle;
    frame_middle.area.offset.x = (int32_t)size;
    if (argc == 5 + 32) {
        frame_middle.camera = VKC_CAMERA_HOST;
        for (int i = 0; i < 16; ++i) {
            frame_middle.view[i] = strtof(argv[5 + i], NULL);
            frame_middle.projection[i] = strtof(argv[5 + 16 + i], NULL);
        }
    }
    VKC(vkc_renderer_prepare(dynamic, &frame_left));
    VKC(vkc_renderer_prepare(in_pass, &frame_middle));

    /* Readback buffer. */
    VkBufferCreateInfo buffer_info = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    buffer_info.size = (VkDeviceSize)width * height * 4;
    buffer_info.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    VkBuffer readback;
    CHECK(vkCreateBuffer(device, &buffer_info, NULL, &readback));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, readback, &req);
    VkMemoryAllocateInfo alloc = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = memory_type(
        physical, req.memoryTypeBits,
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    VkDeviceMemory readback_memory;
    CHECK(vkAllocateMemory(device, &alloc, NULL, &readback_memory));
    CHECK(vkBindBufferMemory(device, readback, readback_memory, 0));

    /* Record: clear to the host's colour, the left crystal (dynamic rendering), the middle one
     * (render pass), copy out. */
    VkCommandPoolCreateInfo pool_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool_info.queueFamilyIndex = family;
    VkCommandPool pool;
    CHECK(vkCreateCommandPool(device, &pool_info, NULL, &pool));
    VkCommandBufferAllocateInfo cmd_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cmd_info.commandPool = pool;
    cmd_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cmd_info.commandBufferCount = 1;
    VkCommandBuffer cmd;
    CHECK(vkAllocateCommandBuffers(device, &cmd_info, &cmd));
    VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    CHECK(vkBeginCommandBuffer(cmd, &begin));
    barrier(cmd, color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_PIPELINE_STAGE_2_NONE, 0,
            VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
            VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkClearColorValue host_color = {{0.05f, 0.3f, 0.1f, 1.0f}};
    VkImageSubresourceRange whole = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdClearColorImage(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &host_color, 1,
                         &whole);
    barrier(cmd, color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_PIPELINE_STAGE_2_CLEAR_BIT,
            VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
            VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
            VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    barrier(cmd, depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_PIPELINE_STAGE_2_NONE, 0,
            VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT |
                VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
            VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
            VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL);

    VkRenderingAttachmentInfo color_attachment = {.sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    color_attachment.imageView = color.view;
    color_attachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color_attachment.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    color_attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    VkRenderingAttachmentInfo depth_attachment = {.sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depth_attachment.imageView = depth.view;
    depth_attachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    depth_attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth_attachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth_attachment.clearValue.depthStencil.depth = 1.0f;
    VkRenderingInfo rendering = {.sType = VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = frame_left.area;
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &color_attachment;
    rendering.pDepthAttachment = &depth_attachment;
    vkCmdBeginRendering(cmd, &rendering);
    VKC(vkc_cmd_draw(dynamic, cmd, &frame_left));
    vkCmdEndRendering(cmd);

    /* The render pass loads the colour the dynamic pass stored and clears depth again. */
    VkMemoryBarrier2 between = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    between.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT |
                           VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    between.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
                            VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    between.dstStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT |
                           VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT |
                           VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    between.dstAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT |
                            VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
                            VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                            VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    VkDependencyInfo dep = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &between;
    vkCmdPipelineBarrier2(cmd, &dep);
    VkClearValue clears[2];
    memset(clears, 0, sizeof clears);
    clears[1].depthStencil.depth = 1.0f;
    VkRenderPassBeginInfo pass_begin = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    pass_begin.renderPass = render_pass;
    pass_begin.framebuffer = framebuffer;
    pass_begin.renderArea = frame_middle.area;
    pass_begin.clearValueCount = 2;
    pass_begin.pClearValues = clears;
    vkCmdBeginRenderPass(cmd, &pass_begin, VK_SUBPASS_CONTENTS_INLINE);
    VKC(vkc_cmd_draw(in_pass, cmd, &frame_middle));
    vkCmdEndRenderPass(cmd);

    barrier(cmd, color.image, VK_IMAGE_ASPECT_COLOR_BIT,
            VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
            VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
            VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
            VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    VkBufferImageCopy copy;
    memset(&copy, 0, sizeof copy);
    copy.imageSubresource.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
    copy.imageSubresource.layerCount = 1;
    copy.imageExtent.width = width;
    copy.imageExtent.height = height;
    copy.imageExtent.depth = 1;
    vkCmdCopyImageToBuffer(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback, 1,
                           &copy);
    VkMemoryBarrier2 to_host = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    to_host.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    to_host.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    to_host.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    to_host.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    dep.pMemoryBarriers = &to_host;
    vkCmdPipelineBarrier2(cmd, &dep);
    CHECK(vkEndCommandBuffer(cmd));

    VkFenceCreateInfo fence_info = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence;
    CHECK(vkCreateFence(device, &fence_info, NULL, &fence));
    VkSubmitInfo submit = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    CHECK(vkQueueSubmit(queue, 1, &submit, fence));
    CHECK(vkWaitForFences(device, 1, &fence, VK_TRUE, 60ull * 1000 * 1000 * 1000));

    void *mapped;
    CHECK(vkMapMemory(device, readback_memory, 0, VK_WHOLE_SIZE, 0, &mapped));
    FILE *file = fopen(argv[1], "wb");
    uint32_t header[2] = {width, height};
    int written = file != NULL && fwrite(header, sizeof header, 1, file) == 1 &&
                  fwrite(mapped, (size_t)width * height * 4, 1, file) == 1;
    if (file != NULL && fclose(file) != 0) {
        written = 0;
    }
    vkUnmapMemory(device, readback_memory);

    /* Its work done (the fence), the host may free what vkcrystal keeps for other frames. */
    VKC(vkc_renderer_release_unused(dynamic, &frame_left));
    VKC(vkc_renderer_release_unused(in_pass, NULL));

    /* Teardown, the host's way: its work is done (the fence), then vkcrystal, then its own. */
    vkc_renderer_destroy(in_pass);
    vkc_renderer_destroy(dynamic);
    vkc_properties_destroy(middle);
    vkc_properties_destroy(left);
    vkDestroyFence(device, fence, NULL);
    vkDestroyCommandPool(device, pool, NULL);
    vkDestroyBuffer(device, readback, NULL);
    vkFreeMemory(device, readback_memory, NULL);
    vkDestroyFramebuffer(device, framebuffer, NULL);
    vkDestroyRenderPass(device, render_pass, NULL);
    destroy_attachment(device, &depth);
    destroy_attachment(device, &color);
    vkDestroyDevice(device, NULL);
    destroy_messenger(instance, messenger, NULL);
    vkDestroyInstance(instance, NULL);
    if (!written) {
        fprintf(stderr, "embed_host: cannot write %s\n", argv[1]);
        return 1;
    }
    if (messages > 0) {
        fprintf(stderr, "embed_host: %u validation messages\n", messages);
        return 1;
    }
    return 0;
}
