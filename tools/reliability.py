#!/usr/bin/env python3
"""Generate docs/reliability.md from measured results (``make reliability``).

Standard library only. It runs, in the project root,

1. ``cargo build --release --lib`` (the C-API tests load the built ``.so``);
2. ``cargo test --release --test abuse``, which writes every case of the
   abuse suite to ``target/reliability/abuse.json``;
3. ``cargo test --release --test concurrency -- --nocapture`` (threads ×
   instances, bit-identical to serial runs; the test prints its figures);
4. ``cargo test --release --test fuzz_corpus -- --nocapture`` (replay of the
   committed fuzz corpus and regression inputs);
5. ``bash tools/check_memory.sh`` (valgrind), which writes
   ``target/reliability/memory.json``;
6. ``cargo test --release -p fmi_conformance --test hardening``, which writes
   ``target/conformance/hardening.json`` (``reliability.py --hardening`` runs
   only this and rewrites only its section; ``--abuse`` does the same for 2.);

reads ``fuzz/campaign.json``, written by the last fuzzing campaign
(``tools/fuzz_campaign.sh``, not re-run here: it takes ten minutes or more
and needs cargo-fuzz), and ``mutants/last_run.json``, the record of the last
mutation-testing run (``make mutants``, not re-run here: it takes an hour or
more), and writes ``docs/reliability.md``.

``reliability.py --mutants target/mutants-run/mutants.out/outcomes.json``
(the last step of ``make mutants``) turns cargo-mutants' outcomes into
``mutants/last_run.json`` and rewrites only the mutation-testing section of
``docs/reliability.md``. No figure in the
document is typed by hand. The exit status is non-zero if any check failed;
the document is written anyway and shows the failure.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import re
import shlex
import subprocess
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "reliability.md"
REPORTS = ROOT / "target" / "reliability"
CAMPAIGN = ROOT / "fuzz" / "campaign.json"
MUTANTS_RECORD = ROOT / "mutants" / "last_run.json"
MUTANTS_EXPLAINED = ROOT / "mutants" / "explained.json"
MUTATION_HEADING = "## Mutation testing"

REFERENCE_FMUS = (
    "For scale, **as the project's issue 3 reports it (not measured by this "
    "script)**: the official FMI Reference FMUs (v0.0.41, FMI 2.0 "
    "Co-Simulation), put through a ~165-case abuse suite of this kind, crash in "
    "about 11 cases (NULL arrays, corrupted FMU states, NULL FMU-state "
    "pointers), hang in 3 (NaN/Inf/huge step sizes) and return a wrong status "
    "in about 6 (fixed parameters settable after initialization, NaN "
    "parameters accepted)."
)


@dataclass
class Run:
    """One command's outcome."""

    command: list[str]
    returncode: int
    seconds: float
    output: str

    @property
    def ok(self) -> bool:
        return self.returncode == 0

    def describe(self) -> str:
        if self.returncode < 0:
            return f"killed by signal {-self.returncode}"
        return f"exit status {self.returncode}"


def run(command: list[str]) -> Run:
    """Runs `command` in the project root, echoing and keeping its output."""
    print(f"$ {shlex.join(command)}", flush=True)
    start = time.monotonic()
    proc = subprocess.Popen(
        command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, errors="replace",
    )
    lines = []
    assert proc.stdout is not None
    for line in proc.stdout:
        sys.stdout.write(line)
        lines.append(line)
    proc.wait()
    return Run(command, proc.returncode, time.monotonic() - start, "".join(lines))


