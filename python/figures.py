#!/usr/bin/python3
"""Figures of granwave wave runs, drawn from the C++ analysis.

    /usr/bin/python3 python/figures.py --cases DIR1 DIR2 ... --out FIGDIR

Each DIR is an output folder of `granwave run` that `granwave analyse DIR` has analysed: it holds
results.h5 (the signals) and analysis.h5 (picks, fits, theory, spectra, dispersion).  analysis.h5
is the only source of those numbers; a folder without one is an error (exit status 2) that says
to run `granwave analyse DIR`.  results.h5 gives only the stress traces of signals.png.
Writes into FIGDIR:

    signals.png             stress signals at 10 layers + their power spectra, least against most
                            polydisperse case
    freq_space_<case>.png   spectral amplitude against distance from the source and frequency
    dispersion_<case>.png   2-D Fourier amplitude against wavenumber and frequency, with the
                            analytic monodisperse dispersion relation and the ridge
    arrivals.png            arrival picks against distance, fitted lines and speeds, all cases

--require-analysis is accepted and does nothing (analysis.h5 is always required; `granwave paper`
passes it).
"""

import argparse
import math
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm, Normalize  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import granwave_h5  # noqa: E402

DPI = 150
N_TRACES = 10
MAX_MARKERS = 40          # pick markers per case and kind in arrivals.png
PICK_STYLE = {  # kind -> (label, marker, filled, fit line style)
    "main_lobe": ("main lobe (tracked)", "o", True, "-"),
    "front": ("front (onset of the first lobe)", "^", False, ":"),
    "lobe_threshold": ("10 % of the main lobe", "s", False, "--"),
    "peak": ("first peak (diagnostic)", "x", True, "-."),
    "threshold": ("10 % of the first peak", "+", True, (0, (1, 3))),
    "precursor": ("precursor", "v", False, (0, (3, 1, 1, 1))),
}
# the picks arrivals.png shows: the tracked ones and the first-peak diagnostic (analyses written
# before the tracker: the per-layer picks)
ARRIVAL_KINDS = ("main_lobe", "front", "lobe_threshold", "peak")
OVERLAP_FRACTION = 0.004  # fit lines closer than this fraction of the axis height look like one


class Case:
    def __init__(self, directory):
        self.directory = directory
        self.res = granwave_h5.read_results(directory)
        self.ana = granwave_h5.read_analysis(directory)
        granwave_h5.check_pair(self.res, self.ana)
        self.tag = re.sub(r"[^A-Za-z0-9_.-]+", "_", self.res.name) or "case"

    @property
    def title(self):
        return self.res.label

    @property
    def band_edge(self):
        return self.ana.band_edge(self.res.stiffness)



def save_atomically(fig, path):
    """Writes the PNG to a temporary name beside it, then renames it over `path`: a kill leaves
    the old figure or the new one, never half a file."""
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        fig.savefig(tmp, dpi=DPI, format="png")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)

def arrival_kinds(case):
    kinds = [k for k in ARRIVAL_KINDS if k in case.ana.picks]
    return kinds if "main_lobe" in kinds else list(granwave_h5.PICK_KINDS)


def speed_text(fit):
    """'218.08 \u00b1 0.012 m/s': the speed to the precision of its standard error."""
    err = fit.speed_error
    n = 1 if not (np.isfinite(err) and err > 0) else int(min(6, max(0, 1 - math.floor(math.log10(err)))))
    return f"{fit.speed:.{n}f} \u00b1 {err:.{n}f} m/s"


def frequency_limit(cases, fmax_khz):
    if fmax_khz:
        return fmax_khz * 1e3
    return 1.5 * max(c.band_edge for c in cases)


def trace_layers(case, n=N_TRACES):
    return np.unique(np.round(np.linspace(case.res.excited_layer, case.res.nl - 1, n)).astype(int))


