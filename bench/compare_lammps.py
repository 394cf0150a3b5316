#!/usr/bin/python3
"""Run the same wave experiment in granwave and in LAMMPS and compare them.

    /usr/bin/python3 bench/compare_lammps.py [--case bench/cases/paper.toml] [--steps N]
        [--granwave build/granwave] [--lmp /usr/bin/lmp] [--work DIR] [--threads 1]
        [--tolerance 1e-4] [--json FILE] [--lammps-var NAME=VALUE ...]
        [--stress auto|virial|shared|positions] [--dump-every N]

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
3. Per-layer sigma_zz(t), granwave's results.h5 sigma_zz against LAMMPS's, by one of two
   definitions of LAMMPS's (--stress; 'auto', the default, takes virial when all radii are equal
   and positions otherwise):
     virial     minus the chunk sum of compute stress/atom NULL virial zz over the layer volume
                Lx Ly d. LAMMPS splits each pair's virial half-and-half between its atoms,
                granwave gives each particle arm n (x) f with arm = r - overlap/2: the same for
                equal radii only (for da = 2 delta they differ by up to 64 Pa).
     shared     a random packing's slabs (packing.kind = "random", core/layers.hpp): each sphere's
                stress shared among the slabs it overlaps by the fraction of its volume inside
                each. LAMMPS dumps every atom's compute stress/atom virial zz with its z at every
                sample (in.wave -var dump_stress N), and the shares are taken here on those z:
                sigma_zz(slab) = -sum_atoms share * virial / (Lx Ly d). As for 'virial', the
                half-and-half split is granwave's arm for equal radii only (refused otherwise).
     positions  granwave's own sum (LayerStressFromPositions) evaluated on the positions that
                LAMMPS dumps (in.wave -var dump N, every sample unless --dump-every), with the
                normal law LAMMPS ran (its k, or E and nu; hooke and hertz, no tangential law).
                It is first checked on granwave's packing.h5 against granwave's rest stress
                (equilibrium/layer_stress): it must agree within DEFINITION_TOLERANCE of the signal.
   And the kinetic energy of the mobile particles (translational + rotational) at the same steps.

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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from packing_to_lammps import read_packing  # noqa: E402  (the one reader of packing.h5 here)

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
# --stress positions: the Python layer stress on granwave's own packing must give granwave's rest
# stress (equilibrium/layer_stress) within this fraction of the signal (it does to ~1e-11: round-off).
DEFINITION_TOLERANCE = 1e-9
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


# --- granwave's layer stress from positions (--stress positions) -------------------------------
#
# granwave's sampled layer stress (engine/kernel_linear_spring.cpp, kernel_generic.cpp; the same
# sum as probe/particle_stress.cpp): each mobile particle i of layer L gets, for every contact
# (overlap = r_i + r_j - |d| > 0, d = x_i - x_j by the minimum image along the periodic x and y),
# arm_i F n (x) n with arm_i = r_i - overlap / 2 (its centre's distance to the contact point),
# F the normal force and n = d / |d|; sigma(L) = that sum over layer L / (Lx Ly d), d the layer
# spacing (case_setup.cpp: LayerGeometry::volume), compression positive. A contact with a frozen
# boundary layer counts with its mobile side only (the frozen particle belongs to no layer
# 0 .. layers-1). For equal radii arm_i = |d| / 2, LAMMPS's half-and-half virial split; for
# unequal radii the two differ, and only this sum is granwave's.

def normal_force_law(law_vars):
    """F(overlap, r_i, r_j) of the law LAMMPS ran (in.wave variables): linear k overlap, or Hertz
    (4/3) E* sqrt(R* overlap) overlap with 1/E* = 2 (1 - nu^2) / E, R* = r_i r_j / (r_i + r_j).
    A tangential law puts forces off the normal: refused (use --stress virial)."""
    law = law_vars["law"]
    if law == "hooke":
        k = float(law_vars["k"])
        return lambda ov, ri, rj: k * ov
    if law == "hertz":
        e_star = float(law_vars["E"]) / (2.0 * (1.0 - float(law_vars["nu"]) ** 2))
        return lambda ov, ri, rj: (4.0 / 3.0) * e_star * np.sqrt(ri * rj / (ri + rj) * ov) * ov
    raise SystemExit(f"compare_lammps: --stress positions knows the normal force of hooke and hertz only, not "
                     f"{law!r} (its tangential forces are not along n): use --stress virial")


def candidate_pairs(x, radius, lengths, periodic, margin):
    """Pairs i < j with |d| < r_i + r_j + margin (minimum image along the periodic axes), found
    in blocks of the particles sorted by z. Returns int arrays i, j."""
    if periodic[2]:
        raise SystemExit("compare_lammps: candidate_pairs sorts along z, which must not be periodic")
    order = np.argsort(x[:, 2], kind="stable")
    xs, rs = x[order], radius[order]
    reach = 2.0 * radius.max() + margin
    out_i, out_j = [], []
    block = 256
    for a in range(0, len(order), block):
        b = min(a + block, len(order))
        hi = np.searchsorted(xs[:, 2], xs[b - 1, 2] + reach, side="right")
        d = xs[a:b, None, :] - xs[None, a:hi, :]
        for ax in range(3):
            if periodic[ax]:
                d[..., ax] -= lengths[ax] * np.rint(d[..., ax] / lengths[ax])
        dist = np.sqrt(np.einsum("ijk,ijk->ij", d, d))
        ii, jj = np.nonzero(dist < rs[a:b, None] + rs[None, a:hi] + margin)
        ii += a
        jj += a
        keep = jj > ii
        out_i.append(order[ii[keep]])
        out_j.append(order[jj[keep]])
    i, j = np.concatenate(out_i), np.concatenate(out_j)
    swap = i > j
    i[swap], j[swap] = j[swap], i[swap]
    return i, j


class LayerStressFromPositions:
    """granwave's per-layer sigma_zz for positions [nt][N][3] (or [N][3]) of one packing."""

    def __init__(self, packing, force, reference, margin):
        self.radius = packing["radius"]
        self.lengths = packing["hi"] - packing["lo"]
        self.periodic = packing["periodic"].astype(bool)
        self.layers = packing["layers"]
        self.volume = self.lengths[0] * self.lengths[1] * packing["layer_spacing"]
        self.force = force
        self.reference = reference
        self.margin = margin
        self.i, self.j = candidate_pairs(reference, self.radius, self.lengths, self.periodic, margin)
        layer, frozen = packing["layer"], packing["frozen"]
        mobile = (frozen == 0) & (layer >= 0) & (layer < self.layers)
        # the sums' bins: layer 0 .. layers-1 of a mobile particle, else the discard bin `layers`
        self.bin = np.where(mobile, layer, self.layers)

    def minimum_image(self, d):
        for ax in range(3):
            if self.periodic[ax]:
                d[..., ax] -= self.lengths[ax] * np.rint(d[..., ax] / self.lengths[ax])
        return d

    def max_displacement(self, x):
        """Largest distance of a particle from the reference positions (the pairs stay complete while
        it is below margin / 2)."""
        d = self.minimum_image(np.asarray(x, dtype=np.float64) - self.reference)
        return float(np.sqrt(np.max(np.einsum("...k,...k->...", d, d))))

    def sigma_zz(self, x):
        x = np.asarray(x, dtype=np.float64)
        single = x.ndim == 2
        if single:
            x = x[None]
        d = self.minimum_image(x[:, self.i, :] - x[:, self.j, :])
        dist = np.sqrt(np.einsum("tpk,tpk->tp", d, d))
        ri, rj = self.radius[self.i], self.radius[self.j]
        overlap = ri + rj - dist
        touching = overlap > 0.0
        ov = np.where(touching, overlap, 0.0)
        # F n_z n_z for both sides; arm_i for i, arm_j for j
        fzz = np.where(touching, self.force(ov, ri, rj) * (d[..., 2] / dist) ** 2, 0.0)
        out = np.zeros((x.shape[0], self.layers + 1))
        nbin = self.layers + 1
        for side, r in ((self.i, ri), (self.j, rj)):
            w = (r - 0.5 * ov) * fzz
            flat = (np.arange(x.shape[0])[:, None] * nbin + self.bin[side][None, :]).ravel()
            out += np.bincount(flat, weights=w.ravel(), minlength=x.shape[0] * nbin).reshape(x.shape[0], nbin)
        s = out[:, : self.layers] / self.volume
        return s[0] if single else s


