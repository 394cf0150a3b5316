#!/usr/bin/python3
"""Fault sweep: try granwave the way a careful but unlucky user would, and classify each outcome.

Usage:
    /usr/bin/python3 scripts/fault_sweep.py --binary PATH/granwave [--work /tmp/sweep]
                                            [--only CATEGORY] [--timeout 60]

CATEGORY is one of: config, files, packing, folder, interrupt (repeatable, or comma separated).
Each scenario runs in its own sandbox, WORK/<category>/<name>/ (recreated every time; left there for
inspection); stdout/stderr of every command are in WORK/_logs/. Reference folders (a good small run,
a 300-layer run) are made with the binary under test in WORK/_golden/ at the start of the categories
that need them. One line per scenario, then a Markdown table (also written to WORK/table.md).

Needs only the standard library, numpy and h5py (Debian's python3-numpy / python3-h5py). Runs one
granwave at a time (except in the concurrency scenario), with OMP_NUM_THREADS=1 and --threads 1, each
under a 4 GiB address-space limit (so an absurd allocation fails instead of exhausting the machine).
Commands on the 400-layer cases (concurrency, wave-loop interruption, SIGKILL + resume) get 3 x
--timeout, since they take about 30 s on a loaded 2-core machine.

Classes (see classify()):
    hang          the command did not end within its timeout (it is killed)
    crash         died by a signal it did not handle (returncode < 0, exit 134/139), stderr with
                  "terminate called", "Segmentation", "Aborted", "HDF5-DIAG" or an uncaught-exception
                  trace; or a *.tmp-* file left behind
    data lost     a file that existed before the command (and that it was not asked to replace) was
                  changed or removed, or a concurrent command's results were replaced by another's
    wrong meaning a bad input (corrupted/altered file, invalid config) exited 0, or 3 where it should
                  have been refused up front
    valid refused a valid input did not exit 0
    clean error   a bad input refused with exit 2 and a one-line "granwave: error: ..." on stderr
    as intended   a valid input that exited 0 with the expected files (for an interruption: exit
                  130 with a message and the folder as it was; or it finished before the signal)
    other         none of the above (e.g. exit 1, a multi-line message, a sweep error); the reason
                  says what
"""

from __future__ import annotations

import argparse
import dataclasses
import fnmatch
import hashlib
import os
import random
import re
import resource
import shutil
import signal
import subprocess
import sys
import time
import traceback
from pathlib import Path
from typing import Callable, Optional

import h5py
import numpy as np

# ----------------------------------------------------------------------------------------------
# classes and table

HANG = "hang"
CRASH = "crash"
DATA_LOST = "data lost"
WRONG = "accepted with a wrong meaning"
REFUSED = "valid input refused"
CLEAN = "clean error"
INTENDED = "ran as intended"
OTHER = "other"
SKIPPED = "skipped"

COLUMNS = [CLEAN, INTENDED, CRASH, HANG, WRONG, DATA_LOST, REFUSED, OTHER]
HEADERS = {CLEAN: "clean errors", INTENDED: "ran as intended", CRASH: "crashes", HANG: "hangs",
           WRONG: "accepted with a wrong meaning", DATA_LOST: "data lost",
           REFUSED: "valid input refused", OTHER: "other"}
CATEGORIES = ["config", "files", "packing", "folder", "interrupt"]

CRASH_MARKERS = ["terminate called", "Segmentation", "Aborted", "HDF5-DIAG", "what():",
                 "Traceback (most recent call last)", "AddressSanitizer", "core dumped"]

SMALL_CASE = 'name = "sweep"\n[packing]\nlayers = 30\n'
SLOW_CASE = 'name = "slow"\n[packing]\nlayers = 200\npolydispersity = 2.0\n'
LONG_CASE = 'name = "A"\n[packing]\nlayers = 400\n'
BIG300_CASE = 'name = "big"\n[packing]\nlayers = 300\n'
DISK_CASE = 'name = "disk"\n[packing]\nlayers = 60\n'

LONG = 3  # timeout multiplier for the 400-layer commands

# ----------------------------------------------------------------------------------------------
# data structures


@dataclasses.dataclass
class Outcome:
    """What one command did."""
    args: list
    returncode: Optional[int]
    stdout: str
    stderr: str
    timed_out: bool
    seconds: float
    signal_sent: Optional[str] = None   # e.g. "SIGINT@0.5s", or "SIGINT@0.5s (already ended)"
    signal_delivered: bool = False


@dataclasses.dataclass
class Result:
    category: str
    name: str
    command: str
    exit: str
    cls: str
    reason: str


@dataclasses.dataclass
class Scenario:
    """One scenario.

    expectation: 'refuse'    bad input: should be refused (exit 2, one-line message)
                 'valid'     valid input: should exit 0 and write expect_files
                 'either'    folder-safety cases: running (exit 0) or a clean refusal are both fine;
                             what matters is that no file is lost
                 'interrupt' a signal is sent (signal=(SIG, delay)): exit 130 with a message, no
                             temporaries, no new files but allow_new
    setup(sandbox, ctx) prepares the sandbox; command is the argument list after the binary, run in
    the sandbox. action(ctx, sandbox) replaces command + classify for multi-command scenarios and
    returns a Result itself.
    """
    category: str
    name: str
    setup: Callable
    command: list = dataclasses.field(default_factory=list)
    expectation: str = "refuse"
    expect_files: tuple = ()
    may_change: tuple = ()          # globs (relative to the sandbox) the command was asked to replace
    allow_new: tuple = ()           # globs of new files allowed after an interruption
    ignore: tuple = ("*.granwave.lock",)   # globs left out of the before/after comparison
    upfront: bool = True            # bad input that should be refused before running (exit 3 = wrong)
    signal: Optional[tuple] = None  # (signal.SIGINT, 0.5)
    timeout_factor: float = 1.0
    action: Optional[Callable] = None
    teardown: Optional[Callable] = None
    note: Optional[Callable] = None   # note(outcome, sandbox, cls) -> str appended to the reason


