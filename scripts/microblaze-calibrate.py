#!/usr/bin/python3
"""Measures what the LNT kernels execute on a MicroBlaze, loop by loop and stage by stage, for
the model's instruction mixes (models/microblaze/loop_costs.cpp).

The harness (models/microblaze/calibration/harness.cpp, the project's own src/lnt/kernels.hpp)
is cross-compiled with the toolchain of scripts/microblaze-toolchain.sh for each PU option set
below and run under qemu-microblazeel with `-d nochain,exec,in_asm` on the calibration frames
(the synthetic stream's and, where ../shared/data is there, a folder's first images): QEMU logs
each translated block's instructions and every execution of a block, and trace_count.cpp
counts the executed instructions by class between the harness's marker nops, which cut the
run at every ctx.loop() report and kernel call. The same harness built for the host prints the
trips each report stands for (and both print a digest of every stage's results, which must
agree). Per kernel, a least-squares fit over the code between markers of executed instructions
(by class) against the trips of its loops and a constant per kind of segment (the code around
the loops) gives each loop's instructions per trip; a second one, over the calls, what each
report of a loop costs besides its trips.

The firmware's own loops (loop_costs.hpp's firmware_loop entries: copies, clears, the LUT's
slots, a poll round, the interrupt handler) are measured the same way on calibration/hal.cpp, the HAL
routines as the firmware's C++ would be, called at several sizes: a fit per loop over its calls
gives its instructions per trip. What cannot run in Linux user mode (the interrupt handler's
prologue and epilogue, a poll round that is not the last) is counted in the linked ELF.

Writes, in --out (default models/microblaze/calibration):
  loop-costs.csv      per option set and term (a loop, or loops whose trips only the sum of is
                      told): measured instructions per trip and per report by class, the fits'
                      rms residuals and the overhead per call
  stage-counts.csv    per option set, source, frame and stage: the executed instructions of the
                      firmware's calls by class, and each loop's trips and reports in them
  measured-mixes.inc  every option set's mixes for loop_costs.cpp (LNT_OPTION_SET, LNT_MIX)
Usage: scripts/microblaze-calibrate.py [--frames N] [--seed S] [--shared-folder F]
                                       [--shared-frames M] [--options NAME,...] [--out DIR]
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
# parameter for). "firmware" is the model's default PU, whose mixes assume mulh for 64-bit
# products ("mul, mulhu"); a PU with use_div charges "divider" (microblaze.cpp read_params).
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
STAGE = {}  # loop name -> its stage (lnt::loop_infos), filled by main()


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


def trace(qemu, strip, elf, work, table, events, counter):
    """Runs the harness; returns (its output, [(event, counts of the segment before it)]).

    QEMU writes its log into a FIFO that trace_count.cpp reads (Python took minutes for it);
    it runs a stripped copy of the ELF, whose log lines carry no symbol names.
    """
    table_path = os.path.join(work, "trace-table.txt")
    code = lambda e: -1 if e == "begin" else (-2 if e == "end" else e)
    with open(table_path, "w") as f:
        for address, (cls, branch, cond, slot, is_nop) in sorted(table.items()):
            if address in events:
                f.write(f"{address:x} M {code(events[address])}\n")
            elif branch:
                f.write(f"{address:x} B {int(cond)} {int(slot)} {int(is_nop)}\n")
            else:
                f.write(f"{address:x} A {COL[cls]} {int(is_nop)}\n")
    stripped = elf + ".stripped"
    run([strip, "-o", stripped, elf])
    fifo = os.path.join(work, "exec.fifo")
    if os.path.exists(fifo):
        os.remove(fifo)
    os.mkfifo(fifo)
    out_path = os.path.join(work, "harness.out")
    with open(out_path, "w") as out:
        proc = subprocess.Popen([qemu, "-d", "nochain,exec,in_asm", "-D", fifo, stripped],
                                stdout=out, stderr=subprocess.PIPE, text=True)
        counted = subprocess.run([counter, table_path, fifo], capture_output=True, text=True)
        _, err = proc.communicate()
    os.remove(fifo)
    if proc.returncode != 0:
        die(f"{elf} under {qemu} exited {proc.returncode}: {err.strip()[-200:]}")
    if counted.returncode != 0:
        die(f"trace_count on {elf}'s log failed: {counted.stderr.strip()[-200:]}")
    event = lambda v: "begin" if v == -1 else ("end" if v == -2 else v)
    segments = []
    for line in counted.stdout.splitlines():
        fields = [int(v) for v in line.split()]
        segments.append((event(fields[0]), fields[1:]))
    return open(out_path).read(), segments


def host_events(output):
    """The host harness's reports: [('begin'|'end'|loop index, trips)], its digests, and per
    call (begin) its frame and whether only the calibration makes it."""
    events, digests, call_info, frame = [], [], [], None
    for line in output.splitlines():
        parts = line.split()
        if parts[0] == "loop":
            events.append((int(parts[1], 16), int(parts[2], 16)))
        elif parts[0] == "begin":
            events.append(("begin", 0))
            call_info.append((frame, parts[1] == "1"))
        elif parts[0] == "end":
            events.append(("end", 0))
        elif parts[0] == "frame":
            frame = int(parts[1], 16)
        elif parts[0] == "digest":
            digests.append(line)
    return events, digests, call_info


def calls(host, segments, names, call_info=None):
    """Per kernel, its calls: each a list of units (key, {loop: trips}, counts); and per call
    (kernel, frame, calibration only, {loop: [trips, reports]}, counts of the whole call).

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
    kernels, records = {}, []
    for c, units in enumerate(raw):
        if units[0][1] == "end":
            continue  # a call that reported nothing (update_lut without training models)
        kernel = KERNEL_OF_FIRST_LOOP[units[0][1]]
        joined, reported = [], {}
        for prev, this, n, counts in units:
            if this != "end" and prev not in ("begin", "end") and largest[(prev, this)] == 0:
                key, trips, total = joined[-1]
                trips[this] = trips.get(this, 0) + n
                joined[-1] = (key, trips, total + counts)
            else:
                joined.append(((prev, this), {} if this == "end" else {this: n}, counts))
            if this != "end":
                entry = reported.setdefault(this, [0, 0])
                entry[0] += n
                entry[1] += 1
        kernels.setdefault(kernel, []).append(joined)
        frame, only = call_info[c] if call_info else (None, False)
        records.append((kernel, frame, only, reported, sum(u[2] for u in joined)))
    return kernels, records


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


