#!/usr/bin/env bash
# Memory check of the FMU's C API (`make check-memory`, part of `make test`):
# the harness-less test tests/memory.rs, built by `cargo test --release`, is
# run natively and under valgrind (memcheck, full leak check):
#   - natively: MEMORY_INSTANCES instantiate/free pairs (10 000) and
#     MEMORY_NATIVE_CYCLES full life cycles (10 000);
#   - under valgrind: 10 000 instantiate/free pairs and MEMORY_VALGRIND_CYCLES
#     full life cycles (1 000; about 25 ms each under valgrind), each with
#     FMU states got, overwritten, serialized, deserialized, restored, one
#     freed by fmi2FreeFMUstate and the others by fmi2FreeInstance; each
#     cycle also runs one Model Exchange life cycle (event iteration, Euler
#     steps through fmi2SetContinuousStates/fmi2GetDerivatives, the 16x16
#     Jacobian by directional derivatives, FMU states, refused calls, every
#     fourth instance freed in Continuous-Time Mode with live states), plus
#     the error paths (instances freed mid-initialization and in state Error
#     with live states);
#   - a self-test: one instance leaked on purpose must be reported as
#     definitely lost, or the check itself is broken.
# Fails on any definitely lost byte, any valgrind error, or any unexpected
# FMI status. Writes target/reliability/memory.json for tools/reliability.py.
# Then the controller FMU's C-API tests and the plant's FMI 3.0 C-API tests run
# under valgrind the same way (below).
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
instances="${MEMORY_INSTANCES:-10000}"
native_cycles="${MEMORY_NATIVE_CYCLES:-10000}"
vg_cycles="${MEMORY_VALGRIND_CYCLES:-1000}"
out_dir="$root/target/reliability"
mkdir -p "$out_dir"

if ! command -v valgrind >/dev/null 2>&1; then
    echo "check_memory: valgrind is not installed (apt-get install valgrind)" >&2
    exit 2
fi

# The test binary cargo built (or builds now) for `cargo test --release --test memory`.
bin="$(cargo test --release --test memory --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "memory" and m.get("executable"):
        print(m["executable"])')"
if [ ! -x "$bin" ]; then
    echo "check_memory: could not build tests/memory.rs" >&2
    exit 1
fi

now_ms() { echo $(( $(date +%s%N) / 1000000 )); }

echo "check_memory: native, $instances instantiate/free + $native_cycles life cycles"
t0=$(now_ms)
MEMORY_INSTANCES="$instances" MEMORY_CYCLES="$native_cycles" "$bin" | tee "$out_dir/memory_native.log"
native_ms=$(( $(now_ms) - t0 ))

vg=(valgrind --leak-check=full --show-leak-kinds=all --errors-for-leak-kinds=definite
    --error-exitcode=1)
log="$out_dir/memory_valgrind.log"
echo "check_memory: valgrind, $instances instantiate/free + $vg_cycles life cycles"
t0=$(now_ms)
status=0
MEMORY_INSTANCES="$instances" MEMORY_CYCLES="$vg_cycles" "${vg[@]}" --log-file="$log" "$bin" \
    >"$out_dir/memory_valgrind.out" || status=$?
vg_ms=$(( $(now_ms) - t0 ))
cat "$out_dir/memory_valgrind.out"

selftest="$out_dir/memory_selftest.log"
MEMORY_LEAK_ON_PURPOSE=1 MEMORY_INSTANCES=0 MEMORY_CYCLES=1 "${vg[@]}" --log-file="$selftest" \
    "$bin" >/dev/null || true

python3 - "$log" "$selftest" "$out_dir/memory.json" "$status" "$instances" "$vg_cycles" \
    "$native_cycles" "$vg_ms" "$native_ms" "$(valgrind --version)" <<'PY'
import json, re, sys
log, selftest, out, status, instances, vg_cycles, native_cycles, vg_ms, native_ms, version = sys.argv[1:]

