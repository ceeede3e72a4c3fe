#!/usr/bin/python3
"""Measures what the LNT kernels execute on a MicroBlaze, loop by loop, and sets it beside the
model's instruction mixes (models/microblaze/loop_costs.cpp).

The harness (models/microblaze/calibration/harness.cpp, the project's own src/lnt/kernels.hpp)
is cross-compiled with the toolchain of scripts/microblaze-toolchain.sh for each PU option set
below and run under qemu-microblazeel with `-singlestep -d nochain,exec`: one log line per
executed instruction. Its marker nops cut the log at every ctx.loop() report and kernel call;
the same harness built for the host prints the trips each report stands for (and both print a
digest of every stage's results, which must agree). Per kernel, a least-squares fit over the
code between markers of executed instructions (by class) against the trips of its loops and a
constant per kind of segment (the code around the loops) gives each loop's instructions per
trip.

Writes, in --out (default models/microblaze/calibration):
  loop-costs.csv  per option set and term (a loop, or loops whose trips only the sum of is told):
                  measured instructions per trip by class, the model's sequence per trip (view
                  accesses included), the fit's rms residual and the overhead per call
Usage: scripts/microblaze-calibrate.py [--frames N] [--seed S] [--options NAME,...] [--out DIR]
                                       [--work DIR] | --self-test
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CALIBRATION = os.path.join(REPO, "models", "microblaze", "calibration")
TARGET = "microblazeel-elf"

# The PU options the firmware's PUs can have (models/microblaze parameters use_hw_mul,
# use_barrel, use_div; multiply-high and pattern compare are compiler options the model has no
# parameter for). "firmware" is the model's default PU; its mixes assume mulh for 64-bit
# products ("mul, mulhu").
OPTION_SETS = {
    "firmware": ("barrel shifter, multiplier with multiply-high, no divider",
                 ["-mxl-barrel-shift", "-mno-xl-soft-mul", "-mxl-multiply-high"]),
    "divider": ("firmware + hardware divider (use_div = true)",
                ["-mxl-barrel-shift", "-mno-xl-soft-mul", "-mxl-multiply-high",
                 "-mno-xl-soft-div"]),
    "no-multiply-high": ("firmware without multiply-high (64-bit products call __muldi3)",
                         ["-mxl-barrel-shift", "-mno-xl-soft-mul"]),
    "pattern-compare": ("firmware + pattern compare instructions",
                        ["-mxl-barrel-shift", "-mno-xl-soft-mul", "-mxl-multiply-high",
                         "-mxl-pattern-compare"]),
}
COMMON_FLAGS = ["-mcpu=v9.6", "-O2", "-std=c++17", "-fno-exceptions", "-fno-rtti"]

CLASSES = ["alu", "load", "store", "mul", "bshift", "div", "branch_taken",
           "branch_taken_unfilled", "branch_not_taken", "fsl_put", "fsl_get"]
# Counted besides the classes (the slot's instruction is also counted in its own class).
EXTRA = ["delay_slot", "delay_slot_nop"]
COLUMNS = CLASSES + EXTRA
COL = {c: i for i, c in enumerate(COLUMNS)}

# Kernels by the first loop a call of theirs reports (src/lnt/kernels.hpp).
KERNEL_OF_FIRST_LOOP = {
    "decimate_vertical": "decimate_row", "roi_sum": "roi_mean", "hist_pixel": "build_histogram",
    "roi_var": "roi_variance", "shift_stats": "shift_stats", "init_centroid": "initial_centroids",
    "assign_entry": "kmeans", "cms_entry": "covariance_sums", "invert_model":
    "invert_training_models", "slot_scan": "update_lut", "ground_pixel": "nonground_row_sum",
    "horizon_row": "horizon_from_row_sums", "score_pixel": "score_row",
}
# Trip counts tied by the kernel's code, so that no fit can split them: one pixel of the
# histogram is either found or new (hist_pixel = hist_found + hist_new).
FOLDED = {"hist_pixel": ["hist_found", "hist_new"]}
# update_lut reports slot_scan and match_test before their work, update_model after it: its
# units are whole calls.
WHOLE_CALL = {"update_lut"}
LOOP_ORDER = {}  # loop name -> index in lnt::loop, filled by main()


def die(message):
    print(f"microblaze-calibrate: {message}", file=sys.stderr)
    sys.exit(1)


def run(cmd, **kw):
    result = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if result.returncode != 0:
        die(f"{' '.join(cmd[:3])}... failed (exit {result.returncode}): "
            f"{(result.stderr or result.stdout).strip().splitlines()[-1:] or ''}")
    return result.stdout


def loop_names():
    """The loops of src/lnt/loops.hpp, in the order of lnt::loop."""
    text = open(os.path.join(REPO, "src", "lnt", "loops.hpp")).read()
    body = re.search(r"enum class loop : uint8_t \{(.*?)\};", text, re.S).group(1)
    body = re.sub(r"//[^\n]*", "", body)
    return [n.strip() for n in body.split(",") if n.strip()]


# ---- MicroBlaze instruction classes, from the disassembly ----------------------------------
LOADS = {"lbu", "lbui", "lhu", "lhui", "lw", "lwi", "lbur", "lhur", "lwr", "lwx"}
STORES = {"sb", "sbi", "sh", "shi", "sw", "swi", "sbr", "shr", "swr", "swx"}
MULS = {"mul", "muli", "mulh", "mulhu", "mulhsu"}
SHIFTS = {"bsrl", "bsra", "bsll", "bsrli", "bsrai", "bslli", "bsefi", "bsifi"}
DIVS = {"idiv", "idivu"}
COND = re.compile(r"^b(eq|ne|lt|le|gt|ge)(i)?(d)?$")
UNCOND = re.compile(r"^br(a)?(l)?(i)?(d)?$")
RETURNS = {"rtsd", "rtid", "rtbd", "rted"}  # all with a delay slot


def classify(mnemonic, operands):
    """(class, is_branch, is_conditional, has_delay_slot) of one instruction."""
    if mnemonic in LOADS:
        return "load", False, False, False
    if mnemonic in STORES:
        return "store", False, False, False
    if mnemonic in MULS:
        return "mul", False, False, False
    if mnemonic in SHIFTS:
        return "bshift", False, False, False
    if mnemonic in DIVS:
        return "div", False, False, False
    if mnemonic.startswith(("put", "nput", "cput", "ncput", "tput")):
        return "fsl_put", False, False, False
    if mnemonic.startswith(("get", "nget", "cget", "ncget", "tget")):
        return "fsl_get", False, False, False
    m = COND.match(mnemonic)
    if m:
        return "branch", True, True, bool(m.group(3))
    m = UNCOND.match(mnemonic)
    if m or mnemonic in RETURNS:
        return "branch", True, False, mnemonic in RETURNS or bool(m.group(4))
    if mnemonic in ("brk", "brki"):
        return "branch", True, False, False
    if mnemonic.startswith("f") and mnemonic not in ("fsl",):
        die(f"floating-point instruction '{mnemonic}' in the harness: not a class of the model")
    return "alu", False, False, False


def disassemble(objdump, elf):
    """{address: (class, branch, conditional, delay_slot, is_nop)} of every instruction."""
    table = {}
    line_re = re.compile(r"^\s*([0-9a-f]+):\s+([0-9a-f]{8})\s+(\S+)\s*(.*)$")
    for line in run([objdump, "-d", elf]).splitlines():
        m = line_re.match(line)
        if not m:
            continue
        word = int(m.group(2), 16)
        cls, branch, cond, slot = classify(m.group(3), m.group(4))
        table[int(m.group(1), 16)] = (cls, branch, cond, slot, word == 0x80000000)
    return table


def markers(nm, elf):
    """{address: event}: 'begin', 'end' or a loop index, from the harness's marker symbols."""
    events = {}
    for line in run([nm, elf]).splitlines():
        parts = line.split()
        if len(parts) != 3:
            continue
        address, name = int(parts[0], 16), parts[2]
        m = re.match(r"^lnt_mark_(\d+)_\d+$", name)
        if m:
            events[address] = int(m.group(1))
        elif re.match(r"^lnt_call_begin_\d+$", name):
            events[address] = "begin"
        elif re.match(r"^lnt_call_end_\d+$", name):
            events[address] = "end"
    if not events:
        die(f"{elf}: no marker symbols (lnt_mark_*): is it the calibration harness?")
    return events


