#!/usr/bin/python3
"""End-to-end test of the figure pipeline: granwave run -> granwave analyse -> figures.py.

    /usr/bin/python3 python/test_figures.py GRANWAVE

GRANWAVE is the folder holding the granwave executable (what ctest passes:
$<TARGET_FILE_DIR:granwave>) or the path of the executable itself.

For two tiny cases (4 x 4 x 30 layers, duration 2e-4 s, da/delta = 0 and 1) it runs
`granwave run CASE --out DIR --quiet` and `granwave analyse DIR`, then figures.py on both folders,
and checks that every expected PNG exists, is a valid PNG (signature, IHDR width and height
>= 300 px) and is not trivially small: signals, overlay, arrivals, freq_space_ and dispersion_
per case, attenuation.png where the analyses have an /attenuation group (else the line saying it
was skipped), and no headline.png without --table.  With --table and a two-row table.csv written
here it checks headline.png, and that a file that is no granwave table is refused (exit 2).  It
also checks that figures.py fails, with a message naming analysis.h5, on a folder without
analysis.h5, and that it refuses an analysis.h5 of an unknown format_version.  The work happens
in a temporary folder, removed on success and kept (its path printed) on failure.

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
FIGURES = os.path.join(HERE, "figures.py")

MIN_BYTES = 10_000
MIN_PIXELS = 300

CASES = {"tiny-mono": 0.0, "tiny-poly": 1.0}   # name -> polydispersity da/delta
CASE_TOML = """name = "{name}"

[packing]
nx = 4
ny = 4
layers = 30
polydispersity = {poly}

[wave]
duration = 2e-4
"""

def make_case(binary, tmp, name, poly):
    """granwave run + granwave analyse; the case folder, or None when a step failed."""
    toml = os.path.join(tmp, f"{name}.toml")
    with open(toml, "w") as fh:
        fh.write(CASE_TOML.format(name=name, poly=poly))
    out = os.path.join(tmp, name)
    r = run([binary, "run", toml, "--out", out, "--quiet"])
    if not check(r.returncode == 0, f"granwave run {name} exits 0 (got {r.returncode})", r.stdout + r.stderr):
        return None
    if not check(os.path.isfile(os.path.join(out, "results.h5")), f"{name}: results.h5 written"):
        return None
    # a pulse window that fits the 200 us record, so that attenuation.png is drawn too
    r = run([binary, "analyse", out, "--set", "attenuation_window=1e-4"])
    if not check(r.returncode == 0, f"granwave analyse {name} exits 0 (got {r.returncode})", r.stdout + r.stderr):
        return None
    if not check(os.path.isfile(os.path.join(out, "analysis.h5")), f"{name}: analysis.h5 written"):
        return None
    return out


def check_reader(folder, name):
    sys.path.insert(0, HERE)
    import granwave_h5
    try:
        res = granwave_h5.read_results(folder)
        ana = granwave_h5.read_analysis(folder)
        granwave_h5.check_pair(res, ana)
    except Exception as e:  # noqa: BLE001 - any failure of the reader is a failed check
        check(False, f"{name}: granwave_h5 reads results.h5 and analysis.h5", repr(e))
        return
    check(ana.picks["peak"].shape == (res.nl,) and ana.spectra_power.shape[1] == res.nl
          and ana.dispersion_amplitude.shape == (ana.dispersion_frequency.size, ana.dispersion_wavenumber.size),
          f"{name}: granwave_h5 reads results.h5 and analysis.h5 with consistent shapes")


def check_versions(folder):
    """granwave_h5 reads format version 1 (tests/reference/format-v1, which stores sigma_zz_scaled)
    and version 2 (which does not by default), and derives sigma_zz_scaled alike."""
    import h5py
    import numpy as np
    import granwave_h5
    v1 = os.path.join(HERE, "..", "tests", "reference", "format-v1")
    try:
        old, new = granwave_h5.read_results(v1), granwave_h5.read_results(folder)
        granwave_h5.check_pair(old, granwave_h5.read_analysis(v1))
    except Exception as e:  # noqa: BLE001
        check(False, "granwave_h5 reads the version 1 reference files", repr(e))
        return
    with h5py.File(old.path, "r") as f:
        stored = f["sigma_zz_scaled"][()]
        check(int(f.attrs["format_version"]) == 1 and np.array_equal(old.sigma_zz_scaled, stored),
              "version 1: the derived sigma_zz_scaled equals the one the file stores")
    with h5py.File(new.path, "r") as f:
        check(int(f.attrs["format_version"]) == 2 and "sigma_zz_scaled" not in f
              and new.sigma_zz_scaled.shape == new.sigma_zz.shape,
              "version 2: no sigma_zz_scaled stored, the reader derives it")
        check(granwave_h5.units(f, "sigma_zz") == "Pa" and granwave_h5.units(f, "time") == "s",
              "version 2: granwave_h5.units reads the datasets' units")


def check_dispersion_lines(folder):
    """The dispersion map's analytic line is the monodisperse lattice's: drawn over a lattice's map
    (results.h5 packing_kind "fcc"), not over a random packing's, whose slabs are no layers."""
    sys.path.insert(0, HERE)
    import dataclasses
    import figures
    import numpy as np
    case = figures.Case(folder)
    cols = case.ana.dispersion_wavenumber >= 0
    lines = figures.dispersion_lines(case, cols)
    check(case.res.packing_kind == "fcc" and len(lines) == 1 and "monodisperse lattice" in lines[0][0]
          and np.array_equal(lines[0][1], case.ana.dispersion_analytic[cols]),
          "a lattice's dispersion map carries the monodisperse lattice's relation", repr(lines)[:200])
    case.res = dataclasses.replace(case.res, packing_kind="random")
    check(figures.dispersion_lines(case, cols) == [], "a random packing's dispersion map carries no lattice relation")


