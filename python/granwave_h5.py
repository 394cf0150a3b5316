#!/usr/bin/python3
"""Readers for granwave's HDF5 files: results.h5 and analysis.h5 (docs/hdf5-layout.md).

Everything that knows a path inside these files lives here, so that a change of layout is a
change to this one module.  Run with Debian's Python (/usr/bin/python3: numpy, h5py).

    res = read_results("out/mono")        # a case folder or a results.h5 path
    ana = read_analysis("out/mono")       # a case folder or an analysis.h5 path

analysis.h5 is the one source of truth for picks, fits, theory, spectra and dispersion: it is
written by the C++ analysis (`granwave analyse DIR`, `granwave paper`;
src/granwave/io/analysis_file.cpp) and read here as that writer lays it out.  A folder without
one raises MissingAnalysis; a file of another format or of an unknown format_version raises
LayoutError.  Arrays keep the file's orientation ([nf][nl] for the spectra, [nfd][nq] for the
dispersion map).
"""

import math
import os
from dataclasses import dataclass, field
from typing import Dict, Optional

import h5py
import numpy as np

RESULTS_FORMAT = "granwave-results"
ANALYSIS_FORMAT = "granwave-analysis"
# version 2: units, long_name and dimension scales, compressed datasets, results.h5 without the
# derived sigma_zz_scaled unless asked for ([output] derived = "all"); version 1 reads the same
KNOWN_VERSIONS = {RESULTS_FORMAT: {1, 2}, ANALYSIS_FORMAT: {1, 2}}
RESULTS_FILE = "results.h5"
ANALYSIS_FILE = "analysis.h5"
# pick kinds, in the order the figures draw them; also the names of the /speed/<kind> fits
PICK_KINDS = ("peak", "threshold", "precursor")     # per-layer picks: picks/<kind>_time, _found
TRACKED_KINDS = {"main_lobe": "main_lobe_time", "front": "front_time", "lobe_threshold": "lobe_threshold_time"}


class LayoutError(RuntimeError):
    """A file that is not of the expected format, version or layout."""


class MissingAnalysis(FileNotFoundError):
    """A case folder without analysis.h5."""


def _str(value):
    if isinstance(value, (bytes, np.bytes_)):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.shape == ():
        return _str(value[()])
    return str(value)


def _check_format(f, expected, path):
    fmt = _str(f.attrs.get("format", ""))
    if fmt != expected:
        raise LayoutError(f"{path}: format {fmt!r}, expected {expected!r}")
    version = int(f.attrs.get("format_version", -1))
    if version not in KNOWN_VERSIONS[expected]:
        raise LayoutError(f"{path}: {expected} format_version {version} is not known to this reader "
                          f"(known: {sorted(KNOWN_VERSIONS[expected])}); update python/granwave_h5.py")


def _file_in(path_or_dir, filename):
    return os.path.join(path_or_dir, filename) if os.path.isdir(path_or_dir) else path_or_dir


def _need(f, path, name):
    if name not in f:
        raise LayoutError(f"{path}: no /{name}; not the layout of docs/hdf5-layout.md")
    return f[name]


# ---------------------------------------------------------------------------------------------
# results.h5: the raw signals
# ---------------------------------------------------------------------------------------------
@dataclass
class Results:
    path: str
    name: str
    polydispersity: float        # da / delta
    stiffness: float             # k [N/m]
    sigma_zz0: float             # mean equilibrium sigma_zz over the mobile layers [Pa]
    excited_layer: int
    time: np.ndarray             # [nt] s
    sigma_zz: np.ndarray         # [nt][nl] Pa
    checksum: str = ""           # the file's `checksum` attribute ("" : none)
    mode: str = "p"              # wave.mode: "p" (source along z), "s" (along x) or "rotation" (spins about y); earlier builds: "p"
    tangential_stiffness: float = 0.0   # k_t of the lattice contact [N/m]
    sigma_xz: Optional[np.ndarray] = None   # [nt][nl] Pa, the S wave's component (mode "s" only)
    layer_spin: Optional[np.ndarray] = None  # [nt][nl][3] rad/s, mean spin per layer (laws with torques only)
    packing_kind: str = "fcc"    # packing.kind: "fcc" (a lattice) or "random"; earlier builds: "fcc"

    @property
    def signal_stress(self):
        """The signal the analysis picks [nt][nl]: sigma_zz (P) or sigma_xz (S) [Pa], or a rotational
        wave's spin about y [rad/s] (mode "rotation")."""
        if self.mode == "rotation":
            return self.layer_spin[:, :, 1]
        return self.sigma_xz if self.mode == "s" else self.sigma_zz

    @property
    def sigma_zz_scaled(self):
        """sigma_zz / sigma_zz0 [1]: derived here (results.h5 stores it only with [output] derived = "all")."""
        return self.sigma_zz / self.sigma_zz0

    @property
    def nl(self):
        return self.sigma_zz.shape[1]

    @property
    def nt(self):
        return self.sigma_zz.shape[0]

    @property
    def label(self):
        if self.packing_kind == "random":  # da/delta is a lattice's polydispersity
            return f"{self.name} (random packing)"
        return f"{self.name} (da/\u03b4 = {self.polydispersity:g})"