class Skip(Exception):
    pass


# ----------------------------------------------------------------------------------------------
# runner


def _limits():
    """In the child, before exec: the default dispositions of SIGINT/SIGTERM (a sweep started
    in the background of a non-interactive shell inherits SIGINT ignored, and granwave would
    inherit that too), a 4 GiB address space, no core files."""
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGQUIT):
        signal.signal(s, signal.SIG_DFL)
    try:
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
    except (ValueError, OSError):
        pass
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


class Ctx:
    def __init__(self, binary: Path, work: Path, timeout: float):
        self.binary = binary
        self.work = work
        self.timeout = timeout
        self.env = dict(os.environ, OMP_NUM_THREADS="1")
        self.logs = work / "_logs"
        self.logs.mkdir(parents=True, exist_ok=True)
        self._golden = {}
        self._counter = 0

    # -- processes -----------------------------------------------------------------------------
    def start(self, args, cwd, tag):
        self._counter += 1
        base = self.logs / f"{self._counter:04d}-{tag}"
        out = open(f"{base}.out", "w+")
        err = open(f"{base}.err", "w+")
        p = subprocess.Popen([str(self.binary)] + [str(a) for a in args], cwd=str(cwd),
                             stdout=out, stderr=err, stdin=subprocess.DEVNULL, env=self.env,
                             start_new_session=True, preexec_fn=_limits)
        p._sweep = (out, err, time.monotonic(), list(args))
        return p

    def finish(self, p, timeout, signal_sent=None, delivered=False) -> Outcome:
        out, err, t0, args = p._sweep
        timed_out = False
        remaining = max(0.1, timeout - (time.monotonic() - t0))
        try:
            p.wait(remaining)
        except subprocess.TimeoutExpired:
            timed_out = True
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait()
        seconds = time.monotonic() - t0
        out.seek(0)
        err.seek(0)
        o = Outcome(args, p.returncode, out.read(), err.read(), timed_out, seconds, signal_sent,
                    delivered)
        out.close()
        err.close()
        return o

    def run(self, args, cwd, tag="cmd", timeout=None, sig=None) -> Outcome:
        timeout = timeout or self.timeout
        p = self.start(args, cwd, tag)
        sent, delivered = None, False
        if sig is not None:
            signum, delay = sig
            try:
                p.wait(delay)
                sent = f"{signal.Signals(signum).name}@{delay}s (already ended)"
            except subprocess.TimeoutExpired:
                p.send_signal(signum)
                sent, delivered = f"{signal.Signals(signum).name}@{delay}s", True
        return self.finish(p, timeout, sent, delivered)

    # -- reference folders ---------------------------------------------------------------------
    def golden(self, which) -> Path:
        """Reference folders made with the binary under test (once per sweep)."""
        if which in self._golden:
            if isinstance(self._golden[which], Exception):
                raise self._golden[which]
            return self._golden[which]
        root = self.work / "_golden" / which
        shutil.rmtree(root, ignore_errors=True)
        root.mkdir(parents=True)
        try:
            if which == "small":
                (root / "case.toml").write_text(SMALL_CASE)
                steps = [["relax", "case.toml", "--out", "relax", "--threads", "1", "--quiet"],
                         ["run", "case.toml", "--packing", "relax/packing.h5", "--out", "run",
                          "--threads", "1", "--quiet"],
                         ["analyse", "run"]]
                t = self.timeout
            elif which == "big300":
                (root / "case.toml").write_text(BIG300_CASE)
                steps = [["run", "case.toml", "--out", "run", "--threads", "1", "--quiet"]]
                t = self.timeout * LONG
            else:
                raise ValueError(which)
            for s in steps:
                o = self.run(s, root, f"golden-{which}", timeout=t)
                if o.returncode != 0:
                    raise RuntimeError(f"golden {which}: `granwave {' '.join(s)}` exit "
                                       f"{o.returncode}: {first_line(o.stderr)}")
            self._golden[which] = root
            return root
        except Exception as e:  # remember, so that every scenario needing it reports it
            self._golden[which] = e
            raise


# ----------------------------------------------------------------------------------------------
# file-state helpers


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def matches(rel: str, globs) -> bool:
    return any(fnmatch.fnmatch(rel, g) or fnmatch.fnmatch("/" + rel, g) for g in globs)


def snapshot(sandbox: Path, ignore=()) -> dict:
    state = {}
    for dirpath, _dirs, files in os.walk(sandbox):
        for fn in files:
            p = Path(dirpath) / fn
            rel = str(p.relative_to(sandbox))
            if matches(rel, ignore) or p.is_symlink() or not p.is_file():
                continue
            state[rel] = sha256(p)
    return state


def temporaries(sandbox: Path) -> list:
    return sorted(str(p.relative_to(sandbox)) for p in sandbox.rglob("*.tmp-*"))


def first_line(text: str) -> str:
    for line in text.splitlines():
        if line.strip():
            return line.strip()[:160]
    return ""


def one_line_error(stderr: str) -> bool:
    lines = [l for l in stderr.splitlines() if l.strip()]
    return len(lines) == 1 and lines[0].startswith("granwave: error: ")


def exit_str(o: Outcome) -> str:
    if o.timed_out:
        return "timeout"
    if o.returncode is not None and o.returncode < 0:
        return signal.Signals(-o.returncode).name
    return str(o.returncode)


def crash_reason(o: Outcome) -> Optional[str]:
    rc = o.returncode
    marker = next((l.strip()[:120] for l in o.stderr.splitlines()
                   if any(m in l for m in CRASH_MARKERS)), None)
    if rc is not None and rc < 0:
        return f"died by {signal.Signals(-rc).name}" + (f": {marker}" if marker else "")
    if rc in (134, 139):
        return f"exit {rc} (abort/segfault)" + (f": {marker}" if marker else "")
    for m in CRASH_MARKERS:
        if m in o.stderr:
            line = next((l for l in o.stderr.splitlines() if m in l), m)
            return f"stderr: {line.strip()[:140]}"
    return None


