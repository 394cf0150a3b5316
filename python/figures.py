#!/usr/bin/python3
"""Figures of granwave wave runs, drawn from the C++ analysis.

    /usr/bin/python3 python/figures.py --cases DIR1 DIR2 ... --out FIGDIR [--table table.csv]
    /usr/bin/python3 python/figures.py --cases out/my-case --out out/my-figures   # one case alone

Each DIR is an output folder of `granwave run` that `granwave analyse DIR` has analysed: it holds
results.h5 (the signals) and analysis.h5 (picks, fits, theory, spectra, dispersion).  analysis.h5
is the only source of those numbers; a folder without one is an error (exit status 2) that says
to run `granwave analyse DIR`.  results.h5 gives only the stress traces (signals.png,
overlay.png).  The signal is s = sigma_zz - sigma_zz,rest of each layer, as the analysis uses it.
"Layers from the source" counts the fit entries of analysis.h5 (entry n: n layers beyond the
excited layer); the distance in mm beside it is n d.  Writes into FIGDIR:

    signals.png             stress signals at 10 layers + their power spectra, least against most
                            polydisperse case
    overlay.png             s [Pa], not rescaled, of the least and the most polydisperse case
                            overlaid, one panel per distance (10, 50, 100, 150 layers from the source)
    freq_space_<case>.png   spectral amplitude against layers from the source and frequency, one
                            colour scale for all cases of the invocation
    dispersion_<case>.png   2-D Fourier amplitude against wavenumber and frequency, with the
                            analytic monodisperse dispersion relation and the ridge
    arrivals.png            per pick kind (main lobe, front, 10 % of the main lobe, first peak):
                            arrival time and its residual against each case's own fit, outliers
                            (|residual| > 3 x rms over the fit range) marked and counted
    headline.png            only with --table: wave speed against da/delta (main lobe, front,
                            10 % threshold, v_relaxed where the table has it, affine theory), mean
                            +/- sample std and standard error over the realisations, and the
                            deviation from the theory in %
    attenuation.png         only where analysis.h5 has an /attenuation group: alpha(f) of each
                            case and the cutoff frequency against layers from the source

--require-analysis is accepted and does nothing (analysis.h5 is always required; `granwave paper`
passes it).
"""

import argparse
import csv
import math
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm, Normalize  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import granwave_h5  # noqa: E402

DPI = 150
N_TRACES = 10
OVERLAY_LAYERS = (10, 50, 100, 150)   # layers from the source of the overlay.png panels
PICK_STYLE = {  # kind -> (label, marker, filled)
    "main_lobe": ("main lobe (tracked)", "o", True),
    "front": ("front (onset of the first lobe)", "^", False),
    "lobe_threshold": ("10 % of the main lobe", "s", False),
    "peak": ("first peak (diagnostic)", "x", True),
    "threshold": ("10 % of the first peak", "+", True),
    "precursor": ("precursor", "v", False),
}
# the picks arrivals.png shows: the tracked ones and the first-peak diagnostic (analyses written
# before the tracker: the per-layer picks)
ARRIVAL_KINDS = ("main_lobe", "front", "lobe_threshold", "peak")
OUTLIER_RMS = 3.0         # an outlier: |residual| > this x the rms residual over the fit range
RESIDUAL_VIEW = 2.5       # residual axes span this x the largest |residual| over the fit ranges
                          # (outliers left out; the axis reaches them too)
US = 1e6                  # s -> microseconds
# headline.png: table.csv column prefix -> (label, marker, marker size); <prefix>_mean, _std, _sem
# (open markers: the standard-error bar drawn over them, and coinciding series stay visible)
HEADLINE_SERIES = {
    "v_main_lobe": ("main lobe (tracked)", "o", 8),
    "v_front": ("front (onset of the first lobe)", "^", 10),
    "v_threshold": ("10 % of the main lobe", "s", 8),
}
# headline.png: the theories, lines with a +- std band: column prefix -> (label, colour, line style)
HEADLINE_THEORIES = {
    "v_theory": ("affine theory v$_{p,z}$ = \u221a(C$_{zzzz}$/\u03c1)", "k", "--"),
    "v_relaxed": ("relaxed (non-affine) theory \u221a(C$_{zzzz,relaxed}$/\u03c1)", "tab:purple", ":"),
}