def host_side(work, tag, source, frames):
    """Builds the input of `frames` frames of `source` and the host harness, and runs it:
    (input path, host events, host digests, per call (frame, calibration only), frame names)."""
    gxx = os.environ.get("CXX_HOST", "g++")
    src = os.path.join(REPO, "src")
    make_input = os.path.join(work, "make_input")
    if not os.path.exists(make_input):
        # The streams load OpenCV's codecs as a plugin (src/streams/codecs.hpp): build it here.
        codecs = os.path.join(work, "liblnt_codecs.so")
        run([gxx, "-std=c++17", "-O0", "-shared", "-fPIC", "-I", src, "-I", "/usr/include/opencv4",
             "-o", codecs, os.path.join(src, "codecs", "plugin.cpp"),
             *[f"-lopencv_{m}" for m in ("core", "imgcodecs", "videoio")]])
        run([gxx, "-std=c++17", "-O0", "-I", src, "-I", "/usr/include/opencv4", "-o", make_input,
             f'-DLNT_CODECS_BUILD_PATH="{codecs}"', '-DLNT_CODECS_FILE_NAME="liblnt_codecs.so"',
             os.path.join(CALIBRATION, "make_input.cpp"),
             os.path.join(src, "streams", "streams.cpp"),
             os.path.join(src, "streams", "synthetic.cpp"),
             os.path.join(src, "streams", "codecs.cpp"),
             *[f"-lopencv_{m}" for m in ("core", "imgproc")], "-ldl"])
    blob = os.path.join(work, f"input-{tag}.bin")
    frame_names = run([make_input, source, str(frames), blob]).splitlines()
    host_harness = os.path.join(work, "harness-host")
    if not os.path.exists(host_harness):
        run([gxx, "-std=c++17", "-O1", "-I", src, "-o", host_harness,
             os.path.join(CALIBRATION, "harness.cpp")])
    host, digests, call_info = host_events(run([host_harness, blob]))
    return blob, host, digests, call_info, frame_names