def summary(path):
    text = re.sub(r"^==\d+== ?", "", open(path).read(), flags=re.M)
    def bytes_blocks(kind):
        m = re.search(rf"{kind}: ([\d,]+) bytes in ([\d,]+) blocks", text)
        if m:
            return [int(m.group(1).replace(",", "")), int(m.group(2).replace(",", ""))]
        # With nothing left at exit valgrind prints no LEAK SUMMARY.
        return [0, 0] if "All heap blocks were freed" in text else None
    heap = re.search(r"total heap usage: ([\d,]+) allocs, ([\d,]+) frees, ([\d,]+) bytes", text)
    errors = re.search(r"ERROR SUMMARY: ([\d,]+) errors", text)
    return {
        "definitely_lost": bytes_blocks("definitely lost"),
        "indirectly_lost": bytes_blocks("indirectly lost"),
        "possibly_lost": bytes_blocks("possibly lost"),
        "still_reachable": bytes_blocks("still reachable"),
        "allocs": int(heap.group(1).replace(",", "")) if heap else None,
        "frees": int(heap.group(2).replace(",", "")) if heap else None,
        "bytes_allocated": int(heap.group(3).replace(",", "")) if heap else None,
        "errors": int(errors.group(1).replace(",", "")) if errors else None,
    }

run, selftest = summary(log), summary(selftest)
result = {
    "valgrind": version,
    "instances": int(instances),
    "valgrind_life_cycles": int(vg_cycles),
    "native_life_cycles": int(native_cycles),
    "valgrind_seconds": int(vg_ms) / 1000,
    "native_seconds": int(native_ms) / 1000,
    "exit_status": int(status),
    **run,
    "selftest_definitely_lost": selftest["definitely_lost"],
}
ok = (
    result["exit_status"] == 0
    and run["definitely_lost"] == [0, 0]
    and run["errors"] == 0
    and (selftest["definitely_lost"] or [0])[0] > 0
)
result["passed"] = ok
json.dump(result, open(out, "w"), indent=2)
open(out, "a").write("\n")
for k in ("definitely_lost", "indirectly_lost", "possibly_lost", "still_reachable"):
    b = run[k]
    print(f"  {k.replace('_', ' ')}: " + (f"{b[0]} bytes in {b[1]} blocks" if b else "not reported"))
print(f"  heap: {run['allocs']} allocs, {run['frees']} frees; valgrind errors: {run['errors']}")
print(f"  self-test (one instance leaked on purpose): definitely lost {selftest['definitely_lost']}")
if not ok:
    print(f"check_memory: FAILED (see {log})")
    sys.exit(1)
print(f"check_memory: OK in {int(vg_ms) / 1000:.1f} s under valgrind; wrote {out}")
PY

# The controller FMU (amc_rov_pid): its C-API tests (controller/tests/c_api.rs:
# every call through the dlopen'ed libamc_rov_pid.so, FMU states, corrupt
# states, bad waypoints, 6 000 random calls) under the same valgrind options.
# valgrind's exit status is 1 on any error or definitely lost byte, else the
# test binary's own (0 only if every test passed).
ctl_bin="$(cargo test --release -p amc_rov_pid --test c_api --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if (m.get("reason") == "compiler-artifact" and m["target"]["name"] == "c_api"
            and "amc_rov_pid" in m["package_id"] and m.get("executable")):
        print(m["executable"])')"
if [ ! -x "$ctl_bin" ]; then
    echo "check_memory: could not build controller/tests/c_api.rs" >&2
    exit 1
fi
ctl_log="$out_dir/memory_controller_valgrind.log"
echo "check_memory: valgrind, the controller's C-API tests"
t0=$(now_ms)
ctl_status=0
"${vg[@]}" --log-file="$ctl_log" "$ctl_bin" --test-threads=1 -q \
    >"$out_dir/memory_controller.out" 2>&1 || ctl_status=$?
