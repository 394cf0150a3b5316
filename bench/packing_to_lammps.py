#!/usr/bin/python3
"""Write a LAMMPS data file (atom_style sphere) from a granwave packing.h5.

    /usr/bin/python3 bench/packing_to_lammps.py PACKING.h5 OUT.data

Reads the datasets position [N][3], radius [N], layer [N], frozen [N], box/lo, box/hi,
box/periodic and the root attributes density and layers (docs/hdf5-layout.md), and writes

  Atoms # sphere        id type diameter density x y z   (type 1 mobile, type 2 frozen)
  Molecules             id layer+2                      (read by 'fix property/atom mol')

The layer index is shifted by 2 so that LAMMPS chunk IDs are positive: the bottom boundary
layer (granwave layer -1) is chunk 1, mobile layer L is chunk L+2, the top boundary layer is
chunk layers+2. Positions are written with 17 significant digits (round-trip exact).
"""
import sys

import h5py
import numpy as np

FORMAT = "granwave-packing"


def read_packing(path):
    with h5py.File(path, "r") as f:
        fmt = f.attrs.get("format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        if fmt != FORMAT:
            raise SystemExit(f"{path}: format {fmt!r}, expected {FORMAT!r} (granwave relax CASE --out DIR)")
        return {
            "position": np.asarray(f["position"][...], dtype=np.float64),
            "radius": np.asarray(f["radius"][...], dtype=np.float64),
            "layer": np.asarray(f["layer"][...], dtype=np.int64),
            "frozen": np.asarray(f["frozen"][...], dtype=np.int64),
            "lo": np.asarray(f["box/lo"][...], dtype=np.float64),
            "hi": np.asarray(f["box/hi"][...], dtype=np.float64),
            "periodic": np.asarray(f["box/periodic"][...], dtype=np.int64),
            "density": float(f.attrs["density"]),
            "layers": int(f.attrs["layers"]),
            "layer_spacing": float(f.attrs["layer_spacing"]),
        }


def write_data(p, out):
    n = len(p["radius"])
    if not (p["periodic"][0] and p["periodic"][1]) or p["periodic"][2]:
        raise SystemExit(f"box/periodic = {p['periodic'].tolist()}: the LAMMPS input assumes 'boundary p p f'")
    lines = [
        f"LAMMPS data file from a granwave packing: {n} spheres, {p['layers']} mobile layers "
        f"(type 1 mobile, type 2 frozen; molecule ID = granwave layer + 2)",
        "",
        f"{n} atoms",
        "2 atom types",
        "",
        f"{p['lo'][0]:.17g} {p['hi'][0]:.17g} xlo xhi",
        f"{p['lo'][1]:.17g} {p['hi'][1]:.17g} ylo yhi",
        f"{p['lo'][2]:.17g} {p['hi'][2]:.17g} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    types = np.where(p["frozen"] != 0, 2, 1)
    x = p["position"]
    d = 2.0 * p["radius"]
    rho = p["density"]
    lines += [
        f"{i + 1} {types[i]} {d[i]:.17g} {rho:.17g} {x[i, 0]:.17g} {x[i, 1]:.17g} {x[i, 2]:.17g}" for i in range(n)
    ]
    lines += ["", "Molecules", ""]
    lines += [f"{i + 1} {p['layer'][i] + 2}" for i in range(n)]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    if len(argv) != 3:
        raise SystemExit(__doc__)
    p = read_packing(argv[1])
    write_data(p, argv[2])
    print(f"packing_to_lammps: {len(p['radius'])} spheres, {p['layers']} mobile layers -> {argv[2]}")


if __name__ == "__main__":
    main(sys.argv)