# Loops that kernels.hpp reports right after another one, with nothing between (their bodies ran
# before the first report): what the self-test's stand-in for the MicroBlaze run does with them.
REPORTED_TOGETHER = {"hist_probe", "hist_found", "hist_new", "assign_centroid", "score_model"}


def self_test(work):
    """The attribution and fit on a stand-in for the MicroBlaze run whose costs are known.

    The host harness's real event sequence (10 frames), with every segment's counts made up
    from chosen per-trip costs by class and a chosen overhead per segment, must give back each
    cost exactly (terms of merged loops: their sums; a term that includes its call's overhead:
    cost + overhead / trips); where every loop of a kernel is reported once a call, the
    overhead per report must account for every call's counts exactly. Needs no cross toolchain.
    """
    names = loop_names()
    LOOP_ORDER.update({n: i for i, n in enumerate(names)})
    _, host, _, call_info, frame_names = host_side(work, "synthetic", "synthetic:1", 10)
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
    kernels, records = calls(host, segments, names, call_info)
    records = [("synthetic", frame_names[r[1]]) + r for r in records]
    for kernel, kernel_calls in kernels.items():
        fitted, _, rms, _ = fit(kernel, kernel_calls)
        own = [r for r in records if r[2] == kernel and not r[4]]
        if all(reports == 1 for r in own for _, reports in r[5].values()):
            _, report_rms = report_costs(fitted, own)
            if report_rms is None or report_rms > 1e-6:
                failures.append(f"{kernel}: the overhead per report leaves {report_rms} a call")
            checked += 1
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
    ap.add_argument("--shared-folder", default="orfd_seq",
                    help="a folder of ../shared/data whose first images are calibrated too")
    ap.add_argument("--shared-frames", type=int, default=3, help="0: the synthetic frames only")
    ap.add_argument("--options", default=",".join(OPTION_SETS))
    ap.add_argument("--out", default=CALIBRATION)
    ap.add_argument("--work")
    ap.add_argument("--self-test", action="store_true",
                    help="check the attribution and fit on made-up counts (no toolchain)")
    args = ap.parse_args()
    if not 1 <= args.frames <= 100:
        die(f"--frames must be 1..100 (got {args.frames})")
    if not 0 <= args.shared_frames <= 100:
        die(f"--shared-frames must be 0..100 (got {args.shared_frames})")
    chosen = args.options.split(",")
    for name in chosen:
        if name not in OPTION_SETS:
            die(f"--options: unknown option set '{name}' (known: {', '.join(OPTION_SETS)})")
    text = open(os.path.join(REPO, "src", "lnt", "loops.hpp")).read()
    STAGE.update({m.group(1): int(m.group(2))
                  for m in re.finditer(r'\{loop::(\w+), "\w+", (\d+),', text)})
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

    sources = [("synthetic", f"synthetic:{args.seed}", args.frames)]
    shared = os.path.join(REPO, "..", "shared", "data", args.shared_folder)
    if args.shared_frames and os.path.isdir(shared):
        sources.append((args.shared_folder, os.path.normpath(shared), args.shared_frames))
    elif args.shared_frames:
        print(f"microblaze-calibrate: {shared} not found: the synthetic frames only")
    inputs = [(tag, source) + host_side(work, tag, source, frames)
              for tag, source, frames in sources]
    counter = os.path.join(work, "trace_count")
    run([os.environ.get("CXX_HOST", "g++"), "-std=c++17", "-O2", "-o", counter,
         os.path.join(CALIBRATION, "trace_count.cpp")])

    version = run([tool("g++"), "--version"]).splitlines()[0]
    rows, stage_rows, mixes = [], [], {}
    for name in chosen:
        _, flags = OPTION_SETS[name]
        kernels, records = {}, []
        for tag, source, blob, host, host_digests, call_info, frame_names in inputs:
            elf = os.path.join(work, f"harness-{name}-{tag}.elf")
            run([tool("g++"), *COMMON_FLAGS, *flags, "-I", src, "-nostdlib", "-Wl,--no-omagic",
                 f'-DLNT_INPUT_FILE="{blob}"', "-o", elf,
                 os.path.join(CALIBRATION, "start.S"), os.path.join(CALIBRATION, "harness.cpp"),
                 os.path.join(CALIBRATION, "runtime.cpp"), os.path.join(CALIBRATION, "input.S"),
                 "-Wl,--start-group", "-lc", "-lm", "-lgcc", "-Wl,--end-group"])
            table = disassemble(tool("objdump"), elf)
            output, segments = trace(qemu, tool("strip"), elf, work, table,
                                     markers(tool("nm"), elf), counter)
            if host_events(output)[1] != host_digests:
                die(f"option set {name}, {source}: the MicroBlaze results differ from the host's")
            source_kernels, source_records = calls(host, segments, names, call_info)
            for kernel, kernel_calls in source_kernels.items():
                kernels.setdefault(kernel, []).extend(kernel_calls)
            records += [(tag, frame_names[r[1]]) + r for r in source_records]
            print(f"microblaze-calibrate: {name}, {source}: {len(segments)} markers, "
                  f"{int(sum(sum(s[1][:len(CLASSES)]) for s in segments))} instructions")
        per_trip_of, per_report_of = {}, {}
        for kernel, kernel_calls in kernels.items():
            fitted, overhead, rms, n_calls = fit(kernel, kernel_calls)
            per_report, report_rms = report_costs(
                fitted, [r for r in records if r[2] == kernel and not r[4]])
            for group, trips, per_trip, includes_call in fitted:
                rows.append((name, kernel, "+".join(group), group, n_calls, trips, per_trip, rms,
                             includes_call, overhead, per_report.get(group[0]), report_rms, None))
                if per_trip is not None:
                    per_trip_of["+".join(group)] = per_trip
            per_report_of.update(per_report)
        covered = {l for row in rows if row[0] == name for l in row[3]}
        for l in names:  # a loop reported only when it runs (halve_model) may not have run
            if l not in covered:
                rows.append((name, "", l, [l], 0, 0, None, 0.0, False, None, None, None, None))
        stage_rows += stage_totals(name, records)
        firmware_rows, firmware_mixes = measure_firmware_loops(name, flags, work, tool, qemu,
                                                               counter)
        rows += firmware_rows
        mixes[name] = (per_trip_of, per_report_of, firmware_mixes)
    os.makedirs(args.out, exist_ok=True)
    described = "; ".join(f"{source}, frames 0..{frames - 1}" for _, source, frames in
                          [(t, os.path.relpath(s, REPO) if os.path.isabs(s) else s, f)
                           for t, s, f in sources])
    write_csv(os.path.join(args.out, "loop-costs.csv"), rows, names, version, described)
    write_stage_csv(os.path.join(args.out, "stage-counts.csv"), stage_rows, version, described)
    write_mixes(os.path.join(args.out, "measured-mixes.inc"), mixes, names, version, described)