ctl_ms=$(( $(now_ms) - t0 ))
sed -n 's/^==[0-9]*== *//; /definitely lost:\|indirectly lost:\|possibly lost:\|ERROR SUMMARY\|All heap blocks were freed/p' \
    "$ctl_log" | sed 's/^/  /'
if [ "$ctl_status" -ne 0 ]; then
    cat "$out_dir/memory_controller.out"
    echo "check_memory: controller FAILED (status $ctl_status; see $ctl_log)"
    exit 1
fi
echo "check_memory: controller OK in $(( ctl_ms / 1000 )) s under valgrind"

# The plant's FMI 3.0 API (tests/fmi3_c_api.rs: Co-Simulation and Model
# Exchange life cycles through the dlopen'ed libamc_rov_iv.so, FMU states
# got, restored, serialized, deserialized and freed, every bit flip of a
# serialized state refused, NULL pointers, refused instantiations) under the
# same valgrind options.
fmi3_bin="$(cargo test --release --test fmi3_c_api --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if (m.get("reason") == "compiler-artifact" and m["target"]["name"] == "fmi3_c_api"
            and m.get("executable")):
        print(m["executable"])')"
if [ ! -x "$fmi3_bin" ]; then
    echo "check_memory: could not build tests/fmi3_c_api.rs" >&2
    exit 1
fi
fmi3_log="$out_dir/memory_fmi3_valgrind.log"
echo "check_memory: valgrind, the plant's FMI 3.0 C-API tests"
t0=$(now_ms)
fmi3_status=0
"${vg[@]}" --log-file="$fmi3_log" "$fmi3_bin" --test-threads=1 -q \
    >"$out_dir/memory_fmi3.out" 2>&1 || fmi3_status=$?
fmi3_ms=$(( $(now_ms) - t0 ))
sed -n 's/^==[0-9]*== *//; /definitely lost:\|indirectly lost:\|possibly lost:\|ERROR SUMMARY\|All heap blocks were freed/p' \
    "$fmi3_log" | sed 's/^/  /'
if [ "$fmi3_status" -ne 0 ]; then
    cat "$out_dir/memory_fmi3.out"
    echo "check_memory: FMI 3.0 FAILED (status $fmi3_status; see $fmi3_log)"
    exit 1
fi
echo "check_memory: FMI 3.0 OK in $(( fmi3_ms / 1000 )) s under valgrind"

# --- Tether FMU (issue 14; docs/tether.md) ---
# The tether FMU (amc_rov_tether): its C-API tests (tether/tests/c_api.rs:
# every call through the dlopen'ed libamc_rov_tether.so, FMU states got,
# restored, serialized and deserialized across instances, corrupt and
# truncated states, bad parameters, 3 000 random calls) under the same
# valgrind options; the seabed test is skipped here (physics, 3 000 steps:
# minutes under valgrind, no further calls of the API).
tether_bin="$(cargo test --release -p amc_rov_tether --test c_api --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if (m.get("reason") == "compiler-artifact" and m["target"]["name"] == "c_api"
            and "amc_rov_tether" in m["package_id"] and m.get("executable")):
        print(m["executable"])')"
if [ ! -x "$tether_bin" ]; then
    echo "check_memory: could not build tether/tests/c_api.rs" >&2
    exit 1
fi
tether_log="$out_dir/memory_tether_valgrind.log"
echo "check_memory: valgrind, the tether's C-API tests"
t0=$(now_ms)
tether_status=0
"${vg[@]}" --log-file="$tether_log" "$tether_bin" --test-threads=1 -q --skip the_seabed_holds \
    >"$out_dir/memory_tether.out" 2>&1 || tether_status=$?
tether_ms=$(( $(now_ms) - t0 ))
sed -n 's/^==[0-9]*== *//; /definitely lost:\|indirectly lost:\|possibly lost:\|ERROR SUMMARY\|All heap blocks were freed/p' \
    "$tether_log" | sed 's/^/  /'