class Case:
    def __init__(self, directory):
        self.directory = directory
        self.res = granwave_h5.read_results(directory)
        self.ana = granwave_h5.read_analysis(directory)
        granwave_h5.check_pair(self.res, self.ana)
        self.tag = re.sub(r"[^A-Za-z0-9_.-]+", "_", self.res.name) or "case"
        self.color = "k"

    @property
    def title(self):
        return self.res.label

    @property
    def band_edge(self):
        return self.ana.band_edge(self.res.stiffness, self.res.tangential_stiffness)

    @property
    def component(self):
        """The analysed stress component's subscript: "zz" (P wave) or "xz" (S wave)."""
        return "xz" if self.ana.mode == "s" else "zz"

    @property
    def signal_label(self):
        if self.ana.mode == "rotation":
            return "\u03c9$_y$ (layer spin)"
        return f"\u03c3$_{{{self.component}}}$ \u2212 \u03c3$_{{{self.component}}}^{{rest}}$"

    @property
    def signal_unit(self):
        """The signal's unit: Pa (a stress), rad/s (a rotational wave's spin)."""
        return "rad/s" if self.ana.mode == "rotation" else "Pa"

    @property
    def signal(self):
        """s = sigma - sigma_rest of each layer [Pa], [nt][nl]: the signal the analysis picks (sigma_zz,
        or sigma_xz for an S wave)."""
        return self.res.signal_stress - self.ana.rest_sigma_zz[None, :]

    def entry_layers(self):
        """(n, layer): fit entries, n layers from the source on the far side, and their layers."""
        layers = np.asarray(self.ana.fit_layers, dtype=int)
        return np.arange(layers.size), layers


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
    plt.close(fig)
    return path


def by_polydispersity(cases):
    return sorted(cases, key=lambda c: c.res.polydispersity)


def extremes(cases):
    """The least and the most polydisperse case (one case: itself)."""
    s = by_polydispersity(cases)
    return s[:1] if len(s) == 1 else [s[0], s[-1]]


def assign_colors(cases):
    """One colour per case for every figure, in the order of da/delta (black: the least
    polydisperse, red: the most), distinct enough for cases with nearly equal curves."""
    ordered = by_polydispersity(cases)
    middle = ["tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:cyan", "tab:olive", "tab:pink"]
    for i, c in enumerate(ordered):
        c.color = "k" if i == 0 else "tab:red" if i == len(ordered) - 1 else middle[(i - 1) % len(middle)]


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


def distance_axis(ax, spacing, which="x"):
    """A second axis in mm beside an axis of layers from the source (n d, d the layer spacing)."""
    functions = (lambda n: n * spacing * 1e3, lambda mm: mm / (spacing * 1e3))
    if which == "x":
        ax.secondary_xaxis("top", functions=functions).set_xlabel("distance from the source [mm]")
    else:
        ax.secondary_yaxis("right", functions=functions).set_ylabel("distance from the source [mm]")


def log_norm(arrays, decades):
    """One logarithmic colour scale over all `arrays`: the largest value and `decades` below it."""
    finite = [float(np.nanmax(a)) for a in arrays if a.size and np.any(np.isfinite(a))]
    vmax = max(finite) if finite else float("nan")
    if not np.isfinite(vmax) or vmax <= 0:
        vmax = 1.0
    return LogNorm(vmin=vmax * 10.0 ** (-decades), vmax=vmax)


