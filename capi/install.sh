#!/usr/bin/env bash
# Installs vkcrystal's C library: the header, libvkcrystal_capi.a and .so, and vkcrystal.pc.
#   cargo build --release -p vkcrystal-capi
#   capi/install.sh PREFIX [LIBRARY_DIR]
# LIBRARY_DIR is where cargo left the libraries (default: target/release). Afterwards
#   cc host.c $(PKG_CONFIG_PATH=PREFIX/lib/pkgconfig pkg-config --cflags --libs vkcrystal)
# links the shared library (add --static to pkg-config and -static-libgcc, or pass the .a,
# for the static one).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ $# -lt 1 ] || [ $# -gt 2 ]; then
  echo "usage: capi/install.sh PREFIX [LIBRARY_DIR]" >&2
  exit 2
fi
prefix="$1"
libs="${2:-$here/../target/release}"
for f in libvkcrystal_capi.a libvkcrystal_capi.so; do
  if [ ! -f "$libs/$f" ]; then
    echo "capi/install.sh: $libs/$f is missing: build it with cargo build --release -p vkcrystal-capi" >&2
    exit 1
  fi
done
version="$(sed -n 's/^version = "\(.*\)"/\1/p' "$here/Cargo.toml" | head -1)"
install -Dm644 "$here/include/vkcrystal.h" "$prefix/include/vkcrystal.h"
install -Dm644 "$libs/libvkcrystal_capi.a" "$prefix/lib/libvkcrystal_capi.a"
# The shared library under its full version, its SONAME (libvkcrystal_capi.so.0) and the
# development name as links to it.
install -Dm755 "$libs/libvkcrystal_capi.so" "$prefix/lib/libvkcrystal_capi.so.$version"
ln -sfn "libvkcrystal_capi.so.$version" "$prefix/lib/libvkcrystal_capi.so.0"
ln -sfn "libvkcrystal_capi.so.0" "$prefix/lib/libvkcrystal_capi.so"
mkdir -p "$prefix/lib/pkgconfig"
sed -e "s|@PREFIX@|$prefix|" -e "s|@VERSION@|$version|" "$here/vkcrystal.pc.in" \
  > "$prefix/lib/pkgconfig/vkcrystal.pc.tmp"
mv "$prefix/lib/pkgconfig/vkcrystal.pc.tmp" "$prefix/lib/pkgconfig/vkcrystal.pc"
echo "$prefix/lib/pkgconfig/vkcrystal.pc"