if [ "$tether_status" -ne 0 ]; then
    cat "$out_dir/memory_tether.out"
    echo "check_memory: tether FAILED (status $tether_status; see $tether_log)"
    exit 1
fi
echo "check_memory: tether OK in $(( tether_ms / 1000 )) s under valgrind"

# --- Sensors FMU (issue 13) ---------------------------------------------------
# The sensor FMU (amc_rov_sensors): its C-API tests (sensors/tests/c_api.rs:
# life cycles through the dlopen'ed libamc_rov_sensors.so, FMU states got,
# restored, serialized, deserialized and freed, every bit flip of a state
# refused, forged states, NULL pointers, random call sequences) under the
# same valgrind options.
sen_bin="$(cargo test --release -p amc_rov_sensors --test c_api --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if (m.get("reason") == "compiler-artifact" and m["target"]["name"] == "c_api"
            and m.get("executable") and "amc_rov_sensors" in m["package_id"]):
        print(m["executable"])')"
if [ ! -x "$sen_bin" ]; then
    echo "check_memory: could not build sensors/tests/c_api.rs" >&2
    exit 1
fi
sen_log="$out_dir/memory_sensors_valgrind.log"
echo "check_memory: valgrind, the sensor FMU's C-API tests"
t0=$(now_ms)
sen_status=0
"${vg[@]}" --log-file="$sen_log" "$sen_bin" --test-threads=1 -q \
    >"$out_dir/memory_sensors.out" 2>&1 || sen_status=$?
sen_ms=$(( $(now_ms) - t0 ))
sed -n 's/^==[0-9]*== *//; /definitely lost:\|indirectly lost:\|possibly lost:\|ERROR SUMMARY\|All heap blocks were freed/p' \
    "$sen_log" | sed 's/^/  /'
if [ "$sen_status" -ne 0 ]; then
    cat "$out_dir/memory_sensors.out"
    echo "check_memory: sensors FAILED (status $sen_status; see $sen_log)"
    exit 1
fi
echo "check_memory: sensors OK in $(( sen_ms / 1000 )) s under valgrind"
# --- end Sensors FMU -----------------------------------------------------------

# --- Navigation FMU (issue 13) ----------------------------------------------
# The navigation FMU (amc_rov_nav): its C-API tests (nav/tests/c_api.rs: life
# cycles through the dlopen'ed libamc_rov_nav.so, FMU states got, restored,
# serialized into another instance, every bit flip of a serialized state
# refused, forged states, NULL pointers, 6 000 random calls) under the same
# valgrind options.
nav_bin="$(cargo test --release -p amc_rov_nav --test c_api --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if (m.get("reason") == "compiler-artifact" and m["target"]["name"] == "c_api"
            and m["package_id"].find("amc_rov_nav") >= 0 and m.get("executable")):
        print(m["executable"])')"
if [ ! -x "$nav_bin" ]; then
    echo "check_memory: could not build nav/tests/c_api.rs" >&2
    exit 1
fi
nav_log="$out_dir/memory_nav_valgrind.log"
echo "check_memory: valgrind, the navigation FMU's C-API tests"
t0=$(now_ms)
nav_status=0
"${vg[@]}" --log-file="$nav_log" "$nav_bin" --test-threads=1 -q \
    >"$out_dir/memory_nav.out" 2>&1 || nav_status=$?
nav_ms=$(( $(now_ms) - t0 ))
sed -n 's/^==[0-9]*== *//; /definitely lost:\|indirectly lost:\|possibly lost:\|ERROR SUMMARY\|All heap blocks were freed/p' \
    "$nav_log" | sed 's/^/  /'
if [ "$nav_status" -ne 0 ]; then
    cat "$out_dir/memory_nav.out"
    echo "check_memory: navigation FMU FAILED (status $nav_status; see $nav_log)"
    exit 1
fi
echo "check_memory: navigation FMU OK in $(( nav_ms / 1000 )) s under valgrind"
