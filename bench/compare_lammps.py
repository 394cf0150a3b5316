#!/usr/bin/python3
"""Run the same wave experiment in granwave and in LAMMPS and compare them.

    /usr/bin/python3 bench/compare_lammps.py [--case bench/cases/paper.toml] [--steps N]
        [--granwave build/granwave] [--lmp /usr/bin/lmp] [--work DIR] [--threads 1]
        [--tolerance 1e-4] [--json FILE] [--lammps-var NAME=VALUE ...]

1. granwave relax CASE -> packing.h5;  granwave run CASE --packing packing.h5 -> results.h5
   (--steps N replaces wave.duration by N x wave.time_step in a copy of the case).
2. bench/packing_to_lammps.py packing.h5 -> packing.data, then
   lmp -in bench/lammps/in.wave with the steps, time step, sample interval, contact law, kick
   velocity, kicked layer and neighbour skin that granwave's results.h5 / case report.
   The contact law follows the case's [contact] table (lammps_law):
     model = "linear" (no damping, no tangential spring)   -> -var law hooke -var k K
         (pair_style gran/hooke K 0 0 0 0 0);
     model = "hertz", tangential = "none"                   -> -var law hertz -var E E -var nu NU
         (pair_style granular, hertz/material E 0 NU tangential linear_nohistory 0 0
          damping viscoelastic);
     model = "hertz", tangential = "mindlin", friction = MU -> -var law hertz_mindlin ... -var mu MU
         (the same with tangential mindlin NULL 0 MU).
   Any other law (damping, restitution, rolling, linear tangential spring) is refused (exit 2).
3. Per-layer sigma_zz(t) (granwave: results.h5 sigma_zz; LAMMPS: minus the chunk sum of
   compute stress/atom NULL virial zz, divided by the layer volume Lx Ly d, which is granwave's
   Love-Weber contact stress, compression positive) and the kinetic energy of the mobile
   particles (translational + rotational) at the same steps.

Reports  max |sigma_LAMMPS - sigma_granwave| / max |sigma_granwave - sigma_zz0|  and
         max |KE_LAMMPS - KE_granwave| / max KE_granwave,
and exits 1 when either exceeds --tolerance (2 on a set-up error). Also reports the wall
times: LAMMPS 'Loop time', granwave stepping_seconds, each per particle-step.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time
import tomllib

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    raise TypeError(f"unsupported TOML value {v!r}")


def write_toml(cfg, path):
    """A case file is a flat TOML: top-level scalars and one level of tables of scalars."""
    lines = [f"{k} = {toml_value(v)}" for k, v in cfg.items() if not isinstance(v, dict)]
    for k, v in cfg.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {toml_value(vv)}" for kk, vv in v.items()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def lammps_law(contact):
    """The in.wave variables for the case's [contact] table, or a SystemExit for a law in.wave lacks."""
    model = contact.get("model", "linear")
    tangential = contact.get("tangential", "linear" if contact.get("tangential_stiffness", 0.0) > 0.0 else "none")
    extras = {k: contact[k] for k in ("damping", "restitution", "rolling_stiffness") if contact.get(k, 0.0) != 0.0}
    if extras:
        raise SystemExit(f"compare_lammps: in.wave has no LAMMPS counterpart for {extras} (undamped laws only)")
    if model == "linear" and tangential == "none":
        return {"law": "hooke", "k": repr(float(contact["stiffness"]))}
    if model == "hertz" and tangential in ("none", "mindlin"):
        lvars = {"law": "hertz" if tangential == "none" else "hertz_mindlin",
                 "E": repr(float(contact["youngs_modulus"])), "nu": repr(float(contact.get("poisson_ratio", 0.25)))}
        if tangential == "mindlin":
            lvars["mu"] = repr(float(contact.get("friction", 0.0)))
        return lvars
    raise SystemExit(f"compare_lammps: no LAMMPS input for model = {model!r}, tangential = {tangential!r}")


def run(cmd, log_path, env=None):
    t0 = time.monotonic()
    with open(log_path, "w") as log:
        proc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    wall = time.monotonic() - t0
    if proc.returncode != 0:
        with open(log_path) as log:
            tail = log.read()[-3000:]
        raise SystemExit(f"compare_lammps: {' '.join(cmd)} failed with status {proc.returncode}:\n{tail}")
    return wall


def read_lammps_vector(path):
    """fix ave/time mode vector file -> steps [nt], values [nt][nrows]."""
    steps, rows = [], []
    with open(path) as f:
        lines = [ln for ln in f if ln.strip() and not ln.startswith("#")]
    i = 0
    while i < len(lines):
        step, n = (int(x) for x in lines[i].split())
        block = [float(ln.split()[1]) for ln in lines[i + 1 : i + 1 + n]]
        if len(block) != n:
            raise SystemExit(f"{path}: truncated block at step {step}")
        steps.append(step)
        rows.append(block)
        i += 1 + n
    return np.array(steps, dtype=np.int64), np.array(rows)