# ---------------------------------------------------------------------------------------------
def fig_signals(cases, out, baseline, fmax):
    by_poly = sorted(cases, key=lambda c: c.res.polydispersity)
    shown = [by_poly[0]] if len(by_poly) == 1 else [by_poly[0], by_poly[-1]]
    ncol = len(shown)
    fig, axes = plt.subplots(2, ncol, figsize=(6.2 * ncol + 1.2, 10), squeeze=False,
                             gridspec_kw={"height_ratios": [1.6, 1]}, constrained_layout=True)
    dmax = max(c.ana.distance.max() for c in shown) * 1e3
    cmap = plt.get_cmap("viridis")
    norm = Normalize(0, dmax)
    for j, case in enumerate(shown):
        res, ana = case.res, case.ana
        if baseline == "layer":   # the signal of the analysis: sigma_zz - rest sigma_zz of each layer
            x = (res.sigma_zz - ana.rest_sigma_zz[None, :]) / res.sigma_zz0
        else:
            x = (res.sigma_zz - res.sigma_zz0) / res.sigma_zz0
        layers = trace_layers(case)
        dist = ana.distance * 1e3
        spacing = (dist[layers[-1]] - dist[layers[0]]) / max(1, len(layers) - 1)
        ax = axes[0, j]
        tms = res.time * 1e3
        tp = ana.picks.get("main_lobe", ana.picks["peak"])
        for l in layers:
            y = x[:, l]
            peak = np.max(np.abs(y))
            scale = 0.45 * spacing / peak if peak > 0 else 0.0
            ax.plot(tms, dist[l] + scale * y, color=cmap(norm(dist[l])), lw=0.9)
            ax.text(tms[-1] * 1.005, dist[l], f"{peak:.1e}", fontsize=7, va="center", ha="left")
            if np.isfinite(tp[l]):
                ax.plot(tp[l] * 1e3, dist[l] + 0.55 * spacing, "v", color="crimson", ms=4)
            tr = ana.t_reflect[l] * 1e3
            if np.isfinite(tr) and tr <= tms[-1]:
                ax.plot([tr, tr], [dist[l] - 0.4 * spacing, dist[l] + 0.4 * spacing], color="0.45",
                        lw=1.2, solid_capstyle="butt")
        ax.set_xlim(tms[0], tms[-1])
        ax.set_ylim(dist[layers[0]] - 0.8 * spacing, dist[layers[-1]] + 0.8 * spacing)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("distance from source [mm]  (trace offset)")
        base = "\u03c3$_{zz}^{rest}$(layer)" if baseline == "layer" else "\u03c3$_{zz0}$"
        ax.set_title(f"{case.title}\n(\u03c3$_{{zz}}$ \u2212 {base}) / \u03c3$_{{zz0}}$, each trace scaled "
                     f"to its peak |value| (right)", fontsize=9)
        ax.grid(alpha=0.3)
        if j == 0:
            ax.plot([], [], "v", color="crimson", ms=4,
                    label="main-lobe pick" if "main_lobe" in ana.picks else "first-peak pick")
            ax.plot([], [], "|", color="0.45", ms=8, mew=1.2, label="t$_{reflect}$ (picks only before)")
            ax.legend(loc="lower right", fontsize=7, framealpha=0.9)

        ax = axes[1, j]
        f, p = ana.spectra_frequency, ana.spectra_power       # [nf], [nf][nl]
        sel = f <= fmax
        pmax = max(np.max(p[sel, l]) for l in layers)
        if not (np.isfinite(pmax) and pmax > 0):
            pmax = 1.0
        for l in layers:
            ax.semilogy(f[sel] / 1e3, np.maximum(p[sel, l], pmax * 1e-12), color=cmap(norm(dist[l])), lw=0.9)
        fc = case.band_edge / 1e3
        ax.axvline(fc, color="k", ls=":", lw=1)
        ax.text(fc, pmax * 2, f"monodisperse band edge {fc:.1f} kHz ", fontsize=7, va="bottom", ha="right")
        ax.set_ylim(pmax * 1e-9, pmax * 20)
        ax.set_xlim(0, fmax / 1e3)
        ax.set_xlabel("frequency [kHz]")
        ax.set_ylabel("power spectral density of \u03c3$_{zz}$ \u2212 \u03c3$_{zz}^{rest}$ [Pa$^2$/Hz]")
        ax.set_title(f"power spectra (Hann-windowed whole record), {res.name}", fontsize=9)
        ax.grid(alpha=0.3, which="both")
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes[:, -1], shrink=0.6,
                 label="distance from source [mm]")
    path = os.path.join(out, "signals.png")
    save_atomically(fig, path)
    plt.close(fig)
    return path