# ---------------------------------------------------------------------------------------------
def fig_signals(cases, out, baseline, fmax):
    shown = extremes(cases)
    ncol = len(shown)
    fig, axes = plt.subplots(2, ncol, figsize=(6.2 * ncol + 1.2, 10), squeeze=False,
                             gridspec_kw={"height_ratios": [1.6, 1]}, constrained_layout=True)
    dmax = max(c.ana.distance.max() for c in shown) * 1e3
    cmap = plt.get_cmap("viridis")
    norm = Normalize(0, dmax)
    for j, case in enumerate(shown):
        res, ana = case.res, case.ana
        if baseline == "layer":   # the signal of the analysis: sigma_zz - rest sigma_zz of each layer
            x = case.signal / res.sigma_zz0
        else:
            x = (res.signal_stress - (res.sigma_zz0 if res.mode == "p" else 0.0)) / res.sigma_zz0  # (S: rest sigma_xz ~ 0)
        layers = trace_layers(case)
        dist = ana.distance * 1e3
        spacing = (dist[layers[-1]] - dist[layers[0]]) / max(1, len(layers) - 1)
        ax = axes[0, j]
        tus = res.time * US
        tp = ana.picks.get("main_lobe", ana.picks["peak"])
        for l in layers:
            y = x[:, l]
            peak = np.max(np.abs(y))
            scale = 0.45 * spacing / peak if peak > 0 else 0.0
            ax.plot(tus, dist[l] + scale * y, color=cmap(norm(dist[l])), lw=0.9)
            ax.text(tus[-1] * 1.005, dist[l], f"{peak:.1e}", fontsize=7, va="center", ha="left")
            if np.isfinite(tp[l]):
                ax.plot(tp[l] * US, dist[l] + 0.55 * spacing, "v", color="crimson", ms=4)
            tr = ana.t_reflect[l] * US
            if np.isfinite(tr) and tr <= tus[-1]:
                ax.plot([tr, tr], [dist[l] - 0.4 * spacing, dist[l] + 0.4 * spacing], color="0.45",
                        lw=1.2, solid_capstyle="butt")
        ax.set_xlim(tus[0], tus[-1])
        ax.set_ylim(dist[layers[0]] - 0.8 * spacing, dist[layers[-1]] + 0.8 * spacing)
        ax.set_xlabel("time [\u00b5s]")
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
        ax.set_ylabel(f"power spectral density of {case.signal_label} [{case.signal_unit}$^2$/Hz]")
        ax.set_title(f"power spectra (Hann-windowed whole record), {res.name}", fontsize=9)
        ax.grid(alpha=0.3, which="both")
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes[:, -1], shrink=0.6,
                 label="distance from source [mm]")
    return save_atomically(fig, os.path.join(out, "signals.png"))


def fig_overlay(cases, out):
    """s [Pa] of the least and most polydisperse case on one scale, one panel per distance."""
    shown = extremes(cases)
    entries = [n for n in OVERLAY_LAYERS if all(n < c.ana.fit_layers.size for c in shown)]
    if not entries:   # a short column: its farthest entry
        entries = [min(c.ana.fit_layers.size for c in shown) - 1]
    fig, axes = plt.subplots(len(entries), 1, figsize=(10, 2.6 * len(entries) + 1.0), sharex=True,
                             squeeze=False, constrained_layout=True)
    d = shown[0].ana.layer_spacing
    for ax, n in zip(axes[:, 0], entries):
        peaks = []
        for case in shown:
            layer = int(case.ana.fit_layers[n])
            s = case.signal[:, layer]
            ax.plot(case.res.time * US, s, color=case.color, lw=1.0)
            peaks.append(f"{case.res.name} {np.max(s):.3g} {case.signal_unit}")
            t_lobe = case.ana.picks.get("main_lobe", case.ana.picks["peak"])[layer]
            if np.isfinite(t_lobe):
                ax.plot(t_lobe * US, np.interp(t_lobe, case.res.time, s), "v", color=case.color,
                        ms=6, mec="k", mew=0.5, zorder=5)
            tr = case.ana.t_reflect[layer]
            if np.isfinite(tr) and tr <= case.res.time[-1]:
                ax.axvline(tr * US, color=case.color, ls=":", lw=1.2)
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_ylabel(f"{shown[0].signal_label} [{shown[0].signal_unit}]")
        ax.set_title(f"{n} layers from the source ({n * d * 1e3:.1f} mm)", loc="left", fontsize=9,
                     fontweight="bold")
        ax.set_title("largest compression: " + ", ".join(peaks), loc="right", fontsize=8)
        ax.grid(alpha=0.3)
    handles = [Line2D([], [], color=c.color, lw=1.0,
                      label=f"{c.title}, mean rest \u03c3$_{{zz0}}$ = {c.res.sigma_zz0 / 1e3:.1f} kPa") for c in shown]
    handles += [Line2D([], [], ls="none", marker="v", color="0.5", mec="k", mew=0.5, ms=6,
                       label="main-lobe pick" if "main_lobe" in shown[0].ana.picks else "first-peak pick"),
                Line2D([], [], color="0.5", ls=":", lw=1.2, label="t$_{reflect}$: reflections may arrive after it")]
    axes[0, 0].legend(handles=handles, loc="upper right", ncol=2, fontsize=7.5, framealpha=0.9)
    axes[-1, 0].set_xlabel("time after the kick [\u00b5s]")
    axes[-1, 0].set_xlim(shown[0].res.time[0] * US, max(c.res.time[-1] for c in shown) * US)
    scale = ", same scale for both cases" if len(shown) > 1 else ""
    fig.suptitle(f"stress pulse at fixed distances{scale} (compression positive, "
                 "each layer's rest stress removed)", fontsize=10)
    return save_atomically(fig, os.path.join(out, "overlay.png"))