def _sigma_zz(f, path):
    """[nt][nl] sigma_zz [Pa]: the dataset, or the zz component of the stress tensors where a file
    stores only those (the derived datasets are optional, docs/hdf5-layout.md)."""
    if "sigma_zz" in f:
        return np.asarray(f["sigma_zz"][()], dtype=float)
    return np.asarray(_need(f, path, "stress")[:, :, 2, 2], dtype=float)


def units(f, name):
    """The `units` attribute of dataset `name` of an open file ("" in files of format version 1)."""
    return _str(f[name].attrs.get("units", ""))


def read_results(path_or_dir):
    if not os.path.exists(path_or_dir):
        raise FileNotFoundError(f"{path_or_dir}: no such case folder")
    path = _file_in(path_or_dir, RESULTS_FILE)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path_or_dir} has no {RESULTS_FILE}; run `granwave run CASE --out {path_or_dir}` first")
    with h5py.File(path, "r") as f:
        _check_format(f, RESULTS_FORMAT, path)
        a = f.attrs
        return Results(
            path=path,
            name=_str(a["name"]),
            polydispersity=float(a["polydispersity"]),
            stiffness=float(a["stiffness"]),
            sigma_zz0=float(a["sigma_zz0"]),
            excited_layer=int(a["excited_layer"]),
            time=np.asarray(_need(f, path, "time")[()], dtype=float),
            sigma_zz=_sigma_zz(f, path),
            checksum=_str(a.get("checksum", "")),
            mode=_str(a.get("mode", "p")),
            tangential_stiffness=float(a.get("tangential_stiffness", 0.0)),
            sigma_xz=(np.asarray(_need(f, path, "stress")[:, :, 0, 2], dtype=float)
                      if _str(a.get("mode", "p")) == "s" else None),
            layer_spin=np.asarray(f["layer_spin"][()], dtype=float) if "layer_spin" in f else None,
            packing_kind=_str(a.get("packing_kind", "fcc")),
        )


# ---------------------------------------------------------------------------------------------
# analysis.h5: picks, fits, theory, spectra, dispersion
# ---------------------------------------------------------------------------------------------
@dataclass
class Fit:
    """/speed/<kind>: least squares z = speed t + intercept over fit entries [first, last)."""
    kind: str
    speed: float                 # [m/s]
    speed_error: float           # standard error of speed [m/s]
    intercept: float             # z at t = 0 [m]
    first_layer: int             # layers of entries first and last - 1
    last_layer: int
    used: int                    # entries with a pick
    step_detected: bool          # a lobe jump in the arrival sequence
    step_layer: int              # first layer after the largest step (-1: none)
    step_size: float             # its excess time [s] (> 0: a later lobe)
    steps: list = field(default_factory=list)   # every step: (first layer after it, excess [s])
    first_entry: int = 0         # the fit's entries [first_entry, last_entry) of /speed/fit_layers
    last_entry: int = 0

    def arrival(self, distance):
        """Fitted arrival time [s] at `distance` from the source [m]: t = (z - intercept) / speed."""
        return (np.asarray(distance, dtype=float) - self.intercept) / self.speed

    def residual(self, distance, time):
        """Pick time minus the fitted line [s] (the file's residual_time, at any entry)."""
        return np.asarray(time, dtype=float) - self.arrival(distance)