def trace(qemu, elf, work, table, events):
    """Runs the harness; returns (its output, [(event, counts of the segment before it)])."""
    fifo = os.path.join(work, "exec.fifo")
    if os.path.exists(fifo):
        os.remove(fifo)
    os.mkfifo(fifo)
    out_path = os.path.join(work, "harness.out")
    with open(out_path, "w") as out:
        proc = subprocess.Popen([qemu, "-singlestep", "-d", "nochain,exec", "-D", fifo, elf],
                                stdout=out, stderr=subprocess.PIPE, text=True)
        segments = []
        counts = [0] * len(COLUMNS)
        pending = None  # the branch whose outcome the next instructions decide
        slot_next = False
        with open(fifo) as log:
            for line in log:
                if not line.startswith("Trace"):
                    continue
                pc = int(line[line.index("[") + 1:].split("/")[1], 16)
                if pending is not None:
                    branch_pc, has_slot, stage = pending
                    if has_slot and stage == 0:
                        pending = (branch_pc, has_slot, 1)
                    else:
                        fallthrough = branch_pc + (8 if has_slot else 4)
                        if pc == fallthrough:
                            counts[COL["branch_not_taken"]] += 1
                        else:
                            counts[COL["branch_taken" if has_slot
                                       else "branch_taken_unfilled"]] += 1
                        pending = None
                event = events.get(pc)
                if event is not None:
                    segments.append((event, counts))
                    counts = [0] * len(COLUMNS)
                    continue
                info = table.get(pc)
                if info is None:
                    die(f"executed address {pc:#x} is not in the disassembly of {elf}")
                cls, branch, cond, slot, is_nop = info
                if slot_next:
                    counts[COL["delay_slot"]] += 1
                    counts[COL["delay_slot_nop"]] += is_nop
                    slot_next = False
                if branch:
                    if cond:
                        pending = (pc, slot, 0)
                    else:
                        counts[COL["branch_taken" if slot else "branch_taken_unfilled"]] += 1
                    slot_next = slot
                else:
                    counts[COL[cls]] += 1
        _, err = proc.communicate()
    if proc.returncode != 0:
        die(f"{elf} under {qemu} exited {proc.returncode}: {err.strip()[-200:]}")
    os.remove(fifo)
    return open(out_path).read(), segments