def report_costs(fitted, kernel_records):
    """Per report of a loop, the instructions by class that its trips leave over: least squares
    over the kernel's calls of (call's counts - trips x per-trip counts) on each loop's number
    of reports (loops reported alike in every call share one column, given to the first of
    them). Returns ({loop: counts per report}, rms residual per call in instructions). Given
    the firmware's calls only: the calibration's own (half sizes, K +- 1) are other call
    sites, compiled with their own set-up, and take other paths where the data decide."""
    terms = [(g, c) for g, _, c, _ in fitted if c is not None]
    if not kernel_records or len(terms) != len([f for f in fitted if f[1]]):
        return {}, None  # a term not identified: no overhead either
    anchor = lambda g: next(l for l in g if l not in FOLDED)
    y = np.array([r[6] for r in kernel_records], float)
    for group, per_trip in terms:
        trips = np.array([r[5].get(anchor(group), [0, 0])[0] for r in kernel_records], float)
        y = y - np.outer(trips, per_trip)
    columns = []  # ([loops], reports per call)
    for l in sorted({l for r in kernel_records for l in r[5]}, key=lambda l: LOOP_ORDER[l]):
        col = np.array([r[5].get(l, [0, 0])[1] for r in kernel_records], float)
        for group, c in columns:
            if np.array_equal(c, col):
                group.append(l)
                break
        else:
            columns.append(([l], col))
    a = np.column_stack([c for _, c in columns])
    coef, _, _, _ = np.linalg.lstsq(a, y, rcond=None)
    residual = (y - a @ coef)[:, :len(CLASSES)].sum(axis=1)
    return ({g[0]: coef[j] for j, (g, _) in enumerate(columns)},
            float(np.sqrt(np.mean(residual ** 2))))


