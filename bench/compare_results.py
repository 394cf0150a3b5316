#!/usr/bin/python3
"""Compares granwave results files dataset by dataset: the largest difference of each, relative
to the largest magnitude in the first file, and whether they are identical bit for bit.

    /usr/bin/python3 bench/compare_results.py REFERENCE.h5 OTHER.h5 [OTHER.h5 ...]

Exit status 0 when every OTHER is bit-identical to REFERENCE, 1 otherwise. Attributes that
record how a run went (timings, ranks) are not compared.
"""
import sys

import h5py
import numpy as np


def datasets(f):
    """Every dataset by path, with the derived ones a file may leave out (format version 2 stores
    sigma_zz_scaled only with [output] derived = "all") derived from what it stores."""
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    if "sigma_zz" not in out and "stress" in out:
        out["sigma_zz"] = out["stress"][:, :, 2, 2]
    if "sigma_zz_scaled" not in out and "sigma_zz" in out and "sigma_zz0" in f.attrs:
        out["sigma_zz_scaled"] = out["sigma_zz"] / f.attrs["sigma_zz0"]
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    with h5py.File(sys.argv[1], "r") as f:
        ref = datasets(f)
    all_identical = True
    for other in sys.argv[2:]:
        with h5py.File(other, "r") as f:
            got = datasets(f)
        worst, identical = 0.0, True
        for name, a in ref.items():
            b = got.get(name)
            if b is None or a.shape != b.shape:
                print(f"{other}: {name}: missing or of another shape")
                identical = False
                continue
            if a.dtype.kind not in "fiu":
                continue
            if not np.array_equal(a, b):
                identical = False
                scale = float(np.max(np.abs(a))) or 1.0
                worst = max(worst, float(np.max(np.abs(a.astype(float) - b.astype(float)))) / scale)
        print(f"{other}: {len(ref)} datasets, " + ("bit-identical" if identical else f"max difference {worst:.3g} of the signal"))
        all_identical = all_identical and identical
    sys.exit(0 if all_identical else 1)


if __name__ == "__main__":
    main()
