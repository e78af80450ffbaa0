/* A C host of vkcrystal's headless call: renders a crystal into its own buffer and writes it
 * as a binary PPM-like file (width, height, then RGBA8 rows) for the test to compare; checks
 * the error rules on the way.
 *
 *   host OUT.rgba PRESET WIDTH HEIGHT [KEY=VALUE...]
 *
 * Exit 0 on success; 1 with vkc_last_error() on stderr otherwise. */
#include "vkcrystal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(const char *what, VkcResult result) {
    fprintf(stderr, "host: %s failed (%d): %s\n", what, (int)result, vkc_last_error());
    return 1;
}

/* The error rules: NULL arguments and unknown keys are errors with a message, not crashes. */
static int check_errors(VkcProperties *properties) {
    VkcResult r = vkc_properties_set(NULL, "displacement", "0.3");
    if (r != VKC_ERROR_INVALID_ARGUMENT || strstr(vkc_last_error(), "NULL") == NULL) {
        fprintf(stderr, "host: a NULL properties gave %d: %s\n", (int)r, vkc_last_error());
        return 1;
    }
    r = vkc_properties_set(properties, "no_such_key", "1");
    if (r != VKC_ERROR_BAD_INPUT || strstr(vkc_last_error(), "no_such_key") == NULL) {
        fprintf(stderr, "host: an unknown key gave %d: %s\n", (int)r, vkc_last_error());
        return 1;
    }
    r = vkc_render_rgba8(properties, NULL, NULL, 0);
    if (r != VKC_ERROR_INVALID_ARGUMENT) {
        fprintf(stderr, "host: NULL options gave %d\n", (int)r);
        return 1;
    }
    /* Reading a property back: too small a buffer is refused with the length it needs. */
    char value[64];
    size_t length = 0;
    r = vkc_properties_get(properties, "displacement", value, 2, &length);
    if (r != VKC_ERROR_INVALID_ARGUMENT || length < 2) {
        fprintf(stderr, "host: a 2-byte buffer gave %d, length %zu\n", (int)r, length);
        return 1;
    }
    if ((r = vkc_properties_set(properties, "displacement", "0.25")) != VKC_SUCCESS ||
        (r = vkc_properties_get(properties, "displacement", value, sizeof value, &length)) !=
            VKC_SUCCESS ||
        strtod(value, NULL) != 0.25 || length != strlen(value)) {
        fprintf(stderr, "host: displacement read back as '%s' (%d)\n", value, (int)r);
        return 1;
    }
    /* Properties from a preset's TOML text, over seed's values; a bad line names its origin. */
    VkcProperties *from_toml = NULL;
    r = vkc_properties_from_toml("displacement = 0.35\nseed = 7\n", "inline.toml", &from_toml);
    if (r != VKC_SUCCESS ||
        vkc_properties_get(from_toml, "seed", value, sizeof value, &length) != VKC_SUCCESS ||
        strcmp(value, "7") != 0) {
        fprintf(stderr, "host: TOML properties gave %d: %s\n", (int)r, vkc_last_error());
        vkc_properties_destroy(from_toml);
        return 1;
    }
    vkc_properties_destroy(from_toml);
    from_toml = NULL;
    r = vkc_properties_from_toml("displacement = -2\n", "inline.toml", &from_toml);
    if (r != VKC_ERROR_BAD_INPUT || strstr(vkc_last_error(), "inline.toml") == NULL ||
        from_toml != NULL) {
        fprintf(stderr, "host: a bad TOML value gave %d: %s\n", (int)r, vkc_last_error());
        return 1;
    }
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 5) {
        fprintf(stderr, "usage: host OUT.rgba PRESET WIDTH HEIGHT [KEY=VALUE...]\n");
        return 2;
    }
    if (vkc_version() != VKC_VERSION) {
        fprintf(stderr, "host: header %u, library %u\n", (unsigned)VKC_VERSION, vkc_version());
        return 1;
    }
    VkcProperties *properties = NULL;
    VkcResult r = vkc_properties_create(argv[2], &properties);
    if (r != VKC_SUCCESS) {
        return fail("vkc_properties_create", r);
    }
    int status = check_errors(properties);
    for (int i = 5; status == 0 && i < argc; ++i) {
        char *eq = strchr(argv[i], '=');
        if (eq == NULL) {
            fprintf(stderr, "host: %s is not KEY=VALUE\n", argv[i]);
            status = 2;
            break;
        }
        *eq = '\0';
        r = vkc_properties_set(properties, argv[i], eq + 1);
        if (r != VKC_SUCCESS) {
            status = fail("vkc_properties_set", r);
        }
    }
    VkcHeadlessOptions options;
    if (status == 0 && (r = vkc_headless_options_default(&options)) != VKC_SUCCESS) {
        status = fail("vkc_headless_options_default", r);
    }
    unsigned char *pixels = NULL;
    size_t size = 0;
    if (status == 0) {
        options.width = (uint32_t)strtoul(argv[3], NULL, 10);
        options.height = (uint32_t)strtoul(argv[4], NULL, 10);
        options.validation = 1;
        size = (size_t)options.width * options.height * 4;
        pixels = malloc(size);
        if (pixels == NULL) {
            fprintf(stderr, "host: out of memory\n");
            status = 1;
        }
    }
    if (status == 0 && (r = vkc_render_rgba8(properties, &options, pixels, size)) != VKC_SUCCESS) {
        status = fail("vkc_render_rgba8", r);
    }
    if (status == 0) {
        FILE *file = fopen(argv[1], "wb");
        uint32_t header[2] = {options.width, options.height};
        if (file == NULL || fwrite(header, sizeof header, 1, file) != 1 ||
            fwrite(pixels, size, 1, file) != 1 || fclose(file) != 0) {
            fprintf(stderr, "host: cannot write %s\n", argv[1]);
            status = 1;
        }
    }
    free(pixels);
    vkc_properties_destroy(properties);
    return status;
}