# ---- the firmware's own loops (hal.cpp) ----------------------------------------------------
# loop_costs.hpp's firmware_loop entries, in their order.
FIRMWARE_LOOPS = ["copy_element", "copy_segment", "clear_block", "clear_word", "lut_store_slot",
                  "lut_load_slot", "poll_round", "irq_context", "irq_dispatch", "irq_source_scan"]
# newlib's memset, which a clear compiles to: 16 bytes a trip, then the words left over one a trip.
CLEAR_BLOCK_WORDS = 4


def elf_function(objdump, elf, symbol):
    """The instructions of function `symbol` in the linked ELF: [(address, mnemonic, operands)]."""
    listing, inside = [], False
    line_re = re.compile(r"^\s*([0-9a-f]+):\s+[0-9a-f]{8}\s+(\S+)\s*(.*)$")
    for line in run([objdump, "-d", "-C", elf]).splitlines():
        header = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if header:
            function = header.group(1)
            inside = function == symbol or function.startswith(symbol + "(") or \
                f"::{symbol}(" in function
            continue
        m = line_re.match(line) if inside else None
        if m:
            listing.append((int(m.group(1), 16), m.group(2), m.group(3).split("//")[0].strip()))
    if not listing:
        die(f"{elf}: no function {symbol} in the disassembly")
    return listing


def count_listing(listing):
    """Counts (COLUMNS) of executing `listing` once, every branch in it taken."""
    counts = np.zeros(len(COLUMNS))
    slot_next = False
    for _, mnemonic, operands in listing:
        cls, branch, _, slot = classify(mnemonic, operands)
        if slot_next:
            counts[COL["delay_slot"]] += 1
            counts[COL["delay_slot_nop"]] += mnemonic == "or" and operands == "r0, r0, r0"
        if branch:
            counts[COL["branch_taken" if slot else "branch_taken_unfilled"]] += 1
        else:
            counts[COL[cls]] += 1
        slot_next = branch and slot
    return counts


def handler_counts(objdump, elf):
    """The interrupt handler's own instructions (its prologue, the call, its epilogue, rtid):
    straight-line code, counted from the ELF (rtid and the MSR restore cannot run in user mode)."""
    listing = elf_function(objdump, elf, "lnt_interrupt_handler")
    for _, mnemonic, operands in listing:
        if classify(mnemonic, operands)[2]:
            die("lnt_interrupt_handler has a conditional branch: not straight-line code")
    if listing[-2][1] != "rtid":
        die("lnt_interrupt_handler does not end in rtid and its delay slot")
    return count_listing(listing)


def poll_round_counts(objdump, elf):
    """A poll round that is not the last: poll32's loop from its head to the backward branch
    (taken) and its delay slot, from the ELF (no device changes the register in user mode)."""
    listing = elf_function(objdump, elf, "poll32")
    for i, (address, mnemonic, operands) in enumerate(listing):
        cls, branch, cond, slot = classify(mnemonic, operands)
        target = re.search(r"(-?\d+)\s*$", operands)
        if branch and cond and target and int(target.group(1)) < 0:
            head = address + int(target.group(1))
            body = [x for x in listing if head <= x[0] <= address + (4 if slot else 0)]
            return count_listing(body)
    die("poll32 has no backward branch in the disassembly")


def hal_fit(cases, columns):
    """Least squares of the cases' counts on `columns` (names of case fields, 'one' the
    constant): the coefficients by name (each a COLUMNS vector) and the rms residual."""
    a = np.array([[1.0 if c == "one" else float(case[c]) for c in columns] for case in cases])
    y = np.array([case["counts"] for case in cases])
    coef, _, rank, _ = np.linalg.lstsq(a, y, rcond=None)
    if rank < len(columns):
        die(f"hal.cpp's cases of {cases[0]['loop']} cannot tell {', '.join(columns)} apart")
    residual = (y - a @ coef)[:, :len(CLASSES)].sum(axis=1)
    return dict(zip(columns, coef)), float(np.sqrt(np.mean(residual ** 2)))


