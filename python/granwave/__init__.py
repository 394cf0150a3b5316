"""granwave from Python: the study's steps as functions, the files as numpy arrays.

    import granwave
    case = granwave.Case.from_toml("configs/poly-delta.toml").with_values({"packing.seed": 3})
    packing = granwave.relax(case)                 # numpy views: packing.positions, .radii, ...
    results = granwave.run(case, packing)           # every dataset and attribute of results.h5
    analysis = granwave.analyse(results)            # picks, speeds, theory, spectra, dispersion
    print(analysis.speed("main_lobe"), analysis["theory"].attrs["p_speed_z"])

Each call runs the same C++ code as the CLI (`granwave relax`, `run`, `analyse`): the module and
the CLI give the same numbers bit for bit (python/tests/test_module.py). The GIL is released while
relaxing, stepping and analysing; `progress=callable(phase, done, total)` is called now and then
(with the GIL), and Ctrl-C stops a run there with KeyboardInterrupt. Bad input raises
`granwave.Error` (a ValueError) with the CLI's message; a run that blows up raises
`granwave.InstabilityError` (a RuntimeError).

Files are read with h5py after granwave's own checks (format, version, schema, checksum):
`granwave.read(path)` gives a `File` (a `Results`, `Analysis`, `PackingFile` or `File`) whose
`[path]` is a dataset (numpy array) or a `Group`, each with `.attrs` (plain Python values).
"""

import math
import os
import shutil
import tempfile
import tomllib

import h5py
import numpy as np

from . import _granwave
from ._granwave import Error, InstabilityError, Packing

__version__ = _granwave.__version__
__all__ = ["Case", "Packing", "Results", "Analysis", "PackingFile", "File", "Group", "Error", "InstabilityError",
           "relax", "import_packing", "run", "analyse", "read", "config_reference", "effective_medium"]