def volume_fraction_below(u):
    """The fraction of a sphere's volume below the plane at height u r above its centre (core/layers.hpp)."""
    u = np.clip(u, -1.0, 1.0)
    return 0.25 * (u + 1.0) ** 2 * (2.0 - u)


def shared_slab_sums(z, radius, values, mobile, layers, thickness):
    """Per slab 0 .. layers-1 the sum over mobile spheres of share * value; z, values: [nt][N]."""
    out = np.zeros((z.shape[0], layers))
    for k in range(layers):
        share = (volume_fraction_below(((k + 1) * thickness - z) / radius) -
                 volume_fraction_below((k * thickness - z) / radius))
        out[:, k] = np.sum(np.where(mobile, share * values, 0.0), axis=1)
    return out


def read_custom_dump(path, n_atoms, columns):
    """A LAMMPS 'custom id COLUMNS...' dump sorted by id -> steps [nt], values [nt][N][len(columns)]."""
    with open(path) as f:
        lines = f.read().splitlines()
    frame = 9 + n_atoms
    if len(lines) % frame:
        raise SystemExit(f"{path}: {len(lines)} lines, not a whole number of {n_atoms}-atom frames")
    frames = len(lines) // frame
    steps = np.empty(frames, dtype=np.int64)
    header = ["ITEM:", "ATOMS", "id"] + list(columns)
    for t in range(frames):
        head = lines[t * frame : t * frame + 9]
        if head[0] != "ITEM: TIMESTEP" or int(head[3]) != n_atoms or head[8].split() != header:
            raise SystemExit(f"{path}: frame {t} is not an {n_atoms}-atom 'id {' '.join(columns)}' frame")
        steps[t] = int(head[1])
    body = " ".join(ln for t in range(frames) for ln in lines[t * frame + 9 : (t + 1) * frame])
    values = np.fromstring(body, sep=" ")  # strtod: correctly rounded, as float()
    width = 1 + len(columns)
    if values.size != frames * n_atoms * width:
        raise SystemExit(f"{path}: {values.size} numbers in the atom lines, expected {frames * n_atoms * width}")
    values = values.reshape(frames, n_atoms, width)
    ids = values[:, :, 0]
    if not np.array_equal(ids, np.broadcast_to(np.arange(1, n_atoms + 1, dtype=np.float64), ids.shape)):
        raise SystemExit(f"{path}: atoms not sorted by id 1 .. {n_atoms}")
    return steps, values[:, :, 1:]


