#!/usr/bin/python3
"""A figure of the packing itself: the contact forces of a few layers, one packing beside another.

    /usr/bin/python3 python/packing_figure.py --packings MONO/packing.h5 POLY/packing.h5 \\
        --out packing.png [--layers 3] [--first-layer L] [--dpi 150]

Each PACKING is a packing.h5 of `granwave relax` / `granwave run` (docs/hdf5-layout.md), or the
output folder holding one.  For every particle the script sums the magnitudes of its normal contact
forces, f = k * overlap (k: the file's `stiffness` attribute; the reference law, linear normal
spring), over the pairs within r_i + r_j, with the periodic minimum image along the periodic axes
of box/periodic.  Boundary neighbours count, as in the C++ snapshot (probe/particle_stress.hpp,
contact_force_sum); a frozen neighbour's force is as real as any other.

The figure has one column per packing, in the order given (monodisperse beside polydisperse), and
one row per layer: `--layers` consecutive mobile layers from the middle of the packing (or from
`--first-layer`), top layer first, each seen from above (x-y, in mm from the box corner).  Circles
are drawn to their radius, the periodic images that overlap the box included and clipped to it, and
coloured by the force sum with one colour bar [N] shared by every panel.  Column titles give the
case name and da/delta (read from the `config` attribute, TOML: polydispersity under [packing]),
the mean and the relative spread of the force sum over the drawn particles.

The PNG is written atomically (a temporary name in the same folder, then os.replace).  Prints one
line per packing (particles, contacts per mobile particle, force sums).  Exit status 0 when
written, 2 for bad input (a missing or unknown file, a layer range outside the packing).

Needs Debian's Python (/usr/bin/python3 with numpy, h5py, matplotlib).
"""

import argparse
import math
import os
import re
import sys

import h5py

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from granwave_h5 import _str  # noqa: E402  (HDF5 attribute -> text, one definition)
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
import numpy as np  # noqa: E402

PACKING_FORMAT = "granwave-packing"
KNOWN_VERSIONS = {1, 2}          # 2: units, long_name, compressed datasets (docs/hdf5-layout.md)
PACKING_FILE = "packing.h5"
CMAP = "viridis"
MM = 1e3


class InputError(RuntimeError):
    """Bad input: the message says what and how to fix it (exit status 2)."""


class Packing:
    """The datasets and attributes of one packing.h5 that the figure needs."""

    def __init__(self, path_or_dir):
        path = os.path.join(path_or_dir, PACKING_FILE) if os.path.isdir(path_or_dir) else path_or_dir
        if not os.path.isfile(path):
            raise InputError(f"{path_or_dir}: no packing file there; make one with "
                             f"`granwave relax CASE --out DIR` and give DIR/{PACKING_FILE}")
        self.path = path
        try:
            f = h5py.File(path, "r")
        except OSError as e:
            raise InputError(f"{path}: not an HDF5 file ({e}); give a packing.h5 written by granwave")
        with f:
            fmt = _str(f.attrs.get("format", ""))
            if fmt != PACKING_FORMAT:
                raise InputError(f"{path}: format {fmt!r}, expected {PACKING_FORMAT!r}; "
                                 f"give a packing.h5 (results.h5 holds no positions)")
            version = int(f.attrs.get("format_version", -1))
            if version not in KNOWN_VERSIONS:
                raise InputError(f"{path}: {PACKING_FORMAT} format_version {version} is not known to this script "
                                 f"(known: {sorted(KNOWN_VERSIONS)}); update python/packing_figure.py")
            try:
                self.position = np.asarray(f["position"][()], dtype=float).reshape(-1, 3)
                self.radius = np.asarray(f["radius"][()], dtype=float)
                self.layer = np.asarray(f["layer"][()], dtype=np.int64)
                self.frozen = np.asarray(f["frozen"][()], dtype=np.uint8)
                self.lo = np.asarray(f["box/lo"][()], dtype=float)
                self.hi = np.asarray(f["box/hi"][()], dtype=float)
                self.periodic = np.asarray(f["box/periodic"][()], dtype=bool)
                self.stiffness = float(f.attrs["stiffness"])
                self.layers = int(f.attrs["layers"])
                self.config = _str(f.attrs.get("config", ""))
                self.coordination_attr = float(f.attrs.get("coordination_number", float("nan")))
            except KeyError as e:
                raise InputError(f"{path}: {e} missing; not the layout of docs/hdf5-layout.md")
        n = len(self.radius)
        if not (self.position.shape[0] == n == len(self.layer) == len(self.frozen)):
            raise InputError(f"{path}: position, radius, layer and frozen differ in length")
        self.name = config_value(self.config, "name", None, r'"([^"]*)"') or os.path.basename(
            os.path.dirname(os.path.abspath(path)))
        poly = config_value(self.config, "polydispersity", "packing", r"([-+0-9.eE]+)")
        self.polydispersity = float(poly) if poly is not None else float("nan")

    @property
    def length(self):
        return self.hi - self.lo