def host_events(output):
    """The host harness's reports: [('begin'|'end'|loop index, trips)] and its digests."""
    events, digests = [], []
    for line in output.splitlines():
        parts = line.split()
        if parts[0] == "loop":
            events.append((int(parts[1], 16), int(parts[2], 16)))
        elif parts[0] in ("begin", "end"):
            events.append((parts[0], 0))
        elif parts[0] == "digest":
            digests.append(line)
    return events, digests


def calls(host, segments, names):
    """Per kernel, its calls: each a list of units (key, {loop: trips}, counts).

    A unit is the code between two markers of a call: the segment ending at a loop's report
    holds that loop's trips (its body ran before the report), keyed by the two markers' names.
    A report right after another, with no instruction between them in any call (the kernel
    reports several loops at once), adds its trips to the unit before it.
    """
    if len(host) != len(segments):
        die(f"the host run reports {len(host)} events, the MicroBlaze run {len(segments)}")
    name = lambda e: names[e] if isinstance(e, int) else e
    raw = []  # per call: [(previous marker, marker, trips, counts)]
    i = 0
    while i < len(host):
        if host[i][0] != "begin" or segments[i][0] != "begin":
            die(f"event {i}: expected a call's begin")
        units, j = [], i + 1
        while True:
            event, n = host[j]
            if segments[j][0] != event:
                die(f"event {j}: the host reports {name(event)}, the MicroBlaze run "
                    f"{name(segments[j][0])}")
            units.append((name(host[j - 1][0]), name(event), n, np.array(segments[j][1], float)))
            if event == "end":
                break
            j += 1
        raw.append(units)
        i = j + 1
    largest = {}
    for units in raw:
        for prev, this, _, counts in units:
            key = (prev, this)
            largest[key] = max(largest.get(key, 0), counts[:len(CLASSES)].sum())
    kernels = {}
    for units in raw:
        if units[0][1] == "end":
            continue  # a call that reported nothing (update_lut without training models)
        kernel = KERNEL_OF_FIRST_LOOP[units[0][1]]
        joined = []
        for prev, this, n, counts in units:
            if this != "end" and prev not in ("begin", "end") and largest[(prev, this)] == 0:
                key, trips, total = joined[-1]
                trips[this] = trips.get(this, 0) + n
                joined[-1] = (key, trips, total + counts)
            else:
                joined.append(((prev, this), {} if this == "end" else {this: n}, counts))
        kernels.setdefault(kernel, []).append(joined)
    return kernels