def freq_space_amplitude(case, fmax):
    """(n, f [Hz], |amplitude| [nf][ne] [Pa]): the spectra of the fit entries up to fmax."""
    n, layers = case.entry_layers()
    sel = case.ana.spectra_frequency <= fmax
    return n, case.ana.spectra_frequency[sel], np.abs(case.ana.spectra_amplitude[sel][:, layers])


def freq_space_norm(cases, fmax, decades):
    """The colour scale shared by every freq_space_<case>.png of this invocation."""
    return log_norm([freq_space_amplitude(c, fmax)[2] for c in cases], decades)


def fig_freq_space(case, out, fmax, norm):
    """|spectral amplitude| against layers from the source and frequency, on the shared `norm`."""
    ana = case.ana
    n, f, a = freq_space_amplitude(case, fmax)
    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    m = ax.pcolormesh(n, f / 1e3, np.clip(a, norm.vmin, None), norm=norm, cmap="magma",
                      shading="nearest", rasterized=True)
    fc = case.band_edge / 1e3
    ax.axhline(fc, color="cyan", ls="--", lw=1)
    ax.text(n[-1], fc, f"monodisperse band edge {fc:.1f} kHz ", color="cyan", fontsize=8,
            ha="right", va="bottom")
    ax.set_xlabel("layers from the source")
    ax.set_ylabel("frequency [kHz]")
    distance_axis(ax, ana.layer_spacing)
    ax.set_title(f"frequency\u2013space map: {case.title}", fontsize=10)
    fig.colorbar(m, ax=ax, label=f"spectral amplitude of {case.signal_label}  "
                                 f"[{case.signal_unit}, log scale, same for all cases]")
    return save_atomically(fig, os.path.join(out, f"freq_space_{case.tag}.png"))


def dispersion_lines(case, cols):
    """The analytic lines of the dispersion map, as (label, frequency [Hz] per q of cols): the
    monodisperse lattice's relation, for a lattice only. A random packing has no such relation
    (its slabs are no lattice layers), so none is drawn over its map."""
    if case.res.packing_kind == "random":
        return []
    label = ("monodisperse lattice: f = (1/\u03c0)\u221a(2k/m) |sin(qd/2)|"
             + (", k = (k$_n$ + k$_t$)/2 (S)" if case.ana.mode != "p" else ""))
    return [(label, case.ana.dispersion_analytic[cols])]


