"""The registry of control laws as Python sees it: `LAWS`, `run` with any
registered law, `table1` of any runs and `replicate` of any lineup. The test
extension is built with the toy law `zero` (zero torque, tacit-reach's
feature `toy-law`: one Rust file and one registration line), which reaches
Python through the registry with no change to the module."""

import numpy as np
import pytest

import tacit_reach as tr


def config():
    return tr.Config.preset(
        "paper", {"sim.duration": 4, "sim.engine": "rigid", "metrics.table_times": [2, 4]}
    )


def test_the_registry_holds_the_paper_s_laws_then_the_toy():
    assert tr.LAWS == ["pd", "tacit", "fel", "zero"]


def test_a_toy_law_runs_and_is_replicated():
    z = tr.run(config(), controller="zero")
    assert z.controller == "zero"
    assert all(np.all(z.series[f"tau{i}"] == 0.0) for i in (1, 2, 3))
    rep = tr.replicate(config(), controllers=["pd", "tacit", "zero"])
    assert rep["controllers"] == ["pd", "tacit", "zero"]
    names = ("time_s", "pd_j", "tacit_j", "zero_j", "paper_pd_j", "paper_tacit_j")
    assert rep["table1"].dtype.names == names
    assert sorted(rep["claims_by_learner"]) == ["tacit", "zero"]
    assert rep["claims"] == rep["claims_by_learner"]["tacit"]
    assert [len(v["rows"]) for v in rep["verdict"]] == [9, 9]
    # C9 only when asked for (optimal=True: the least-energy bound's search).
    assert [v["optimality"] for v in rep["verdict"]] == [None, None]
    assert rep["zero"].controller == "zero"
    assert np.all(rep["zero"].cycles["energy_j"] == 0.0)
    t = tr.table1(rep["pd"], rep["zero"])
    assert t.dtype.names == ("time_s", "pd_j", "zero_j", "paper_pd_j", "paper_tacit_j")
    assert np.array_equal(t["zero_j"], rep["table1"]["zero_j"])


def test_bad_lineups_are_refused_by_name():
    for bad, needle in [(["pd"], "at least one learner"), (["pd", "pid"], '"pid"'),
                        (["pd", "pd"], "twice")]:
        with pytest.raises(ValueError, match=needle):
            tr.replicate(config(), controllers=bad)
    with pytest.raises(tr.ConfigError):
        tr.run(config(), controller="pid")


def test_c9_judges_each_learner_against_the_least_energy_bound():
    rep = tr.replicate(config(), controllers=["pd", "tacit", "fel"], optimal=True)
    rows = [v["optimality"] for v in rep["verdict"]]
    assert [r["id"] for r in rows] == ["C9", "C9"]
    for r in rows:
        assert r["verdict"] in ("replicated", "partly", "not replicated"), r
        assert "the least found at its error" in r["measure"], r