def fit(kernel, kernel_calls):
    """Least squares over a kernel's units: [(term, loops, trips, per-trip counts or None,
    includes its unit's overhead)], the mean overhead per call, the rms residual.

    Columns: each loop's trips, and a constant per unit key (the code around the loops). A term
    is a loop, or loops with equal trips in every unit (only their sum is told), or a loop
    folded into others (FOLDED). A key whose loops have the same trips in all its units has no
    constant: its terms include that overhead. update_lut reports some loops inside others'
    bodies, so its units are whole calls.
    """
    if kernel in WHOLE_CALL:
        merged = []
        for units in kernel_calls:
            trips, total = {}, 0
            for _, t, counts in units:
                for l, n in t.items():
                    trips[l] = trips.get(l, 0) + n
                total = total + counts
            merged.append([(("begin", "end"), trips, total)])
        kernel_calls = merged
    units = [(c, u) for c, call in enumerate(kernel_calls) for u in call]
    loops = sorted({l for _, (_, t, _) in units for l in t}, key=lambda l: LOOP_ORDER[l])
    x = {l: np.array([float(t.get(l, 0)) for _, (_, t, _) in units]) for l in loops}
    for f, into in FOLDED.items():  # f's trips are the sum of into's: f's cost goes to each
        if f in x and all(i in x for i in into) and np.array_equal(x[f], sum(x[i] for i in into)):
            del x[f]
    terms = []  # ([loops], column)
    for l in x:
        for group, column in terms:
            if np.array_equal(column, x[l]):
                group.append(l)
                break
        else:
            terms.append(([l], x[l]))
    for f, into in FOLDED.items():
        for group, _ in terms:
            if f in loops and f not in x and set(group) & set(into):
                group.append(f)
    keys = sorted({k for _, (k, _, _) in units}, key=str)
    rows_of = {k: [r for r, (_, (uk, _, _)) in enumerate(units) if uk == k] for k in keys}
    with_constant, includes = [], set()
    for k in keys:
        live = [(g, c[rows_of[k]]) for g, c in terms if c[rows_of[k]].any()]
        if live and all(np.all(c == c[0]) for _, c in live):
            includes.update(tuple(g) for g, _ in live)
        else:
            with_constant.append(k)
    exercised = [(g, c) for g, c in terms if c.any()]
    design = [c for _, c in exercised]
    for k in with_constant:
        design.append(np.array([1.0 if uk == k else 0.0 for _, (uk, _, _) in units]))
    a = np.column_stack(design)
    y = np.array([counts for _, (_, _, counts) in units])
    coef, _, _, _ = np.linalg.lstsq(a, y, rcond=None)
    _, sv, vt = np.linalg.svd(a)
    null = vt[int((sv > 1e-9 * sv[0]).sum()):]
    residual = (y - a @ coef)[:, :len(CLASSES)].sum(axis=1)
    rms = float(np.sqrt(np.mean(residual ** 2)))
    rows = []
    for j, (group, column) in enumerate(exercised):
        identifiable = not null.size or np.abs(null[:, j]).max() < 1e-6
        rows.append((sort_loops(group), int(column.sum()), coef[j] if identifiable else None,
                     tuple(group) in includes))
    for group, column in terms:
        if not column.any():
            rows.append((sort_loops(group), 0, None, False))
    consts = coef[len(exercised):, :len(CLASSES)].sum(axis=1)
    per_call = sum(consts[i] * len(rows_of[k]) for i, k in enumerate(with_constant))
    return rows, float(per_call) / len(kernel_calls), rms, len(kernel_calls)


