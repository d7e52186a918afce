#!/usr/bin/env bash
# The cross toolchains of the FMUs' extra platforms (docs/platforms.md).
#   toolchain.sh available   print the Rust targets whose toolchain (rustup
#                            target, linker, strip, test runner) is installed
#   toolchain.sh missing     print, per missing target, what is missing
#   toolchain.sh install     install everything (Debian: apt-get, as root or
#                            with sudo; rustup target add)
# CROSS_SKIP="TARGET …" treats those targets as missing (a quicker local
# `make test`, and how the skip path itself is tried).
set -euo pipefail

# Rust target, the tools it needs on PATH, the Debian packages providing them.
targets=(x86_64-pc-windows-gnu aarch64-unknown-linux-gnu)
tools_x86_64_pc_windows_gnu="x86_64-w64-mingw32-gcc x86_64-w64-mingw32-strip wine"
tools_aarch64_unknown_linux_gnu="aarch64-linux-gnu-gcc aarch64-linux-gnu-strip qemu-aarch64-static"
packages="gcc-mingw-w64-x86-64 gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user-static wine"

installed_targets() { rustup target list --installed 2>/dev/null || true; }

# What target $1 lacks, space-separated (empty when complete).
lacks() {
    local target="$1" var="tools_${1//-/_}" missing=()
    if [[ " ${CROSS_SKIP:-} " == *" $target "* ]]; then
        echo "(skipped by CROSS_SKIP)"
        return
    fi
    installed_targets | grep -qx "$target" || missing+=("rustup target $target")
    for tool in ${!var}; do
        command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
    done
    if [ "$target" = aarch64-unknown-linux-gnu ] && [ ! -e /usr/aarch64-linux-gnu/lib/libc.so.6 ]; then
        missing+=("/usr/aarch64-linux-gnu (libc6-dev-arm64-cross)")
    fi
    echo "${missing[*]:-}"
}

case "${1:-}" in
available)
    for t in "${targets[@]}"; do [ -z "$(lacks "$t")" ] && echo "$t"; done
    true
    ;;
missing)
    for t in "${targets[@]}"; do
        m="$(lacks "$t")"
        case "$m" in
        "") ;;
        "(skipped"*) echo "$t: $m" ;;
        *) echo "$t: missing $m" ;;
        esac
    done
    true
    ;;
install)
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -q
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends $packages
    rustup target add "${targets[@]}"
    ;;
*)
    echo "usage: $0 available|missing|install" >&2
    exit 2
    ;;
esac