def measure_firmware_loops(name, flags, work, tool, qemu, counter):
    """The firmware's loops for option set `name`: rows of loop-costs.csv (as calibrate's) and
    {loop: per-trip counts} of FIRMWARE_LOOPS."""
    src = os.path.join(REPO, "src")
    elf = os.path.join(work, f"hal-{name}.elf")
    run([tool("g++"), *COMMON_FLAGS, *flags, "-I", src, "-nostdlib", "-Wl,--no-omagic", "-o", elf,
         os.path.join(CALIBRATION, "start.S"), os.path.join(CALIBRATION, "hal.cpp"),
         os.path.join(CALIBRATION, "runtime.cpp"),
         "-Wl,--start-group", "-lc", "-lm", "-lgcc", "-Wl,--end-group"])
    output, segments = trace(qemu, tool("strip"), elf, work, disassemble(tool("objdump"), elf),
                             markers(tool("nm"), elf), counter)
    cases = []
    for line in output.splitlines():
        parts = line.split()
        if parts and parts[0] == "case":
            cases.append({"loop": parts[1], "trips": int(parts[2]), "segments": int(parts[3]),
                          "sources": int(parts[4])})
    ends = [counts for event, counts in segments if event == "end"]
    if [e for e, _ in segments] != ["begin", "end"] * len(cases) or len(ends) != len(cases):
        die(f"hal.cpp ({name}): {len(cases)} cases, but the markers ran "
            f"{len(segments)} times")
    for case, counts in zip(cases, ends):
        case["counts"] = np.array(counts, float)
    of = lambda loop: [c for c in cases if c["loop"] == loop]
    per_trip, rows = {}, []

    def row(term, n_calls, trips, counts, rms, overhead, status):
        per_trip[term] = counts
        rows.append((name, "firmware", term, [term], n_calls, trips, counts, rms, False, overhead,
                     None, None, status))

    c, rms = hal_fit(of("copy_element"), ["one", "trips"])
    row("copy_element", len(of("copy_element")), sum(x["trips"] for x in of("copy_element")),
        c["trips"], rms, c["one"][:len(CLASSES)].sum(), "measured")
    # A clear's words: its blocks, the words left over, and the word loop's set-up when any are
    # (a fixed part, as the call's, which the model does not charge).
    cleared = of("clear")
    for case in cleared:
        case["blocks"], case["words_left"] = divmod(case["trips"], CLEAR_BLOCK_WORDS)
        case["any_left"] = int(case["words_left"] > 0)
    c, rms = hal_fit(cleared, ["one", "blocks", "words_left", "any_left"])
    row("clear_block", len(cleared), sum(x["blocks"] for x in cleared), c["blocks"], rms,
        c["one"][:len(CLASSES)].sum(), "measured")
    row("clear_word", len(cleared), sum(x["words_left"] for x in cleared), c["words_left"], rms,
        (c["one"] + c["any_left"])[:len(CLASSES)].sum(), "measured")
    c, rms = hal_fit(of("copy_segment"), ["one", "segments", "trips"])
    row("copy_segment", len(of("copy_segment")), sum(x["segments"] for x in of("copy_segment")),
        c["segments"], rms, c["one"][:len(CLASSES)].sum(), "measured")
    # The LUT per slot (lut_words.hpp's 34 words), the compiled loop's trip: its words' moves
    # and the loop control of the slot's fields.
    for term, loop in (("lut_store_slot", "lut_store"), ("lut_load_slot", "lut_load")):
        c, rms = hal_fit(of(loop), ["one", "segments"])
        row(term, len(of(loop)), sum(x["segments"] for x in of(loop)), c["segments"], rms,
            c["one"][:len(CLASSES)].sum(), "measured")
    polled = of("poll_round")
    row("poll_round", 0, 0, poll_round_counts(tool("objdump"), elf), 0.0,
        polled[0]["counts"][:len(CLASSES)].sum(), "counted_from_elf")
    c, rms = hal_fit(of("irq_dispatch"), ["one", "sources", "trips"])
    dispatched = of("irq_dispatch")
    row("irq_context", len(dispatched), len(dispatched),
        handler_counts(tool("objdump"), elf) + c["one"], rms, None, "measured_and_elf")
    row("irq_dispatch", len(dispatched), sum(x["trips"] for x in dispatched),
        c["trips"] + c["sources"], rms, None, "measured")
    row("irq_source_scan", len(dispatched), sum(x["sources"] - x["trips"] for x in dispatched),
        c["sources"], rms, None, "measured")
    print(f"microblaze-calibrate: {name}, hal.cpp: {len(cases)} calls")
    return rows, {l: per_trip[l] for l in FIRMWARE_LOOPS}