def sort_loops(group):
    return sorted(set(group), key=lambda l: LOOP_ORDER[l])


def host_side(work, seed, frames, same_math):
    """Builds the input and the host harness: (input path, host events, host digests)."""
    gxx = os.environ.get("CXX_HOST", "g++")
    src = os.path.join(REPO, "src")
    make_input = os.path.join(work, "make_input")
    run([gxx, "-std=c++17", "-O2", "-I", src, "-o", make_input,
         os.path.join(CALIBRATION, "make_input.cpp"), os.path.join(src, "streams", "synthetic.cpp")])
    blob = os.path.join(work, "input.bin")
    run([make_input, str(seed), str(frames), blob])
    host_harness = os.path.join(work, "harness-host")
    run([gxx, "-std=c++17", "-O2", *same_math, "-I", src, "-o", host_harness,
         os.path.join(CALIBRATION, "harness.cpp")])
    host, digests = host_events(run([host_harness, blob]))
    return blob, host, digests


def model_mixes(work):
    """loop_costs.cpp's sequences per loop and class (model_mix.cpp)."""
    gxx = os.environ.get("CXX_HOST", "g++")
    model_mix = os.path.join(work, "model_mix")
    run([gxx, "-std=c++17", "-O1", "-I", os.path.join(REPO, "src"), "-I", REPO, "-o", model_mix,
         os.path.join(CALIBRATION, "model_mix.cpp"),
         os.path.join(REPO, "models", "microblaze", "loop_costs.cpp")])
    lines = run([model_mix]).splitlines()
    header = lines[0].split(",")
    model = {}
    for line in lines[1:]:
        fields = line.split(",")
        model[fields[0]] = {c: int(v) for c, v in zip(header[2:], fields[2:])}
    return model


# Loops that kernels.hpp reports right after another one, with nothing between (their bodies ran
# before the first report): what the self-test's stand-in for the MicroBlaze run does with them.
REPORTED_TOGETHER = {"hist_probe", "hist_found", "hist_new", "assign_centroid", "score_model"}


