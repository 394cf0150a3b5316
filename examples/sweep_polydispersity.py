#!/usr/bin/python3
"""P-wave speed against polydispersity, from Python: da/delta = 0, 0.25, ..., 3, five seeds each.

    PYTHONPATH=build/python /usr/bin/python3 examples/sweep_polydispersity.py --out out/sweep-da

For each da/delta it relaxes the reference packing (configs/poly-delta.toml with
packing.polydispersity and packing.seed set), kicks it, records and analyses it with the
granwave module, and keeps the main-lobe speed (fit over layers 50-150 from the source), the
affine theory sqrt(C_zzzz/rho) and the relaxed (non-affine) one. da = 0 has no randomness: one
realisation stands for its seeds. Writes OUT/sweep.csv (one row per realisation) and
OUT/sweep.png (mean +- std of the measured speed and the theories against da/delta).
"""

import argparse
import csv
import os
import sys
import time

import numpy as np

import granwave

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--case", default=os.path.join(HERE, "..", "configs", "poly-delta.toml"))
    parser.add_argument("--out", default="out/sweep-polydispersity")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--step", type=float, default=0.25, help="step of da/delta")
    parser.add_argument("--max", type=float, default=3.0, help="largest da/delta")
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()

    base = granwave.Case.from_toml(args.case)
    levels = np.round(np.arange(0.0, args.max + args.step / 2, args.step), 10)
    os.makedirs(args.out, exist_ok=True)
    rows = []
    start = time.time()
    for da in levels:
        for seed in range(1, (1 if da == 0 else args.seeds) + 1):
            case = base.with_values({"name": f"da-{da:g}-seed-{seed}", "packing.polydispersity": float(da),
                                     "packing.seed": seed})
            analysis = granwave.analyse(granwave.run(case, threads=args.threads))
            theory = analysis["theory"].attrs
            relaxed = analysis.get("theory/relaxed")
            row = {"da_over_delta": float(da), "seed": seed,
                   "v_main_lobe": analysis.speed("main_lobe"),
                   "v_main_lobe_error": analysis["speed/main_lobe"].attrs["speed_error"],
                   "v_affine": theory["p_speed_z"],
                   "v_relaxed": relaxed.attrs["p_speed_z"] if relaxed is not None and relaxed.attrs.get("computed") else float("nan")}
            rows.append(row)
            print(f"da/delta = {da:4.2f} seed {seed}: main lobe {row['v_main_lobe']:.2f} m/s, affine {row['v_affine']:.2f}, "
                  f"relaxed {row['v_relaxed']:.2f}  ({time.time() - start:.0f} s)", flush=True)

    csv_path = os.path.join(args.out, "sweep.csv")
    with open(csv_path + ".tmp", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    os.replace(csv_path + ".tmp", csv_path)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for key, label, style in [("v_main_lobe", "measured (main lobe)", "o-"), ("v_affine", "affine theory", "s--"),
                              ("v_relaxed", "relaxed theory", "^:")]:
        mean = [np.mean([r[key] for r in rows if r["da_over_delta"] == da]) for da in levels]
        std = [np.std([r[key] for r in rows if r["da_over_delta"] == da]) for da in levels]
        ax.errorbar(levels, mean, yerr=std, fmt=style, capsize=3, label=label)
    ax.set_xlabel("polydispersity da / delta")
    ax.set_ylabel("P-wave speed along z [m/s]")
    ax.set_title(f"{base.name}: {args.seeds} seeds per level")
    ax.legend()
    fig.tight_layout()
    png = os.path.join(args.out, "sweep.png")
    fig.savefig(png + ".tmp.png", dpi=150)
    os.replace(png + ".tmp.png", png)
    print(f"{len(rows)} runs in {time.time() - start:.0f} s: table -> {csv_path}, figure -> {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
