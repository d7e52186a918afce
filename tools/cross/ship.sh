#!/usr/bin/env bash
# The shipped binaries of one FMU crate, one per platform (`make fmu`):
#   ship.sh PACKAGE
# For x86_64-linux (built by the Makefile's `cargo build --release`) and for
# each cross target whose toolchain is installed (toolchain.sh available),
# builds the release cdylib, copies it to target/ship/<platform>/ and strips
# its symbol table there (the fmi2* exports stay: they are the dynamic symbol
# table / PE export table, which strip keeps). Prints the packager's
# arguments, `--lib <platform>=<path> …`. The C-API tests of the cross
# platforms (tools/cross/test.sh) load these very files.
# A platform without its toolchain is left out with a warning, or is an error
# when CROSS_REQUIRED=1 (CI).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
package="$1"
target_dir="${CARGO_TARGET_DIR:-target}"
ship="$target_dir/ship"
available="$(bash tools/cross/toolchain.sh available)"

# Rust target, platform (FMI 3.0 tuple), strip tool, library file name. The
# DLL is stripped by its linker (.cargo/config.toml): binutils' strip would
# put the time of stripping into its PE header.
rows=(
    "x86_64-unknown-linux-gnu x86_64-linux strip lib$package.so"
    "x86_64-pc-windows-gnu x86_64-windows true $package.dll"
    "aarch64-unknown-linux-gnu aarch64-linux aarch64-linux-gnu-strip lib$package.so"
)
args=()
skipped=()
for row in "${rows[@]}"; do
    read -r target platform strip file <<<"$row"
    if [ "$target" = x86_64-unknown-linux-gnu ]; then
        built="$target_dir/release/$file"
    elif grep -qx "$target" <<<"$available"; then
        t0="$(date +%s)"
        nice cargo build --release --quiet -p "$package" --lib --target "$target" >&2
        echo "ship: $package for $target built in $(( $(date +%s) - t0 )) s" >&2
        built="$target_dir/$target/release/$file"
    else
        if [ "${CROSS_REQUIRED:-0}" = 1 ]; then
            echo "ship: no $platform binary in the $package FMU: the $target toolchain is" \
                "missing, and CROSS_REQUIRED=1 requires every platform" >&2
            exit 1
        fi
        skipped+=("$platform")
        continue
    fi
    mkdir -p "$ship/$platform"
    out="$ship/$platform/$file"
    cp "$built" "$out.tmp"
    "$strip" --strip-all "$out.tmp"
    mv "$out.tmp" "$out"
    args+=("--lib" "$platform=$out")
done
if [ ${#skipped[@]} -gt 0 ]; then
    echo "ship: $package without ${skipped[*]} (toolchain not installed; to add them: bash tools/cross/toolchain.sh install)" >&2
fi
echo "${args[@]}"