# ---------------------------------------------------------------------------------------------
# Cases
# ---------------------------------------------------------------------------------------------
def _toml_value(value, key):
    """A Python value as a TOML literal (for case dicts and with_values)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # the shortest text that reads back as the same double
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v, key) for v in value) + "]"
    raise Error(f"{key}: a {type(value).__name__} cannot be a case value; give a number, a string, a bool or a list")


def _toml_text(d):
    top, sections = [], []
    for key, value in d.items():
        if isinstance(value, dict):
            lines = [f"[{key}]"]
            for k, v in value.items():
                if isinstance(v, dict):
                    raise Error(f"{key}.{k}: granwave's case sections hold values, not tables")
                lines.append(f"{k} = {_toml_value(v, f'{key}.{k}')}")
            sections.append("\n".join(lines))
        else:
            top.append(f"{key} = {_toml_value(value, key)}")
    return "\n".join(top + [""] + sections) + "\n"


class Case:
    """A validated case (the TOML case file of the CLI). Immutable: with_values gives a new one."""

    def __init__(self, config, origin):
        self._config = config
        self.origin = origin

    @classmethod
    def from_toml(cls, path):
        """Reads a case file, checked as `granwave run` checks it."""
        return cls(_granwave.load_config(os.fspath(path)), os.fspath(path))

    @classmethod
    def from_text(cls, text, origin="<text>"):
        return cls(_granwave.parse_config(text, origin), origin)

    @classmethod
    def from_dict(cls, d, origin="<dict>"):
        """From {"name": ..., "packing": {...}, "wave": {...}, ...}: the sections of a case file."""
        return cls(_granwave.parse_config(_toml_text(d), origin), origin)

    def with_values(self, values=None, **top_level):
        """A new case with {"section.key": value} set (as `granwave analyse --set` does)."""
        values = dict(values or {}, **top_level)
        assignments = [f"{k}={_toml_value(v, k)}" for k, v in values.items()]
        return Case(_granwave.with_assignments(self._config, assignments, "", "with_values()"), self.origin)

    def to_toml(self):
        """The resolved case: every key, defaults filled in (what `granwave config CASE` prints)."""
        return self._config.to_toml()

    def to_dict(self):
        return tomllib.loads(self.to_toml())

    @property
    def name(self):
        return self._config.name

    def __getitem__(self, key):
        """case["wave.velocity"]: a resolved value."""
        node = self.to_dict()
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise KeyError(f"{key}: not a key of the resolved case; granwave.config_reference() lists them")
            node = node[part]
        return node

    @property
    def wave_duration(self):
        return self._config.wave_duration()

    @property
    def particle_count(self):
        return self._config.particle_count()

    def __repr__(self):
        return f"granwave.Case({self.name!r} from {self.origin})"


def config_reference():
    """Every case key with its type, unit, default and range (Markdown)."""
    return _granwave.config_reference()


def _case(case):
    if isinstance(case, Case):
        return case
    if isinstance(case, (str, os.PathLike)):
        return Case.from_toml(case)
    if isinstance(case, dict):
        return Case.from_dict(case)
    raise TypeError(f"case: a granwave.Case, a case file path or a dict, not {type(case).__name__}")


def _progress_args(progress, progress_interval):
    echo = progress is True
    callback = progress if callable(progress) else None
    return dict(echo=echo, progress=callback, progress_interval=progress_interval)


# ---------------------------------------------------------------------------------------------
# Files
# ---------------------------------------------------------------------------------------------
def _plain(value):
    if isinstance(value, (bytes, np.bytes_)):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "OSU":
            return [_plain(v) for v in value.tolist()]
        return value
    if isinstance(value, np.generic):
        return value.item()
    return value


class Group:
    """A group of a granwave file: `g[name]` (a numpy array or a Group), `g.attrs` (a dict)."""

    def __init__(self, name, attrs, members):
        self.name = name
        self.attrs = attrs
        self._members = members

    def __getitem__(self, path):
        node = self
        for part in path.strip("/").split("/"):
            if not isinstance(node, Group) or part not in node._members:
                raise KeyError(f"{path}: not in {self.name} (it holds {', '.join(sorted(self._members)) or 'nothing'})")
            node = node._members[part]
        return node

    def get(self, path, default=None):
        try:
            return self[path]
        except KeyError:
            return default

    def __contains__(self, path):
        return self.get(path) is not None

    def keys(self):
        return self._members.keys()

    def items(self):
        return self._members.items()

    def walk(self):
        """(path, dataset or Group) of every member at any depth."""
        for name, member in self._members.items():
            path = f"{self.name.rstrip('/')}/{name}"
            yield path, member
            if isinstance(member, Group):
                yield from member.walk()

    def dataset_attrs(self, path):
        """The attributes of the dataset at `path` (units, long_name, ...)."""
        parent, _, name = path.strip("/").rpartition("/")
        group = self[parent] if parent else self
        return group._dataset_attrs.get(name, {})

    def __repr__(self):
        return f"<granwave group {self.name}: {', '.join(sorted(self._members))}>"


# HDF5's own attributes of dimension scales (object references): given as `dimensions` instead
_SCALE_BOOKKEEPING = {"DIMENSION_LIST", "REFERENCE_LIST"}


def _load_group(h5group):
    members, dataset_attrs = {}, {}
    for name, obj in h5group.items():
        if isinstance(obj, h5py.Group):
            members[name] = _load_group(obj)
        else:
            members[name] = _plain(obj[()])
            attrs = {k: _plain(v) for k, v in obj.attrs.items() if k not in _SCALE_BOOKKEEPING}
            if "DIMENSION_LIST" in obj.attrs:  # the dimension scales, by name, one per axis
                attrs["dimensions"] = [d[0].name.lstrip("/") if len(d) else None for d in obj.dims]
            dataset_attrs[name] = attrs
    group = Group(h5group.name, {k: _plain(v) for k, v in h5group.attrs.items()}, members)
    group._dataset_attrs = dataset_attrs
    return group


class File(Group):
    """A whole granwave file in memory. `format` is its format ("granwave-results", ...)."""

    def __init__(self, path, format, root):
        super().__init__("/", root.attrs, root._members)
        self._dataset_attrs = root._dataset_attrs
        self.path = path
        self.format = format

    def __repr__(self):
        return f"<granwave {self.format} file {self.path}>"


class Results(File):
    """results.h5: the layer signals of a wave run (docs/hdf5-layout.md)."""

    @property
    def time(self):
        return self["time"]

    @property
    def layer_z(self):
        return self["layer_z"]

    @property
    def sigma_zz(self):
        """[nt][nl] layer stress zz [Pa]: stored, or the zz component of `stress`."""
        if "sigma_zz" in self:
            return self["sigma_zz"]
        return np.ascontiguousarray(self["stress"][:, :, 2, 2])

    @property
    def sigma_zz_scaled(self):
        """sigma_zz / sigma_zz0."""
        if "sigma_zz_scaled" in self:
            return self["sigma_zz_scaled"]
        return self.sigma_zz / self.attrs["sigma_zz0"]

    def save(self, path):
        """Writes this results file (its bytes as granwave wrote them) atomically."""
        _copy_atomically(self._bytes_path, path)


class Analysis(File):
    """analysis.h5: picks, speed fits, theory, spectra, dispersion (docs/hdf5-layout.md)."""

    def speed(self, kind="main_lobe"):
        """The fitted speed [m/s] of `speed/<kind>` (main_lobe, front, lobe_threshold, peak, ...)."""
        return self[f"speed/{kind}"].attrs["speed"]

    def save(self, path):
        _copy_atomically(self._bytes_path, path)


class PackingFile(File):
    """packing.h5: a relaxed packing."""

    def packing(self):
        return Packing.load(self.path)


_CLASSES = {"granwave-results": Results, "granwave-analysis": Analysis, "granwave-packing": PackingFile}


def _copy_atomically(source, path):
    path = os.fspath(path)
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        shutil.copyfile(source, tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def read(path):
    """Reads any granwave file whole (after granwave's checks: format, version, schema, checksum)."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise Error(f"{path}: is a folder; give one of its files, e.g. {os.path.join(path, 'results.h5')}")
    fmt = _granwave.check_file(path)
    with h5py.File(path, "r") as f:
        root = _load_group(f)
    f = _CLASSES.get(fmt, File)(path, fmt, root)
    f._bytes_path = path
    return f


# ---------------------------------------------------------------------------------------------
# The study's steps
# ---------------------------------------------------------------------------------------------
def relax(case, *, threads=None, progress=None, progress_interval=0.2):
    """Builds the case's packing and relaxes it to static equilibrium (`granwave relax`)."""
    return _granwave.relax(_case(case)._config, threads=threads, **_progress_args(progress, progress_interval))


def import_packing(case, path, *, relax=True, threads=None, progress=None, progress_interval=0.2):
    """A LAMMPS data file (atom_style sphere) or an `x y z r [frozen]` table as the case's packing
    (`granwave run CASE --packing FILE`), relaxed from its positions unless relax=False."""
    return _granwave.import_packing(_case(case)._config, os.fspath(path), relax=relax, threads=threads,
                                    **_progress_args(progress, progress_interval))


class _TempFolder:
    """A folder for one call's files, removed when the File that holds them is collected."""

    def __init__(self):
        self.path = tempfile.mkdtemp(prefix="granwave-")

    def __del__(self):
        shutil.rmtree(self.path, ignore_errors=True)


def _kept_file(folder, name):
    f = read(os.path.join(folder.path, name))
    f._folder = folder  # the folder (and the file's bytes, for save()) live as long as f
    return f


def run(case, packing=None, *, threads=None, progress=None, progress_interval=0.2, contact_network=True,
        out=None):
    """The wave run of `case` (`granwave run`): from `packing` (a Packing; a packing.h5 path; a
    LAMMPS data file or a table, imported and relaxed), else from the case's packing relaxed first. Returns the Results, every dataset and attribute
    of results.h5. `out`: also write results.h5 there (a file path; atomically)."""
    case = _case(case)
    packing_file = ""
    if isinstance(packing, (str, os.PathLike)):
        packing_file = os.fspath(packing)
        with open(packing_file, "rb") as fh:
            hdf5 = fh.read(8) == b"\x89HDF\r\n\x1a\n"
        packing = Packing.load(packing_file) if hdf5 else import_packing(case, packing_file, threads=threads)
    folder = _TempFolder()
    _granwave.run_to_file(case._config, packing, os.path.join(folder.path, "results.h5"), packing_file=packing_file,
                          contact_network=contact_network, threads=threads,
                          **_progress_args(progress, progress_interval))
    results = _kept_file(folder, "results.h5")
    if out is not None:
        results.save(out)
    return results


def analyse(results, *, out=None, **settings):
    """The analysis of a run (`granwave analyse`): `results` is a Results or a results.h5 path;
    `settings` override the case's [analysis] keys (fit_last_layer=120, ...). Returns the Analysis,
    every dataset and attribute of analysis.h5. `out`: also write analysis.h5 there."""
    if isinstance(results, Results):
        results_path = results._bytes_path
    elif isinstance(results, (str, os.PathLike)):
        results_path = os.fspath(results)
        if os.path.isdir(results_path):
            results_path = os.path.join(results_path, "results.h5")
    else:
        raise TypeError(f"results: a granwave.Results or a results.h5 path, not {type(results).__name__}")
    assignments = [f"{k}={_toml_value(v, 'analysis.' + k)}" for k, v in settings.items()]
    folder = _TempFolder()
    _granwave.analyse_to_file(results_path, os.path.join(folder.path, "analysis.h5"), assignments)
    analysis = _kept_file(folder, "analysis.h5")
    if out is not None:
        analysis.save(out)
    return analysis


def effective_medium(case, pressure, volume_fraction, coordination):
    """The Walton / Digby effective medium of the case's grains and contact law at a pressure [Pa],
    volume fraction and coordination (src/granwave/analysis/effective_medium.hpp): a dict with the
    mean contact force [N], its overlap [m], k_n and k_t [N/m], the bulk and shear moduli [Pa] and
    the P and S speeds [m/s]. A packing's own numbers are in Packing.info (pressure,
    volume_fraction, coordination_number)."""
    return _granwave.effective_medium(_case(case)._config, float(pressure), float(volume_fraction), float(coordination))