def config_value(toml, key, table, value_pattern):
    """The raw value of `key` in [table] (None: the top level) of a TOML text, or None."""
    current = None
    for line in toml.splitlines():
        line = line.split("#", 1)[0].strip()
        m = re.fullmatch(r"\[([^\]]+)\]", line)
        if m:
            current = m.group(1).strip()
            continue
        if current != table:
            continue
        m = re.fullmatch(rf"{re.escape(key)}\s*=\s*{value_pattern}\s*", line)
        if m:
            return m.group(1)
    return None


def contact_pairs(p):
    """(i, j, overlap) of every pair i < j with overlap = r_i + r_j - |x_i - x_j| > 0 (minimum image).

    Sorted along z, each block of particles is compared with those within 2 r_max in z; along a
    periodic z the comparison is all against all (tests only)."""
    x, r = p.position, p.radius
    n = len(r)
    length = p.length
    reach = 2.0 * float(r.max()) if n else 0.0
    order = np.argsort(x[:, 2], kind="stable")
    xs, rs = x[order], r[order]
    z = xs[:, 2]
    I, J, O = [], [], []
    block = 256
    for s in range(0, n, block):
        e = min(n, s + block)
        if p.periodic[2]:
            j0, j1 = 0, n
        else:
            j0 = int(np.searchsorted(z, z[s] - reach, side="left"))
            j1 = int(np.searchsorted(z, z[e - 1] + reach, side="right"))
        d = xs[s:e, None, :] - xs[None, j0:j1, :]
        for axis in range(3):
            if p.periodic[axis]:
                d[..., axis] -= length[axis] * np.rint(d[..., axis] / length[axis])
        dist = np.sqrt(np.einsum("abk,abk->ab", d, d))
        overlap = rs[s:e, None] + rs[None, j0:j1] - dist
        a, b = np.nonzero(overlap > 0.0)
        ia, jb = a + s, b + j0
        keep = ia < jb  # each pair once (sorted index), never a particle with itself
        I.append(order[ia[keep]])
        J.append(order[jb[keep]])
        O.append(overlap[a[keep], b[keep]])
    if not I:
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0)
    i, j, o = np.concatenate(I), np.concatenate(J), np.concatenate(O)
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    return lo, hi, o


def contact_force_sum(p):
    """Per particle: the sum of k * overlap over its contacts [N], and its number of contacts."""
    i, j, o = contact_pairs(p)
    n = len(p.radius)
    f = p.stiffness * o
    total = np.bincount(i, weights=f, minlength=n) + np.bincount(j, weights=f, minlength=n)
    count = np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
    return total, count


def layer_range(p, count, first):
    if count < 1:
        raise InputError(f"--layers {count}: draw at least 1 layer")
    if count > p.layers:
        raise InputError(f"--layers {count}: {p.path} has only {p.layers} mobile layers")
    start = (p.layers - count) // 2 if first is None else first
    if start < 0 or start + count > p.layers:
        raise InputError(f"--first-layer {start}: layers {start}..{start + count - 1} are not all among the mobile "
                         f"layers 0..{p.layers - 1} of {p.path}")
    return list(range(start, start + count))


def draw_layer(ax, p, force, layer, norm, cmap):
    """Top view of one layer: circles to scale, periodic images that reach into the box, clipped."""
    sel = np.nonzero(p.layer == layer)[0]
    L = p.length
    shifts = [(0.0, 0.0)]
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            if (sx, sy) != (0, 0) and (sx == 0 or p.periodic[0]) and (sy == 0 or p.periodic[1]):
                shifts.append((sx * L[0], sy * L[1]))
    patches, values = [], []
    for q in sel:
        cx, cy, r = p.position[q, 0] - p.lo[0], p.position[q, 1] - p.lo[1], p.radius[q]
        for dx, dy in shifts:
            x, y = cx + dx, cy + dy
            if x + r < 0 or x - r > L[0] or y + r < 0 or y - r > L[1]:
                continue
            patches.append(Circle((x * MM, y * MM), r * MM))
            values.append(force[q])
    coll = PatchCollection(patches, cmap=cmap, norm=norm, edgecolor="white", linewidth=0.8)
    coll.set_array(np.asarray(values))
    ax.add_collection(coll)  # clipped to the axes, whose frame is the box
    ax.set_xlim(0.0, L[0] * MM)
    ax.set_ylim(0.0, L[1] * MM)
    ax.set_aspect("equal")
    for spine in ax.spines.values():
        spine.set_linewidth(1.2)
    z = p.position[sel, 2].mean() - p.lo[2] if len(sel) else float("nan")
    ax.set_title(f"layer {layer}, z = {z * MM:.2f} mm", fontsize=9, pad=4)
    return len(sel)


