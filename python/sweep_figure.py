#!/usr/bin/python3
"""The figure of `granwave sweep`: wave speeds and opened contacts against the kick velocity v0.

    /usr/bin/python3 python/sweep_figure.py --table DIR/sweep.csv --out DIR/sweep.png

Top: the main-lobe speed (with its fit's standard error), the front and the 10 % pick against v0
(log axis), with the affine and relaxed theories as lines. Bottom: the fraction of contact ends
that opened at some time during the wave, and of those that closed again, against v0.
"""
import argparse
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLUMNS = ("velocity", "v_theory", "v_relaxed", "v_main_lobe", "v_main_lobe_error", "v_front", "v_threshold",
           "contact_ends", "opened_max", "reclosed")


def read_table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or any(c not in rows[0] for c in COLUMNS):
        raise SystemExit(f"sweep_figure: {path} is not a granwave sweep table (columns {', '.join(COLUMNS)})")
    table = {c: np.array([float(r[c]) for r in rows]) for c in COLUMNS}
    order = np.argsort(np.abs(table["velocity"]))
    return {c: v[order] for c, v in table.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--table", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    t = read_table(args.table)
    v0 = np.abs(t["velocity"])
    fig, (ax, axc) = plt.subplots(2, 1, figsize=(7.5, 7.5), sharex=True, constrained_layout=True,
                                  gridspec_kw={"height_ratios": [1.6, 1]})
    ax.plot(v0, t["v_theory"], "k--", lw=1.2, label="affine theory")
    ax.plot(v0, t["v_relaxed"], color="tab:purple", ls=":", lw=1.5, label="relaxed (non-affine) theory")
    ax.errorbar(v0, t["v_main_lobe"], yerr=t["v_main_lobe_error"], marker="o", ms=6, capsize=3, label="main lobe (tracked)")
    ax.plot(v0, t["v_front"], marker="^", mfc="none", label="front (onset of the first lobe)")
    ax.plot(v0, t["v_threshold"], marker="s", mfc="none", label="10 % of the main lobe")
    ax.set_xscale("log")
    ax.set_ylabel("wave speed [m/s]")
    ax.set_title("speeds against the kick velocity v$_0$ (fits over the analysis window)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ends = np.where(t["contact_ends"] > 0, t["contact_ends"], np.nan)
    axc.plot(v0, 100 * t["opened_max"] / ends, marker="o", label="opened at some time")
    axc.plot(v0, 100 * t["reclosed"] / ends, marker="x", label="of those, closed again by the end")
    axc.set_xscale("log")
    axc.set_xlabel("kick velocity v$_0$ [m/s]")
    axc.set_ylabel("contact ends [% of those at rest]")
    axc.grid(alpha=0.3, which="both")
    axc.legend(fontsize=8)
    tmp = f"{args.out}.tmp-{os.getpid()}"
    try:
        fig.savefig(tmp, dpi=150, format="png")
        os.replace(tmp, args.out)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
