"""The Python module against the command line: the same results, the same keys, the same messages.

Run by ctest (python.pytest) with PYTHONPATH pointing at the built module, SCREWFLOW_CLI at the
screwflow executable and SCREWFLOW_SOURCE_DIR at the source tree.
"""
import json
import os
import shutil
import subprocess
import tempfile
import threading

import numpy as np
import pytest

import screwflow

SOURCE = os.environ.get("SCREWFLOW_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("SCREWFLOW_CLI", "screwflow")
ISOTROPIC = os.path.join(SOURCE, "cases", "friction_isotropic.toml")
PAPER = os.path.join(SOURCE, "cases", "paper_pd2.toml")
CONVEYOR = os.path.join(SOURCE, "cases", "conveyor_backpressure.toml")
DEM_CASE = os.path.join(SOURCE, "tests", "dem", "data", "small.toml")


@pytest.fixture
def scratch():
    """A fresh temporary directory, removed afterwards (passed or failed)."""
    d = tempfile.mkdtemp(prefix="screwflow-pytest-")
    try:
        yield d
    finally:
        shutil.rmtree(d, ignore_errors=True)


def cli(*args, check=True):
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"screwflow {' '.join(args)}: exit {r.returncode}: {r.stderr}")
    return r


def without_seconds(d):
    d = json.loads(json.dumps(d))
    d.get("solver", {}).pop("seconds", None)
    return d


def test_version_is_the_cli_version():
    out = cli("--version").stdout.split()
    assert out[0] == "screwflow"
    assert out[1] == screwflow.__version__
    assert isinstance(screwflow.schema_version, int)


@pytest.mark.parametrize("path", [ISOTROPIC, PAPER])
def test_solve_gives_the_cli_solve_json(path):
    expected = json.loads(cli("solve", path, "--json").stdout)
    got = screwflow.solve(screwflow.load_case(path))
    assert set(got) == set(expected)
    assert without_seconds(got) == without_seconds(expected)
    assert got["schema_version"] == screwflow.schema_version
    assert got["screwflow_version"] == screwflow.__version__


def test_overrides_act_as_set():
    expected = json.loads(
        cli("solve", ISOTROPIC, "--json", "--set", "friction.shaft=0.2", "--set",
            "model.closure=\"least-squares\"").stdout)
    case = screwflow.load_case(ISOTROPIC, overrides={"friction.shaft": 0.2,
                                                     "model.closure": "least-squares"})
    assert case.closure == expected["requested_closure"]
    assert without_seconds(screwflow.solve(case)) == without_seconds(expected)
    # numpy scalars are numbers like any other
    case2 = screwflow.load_case(ISOTROPIC, overrides={"friction.shaft": np.float64(0.2),
                                                      "model.closure": "least-squares"})
    assert without_seconds(screwflow.solve(case2)) == without_seconds(expected)


def cli_bad_input_message(*args):
    r = cli(*args, check=False)
    assert r.returncode == 2
    prefix = "screwflow: bad input: "
    line = r.stderr.strip()
    assert line.startswith(prefix)
    return line[len(prefix):]


def test_bad_input_raises_input_error_with_the_cli_message():
    message = cli_bad_input_message("solve", ISOTROPIC, "--set", "friction.shaft=-1")
    with pytest.raises(screwflow.InputError) as e:
        screwflow.load_case(ISOTROPIC, overrides={"friction.shaft": -1})
    assert str(e.value) == message
    assert "friction.shaft" in message and "-1" in message

    missing = os.path.join(SOURCE, "cases", "no_such_case.toml")
    message = cli_bad_input_message("solve", missing)
    with pytest.raises(screwflow.InputError) as e:
        screwflow.load_case(missing)
    assert str(e.value) == message
    assert issubclass(screwflow.InputError, ValueError)

    with pytest.raises(screwflow.InputError):
        screwflow.load_case(ISOTROPIC, overrides={"friction.shaft": [1, 2]})
    with pytest.raises(screwflow.InputError):
        screwflow.sweep(screwflow.load_case(ISOTROPIC), {"geometry.no_such_key": np.ones(2)})
    with pytest.raises(screwflow.InputError):
        screwflow.sweep(screwflow.load_case(ISOTROPIC),
                        {"geometry.pitch_ratio": np.ones(2), "friction.flight": np.ones(3)})
    # more points than a sweep holds (the command line's limit): refused before any is built
    with pytest.raises(screwflow.InputError, match="at most 100000 points"):
        screwflow.sweep(screwflow.load_case(ISOTROPIC), {"geometry.pitch_ratio": np.ones(100001)})


def test_sweep_numpy_round_trip_and_points_equal_single_solves():
    case = screwflow.load_case(ISOTROPIC)
    x = np.array([0.5, 1.0, 1.0 / 3.0, 2.5, 4.0])  # 1/3: not a short decimal
    mu = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    out = screwflow.sweep(case, {"geometry.pitch_ratio": x, "friction.flight": mu})
    # the swept values come back bit for bit, as float64 arrays of the same length
    assert out["sweep.geometry.pitch_ratio"].dtype == np.float64
    assert np.array_equal(out["sweep.geometry.pitch_ratio"], x)
    assert np.array_equal(out["sweep.friction.flight"], mu)
    assert np.array_equal(out["case.geometry.pitch_ratio"], x)
    for name, column in out.items():
        assert len(column) == len(x), name
    # every point is the case solved with those values (another path: overrides through TOML;
    # pitch_ratio replaces the case's pitch, so the pitch itself is given)
    for i in range(len(x)):
        d_b = out["case.geometry.barrel_diameter_m"][i]
        single = screwflow.solve(screwflow.load_case(
            ISOTROPIC, overrides={"geometry.pitch": float(x[i] * d_b), "friction.flight": float(mu[i])}))
        assert out["status"][i] == single["status"]
        assert out["scaled_axial_velocity"][i] == pytest.approx(single["scaled_axial_velocity"], rel=1e-12)
        assert out["phi_b_deg"][i] == pytest.approx(single["phi_b_deg"], rel=1e-12)
        assert out["K"][i] == pytest.approx(single["K"], rel=1e-12)
    # columns the isotropic closure does not give are NaN (an empty CSV cell)
    assert np.all(np.isnan(out["phi_b_min_deg"]))
    # a scalar broadcasts against the arrays
    b = screwflow.sweep(case, {"geometry.pitch_ratio": x, "friction.flight": 0.3})
    assert np.array_equal(b["sweep.friction.flight"], np.full(len(x), 0.3))