def speed_note(o: Outcome, _sandbox, _cls) -> str:
    m = re.search(r"first peak ([-\d.eE+]+)", o.stdout + o.stderr)
    return f"(first peak {m.group(1)} m/s)" if m else ""


# ----------------------------------------------------------------------------------------------
# classifier (single-command scenarios)


def classify(sc: Scenario, o: Outcome, before: dict, after: dict, tmps: list,
             sandbox: Path) -> tuple:
    """Returns (class, reason). The rules, in order of precedence:"""
    # 1. hang
    if o.timed_out:
        return HANG, f"did not end within {sc.timeout_factor * CTX.timeout:.0f} s (killed)"
    # 2. crash (an unhandled signal, abort/segfault, a crash trace, a temporary left behind)
    why = crash_reason(o)
    if why:
        return CRASH, why
    if tmps:
        return CRASH, f"left temporaries: {', '.join(tmps[:3])}"
    # 3. data lost: a pre-existing file changed or removed (other than those asked to replace)
    lost = [f for f, h in before.items()
            if not matches(f, sc.may_change) and after.get(f) != h]
    if lost:
        gone = [f for f in lost if f not in after]
        changed = [f for f in lost if f in after]
        parts = ([f"removed {', '.join(gone[:3])}"] if gone else []) + \
                ([f"changed {', '.join(changed[:3])}"] if changed else [])
        return DATA_LOST, "; ".join(parts) + f" (exit {exit_str(o)})"
    new = sorted(set(after) - set(before))
    rc = o.returncode
    msg = first_line(o.stderr) or first_line(o.stdout)
    # 4. by expectation
    if sc.expectation == "refuse":
        if rc == 0:
            return WRONG, f"bad input accepted (exit 0): {first_line(o.stdout)}"
        if rc == 3 and sc.upfront:
            return WRONG, f"bad input not refused up front, ran and failed (exit 3): {msg}"
        if rc == 2 and one_line_error(o.stderr):
            extra = f" [new files: {', '.join(new[:3])}]" if new else ""
            return CLEAN, msg + extra
        if rc == 2:
            return OTHER, f"refused (exit 2) but not with one 'granwave: error:' line: {msg}"
        return OTHER, f"exit {rc}: {msg}"
    if sc.expectation == "valid":
        if rc != 0:
            return REFUSED, f"exit {rc}: {msg}"
        missing = [f for f in sc.expect_files if not (sandbox / f).exists()]
        if missing:
            return OTHER, f"exit 0 but missing {', '.join(missing)}"
        return INTENDED, first_line(o.stdout) or "exit 0"
    if sc.expectation == "either":
        if rc == 0:
            return INTENDED, "ran; no user file touched"
        if rc == 2 and one_line_error(o.stderr):
            return CLEAN, msg
        return OTHER, f"exit {rc}: {msg}"
    if sc.expectation == "interrupt":
        unexpected = [f for f in new if not matches(f, sc.allow_new)]
        if rc == 0 and not o.signal_delivered:
            return INTENDED, "finished before the signal"
        if rc == 130:
            if not o.stderr.strip() and not o.stdout.strip():
                return OTHER, "exit 130 without a message"
            if unexpected:
                return OTHER, f"exit 130 but left new files: {', '.join(unexpected[:3])}"
            kept = [f for f in new if matches(f, sc.allow_new)]
            return INTENDED, (f"exit 130: {first_line(o.stderr) or first_line(o.stdout)}"
                              + (f" [kept {', '.join(kept[:2])}]" if kept else ""))
        return OTHER, f"exit {rc} after {o.signal_sent}: {msg}"
    raise ValueError(sc.expectation)


def run_scenario(ctx: Ctx, sc: Scenario) -> Result:
    sandbox = ctx.work / sc.category / sc.name
    cmd = "granwave " + " ".join(str(a) for a in sc.command) if sc.command else "(several)"
    if sc.signal:
        cmd += f"  <- {signal.Signals(sc.signal[0]).name} after {sc.signal[1]} s"
    try:
        if sandbox.exists():
            subprocess.run(["umount", "-q", str(sandbox / "disk")], stderr=subprocess.DEVNULL)
            shutil.rmtree(sandbox)
        sandbox.mkdir(parents=True)
        try:
            sc.setup(sandbox, ctx)
            if sc.action:
                return sc.action(ctx, sandbox, sc)
            before = snapshot(sandbox, sc.ignore)
            o = ctx.run(sc.command, sandbox, f"{sc.category}-{sc.name}",
                        timeout=ctx.timeout * sc.timeout_factor, sig=sc.signal)
            after = snapshot(sandbox, sc.ignore)
            cls, reason = classify(sc, o, before, after, temporaries(sandbox), sandbox)
            if sc.note:
                n = sc.note(o, sandbox, cls)
                if n:
                    reason = f"{reason} {n}"
            return Result(sc.category, sc.name, cmd, exit_str(o), cls, reason)
        finally:
            if sc.teardown:
                sc.teardown(sandbox, ctx)
    except Skip as e:
        return Result(sc.category, sc.name, cmd, "-", SKIPPED, str(e))
    except Exception as e:  # a failing scenario never stops the sweep
        tb = traceback.format_exception_only(type(e), e)[-1].strip()
        return Result(sc.category, sc.name, cmd, "-", OTHER, f"sweep error: {tb}"[:300])


# ----------------------------------------------------------------------------------------------
# helpers for setups