def stage_totals(options, records):
    """Per source, frame and stage: the firmware's calls' counts and each loop's trips and
    reports (the calibration-only calls left out)."""
    totals = {}
    for tag, frame_name, kernel, frame, only, reported, counts in records:
        if only:
            continue
        stage = {STAGE[l] for l in reported}
        if len(stage) != 1:
            die(f"{kernel}: reports loops of stages {sorted(stage)}")
        key = (tag, frame, frame_name, stage.pop())
        entry = totals.setdefault(key, [0, np.zeros(len(COLUMNS)), {}])
        entry[0] += 1
        entry[1] = entry[1] + counts
        for l, (trips, reports) in reported.items():
            t = entry[2].setdefault(l, [0, 0])
            t[0] += trips
            t[1] += reports
    return [(options,) + key + tuple(v) for key, v in sorted(totals.items())]


def write_atomically(path, lines):
    partial = path + ".partial"
    with open(partial, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(partial, path)
    print(f"microblaze-calibrate: wrote {path}")


def provenance(version, described):
    return (f"{version}, {' '.join(COMMON_FLAGS)}; {described} (each frame the ROI's crop, "
            "models/microblaze/calibration/make_input.cpp); counted by qemu-microblazeel "
            "-d nochain,exec,in_asm")


def fmt(v):
    return "" if v is None else f"{v:.2f}"


def write_csv(path, rows, names, version, described):
    order = {n: i for i, n in enumerate(names + FIRMWARE_LOOPS)}
    rows.sort(key=lambda r: (list(OPTION_SETS).index(r[0]), order[r[3][0]]))
    lines = [
        f"# MicroBlaze loop costs measured by scripts/microblaze-calibrate.py: "
        f"{provenance(version, described)}",
        "# measured_*: instructions per trip (least squares over the kernel's calls); "
        "report_*: per report of the term's first loop, what the calls leave over (least "
        "squares over the calls, report_rms_instructions its residual per call)",
    ]
    header = ["options", "kernel", "term", "stage", "calls", "trips", "status",
              "measured_instructions"]
    header += [f"measured_{c}" for c in COLUMNS] + ["report_instructions"]
    header += [f"report_{c}" for c in CLASSES]
    header += ["fit_rms_instructions", "call_overhead_instructions", "report_rms_instructions"]
    lines.append(",".join(header))
    for (options, kernel, term, group, n_calls, trips, per_trip, rms, includes_call, overhead,
         per_report, report_rms, status) in rows:
        if status is not None:
            pass  # a firmware loop's (measure_firmware_loops)
        elif per_trip is None:
            status = "not_exercised" if trips == 0 else "not_identifiable"
        else:
            status = "measured_with_call" if includes_call else "measured"
        measured = [None] * len(COLUMNS) if per_trip is None else list(per_trip)
        report = [None] * len(CLASSES) if per_report is None else list(per_report[:len(CLASSES)])
        fields = [options, kernel, term, str(STAGE.get(group[0], 0)), str(n_calls), str(trips),
                  status,
                  fmt(None if per_trip is None else sum(per_trip[:len(CLASSES)]))]
        fields += [fmt(v) for v in measured]
        fields += [fmt(None if per_report is None else sum(report))] + [fmt(v) for v in report]
        fields += [f"{rms:.2f}", fmt(overhead), fmt(report_rms)]
        lines.append(",".join(fields))
    write_atomically(path, lines)


def write_stage_csv(path, stage_rows, version, described):
    lines = [
        f"# MicroBlaze instructions per stage and frame, measured by "
        f"scripts/microblaze-calibrate.py: {provenance(version, described)}",
        "# the firmware's calls only (not the calibration's half sizes, K - 1, K + 1); "
        "loops: each loop's trips and reports in them, loop:trips:reports",
    ]
    lines.append(",".join(["options", "source", "frame", "frame_name", "stage", "calls",
                           "instructions"] + COLUMNS + ["loops"]))
    for options, tag, frame, frame_name, stage, n_calls, counts, loops in stage_rows:
        loop_text = " ".join(f"{l}:{t}:{r}" for l, (t, r) in
                             sorted(loops.items(), key=lambda i: LOOP_ORDER[i[0]]))
        lines.append(",".join([options, tag, str(frame), frame_name, str(stage), str(n_calls),
                               str(int(counts[:len(CLASSES)].sum()))] +
                              [str(int(v)) for v in counts] + [loop_text]))
    write_atomically(path, lines)


def integer_counts(values):
    """Whole instructions by class whose sum is the rounded total (largest remainders). A fit
    can give a class a negative count where a path's classes vary with the data: those are
    dropped and the others scaled to the total; a negative total charges nothing."""
    raw = np.asarray(values[:len(CLASSES)], float)
    v = np.maximum(raw, 0)
    if v.sum() > 0:
        v = v * max(raw.sum(), 0) / v.sum()
    base = np.floor(v + 1e-6)
    short = int(round(v.sum() - base.sum()))
    for i in np.argsort(-(v - base), kind="stable")[:max(short, 0)]:
        base[i] += 1
    return [int(x) for x in base]


def fold_fall_through(values):
    """A firmware loop's fixed part can hold a negative taken branch and one more branch not
    taken: the last trip of a loop inside it falls through where every other trip branches back
    (the inner loop's term charges a taken branch per trip). Charged as neither: the
    instructions stay whole, the fall-through's cycles are its trips' (2 more than measured)."""
    v = np.array(values, float)
    for taken in ("branch_taken", "branch_taken_unfilled"):
        moved = min(max(-v[COL[taken]], 0), max(v[COL["branch_not_taken"]], 0))
        v[COL[taken]] += moved
        v[COL["branch_not_taken"]] -= moved
    return v


def write_mixes(path, mixes, names, version, described):
    """Every measured option set's mixes for loop_costs.cpp: LNT_OPTION_SET(name, description,
    flags) per set, then LNT_MIX(set, loop, CSV term, per trip by class (view accesses
    included), per report by class) per loop, the kernel loops' then the firmware loops'. A
    term of several loops goes to its first loop but a folded one (hist_pixel, whose trips are
    the others' sum: its entry is empty); the others of the term get empty entries."""
    lines = [
        "// Generated by scripts/microblaze-calibrate.py from its measurements (loop-costs.csv):",
        "// do not edit. Per option set its PU options and flags; per option set and loop the",
        "// CSV term it comes from, the executed instructions per trip by class (alu, load,",
        "// store, mul, bshift, div, branch_taken, branch_taken_unfilled, branch_not_taken,",
        "// fsl_put, fsl_get; view accesses included) and per report of a kernel loop, rounded",
        "// to whole instructions. The kernel loops on the frames below, the firmware's own",
        "// loops on hal.cpp's calls.",
        f"// {provenance(version, described)}",
        f'#define LNT_MEASURED_COMPILER "{version}, {" ".join(COMMON_FLAGS)}"',
        f'#define LNT_MEASURED_FRAMES "{described}"',
    ]
    for name in OPTION_SETS:
        if name in mixes:
            description, flags = OPTION_SETS[name]
            lines.append(f'LNT_OPTION_SET("{name}", "{description}", "{" ".join(flags)}")')
    zero = [0] * len(CLASSES)
    as_list = lambda v: "{" + ", ".join(str(x) for x in v) + "}"
    for name in OPTION_SETS:
        if name not in mixes:
            continue
        per_trip_of, per_report_of, firmware = mixes[name]
        for l in names:
            term = next((t for t in per_trip_of if l in t.split("+")), None)
            if term is None:
                continue
            loops = term.split("+")
            owner = next(x for x in loops if x not in FOLDED)
            trip = integer_counts(per_trip_of[term]) if l == owner else zero
            report = per_report_of.get(l)
            report = integer_counts(report) if report is not None else zero
            lines.append(f'LNT_MIX("{name}", "{l}", "{term}", {as_list(trip)}, '
                         f'{as_list(report)})')
        for l in FIRMWARE_LOOPS:
            trip = integer_counts(fold_fall_through(firmware[l]))
            lines.append(f'LNT_MIX("{name}", "{l}", "{l}", {as_list(trip)}, {as_list(zero)})')
    write_atomically(path, lines)


if __name__ == "__main__":
    main()
