"""The Python module `granwave` against the CLI (pytest; ctest runs it as python.module).

    GRANWAVE_BINARY=build/granwave PYTHONPATH=build/python /usr/bin/python3 -m pytest python/tests

Every check runs the same tiny case through the CLI and through the module and compares the
files: the numbers must agree bit for bit (wall-clock times, versions and file names aside).
"""

import os
import subprocess
import sys
import threading
import time

import h5py
import numpy as np
import pytest

import granwave

BINARY = os.environ.get("GRANWAVE_BINARY", "granwave")
HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))

CASE = """name = "tiny-poly"

[packing]
nx = 4
ny = 4
layers = 30
polydispersity = 1.0
seed = 3

[wave]
duration = 2e-4
"""

# attributes that differ between two honest runs of the same case (wall-clock, where, which build)
VOLATILE = {"stepping_seconds", "output_seconds", "communication_seconds", "granwave_version", "checksum",
            "packing_file", "results_file", "results_checksum", "wall_seconds", "analysis_seconds",
            "DIMENSION_LIST", "REFERENCE_LIST"}  # (object references: compared as `dimensions`)


def cli(*args):
    r = subprocess.run([BINARY, *args], capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    return r


@pytest.fixture(scope="module")
def cli_case(tmp_path_factory):
    """The tiny case run and analysed by the CLI: (case file, folder)."""
    tmp = tmp_path_factory.mktemp("cli")
    toml = tmp / "tiny.toml"
    toml.write_text(CASE)
    out = tmp / "run"
    r = cli("run", str(toml), "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    r = cli("analyse", str(out))
    assert r.returncode == 0, r.stderr
    return toml, out


def assert_same_file(a_path, b, skip=VOLATILE):
    """Every dataset and attribute of the HDF5 file a_path equals the granwave.File b, bit for bit."""
    seen = 0
    with h5py.File(a_path, "r") as a:
        def compare_attrs(obj, attrs, where):
            for k, v in obj.attrs.items():
                if k in skip:
                    continue
                got = attrs[k]
                if isinstance(v, bytes):
                    v = v.decode()
                if isinstance(v, str):
                    assert got == v, f"{where}@{k}"
                elif isinstance(v, np.ndarray) and v.dtype.kind in "OSUV":
                    assert str(v.tolist()) == str(np.asarray(got).tolist()), f"{where}@{k}"
                else:
                    assert np.array_equal(np.asarray(v), np.asarray(got), equal_nan=True), f"{where}@{k}"
            assert set(k for k in obj.attrs if k not in skip) == set(k for k in attrs if k not in skip), where

        def visit(name, obj):
            nonlocal seen
            if isinstance(obj, h5py.Dataset):
                got = b[name]
                assert isinstance(got, np.ndarray), name
                mine = obj[()]
                assert got.dtype == mine.dtype and got.shape == mine.shape, name
                # bit for bit: compare the bytes (NaN payloads included)
                assert mine.tobytes() == got.tobytes(), name
                attrs = b.dataset_attrs(name)
                compare_attrs(obj, {k: v for k, v in attrs.items() if k != "dimensions"}, name)
                if "DIMENSION_LIST" in obj.attrs:
                    assert attrs["dimensions"] == [d[0].name.lstrip("/") for d in obj.dims], name
                seen += 1
            else:
                compare_attrs(obj, b[name].attrs, name)

        compare_attrs(a, b.attrs, "/")
        a.visititems(visit)
        names_a = set()
        a.visit(names_a.add)
        names_b = set(p.lstrip("/") for p, _ in b.walk())
        assert names_a == names_b
    assert seen > 5


def test_a_case_read_from_python_resolves_to_the_text_granwave_config_prints(cli_case):
    toml, _ = cli_case
    case = granwave.Case.from_toml(toml)
    r = cli("config", str(toml))
    assert r.returncode == 0
    assert case.to_toml() == r.stdout
    again = granwave.Case.from_dict(case.to_dict())
    assert again.to_toml() == case.to_toml()
    assert case["packing.polydispersity"] == 1.0
    assert case.with_values({"wave.velocity": 2e-4})["wave.velocity"] == 2e-4


def test_a_bad_key_raises_a_value_error_with_the_clis_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(CASE.replace("duration", "duraton"))
    r = cli("run", str(bad), "--out", str(tmp_path / "o"))
    assert r.returncode == 2
    message = r.stderr.strip().removeprefix("granwave: error: ")
    with pytest.raises(ValueError) as e:
        granwave.Case.from_toml(bad)
    assert str(e.value) == message
    assert isinstance(e.value, granwave.Error)
    with pytest.raises(granwave.Error, match="packing.radius"):
        granwave.Case.from_dict({"packing": {"radius": -1e-3}})
    with pytest.raises(granwave.Error, match="wave.velocty"):
        granwave.Case.from_toml(toml_with(tmp_path, CASE)).with_values({"wave.velocty": 1.0})


def toml_with(tmp_path, text):
    p = tmp_path / "case.toml"
    p.write_text(text)
    return p


def test_a_packing_relaxed_from_python_is_the_clis_packing_bit_for_bit(cli_case, tmp_path):
    toml, _ = cli_case
    r = cli("relax", str(toml), "--out", str(tmp_path / "relax"), "--quiet")
    assert r.returncode == 0, r.stderr
    packing = granwave.relax(granwave.Case.from_toml(toml))
    with h5py.File(tmp_path / "relax" / "packing.h5", "r") as f:
        assert f["position"][()].tobytes() == packing.positions.tobytes()
        assert f["radius"][()].tobytes() == packing.radii.tobytes()
        assert np.array_equal(f["layer"][()], packing.layers)
        assert np.array_equal(f["frozen"][()], packing.frozen)
    assert packing.positions.shape == (16 * 32, 3)
    assert not packing.positions.flags.writeable  # a view of the packing itself
    assert packing.info["relaxed"] and packing.info["coordination_number"] > 10
    # a packing saved from Python is a packing file the CLI runs from
    packing.save(tmp_path / "py-packing.h5")
    again = granwave.read(tmp_path / "py-packing.h5")
    assert again.format == "granwave-packing"
    assert again["position"].tobytes() == packing.positions.tobytes()


def test_a_run_from_python_gives_every_dataset_of_the_clis_results_bit_for_bit(cli_case):
    toml, out = cli_case
    results = granwave.run(toml)
    assert isinstance(results, granwave.Results)
    assert_same_file(out / "results.h5", results)
    assert results.sigma_zz.shape == (results.time.size, 30)
    assert results.dataset_attrs("stress")["dimensions"] == ["time", "layer_z", "component", "component"]
    assert results.dataset_attrs("stress")["units"] == "Pa"
    assert results.attrs["sigma_zz0"] > 0


def test_a_run_from_a_given_packing_equals_the_run_that_relaxes_first(cli_case):
    toml, out = cli_case
    case = granwave.Case.from_toml(toml)
    from_packing = granwave.run(case, granwave.relax(case))
    assert_same_file(out / "results.h5", from_packing)
    from_file = granwave.run(case, out / "packing.h5")
    assert_same_file(out / "results.h5", from_file)
    other = case.with_values({"packing.seed": 4})
    with pytest.raises(granwave.Error, match="different \\[packing\\] section"):
        granwave.run(other, granwave.relax(case))


def test_an_analysis_from_python_is_the_clis_analysis_bit_for_bit(cli_case, tmp_path):
    toml, out = cli_case
    analysis = granwave.analyse(granwave.read(out / "results.h5"))
    assert_same_file(out / "analysis.h5", analysis)
    assert analysis["theory"].attrs["p_speed_z"] > 0
    # settings: as `granwave analyse --set`
    r = subprocess.run(["cp", "-r", str(out), str(tmp_path / "set")])
    assert r.returncode == 0
    r = cli("analyse", str(tmp_path / "set"), "--force", "--set", "attenuation_window=1e-4")
    assert r.returncode == 0, r.stderr
    assert_same_file(tmp_path / "set" / "analysis.h5", granwave.analyse(out / "results.h5", attenuation_window=1e-4))
    with pytest.raises(granwave.Error, match="analysis.attenuaton_window"):
        granwave.analyse(out / "results.h5", attenuaton_window=1e-4)
    with pytest.raises(granwave.Error, match="changes only \\[analysis\\] keys"):
        granwave.analyse(out / "results.h5", **{"wave.velocity": 2e-3})


def test_results_and_analyses_save_to_files_the_cli_reads(cli_case, tmp_path):
    toml, out = cli_case
    results = granwave.run(toml, out=tmp_path / "results.h5")
    r = cli("info", str(tmp_path / "results.h5"))
    assert r.returncode == 0, r.stderr
    analysis = granwave.analyse(tmp_path / "results.h5", out=tmp_path / "analysis.h5")
    assert granwave.read(tmp_path / "analysis.h5")["distance"].tobytes() == analysis["distance"].tobytes()
    assert results.time.size > 100


def test_reading_a_file_that_is_not_granwaves_names_the_problem(tmp_path):
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = [1.0, 2.0]
    with pytest.raises(granwave.Error, match="foreign.h5"):
        granwave.read(foreign)
    text = tmp_path / "notes.txt"
    text.write_text("not hdf5")
    with pytest.raises(granwave.Error, match="notes.txt"):
        granwave.read(text)


def test_stepping_releases_the_gil_and_calls_back_with_progress(cli_case):
    toml, _ = cli_case
    case = granwave.Case.from_toml(toml).with_values({"wave.duration": 6e-4})
    packing = granwave.relax(case)
    counts = []
    ticks = [0]
    stop = threading.Event()

    def spin():  # counts while it holds the GIL, and gives it up at once to a thread that waits
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0)

    calls = []

    def progress(phase, done, total):
        calls.append((phase, done, total))
        counts.append(ticks[0])

    old = sys.getswitchinterval()
    sys.setswitchinterval(10.0)  # no forced switches: only a release of the GIL lets spin() run
    worker = threading.Thread(target=spin)
    worker.start()
    try:
        time.sleep(0.05)
        granwave.run(case, packing, progress=progress, progress_interval=0.0)
    finally:
        stop.set()
        sys.setswitchinterval(old)
        worker.join()
    phases = {c[0] for c in calls}
    assert any("wave" in p for p in phases), phases
    done = [c[1] for c in calls if "wave" in c[0]]
    assert done == sorted(done) and done[-1] == calls[-1][2]
    assert len([d for d in done if 0 < d < done[-1]]) >= 10  # told while stepping, not only at start and end
    # between the callbacks (the GIL released) the other thread ran; holding the GIL, it cannot
    # run at all from the first callback to the last (measured: 0 ticks; released: ~1000)
    assert counts[-1] - counts[0] > 50


def test_an_exception_in_the_progress_callback_stops_the_run():
    case = granwave.Case.from_text(CASE)

    class Enough(Exception):
        pass

    def progress(phase, done, total):
        if done > 100:
            raise Enough(phase)

    with pytest.raises(Enough):
        granwave.run(case, granwave.relax(case), progress=progress, progress_interval=0.0)


def test_a_lammps_data_file_exported_by_the_cli_runs_from_python_to_the_clis_signal(cli_case, tmp_path):
    toml, out = cli_case
    r = cli("export-lammps", str(out), "--out", str(tmp_path / "lmp"))
    assert r.returncode == 0, r.stderr
    data = tmp_path / "lmp" / "packing.data"
    imported = granwave.import_packing(toml, data, relax=False)
    with h5py.File(out / "packing.h5", "r") as f:
        assert f["position"][()].tobytes() == imported.positions.tobytes()
    results = granwave.run(toml, data)
    with h5py.File(out / "results.h5", "r") as f:
        assert f["stress"][()].tobytes() == results["stress"].tobytes()
    with pytest.raises(granwave.Error, match="packing.h5: is a granwave packing file"):
        granwave.import_packing(toml, out / "packing.h5")


def test_the_effective_medium_of_a_random_packing_follows_its_state_and_grows_as_the_sixth_root_of_p():
    case = granwave.Case.from_text(
        'name = "glass"\n[packing]\nkind = "random"\nnx = 4\nny = 4\nlayers = 6\nradius = 0.5e-3\ndensity = 2500.0\n'
        'radius_spread = 0.1\ntarget_pressure = 1e5\n[contact]\nmodel = "hertz"\nyoungs_modulus = 7e10\n'
        'poisson_ratio = 0.22\ntangential = "mindlin"\nfriction = 0.5\n[wave]\ntime_step = 1e-8\n')
    packing = granwave.relax(case)
    info = packing.info
    assert abs(info["pressure"] / 1e5 - 1) < 0.3  # the slabs: a sample of the compressed box
    low = granwave.effective_medium(case, info["pressure"], info["volume_fraction"], info["coordination_number"])
    high = granwave.effective_medium(case, 64 * info["pressure"], info["volume_fraction"], info["coordination_number"])
    # 64^(1/6) at a fixed network, but for the branch 2R - delta (delta / R ~ 1e-3 at 6 MPa)
    assert abs(high["p_speed"] / low["p_speed"] - 2) < 1e-2
    assert abs(high["s_speed"] / low["s_speed"] - 2) < 1e-2
    nu = 0.22
    assert abs(low["k_t"] / low["k_n"] - 2 * (1 - nu) / (2 - nu)) < 1e-12  # Mindlin
    assert low["s_speed"] < low["p_speed"]
    with pytest.raises(granwave.Error, match="coordination"):
        granwave.effective_medium(case, 1e5, 0.64, 0.0)
