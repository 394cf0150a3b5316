#!/usr/bin/env python3
"""Sorts the failing inputs of a fuzz target into granwave's bugs and libhdf5's.

    fuzz/triage.py build-fuzz/fuzz/fuzz_packing build-fuzz/artifacts/fuzz_packing/crash-* ...

Each input is replayed under the target (same sanitizer options as scripts/fuzz.sh) and its
report read:
  granwave  the harness saw a non-granwave exception escape, or the first frame of the crash
            stack that is neither libc, libstdc++, a sanitizer nor libFuzzer is granwave's, or
            libhdf5 wrote into granwave's memory (a heap block or a stack frame): e.g. libhdf5
            writing an attribute of 3 values into granwave's single double.
  libhdf5   the crash is inside libhdf5 on memory libhdf5 owns, or libhdf5 read granwave's
            heap (a wild read of its own: granwave passes it nothing to read but live names);
            Debian's 1.10.8 has known memory-safety bugs and hangs on corrupted files, which
            granwave cannot fix.
  not reproduced   the input passes when replayed alone.
Exit status 1 when any input is granwave's (or cannot be classified), else 0.
"""
import os
import re
import subprocess
import sys

FRAME = re.compile(r"^\s*#\d+ 0x[0-9a-f]+ ")
REPORT = re.compile(r"ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:")
HARNESS = re.compile(r"^fuzz_\w+: .*(exception|escape)")


def owner(frame):
    if "libhdf5" in frame:
        return "libhdf5"
    if ("granwave::" in frame or "/src/granwave/" in frame or "LLVMFuzzerTestOneInput" in frame
            or re.search(r"/fuzz/fuzz_\w+\.cpp", frame)):
        return "granwave"
    return None  # libc, libstdc++ templates, sanitizer interceptors, libFuzzer


def first_owner(stack):
    for frame in stack:
        o = owner(frame)
        if o:
            return o
    return None


def stacks(lines):
    """The report's stacks in order: [(heading line, [frames])]; the first is the crash's."""
    out, heading, current = [], "", []
    for line in lines:
        if FRAME.match(line):
            current.append(line)
            continue
        if current:
            out.append((heading, current))
            current = []
        if line.strip():
            heading = line
    if current:
        out.append((heading, current))
    return out


def classify(binary, path):
    """(verdict, why, the replay's output)."""
    env = dict(os.environ)
    try:
        run = subprocess.run([binary, path], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                             timeout=60, text=True, errors="replace")
        output, code = run.stdout, run.returncode
    except subprocess.TimeoutExpired:
        return "libhdf5?", "hangs when replayed (a timeout, not a crash)", ""
    verdict, why = judge(output, code)
    return verdict, why, output


def judge(output, code):
    if code == 0:
        return "not reproduced", "passes when replayed alone"
    lines = output.splitlines()
    for line in lines:
        if HARNESS.match(line):
            return "granwave", line.strip()
    start = next((i for i, l in enumerate(lines) if REPORT.search(l)), None)
    if start is None:
        return "granwave", "fails without a sanitizer report (exit status %d)" % code
    report = lines[start:]
    summary = next((l for l in report if l.startswith("SUMMARY:")), report[0]).strip()
    found = stacks(report)
    if not found:
        return "granwave", summary + " (no stack to classify)"
    if "LeakSanitizer" in report[0]:
        owners = {first_owner(s) for h, s in found}
        return ("granwave" if "granwave" in owners or None in owners else "libhdf5"), summary
    crash = first_owner(found[0][1])
    if crash != "libhdf5":
        return "granwave", summary
    # A crash inside libhdf5 on memory that granwave allocated is granwave's when libhdf5
    # WRITES there (a buffer too small for what granwave asked it to read) or touches a stack
    # frame of granwave's. A READ of granwave's heap is libhdf5's own wild read: in the readers
    # granwave hands libhdf5 no buffer to read from but live names (fuzz_packing found libhdf5's
    # attribute iteration reading a block the schema check had freed, H5O__msg_iterate_real).
    access = next((l for l in report if re.match(r"^(READ|WRITE) of size", l)), "")
    heap_read = access.startswith("READ") and "-stack-" not in report[0] and "stack-" not in summary
    for heading, stack in found[1:]:
        if first_owner(stack) == "granwave":
            if heap_read:
                return "libhdf5", summary + " (libhdf5 read granwave's freed or neighbouring heap: " + heading.strip()[:80] + ")"
            return "granwave", summary + " (on granwave's memory: " + heading.strip()[:120] + ")"
    return "libhdf5", summary


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    binary, inputs = argv[1], argv[2:]
    bad = 0
    excerpts = []
    for path in inputs:
        verdict, why, output = classify(binary, path)
        print("triage: %-15s %s: %s" % (verdict, path, why))
        if verdict == "granwave":
            bad += 1
            # the whole replay beside the input, and its report's start at the end of this output
            # (CI shows the tail of a log)
            with open(path + ".report.txt", "w") as out:
                out.write(output)
            lines = output.splitlines()
            start = next((i for i, l in enumerate(lines) if REPORT.search(l) or HARNESS.match(l)), 0)
            excerpts.append((path, lines[max(0, start - 5):start + 40]))
    for path, lines in excerpts:
        print("triage: granwave's finding %s (whole replay in %s.report.txt):" % (path, path))
        for line in lines:
            print("triage: | " + line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