def check_png(figdir, png):
    path = os.path.join(figdir, png)
    if not check(os.path.isfile(path), f"{png} exists"):
        return
    wh = png_size(path)
    check(wh is not None, f"{png} is a PNG (signature, IHDR)")
    if wh is not None:
        check(min(wh) >= MIN_PIXELS, f"{png} is {wh[0]} x {wh[1]} px (>= {MIN_PIXELS})")
    size = os.path.getsize(path)
    check(size >= MIN_BYTES, f"{png} is {size} bytes (>= {MIN_BYTES})")


def has_attenuation(folders):
    """Some analysis has pulse spectra (an /attenuation group with frequencies; a window longer
    than the record gives none)."""
    import h5py
    for folder in folders:
        with h5py.File(os.path.join(folder, "analysis.h5"), "r") as f:
            if "attenuation" in f and f["attenuation"]["frequency"].size > 0:
                return True
    return False


def check_pngs(figdir, names, folders, stdout):
    expected = ["signals.png", "overlay.png", "arrivals.png"]
    for name in names:
        expected += [f"freq_space_{name}.png", f"dispersion_{name}.png"]
    if has_attenuation(folders):
        expected.append("attenuation.png")
    else:
        check("attenuation.png skipped" in stdout and not os.path.exists(os.path.join(figdir, "attenuation.png")),
              "no /attenuation group: attenuation.png skipped, saying so", stdout)
    for png in expected:
        check_png(figdir, png)
    check(not os.path.exists(os.path.join(figdir, "headline.png")), "no headline.png without --table")


TABLE_CSV = """case,da_over_delta,realisations,v_theory_mean,v_theory_std,v_main_lobe_mean,v_main_lobe_std,\
v_main_lobe_sem,v_front_mean,v_front_std,v_front_sem,v_threshold_mean,v_threshold_std,v_threshold_sem,\
fit_first_layer,fit_last_layer
tiny-mono,0,1,218.4,0,211.6,0,0,221.8,0,0,212.9,0,0,5,20
tiny-poly,1,2,212.1,0.3,206.6,0.6,0.4,212.6,0.5,0.35,212.6,0.5,0.35,5,20
"""