@dataclass
class Analysis:
    path: str
    name: str
    layers: int
    samples: int
    excited_layer: int
    layer_spacing: float                      # d [m]
    distance: np.ndarray                      # [nl] |z - z_source| [m]
    rest_sigma_zz: np.ndarray                 # [nl] rest stress subtracted from the signal [Pa]
    t_reflect: np.ndarray                     # [nl] picks use t < t_reflect [s]
    picks: Dict[str, np.ndarray]              # kind -> [nl] pick time [s], NaN where not found
    fits: Dict[str, Fit]                      # kind -> Fit, only the fits made (ok = 1)
    theory: Dict[str, float]                  # /theory attributes (density, p_speed_z, ...)
    spectra_frequency: np.ndarray             # [nf] Hz
    spectra_amplitude: np.ndarray             # [nf][nl] Pa
    spectra_power: np.ndarray                 # [nf][nl] Pa^2/Hz
    dispersion_frequency: np.ndarray          # [nfd] Hz
    dispersion_wavenumber: np.ndarray         # [nq] rad/m, ascending, -pi/d .. pi/d
    dispersion_amplitude: np.ndarray          # [nfd][nq] Pa
    dispersion_analytic: np.ndarray           # [nq] Hz, monodisperse lattice
    dispersion_end_time: float                # last time transformed [s]
    ridge_frequency: np.ndarray               # [nq] Hz, NaN where not valid
    ridge: Dict[str, float] = field(default_factory=dict)   # q_min, q_max, points, *_abs_deviation
    results_checksum: str = ""                # checksum of the results.h5 analysed ("" : not recorded)
    fit_layers: np.ndarray = None             # [ne] layer of each fit entry (entry n: n layers from the source)
    attenuation: Optional[Dict[str, np.ndarray]] = None   # /attenuation datasets by name; None: no group
    mode: str = "p"                           # the wave analysed: "p" (picks on sigma_zz) or "s" (on sigma_xz)
    lattice_frequency: Optional[np.ndarray] = None  # [nq][6] Hz, the lattice's branches with spins (None: earlier files)
    lattice_kind: Optional[np.ndarray] = None       # [nq][6] 0 P, 1 S, 2 rotation, 3 torsion

    @property
    def p_speed(self):
        """Long-wavelength P speed along z of the contact stiffness tensor [m/s]."""
        return self.theory["p_speed_z"]

    @property
    def mode_speed(self):
        """The analysed wave's long-wavelength speed along z [m/s]: P's, or S's (sqrt(C_xzxz/rho))."""
        return self.theory.get("mode_speed", self.theory["p_speed_z"])

    def band_edge(self, stiffness, tangential_stiffness=0.0):
        """Top of the monodisperse acoustic band (1/pi) sqrt(2k/m) [Hz], m = mass at a0; for an S wave
        the branch of (k_n + k_t) / 2."""
        k = 0.5 * (stiffness + tangential_stiffness) if self.mode != "p" else stiffness
        return math.sqrt(2.0 * k / self.theory["particle_mass"]) / math.pi


def _read_fit(f, path, kind, fit_layers):
    group = _need(f, path, f"speed/{kind}")
    g = group.attrs
    steps = _need(group, path, "steps")
    if not int(g["ok"]):
        return None
    first, last = int(g["first"]), int(g["last"])      # entries [first, last)
    if not 0 <= first < last <= len(fit_layers):
        raise LayoutError(f"{path}: /speed/{kind} entries [{first}, {last}) outside /speed/fit_layers "
                          f"({len(fit_layers)} entries)")
    return Fit(kind=kind, speed=float(g["speed"]), speed_error=float(g["speed_error"]),
               intercept=float(g["intercept"]), first_layer=int(fit_layers[first]),
               last_layer=int(fit_layers[last - 1]), used=int(g["used"]),
               step_detected=bool(int(g["step_detected"])), step_layer=int(g["step_layer"]),
               step_size=float(g["step_size"]),
               steps=list(zip((int(v) for v in steps["layer"][()]), (float(v) for v in steps["size"][()]))),
               first_entry=first, last_entry=last)


def _scalars(attrs):
    return {k: float(v) for k, v in attrs.items()
            if np.ndim(v) == 0 and not isinstance(v, (str, bytes, np.bytes_))}


def _datasets(group):
    """The datasets directly in `group` as float arrays, by name."""
    return {k: np.asarray(v[()], dtype=float) for k, v in group.items() if isinstance(v, h5py.Dataset)}


