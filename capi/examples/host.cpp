// A C++17 host of vkcrystal through vkcrystal.hpp (RAII owners, exceptions): properties from a
// preset and KEY=VALUE pairs, the headless render written as the C host writes it (width,
// height, then RGBA8 rows), and the rules a C++ engine leans on, checked on the way.
//
//   host_cpp OUT.rgba PRESET WIDTH HEIGHT [KEY=VALUE...]
//
// Exit 0 on success; 1 with the failure's code and message on stderr otherwise.
#include "vkcrystal.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

namespace {

// A failure of the host's own checks.
struct Broken : std::runtime_error {
    using std::runtime_error::runtime_error;
};

void expect(bool ok, const std::string &what) {
    if (!ok) {
        throw Broken(what);
    }
}

// The rules: failures throw vkc::Error with the code and a message naming the culprit; owners
// move, and a moved-from owner holds nothing; a long value reads back whole.
void check_rules(vkc::Properties &properties) {
    try {
        properties.set("no_such_key", "1");
        expect(false, "an unknown key did not throw");
    } catch (const vkc::Error &e) {
        expect(e.code() == VKC_ERROR_BAD_INPUT && std::strstr(e.what(), "no_such_key") &&
                   std::string(e.code_name()) == "VKC_ERROR_BAD_INPUT",
               std::string("an unknown key: ") + e.what());
    }
    try {
        vkc::Properties("no-such-preset");
        expect(false, "an unknown preset did not throw");
    } catch (const vkc::Error &e) {
        expect(e.code() == VKC_ERROR_BAD_INPUT, std::string("an unknown preset: ") + e.what());
    }
    vkc::Properties moved = vkc::Properties::from_toml("seed = 7\n", "inline.toml");
    vkc::Properties taken = std::move(moved);
    expect(moved.handle() == nullptr && taken.get("seed") == "7", "a moved owner");
    taken.set("light_direction", "-0.123456,0.654321,0.765432");
    expect(taken.get("light_direction").size() > 20, "a long value read back whole");
    // A create info wrong on any device: refused before Vulkan, with the field named.
    VkcRendererCreateInfo info;
    vkc::check(vkc_renderer_create_info_default(&info));
    info.color_format = VK_FORMAT_D32_SFLOAT;
    try {
        vkc::Renderer renderer(info);
        expect(false, "a depth colour format did not throw");
    } catch (const vkc::Error &e) {
        expect(e.code() == VKC_ERROR_INVALID_ARGUMENT, std::string("a create info: ") + e.what());
    }
    (void)properties;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc < 5) {
        std::fprintf(stderr, "usage: host_cpp OUT.rgba PRESET WIDTH HEIGHT [KEY=VALUE...]\n");
        return 2;
    }
    try {
        vkc::Properties properties(argv[2]);
        check_rules(properties);
        for (int i = 5; i < argc; ++i) {
            std::string pair = argv[i];
            std::size_t eq = pair.find('=');
            expect(eq != std::string::npos, pair + " is not KEY=VALUE");
            properties.set(pair.substr(0, eq).c_str(), pair.substr(eq + 1).c_str());
        }
        VkcHeadlessOptions options;
        vkc::check(vkc_headless_options_default(&options));
        options.validation = 1;
        auto width = static_cast<std::uint32_t>(std::strtoul(argv[3], nullptr, 10));
        auto height = static_cast<std::uint32_t>(std::strtoul(argv[4], nullptr, 10));
        std::vector<std::uint8_t> pixels = vkc::render_rgba8(properties, width, height, options);
        std::ofstream out(argv[1], std::ios::binary);
        std::uint32_t header[2] = {width, height};
        out.write(reinterpret_cast<const char *>(header), sizeof header);
        out.write(reinterpret_cast<const char *>(pixels.data()),
                  static_cast<std::streamsize>(pixels.size()));
        expect(static_cast<bool>(out.flush()), std::string("cannot write ") + argv[1]);
        return 0;
    } catch (const vkc::Error &e) {
        std::fprintf(stderr, "host_cpp: %s: %s\n", e.code_name(), e.what());
    } catch (const std::exception &e) {
        std::fprintf(stderr, "host_cpp: %s\n", e.what());
    }
    return 1;
}