def _log_norm(a, decades):
    vmax = float(np.nanmax(a)) if a.size else float("nan")
    if not np.isfinite(vmax) or vmax <= 0:
        vmax = 1.0
    return LogNorm(vmin=vmax * 10.0 ** (-decades), vmax=vmax)


def fig_freq_space(case, out, fmax, decades):
    ana = case.ana
    f = ana.spectra_frequency
    sel = f <= fmax
    a = np.abs(ana.spectra_amplitude[sel])                 # [nf][nl]
    dist = ana.distance * 1e3
    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    norm = _log_norm(a, decades)
    m = ax.pcolormesh(dist, f[sel] / 1e3, np.clip(a, norm.vmin, None), norm=norm, cmap="magma",
                      shading="nearest", rasterized=True)
    fc = case.band_edge / 1e3
    ax.axhline(fc, color="cyan", ls="--", lw=1)
    ax.text(dist.max(), fc, f"monodisperse band edge {fc:.1f} kHz ", color="cyan", fontsize=8,
            ha="right", va="bottom")
    ax.set_xlabel("distance from source [mm]")
    ax.set_ylabel("frequency [kHz]")
    ax.set_title(f"frequency\u2013space map: {case.title}", fontsize=10)
    fig.colorbar(m, ax=ax, label="spectral amplitude of \u03c3$_{zz}$ \u2212 \u03c3$_{zz}^{rest}$  "
                                 "[Pa, log scale]")
    path = os.path.join(out, f"freq_space_{case.tag}.png")
    save_atomically(fig, path)
    plt.close(fig)
    return path


def fig_dispersion(case, out, fmax, decades, negative_q=False):
    ana = case.ana
    q, f = ana.dispersion_wavenumber, ana.dispersion_frequency
    cols = np.ones(q.size, bool) if negative_q else (q >= 0)
    sel = f <= fmax
    a = np.abs(ana.dispersion_amplitude[sel][:, cols])    # [nfd][nq]
    analytic = ana.dispersion_analytic[cols]
    ridge = ana.ridge_frequency[cols]
    q = q[cols]
    d = ana.layer_spacing
    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    norm = _log_norm(a, decades)
    m = ax.pcolormesh(q / 1e3, f[sel] / 1e3, np.clip(a, norm.vmin, None), norm=norm, cmap="magma",
                      shading="nearest", rasterized=True)
    ax.plot(q / 1e3, analytic / 1e3, color="cyan", ls="--", lw=1.3,
            label="monodisperse lattice: f = (1/\u03c0)\u221a(2k/m) |sin(qd/2)|")
    rs = ana.ridge
    inside = np.isfinite(ridge) & (q >= rs.get("q_min", -np.inf) - 1e-9) & (q <= rs.get("q_max", np.inf) + 1e-9)
    if inside.any():
        mean_dev = rs.get("mean_abs_deviation", float("nan"))
        max_dev = rs.get("max_abs_deviation", float("nan"))
        ax.plot(q[inside] / 1e3, ridge[inside] / 1e3, "o", ms=3, mfc="none", mec="lime", mew=0.8,
                label=f"ridge (maximum over f per q, qd/\u03c0 \u2264 {rs.get('q_max', np.nan) * d / math.pi:.2f}): "
                      f"|ridge/lattice \u2212 1| mean {mean_dev:.2%}, max {max_dev:.2%}")
    ax.set_xlim(float(np.min(q)) / 1e3, float(np.max(q)) / 1e3)
    ax.set_ylim(0, fmax / 1e3)
    ax.set_xlabel("wavenumber q [rad/mm]" + ("  (q > 0: towards +z)" if negative_q else ""))
    ax.set_ylabel("frequency [kHz]")
    top = ax.secondary_xaxis("top", functions=(lambda x: x * 1e3 * d / math.pi,
                                               lambda x: x * math.pi / d / 1e3))
    top.set_xlabel("q d / \u03c0")
    ax.set_title(f"dispersion map: {case.title}, t \u2264 {ana.dispersion_end_time * 1e3:.2f} ms", fontsize=10)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.85)
    fig.colorbar(m, ax=ax, label="|2-D Fourier amplitude| of \u03c3$_{zz}$ \u2212 \u03c3$_{zz}^{rest}$ "
                                 "[Pa, log scale]")
    path = os.path.join(out, f"dispersion_{case.tag}.png")
    save_atomically(fig, path)
    plt.close(fig)
    return path