def self_test(work):
    """The attribution and fit on a stand-in for the MicroBlaze run whose costs are known.

    The host harness's real event sequence (10 frames), with every segment's counts made up
    from chosen per-trip costs by class and a chosen overhead per segment, must give back each
    cost exactly (terms of merged loops: their sums; a term that includes its call's overhead:
    cost + overhead / trips). Needs no cross toolchain.
    """
    names = loop_names()
    LOOP_ORDER.update({n: i for i, n in enumerate(names)})
    _, host, _ = host_side(work, 1, 10, ["-fwrapv"])
    cost = {n: np.array([(7 * i + 3 * c) % 11 + 1 for c in range(len(COLUMNS))], float)
            for i, n in enumerate(names)}
    overhead = np.array([c % 3 + 2 for c in range(len(COLUMNS))], float)
    segments, last_body = [], None
    for event, trips in host:
        counts = overhead.copy()
        if isinstance(event, int):
            if names[event] in REPORTED_TOGETHER:
                segments[last_body][1][:] += cost[names[event]] * trips
                counts[:] = 0
            else:
                counts += cost[names[event]] * trips
                last_body = len(segments)
        segments.append((event, counts))
    checked, failures = 0, []
    for kernel, kernel_calls in calls(host, segments, names).items():
        fitted, _, rms, _ = fit(kernel, kernel_calls)
        for group, trips, per_trip, includes_call in fitted:
            if per_trip is None:
                if trips:
                    failures.append(f"{kernel}: {'+'.join(group)} not identified")
                continue
            expected = sum(cost[l] for l in group)
            if kernel in WHOLE_CALL:  # each report's own segment overhead is in its loop's cost
                reports = sum(1 for e, _ in host if isinstance(e, int) and names[e] in group)
                expected = expected + overhead * reports / trips
            elif includes_call:
                units = sum(1 for call in kernel_calls for _, t, _ in call if set(t) & set(group))
                expected = expected + overhead * units / trips
            if not np.allclose(per_trip, expected, atol=1e-6):
                failures.append(f"{kernel}: {'+'.join(group)} fitted {np.round(per_trip, 3)}, "
                                f"made with {expected}")
            checked += 1
    if failures:
        die("self-test: " + "; ".join(failures))
    print(f"microblaze-calibrate: self-test: {checked} terms fitted back exactly")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--options", default=",".join(OPTION_SETS))
    ap.add_argument("--out", default=CALIBRATION)
    ap.add_argument("--work")
    ap.add_argument("--self-test", action="store_true",
                    help="check the attribution and fit on made-up counts (no toolchain)")
    args = ap.parse_args()
    if not 1 <= args.frames <= 100:
        die(f"--frames must be 1..100 (got {args.frames})")
    chosen = args.options.split(",")
    for name in chosen:
        if name not in OPTION_SETS:
            die(f"--options: unknown option set '{name}' (known: {', '.join(OPTION_SETS)})")
    work = args.work or tempfile.mkdtemp(prefix="lnt-mb-calibration-")
    os.makedirs(work, exist_ok=True)
    try:
        if args.self_test:
            self_test(work)
        else:
            calibrate(args, chosen, work)
    finally:
        if not args.work:
            shutil.rmtree(work, ignore_errors=True)


def calibrate(args, chosen, work):
    found = subprocess.run([os.path.join(REPO, "scripts", "microblaze-toolchain.sh"),
                            "--print-prefix"], capture_output=True, text=True)
    prefix = found.stdout.strip()
    if found.returncode != 0:
        die(f"no MicroBlaze toolchain in {prefix}: run scripts/microblaze-toolchain.sh")
    tool = lambda t: os.path.join(prefix, "bin", f"{TARGET}-{t}")
    qemu = shutil.which("qemu-microblazeel")
    if not qemu:
        die("qemu-microblazeel not found: scripts/microblaze-toolchain.sh installs qemu-user")
    src = os.path.join(REPO, "src")
    names = loop_names()
    LOOP_ORDER.update({n: i for i, n in enumerate(names)})

    # 128-bit integers: the host's unless the cross compiler has none (then both use 64-bit).
    predefined = run([tool("g++"), "-mcpu=v9.6", "-dM", "-E", "-x", "c++", os.devnull])
    stand_in = "__SIZEOF_INT128__" not in predefined
    same_math = ["-fwrapv"] + (["-DLNT_CALIBRATION_INT128_STAND_IN"] if stand_in else [])
    blob, host, host_digests = host_side(work, args.seed, args.frames, same_math)
    model = model_mixes(work)

    version = run([tool("g++"), "--version"]).splitlines()[0]
    rows = []
    for name in chosen:
        _, flags = OPTION_SETS[name]
        elf = os.path.join(work, f"harness-{name}.elf")
        run([tool("g++"), *COMMON_FLAGS, *flags, *same_math, "-I", src, "-nostdlib",
             "-Wl,--no-omagic", f'-DLNT_INPUT_FILE="{blob}"', "-o", elf,
             os.path.join(CALIBRATION, "start.S"), os.path.join(CALIBRATION, "harness.cpp"),
             os.path.join(CALIBRATION, "runtime.cpp"), os.path.join(CALIBRATION, "input.S"),
             "-Wl,--start-group", "-lc", "-lm", "-lgcc", "-Wl,--end-group"])
        table = disassemble(tool("objdump"), elf)
        output, segments = trace(qemu, elf, work, table, markers(tool("nm"), elf))
        _, mb_digests = host_events(output)
        if mb_digests != host_digests:
            differ = [h for h, m in zip(host_digests, mb_digests) if h != m][:3]
            die(f"option set {name}: the MicroBlaze results differ from the host's ({differ})")
        for kernel, kernel_calls in calls(host, segments, names).items():
            fitted, overhead, rms, n_calls = fit(kernel, kernel_calls)
            for group, trips, per_trip, includes_call in fitted:
                model_per_trip = {c: sum(model[l][c] for l in group) for c in CLASSES}
                rows.append((name, kernel, "+".join(group), group, n_calls, trips, per_trip, rms,
                             includes_call, overhead, model_per_trip))
        covered = {l for row in rows if row[0] == name for l in row[3]}
        for l in names:  # a loop reported only when it runs (halve_model) may not have run
            if l not in covered:
                rows.append((name, "", l, [l], 0, 0, None, 0.0, False, None,
                             {c: model[l][c] for c in CLASSES}))
        print(f"microblaze-calibrate: {name}: {len(segments)} markers, "
              f"{int(sum(sum(s[1][:len(CLASSES)]) for s in segments))} instructions")
    os.makedirs(args.out, exist_ok=True)
    write_csv(os.path.join(args.out, "loop-costs.csv"), rows, names, version, stand_in, args)