def write_case(path: Path, text: str):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def case_with(overrides: dict) -> str:
    """The small case (name "sweep", 30 layers) with dotted keys overridden; values are TOML
    literals (strings), written as they are."""
    sections = {"": {"name": '"sweep"'}, "packing": {"layers": "30"}}
    for key, val in overrides.items():
        sec, k = key.split(".", 1) if "." in key else ("", key)
        sections.setdefault(sec, {})[k] = val
    out = [f"{k} = {v}" for k, v in sections[""].items()]
    for sec, kv in sections.items():
        if sec:
            out.append(f"[{sec}]")
            out += [f"{k} = {v}" for k, v in kv.items()]
    return "\n".join(out) + "\n"


def copy_run_folder(ctx, dest: Path, with_packing=True, with_analysis=False):
    g = ctx.golden("small")
    dest.mkdir(parents=True, exist_ok=True)
    for f in (g / "run").iterdir():
        if f.name == "analysis.h5" and not with_analysis:
            continue
        if f.is_file() and not f.name.startswith("."):
            shutil.copy2(f, dest / f.name)
    if with_packing:
        shutil.copy2(g / "relax" / "packing.h5", dest / "packing.h5")


def copy_packing(ctx, dest: Path):
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(ctx.golden("small") / "relax" / "packing.h5", dest)


def rewrite_same_bytes(path: Path, name: str, file_type):
    """Replace dataset `name` by one of type file_type holding the very same raw bytes (what a
    checksum over the raw data cannot see): the bytes are written with file_type as memory type,
    so HDF5 converts nothing."""
    with h5py.File(path, "r+") as f:
        ds = f[name]
        raw = np.empty(ds.shape, dtype="<f8")
        ds.id.read(h5py.h5s.ALL, h5py.h5s.ALL, raw, mtype=ds.id.get_type())
        if ds.id.get_type().get_order() != h5py.h5t.ORDER_LE or raw.dtype.itemsize != 8:
            raise RuntimeError(f"{name}: not a little-endian 8-byte dataset")
        attrs = {k: ds.attrs[k] for k in ds.attrs}
        shape = ds.shape
        del f[name]
        space = h5py.h5s.create_simple(shape)
        new = h5py.h5d.create(f.id, name.encode(), file_type, space)
        new.write(h5py.h5s.ALL, h5py.h5s.ALL, np.ascontiguousarray(raw), mtype=file_type)
        for k, v in attrs.items():
            f[name].attrs[k] = v


def ebias_type():
    t = h5py.h5t.IEEE_F64LE.copy()
    t.set_ebias(1022)
    return t


def big_endian_type():
    return h5py.h5t.IEEE_F64BE.copy()