def _overlaps(lines, tol):
    """Pairs of fit lines (index i < j) that lie within tol of each other over their common range.

    lines: list of (xs [m], ys [any unit]) sampled on the same distance grid, NaN outside the fit."""
    pairs = []
    for i in range(len(lines)):
        for j in range(i + 1, len(lines)):
            yi, yj = lines[i], lines[j]
            both = np.isfinite(yi) & np.isfinite(yj)
            if both.sum() >= 2 and np.max(np.abs(yi[both] - yj[both])) < tol:
                pairs.append((i, j, float(np.max(np.abs(yi[both] - yj[both])))))
    return pairs


def _span(lines):
    vals = np.concatenate([l[np.isfinite(l)] for l in lines]) if lines else np.zeros(1)
    return max(float(np.ptp(vals)) if vals.size else 0.0, 1e-12)


def fig_arrivals(cases, out):
    cases = sorted(cases, key=lambda c: c.res.polydispersity)
    fig, (ax, axr) = plt.subplots(2, 1, figsize=(11, 9), sharex=True, constrained_layout=True,
                                  gridspec_kw={"height_ratios": [1.5, 1]})
    colors = [plt.get_cmap("tab10")(i % 10) for i in range(len(cases))]
    # reference speed of the residual panel: the theory of the first (least polydisperse) case
    ref = cases[0]
    v_ref = ref.ana.p_speed
    dmax = max(float(np.nanmax(c.ana.distance)) for c in cases)
    grid = np.linspace(0.0, dmax, 400)

    # the fit lines first, to find the ones that would hide each other
    lines = []   # (case index, kind, fit, t on grid [s] with NaN outside the fit range)
    for ci, case in enumerate(cases):
        for kind in arrival_kinds(case):
            fit = case.ana.fits.get(kind)
            if fit is None:
                continue
            lo, hi = case.ana.distance[fit.first_layer], case.ana.distance[fit.last_layer]
            t = np.where((grid >= min(lo, hi)) & (grid <= max(lo, hi)), fit.arrival(grid), np.nan)
            lines.append((ci, kind, fit, t))
    top_lines = [l[3] for l in lines]
    res_lines = [l[3] - grid / v_ref for l in lines]
    hidden_top = {i for i, _, _ in _overlaps(top_lines, OVERLAP_FRACTION * _span(top_lines))}
    res_pairs = _overlaps(res_lines, OVERLAP_FRACTION * _span(res_lines))
    hidden_res = {i for i, _, _ in res_pairs}
    # one note line per pair of cases (same pick kind) or per case (two kinds of one case)
    groups = {}
    for i, j, gap in res_pairs:
        (ci, ki), (cj, kj) = lines[i][:2], lines[j][:2]
        if ki == kj:
            key = f"{cases[ci].res.name} under {cases[cj].res.name}"
            what = PICK_STYLE[ki][0]
        else:
            key = cases[ci].res.name
            what = f"{PICK_STYLE[ki][0]} under {PICK_STYLE[kj][0]}"
        groups.setdefault(key, []).append(f"{what} (≤ {gap * 1e6:.1f} µs apart)")
    notes = [f"{key}: {', '.join(whats)}" for key, whats in groups.items()]

    for n, (ci, kind, fit, t) in enumerate(lines):
        case, col = cases[ci], colors[ci]
        label, marker, filled, ls = PICK_STYLE[kind]
        for axis, y, hidden in ((ax, t * 1e3, hidden_top), (axr, (t - grid / v_ref) * 1e6, hidden_res)):
            wide = n in hidden
            axis.plot(grid * 1e3, y, color=col, ls="-" if wide else ls, lw=3.5 if wide else 1.3, alpha=0.4 if wide else 1.0,
                      zorder=2 if wide else 3, solid_capstyle="butt")
        # legend entry: the line with its pick marker
        name = f"{case.res.name} (da/\u03b4={case.res.polydispersity:g}), {label}: {speed_text(fit)}"
        ax.plot([], [], color=col, ls=ls, lw=1.3, marker=marker, ms=4, mfc=col if filled else "none",
                label=name)
    if hidden_top or hidden_res:
        ax.plot([], [], color="0.5", lw=3.5, alpha=0.4, label="wide pale line: a fit hidden under another")

    # pick markers: every step-th layer, each case shifted by a fraction of a step so that the
    # markers of cases with (nearly) equal picks fall side by side instead of on top of each other
    for ci, (case, col) in enumerate(zip(cases, colors)):
        ana = case.ana
        dist = ana.distance
        nl = dist.size
        step = max(1, int(math.ceil(nl / MAX_MARKERS)))
        idx = np.arange((ci * step) // len(cases), nl, step)
        for kind in arrival_kinds(case):
            t = ana.picks[kind]
            if not np.any(np.isfinite(t)):
                continue
            label, marker, filled, _ = PICK_STYLE[kind]
            kw = dict(marker=marker, ls="none", ms=4, color=col, mfc=col if filled else "none",
                      alpha=0.85, zorder=4)
            nofit = (f"{case.res.name} (da/\u03b4={case.res.polydispersity:g}), {label} picks (no fit)"
                     if kind not in ana.fits else None)
            ax.plot(dist[idx] * 1e3, t[idx] * 1e3, label=nofit, **kw)
            axr.plot(dist[idx] * 1e3, (t[idx] - dist[idx] / v_ref) * 1e6, **kw)

    # lobe jumps of the fits (steps of the arrival sequence), one note per layer and kind
    jumps = {}
    for ci, case in enumerate(cases):
        for kind, fit in case.ana.fits.items():
            if kind not in arrival_kinds(case):
                continue
            for layer, size in fit.steps:
                if layer >= 0:
                    jumps.setdefault((kind, layer), []).append((ci, size))
    for (kind, layer), who in sorted(jumps.items(), key=lambda kv: kv[0][1]):
        ci0, size = who[0]
        ana = cases[ci0].ana
        x = ana.distance[layer]
        y = (ana.picks[kind][layer] - x / v_ref) * 1e6
        if not np.isfinite(y):
            continue
        names = ", ".join(cases[c].res.name for c, _ in who)
        axr.annotate(f"{PICK_STYLE[kind][0]} lobe jump {size * 1e6:+.0f} \u00b5s\n({names})",
                     xy=(x * 1e3, y), xytext=(0, 28 if size < 0 else -30), textcoords="offset points",
                     ha="center", va="center", fontsize=6.5, color="0.2",
                     arrowprops=dict(arrowstyle="->", color="0.3", lw=0.8),
                     bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.75", alpha=0.85), zorder=6)

    xs = np.array([0.0, dmax])
    ax.plot(xs * 1e3, xs / v_ref * 1e3, color="k", ls=(0, (1, 2)), lw=1,
            label=f"theory v$_{{p,z}}$ = {v_ref:.1f} m/s ({ref.res.name})")
    theory = [f"{c.res.name}: {c.ana.p_speed:.1f} m/s" for c in cases]
    ax.text(0.99, 0.02, "theory v$_{p,z}$ = \u221a(C$_{zzzz}$/\u03c1)\n" + "\n".join(theory),
            transform=ax.transAxes, ha="right", va="bottom", fontsize=7.5,
            bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
    if notes:
        axr.text(0.01, 0.98, "fit lines that coincide here (the first drawn wide underneath):\n" +
                 "\n".join(notes), transform=axr.transAxes, ha="left", va="top", fontsize=7,
                 bbox=dict(boxstyle="round", fc="lightyellow", ec="0.7", alpha=0.9), zorder=7)
    axr.axhline(0, color="k", ls=(0, (1, 2)), lw=1)
    ax.set_ylabel("arrival time [ms]")
    axr.set_ylabel(f"arrival time \u2212 distance / {v_ref:.1f} m/s  [\u00b5s]")
    axr.set_xlabel("distance from source [mm]")
    step = max(1, int(math.ceil(cases[0].ana.distance.size / MAX_MARKERS)))
    every = ("every layer" if step == 1 else
             f"every {step}th layer, shifted by case so that equal picks stay visible" if len(cases) > 1 else
             f"every {step}th layer")
    ax.set_title(f"arrival picks against distance (markers: picks of {every}; lines: fits over "
                 f"their layer range)", fontsize=10)
    ax.legend(loc="upper left", fontsize=7.5, framealpha=0.9)
    ax.grid(alpha=0.3)
    axr.grid(alpha=0.3)
    path = os.path.join(out, "arrivals.png")
    save_atomically(fig, path)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", nargs="+", required=True,
                    help="case folders, each with results.h5 and analysis.h5 (granwave analyse DIR)")
    ap.add_argument("--out", required=True, help="folder for the PNGs")
    ap.add_argument("--baseline", choices=("layer", "mean"), default="layer",
                    help="static stress removed from the traces of signals.png: each layer's rest "
                         "sigma_zz of analysis.h5 (default, the analysed signal) or the scalar mean sigma_zz0")
    ap.add_argument("--fmax-khz", type=float, default=None,
                    help="upper frequency of the plots (default 1.5 x the monodisperse band edge)")
    ap.add_argument("--decades", type=float, default=4.0, help="decades of the log colour scales")
    ap.add_argument("--negative-q", action="store_true",
                    help="dispersion maps over the whole zone, q < 0 included (reflected waves)")
    ap.add_argument("--require-analysis", action="store_true",
                    help="accepted for compatibility; analysis.h5 is always required")
    args = ap.parse_args(argv)

    try:
        cases = [Case(d) for d in args.cases]
    except (granwave_h5.LayoutError, OSError, KeyError) as e:
        print(f"figures.py: error: {e}", file=sys.stderr)
        return 2
    seen = {}
    for c in cases:  # unique file tags
        n = seen.get(c.tag, 0)
        seen[c.tag] = n + 1
        if n:
            c.tag = f"{c.tag}_{n}"
    os.makedirs(args.out, exist_ok=True)
    fmax = frequency_limit(cases, args.fmax_khz)

    written = [fig_signals(cases, args.out, args.baseline, fmax)]
    for c in cases:
        written.append(fig_freq_space(c, args.out, fmax, args.decades))
        written.append(fig_dispersion(c, args.out, fmax, args.decades, args.negative_q))
    written.append(fig_arrivals(cases, args.out))
    for c in cases:
        speeds = ", ".join(f"{k} {speed_text(f)}" for k, f in c.ana.fits.items()) or "no fits"
        print(f"{c.res.name}: {c.ana.path}; {speeds}")
    for p in written:
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
