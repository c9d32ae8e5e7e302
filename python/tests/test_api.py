"""The module's API: configurations and their errors, runs as numpy arrays
equal to `reach run`'s CSV, Table I, the replication's claims, the torque
decomposition."""

import math

import numpy as np
import pytest

import tacit_reach as tr


def test_presets_and_overrides_round_trip(tmp_path):
    for name in tr.PRESETS:
        c = tr.Config.preset(name)
        assert tr.Config.from_toml(c.to_toml()) == c
        path = tmp_path / f"{name}.toml"
        path.write_text(c.to_toml())
        assert tr.Config.from_file(path) == c
    c = tr.Config.preset("paper", {"controller.k": 150, "controller.a": 0.25, "sim.engine": "rigid"})
    assert c.get("controller.k") == 150.0
    assert c.get("controller.a") == [0.25, 0.25, 0.25]
    assert c.engine == "rigid"
    # A dict, a list of --set strings and with_overrides say the same.
    same = tr.Config.preset("paper", ["controller.k=150", "controller.a=0.25", "sim.engine=rigid"])
    assert same == c
    assert tr.Config.preset("paper").with_overrides({"controller.k": 150.0}) == tr.Config.preset(
        "paper", ["controller.k=150"]
    )
    assert c.to_dict()["controller"]["k"] == 150.0
    assert c != tr.Config.preset("paper")
    assert math.isclose(c.gains()["neutral"][1], math.pi / 2)


@pytest.mark.parametrize(
    "overrides, key, words",
    [
        ({"controller.kk": 1}, "controller.kk", 'unknown key "kk" (did you mean "k"?)'),
        ({"controller.k": -1}, "controller.k", "must be finite"),
        ({"controller.k": "stiff"}, "controller.k", "takes a float"),
        ({"sim.duration": 0}, "sim.duration", "sim.duration"),
        ({"controller.a[7]": 1.0}, "controller.a[7]", "controller.a"),
        ({"sim.engine": "bullet"}, "sim.engine", "bullet"),
        (["controller.k"], "controller.k", "expected KEY=VALUE"),
    ],
)
def test_errors_name_the_key_as_reach_set_does(overrides, key, words):
    with pytest.raises(tr.ConfigError) as e:
        tr.Config.preset("paper", overrides)
    assert e.value.key == key
    assert words in str(e.value)
    assert isinstance(e.value, ValueError)


def test_errors_match_the_cli_s_messages(reach, tmp_path):
    import subprocess, os

    for text in ["controller.kk=1", "controller.k=stiff", "controller.k=-1"]:
        out = subprocess.run(
            [os.environ["REACH_BIN"], "config", "--set", text], capture_output=True, text=True
        )
        assert out.returncode != 0
        with pytest.raises(tr.ConfigError) as e:
            tr.Config.preset("paper", [text])
        assert str(e.value) in out.stderr, (str(e.value), out.stderr)


def test_unknown_preset_and_bad_file(tmp_path):
    with pytest.raises(tr.ConfigError, match="unknown preset"):
        tr.Config.preset("papier")
    bad = tmp_path / "bad.toml"
    bad.write_text("[controller]\nk = \n")
    with pytest.raises(tr.ConfigError, match="malformed TOML"):
        tr.Config.from_file(bad)
    with pytest.raises(tr.ConfigError, match="cannot read"):
        tr.Config.from_file(tmp_path / "missing.toml")


@pytest.mark.parametrize("engine", ["ode", "rigid"])
@pytest.mark.parametrize("controller", ["pd", "tacit"])
def test_series_equal_the_cli_s_csv_bit_for_bit(reach, tmp_path, engine, controller):
    csv = tmp_path / "run.csv"
    reach("run", "--set", "sim.duration=4", "--controller", controller, "--engine", engine, "--out", str(csv))
    config = tr.Config.preset("paper", {"sim.duration": 4})
    run = tr.run(config, controller=controller, engine=engine)
    assert (run.controller, run.engine) == (controller, engine)
    header = csv.read_text().splitlines()[0].split(",")
    assert list(run.series) == header
    rows = np.array([[float(x) for x in line.split(",")] for line in csv.read_text().splitlines()[1:]])
    assert len(run) == rows.shape[0] == 4000
    for i, name in enumerate(header):
        col = run.series[name]
        assert col.dtype == np.float64
        assert np.array_equal(col, rows[:, i]), name
    # read_series reads the CLI's file into the same arrays.
    read = tr.read_series(csv)
    for name in header:
        assert np.array_equal(read[name], run.series[name])
    assert run.cycles["t_end"].tolist() == [2.0, 4.0]
    assert np.all(run.cycles["energy_j"] > 0)