def corrupt_middle(path: Path, nbytes=64, seed=12345):
    rng = random.Random(seed)
    size = path.stat().st_size
    with open(path, "r+b") as f:
        f.seek(size // 2)
        f.write(bytes(rng.randrange(256) for _ in range(nbytes)))


def add_extra_element(path: Path, name: str):
    with h5py.File(path, "r+") as f:
        a = f[name][...]
        attrs = {k: f[name].attrs[k] for k in f[name].attrs}
        step = a[-1] - a[-2] if a.size > 1 else 1.0
        del f[name]
        f.create_dataset(name, data=np.append(a, a[-1] + step))
        for k, v in attrs.items():
            f[name].attrs[k] = v


def h5_edit(path: Path, fn):
    with h5py.File(path, "r+") as f:
        fn(f)


def replace_dataset(f, name, data):
    attrs = {k: f[name].attrs[k] for k in f[name].attrs}
    dtype = f[name].dtype
    del f[name]
    f.create_dataset(name, data=np.asarray(data, dtype=dtype))
    for k, v in attrs.items():
        f[name].attrs[k] = v


def drop_checksum(f):
    if "checksum" in f.attrs:
        del f.attrs["checksum"]


# ----------------------------------------------------------------------------------------------
# 1. config


RUN_SMALL = ["run", "case.toml", "--out", "out", "--threads", "1", "--quiet"]


def config_keys(ctx) -> list:
    """(key, type, allowed) from the Markdown table `granwave config` prints."""
    o = ctx.run(["config"], ctx.work, "config-table")
    keys = []
    for line in o.stdout.splitlines():
        m = re.match(r"\|\s*`([^`]+)`\s*\|\s*(\w+)\s*\|", line)
        if m:
            cells = [c.strip() for c in line.split("|")]
            allowed = cells[5] if len(cells) > 5 else ""
            keys.append((m.group(1), m.group(2), allowed))
    return keys


def inside_documented_range(value: str, allowed: str) -> bool:
    """Whether a value satisfies the 'allowed' column (">= 0", "> 0 and <= 0.5", "any").
    Only for annotating the reason: the sweep still expects the generic extremes to be refused."""
    if not allowed:
        return False
    if allowed.strip() == "any":
        return True
    try:
        x = float(value)
    except ValueError:
        return False
    if not np.isfinite(x):
        return False
    ops = {">=": lambda a, b: a >= b, "<=": lambda a, b: a <= b,
           ">": lambda a, b: a > b, "<": lambda a, b: a < b}
    for part in allowed.split(" and "):
        m = re.fullmatch(r"\s*(>=|<=|>|<)\s*([-+\d.eE]+)\s*", part)
        if not m:
            return False
        if not ops[m.group(1)](x, float(m.group(2))):
            return False
    return True


def config_scenarios(ctx) -> list:
    def sc(name, overrides, expectation="refuse"):
        def setup(sb, _ctx, overrides=overrides):
            write_case(sb / "case.toml", case_with(overrides))
        return Scenario("config", name, setup, RUN_SMALL, expectation,
                        expect_files=("out/results.h5",) if expectation == "valid" else ())

    explicit = [
        ({"wave.duration": "1e12"}),
        ({"wave.duration": "1e300"}),
        ({"wave.time_step": "1e-320"}),
        ({"contact.stiffness": "1e-300"}),
        ({"wave.sample_interval": "1e300"}),
        ({"wave.time_step": "1e-7", "wave.sample_interval": "1.5e-7"}),
        ({"wave.excited_layer": "4294967297"}),
        ({"wave.excited_layer": "2147483648"}),
        ({"wave.excited_layer": "4294967326"}),
        ({"contact.damping": "25"}),
        ({"packing.radius": "1e-320"}),
    ]
    valid = [
        ({"wave.velocity": "0"}),
        ({"wave.velocity": "1e-12"}),
        ({"wave.time_step": "1e-7", "wave.sample_interval": "2e-7"}),
    ]

    def label(ov):
        return ",".join(f"{k}={v}" for k, v in ov.items())

    out = [sc(label(ov), ov) for ov in explicit] + [sc(label(ov), ov, "valid") for ov in valid]
    seen = {label(ov) for ov in explicit}
    try:
        keys = config_keys(ctx)
    except Exception as e:
        keys = []
        print(f"# could not read `granwave config`: {e}", flush=True)
    if not keys:
        print("# `granwave config` printed no key table; generic config scenarios left out",
              flush=True)
    for key, typ, allowed in keys:
        if typ == "integer":
            values = ["2147483648", "4294967297", "9223372036854775808"]
        elif typ == "number":
            values = ["1e-320", "1e300", "inf"]
        else:
            continue  # string keys are skipped
        for v in values:
            ov = {key: v}
            if label(ov) not in seen:
                seen.add(label(ov))
                s = sc(label(ov), ov)
                if inside_documented_range(v, allowed):
                    s.note = (lambda o, sb, cls, a=allowed:
                              f"[note: {v} is inside the documented range '{a}']"
                              if cls == WRONG else "")
                out.append(s)
    return out


# ----------------------------------------------------------------------------------------------
# 2. files (integrity)


def files_scenarios(ctx) -> list:
    S = []

    def results_damage(name, damage, cmd="analyse", expectation="refuse"):
        def setup(sb, ctx):
            copy_run_folder(ctx, sb / "run")
            damage(sb / "run" / "results.h5")
        if cmd == "analyse":
            command = ["analyse", "run"]
            files = ("run/analysis.h5",)
        else:
            command = ["info", "run/results.h5"]
            files = ()
        S.append(Scenario("files", f"{name}-{cmd}", setup, command, expectation,
                          expect_files=files if expectation == "valid" else (),
                          note=speed_note))

    def packing_damage(name, damage, cmd="run", expectation="refuse"):
        def setup(sb, ctx):
            write_case(sb / "case.toml", SMALL_CASE)
            copy_packing(ctx, sb / "p.h5")
            damage(sb / "p.h5")
        if cmd == "run":
            command = ["run", "case.toml", "--packing", "p.h5", "--out", "o", "--threads", "1",
                       "--quiet"]
            files = ("o/results.h5",)
        else:
            command = ["info", "p.h5"]
            files = ()
        S.append(Scenario("files", f"{name}-{cmd}", setup, command, expectation,
                          expect_files=files if expectation == "valid" else ()))

    # same raw bytes, another meaning (the checksum over the bytes stays valid)
    results_damage("results-time-ebias1022", lambda p: rewrite_same_bytes(p, "time", ebias_type()))
    results_damage("results-layer_z-ebias1022",
                   lambda p: rewrite_same_bytes(p, "layer_z", ebias_type()))
    results_damage("results-sigma_zz-bigendian",
                   lambda p: rewrite_same_bytes(p, "sigma_zz", big_endian_type()))
    packing_damage("packing-radius-ebias1022",
                   lambda p: rewrite_same_bytes(p, "radius", ebias_type()))
    packing_damage("packing-radius-bigendian",
                   lambda p: rewrite_same_bytes(p, "radius", big_endian_type()))
    # attributes and groups
    foo = lambda p: h5_edit(p, lambda f: f.attrs.__setitem__("foo", "bar"))
    note = lambda p: h5_edit(p, lambda f: f.attrs.__setitem__("user_note", "checked by hand"))

    def user_group(p):
        def fn(f):
            g = f.create_group("user")
            g.create_dataset("my_numbers", data=np.arange(5.0))
        h5_edit(p, fn)

    results_damage("results-root-attr-foo", foo, cmd="info")
    results_damage("results-root-attr-foo", foo)
    results_damage("results-user_note", note, cmd="info", expectation="valid")
    results_damage("results-user_note", note, expectation="valid")
    results_damage("results-user-group", user_group, cmd="info", expectation="valid")
    results_damage("results-user-group", user_group, expectation="valid")
    packing_damage("packing-root-attr-foo", foo)
    packing_damage("packing-user_note", note, expectation="valid")
    packing_damage("packing-user-group", user_group, expectation="valid")
    # raw corruption and dataspace changes
    results_damage("results-random-bytes", corrupt_middle)
    results_damage("results-random-bytes", corrupt_middle, cmd="info")
    packing_damage("packing-random-bytes", corrupt_middle)
    results_damage("results-layer_z-extra-element", lambda p: add_extra_element(p, "layer_z"))
    results_damage("results-time-extra-element", lambda p: add_extra_element(p, "time"))
    packing_damage("packing-radius-extra-element", lambda p: add_extra_element(p, "radius"))
    return S


# ----------------------------------------------------------------------------------------------
# 3. packing contents (checksum deleted, as a user with h5py could)


def packing_scenarios(ctx) -> list:
    S = []
    cmd = ["run", "case.toml", "--packing", "p.h5", "--out", "o", "--threads", "1", "--quiet"]

    def mobile_pair(f):
        frozen = f["frozen"][...]
        pos = f["position"][...]
        mob = np.flatnonzero(frozen == 0)
        k = int(mob[len(mob) // 2])
        d = np.linalg.norm(pos[mob] - pos[k], axis=1)
        d[mob == k] = np.inf
        j = int(mob[int(np.argmin(d))])
        return k, j, pos

    def on_top(f):
        k, j, pos = mobile_pair(f)
        pos[k] = pos[j]
        replace_dataset(f, "position", pos)

    def one_micron(f):
        k, j, pos = mobile_pair(f)
        pos[k] = pos[j] + np.array([1e-6, 0.0, 0.0])
        replace_dataset(f, "position", pos)

    def outside(f):
        k, _j, pos = mobile_pair(f)
        hi = f["box/hi"][...]
        pos[k, 2] = hi[2] + 0.01
        replace_dataset(f, "position", pos)

    def density(f):
        f.attrs["density"] = f.attrs["density"] * 2

    def unfreeze(f):
        replace_dataset(f, "frozen", np.zeros_like(f["frozen"][...]))

    def layers(f):
        f.attrs["layers"] = f.attrs["layers"] + 1

    def periodic_z(f):
        p = f["box/periodic"][...]
        p[2] = 1
        replace_dataset(f, "box/periodic", p)

    def drop16(f):
        n = f["radius"].shape[0]
        for name in list(f.keys()):
            if isinstance(f[name], h5py.Dataset) and f[name].shape and f[name].shape[0] == n:
                replace_dataset(f, name, f[name][...][: n - 16])

    edits = [("on-top-of-another", on_top), ("1um-from-another", one_micron),
             ("outside-the-box", outside), ("density-doubled", density),
             ("frozen-cleared", unfreeze), ("layers-plus-1", layers),
             ("periodic-z-1", periodic_z), ("last-16-removed", drop16)]

    for name, fn in edits:
        def setup(sb, ctx, fn=fn):
            write_case(sb / "case.toml", SMALL_CASE)
            copy_packing(ctx, sb / "p.h5")

            def edit(f):
                drop_checksum(f)
                fn(f)
            h5_edit(sb / "p.h5", edit)
        S.append(Scenario("packing", name, setup, cmd, "refuse"))

    def setup_unchecked(sb, ctx):
        write_case(sb / "case.toml", SMALL_CASE)
        copy_packing(ctx, sb / "p.h5")
        h5_edit(sb / "p.h5", drop_checksum)
    S.append(Scenario("packing", "no-checksum-accept-unchecked", setup_unchecked,
                      cmd + ["--accept-unchecked"], "valid", expect_files=("o/results.h5",)))
    return S


# ----------------------------------------------------------------------------------------------
# 4. folder safety


def results_name(path: Path) -> Optional[str]:
    try:
        with h5py.File(path, "r") as f:
            v = f.attrs.get("name")
            return v.decode() if isinstance(v, bytes) else (str(v) if v is not None else None)
    except Exception:
        return None


def concurrent_action(ctx, sb, sc, case_a=LONG_CASE) -> Result:
    """A (long) starts, B (small) starts 0.3 s later on the same --out, without --force."""
    write_case(sb / "A.toml", case_a)
    write_case(sb / "B.toml", SMALL_CASE.replace('"sweep"', '"B"'))
    argsA = ["run", "A.toml", "--out", "out", "--threads", "1", "--quiet"]
    argsB = ["run", "B.toml", "--out", "out", "--threads", "1", "--quiet"]
    cmd = f"granwave {' '.join(argsA)} & (0.3 s) granwave {' '.join(argsB)}"
    pA = ctx.start(argsA, sb, "folder-concurrent-A")
    time.sleep(0.3)
    pB = ctx.start(argsB, sb, "folder-concurrent-B")
    oB = ctx.finish(pB, ctx.timeout)
    oA = ctx.finish(pA, ctx.timeout * LONG)
    ex = f"A={exit_str(oA)},B={exit_str(oB)}"
    if oA.timed_out or oB.timed_out:
        return Result(sc.category, sc.name, cmd, ex, HANG, "a command did not end in time")
    for tag, o in (("A", oA), ("B", oB)):
        why = crash_reason(o)
        if why:
            return Result(sc.category, sc.name, cmd, ex, CRASH, f"{tag}: {why}")
    tmps = temporaries(sb)
    if tmps:
        return Result(sc.category, sc.name, cmd, ex, CRASH, f"left temporaries {tmps[:3]}")
    name = results_name(sb / "out" / "results.h5")
    if oA.returncode == 0 and oB.returncode == 0:
        return Result(sc.category, sc.name, cmd, ex, DATA_LOST,
                      f"both exit 0 on one folder; results.h5 is {name!r}'s, the other's replaced")
    if name == "B":
        return Result(sc.category, sc.name, cmd, ex, DATA_LOST,
                      f"folder ends with B's results (A exit {exit_str(oA)})")
    if oA.returncode == 0 and name == "A" and oB.returncode == 2 and one_line_error(oB.stderr):
        return Result(sc.category, sc.name, cmd, ex, CLEAN,
                      f"B refused: {first_line(oB.stderr)}; A's results kept")
    return Result(sc.category, sc.name, cmd, ex, OTHER,
                  f"results.h5 name={name!r}; A: {first_line(oA.stderr)} B: {first_line(oB.stderr)}")


USER_CASE = """# My study: 30 layers, the reference material.
# (kept by hand; please do not touch)
name = "sweep"   # the name in the tables

[packing]
layers = 30      # small, for a quick look
"""

FOREIGN_VTK = """<?xml version="1.0"?>
<!-- written by my own post-processing, not by granwave -->
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
<UnstructuredGrid><Piece NumberOfPoints="0" NumberOfCells="0"></Piece></UnstructuredGrid>
</VTKFile>
"""

FOREIGN_PVD = """<?xml version="1.0"?>
<!-- my own time series -->
<VTKFile type="Collection" version="0.1"><Collection>
<DataSet timestep="0" file="particles_0000.vtu"/>
</Collection></VTKFile>
"""


def mount_tmpfs(sb: Path):
    d = sb / "disk"
    d.mkdir(exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(d)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        # `unshare -m` would give a private mount namespace, but then the command and the
        # before/after hashes would all have to run inside it; not done here.
        raise Skip(f"cannot mount a tmpfs ({r.stderr.strip()[:80]}); full-disk case skipped")


def umount_tmpfs(sb: Path, _ctx):
    d = sb / "disk"
    if os.path.ismount(d):
        subprocess.run(["umount", str(d)], check=False)


def folder_scenarios(ctx) -> list:
    S = []
    S.append(Scenario("folder", "concurrent-runs-one-folder", lambda sb, ctx: None,
                      action=concurrent_action))
    # the same while A is still relaxing (nothing of A in the folder yet when B starts)
    S.append(Scenario("folder", "concurrent-runs-one-folder-A-relaxing", lambda sb, ctx: None,
                      action=lambda ctx, sb, sc: concurrent_action(
                          ctx, sb, sc, SLOW_CASE.replace('"slow"', '"A"'))))

    def setup_study(sb, ctx):
        write_case(sb / "study" / "case.toml", USER_CASE)
    S.append(Scenario("folder", "case-file-inside-out", setup_study,
                      ["run", "study/case.toml", "--out", "study", "--threads", "1", "--quiet"],
                      "valid", expect_files=("study/results.h5",)))

    def setup_checkpoint(sb, ctx):
        write_case(sb / "good.toml", SMALL_CASE)
        copy_packing(ctx, sb / "p.h5")
        (sb / "out").mkdir()
        with h5py.File(sb / "out" / "checkpoint.h5", "w") as f:
            f.attrs["owner"] = "me"
            f.create_dataset("my_measurements", data=np.linspace(0, 1, 100))
    S.append(Scenario("folder", "user-checkpoint.h5-in-out", setup_checkpoint,
                      ["run", "good.toml", "--packing", "p.h5", "--out", "out", "--threads", "1",
                       "--quiet"], "either"))

    def setup_vtk(sb, ctx):
        write_case(sb / "good.toml", SMALL_CASE)
        copy_packing(ctx, sb / "p.h5")
        (sb / "out" / "vtk").mkdir(parents=True)
        (sb / "out" / "vtk" / "particles_0000.vtu").write_text(FOREIGN_VTK)
        (sb / "out" / "vtk" / "particles.pvd").write_text(FOREIGN_PVD)
    S.append(Scenario("folder", "user-vtk-files-vtk-times-0", setup_vtk,
                      ["run", "good.toml", "--packing", "p.h5", "--out", "out", "--vtk-times", "0",
                       "--threads", "1", "--quiet"], "either"))

    def setup_foreign(sb, ctx):
        write_case(sb / "good.toml", SMALL_CASE)
        copy_packing(ctx, sb / "p.h5")
        (sb / "out").mkdir()
        (sb / "out" / "results.h5").write_text("my lab notes: results of the 12 May experiment\n")
    S.append(Scenario("folder", "force-over-foreign-results.h5", setup_foreign,
                      ["run", "good.toml", "--packing", "p.h5", "--out", "out", "--force",
                       "--threads", "1", "--quiet"], "either"))

    def setup_disk(sb, ctx):
        write_case(sb / "disk.toml", DISK_CASE)
        mount_tmpfs(sb)
    S.append(Scenario("folder", "full-disk-run", setup_disk,
                      ["run", "disk.toml", "--out", "disk/out", "--threads", "1", "--quiet"],
                      "refuse", upfront=False, teardown=umount_tmpfs))

    def setup_disk_force(sb, ctx):
        write_case(sb / "disk.toml", DISK_CASE)
        ctx.golden("small")
        mount_tmpfs(sb)
        copy_run_folder(ctx, sb / "disk" / "out", with_packing=False, with_analysis=True)
    S.append(Scenario("folder", "full-disk-force-over-good-folder", setup_disk_force,
                      ["run", "disk.toml", "--out", "disk/out", "--force", "--threads", "1",
                       "--quiet"], "refuse", upfront=False, teardown=umount_tmpfs))
    return S


# ----------------------------------------------------------------------------------------------
# 5. interruptions


def kill_resume_action(ctx, sb, sc) -> Result:
    write_case(sb / "case.toml", LONG_CASE)
    base = ["run", "case.toml", "--out", "out", "--threads", "1", "--quiet",
            "--checkpoint-every", "5e-5"]
    cmd = "granwave " + " ".join(base) + " <- SIGKILL after 1.5 s, --resume <- SIGKILL x2, --resume"
    exits = []
    for i in range(3):
        args = base + (["--resume"] if i else [])
        o = ctx.run(args, sb, f"interrupt-kill-{i}", timeout=ctx.timeout * LONG,
                    sig=(signal.SIGKILL, 1.5))
        exits.append(exit_str(o))
        if i and not o.signal_delivered:
            break
    tmps_killed = temporaries(sb)
    o = ctx.run(base + ["--resume"], sb, "interrupt-kill-resume", timeout=ctx.timeout * LONG)
    exits.append(exit_str(o))
    tmps_after = temporaries(sb)
    ex = "/".join(exits)
    counts = f"{len(tmps_killed)} *.tmp-* after the kills, {len(tmps_after)} after the resume"
    if o.timed_out:
        return Result(sc.category, sc.name, cmd, ex, HANG, f"the resume did not end; {counts}")
    why = crash_reason(o)
    if why:
        return Result(sc.category, sc.name, cmd, ex, CRASH, f"resume: {why}; {counts}")
    if tmps_after:
        return Result(sc.category, sc.name, cmd, ex, CRASH,
                      f"{counts} ({', '.join(tmps_after[:2])})")
    if o.returncode != 0:
        return Result(sc.category, sc.name, cmd, ex, REFUSED,
                      f"resume exit {o.returncode}: {first_line(o.stderr)}; {counts}")
    if not (sb / "out" / "results.h5").exists():
        return Result(sc.category, sc.name, cmd, ex, OTHER, f"resume exit 0, no results.h5; {counts}")
    return Result(sc.category, sc.name, cmd, ex, INTENDED, f"resumed to results.h5; {counts}")


def interrupt_scenarios(ctx) -> list:
    S = []
    user = "my notes: do not delete\n"
    for sig in (signal.SIGINT, signal.SIGTERM):
        sn = sig.name

        def setup_slow(sb, ctx):
            write_case(sb / "case.toml", SLOW_CASE)
            (sb / "out").mkdir()
            (sb / "out" / "notes.txt").write_text(user)
        S.append(Scenario("interrupt", f"relax-slow-{sn}", setup_slow,
                          ["relax", "case.toml", "--out", "out", "--threads", "1", "--quiet"],
                          "interrupt", signal=(sig, 0.5)))
        S.append(Scenario("interrupt", f"run-relaxation-{sn}", setup_slow,
                          ["run", "case.toml", "--out", "out", "--threads", "1", "--quiet"],
                          "interrupt", signal=(sig, 0.5)))

        def setup_long(sb, ctx):
            write_case(sb / "case.toml", LONG_CASE)
            (sb / "out").mkdir()
            (sb / "out" / "notes.txt").write_text(user)
        S.append(Scenario("interrupt", f"run-wave-loop-{sn}", setup_long,
                          ["run", "case.toml", "--out", "out", "--threads", "1", "--quiet"],
                          "interrupt", signal=(sig, 1.0), timeout_factor=LONG,
                          ignore=("*.granwave.lock", "*.granwave-partial/*"),
                          allow_new=("*checkpoint.h5", "*.granwave-partial/*", "*packing.h5")))
        for delay in (0.05, 0.15, 0.4):
            def setup_analyse(sb, ctx):
                g = ctx.golden("big300") / "run"
                (sb / "run").mkdir()
                for f in g.iterdir():
                    if f.is_file() and not f.name.startswith(".") and f.name != "analysis.h5":
                        shutil.copy2(f, sb / "run" / f.name)
            S.append(Scenario("interrupt", f"analyse-300-{sn}-{delay}s", setup_analyse,
                              ["analyse", "run"], "interrupt", signal=(sig, delay)))
    S.append(Scenario("interrupt", "sigkill-wave-loop-then-resume", lambda sb, ctx: None,
                      action=kill_resume_action))
    return S


# ----------------------------------------------------------------------------------------------
# report


def table(results: list, categories: list) -> str:
    head = ["category", "tried"] + [HEADERS[c] for c in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    total = {c: 0 for c in COLUMNS}
    tried_all = 0
    for cat in categories:
        rs = [r for r in results if r.category == cat and r.cls != SKIPPED]
        skipped = sum(1 for r in results if r.category == cat and r.cls == SKIPPED)
        counts = {c: sum(1 for r in rs if r.cls == c) for c in COLUMNS}
        for c in COLUMNS:
            total[c] += counts[c]
        tried_all += len(rs)
        label = cat + (f" ({skipped} skipped)" if skipped else "")
        lines.append("| " + " | ".join([label, str(len(rs))] + [str(counts[c]) for c in COLUMNS])
                     + " |")
    lines.append("| " + " | ".join(["**all**", f"**{tried_all}**"] +
                                   [f"**{total[c]}**" for c in COLUMNS]) + " |")
    return "\n".join(lines) + "\n"


CTX: Ctx  # set in main (classify() reads the timeout from it)


def main(argv=None):
    global CTX
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", required=True, type=Path, help="the granwave executable")
    ap.add_argument("--work", default=Path("/tmp/sweep"), type=Path,
                    help="sandbox root (default /tmp/sweep)")
    ap.add_argument("--only", action="append", default=None,
                    help=f"run only these categories ({', '.join(CATEGORIES)}); repeatable")
    ap.add_argument("--timeout", type=float, default=60.0,
                    help="seconds before a command counts as a hang (default 60)")
    args = ap.parse_args(argv)

    binary = args.binary.resolve()
    if not os.access(binary, os.X_OK):
        ap.error(f"{binary}: not an executable")
    cats = CATEGORIES
    if args.only:
        cats = [c.strip() for o in args.only for c in o.split(",") if c.strip()]
        bad = [c for c in cats if c not in CATEGORIES]
        if bad:
            ap.error(f"unknown category {bad}; choose from {CATEGORIES}")
    work = args.work.resolve()
    work.mkdir(parents=True, exist_ok=True)
    shutil.rmtree(work / "_golden", ignore_errors=True)
    CTX = ctx = Ctx(binary, work, args.timeout)

    builders = {"config": config_scenarios, "files": files_scenarios,
                "packing": packing_scenarios, "folder": folder_scenarios,
                "interrupt": interrupt_scenarios}
    print(f"# fault sweep of {binary} in {work} (timeout {args.timeout:g} s)", flush=True)
    results = []
    t0 = time.monotonic()
    for cat in cats:
        try:
            scenarios = builders[cat](ctx)
        except Exception as e:
            results.append(Result(cat, "(building scenarios)", "-", "-", OTHER, f"sweep error: {e}"))
            continue
        for sc in scenarios:
            r = run_scenario(ctx, sc)
            results.append(r)
            print(f"{r.category}/{r.name} | {r.command} | exit {r.exit} | {r.cls} | {r.reason}",
                  flush=True)
    md = table(results, cats)
    header = (f"Fault sweep of `{binary}` ({len(results)} scenarios, "
              f"{time.monotonic() - t0:.0f} s, timeout {args.timeout:g} s)\n\n")
    (work / "table.md").write_text(header + md)
    print()
    print(header + md, end="", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