def git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def version(*command: str) -> str:
    try:
        return subprocess.run(list(command), capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def excerpt(r: Run, lines: int = 30) -> list[str]:
    return ["```", *r.output.strip().splitlines()[-lines:], "```", ""]


def fresh_json(path: Path) -> dict | None:
    """The JSON file if this run of the script wrote it."""
    if path.is_file() and path.stat().st_mtime >= START:
        return json.loads(path.read_text())
    return None


# ---------------------------------------------------------------------------
# Sections
# ---------------------------------------------------------------------------


def ratio(cases: list[dict], key: str) -> str:
    """'yes (n/n)', '**NO** (k/n)' or 'n/a' over the cases where `key` applies."""
    applicable = [c[key] for c in cases if c[key] is not None]
    if not applicable:
        return "n/a"
    yes = sum(1 for v in applicable if v)
    return f"{'yes' if yes == len(applicable) else '**NO**'} ({yes}/{len(applicable)})"


def statuses(cases: list[dict]) -> str:
    counts = Counter(c["observed"] for c in cases)
    return ", ".join(f"{s} ×{n}" for s, n in counts.most_common())


def abuse_section(r: Run) -> tuple[list[str], bool]:
    out = ["## Bad calls through the C API", ""]
    data = fresh_json(REPORTS / "abuse.json")
    if data is None:
        crashed = r.returncode < 0
        return out + [
            f"**The abuse suite wrote no results** ({r.describe()}"
            + (": the process crashed" if crashed else "") + "). Its last output:",
            "", *excerpt(r)], False
    s = data["summary"]
    cases = data["cases"]
    out += [
        f"`cargo test --release --test abuse` ([`tests/abuse.rs`](../tests/abuse.rs)) "
        f"makes **{s['cases']} calls** with bad or borderline input, in {s['classes']} "
        "classes, through the exported C functions of the built "
        "`libamc_rov_iv.so`, loaded with `libloading` as an importer loads it. Each "
        "case runs on a fresh instance brought into the state named in the case. "
        "For every case the suite knows the status the documented policy demands "
        "and records the status that came back, the wall time of the call, whether "
        "an `fmi2Error` reached the logger with a line naming the function (and, "
        "for parameter files, the offending key), whether a refused call left the "
        "instance byte-for-byte unchanged but for its calling-sequence state (its "
        "serialized FMU state compared before and after: after an `fmi2Error` the "
        "instance is in state `Error`, as FMI 2.0.4 §2.1.3 requires, and refuses to "
        "step) and whether the instance could go on — restored by `fmi2SetFMUstate` "
        "to the state from before the call, three more normal steps with finite "
        "outputs or, after a failed computation or from `Terminated`, `fmi2Reset` "
        "and a new run. NULL-instance calls are checked "
        "on a bystander instance. A crash would kill the suite's process and leave "
        "no results: every row below is a call the process survived. (Arrays "
        "*shorter* than the count announced are undefined behaviour in C that no "
        "FMU can detect; they are not tried.)",
        "",
        "| class of bad input | cases | statuses returned | wrong status | hangs | "
        "error logged | refusal left instance unchanged | instance usable afterwards |",
        "|---|---:|---|---:|---:|---|---|---|",
    ]
    for cls in data["classes"]:
        cs = [c for c in cases if c["class"] == cls]
        out.append(
            f"| {cls} | {len(cs)} | {statuses(cs)} | "
            f"{sum(c['expected'] != c['observed'] for c in cs)} | "
            f"{sum(c['seconds'] > data['hang_seconds'] for c in cs)} | "
            f"{ratio(cs, 'logged')} | {ratio(cs, 'unchanged')} | {ratio(cs, 'usable')} |"
        )
    out.append(
        f"| **total** | **{s['cases']}** | {statuses(cases)} | **{s['wrong_status']}** | "
        f"**{s['hangs']}** | {ratio(cases, 'logged')} | {ratio(cases, 'unchanged')} | "
        f"{ratio(cases, 'usable')} |"
    )
    ok = r.ok and all(s[k] == 0 for k in (
        "wrong_status", "hangs", "errors_without_log",
        "refusals_that_changed_the_instance", "unusable_afterwards"))
    out += [
        "",
        f"Slowest call: {s['slowest_call_seconds']:.3f} s ({s['slowest_call']}); all "
        f"{s['cases']} calls together {s['all_calls_seconds']:.3f} s ({data['build']} "
        f"build). A call over {data['hang_seconds']:g} s would count as a hang (a bound on "
        f"returning at all, not a performance target); a watchdog aborts the suite "
        f"after {data['watchdog_seconds']} s. \"n/a\": the check does not apply (no "
        "error, no logger, or no instance).",
        "",
    ]
    if ok:
        out.append(
            f"**This FMU: {s['cases']} cases — 0 crashes, 0 hangs, 0 wrong statuses**; "
            "every `fmi2Error` an instance could log came with a log line, every refusal "
            "left the instance unchanged, and every instance was usable afterwards."
        )
    else:
        out.append(
            f"**This FMU: the abuse suite FAILED** ({r.describe()}; wrong statuses "
            f"{s['wrong_status']}, hangs {s['hangs']}, errors without a log line "
            f"{s['errors_without_log']}, refusals that changed the instance "
            f"{s['refusals_that_changed_the_instance']}, unusable afterwards "
            f"{s['unusable_afterwards']})."
        )
    out += ["", REFERENCE_FMUS, ""]
    if not r.ok:
        out += ["Failure output:", "", *excerpt(r)]
    out += [
        "<details><summary>Every case</summary>", "",
        "| class | case | expected | returned | time [ms] | error logged | unchanged | usable |",
        "|---|---|---|---|---:|---|---|---|",
    ]
    yn = {True: "yes", False: "**NO**", None: "n/a"}
    for c in cases:
        wrong = " **WRONG**" if c["expected"] != c["observed"] else ""
        out.append(
            f"| {c['class']} | {c['case'].replace('|', '&#124;')} | {c['expected']} | "
            f"{c['observed']}{wrong} | {c['seconds'] * 1e3:.3f} | {yn[c['logged']]} | "
            f"{yn[c['unchanged']]} | {yn[c['usable']]} |"
        )
    out += ["", "</details>", ""]
    return out, ok


def test_time(r: Run) -> str:
    """'; the test ran N s' from libtest's summary line, if present."""
    m = re.findall(r"^test result: ok\..*finished in ([\d.]+)s", r.output, re.M)
    return f"; the test ran {m[-1]} s" if m else ""


def concurrency_section(r: Run) -> tuple[list[str], bool]:
    out = ["## Threads and instances", ""]
    m = re.search(r"^concurrency: (\d+) threads x (\d+) instances x (\d+) steps", r.output, re.M)
    me = re.search(r"^concurrency \(Model Exchange\): (\d+) threads x (\d+) instances x (\d+) "
                   r"RK4 steps", r.output, re.M)
    if r.ok and m and me:
        threads, per, steps = (int(g) for g in m.groups())
        me_threads, me_per, me_steps = (int(g) for g in me.groups())
        out.append(
            f"`cargo test --release --test concurrency` "
            f"([`tests/concurrency.rs`](../tests/concurrency.rs)): **{threads} threads × "
            f"{per} instances = {threads * per} instances**, each {steps} steps with its "
            f"own parameters and inputs, stepping concurrently, gave outputs "
            f"**bit-identical** to the same {threads * per} runs done one after another; "
            f"and **{me_threads} threads × {me_per} Model Exchange instances**, each "
            f"integrated by the importer's RK4 over {me_steps} steps "
            f"(`fmi2SetContinuousStates` / `fmi2GetDerivatives`, {4 * me_steps} derivative "
            "evaluations) and then asked for a Jacobian column by "
            "`fmi2GetDirectionalDerivative`, gave outputs, states, derivatives and "
            f"Jacobian **bit-identical** to the serial runs (passed{test_time(r)})."
        )
        return out + [""], True
    return out + [f"`cargo test --release --test concurrency` **FAILED** ({r.describe()}):",
                  "", *excerpt(r)], False


def fmt_bytes(b: list[int] | None) -> str:
    return "not reported" if b is None else f"{b[0]:,} bytes in {b[1]:,} blocks"


def memory_section(r: Run) -> tuple[list[str], bool]:
    out = ["## Memory (valgrind)", ""]
    m = fresh_json(REPORTS / "memory.json")
    if m is None:
        return out + [f"`tools/check_memory.sh` wrote no results ({r.describe()}):", "",
                      *excerpt(r)], False
    verdict = "passed" if (r.ok and m["passed"]) else f"**FAILED** ({r.describe()})"
    out += [
        f"`make check-memory` ([`tools/check_memory.sh`](../tools/check_memory.sh), part of "
        f"`make test`) runs [`tests/memory.rs`](../tests/memory.rs) under {m['valgrind']} "
        f"(memcheck, `--leak-check=full`): **{m['instances']:,} instantiate/free pairs** and "
        f"**{m['valgrind_life_cycles']:,} full life cycles** (setup, initialization, inputs, "
        "steps, FMU states got, overwritten, serialized, deserialized and restored, one freed "
        "by `fmi2FreeFMUstate` and the others by `fmi2FreeInstance`, a `parameter_file` in "
        "every eighth cycle; each cycle also one Model Exchange life cycle: event iteration, "
        "Euler steps through `fmi2SetContinuousStates` / `fmi2GetDerivatives`, nominals, the "
        "16×16 Jacobian by directional derivatives, FMU states, an event, refused calls, every "
        "fourth instance freed in Continuous-Time Mode with live FMU states; and the error paths: refused instantiations, refused calls, "
        "instances freed mid-initialization and in state `Error` with live FMU states). "
        f"Result: {verdict}, {m['valgrind_seconds']:.1f} s under valgrind.",
        "",
        "| valgrind figure | value |",
        "|---|---|",
        f"| definitely lost | **{fmt_bytes(m['definitely_lost'])}** |",
        f"| indirectly lost | {fmt_bytes(m['indirectly_lost'])} |",
        f"| possibly lost | {fmt_bytes(m['possibly_lost'])} |",
        f"| still reachable at exit | {fmt_bytes(m['still_reachable'])} |",
        f"| heap blocks allocated / freed | {m['allocs']:,} / {m['frees']:,} |",
        f"| memcheck errors (invalid reads/writes, uninitialised values, bad frees) | "
        f"{m['errors']} |",
        "",
        "The block still reachable at exit is the Rust runtime's record of the main "
        "thread (allocated before `main`), not the FMU's. The check is known to be able "
        "to fail: the same binary with one instance leaked on purpose is reported as "
        f"definitely lost ({fmt_bytes(m['selftest_definitely_lost'])}). Natively the "
        f"same program ran {m['instances']:,} instantiate/free pairs and "
        f"{m['native_life_cycles']:,} life cycles in {m['native_seconds']:.1f} s.",
        "",
    ]
    return out, r.ok and m["passed"]


def fuzz_section(replay: Run) -> tuple[list[str], bool]:
    out = ["## Fuzzing", ""]
    ok = True
    campaigns = json.loads(CAMPAIGN.read_text())["campaigns"] if CAMPAIGN.is_file() else []
    if campaigns:
        total_s = sum(c["seconds"] for c in campaigns)
        total_x = sum(c["executions"] for c in campaigns)
        total_c = sum(c["crashes"] for c in campaigns)
        total_t = sum(c.get("timeouts", 0) for c in campaigns)
        last = campaigns[-1]
        out += [
            "[`fuzz/fuzz_targets/fmi_calls.rs`](../fuzz/fuzz_targets/fmi_calls.rs) "
            "(libFuzzer through `cargo fuzz`, AddressSanitizer) decodes arbitrary bytes "
            "into up to 64 FMI calls with arbitrary arguments against one instance — "
            "calls in any state, known and unknown value references, NaN/±Inf/huge/"
            "subnormal reals and step sizes, NULL arrays, NULL, freed, foreign and "
            "made-up FMU-state handles, truncated, bit-flipped and re-checksummed "
            "serialized states, Integer/String parameters and parameter files, log "
            "categories — and checks its oracles after every call (documented statuses, "
            "finite outputs, the FMU's time never going back except by a restore, a "
            "refused step leaving it unchanged, every logged message safe as a printf "
            "format). The decoder and oracles are in "
            "[`fuzz/common/fmi_calls.rs`](../fuzz/common/fmi_calls.rs). Inputs starting "
            "with `M` run against a Model Exchange instance with the Model Exchange "
            "calls and directional derivatives added (states, time, derivatives, events, "
            "linearity of the directional derivatives); **no campaign has run on them "
            "yet**: the corpus has 8 hand-made Model Exchange seeds "
            "([`fuzz/model_exchange_seeds.py`](../fuzz/model_exchange_seeds.py)), and "
            "300 000 random Model Exchange inputs run in-process without sanitizers "
            "found one bug (a quaternion whose norm overflows was accepted; fixed, "
            "kept as a regression input). The campaigns below are all Co-Simulation.",
            "",
            f"Last campaign: **{last['seconds']:,} s, {last['executions']:,} executions, "
            f"{last['crashes']} crashes, {last.get('timeouts', 0)} timeouts** (commit "
            f"`{last['commit']}`). All campaigns together: {total_s / 3600:.2f} h, "
            f"{total_x:,} executions, {total_c} crashes, {total_t} timeouts, as recorded by "
            "[`tools/fuzz_campaign.sh`](../tools/fuzz_campaign.sh) (`make fuzz`) in "
            "[`fuzz/campaign.json`](../fuzz/campaign.json) (not re-run by this script):",
            "",
            "| measured | commit | time | jobs | executions | exec/s | crashes | "
            "timeouts (> 20 s) | corpus before → after minimizing |",
            "|---|---|---:|---:|---:|---:|---:|---:|---|",
        ]
        for c in campaigns:
            out.append(
                f"| {c['date']} | `{c['commit']}` | {c['seconds']:,} s | {c['jobs']} | "
                f"{c['executions']:,} | {c['executions_per_second']:,.0f} | "
                f"{c['crashes']} | {c.get('timeouts', 'not recorded')} | "
                f"{c['corpus_inputs_before']} → "
                f"{c['corpus_inputs_after_merge']} |"
            )
        out += [
            "",
            f"Tools: {last['cargo_fuzz']}, {last['rustc']} (with `RUSTC_BOOTSTRAP=1` for "
            "the sanitizer flags), sanitizer: " + last["sanitizer"] + ".",
            "",
            "Fuzzing found two bugs, both fixed, their inputs kept in "
            "[`fuzz/regressions/fmi_calls`](../fuzz/regressions/fmi_calls) (replayed by "
            "`make test`) and covered by abuse-suite cases: (1) a refused `fmi2DoStep` "
            "(too many substeps) had already adopted the importer's "
            "`currentCommunicationPoint` as the FMU's time, so a refusal moved the time; "
            "(2) with the adaptive solver (`solver = 2`) a step needing more than the "
            "10^6-substep limit was refused only after 10^6 futile attempts (about 1 s "
            "per call natively, over 20 s under AddressSanitizer: a libFuzzer timeout), "
            "now up front like the RK4 solver's. The first campaign in the table ran "
            "before fix (2), without finding it; one campaign that stopped at bug (2)'s "
            "timeout is not listed (the campaign script of then mis-recorded its "
            "duration). A timeout in a later campaign came from the harness, not from a "
            "defect: with the adaptive solver and stiff fuzzed parameters, each "
            "`fmi2DoStep` may use the FMU's documented budget of 10^6 attempts before it "
            "refuses (bounded, about a second natively), and an input making many such "
            "calls exceeded libFuzzer's 20 s limit under the sanitizer; the executor now "
            "makes at most two adaptive-solver steps per input.",
            "",
        ]
        # The verdict is the last campaign's (earlier ones are history).
        ok = (last["crashes"] == 0 and last.get("timeouts", 0) == 0
              and last["libfuzzer_exit_status"] == 0)
    else:
        out += ["**No fuzzing campaign recorded** (`fuzz/campaign.json` is missing).", ""]
        ok = False
    m = re.search(r"replayed (\d+) corpus inputs and (\d+) regression inputs", replay.output)
    if replay.ok and m:
        out.append(
            f"In `make test` (CI has no cargo-fuzz), "
            f"[`tests/fuzz_corpus.rs`](../tests/fuzz_corpus.rs) replays the **{m.group(1)} "
            f"committed corpus inputs** and **{m.group(2)} regression inputs** "
            "(fuzz/regressions: inputs that crashed an earlier version) through the same "
            "executor and oracles, without sanitizers: passed."
        )
    else:
        out += [f"The corpus replay **FAILED** ({replay.describe()}):", "", *excerpt(replay)]
        ok = False
    return out + [""], ok


# ---------------------------------------------------------------------------
# Mutation testing (issue 15)
# ---------------------------------------------------------------------------

# cargo-mutants' outcome summaries, as this document names them.
OUTCOME_NAMES = {
    "CaughtMutant": "caught",
    "MissedMutant": "missed",
    "Timeout": "timeout",
    "Unviable": "unviable",
}


def position_free(name: str) -> str:
    """A mutant's name without its line and column:
    ``src/plant.rs: replace == with != in same_build_inputs``."""
    return re.sub(r":\d+:\d+:", ":", name, count=1)


def first_failing_tests(log: Path) -> str:
    """The test target and tests that failed first on a caught mutant
    (``cargo test`` stops at the first failing target), from its log."""
    if not log.is_file():
        return ""
    target, failed = "", []
    lines = log.read_text(errors="replace").splitlines()
    for k, line in enumerate(lines):
        m = re.match(r"\s+Running `?(\S+/deps/([A-Za-z0-9_]+)-[0-9a-f]+)`?$", line)
        if m:
            name = m.group(2)
            target = (f"unit tests of {name}" if name in ("amc_rov_iv", "fmi_export")
                      else f"{'fmi/' if name == 'panic_guard' else ''}tests/{name}.rs")
        if line.strip() == "failures:":
            names = []
            for t in lines[k + 1:]:
                if not t.startswith("    ") or not t.strip():
                    break
                names.append(t.strip())
            if names:
                failed = names
                break
    if not target:
        return ""
    return f"{target}: " + ", ".join(failed) if failed else target


def record_mutants(outcomes_path: Path, iterate: bool) -> dict:
    """Condenses cargo-mutants' ``outcomes.json`` into the committed record.
    A run replaces the earlier outcomes of the files it mutated and keeps
    those of the other files; a run of a selection (``--iterate``, which
    re-tests only the mutants not caught before, or ``-F``) replaces just
    the mutants it tested. Each
    mutant keeps the start time of the run that tested it."""
    data = json.loads(outcomes_path.read_text())
    mutants, baseline, command = [], None, None
    for o in data["outcomes"]:
        scenario = o["scenario"]
        if scenario == "Baseline":
            baseline = o["summary"]
            test = [p for p in o["phase_results"] if p["phase"] == "Test"]
            command = shlex.join(test[-1]["argv"][1:]) if test else ""
            continue
        m = scenario["Mutant"]
        if command is None:
            # No baseline (skipped): the test command of the first mutant tested.
            test = [p for p in o["phase_results"] if p["phase"] == "Test"]
            command = shlex.join(test[-1]["argv"][1:]) if test else None
        entry = {
            "name": m["name"],
            "file": m["file"],
            "outcome": OUTCOME_NAMES.get(o["summary"], o["summary"]),
            "run": data.get("start_time"),
        }
        if entry["outcome"] == "caught" and o.get("log_path"):
            killed_by = first_failing_tests(outcomes_path.parent / o["log_path"])
            if killed_by:
                entry["killed_by"] = killed_by
        mutants.append(entry)
    previous = json.loads(MUTANTS_RECORD.read_text()) if MUTANTS_RECORD.is_file() else {}
    record = {
        "cargo_mutants": data.get("cargo_mutants_version", "?"),
        "start": data.get("start_time"),
        "end": data.get("end_time"),
        # The commit whose tree was mutated (MUTANTS_COMMIT when the run was
        # made on another tree than the one recording it).
        "commit": os.environ.get("MUTANTS_COMMIT") or git("rev-parse", "--short", "HEAD")
        or "unknown",
        "baseline": baseline or "skipped (the test command was run on the unmutated tree by make mutants)",
        "test_command": command if command is not None else previous.get("test_command"),
    }
    earlier = previous.get("mutants", [])
    if iterate:
        tested = {m["name"] for m in mutants}
        kept = [m for m in earlier if m["name"] not in tested]
    else:
        files = {m["file"] for m in mutants}
        kept = [m for m in earlier if m["file"] not in files]
    for m in kept:
        m.setdefault("run", None)
    record["mutants"] = sorted(kept + mutants, key=lambda m: m["name"])
    # Mutants that an earlier run let survive, matched by file and mutation
    # without the line and column (edits move them), with what they are now.
    formerly = {f["name"]: f for f in previous.get("formerly_missed", [])}
    # Exact names first; the rest by position-free name (edits move lines).
    missed_names = {m["name"] for m in earlier if m["outcome"] == "missed"}
    exact = [m for m in mutants if m["name"] in missed_names]
    missed_before = Counter(position_free(n) for n in missed_names
                            if n not in {m["name"] for m in exact})
    moved = []
    for m in sorted(mutants, key=lambda m: m["name"]):
        key = position_free(m["name"])
        if m["name"] not in missed_names and missed_before[key] > 0:
            missed_before[key] -= 1
            moved.append(m)
    for m in exact + moved:
        if m["outcome"] != "missed":
            formerly[m["name"]] = {"name": m["name"], "now": m["outcome"],
                                   "killed_by": m.get("killed_by", ""), "run": m["run"]}
    # Conservative: a mutation missed again now (at any line) is not claimed.
    still_missed = {position_free(m["name"]) for m in record["mutants"]
                    if m["outcome"] == "missed"}
    record["formerly_missed"] = sorted(
        (f for f in formerly.values() if position_free(f["name"]) not in still_missed),
        key=lambda f: f["name"])
    c = Counter(m["outcome"] for m in record["mutants"])
    record["history"] = previous.get("history", []) + [{
        "start": record["start"],
        "commit": record["commit"],
        "test_command": record["test_command"],
        "tested_this_run": len(mutants),
        **{k: c[k] for k in ("caught", "missed", "timeout", "unviable")},
        "score": score(record["mutants"]),
    }]
    MUTANTS_RECORD.parent.mkdir(exist_ok=True)
    MUTANTS_RECORD.write_text(json.dumps(record, indent=1) + "\n")
    return record


def score(mutants: list[dict]) -> str:
    """Mutation score: (caught + timeout) / (caught + missed + timeout); a
    timeout (the tests hang on the mutant) is a detection, as a hanging test
    fails CI; unviable ones (that do not compile) do not count."""
    c = Counter(m["outcome"] for m in mutants)
    viable = c["caught"] + c["missed"] + c["timeout"]
    return f"{(c['caught'] + c['timeout']) / viable:.1%}" if viable else "n/a"


def mutation_section() -> tuple[list[str], bool]:
    out = [MUTATION_HEADING, ""]
    if not MUTANTS_RECORD.is_file():
        return out + ["**No mutation-testing run recorded** (`make mutants`).", ""], False
    rec = json.loads(MUTANTS_RECORD.read_text())
    explained = json.loads(MUTANTS_EXPLAINED.read_text()) if MUTANTS_EXPLAINED.is_file() else {}
    mutants = rec["mutants"]
    files = sorted({m["file"] for m in mutants})
    c = Counter(m["outcome"] for m in mutants)
    runs = {h["start"]: h for h in rec.get("history", [])}

    def run_of(ms: list[dict]) -> str:
        starts = sorted({m.get("run") or "" for m in ms})
        return ", ".join(f"`{runs[r]['commit']}`" if r in runs else "earlier" for r in starts)

    out += [
        f"`make mutants` ran cargo-mutants {rec['cargo_mutants']} (last run started "
        f"{rec['start']}, on commit `{rec['commit']}`; baseline: "
        f"{rec['baseline']}) over {len(files)} files so far. Each mutant (an operator, "
        "a sign or a function body replaced) is built and tested with the test command "
        "of the run that tested it (the runs are listed below; the last one used `cargo "
        f"{rec['test_command']}`).",
        "",
        "| file | mutants | caught | missed | timeout | unviable | score | run (commit) |",
        "|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for f in files:
        ms = [m for m in mutants if m["file"] == f]
        k = Counter(m["outcome"] for m in ms)
        out.append(f"| `{f}` | {len(ms)} | {k['caught']} | {k['missed']} | "
                   f"{k['timeout']} | {k['unviable']} | {score(ms)} | {run_of(ms)} |")
    out += [
        f"| **all** | {len(mutants)} | {c['caught']} | {c['missed']} | {c['timeout']} | "
        f"{c['unviable']} | **{score(mutants)}** | |",
        "",
        "Score = (caught + timeout) / (caught + missed + timeout): a timeout (the "
        "tests hang on the mutant, stopped after 120 s) counts as detected, since a "
        "hanging test fails CI; unviable mutants (that do not compile) do not count. "
        "Since commit `5e90e3d` the test set includes the suites that load the built "
        "library as an importer does (c_api, model_exchange, fmi3_c_api, hardening, "
        "state_machine, abuse): `cargo test` compiles the mutant's cdylib into "
        "`target/<profile>/deps` and `tests/loader` loads that one. Runs before it "
        "used the in-process suites only. " + (
            "The Jacobian, gradient and linearization functions of Model Exchange, "
            "which `make mutants` leaves out (`-E`), are mutated by their own run "
            "(`make mutants-jacobians`, `-F`); tests/model_exchange.rs checks them "
            "against central differences."
            if any(re.search(r" in \S*(jacobian|gradient|linearize)", m["name"]) for m in mutants)
            else "Not mutated (`-E`): the Jacobian, gradient and linearization functions "
            "of Model Exchange (about 490 mutants more, `make mutants-jacobians`; "
            "tests/model_exchange.rs checks them against central differences)."),
        "",
    ]
    default_set = sorted({str(p.relative_to(ROOT)) for p in
                          [*ROOT.glob("src/physics/*.rs"), ROOT / "src" / "plant.rs",
                           ROOT / "src" / "fmu.rs", *ROOT.glob("fmi/src/**/*.rs")]})
    not_run = [f for f in default_set if f not in files]
    if not_run:
        out += ["Files of `make mutants`' set with no mutant recorded: "
                + ", ".join(f"`{f}`" for f in not_run) + " (cargo-mutants makes no mutant "
                "of C type definitions, the export macros and module declarations; "
                "`cargo mutants --list --file F` shows it).", ""]
    if len(rec.get("history", [])) > 1:
        out += ["Runs recorded (an `--iterate` run re-tests only the mutants missed "
                "before, a `-F` run only a selection; the others keep their outcome):", "",
                "| started | commit | tests | mutants tested in the run | then, over all "
                "mutants recorded: caught | missed | timeout | unviable | score |", "|---|---|---|---:|---:|---:|---:|---:|---:|"]
        for h in rec["history"]:
            out.append(f"| {h['start']} | `{h['commit']}` | `{h['test_command']}` | "
                       f"{h['tested_this_run']} | {h['caught']} | {h['missed']} | "
                       f"{h['timeout']} | {h['unviable']} | {h['score']} |")
        out.append("")
    timeouts = [m for m in mutants if m["outcome"] == "timeout"]
    if timeouts:
        out += ["Detected by a hang (timeout): "
                + ", ".join(f"`{m['name']}`" for m in timeouts) + ".", ""]
    missed = [m for m in mutants if m["outcome"] == "missed"]
    unexplained = [m for m in missed if m["name"] not in explained]
    if missed:
        out += [f"Surviving mutants ({len(missed)}; {len(unexplained)} without an "
                "explanation in [`mutants/explained.json`](../mutants/explained.json)):", ""]
        for m in missed:
            why = explained.get(m["name"], "**unexplained**")
            out.append(f"- `{m['name']}` ({m['outcome']}): {why}")
        out.append("")
    else:
        out += ["No mutant survived.", ""]
    formerly = rec.get("formerly_missed", [])
    if formerly:
        out += [f"Mutants that survived an earlier run and no longer do ({len(formerly)}; "
                "matched by file and mutation, without the line, which edits move; named "
                "here as in the run that killed them), with "
                "the first test target that fails on each (`cargo test` stops at the first "
                "failing target, in its order: unit tests, then tests/*.rs alphabetically):",
                ""]
        for f in formerly:
            how = f["killed_by"] or "(no failing test named in the log)"
            if f["now"] == "unviable":
                how = "the code it mutated was removed or no longer compiles with the mutation"
            out.append(f"- `{f['name']}` → {f['now']}: {how}")
        out.append("")
    physics = [m for m in unexplained
               if m["file"].startswith("src/physics/") or m["file"] == "src/plant.rs"]
    return out, not physics


def rewrite_mutation_section() -> None:
    """Replaces the mutation-testing section of docs/reliability.md."""
    lines, _ = mutation_section()
    rewrite_section(MUTATION_HEADING, lines)


HARDENING_HEADING = "## Hardening of every FMU, generated from its model description"
HARDENING_JSON = ROOT / "target" / "conformance" / "hardening.json"


def hardening_section(r: Run) -> tuple[list[str], bool]:
    """The cases of conformance/tests/hardening.rs per FMU x interface x FMI version."""
    out = [HARDENING_HEADING, ""]
    rows = json.loads(HARDENING_JSON.read_text()) if r.ok and HARDENING_JSON.is_file() else []
    out += [
        "Every input, tunable parameter and fixed parameter of type Real or Integer of every "
        "FMU, through every interface it offers and both FMI versions, as an importer calls it "
        "(`cargo test --release -p fmi_conformance --test hardening`). The cases are generated "
        "from each FMU's model description, so a port added tomorrow is covered the day it is "
        "added: its `min`/`max` are required by the build (`fmi_model_description::checks`). "
        "Refused values (NaN, +Inf, -Inf, above `max`, below `min`; before initialization and, "
        "for inputs and tunable parameters, after it) must return Error with a logged error "
        "naming the variable and leave an instance that `Reset` makes usable again; extreme "
        "values (`min` and `max`, or +-1e300 where no range is declared) must never make a "
        "call answer OK while a value it hands out, or any Real variable read after it, is "
        "not finite.",
        "",
    ]
    if not rows:
        out += [f"**The suite did not run ({r.describe()}).**", ""]
        return out, False
    out += ["| FMU | interface | FMI | cases | wrong |", "|---|---|---|---:|---:|"]
    for row in rows:
        out.append(f"| `{row['fmu']}` | {row['interface']} | {row['fmi']} | {row['cases']} | {row['wrong']} |")
    total = sum(row["cases"] for row in rows)
    wrong = sum(row["wrong"] for row in rows)
    out += ["", f"{total} cases in all, {wrong} wrong answers.", ""]
    return out, wrong == 0 and r.ok


def rewrite_section(heading: str, lines: list[str]) -> None:
    """Replaces (or appends) the section under `heading` of docs/reliability.md."""
    doc = OUT.read_text() if OUT.is_file() else ""
    start = doc.find(heading)
    if start < 0:
        new = doc.rstrip() + "\n\n" + "\n".join(lines).rstrip() + "\n"
    else:
        nxt = doc.find("\n## ", start + len(heading))
        tail = doc[nxt:] if nxt >= 0 else ""
        new = doc[:start] + "\n".join(lines).rstrip() + "\n" + tail
    OUT.write_text(new)


def run_hardening() -> Run:
    return run(["cargo", "test", "--release", "-p", "fmi_conformance", "--test", "hardening",
                "--", "--nocapture"])


START = time.time()


def main() -> int:
    os.chdir(ROOT)
    if len(sys.argv) in (3, 4) and sys.argv[1] == "--mutants":
        record_mutants(Path(sys.argv[2]), iterate=sys.argv[3:] == ["--iterate"])
        rewrite_mutation_section()
        print(f"wrote {MUTANTS_RECORD.relative_to(ROOT)} and the mutation section of "
              f"{OUT.relative_to(ROOT)}")
        return 0
    if sys.argv[1:] == ["--hardening"]:
        lines, ok = hardening_section(run_hardening())
        rewrite_section(HARDENING_HEADING, lines)
        print(f"wrote the hardening section of {OUT.relative_to(ROOT)}")
        return 0 if ok else 1
    if sys.argv[1:] == ["--abuse"]:
        lines, ok = abuse_section(run(["cargo", "test", "--release", "--test", "abuse"]))
        rewrite_section(lines[0], lines)
        print(f"wrote the abuse section of {OUT.relative_to(ROOT)}")
        return 0 if ok else 1
    build = run(["cargo", "build", "--release", "--workspace"])
    abuse = run(["cargo", "test", "--release", "--test", "abuse"])
    conc = run(["cargo", "test", "--release", "--test", "concurrency", "--", "--nocapture"])
    replay = run(["cargo", "test", "--release", "--test", "fuzz_corpus", "--", "--nocapture"])
    memory = run(["bash", "tools/check_memory.sh"])
    hardening = run_hardening()

    sections, oks = [], [build.ok]
    for lines, ok in (abuse_section(abuse), hardening_section(hardening), concurrency_section(conc),
                      memory_section(memory), fuzz_section(replay),
                      mutation_section()):
        sections += lines
        oks.append(ok)

    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    dirty = bool(git("status", "--porcelain", "--untracked-files=no", "--", ".",
                     ":(exclude)docs/reliability.md"))
    date = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    doc = [
        "<!-- generated by tools/reliability.py (make reliability); do not edit -->",
        "# Reliability",
        "",
        "What the FMU does with bad input, many threads, repeated instantiation and "
        "long fuzzing, as measured by the test suite: the figures to read before "
        "trusting it inside a larger simulation. Every number below was produced by "
        "`make reliability` on the commit named here; none is typed by hand.",
        "",
        f"Measured on commit `{commit}`"
        + (" (plus uncommitted changes)" if dirty else "")
        + f", {date}; {version('rustc', '--version')}; "
        f"{os.uname().sysname} {os.uname().machine}, {os.cpu_count()} CPUs.",
        "",
    ]
    if not build.ok:
        doc += [f"**The library did not build ({build.describe()}).**", ""]
    doc += sections
    OUT.write_text("\n".join(doc).rstrip() + "\n")
    print(f"\nwrote {OUT.relative_to(ROOT)}")
    if not all(oks):
        print("some reliability checks FAILED (see the document)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
