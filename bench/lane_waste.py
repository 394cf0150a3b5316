#!/usr/bin/python3
"""How many lanes the vector force kernels waste on a packing's order.

    /usr/bin/python3 bench/lane_waste.py PACKING.h5 [--skin 5e-5]

The kernels take eight consecutive spheres of a work block (runs of one layer, at most 256,
engine/force_blocks.hpp) at a time, each lane through as many neighbour slots as the eight's
largest count. This counts each sphere's neighbours within r_i + r_j + skin (skin in metres; the
case's neighbours.skin x packing.radius; bench cases: 0.05 x 1 mm) through a cell grid, and
prints the lane-iterations per listed entry (1: none wasted).
"""
import argparse

import h5py
import numpy as np


def neighbour_counts(x, r, lo, hi, periodic, skin):
    n, L = len(r), hi - lo
    cut = 2 * r.max() + skin
    nc = np.maximum((L / cut).astype(int), 1)
    cell = np.minimum(np.floor((x - lo) / L * nc).astype(int), nc - 1)
    cid = (cell[:, 0] * nc[1] + cell[:, 1]) * nc[2] + cell[:, 2]
    order = np.argsort(cid, kind="stable")
    starts = np.searchsorted(cid[order], np.arange(nc.prod() + 1))
    count = np.zeros(n, int)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                c2 = cell + np.array([dx, dy, dz])
                ok = np.ones(n, bool)
                for a in range(3):
                    if periodic[a]:
                        c2[:, a] %= nc[a]
                    else:
                        ok &= (c2[:, a] >= 0) & (c2[:, a] < nc[a])
                c2id = np.where(ok, (c2[:, 0] * nc[1] + c2[:, 1]) * nc[2] + c2[:, 2], 0)
                occupancy = np.where(ok, starts[c2id + 1] - starts[c2id], 0)
                for k in range(occupancy.max()):
                    i = np.nonzero(occupancy > k)[0]
                    j = order[starts[c2id[i]] + k]
                    d = x[i] - x[j]
                    for a in range(3):
                        if periodic[a]:
                            d[:, a] -= L[a] * np.round(d[:, a] / L[a])
                    hit = (np.sqrt((d ** 2).sum(1)) < r[i] + r[j] + skin) & (i != j)
                    np.add.at(count, i[hit], 1)
    return count


def lane_iterations(count, layer, block=256, lanes=8):
    total, i, n = 0, 0, len(count)
    while i < n:
        j = i
        while j < n and layer[j] == layer[i] and j - i < block:
            j += 1
        seg = count[i:j]
        seg = np.concatenate([seg, np.zeros((-len(seg)) % lanes, int)]).reshape(-1, lanes)
        total += lanes * seg.max(1).sum()
        i = j
    return total / count.sum()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("packing")
    ap.add_argument("--skin", type=float, default=5e-5)
    args = ap.parse_args()
    with h5py.File(args.packing, "r") as f:
        x, r, layer = f["position"][:], f["radius"][:], f["layer"][:]
        lo, hi, periodic = f["box/lo"][:], f["box/hi"][:], f["box/periodic"][:]
    count = neighbour_counts(x, r, lo, hi, periodic, args.skin)
    print(f"{len(r)} spheres, {count.mean():.3f} listed neighbours on average (at most {count.max()}); "
          f"lane-iterations per listed entry: {lane_iterations(count, layer):.3f}")


if __name__ == "__main__":
    main()
