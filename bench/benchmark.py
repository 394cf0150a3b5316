#!/usr/bin/python3
"""granwave against LAMMPS on the same problem: the benchmark table of issue 4.

    /usr/bin/python3 bench/benchmark.py [--granwave build/granwave] [--rounds 3]
                                        [--sizes paper large hertz hertz_mindlin random_mindlin] [--threads 1 2]
                                        [--work out/benchmark]
    /usr/bin/python3 bench/benchmark.py --scaling [--rounds 2] [--sizes large million]

--scaling: the MPI table of issue 6 instead: granwave on 1 and 2 ranks (mpirun, one OpenMP
thread each) on the large case and a 1,000,000-sphere case (50 x 50 x 400, 500 steps), rounds
interleaved; time per particle-step of the stepping loop and the fraction of it that rank 0
spends inside MPI calls (results.h5: communication_seconds / stepping_seconds).

The problem (bench/README.md): FCC square layers, a0 = 1 mm, density 2000, delta = 1e-6 m,
k = 1e5 N/m, dt = 1e-7 s, first and last layers frozen, the next layer kicked with 1e-3 m/s,
stress per layer and kinetic energy recorded every 10 steps in both codes.
  paper: 4 x 4 x 200 spheres, 20,000 steps;  large: 40 x 40 x 200 = 320,000 spheres, 1,000 steps.
Contact laws of issue 13, 40 x 40 x 200 spheres, 200 steps, against LAMMPS pair_style granular
(bench/lammps/in.wave -var law ...; the law's variables come from compare_lammps.lammps_law):
  hertz:         Hertz, frictionless (hertz/material E 0 nu tangential linear_nohistory 0 0
                 damping viscoelastic), E chosen so that k_n = 1e5 N/m at the lattice overlap;
  hertz_mindlin: Hertz + Mindlin + friction 0.5 (tangential mindlin NULL 0 0.5).
Issue 16 (bench/cases/random_mindlin_large.toml): random_mindlin, the law of hertz_mindlin on a random
packing of 300,800 equal spheres (a compressed box of 3,008 tiled 10 x 10), 200 steps of 5e-8 s.

Each round runs, per size and in this order, LAMMPS (serial: the Debian package has no OpenMP),
granwave --threads 1 and granwave --threads 2 (--threads: which of them); rounds are interleaved so that the ratios compare
runs made minutes apart on the same (noisy) machine. Times are of the stepping loop only, set-up
and I/O excluded: LAMMPS's 'Loop time', granwave's `stepping_seconds` (results.h5). Peak memory is
the maximum resident set size of the whole process (/usr/bin/time -v), divided by the particles.
The table gives medians over rounds, and the medians of the per-round ratios.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys

import h5py

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = {"paper": os.path.join(HERE, "cases", "paper.toml"), "large": os.path.join(HERE, "cases", "large.toml"),
         "million": os.path.join(HERE, "cases", "million.toml"),
         "hertz": os.path.join(HERE, "cases", "hertz_large.toml"),
         "hertz_mindlin": os.path.join(HERE, "cases", "hertz_mindlin_large.toml"),
         "random_mindlin": os.path.join(HERE, "cases", "random_mindlin_large.toml")}

sys.path.insert(0, HERE)
from compare_lammps import lammps_law  # noqa: E402  (the in.wave variables of a case's contact law)


LAW_NAMES = {"hooke": "gran/hooke", "hertz": "granular hertz/material", "hertz_mindlin": "granular hertz/material + mindlin"}


def run(cmd, log, env=None):
    with open(log, "w") as out:
        proc = subprocess.run(["/usr/bin/time", "-v"] + cmd, stdout=out, stderr=subprocess.STDOUT, env=env)
    text = open(log).read()
    if proc.returncode != 0:
        sys.exit(f"benchmark: {' '.join(cmd)} failed (see {log})")
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", text).group(1)) * 1024
    return text, rss


def relax(name, granwave, d, folder):
    subprocess.run([granwave, "relax", CASES[name], "--out", os.path.join(d, folder), "--force", "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    return os.path.join(d, folder, "packing.h5")


def prepare(name, granwave, work, lammps_data=True):
    d = os.path.join(work, name)
    os.makedirs(d, exist_ok=True)
    relax(name, granwave, d, "relax")
    packing = os.path.join(d, "relax", "packing.h5")
    data = os.path.join(d, "packing.data")
    if lammps_data:
        subprocess.run(["/usr/bin/python3", os.path.join(HERE, "packing_to_lammps.py"), packing, data], check=True,
                       stdout=subprocess.DEVNULL)
    with h5py.File(packing, "r") as f:
        n, layers = len(f["radius"]), int(f.attrs["layers"])
    import tomllib
    with open(CASES[name], "rb") as f:
        cfg = tomllib.load(f)
    w = cfg["wave"]
    steps = round(w["duration"] / w["time_step"])
    every = round(w["sample_interval"] / w["time_step"])
    skin = cfg.get("neighbours", {}).get("skin", 0.05) * cfg["packing"]["radius"]
    return dict(dir=d, packing=packing, data=data, n=n, layers=layers, steps=steps, every=every, skin=skin,
                dt=w["time_step"], v0=w["velocity"], law=lammps_law(cfg.get("contact", {})))


def lammps(case, lmp, tag):
    out = os.path.join(case["dir"], f"lammps-{tag}")
    os.makedirs(out, exist_ok=True)
    lvars = dict(data=case["data"], out=out, steps=case["steps"], layers=case["layers"], kicked=0,
                 v0=repr(case["v0"]), dt=repr(case["dt"]), skin=repr(case["skin"]), every=case["every"])
    lvars.update(case["law"])
    cmd = [lmp, "-in", os.path.join(HERE, "lammps", "in.wave"), "-log", os.path.join(out, "log.lammps"),
           "-screen", "none"]
    for k, v in lvars.items():
        cmd += ["-var", k, str(v)]
    _, rss = run(cmd, os.path.join(out, "time.log"), env=dict(os.environ, OMP_NUM_THREADS="1"))
    loop = float(re.findall(r"^Loop time of ([0-9.eE+-]+)", open(os.path.join(out, "log.lammps")).read(), re.M)[-1])
    return loop, rss


def granwave_run(case, granwave, threads, tag, packing=None, label="granwave"):
    out = os.path.join(case["dir"], f"{label}-{threads}t-{tag}")
    name = os.path.basename(case["dir"])
    cmd = [granwave, "run", CASES[name], "--packing", packing or case["packing"], "--out", out, "--force", "--quiet",
           "--threads", str(threads), "--no-contact-network"]
    os.makedirs(out, exist_ok=True)
    _, rss = run(cmd, os.path.join(out, "..", f"{label}-{threads}t-{tag}.log"))
    with h5py.File(os.path.join(out, "results.h5"), "r") as f:
        return float(f.attrs["stepping_seconds"]), rss


def granwave_mpi_run(case, granwave, ranks, tag):
    name = os.path.basename(case["dir"])
    out = os.path.join(case["dir"], f"granwave-{ranks}ranks-{tag}")
    os.makedirs(out, exist_ok=True)
    cmd = ["mpirun", "-np", str(ranks), "--bind-to", "core", granwave, "run", CASES[name], "--packing",
           case["packing"], "--out", out, "--force", "--quiet", "--threads", "1", "--no-contact-network"]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    _, rss = run(cmd, os.path.join(out, "..", f"granwave-{ranks}ranks-{tag}.log"), env=env)
    with h5py.File(os.path.join(out, "results.h5"), "r") as f:
        return float(f.attrs["stepping_seconds"]), float(f.attrs["communication_seconds"])


def mpi_scaling(args, granwave):
    sizes = [s for s in args.sizes if s != "paper"] or ["large", "million"]
    cases = {s: prepare(s, granwave, os.path.realpath(args.work), lammps_data=False) for s in sizes}
    samples = {s: {1: [], 2: [], "comm": []} for s in sizes}
    for r in range(args.rounds):
        for s, case in cases.items():
            ps = case["n"] * case["steps"]
            for ranks in (1, 2):
                t, comm = granwave_mpi_run(case, granwave, ranks, r)
                samples[s][ranks].append(1e9 * t / ps)
                if ranks == 2:
                    samples[s]["comm"].append(comm / t)
            print(f"round {r + 1}/{args.rounds} {s}: 1 rank {samples[s][1][-1]:.1f} ns, 2 ranks {samples[s][2][-1]:.1f} ns "
                  f"per particle-step, communication {100 * samples[s]['comm'][-1]:.1f} %", flush=True)
    med = statistics.median
    print()
    print("granwave under mpirun, one OpenMP thread per rank; stepping loop only (set-up and I/O excluded),")
    print("median over", args.rounds, "interleaved rounds; speed-up: median of per-round ratios.")
    print()
    print("| size | particles | steps | 1 rank [ns/particle-step] | 2 ranks [ns/particle-step] | speed-up | "
          "communication (2 ranks, rank 0) |")
    print("|---|---|---|---|---|---|---|")
    for s, case in cases.items():
        x = samples[s]
        speedup = med([a / b for a, b in zip(x[1], x[2])])
        print(f"| {s} | {case['n']} | {case['steps']} | {med(x[1]):.1f} | {med(x[2]):.1f} | {speedup:.2f}x | "
              f"{100 * med(x['comm']):.1f} % |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--granwave", default=os.path.join(HERE, "..", "build", "granwave"))
    ap.add_argument("--lmp", default="/usr/bin/lmp")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--sizes", nargs="+", default=["paper", "large"], choices=sorted(CASES))
    ap.add_argument("--work", default=os.path.join(HERE, "..", "out", "benchmark"))
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2], choices=[1, 2],
                    help="granwave thread counts to run (1 is needed for the speed-up column)")
    ap.add_argument("--scaling", action="store_true", help="the MPI scaling table (1 and 2 ranks) instead")
    ap.add_argument("--baseline", help="an older granwave binary, run with 1 thread in the same rounds on the linear "
                    "(gran/hooke) cases, with its own relaxed packing: the before/after columns")
    args = ap.parse_args()
    if args.scaling:
        if args.sizes == ["paper", "large"]:
            args.sizes = ["large", "million"]
        mpi_scaling(args, os.path.realpath(args.granwave))
        return
    for exe in (args.granwave, args.lmp):
        if not os.access(exe, os.X_OK):
            sys.exit(f"benchmark: {exe} not found (build granwave; install LAMMPS with scripts/install-deps.sh --bench)")
    granwave = os.path.realpath(args.granwave)
    cases = {s: prepare(s, granwave, os.path.realpath(args.work)) for s in args.sizes}
    baseline = os.path.realpath(args.baseline) if args.baseline else None
    if baseline and not os.access(baseline, os.X_OK):
        sys.exit(f"benchmark: --baseline {args.baseline} is not an executable")
    with_baseline = [s for s in args.sizes if baseline and cases[s]["law"]["law"] == "hooke"]
    baseline_packing = {s: relax(s, baseline, cases[s]["dir"], "relax-baseline") for s in with_baseline}
    samples = {s: {"lmp": [], "gw1": [], "gw2": [], "base": [], "rss_lmp": [], "rss_gw1": [], "rss_gw2": []}
               for s in args.sizes}
    for r in range(args.rounds):
        for s, case in cases.items():
            ps = case["n"] * case["steps"]
            t, rss = lammps(case, args.lmp, r)
            samples[s]["lmp"].append(1e9 * t / ps)
            samples[s]["rss_lmp"].append(rss)
            for threads in args.threads:
                t, rss = granwave_run(case, granwave, threads, r)
                samples[s][f"gw{threads}"].append(1e9 * t / ps)
                samples[s][f"rss_gw{threads}"].append(rss)
            if s in with_baseline:
                t, _ = granwave_run(case, baseline, 1, r, packing=baseline_packing[s], label="baseline")
                samples[s]["base"].append(1e9 * t / ps)
            line = f"round {r + 1}/{args.rounds} {s}: LAMMPS {samples[s]['lmp'][-1]:.1f} ns"
            if 1 in args.threads:
                line += f", granwave 1 thread {samples[s]['gw1'][-1]:.1f} ns"
            if 2 in args.threads:
                line += f", 2 threads {samples[s]['gw2'][-1]:.1f} ns"
            if s in with_baseline:
                line += f", baseline 1 thread {samples[s]['base'][-1]:.1f} ns"
            line += " per particle-step"
            if 1 in args.threads:
                line += f" (LAMMPS / granwave 1 thread {samples[s]['lmp'][-1] / samples[s]['gw1'][-1]:.2f}x)"
            print(line, flush=True)
    med = statistics.median
    print()
    print("Stepping loop only (set-up and I/O excluded), median over", args.rounds, "interleaved rounds;")
    print("ratios are medians of per-round ratios. Memory: peak RSS of the process / particles.")
    print()
    print("| case | LAMMPS law | particles | steps | LAMMPS [ns/particle-step] | granwave 1 thread | speed-up vs LAMMPS | "
          "granwave 2 threads | 2 threads / 1 thread | peak memory granwave [B/particle] | peak memory LAMMPS [B/particle] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for s, case in cases.items():
        x = samples[s]
        def cell(values, fmt):
            return format(med(values), fmt) if values else "-"
        speedup = [l / g for l, g in zip(x["lmp"], x["gw1"])]
        scaling = [a / b for a, b in zip(x["gw1"], x["gw2"])]
        rss = x["rss_gw1"] + x["rss_gw2"]
        print(f"| {s} | {LAW_NAMES[case['law']['law']]} | {case['n']} | {case['steps']} | {med(x['lmp']):.1f} | "
              f"{cell(x['gw1'], '.1f')} | {cell(speedup, '.2f')}x | {cell(x['gw2'], '.1f')} | {cell(scaling, '.2f')}x | "
              f"{max(rss) / case['n'] if rss else float('nan'):.0f} | {max(x['rss_lmp']) / case['n']:.0f} |")
    if with_baseline:
        print()
        print(f"Baseline {args.baseline}, 1 thread, in the same rounds (its own relaxed packing):")
        print()
        print("| case | baseline [ns/particle-step] | baseline speed-up vs LAMMPS | granwave speed-up vs LAMMPS | "
              "granwave / baseline speed-up |")
        print("|---|---|---|---|---|")
        for s in with_baseline:
            x = samples[s]
            before = [l / b for l, b in zip(x["lmp"], x["base"])]
            after = [l / g for l, g in zip(x["lmp"], x["gw1"])] if x["gw1"] else []
            change = [a / b for a, b in zip(after, before)]
            print(f"| {s} | {med(x['base']):.1f} | {med(before):.2f}x | "
                  f"{format(med(after), '.2f') + 'x' if after else '-'} | "
                  f"{format(med(change), '.3f') if change else '-'} |")


if __name__ == "__main__":
    main()