def read_stress_dump(path, n_atoms):
    """The 'id z c_stress[3]' dump (in.wave -var dump_stress N) -> steps, z [nt][N], virial zz [nt][N]."""
    steps, values = read_custom_dump(path, n_atoms, ("z", "c_stress[3]"))
    return steps, values[:, :, 0], values[:, :, 1]


def read_lammps_dump(path, n_atoms):
    """A 'custom id x y z' dump sorted by id (in.wave -var dump N) -> steps [nt], positions [nt][N][3]."""
    return read_custom_dump(path, n_atoms, ("x", "y", "z"))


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
    ap.add_argument("--stress", choices=("auto", "virial", "shared", "positions"), default="auto",
                    help="LAMMPS's layer stress: 'virial' from compute stress/atom (its half-and-half split "
                         "of each pair's virial: granwave's Love-Weber sum for equal radii only), 'shared' "
                         "the same per atom, shared among a random packing's slabs, 'positions' "
                         "granwave's definition applied to LAMMPS's dumped positions; 'auto' (default): "
                         "shared for a random packing, else virial when all radii are equal, positions otherwise")
    ap.add_argument("--dump-every", type=int, default=0,
                    help="with --stress positions, dump LAMMPS positions every N steps (a multiple of the "
                         "sample interval; 0, the default: every sample)")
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
        gw_szz = f["sigma_zz"][...] if "sigma_zz" in f else f["stress"][:, :, 2, 2]   # (derived datasets optional)
        gw_ke = f["energy/kinetic"][...]
        gw_rest = f["equilibrium/layer_stress"][...][:, 2, 2]
    pk = read_packing(packing)
    lo, hi = pk["lo"], pk["hi"]
    n_particles = len(pk["radius"])
    equal_radii = bool(np.all(pk["radius"] == pk["radius"][0]))
    random_packing = cfg.get("packing", {}).get("kind", "fcc") == "random"
    stress_mode = args.stress if args.stress != "auto" else (
        "shared" if random_packing else "virial" if equal_radii else "positions")
    if (stress_mode == "shared") != random_packing:
        raise SystemExit(f"compare_lammps: --stress {stress_mode} for a {'random' if random_packing else 'lattice'} packing: "
                         "a random packing's slabs share their spheres (--stress shared), a lattice's layers do not")
    if stress_mode == "shared" and not equal_radii:
        raise SystemExit("compare_lammps: --stress shared needs equal radii (LAMMPS's half-and-half virial split is "
                         "granwave's arm only then)")
    if stress_mode == "positions":
        normal_force_law(law_vars)  # refuses a law it cannot evaluate before LAMMPS runs
    steps, dt = int(a["steps"]), float(a["time_step"])
    every = int(round(float(a["sample_interval"]) / dt))
    layers = int(a["layers"])
    skin = cfg.get("neighbours", {}).get("skin", 0.05) * float(a["radius"])
    dump_every = (args.dump_every or every) if stress_mode == "positions" else 0
    if dump_every % every:
        raise SystemExit(f"compare_lammps: --dump-every {dump_every} is not a multiple of the sample interval "
                         f"({every} steps)")

    # LAMMPS
    data = os.path.join(lmp_dir, "packing.data")
    run(["/usr/bin/python3", os.path.join(HERE, "packing_to_lammps.py"), packing, data],
        os.path.join(lmp_dir, "convert.log"))
    lmp_log = os.path.join(lmp_dir, "log.lammps")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    lvars = {"data": data, "out": lmp_dir, "steps": str(steps), "layers": str(layers),
             "kicked": str(int(a["excited_layer"])), "v0": repr(float(a["velocity"])),
             "dt": repr(dt), "skin": repr(skin), "every": str(every), "dump": str(dump_every),
             "dump_stress": str(every if stress_mode == "shared" else 0)}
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
    l_szz_virial = -l_virial[:, 1 : layers + 1] / volume
    l_ke = l_energy.sum(axis=1)

    sigma0 = float(a["sigma_zz0"])
    signal = np.max(np.abs(gw_szz - sigma0))
    extra = {}
    if stress_mode == "positions":
        # granwave's definition, with the law LAMMPS ran (its k or E, nu after --lammps-var), on
        # the packing's radii and layers; first checked against granwave's own rest stress.
        t0 = time.monotonic()
        probe = LayerStressFromPositions(pk, normal_force_law({k: lvars[k] for k in law_vars}), pk["position"], skin)
        gw_probe = LayerStressFromPositions(pk, normal_force_law(law_vars), pk["position"], skin)
        rest = gw_probe.sigma_zz(pk["position"])
        definition_abs = float(np.max(np.abs(rest - gw_rest)))
        d_steps, d_x = read_lammps_dump(os.path.join(lmp_dir, "positions.dump"), n_particles)
        if not np.array_equal(d_steps, gw_steps[:: dump_every // every]):
            raise SystemExit(f"compare_lammps: dump steps {d_steps[:4]}...{d_steps[-1]} are not every "
                             f"{dump_every // every}th sample of granwave's")
        moved = probe.max_displacement(d_x)
        if not moved < 0.5 * skin:
            raise SystemExit(f"compare_lammps: a particle moved {moved:.3g} m, more than half the pair margin "
                             f"({0.5 * skin:.3g} m): the candidate pairs may be incomplete")
        l_szz = probe.sigma_zz(d_x)
        gw_szz_cmp = gw_szz[:: dump_every // every]
        extra = {
            "definition_check_abs": definition_abs, "definition_check_rel": definition_abs / float(signal),
            "dump_every": dump_every, "dumped_frames": int(len(d_steps)), "candidate_pairs": int(len(probe.i)),
            "max_displacement": moved, "positions_stress_seconds": time.monotonic() - t0,
            "virial_stress_rel_diff": float(np.max(np.abs(l_szz_virial - gw_szz)) / signal),
        }
        cmp_steps = d_steps
    elif stress_mode == "shared":
        s_steps, s_z, s_virial = read_stress_dump(os.path.join(lmp_dir, "stress.dump"), n_particles)
        if not np.array_equal(s_steps, gw_steps):
            raise SystemExit(f"compare_lammps: stress dump steps {s_steps[:4]}...{s_steps[-1]} are not granwave's samples")
        mobile = (pk["frozen"] == 0) & (pk["layer"] >= 0) & (pk["layer"] < layers)
        # the data file keeps granwave's coordinates (17 digits): LAMMPS's z at step 0 is granwave's
        start = float(np.max(np.abs(s_z[0] - pk["position"][:, 2])))
        if not start <= 1e-12 * float(np.max(pk["radius"])):
            raise SystemExit(f"compare_lammps: LAMMPS's z at step 0 differs from the packing's by {start:.3g} m")
        l_szz = -shared_slab_sums(s_z, pk["radius"], s_virial, mobile, layers, float(a["layer_spacing"])) / volume
        gw_szz_cmp, cmp_steps = gw_szz, gw_steps
        extra = {"virial_stress_rel_diff": float(np.max(np.abs(l_szz_virial - gw_szz)) / signal)}
    else:
        l_szz, gw_szz_cmp, cmp_steps = l_szz_virial, gw_szz, gw_steps
    diff = np.abs(l_szz - gw_szz_cmp)
    worst = np.unravel_index(np.argmax(diff), diff.shape)
    stress_rel = float(diff.max() / signal)
    ke_rel = float(np.max(np.abs(l_ke - gw_ke)) / np.max(gw_ke))
    eq_rel = float(np.max(np.abs(l_szz[0] - gw_szz_cmp[0])) / signal)

    loop = lammps_loop_time(lmp_log)
    particle_steps = float(steps) * n_particles
    result = {
        "case": os.path.abspath(args.case), "lammps_law": law_vars["law"],
        "granwave_law": a["contact_law"].decode() if isinstance(a["contact_law"], bytes) else str(a["contact_law"]),
        "steps": steps, "samples": int(len(gw_steps)), "layers": layers,
        "particles": n_particles, "sigma_zz0": sigma0, "signal_max_abs_dsigma_zz": float(signal),
        "stress_definition": stress_mode,
        "max_abs_diff_sigma_zz": float(diff.max()), "worst_sample_step": int(cmp_steps[worst[0]]),
        "worst_layer": int(worst[1]), "stress_rel_diff": stress_rel, "equilibrium_rel_diff": eq_rel,
        "kinetic_max": float(np.max(gw_ke)), "kinetic_rel_diff": ke_rel, "tolerance": args.tolerance,
        "lammps_version": lammps_version(args.lmp), "lammps_loop_seconds": loop[0] if loop else None,
        "lammps_ns_per_particle_step": 1e9 * loop[0] / particle_steps if loop else None,
        "lammps_wall_seconds": lmp_wall, "granwave_threads": args.threads,
        "granwave_stepping_seconds": float(a["stepping_seconds"]),
        "granwave_ns_per_particle_step": 1e9 * float(a["stepping_seconds"]) / particle_steps,
        "granwave_wall_seconds": gw_wall,
    }
    result.update(extra)
    with open(args.json or os.path.join(work, "comparison.json"), "w") as f:
        json.dump(result, f, indent=2)

    ok = stress_rel <= args.tolerance and ke_rel <= args.tolerance
    if stress_mode == "positions" and not extra["definition_check_rel"] <= DEFINITION_TOLERANCE:
        ok = False
        print(f"compare_lammps: the Python layer stress misses granwave's rest stress by "
              f"{extra['definition_check_rel']:.3e} of the signal (> {DEFINITION_TOLERANCE:g}): it is not "
              f"granwave's definition", file=sys.stderr)
    print(f"compare_lammps: {n_particles} spheres, {layers} mobile layers, {steps} steps, {len(gw_steps)} samples "
          f"(LAMMPS {result['lammps_version']})")
    print(f"  law:      granwave {result['granwave_law']}; LAMMPS in.wave law {law_vars['law']} "
          f"({' '.join(f'{k}={v}' for k, v in law_vars.items() if k != 'law')})")
    if stress_mode == "positions":
        print(f"  stress:   granwave's Love-Weber sum on LAMMPS's positions (every {dump_every} steps, "
              f"{len(cmp_steps)} frames, {len(probe.i)} candidate pairs); on granwave's packing it gives granwave's "
              f"rest stress within {definition_abs:.3g} Pa ({extra['definition_check_rel']:.3e} of the signal); "
              f"LAMMPS's virial split would give {extra['virial_stress_rel_diff']:.3e}")
    elif stress_mode == "shared":
        print("  stress:   LAMMPS compute stress/atom virial (half-and-half split; equal radii), each atom's shared "
              "among the slabs it overlaps; by centre (LAMMPS's chunks) it would differ by "
              f"{extra['virial_stress_rel_diff']:.3e} of the signal")
    else:
        print("  stress:   LAMMPS compute stress/atom virial (half-and-half split; equal radii)")
    print(f"  sigma_zz: max |LAMMPS - granwave| = {diff.max():.4g} Pa (layer {worst[1]}, step {cmp_steps[worst[0]]}); "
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
