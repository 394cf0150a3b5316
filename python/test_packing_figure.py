#!/usr/bin/python3
"""Test of the packing figure: granwave relax -> packing_figure.py.

    /usr/bin/python3 python/test_packing_figure.py GRANWAVE

GRANWAVE is the folder holding the granwave executable (what ctest passes:
$<TARGET_FILE_DIR:granwave>) or the path of the executable itself.

For two tiny packings (4 x 4 x 10 layers, da/delta = 0 and 2) it runs
`granwave relax CASE --out DIR --quiet`, then packing_figure.py on both, and checks that the PNG
exists, is a valid PNG (signature, IHDR width and height >= 300 px), is not trivially small, and
that no temporary file is left beside it.  It checks the numpy contact search against the packing
file (contacts per mobile particle = the `coordination_number` attribute that the C++ neighbour
list gave; the monodisperse force sums = 12 k delta), the reading of da/delta from the `config`
attribute, and that the script refuses, with exit status 2 and a message naming the problem, a
missing file, a file of another format and a layer range outside the packing.  The work happens in
a temporary folder, removed on success and kept (its path printed) on failure.

Needs Debian's Python (/usr/bin/python3 with numpy, h5py, matplotlib).  Exit status 0 when every
check passes, 1 otherwise (2 for a usage error); the last line printed is always
`N passed, M failed`.
"""

import os
import shutil
import sys
import tempfile

from test_harness import check, failed, find_binary, passed, png_size, run

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "packing_figure.py")

MIN_BYTES = 10_000
MIN_PIXELS = 300

CASES = {"tiny-mono": 0.0, "tiny-poly": 2.0}   # name -> polydispersity da/delta
CASE_TOML = """name = "{name}"

[packing]
nx = 4
ny = 4
layers = 10
polydispersity = {poly}
"""

def make_packing(binary, tmp, name, poly):
    """granwave relax; the packing.h5 path, or None when it failed."""
    toml = os.path.join(tmp, f"{name}.toml")
    with open(toml, "w") as fh:
        fh.write(CASE_TOML.format(name=name, poly=poly))
    out = os.path.join(tmp, name)
    r = run([binary, "relax", toml, "--out", out, "--quiet"])
    if not check(r.returncode == 0, f"granwave relax {name} exits 0 (got {r.returncode})", r.stdout + r.stderr):
        return None
    path = os.path.join(out, "packing.h5")
    return path if check(os.path.isfile(path), f"{name}: packing.h5 written") else None


def check_numbers(paths):
    """The script's numpy contact search against what the C++ wrote into the packing file."""
    sys.path.insert(0, HERE)
    import numpy as np
    import packing_figure as pf
    for name, path in paths.items():
        try:
            p = pf.Packing(path)
            force, count = pf.contact_force_sum(p)
        except Exception as e:  # noqa: BLE001 - any failure of the reader is a failed check
            check(False, f"{name}: packing_figure reads {path}", repr(e))
            continue
        mobile = p.frozen == 0
        z = count[mobile].mean()
        check(abs(z - p.coordination_attr) < 1e-12,
              f"{name}: contacts per mobile particle {z:.6f} = coordination_number {p.coordination_attr:.6f} of the file")
        check(p.name == name and p.polydispersity == CASES[name],
              f"{name}: name and da/delta from the config attribute ({p.name!r}, {p.polydispersity})")
        check(force.shape == (len(p.radius),) and np.all(force[mobile] > 0),
              f"{name}: a positive force sum for every mobile particle")
        if CASES[name] == 0.0:
            delta = 1e-3 * 1e-3   # default overlap_ratio x radius
            ratio = force[mobile] / (12 * p.stiffness * delta)
            check(np.allclose(ratio, 1.0, rtol=1e-6, atol=0),
                  f"{name}: every mobile force sum is 12 k delta (range {ratio.min():.9f} .. {ratio.max():.9f})")
    check(pf.config_value('name = "a"\n[packing]\npolydispersity = 0.5 # da\n[wave]\npolydispersity = 9\n',
                          "polydispersity", "packing", r"([-+0-9.eE]+)") == "0.5",
          "config_value reads a key of its own table only")


