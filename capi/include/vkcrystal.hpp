// vkcrystal for C++17: RAII owners of the C library's handles and exceptions for its results,
// over vkcrystal.h and nothing else (header only; link the C library as for C).
//
//   vkc::Properties crystal("amethyst");
//   crystal.set("displacement", "0.3");
//   std::vector<std::uint8_t> rgba = vkc::render_rgba8(crystal, 256, 256);
//
// Every failing call throws vkc::Error: its code() is the VkcResult, what() the library's
// message (vkc_last_error), which names the function and the parameter or field.
#ifndef VKCRYSTAL_HPP
#define VKCRYSTAL_HPP

#include "vkcrystal.h"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace vkc {

// A failed call: the result code and the library's message.
class Error : public std::runtime_error {
  public:
    Error(VkcResult code, const char *message) : std::runtime_error(message), code_(code) {}
    VkcResult code() const noexcept { return code_; }
    // The code's name ("VKC_ERROR_BAD_INPUT").
    const char *code_name() const noexcept { return vkc_result_string(code_); }

  private:
    VkcResult code_;
};

// Throws vkc::Error unless `result` is VKC_SUCCESS.
inline void check(VkcResult result) {
    if (result != VKC_SUCCESS) {
        throw Error(result, vkc_last_error());
    }
}

// A crystal's properties: a preset by name or file, or a preset's TOML text; moved, not copied.
class Properties {
  public:
    // The built-in preset `preset` ("seed", "diamond", ...) or a preset file's path.
    explicit Properties(const char *preset = "seed") { check(vkc_properties_create(preset, &handle_)); }
    // A preset's TOML text over seed's values; `origin` names it in messages.
    static Properties from_toml(const char *toml, const char *origin = "TOML") {
        VkcProperties *handle = nullptr;
        check(vkc_properties_from_toml(toml, origin, &handle));
        return Properties(handle);
    }
    Properties(Properties &&other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    Properties &operator=(Properties &&other) noexcept {
        if (this != &other) {
            vkc_properties_destroy(handle_);
            handle_ = std::exchange(other.handle_, nullptr);
        }
        return *this;
    }
    Properties(const Properties &) = delete;
    Properties &operator=(const Properties &) = delete;
    ~Properties() { vkc_properties_destroy(handle_); }

    // Sets `key` to `value` with --set's rules.
    void set(const char *key, const char *value) { check(vkc_properties_set(handle_, key, value)); }
    // The value of `key`, as --set takes it.
    std::string get(const char *key) const {
        std::size_t length = 0;
        std::string value(32, '\0');
        VkcResult result = vkc_properties_get(handle_, key, value.data(), value.size(), &length);
        if (result == VKC_ERROR_INVALID_ARGUMENT && length + 1 > value.size()) {
            value.resize(length + 1);
            result = vkc_properties_get(handle_, key, value.data(), value.size(), &length);
        }
        check(result);
        value.resize(length);
        return value;
    }
    const VkcProperties *handle() const noexcept { return handle_; }

  private:
    explicit Properties(VkcProperties *handle) : handle_(handle) {}
    VkcProperties *handle_ = nullptr;
};

// The headless render: width x height RGBA8 (sRGB, rows top to bottom) with a device of its
// own; `options` as vkc_headless_options_default fills it, with the size set here.
inline std::vector<std::uint8_t> render_rgba8(const Properties &properties, std::uint32_t width,
                                              std::uint32_t height,
                                              VkcHeadlessOptions options = [] {
                                                  VkcHeadlessOptions o;
                                                  check(vkc_headless_options_default(&o));
                                                  return o;
                                              }()) {
    options.width = width;
    options.height = height;
    std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width) * height * 4);
    check(vkc_render_rgba8(properties.handle(), &options, pixels.data(), pixels.size()));
    return pixels;
}

// A renderer on the host's device; destroyed with the object (nothing it recorded may be
// pending then). Moved, not copied.
class Renderer {
  public:
    explicit Renderer(const VkcRendererCreateInfo &info) { check(vkc_renderer_create(&info, &handle_)); }
    Renderer(Renderer &&other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    Renderer &operator=(Renderer &&other) noexcept {
        if (this != &other) {
            vkc_renderer_destroy(handle_);
            handle_ = std::exchange(other.handle_, nullptr);
        }
        return *this;
    }
    Renderer(const Renderer &) = delete;
    Renderer &operator=(const Renderer &) = delete;
    ~Renderer() { vkc_renderer_destroy(handle_); }

    // Outside recording: what `frame` needs, made once.
    void prepare(const VkcFrame &frame) { check(vkc_renderer_prepare(handle_, &frame)); }
    // Inside the host's rendering scope or subpass: records the frame.
    void draw(VkCommandBuffer command_buffer, const VkcFrame &frame) const {
        check(vkc_cmd_draw(handle_, command_buffer, &frame));
    }
    // Frees what other frames used (nothing of it may be pending).
    void release_unused(const VkcFrame *keep = nullptr) {
        check(vkc_renderer_release_unused(handle_, keep));
    }
    VkcRenderer *handle() const noexcept { return handle_; }

  private:
    VkcRenderer *handle_ = nullptr;
};

// A frame of `properties` over `area`, the rest as vkc_frame_default fills it.
inline VkcFrame frame(const Properties &properties, VkRect2D area) {
    VkcFrame f;
    check(vkc_frame_default(&f));
    f.properties = properties.handle();
    f.area = area;
    return f;
}

}  // namespace vkc

#endif  // VKCRYSTAL_HPP