def write_csv(path, rows, names, version, stand_in, args):
    i128_loops = {"invert_model", "match_test", "refresh_inverse", "score_model"}
    order = {n: i for i, n in enumerate(names)}
    rows.sort(key=lambda r: (list(OPTION_SETS).index(r[0]), order[r[3][0]]))
    lines = [
        f"# MicroBlaze loop costs measured by scripts/microblaze-calibrate.py: {version}, "
        f"{' '.join(COMMON_FLAGS)}; synthetic:{args.seed}, frames 0..{args.frames - 1} "
        "(the ROI's crop, models/microblaze/calibration/make_input.cpp); counted by "
        "qemu-microblazeel -singlestep -d nochain,exec",
        "# measured_*: instructions per trip (least squares over the kernel's calls); "
        "model_*: loop_costs.cpp's sequence per trip, view accesses included",
    ]
    header = ["options", "kernel", "term", "stage", "calls", "trips", "status",
              "measured_instructions", "model_instructions"]
    header += [f"measured_{c}" for c in COLUMNS] + [f"model_{c}" for c in CLASSES]
    header += ["fit_rms_instructions", "call_overhead_instructions"]
    lines.append(",".join(header))
    stage = {n: None for n in names}
    text = open(os.path.join(REPO, "src", "lnt", "loops.hpp")).read()
    for m in re.finditer(r'\{loop::(\w+), "\w+", (\d+),', text):
        stage[m.group(1)] = int(m.group(2))
    for (options, kernel, term, group, n_calls, trips, per_trip, rms, includes_call, overhead,
         model_per_trip) in rows:
        if per_trip is None:
            status = "not_exercised" if trips == 0 else "not_identifiable"
        elif stand_in and i128_loops & set(group):
            status = "int128_as_int64"
        else:
            status = "measured_with_call" if includes_call else "measured"
        fmt = lambda v: "" if v is None else f"{v:.2f}"
        measured = [None] * len(COLUMNS) if per_trip is None else list(per_trip)
        fields = [options, kernel, term, str(stage[group[0]]), str(n_calls),
                  str(trips), status,
                  fmt(None if per_trip is None else sum(per_trip[:len(CLASSES)])),
                  str(sum(model_per_trip.values()))]
        fields += [fmt(v) for v in measured] + [str(model_per_trip[c]) for c in CLASSES]
        fields += [f"{rms:.2f}", fmt(overhead)]
        lines.append(",".join(fields))
    partial = path + ".partial"
    with open(partial, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(partial, path)
    print(f"microblaze-calibrate: wrote {path}")


if __name__ == "__main__":
    main()