def check_headline(tmp, folders):
    """--table: headline.png from a table.csv; a file that is no granwave table is refused."""
    table = os.path.join(tmp, "table.csv")
    with open(table, "w") as fh:
        fh.write(TABLE_CSV)
    figdir = os.path.join(tmp, "figs-table")
    r = run([sys.executable, FIGURES, "--out", figdir, "--table", table, "--cases", *folders])
    if check(r.returncode == 0, f"figures.py --table exits 0 (got {r.returncode})", r.stdout + r.stderr):
        check_png(figdir, "headline.png")
    bad = os.path.join(tmp, "not-a-table.csv")
    with open(bad, "w") as fh:
        fh.write("a,b\n1,2\n")
    r = run([sys.executable, FIGURES, "--out", os.path.join(tmp, "figs-bad-table"), "--table", bad,
             "--cases", *folders])
    check(r.returncode == 2 and "table.csv" in r.stderr,
          f"figures.py refuses a file that is no table.csv (exit {r.returncode})", r.stdout + r.stderr)


def check_refusals(tmp, folder):
    """figures.py fails clearly on a folder without analysis.h5 and on an unknown format_version."""
    bare = os.path.join(tmp, "no-analysis")
    os.makedirs(bare)
    shutil.copy(os.path.join(folder, "results.h5"), bare)
    r = run([sys.executable, FIGURES, "--cases", bare, "--out", os.path.join(tmp, "figs-bare")])
    msg = r.stdout + r.stderr
    check(r.returncode != 0, f"figures.py without analysis.h5 exits non-zero (got {r.returncode})", msg)
    check("analysis.h5" in msg and "granwave analyse" in msg,
          "figures.py without analysis.h5 names analysis.h5 and `granwave analyse`", msg)

    import h5py
    import numpy as np
    future = os.path.join(tmp, "future-version")
    os.makedirs(future)
    for f in ("results.h5", "analysis.h5"):
        shutil.copy(os.path.join(folder, f), future)
    with h5py.File(os.path.join(future, "analysis.h5"), "r+") as f:
        f.attrs["format_version"] = np.int64(99)
    r = run([sys.executable, FIGURES, "--cases", future, "--out", os.path.join(tmp, "figs-future")])
    msg = r.stdout + r.stderr
    check(r.returncode != 0 and "format_version" in msg,
          f"figures.py refuses analysis.h5 format_version 99 (exit {r.returncode})", msg)

    # an analysis of other results (the results were replaced since): new signals with old picks
    stale = os.path.join(tmp, "stale-analysis")
    os.makedirs(stale)
    for f in ("results.h5", "analysis.h5"):
        shutil.copy(os.path.join(folder, f), stale)
    with h5py.File(os.path.join(folder, "analysis.h5"), "r") as f:
        recorded = f.attrs["results_checksum"]
    with h5py.File(os.path.join(folder, "results.h5"), "r") as f:
        check(recorded == f.attrs["checksum"], "analysis.h5 records the checksum of the results it analysed")
    with h5py.File(os.path.join(stale, "analysis.h5"), "r+") as f:
        f.attrs["results_checksum"] = "fnv1a64:0123456789abcdef"
    r = run([sys.executable, FIGURES, "--cases", stale, "--out", os.path.join(tmp, "figs-stale")])
    msg = r.stdout + r.stderr
    check(r.returncode != 0 and "results were replaced" in msg and "granwave analyse" in msg,
          f"figures.py refuses an analysis of replaced results (exit {r.returncode})", msg)


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        check(False, "usage: test_figures.py GRANWAVE (folder of the granwave executable, or its path)")
        return 2
    binary = find_binary(sys.argv[1])
    if not check(os.path.isfile(binary) and os.access(binary, os.X_OK), f"granwave executable at {binary}"):
        return 1
    tmp = tempfile.mkdtemp(prefix="granwave-test-figures-")
    try:
        folders = []
        for name, poly in CASES.items():
            folder = make_case(binary, tmp, name, poly)
            if folder:
                check_reader(folder, name)
                folders.append(folder)
        if folders:
            check_versions(folders[0])
            check_dispersion_lines(folders[0])
        if len(folders) == len(CASES):
            figdir = os.path.join(tmp, "figs")
            # as `granwave paper` calls it, --require-analysis included
            r = run([sys.executable, FIGURES, "--require-analysis", "--out", figdir, "--cases", *folders])
            if check(r.returncode == 0, f"figures.py on {len(folders)} cases exits 0 (got {r.returncode})",
                     r.stdout + r.stderr):
                check_pngs(figdir, list(CASES), folders, r.stdout)
            check_headline(tmp, folders)
            check_refusals(tmp, folders[0])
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