def case_title(p, drawn_forces):
    da = "?" if math.isnan(p.polydispersity) else f"{p.polydispersity:g}"
    mean = float(np.mean(drawn_forces)) if len(drawn_forces) else float("nan")
    spread = float(np.std(drawn_forces) / mean) if len(drawn_forces) and mean > 0 else float("nan")
    return f"{p.name}: da/\u03b4 = {da}\nmean \u03a3|F| = {mean:.4g} N, std/mean = {spread:.3f}"


def save_atomically(fig, out, dpi):
    folder = os.path.dirname(os.path.abspath(out))
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, f".{os.path.basename(out)}.tmp-{os.getpid()}")
    try:
        fig.savefig(tmp, format="png", dpi=dpi)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def make_figure(packings, out, layers=3, first_layer=None, dpi=150):
    cases = []
    for p in packings:
        force, count = contact_force_sum(p)
        rows = layer_range(p, layers, first_layer)
        mobile = p.frozen == 0
        z = float(count[mobile].mean()) if mobile.any() else float("nan")
        drawn = np.isin(p.layer, rows)
        cases.append((p, force, rows, drawn))
        print(f"{p.name}: {len(p.radius)} particles, {int(count.sum()) // 2} contacts, "
              f"{z:.4f} contacts per mobile particle (file: {p.coordination_attr:.4f}), "
              f"force sum over layers {rows[0]}..{rows[-1]}: mean {force[drawn].mean():.6g} N, "
              f"min {force[drawn].min():.6g} N, max {force[drawn].max():.6g} N")
    all_drawn = np.concatenate([force[drawn] for _, force, _, drawn in cases])
    vmin, vmax = float(all_drawn.min()), float(all_drawn.max())
    if vmax - vmin < 1e-9 * max(abs(vmax), 1e-300):  # one value everywhere: a band around it
        vmin, vmax = vmin * 0.95, vmax * 1.05 if vmax > 0 else 1.0
    norm = Normalize(vmin=vmin, vmax=vmax)
    cmap = plt.get_cmap(CMAP)

    ncol, nrow = len(cases), layers
    aspect = max(c[0].length[1] / c[0].length[0] for c in cases)
    # layout in inches: panels of 3 in, room for the headers above and the colour bar on the right
    panel_w, panel_h = 3.0, 3.0 * aspect
    left, right, wgap = 0.75, 1.6, 0.55
    top, bottom, hgap = 1.35, 0.65, 0.5
    width = left + ncol * panel_w + (ncol - 1) * wgap + right
    height = top + nrow * panel_h + (nrow - 1) * hgap + bottom
    fig, axes = plt.subplots(nrow, ncol, figsize=(width, height), squeeze=False, sharex="col", sharey="col")
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height, top=1 - top / height,
                        wspace=wgap / panel_w, hspace=hgap / panel_h)
    for col, (p, force, rows, drawn) in enumerate(cases):
        for row, layer in enumerate(reversed(rows)):  # top layer first
            ax = axes[row][col]
            draw_layer(ax, p, force, layer, norm, cmap)
            if row == nrow - 1:
                ax.set_xlabel("x [mm]")
            if col == 0:
                ax.set_ylabel("y [mm]")
        box = axes[0][col].get_position()
        fig.text(0.5 * (box.x0 + box.x1), box.y1 + 0.3 / height, case_title(p, force[drawn]), ha="center",
                 va="bottom", fontsize=10)
    y0, y1 = axes[-1][0].get_position().y0, axes[0][0].get_position().y1
    bar_h = min(y1 - y0, 5.0 / height)
    x0 = 1 - (right - 0.25) / width
    cax = fig.add_axes([x0, 0.5 * (y0 + y1) - 0.5 * bar_h, 0.22 / width, bar_h])
    bar = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax)
    bar.set_label("sum of a particle's normal\ncontact forces \u03a3|F| [N]")
    fig.suptitle(f"contact forces, {nrow} middle layer{'s' if nrow > 1 else ''} (top view, circles to scale,\n"
                 f"periodic images clipped at the box)", fontsize=11, y=1 - 0.1 / height, va="top")
    save_atomically(fig, out, dpi)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--packings", nargs="+", required=True, metavar="PACKING",
                    help="packing.h5 files (or folders holding one), e.g. MONO/packing.h5 POLY/packing.h5")
    ap.add_argument("--out", required=True, help="PNG file to write")
    ap.add_argument("--layers", type=int, default=3, help="consecutive mobile layers to draw (default 3)")
    ap.add_argument("--first-layer", type=int, default=None,
                    help="lowest layer drawn (default: the middle layers)")
    ap.add_argument("--dpi", type=int, default=150)
    args = ap.parse_args(argv)
    try:
        packings = [Packing(p) for p in args.packings]
        make_figure(packings, args.out, args.layers, args.first_layer, args.dpi)
    except InputError as e:
        print(f"packing_figure.py: error: {e}", file=sys.stderr)
        return 2
    print(f"figure -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