def read_analysis(path_or_dir):
    """The analysis of a case: a folder holding analysis.h5, or the file itself."""
    path = _file_in(path_or_dir, ANALYSIS_FILE)
    if not os.path.isfile(path):
        folder = path_or_dir if os.path.isdir(path_or_dir) else os.path.dirname(path) or "."
        raise MissingAnalysis(f"{folder} has no {ANALYSIS_FILE}; run `granwave analyse {folder}` first")
    with h5py.File(path, "r") as f:
        _check_format(f, ANALYSIS_FORMAT, path)

        def data(name, dtype=float):
            return np.asarray(_need(f, path, name)[()], dtype=dtype)

        picks = {}
        for kind in PICK_KINDS:
            t = data(f"picks/{kind}_time").copy()
            t[data(f"picks/{kind}_found", np.uint8) == 0] = np.nan
            picks[kind] = t
        # the tracked main lobe, its flank and the front (NaN where not found); analyses
        # written before the tracker have none
        tracked = [k for k, name in TRACKED_KINDS.items() if f"picks/{name}" in f and f"speed/{k}" in f]
        for kind in tracked:
            picks[kind] = data(f"picks/{TRACKED_KINDS[kind]}")
        fit_layers = data("speed/fit_layers", np.int64)
        fits = {}
        for kind in tuple(tracked) + PICK_KINDS:
            fit = _read_fit(f, path, kind, fit_layers)
            if fit is not None:
                fits[kind] = fit
        theory = _scalars(_need(f, path, "theory").attrs)
        for key in ("p_speed_z", "particle_mass"):
            if key not in theory:
                raise LayoutError(f"{path}: /theory has no attribute {key!r}")
        ridge = data("dispersion/ridge/frequency").copy()
        ridge[data("dispersion/ridge/valid", np.uint8) == 0] = np.nan
        a = f.attrs
        return Analysis(
            path=path,
            name=_str(a["name"]),
            mode=_str(a.get("mode", "p")),
            layers=int(a["layers"]),
            samples=int(a["samples"]),
            excited_layer=int(a["excited_layer"]),
            layer_spacing=float(a["layer_spacing"]),
            distance=data("distance"),
            rest_sigma_zz=data("rest_sigma_zz"),
            t_reflect=data("t_reflect"),
            picks=picks,
            fits=fits,
            theory=theory,
            spectra_frequency=data("spectra/frequency"),
            spectra_amplitude=data("spectra/amplitude"),
            spectra_power=data("spectra/power"),
            dispersion_frequency=data("dispersion/frequency"),
            dispersion_wavenumber=data("dispersion/wavenumber"),
            dispersion_amplitude=data("dispersion/amplitude"),
            dispersion_analytic=data("dispersion/analytic_frequency"),
            lattice_frequency=data("dispersion/lattice_frequency") if "dispersion/lattice_frequency" in f else None,
            lattice_kind=data("dispersion/lattice_kind") if "dispersion/lattice_kind" in f else None,
            dispersion_end_time=float(f["dispersion"].attrs["end_time"]),
            ridge_frequency=ridge,
            ridge=_scalars(f["dispersion/ridge"].attrs),
            results_checksum=_str(a.get("results_checksum", "")),
            fit_layers=fit_layers,
            # attenuation: alpha(f), Q(f), cutoff frequency per layer (names provisional; absent
            # in analyses of earlier builds)
            # (a group with no frequencies: the window did not fit the record, see its why_not)
            attenuation=(_datasets(f["attenuation"])
                         if "attenuation" in f and f["attenuation"].get("frequency") is not None
                         and f["attenuation"]["frequency"].size > 0 else None),
        )


def check_pair(res, ana):
    """Raise LayoutError when analysis.h5 is not the analysis of this results.h5 (a stale file)."""
    problems = []
    if ana.name != res.name:
        problems.append(f"case name {ana.name!r} != {res.name!r}")
    if (ana.samples, ana.layers) != (res.nt, res.nl):
        problems.append(f"{ana.samples} samples x {ana.layers} layers != {res.nt} x {res.nl}")
    if ana.excited_layer != res.excited_layer:
        problems.append(f"excited layer {ana.excited_layer} != {res.excited_layer}")
    if ana.results_checksum and ana.results_checksum != res.checksum:
        problems.append(f"it analysed results with checksum {ana.results_checksum}, "
                        f"not these ({res.checksum or 'no checksum'}): the results were replaced since")
    if problems:
        folder = os.path.dirname(ana.path) or "."
        raise LayoutError(f"{ana.path} does not match {res.path} ({'; '.join(problems)}); "
                          f"rerun `granwave analyse {folder}`")
