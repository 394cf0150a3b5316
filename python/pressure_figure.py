#!/usr/bin/python3
"""The figures of `granwave study pressure`: wave speeds and the packings' state against pressure.

    /usr/bin/python3 python/pressure_figure.py --table DIR/pressure.csv --realisations DIR/realisations.csv \\
        --speeds DIR/figures/pressure_speeds.png --state DIR/figures/pressure_state.png

speeds: log-log, P (left) and S (right): each realisation's main-lobe speed (small points), the
mean over the seeds with its standard deviation, and the theories of the same packings: affine
(the contact network), relaxed (non-affine) and Walton / Digby (the effective medium of the
pressure, volume fraction and coordination), with a p^(1/6) guide through the lowest Walton /
Digby point; the fitted exponent n of each series in the legend.
state: coordination (all, and without rattlers) and volume fraction against pressure, and the
measured speeds over the affine and relaxed ones.
"""
import argparse
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

TABLE = ("target_pressure", "pressure", "pressure_std", "volume_fraction", "volume_fraction_std", "coordination",
         "coordination_std", "coordination_nonrattlers", "coordination_nonrattlers_std", "v_p", "v_p_std", "v_p_affine",
         "v_p_relaxed", "v_p_medium", "v_s", "v_s_std", "v_s_affine", "v_s_relaxed", "v_s_medium")
REALISATIONS = ("target_pressure", "seed", "pressure", "v_p", "v_s", "v_p_affine", "v_s_affine", "v_p_relaxed",
                "v_s_relaxed", "v_p_medium", "v_s_medium")


def read(path, columns, what):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or any(c not in rows[0] for c in columns):
        raise SystemExit(f"pressure_figure: {path} is not a granwave {what} (columns {', '.join(columns)})")
    return {c: np.array([float(r[c]) for r in rows]) for c in columns}


def exponent(p, v):
    ok = np.isfinite(p) & np.isfinite(v) & (p > 0) & (v > 0)
    if ok.sum() < 2:
        return np.nan
    return np.polyfit(np.log(p[ok]), np.log(v[ok]), 1)[0]


def save(fig, path):
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        fig.savefig(tmp, dpi=150, format="png")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    print(f"wrote {path}")


def speeds_figure(t, r, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    p = t["pressure"]
    for ax, mode in zip(axes, ("p", "s")):
        pr = r["pressure"]
        v = r[f"v_{mode}"]
        ax.plot(pr, v, ".", color="tab:blue", alpha=0.4, ms=5)
        ax.errorbar(p, t[f"v_{mode}"], yerr=t[f"v_{mode}_std"], marker="o", ms=6, capsize=3, color="tab:blue",
                    label=f"measured (main lobe), n = {exponent(pr, v):.3f}")
        ax.plot(p, t[f"v_{mode}_affine"], "k--", lw=1.2,
                label=f"affine (network), n = {exponent(pr, r[f'v_{mode}_affine']):.3f}")
        ax.plot(p, t[f"v_{mode}_relaxed"], color="tab:purple", ls=":", lw=1.8, marker="s", mfc="none",
                label=f"relaxed (non-affine), n = {exponent(pr, r[f'v_{mode}_relaxed']):.3f}")
        ax.plot(p, t[f"v_{mode}_medium"], color="tab:orange", ls="-.", lw=1.2,
                label=f"Walton / Digby, n = {exponent(pr, r[f'v_{mode}_medium']):.3f}")
        ok = np.isfinite(t[f"v_{mode}_medium"])
        if ok.any() and np.isfinite(p).any():
            p0, v0 = p[ok][0], t[f"v_{mode}_medium"][ok][0]
            guide = np.geomspace(np.nanmin(p), np.nanmax(p), 20)
            ax.plot(guide, v0 * (guide / p0) ** (1 / 6), color="0.6", lw=0.8, label="p$^{1/6}$ (Hertz)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("pressure p [Pa]")
        ax.set_ylabel(f"{mode.upper()} wave speed along z [m/s]")
        ax.set_title(f"{mode.upper()} waves", fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7.5)
    save(fig, path)


def state_figure(t, path):
    fig, (az, ar) = plt.subplots(1, 2, figsize=(11, 4.4), constrained_layout=True)
    p = t["pressure"]
    az.errorbar(p, t["coordination"], yerr=t["coordination_std"], marker="o", capsize=3, label="Z (rattlers included)")
    az.errorbar(p, t["coordination_nonrattlers"], yerr=t["coordination_nonrattlers_std"], marker="s", mfc="none", capsize=3,
                label="Z without rattlers")
    az.set_xscale("log")
    az.set_xlabel("pressure p [Pa]")
    az.set_ylabel("coordination")
    az.grid(alpha=0.3, which="both")
    phi = az.twinx()
    phi.errorbar(p, t["volume_fraction"], yerr=t["volume_fraction_std"], color="tab:green", marker="^", capsize=3,
                 label="volume fraction")
    phi.set_ylabel("volume fraction", color="tab:green")
    lines = az.get_legend_handles_labels()
    more = phi.get_legend_handles_labels()
    az.legend(lines[0] + more[0], lines[1] + more[1], fontsize=8, loc="lower right")
    for mode, marker in (("p", "o"), ("s", "s")):
        ar.plot(p, t[f"v_{mode}"] / t[f"v_{mode}_affine"], marker=marker, label=f"{mode.upper()}: measured / affine")
        ar.plot(p, t[f"v_{mode}"] / t[f"v_{mode}_relaxed"], marker=marker, mfc="none", ls="--",
                label=f"{mode.upper()}: measured / relaxed")
    ar.axhline(1.0, color="0.5", lw=0.8)
    ar.set_xscale("log")
    ar.set_xlabel("pressure p [Pa]")
    ar.set_ylabel("speed ratio")
    ar.grid(alpha=0.3, which="both")
    ar.legend(fontsize=8)
    save(fig, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--table", required=True)
    ap.add_argument("--realisations", required=True)
    ap.add_argument("--speeds", required=True)
    ap.add_argument("--state", required=True)
    args = ap.parse_args()
    t = read(args.table, TABLE, "pressure table")
    r = read(args.realisations, REALISATIONS, "pressure realisations table")
    speeds_figure(t, r, args.speeds)
    state_figure(t, args.state)
    return 0


if __name__ == "__main__":
    sys.exit(main())
