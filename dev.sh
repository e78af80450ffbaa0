#!/usr/bin/env bash
# vkcrystal's two entry points on a fresh Debian/Ubuntu machine:
#   ./dev.sh render [ARGS...]   install what is missing, build, render (default: crystal.png)
#   ./dev.sh view [ARGS...]     install what is missing, build, open the viewer
#   ./dev.sh test               install what is missing, run the whole test suite on lavapipe
#                               (the crate and the C API in capi/)
#                               (the viewer's tests start their own Xvfb; the export tests
#                               use the Khronos glTF validator, installed with npm)
#   ./dev.sh spirv              recompile shaders/ and refresh the committed shaders/spirv/
#                               (what crates depending on vkcrystal build with)
# Each installs the Vulkan loader, Mesa's lavapipe, the validation layers, the glslang /
# shaderc libraries and libwebp with apt-get when they are missing (as root, or through sudo).
set -euo pipefail
cd "$(dirname "$0")"

# This repository compiles shaders/ with shaderc (Debian's libshaderc, linked as
# .cargo/config.toml says); crates that depend on vkcrystal use the committed SPIR-V.
FEATURES=(--features shader-compiler)
# The tests also build the fault points (inert unless VKCRYSTAL_FAIL_AT is set): one build
# serves the fault-injection sweep and every other test, the C API's (capi/) included.
TEST_FEATURES=(--workspace --features vkcrystal/shader-compiler,vkcrystal/fault-injection)

PACKAGES=(libvulkan1 mesa-vulkan-drivers vulkan-validationlayers libshaderc-dev glslang-dev
  spirv-tools)
# The turntables' WebP encoder links the system's libwebp when pkg-config finds it (without
# it, libwebp is compiled from source twice, about a minute of a clean build).
PACKAGES+=(libwebp-dev pkg-config)
# The viewer (and its tests, under Xvfb) also needs X11's client libraries.
VIEWER_PACKAGES=(xvfb libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0)
# The batch tests run four shards at once under GNU parallel; the C API's tests compile a C
# host (C11) and the header as C++17 against Vulkan's headers.
TEST_PACKAGES=(parallel gcc g++ libvulkan-dev)
# The capture tests write RenderDoc captures (librenderdoc: the library and its Vulkan layer)
# and read them back with RenderDoc's Python module (python3-renderdoc, for Debian's python3).
# The UI (renderdoc) is not needed: it pulls in Qt.
TEST_PACKAGES+=(librenderdoc python3-renderdoc)
# The export tests check every .glb with the Khronos glTF validator (npm package, run by
# Node.js), installed into target/npm.
GLTF_VALIDATOR=gltf-validator@2.0.0-dev.3.10

install_missing() {
  local missing=()
  for p in "${PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "dev.sh: installing ${missing[*]}" >&2
    local sudo=()
    [ "$(id -u)" -eq 0 ] || sudo=(sudo)
    "${sudo[@]}" apt-get update -q
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
  if ! command -v cargo >/dev/null; then
    echo "dev.sh: cargo not found: install a Rust toolchain (1.85 or newer) with rustup" >&2
    exit 1
  fi
}

install_gltf_validator() {
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    install_missing nodejs npm
  fi
  if [ ! -f target/npm/node_modules/gltf-validator/package.json ]; then
    echo "dev.sh: installing $GLTF_VALIDATOR into target/npm" >&2
    npm install --silent --no-save --no-audit --no-fund --prefix target/npm "$GLTF_VALIDATOR"
  fi
}

lavapipe_env() {
  # Tests and golden images are made on Mesa's lavapipe: select it unless told otherwise.
  local icd="/usr/share/vulkan/icd.d/lvp_icd.$(uname -m).json"
  if [ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ] && [ -f "$icd" ]; then
    export VK_DRIVER_FILES="$icd"
  fi
  export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
}

cmd="${1:-}"
[ $# -gt 0 ] && shift
case "$cmd" in
  render)
    install_missing
    cargo run --release --quiet "${FEATURES[@]}" -- render "$@"
    ;;
  view)
    install_missing "${VIEWER_PACKAGES[@]}"
    cargo run --release --quiet "${FEATURES[@]}" -- view "$@"
    ;;
  test)
    install_missing "${VIEWER_PACKAGES[@]}" "${TEST_PACKAGES[@]}"
    install_gltf_validator
    lavapipe_env
    cargo test --no-fail-fast "${TEST_FEATURES[@]}" "$@"
    ;;
  spirv)
    install_missing
    VKCRYSTAL_BLESS=1 cargo test --quiet "${FEATURES[@]}" --test suite spirv::
    git status --short shaders/spirv
    ;;
  *)
    echo "usage: ./dev.sh render [ARGS...] | ./dev.sh view [ARGS...] | ./dev.sh test | ./dev.sh spirv" >&2
    exit 2
    ;;
esac