def test_table1_and_replication_as_the_cli(reach, tmp_path):
    config = tr.Config.preset("paper", {"sim.duration": 6, "metrics.table_times": [2, 4, 6]})
    out = tmp_path / "rep"
    out.mkdir()
    reach("replicate", "--set", "sim.duration=6", "--set", "metrics.table_times=[2,4,6]",
          "--engine", "rigid", "--no-assess", "--out", str(out))
    rep = tr.replicate(config, engine="rigid")
    table = rep["table1"]
    assert table.dtype.names == ("time_s", "pd_j", "tacit_j", "paper_pd_j", "paper_tacit_j")
    assert table["time_s"].tolist() == [2.0, 4.0, 6.0]
    # table1.csv rounds to 4 decimals.
    lines = (out / "table1_rigid.csv").read_text().splitlines()[1:]
    for row, line in zip(table, lines):
        cells = line.split(",")
        assert f"{row['pd_j']:.4f}" == cells[1] and f"{row['tacit_j']:.4f}" == cells[2]
    import json

    claims = json.loads((out / "claims.json").read_text())
    assert [c["id"] for c in rep["claims"]] == [f"C{i}" for i in range(1, 8)]
    cli = claims if isinstance(claims, list) else claims["claims"]
    assert [c["verdict"] for c in rep["claims"]] == [c["verdict"] for c in cli]
    assert rep["assessment"] is None
    again = tr.table1(rep["pd"], rep["tacit"])
    assert np.array_equal(again["tacit_j"], table["tacit_j"])
    assert rep["controllers"] == ["pd", "tacit"]
    # A column per run, in the order given; one run per controller.
    swapped = tr.table1(rep["tacit"], rep["pd"])
    assert swapped.dtype.names == ("time_s", "tacit_j", "pd_j", "paper_pd_j", "paper_tacit_j")
    with pytest.raises(ValueError):
        tr.table1(rep["tacit"], rep["tacit"])


def test_table1_refuses_runs_it_cannot_measure():
    # Issue 37, class E: table1 of a 4-s run and a 6-s run returned NaN
    # cells without an error; runs that lack the table's windows (the
    # default times reach 60 s) did too.
    def run(controller, duration, times=(2, 4)):
        config = tr.Config.preset(
            "paper", {"sim.duration": duration, "metrics.table_times": list(times)}
        )
        return tr.run(config, controller=controller, engine="rigid")

    with pytest.raises(ValueError, match=r"sim\.duration \(4\.0 and 6\.0\)"):
        tr.table1(run("pd", 4), run("tacit", 6))
    with pytest.raises(ValueError, match=r"no complete cycle ending at 6 s"):
        tr.table1(run("pd", 4, (2, 6)), run("tacit", 4, (2, 6)))
    short = tr.Config.preset("paper", {"sim.duration": 4})
    with pytest.raises(ValueError, match=r"10, 20, 30, 40, 50, 60 s"):
        tr.table1(tr.run(short, controller="pd", engine="rigid"))
    table = tr.table1(run("pd", 4), run("tacit", 4))
    assert not np.isnan(table["pd_j"]).any() and not np.isnan(table["tacit_j"]).any()


def test_decomposition_closes():
    config = tr.Config.preset("paper", {"sim.duration": 2})
    run = tr.run(config, controller="tacit", engine="rigid")
    d = tr.decompose(run)
    assert d["net"].shape == (3, len(run) - 1)
    assert np.allclose(d["net"], d["mus"] + d["grav"] + d["int"], atol=1e-9)
    assert np.array_equal(d["mus"][0], run.series["tau1"][:-1])
    from_dict = tr.decompose(run.series, config)
    assert np.array_equal(from_dict["int"], d["int"])
    with pytest.raises(TypeError):
        tr.decompose(run.series)


def test_divergence_is_a_simulation_error():
    # The literal recursion of the integral with a large C: positive feedback.
    config = tr.Config.preset(
        "paper", {"sim.duration": 10, "controller.integral": "output", "controller.c": 100}
    )
    with pytest.raises(tr.SimulationError, match="diverged at step"):
        tr.run(config, engine="rigid")
    sim = tr.Simulation(tr.Config.preset("paper", {"sim.duration": 1}), engine="ode")
    sim.reset()
    with pytest.raises(tr.SimulationError, match="omega1"):
        sim.step([1e7, 0.0, 0.0])
    with pytest.raises(RuntimeError, match="call reset"):
        sim.step([0.0, 0.0, 0.0])
    sim.reset()
    assert sim.step_index == 0


def test_simulations_release_the_gil():
    import sys
    import threading
    import time

    config = tr.Config.preset("paper", {"sim.duration": 40})

    def turns_per_second(start_work, finished):
        """This thread's loop rate from start_work() until finished."""
        turns, start = 0, time.perf_counter()
        start_work()
        while not finished.is_set():
            turns += 1
        return turns / (time.perf_counter() - start)

    # The GIL changes hands every 10 us: held for the whole run, it would
    # stop this loop for the run's length (measured: a C call holding it
    # for 0.3 s left the loop under 0.0001 of its rate alone); released, the loop
    # keeps most of its rate. A rate, not a count, so that a faster build
    # of the run cannot fail the test.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-5)
    try:
        timer = threading.Event()
        alone = turns_per_second(
            lambda: threading.Timer(0.2, timer.set).start(), timer
        )
        done = threading.Event()
        thread = threading.Thread(target=lambda: (tr.run(config, engine="rigid"), done.set()))
        beside = turns_per_second(thread.start, done)
        thread.join()
    finally:
        sys.setswitchinterval(interval)
    assert beside > 0.1 * alone, (beside, alone)