def fig_dispersion(case, out, fmax, decades, negative_q=False):
    ana = case.ana
    q, f = ana.dispersion_wavenumber, ana.dispersion_frequency
    cols = np.ones(q.size, bool) if negative_q else (q >= 0)
    sel = f <= fmax
    a = np.abs(ana.dispersion_amplitude[sel][:, cols])    # [nfd][nq]
    lines = dispersion_lines(case, cols)
    ridge = ana.ridge_frequency[cols]
    branches = ana.lattice_frequency[cols] if ana.lattice_frequency is not None else None
    kinds = ana.lattice_kind[cols] if ana.lattice_kind is not None else None
    q = q[cols]
    d = ana.layer_spacing
    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    norm = log_norm([a], decades)
    m = ax.pcolormesh(q / 1e3, f[sel] / 1e3, np.clip(a, norm.vmin, None), norm=norm, cmap="magma",
                      shading="nearest", rasterized=True)
    for label, line in lines:
        ax.plot(q / 1e3, line / 1e3, color="cyan", ls="--", lw=1.3, label=label)
    if branches is not None:
        # the lattice's six branches with spins (tangential and rolling springs): P, S and the
        # rotational ones with their gap, as points coloured by what each mode mostly is
        styles = {0: ("P", "deepskyblue"), 1: ("S", "white"), 2: ("rotation (\u03b8$_x$, \u03b8$_y$)", "orange"),
                  3: ("torsion (\u03b8$_z$)", "yellowgreen")}
        # (a frictionless law leaves the spins free: their branches sit at 0 to rounding, not drawn)
        floor = 1e-6 * float(np.nanmax(branches)) if np.isfinite(branches).any() else 0.0
        for kind, (name, colour) in styles.items():
            pick = (kinds == kind) & (branches > floor) & (branches <= fmax)
            if pick.any():
                qq = np.broadcast_to(q[:, None], branches.shape)[pick]
                ax.plot(qq / 1e3, branches[pick] / 1e3, ".", ms=1.6, color=colour, alpha=0.8,
                        label=f"lattice with spins: {name}")
        gap = ana.theory.get("rotational_gap_frequency", 0.0)
        if gap > 0:
            ax.axhline(gap / 1e3, color="orange", ls=":", lw=0.8)
    rs = ana.ridge
    inside = np.isfinite(ridge) & (q >= rs.get("q_min", -np.inf) - 1e-9) & (q <= rs.get("q_max", np.inf) + 1e-9)
    if inside.any():
        mean_dev = rs.get("mean_abs_deviation", float("nan"))
        max_dev = rs.get("max_abs_deviation", float("nan"))
        ax.plot(q[inside] / 1e3, ridge[inside] / 1e3, "o", ms=3, mfc="none", mec="lime", mew=0.8,
                label=f"ridge (maximum over f per q, qd/\u03c0 \u2264 {rs.get('q_max', np.nan) * d / math.pi:.2f})"
                      + (f": |ridge/lattice \u2212 1| mean {mean_dev:.2%}, max {max_dev:.2%}" if lines else ""))
    ax.set_xlim(float(np.min(q)) / 1e3, float(np.max(q)) / 1e3)
    ax.set_ylim(0, fmax / 1e3)
    ax.set_xlabel("wavenumber q [rad/mm]" + ("  (q > 0: towards +z)" if negative_q else ""))
    ax.set_ylabel("frequency [kHz]")
    top = ax.secondary_xaxis("top", functions=(lambda x: x * 1e3 * d / math.pi,
                                               lambda x: x * math.pi / d / 1e3))
    top.set_xlabel("q d / \u03c0")
    ax.set_title(f"dispersion map: {case.title}, t \u2264 {ana.dispersion_end_time * 1e3:.2f} ms", fontsize=10)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.85)
    fig.colorbar(m, ax=ax, label=f"|2-D Fourier amplitude| of {case.signal_label} "
                                 f"[{case.signal_unit}, log scale]")
    return save_atomically(fig, os.path.join(out, f"dispersion_{case.tag}.png"))


# ---------------------------------------------------------------------------------------------
def arrival_residuals(case, kind):
    """Per fit entry of one pick kind: n, pick time [s], residual against the case's fit [s],
    in-fit-range mask, the rms residual over the fit range [s] and the outlier mask
    (|residual| > OUTLIER_RMS x rms, inside the fit range).  Residuals are NaN without a fit."""
    n, layers = case.entry_layers()
    t = case.ana.picks[kind][layers]
    fit = case.ana.fits.get(kind)
    if fit is None:
        nan = np.full(n.size, np.nan)
        return n, t, nan, np.zeros(n.size, bool), float("nan"), np.zeros(n.size, bool)
    r = fit.residual(case.ana.distance[layers], t)
    in_range = (n >= fit.first_entry) & (n < fit.last_entry) & np.isfinite(r)
    rms = float(np.sqrt(np.mean(r[in_range] ** 2))) if in_range.any() else float("nan")
    outlier = in_range & (np.abs(r) > OUTLIER_RMS * rms)
    return n, t, r, in_range, rms, outlier