def read_lammps_scalars(path):
    data = np.loadtxt(path, comments="#", ndmin=2)
    return data[:, 0].astype(np.int64), data[:, 1:]


def lammps_loop_time(log_path):
    loop = None
    with open(log_path) as f:
        for line in f:
            m = re.match(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", line)
            if m:
                loop = (float(m.group(1)), int(m.group(3)), int(m.group(4)))
    return loop


def lammps_version(lmp):
    out = subprocess.run([lmp, "-h"], capture_output=True, text=True).stdout
    m = re.search(r"Large-scale Atomic/Molecular Massively Parallel Simulator - (.+)", out)
    return m.group(1).strip() if m else "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default=os.path.join(HERE, "cases", "paper.toml"))
    ap.add_argument("--steps", type=int, default=0, help="override the number of steps (0: the case's)")
    ap.add_argument("--granwave", default=os.path.join(ROOT, "build", "granwave"))
    ap.add_argument("--lmp", default="/usr/bin/lmp")
    ap.add_argument("--work", default=os.path.join(ROOT, "out", "bench-lammps"))
    ap.add_argument("--threads", type=int, default=1, help="granwave --threads (LAMMPS runs serial)")
    ap.add_argument("--tolerance", type=float, default=1e-4)
    ap.add_argument("--json", default="", help="write the numbers here (default WORK/comparison.json)")
    ap.add_argument("--lammps-var", action="append", default=[], metavar="NAME=VALUE",
                    help="override a variable of in.wave (negative controls, e.g. k=1.0001e5)")
    args = ap.parse_args()

    for exe in (args.granwave, args.lmp):
        if not os.access(exe, os.X_OK):
            print(f"compare_lammps: {exe} not found or not executable", file=sys.stderr)
            return 2
    work = os.path.abspath(args.work)
    gw_dir, lmp_dir = os.path.join(work, "granwave"), os.path.join(work, "lammps")
    os.makedirs(gw_dir, exist_ok=True)
    os.makedirs(lmp_dir, exist_ok=True)

    with open(args.case, "rb") as f:
        cfg = tomllib.load(f)
    if args.steps > 0:
        wave = cfg.setdefault("wave", {})
        wave["duration"] = args.steps * wave.get("time_step", 1e-7)
    case = os.path.join(work, "case.toml")
    write_toml(cfg, case)
    law_vars = lammps_law(cfg.get("contact", {}))

    # granwave
    gw = [args.granwave]
    opts = ["--quiet", "--force", "--threads", str(args.threads)]
    run(gw + ["relax", case, "--out", os.path.join(gw_dir, "relax")] + opts, os.path.join(gw_dir, "relax.log"))
    packing = os.path.join(gw_dir, "relax", "packing.h5")
    gw_wall = run(gw + ["run", case, "--packing", packing, "--out", os.path.join(gw_dir, "wave")] + opts,
                  os.path.join(gw_dir, "wave.log"))
    with h5py.File(os.path.join(gw_dir, "wave", "results.h5"), "r") as f:
        a = dict(f.attrs)
        gw_time = f["time"][...]
        gw_szz = f["sigma_zz"][...]
        gw_ke = f["energy/kinetic"][...]
    with h5py.File(packing, "r") as f:
        lo, hi = f["box/lo"][...], f["box/hi"][...]
        n_particles = len(f["radius"])
    steps, dt = int(a["steps"]), float(a["time_step"])
    every = int(round(float(a["sample_interval"]) / dt))
    layers = int(a["layers"])
    skin = cfg.get("neighbours", {}).get("skin", 0.05) * float(a["radius"])

    # LAMMPS
    data = os.path.join(lmp_dir, "packing.data")
    run(["/usr/bin/python3", os.path.join(HERE, "packing_to_lammps.py"), packing, data],
        os.path.join(lmp_dir, "convert.log"))
    lmp_log = os.path.join(lmp_dir, "log.lammps")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    lvars = {"data": data, "out": lmp_dir, "steps": str(steps), "layers": str(layers),
             "kicked": str(int(a["excited_layer"])), "v0": repr(float(a["velocity"])),
             "dt": repr(dt), "skin": repr(skin), "every": str(every)}
    lvars.update(law_vars)
    for item in args.lammps_var:
        name, _, value = item.partition("=")
        lvars[name] = value
    cmd = [args.lmp, "-in", os.path.join(HERE, "lammps", "in.wave"), "-log", lmp_log, "-screen", "none"]
    for name, value in lvars.items():
        cmd += ["-var", name, value]
    lmp_wall = run(cmd, os.path.join(lmp_dir, "lmp.out"), env=env)
    l_steps, l_virial = read_lammps_vector(os.path.join(lmp_dir, "layer_virial.dat"))
    e_steps, l_energy = read_lammps_scalars(os.path.join(lmp_dir, "energy.dat"))

    # same samples: granwave's t = step * dt at steps 0, every, 2 every, ...
    gw_steps = np.rint(gw_time / dt).astype(np.int64)
    if not (np.array_equal(gw_steps, l_steps) and np.array_equal(gw_steps, e_steps)):
        raise SystemExit(f"compare_lammps: sample steps differ: granwave {gw_steps[:4]}...{gw_steps[-1]} "
                         f"({len(gw_steps)}), LAMMPS {l_steps[:4]}...{l_steps[-1]} ({len(l_steps)})")
    if l_virial.shape[1] != layers + 2:
        raise SystemExit(f"compare_lammps: LAMMPS wrote {l_virial.shape[1]} chunks, expected {layers + 2}")

    lx, ly = hi[0] - lo[0], hi[1] - lo[1]
    volume = lx * ly * float(a["layer_spacing"])
    # LAMMPS per-atom stress is -(virial) in stress*volume units (pressure positive = compression),
    # so the compression-positive contact stress of a layer is -sum/V. Chunk L+2 = layer L.
    l_szz = -l_virial[:, 1 : layers + 1] / volume
    l_ke = l_energy.sum(axis=1)

    sigma0 = float(a["sigma_zz0"])
    signal = np.max(np.abs(gw_szz - sigma0))
    diff = np.abs(l_szz - gw_szz)
    worst = np.unravel_index(np.argmax(diff), diff.shape)
    stress_rel = float(diff.max() / signal)
    ke_rel = float(np.max(np.abs(l_ke - gw_ke)) / np.max(gw_ke))
    eq_rel = float(np.max(np.abs(l_szz[0] - gw_szz[0])) / signal)

    loop = lammps_loop_time(lmp_log)
    particle_steps = float(steps) * n_particles
    result = {
        "case": os.path.abspath(args.case), "lammps_law": law_vars["law"],
        "granwave_law": a["contact_law"].decode() if isinstance(a["contact_law"], bytes) else str(a["contact_law"]),
        "steps": steps, "samples": int(len(gw_steps)), "layers": layers,
        "particles": n_particles, "sigma_zz0": sigma0, "signal_max_abs_dsigma_zz": float(signal),
        "max_abs_diff_sigma_zz": float(diff.max()), "worst_sample_step": int(gw_steps[worst[0]]),
        "worst_layer": int(worst[1]), "stress_rel_diff": stress_rel, "equilibrium_rel_diff": eq_rel,
        "kinetic_max": float(np.max(gw_ke)), "kinetic_rel_diff": ke_rel, "tolerance": args.tolerance,
        "lammps_version": lammps_version(args.lmp), "lammps_loop_seconds": loop[0] if loop else None,
        "lammps_ns_per_particle_step": 1e9 * loop[0] / particle_steps if loop else None,
        "lammps_wall_seconds": lmp_wall, "granwave_threads": args.threads,
        "granwave_stepping_seconds": float(a["stepping_seconds"]),
        "granwave_ns_per_particle_step": 1e9 * float(a["stepping_seconds"]) / particle_steps,
        "granwave_wall_seconds": gw_wall,
    }
    with open(args.json or os.path.join(work, "comparison.json"), "w") as f:
        json.dump(result, f, indent=2)

    ok = stress_rel <= args.tolerance and ke_rel <= args.tolerance
    print(f"compare_lammps: {n_particles} spheres, {layers} mobile layers, {steps} steps, {len(gw_steps)} samples "
          f"(LAMMPS {result['lammps_version']})")
    print(f"  law:      granwave {result['granwave_law']}; LAMMPS in.wave law {law_vars['law']} "
          f"({' '.join(f'{k}={v}' for k, v in law_vars.items() if k != 'law')})")
    print(f"  sigma_zz: max |LAMMPS - granwave| = {diff.max():.4g} Pa (layer {worst[1]}, step {gw_steps[worst[0]]}); "
          f"signal max |sigma_zz - sigma_zz0| = {signal:.4g} Pa (sigma_zz0 = {sigma0:.6g} Pa); "
          f"relative {stress_rel:.3e}")
    print(f"  kinetic:  max |LAMMPS - granwave| / max KE = {ke_rel:.3e} (max KE {np.max(gw_ke):.6g} J)")
    if loop:
        print(f"  timing:   LAMMPS loop {loop[0]:.3f} s = {result['lammps_ns_per_particle_step']:.1f} ns/particle-step "
              f"(serial); granwave stepping {a['stepping_seconds']:.3f} s = "
              f"{result['granwave_ns_per_particle_step']:.1f} ns/particle-step ({args.threads} thread(s))")
    print(f"  {'AGREE' if ok else 'DISAGREE'} within {args.tolerance:g} of the signal's maximum")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