def test_sweep_equals_the_cli_sweep_json(scratch):
    out = os.path.join(scratch, "sweep.jsonl")
    cli("sweep", ISOTROPIC, "--param", "geometry.pitch_ratio", "--from", "0.5", "--to", "2",
        "--points", "4", "--json", "--csv", out)
    with open(out, encoding="utf-8") as f:
        rows = [json.loads(line) for line in f]
    got = screwflow.sweep(screwflow.load_case(ISOTROPIC),
                          {"geometry.pitch_ratio": np.array([0.5, 1.0, 1.5, 2.0])})
    assert len(rows) == 4
    for name, column in got.items():
        for i, row in enumerate(rows):
            v = row[name]
            if v is None:
                assert column[i] == "" if column.dtype.kind == "U" else np.isnan(column[i]), name
            elif isinstance(v, str):
                assert column[i] == v, name
            else:
                assert column[i] == v, name


def test_sweep_threads_give_the_same_result_and_release_the_gil():
    case = screwflow.load_case(ISOTROPIC, overrides={"model.closure": "least-squares"})
    x = np.linspace(0.5, 4.0, 24)
    one = screwflow.sweep(case, {"geometry.pitch_ratio": x}, threads=1)
    two = screwflow.sweep(case, {"geometry.pitch_ratio": x}, threads=2)
    for name in one:
        if one[name].dtype.kind == "f":
            assert np.array_equal(one[name], two[name], equal_nan=True), name
        else:
            assert np.array_equal(one[name], two[name]), name
    # two Python threads solving at once: both finish with the single-thread answer
    results = [None, None]

    def work(k):
        results[k] = screwflow.sweep(case, {"geometry.pitch_ratio": x}, threads=1)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert np.array_equal(r["phi_b_deg"], one["phi_b_deg"])


def test_batch_equals_the_cli_batch(scratch):
    rows = [{"friction.shaft": 0.1}, {"friction.shaft": -1}, {}, {"model.closure": "bounds"},
            {"geometry.pitch_ratio": 1.5, "geometry.pitch": 0.05}]
    table = os.path.join(scratch, "table.jsonl")
    with open(table, "w", encoding="utf-8") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    r = cli("batch", ISOTROPIC, "--table", table, check=False)
    assert r.returncode == 1  # two rows are bad input
    expected = [json.loads(line) for line in r.stdout.splitlines()]
    got = screwflow.batch(screwflow.load_case(ISOTROPIC), rows)
    assert got == expected
    assert [g["status"] for g in got][:3] == ["converged", "bad input", "converged"]
    assert got[1]["message"] == cli_bad_input_message("solve", ISOTROPIC, "--set", "friction.shaft=-1")
    assert [g["index"] for g in got] == list(range(len(rows)))


def test_batch_convey_equals_the_cli_convey(scratch):
    rows = [{}, {"conveyor.outlet_pressure": 3000}]
    got = screwflow.batch(screwflow.load_case(CONVEYOR), rows, command="convey")
    for row, g in zip(rows, got):
        args = ["convey", CONVEYOR, "--json"]
        for k, v in row.items():
            args += ["--set", f"{k}={v}"]
        expected = without_seconds(json.loads(cli(*args).stdout))
        g = dict(g)
        assert g.pop("index") is not None
        assert g.pop("overrides") == row
        assert g == expected
    table = os.path.join(scratch, "t.jsonl")
    with open(table, "w", encoding="utf-8") as f:
        f.write("".join(json.dumps(r) + "\n" for r in rows))
    lines = cli("batch", CONVEYOR, "--table", table, "--command", "convey").stdout.splitlines()
    assert [json.loads(line) for line in lines] == got


def test_read_dem_gives_the_files_as_arrays(scratch):
    out = os.path.join(scratch, "dem")
    cli("dem", DEM_CASE, "--out", out, "--quiet")
    d = screwflow.read_dem(out)
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        assert d["summary"] == json.load(f)
    assert d["summary"]["schema_version"] == screwflow.schema_version
    prof = np.genfromtxt(os.path.join(out, "profiles.csv"), delimiter=",", names=True)
    for name in prof.dtype.names:
        assert d["profiles"][name].dtype == np.float64
        assert np.array_equal(d["profiles"][name], prof[name]), name
    walls = np.genfromtxt(os.path.join(out, "walls.csv"), delimiter=",", names=True, dtype=None,
                          encoding="utf-8")
    assert list(d["walls"]["surface"]) == list(walls["surface"])
    for name in ["coordinate_m", "pressure_pa", "pressure_stderr_pa", "shear_pa", "samples"]:
        assert np.array_equal(d["walls"][name], walls[name]), name
    assert set(d["walls"]["surface"]) == {"barrel", "shaft", "leading", "trailing"}
    with pytest.raises(Exception):
        screwflow.read_dem(os.path.join(scratch, "no_such_run"))