def _arrival_panel(axt, axr, cases, kind):
    """One pick kind: arrival times and fits (axt), residuals against each case's fit (axr)."""
    label, marker, filled = PICK_STYLE[kind]
    spans, lim, off_scale, picked = set(), 0.0, 0, 0
    drawn = []
    for case in cases:
        if kind not in case.ana.picks:
            continue
        n, t, r, in_range, rms, outlier = arrival_residuals(case, kind)
        picked += int(np.isfinite(t).sum())
        axt.set_xlim(-0.02 * n.size, 1.02 * n.size)
        fit = case.ana.fits.get(kind)
        kw = dict(color=case.color, marker=marker, ms=2.8, mew=0.8, mfc=case.color if filled else "none")
        axt.plot(n, t * US, ls="none", **kw)
        if fit is None:
            axt.plot([], [], ls="none", label=f"{case.res.name}: picks, no fit", **kw)
            continue
        d = case.ana.distance[case.ana.fit_layers]
        axt.plot(n, fit.arrival(d) * US, color=case.color, lw=0.7, ls=":")
        rng = slice(fit.first_entry, fit.last_entry)
        axt.plot(n[rng], fit.arrival(d[rng]) * US, color=case.color, lw=1.2)
        jumps = sum(1 for layer, _ in fit.steps if layer >= 0)
        legend = (f"{case.res.name}: {speed_text(fit)}, rms {rms * US:.2g} \u00b5s, "
                  f"{int(outlier.sum())} outlier{'s' if outlier.sum() != 1 else ''}"
                  + (f", {jumps} lobe jump{'s' if jumps != 1 else ''}" if jumps else ""))
        axt.plot([], [], ls="-", lw=1.2, label=legend, **kw)
        spans.add((fit.first_entry, fit.last_entry - 1))
        regular = in_range & ~outlier
        if regular.any():
            lim = max(lim, RESIDUAL_VIEW * float(np.max(np.abs(r[regular]))))
        if outlier.any():
            lim = max(lim, 1.15 * float(np.max(np.abs(r[outlier]))))
        drawn.append((case, n, r, outlier, kw))
    lim = max(lim * US, 1.0)
    for case, n, r, outlier, kw in drawn:
        ru = r * US
        axr.plot(n, np.clip(ru, -lim, lim), lw=0.6, alpha=0.8, **kw)
        axr.plot(n[outlier], np.clip(ru[outlier], -lim, lim), ls="none", marker="o", ms=8, mfc="none",
                 mec="k", mew=1.0, zorder=5)
        high, low = ru > lim, ru < -lim
        off_scale += int(high.sum() + low.sum())
        axr.plot(n[high], np.full(high.sum(), 0.97 * lim), ls="none", marker=6, ms=6, color=case.color)
        axr.plot(n[low], np.full(low.sum(), -0.97 * lim), ls="none", marker=7, ms=6, color=case.color)
    for first, last in spans:
        for ax in (axt, axr):
            ax.axvspan(first, last, color="0.92", zorder=0, lw=0)
    if not picked:
        axt.text(0.5, 0.5, "no picks of this kind", transform=axt.transAxes, ha="center", va="center")
    axr.axhline(0, color="k", lw=0.8)
    axr.set_ylim(-lim, lim)
    keys = [Line2D([], [], ls="none", marker="s", ms=9, color="0.92", label="fit range"),
            Line2D([], [], ls="none", marker="o", ms=8, mfc="none", mec="k",
                   label=f"outlier: |residual| > {OUTLIER_RMS:g} \u00d7 rms in the fit range")]
    if off_scale:
        keys.append(Line2D([], [], ls="none", marker=6, ms=6, color="0.4",
                           label=f"{off_scale} picks off scale (drawn at the edge)"))
    axr.legend(handles=keys, loc="lower left", fontsize=6.5, framealpha=0.85, ncol=len(keys))
    axt.legend(loc="upper left", fontsize=6.5, framealpha=0.9)
    axt.set_title(label, fontsize=10)
    axt.set_ylabel("arrival time [\u00b5s]")
    axr.set_ylabel("pick \u2212 own fit [\u00b5s]")
    axr.set_xlabel("layers from the source")
    for ax in (axt, axr):
        ax.grid(alpha=0.3)


def fig_arrivals(cases, out):
    cases = by_polydispersity(cases)
    kinds = [k for k in PICK_STYLE if any(k in arrival_kinds(c) for c in cases)]
    ncol = 2 if len(kinds) > 1 else 1
    nrow = math.ceil(len(kinds) / ncol)
    fig = plt.figure(figsize=(7.8 * ncol, 7.0 * nrow), constrained_layout=True)
    grid = fig.add_gridspec(2 * nrow, ncol, height_ratios=[1, 1.5] * nrow)
    spacing = cases[0].ana.layer_spacing
    for i, kind in enumerate(kinds):
        row, col = divmod(i, ncol)
        axt = fig.add_subplot(grid[2 * row, col])
        axr = fig.add_subplot(grid[2 * row + 1, col], sharex=axt)
        axt.tick_params(labelbottom=False)
        _arrival_panel(axt, axr, cases, kind)
        distance_axis(axt, spacing)
    fig.suptitle("arrival picks of every layer and each case's own least-squares line (solid over the "
                 "fit range, dotted beyond); residual = pick \u2212 line", fontsize=11)
    return save_atomically(fig, os.path.join(out, "arrivals.png"))


# ---------------------------------------------------------------------------------------------
def read_table(path):
    """table.csv of `granwave paper`: one dict per row, numbers as floats (NaN: empty or not a number)."""
    def number(v):
        try:
            return float(v)
        except (TypeError, ValueError):
            return float("nan")
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows or "da_over_delta" not in rows[0]:
        raise granwave_h5.LayoutError(f"{path}: not a granwave paper table.csv (no da_over_delta column)")
    return [{k: (v if k == "case" else number(v)) for k, v in r.items()} for r in rows]