def check_figure(tmp, paths):
    figdir = os.path.join(tmp, "figs")
    out = os.path.join(figdir, "packing.png")
    r = run([sys.executable, SCRIPT, "--packings", *paths, "--out", out, "--layers", "3"])
    if not check(r.returncode == 0, f"packing_figure.py on {len(paths)} packings exits 0 (got {r.returncode})",
                 r.stdout + r.stderr):
        return
    print(r.stdout.strip())
    if not check(os.path.isfile(out), "packing.png exists"):
        return
    wh = png_size(out)
    check(wh is not None, "packing.png is a PNG (signature, IHDR)")
    if wh is not None:
        check(min(wh) >= MIN_PIXELS, f"packing.png is {wh[0]} x {wh[1]} px (>= {MIN_PIXELS})")
    size = os.path.getsize(out)
    check(size >= MIN_BYTES, f"packing.png is {size} bytes (>= {MIN_BYTES})")
    check(os.listdir(figdir) == ["packing.png"], f"no temporary file left beside it ({sorted(os.listdir(figdir))})")
    # once more over the existing file, one layer from a chosen first layer
    before = os.path.getmtime(out)
    r = run([sys.executable, SCRIPT, "--packings", paths[1], "--out", out, "--layers", "1", "--first-layer", "0"])
    check(r.returncode == 0 and png_size(out) is not None and os.path.getmtime(out) >= before,
          f"packing_figure.py replaces an existing PNG (exit {r.returncode})", r.stdout + r.stderr)


def check_refusals(tmp, paths):
    out = os.path.join(tmp, "refused.png")
    cases = [
        ([os.path.join(tmp, "nowhere", "packing.h5")], [], "no packing file", "a missing packing file"),
        ([paths[0]], ["--layers", "11"], "--layers 11", "more layers than the packing has"),
        ([paths[0]], ["--first-layer", "9"], "--first-layer 9", "a layer range past the top"),
    ]
    import h5py
    import numpy as np
    other = os.path.join(tmp, "other.h5")
    with h5py.File(other, "w") as f:
        f.attrs["format"] = "granwave-results"
        f.attrs["format_version"] = np.int64(1)
    cases.append(([other], [], "granwave-results", "a file of another format"))
    future = os.path.join(tmp, "future.h5")
    shutil.copy(paths[0], future)
    with h5py.File(future, "r+") as f:
        f.attrs["format_version"] = np.int64(99)
    cases.append(([future], [], "format_version 99", "an unknown format_version"))
    for packings, extra, needle, what in cases:
        r = run([sys.executable, SCRIPT, "--packings", *packings, "--out", out, *extra])
        msg = r.stdout + r.stderr
        check(r.returncode == 2 and needle in msg, f"refuses {what} with exit 2 and a message naming it "
              f"(exit {r.returncode})", msg)
    check(not os.path.exists(out), "nothing written when refused")


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        check(False, "usage: test_packing_figure.py GRANWAVE (folder of the granwave executable, or its path)")
        return 2
    binary = find_binary(sys.argv[1])
    if not check(os.path.isfile(binary) and os.access(binary, os.X_OK), f"granwave executable at {binary}"):
        return 1
    tmp = tempfile.mkdtemp(prefix="granwave-test-packing-figure-")
    try:
        paths = {}
        for name, poly in CASES.items():
            path = make_packing(binary, tmp, name, poly)
            if path:
                paths[name] = path
        if len(paths) == len(CASES):
            check_numbers(paths)
            check_figure(tmp, list(paths.values()))
            check_refusals(tmp, list(paths.values()))
    finally:
        if failed():
            print(f"kept {tmp} for inspection")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    return 1 if failed() else 0


if __name__ == "__main__":
    status = main()
    print(f"{passed()} passed, {failed()} failed")
    sys.exit(status)
