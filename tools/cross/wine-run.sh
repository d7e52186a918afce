#!/usr/bin/env bash
# Cargo's runner for x86_64-pc-windows-gnu (.cargo/config.toml): runs a
# cross-compiled Windows program under Wine.
#   - builds the test-only ProcessPrng shim (processprng_shim.c) once into
#     target/cross/shim/bcryptprimitives.dll and copies it beside the program,
#     where the Windows loader looks first for the program's and the FMU
#     DLL's imports (Wine 8.0 has no bcryptprimitives.dll);
#   - uses a Wine prefix of its own under target/cross/wineprefix (created on
#     first use, ~20 s), so nothing in ~/.wine is touched;
#   - silences Wine's own diagnostics (WINEDEBUG=-all).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
case "$target" in /*) ;; *) target="$root/$target" ;; esac
prog="$1"
shift

shim_dir="$target/cross/shim"
shim="$shim_dir/bcryptprimitives.dll"
if [ ! -f "$shim" ] || [ "$here/processprng_shim.c" -nt "$shim" ]; then
    mkdir -p "$shim_dir"
    x86_64-w64-mingw32-gcc -O2 -shared -s -o "$shim.tmp" "$here/processprng_shim.c" -ladvapi32
    mv "$shim.tmp" "$shim"
fi
prog_dir="$(cd "$(dirname "$prog")" && pwd)"
cmp -s "$shim" "$prog_dir/bcryptprimitives.dll" 2>/dev/null || cp "$shim" "$prog_dir/bcryptprimitives.dll"

export WINEPREFIX="${WINEPREFIX:-$target/cross/wineprefix}"
export WINEDEBUG="${WINEDEBUG:--all}"
export WINEDLLOVERRIDES="${WINEDLLOVERRIDES:-mscoree,mshtml=;bcryptprimitives=n}"
if [ ! -f "$WINEPREFIX/system.reg" ]; then
    mkdir -p "$WINEPREFIX"
    wineboot --init >/dev/null 2>&1 || true
fi
exec wine "$prog" "$@"