def column(rows, name):
    """The column as an array, or None when the table has no such column."""
    return np.array([r[name] for r in rows]) if name in rows[0] else None


def percent_of(v, reference):
    """100 (v / reference - 1) [%]."""
    return 100.0 * (np.asarray(v) / reference - 1.0)


def fig_headline(rows, out):
    """Speeds of table.csv (`rows`, read_table) against da/delta, and their deviation from theory."""
    rows = sorted(rows, key=lambda r: r["da_over_delta"])
    x = column(rows, "da_over_delta")
    v_th = column(rows, "v_theory_mean")
    fig, (ax, axd) = plt.subplots(2, 1, figsize=(8.5, 8.5), sharex=True, constrained_layout=True,
                                  gridspec_kw={"height_ratios": [1.5, 1]})
    for prefix, (label, color, ls) in HEADLINE_THEORIES.items():
        mean, std = column(rows, f"{prefix}_mean"), column(rows, f"{prefix}_std")
        if mean is None or v_th is None:
            continue
        std = np.nan_to_num(std) if std is not None else np.zeros_like(mean)
        for axis, y, k in ((ax, mean, 1.0), (axd, percent_of(mean, v_th), 100.0 / v_th)):
            axis.fill_between(x, y - std * k, y + std * k, color=color, alpha=0.15, lw=0)
            axis.plot(x, y, color=color, ls=ls, marker=".", ms=8, lw=1.2,
                      label=f"{label} (band: \u00b1 std)" if axis is ax else None)
    series = {}   # prefix -> mean, for the note on coinciding series
    for prefix, (label, marker, size) in HEADLINE_SERIES.items():
        mean = column(rows, f"{prefix}_mean")
        if mean is None:
            continue
        series[prefix] = mean
        std, sem = column(rows, f"{prefix}_std"), column(rows, f"{prefix}_sem")
        kw = dict(marker=marker, ms=size, mfc="none", mew=1.3, capsize=4)
        # (axis, values, factor of the error bars): m/s above, % of the theory below
        panels = [(ax, mean, 1.0)] + ([(axd, percent_of(mean, v_th), 100.0 / v_th)] if v_th is not None else [])
        for axis, y, k in panels:
            line = axis.errorbar(x, y, yerr=None if std is None else std * k, lw=1.0, elinewidth=1.0,
                                 label=label if axis is ax else None, **kw)
            if sem is not None:
                axis.errorbar(x, y, yerr=sem * k, fmt="none", elinewidth=4.0, alpha=0.7,
                              color=line[0].get_color(), zorder=4)
    coincide = [(a, b) for i, a in enumerate(series) for b in list(series)[i + 1:]]
    notes = []
    for a, b in coincide:
        same = np.isclose(series[a], series[b], rtol=1e-9, atol=0)
        if same.any():
            where = ", ".join(f"{v:g}" for v in x[same])
            notes.append(f"{HEADLINE_SERIES[a][0]} = {HEADLINE_SERIES[b][0]} at da/\u03b4 = {where}")
    n = column(rows, "realisations")
    if n is not None:
        for xi, ni in zip(x, n):
            ax.annotate(f"N = {ni:g}", xy=(xi, 0), xycoords=("data", "axes fraction"), xytext=(0, 4),
                        textcoords="offset points", ha="center", va="bottom", fontsize=8, color="0.3")
    ax.errorbar([], [], yerr=[], fmt="none", color="0.4", elinewidth=1.0, capsize=4,
                label="thin bar: sample std over the N realisations")
    ax.errorbar([], [], yerr=[], fmt="none", color="0.4", elinewidth=4.5, alpha=0.55,
                label="thick bar: standard error of the mean (N > 1)")
    ax.set_ylabel("wave speed v [m/s]")
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9, bbox_to_anchor=(0, 0.06))
    ax.grid(alpha=0.3)
    fit_range = column(rows, "fit_first_layer"), column(rows, "fit_last_layer")
    within = (f", fits over layers {fit_range[0][0]:g}\u2013{fit_range[1][0]:g} from the source"
              if fit_range[0] is not None and fit_range[1] is not None else "")
    ax.set_title(f"wave speed against polydispersity (mean over realisations{within})", fontsize=10)
    if notes:
        ax.text(0.99, 0.98, "\n".join(notes), transform=ax.transAxes, ha="right", va="top", fontsize=7.5,
                bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
    axd.set_ylabel("mean v / mean v$_{theory}$ \u2212 1 [%]")
    axd.set_xlabel("polydispersity da/\u03b4")
    axd.set_xticks(x)
    axd.grid(alpha=0.3)
    return save_atomically(fig, os.path.join(out, "headline.png"))


# ---------------------------------------------------------------------------------------------
def fig_attenuation(cases, out, fmax):
    """alpha(f) of each case and the cutoff frequency against layers from the source; None (and
    a line saying so) when no analysis.h5 has an /attenuation group."""
    have = [c for c in by_polydispersity(cases) if c.ana.attenuation]
    if not have:
        print("attenuation.png skipped: no analysis.h5 has an /attenuation group")
        return None
    fig, (ax, axc) = plt.subplots(1, 2, figsize=(13, 5), constrained_layout=True)
    for case in have:
        att = case.ana.attenuation
        if "frequency" in att and "alpha" in att:
            sel = att["frequency"] <= fmax
            ax.plot(att["frequency"][sel] / 1e3, att["alpha"][sel], color=case.color, lw=1.2, label=case.title)
        if "cutoff_frequency" in att:
            fc = att["cutoff_frequency"]
            n = att["cutoff_layers"] if "cutoff_layers" in att and att["cutoff_layers"].size == fc.size \
                else np.arange(fc.size)
            axc.plot(n, fc / 1e3, color=case.color, marker=".", ms=3, lw=0.8, label=case.title)
    alpha = np.concatenate([c.ana.attenuation.get("alpha", np.zeros(0)) for c in have])
    if alpha.size and np.all(alpha[np.isfinite(alpha)] > 0):
        ax.set_yscale("log")
    ax.set_xlim(0, fmax / 1e3)
    ax.set_xlabel("frequency [kHz]")
    ax.set_ylabel("attenuation \u03b1 [1/m]")
    ax.set_title("amplitude attenuation against frequency", fontsize=10)
    edge = have[0].band_edge / 1e3
    ax.axvline(edge, color="k", ls=":", lw=1, label=f"monodisperse band edge {edge:.1f} kHz")
    axc.axhline(edge, color="k", ls=":", lw=1, label=f"monodisperse band edge {edge:.1f} kHz")
    for axis in (ax, axc):
        axis.grid(alpha=0.3, which="both")
        axis.legend(fontsize=8)
    axc.set_xlabel("layers from the source")
    axc.set_ylabel("cutoff frequency f$_c$ [kHz]")
    axc.set_title("cutoff frequency against distance", fontsize=10)
    distance_axis(axc, have[0].ana.layer_spacing)
    return save_atomically(fig, os.path.join(out, "attenuation.png"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", nargs="+", required=True,
                    help="case folders, each with results.h5 and analysis.h5 (granwave analyse DIR)")
    ap.add_argument("--out", required=True, help="folder for the PNGs")
    ap.add_argument("--table", default=None,
                    help="table.csv of `granwave paper`: draws headline.png (speeds against da/delta)")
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
        table = read_table(args.table) if args.table else None
    except (granwave_h5.LayoutError, OSError, KeyError) as e:
        print(f"figures.py: error: {e}", file=sys.stderr)
        return 2
    seen = {}
    for c in cases:  # unique file tags
        n = seen.get(c.tag, 0)
        seen[c.tag] = n + 1
        if n:
            c.tag = f"{c.tag}_{n}"
    assign_colors(cases)
    os.makedirs(args.out, exist_ok=True)
    fmax = frequency_limit(cases, args.fmax_khz)

    written = [fig_signals(cases, args.out, args.baseline, fmax), fig_overlay(cases, args.out)]
    norm = freq_space_norm(cases, fmax, args.decades)
    for c in cases:
        written.append(fig_freq_space(c, args.out, fmax, norm))
        written.append(fig_dispersion(c, args.out, fmax, args.decades, args.negative_q))
    written.append(fig_arrivals(cases, args.out))
    if table:
        written.append(fig_headline(table, args.out))
    written.append(fig_attenuation(cases, args.out, fmax))
    for c in cases:
        speeds = ", ".join(f"{k} {speed_text(f)}" for k, f in c.ana.fits.items()) or "no fits"
        print(f"{c.res.name}: {c.ana.path}; {speeds}")
    for p in written:
        if p:
            print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
