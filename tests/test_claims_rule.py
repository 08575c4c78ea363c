"""The claims ledger's rules: the status of every combination of outcome and marks, the default
numeric criterion, duplicate figures, the report's table and counts."""
import itertools

import pytest

from obs_mujoco.claims import (CALIBRATED, NOT_REPRODUCED, RECONSTRUCTED, REPRODUCED, STATUSES,
                               TOLERANCE, Claim, ClaimResult, Outcome, duplicate_figures,
                               within, write_report)


def claim(**marks) -> Claim:
    return Claim("X1", "a claim", "1.0", (), lambda runs: Outcome("m", True), **marks)


@pytest.mark.parametrize("holds, calibrated, reconstructed",
                         list(itertools.product((True, False), repeat=3)))
def test_status_of_every_combination(holds, calibrated, reconstructed):
    status = claim(calibrated=calibrated, reconstructed=reconstructed).status(Outcome("m", holds))
    if not holds:
        assert status == NOT_REPRODUCED                  # a failed check is never softened
    elif calibrated:
        assert status == CALIBRATED                      # a tuned value is never "reproduced"
    elif reconstructed:
        assert status == RECONSTRUCTED
    else:
        assert status == REPRODUCED


def test_within_is_ten_percent_of_the_book_number_inclusive():
    assert TOLERANCE == 0.10
    assert within(1.1, 1.0) and within(0.9, 1.0) and not within(1.1001, 1.0)
    assert within(-0.95, -1.0) and not within(0.0, -1.0)
    assert within(1.5, 1.0, tol=0.5) and not within(1.5001, 1.0, tol=0.5)
    assert within(0.0, 0.0) and not within(1e-12, 0.0)


def test_duplicate_figures_and_the_report(tmp_path):
    a, b, c = (tmp_path / f"{k}.png" for k in "abc")
    a.write_bytes(b"one")
    b.write_bytes(b"one")
    c.write_bytes(b"two")
    rows = [ClaimResult(Claim(k, f"text {k}", "2", (), lambda r: Outcome("m", True),
                              where=f"Fig {k}", criterion=f"rule {k}"),
                        Outcome(f"measured {k} | x", k != "c"), s, p)
            for k, s, p in (("a", REPRODUCED, a), ("b", CALIBRATED, b), ("c", NOT_REPRODUCED, c))]
    assert duplicate_figures(rows) == [["a", "b"]]
    assert duplicate_figures(rows[2:]) == []
    none = ClaimResult(rows[0].claim, rows[0].outcome, REPRODUCED, None)
    gone = ClaimResult(rows[1].claim, rows[1].outcome, REPRODUCED, tmp_path / "missing.png")
    assert duplicate_figures([none, gone, none]) == []      # no figure, or none written
    text = write_report("chX", rows, tmp_path).read_text()
    assert "1 reproduced, 1 calibrated, 0 reconstructed, 1 not reproduced" in text
    assert "| **a**: text a | Fig a | 2 | rule a | measured a \\| x | reproduced | ![a](a.png) |" \
        in text
    assert [s for s in STATUSES] == [REPRODUCED, CALIBRATED, RECONSTRUCTED, NOT_REPRODUCED]


def test_evaluate_runs_each_scenario_once_in_the_report_folder(tmp_path, monkeypatch):
    import obs_mujoco.claims as claims
    from obs_mujoco import Scenario
    from obs_mujoco.errors import ScenarioError
    monkeypatch.setitem(claims._LEDGER, "zz", [])
    monkeypatch.setitem(claims._PREAMBLE, "zz", "What the ledger rests on.")
    a = Scenario.make("demo.pendulum.ode", settings={"duration": 0.05})
    b = Scenario.make("demo.pendulum.ode", settings={"duration": 0.1})
    seen = {}

    def check(runs):
        seen["folder"] = claims.output_dir()
        return Outcome(f"{len(runs['x'].t)} samples", len(runs["x"].t) == 6)

    def figure(runs, path):
        path.write_bytes(str(len(runs["x"].t)).encode())
        return path
    claims.declare("zz", Claim("Z1", "first", "6", (("x", a),), check, figure,
                               note="why Z1 is so"))
    claims.declare("zz", Claim("Z2", "second", "11", (("x", b), ("y", a)),
                               lambda runs: Outcome("m", False), figure))
    with pytest.raises(ScenarioError, match="claim 'Z1' declared twice in chapter zz"):
        claims.declare("zz", Claim("Z1", "again", None, (), check))
    calls, progress = [], []

    def run(sc):
        calls.append(sc)
        return claims._run(sc)
    results = claims.evaluate("zz", tmp_path, lambda d, i, n: progress.append((d, i, n)), run)
    assert calls == [a, b]                                     # each distinct scenario once
    assert progress == [("demo.pendulum.ode {'duration': 0.05}", 1, 2),
                        ("demo.pendulum.ode {'duration': 0.1}", 2, 2)]
    assert seen["folder"] == tmp_path and claims.output_dir() is None
    assert [(r.claim.id, r.status) for r in results] == [("Z1", REPRODUCED),
                                                           ("Z2", NOT_REPRODUCED)]
    assert (tmp_path / "Z1.png").read_bytes() == b"6" and results[1].figure == tmp_path / "Z2.png"
    text = write_report("zz", results, tmp_path / "r").read_text()
    assert text.startswith("# Chapter zz: claims ledger\n\nWhat the ledger rests on.\n")
    assert "|\n\n## Notes\n\n- **Z1**: why Z1 is so" in text and "**Z2**: None" not in text
    assert [c.id for c in claims.claims_of("zz")] == ["Z1", "Z2"]
    with pytest.raises(ScenarioError, match="no claims for chapter 'nope'"):
        claims.claims_of("nope")


def test_the_report_layout_and_a_diverged_run(tmp_path, monkeypatch):
    import obs_mujoco.claims as claims
    from obs_mujoco import Scenario
    from obs_mujoco.errors import ScenarioError
    monkeypatch.setattr(claims, "_LEDGER", dict(claims._LEDGER))
    monkeypatch.setattr(claims, "_PREAMBLE", dict(claims._PREAMBLE))
    claims.describe("zy", "Preamble.")
    tight = Scenario.make("demo.pendulum.ode", settings={"duration": 1.0, "state_bound": 1e-3})
    claims.declare("zy", Claim("Y1", "line one\nline two", None, (("x", tight),),
                               lambda runs: Outcome(f"diverged at {runs['x'].diverged_at}", True),
                               where="Fig 1", criterion="a | b"))
    out = tmp_path / "deep" / "er"
    results = claims.evaluate("zy", out)
    assert results[0].outcome.measured == "diverged at 0.01"  # the partial run, not an error
    assert results[0].figure is None
    text = write_report("zy", results, out).read_text()
    assert text == ("# Chapter zy: claims ledger\n\nPreamble.\n\n"
                    "1 reproduced, 0 calibrated, 0 reconstructed, 0 not reproduced\n\n"
                    "| claim | where | book value (as printed) | criterion | measured | status | "
                    "figure |\n|---|---|---|---|---|---|---|\n"
                    "| **Y1**: line one line two | Fig 1 | the book prints none | a \\| b | diverged at 0.01 | "
                    "reproduced | - |\n")
    assert (out / "report.md").is_file()
    with pytest.raises(ScenarioError) as exc:
        claims.claims_of("nope")
    assert "all" in exc.value.valid and "zy" in exc.value.valid


def test_the_runs_of_worker_processes_are_bitwise_the_runs_of_this_one(tmp_path, monkeypatch):
    """evaluate(workers=2) runs the scenarios on two spawned processes: the claims see the
    same arrays, bit for bit, as with workers=1, and the progress counts every finished run."""
    import numpy as np

    import obs_mujoco.claims as claims
    from obs_mujoco import Scenario
    monkeypatch.setitem(claims._LEDGER, "zw", [])
    scenarios = [Scenario.make("demo.pendulum.ode", settings={"duration": d, "seed": s})
                 for d, s in ((0.2, 0), (0.3, 1), (0.25, 2))]
    seen = []
    claims.declare("zw", Claim("W1", "all", None, tuple((str(i), sc) for i, sc in
                                                        enumerate(scenarios)),
                               lambda runs: seen.append(runs) or Outcome("m", True)))
    progress = []
    claims.evaluate("zw", tmp_path / "2", lambda d, i, n: progress.append((i, n)), workers=2)
    claims.evaluate("zw", tmp_path / "1", workers=1)
    assert progress == [(1, 3), (2, 3), (3, 3)]
    pooled, here = seen
    for key in here:
        assert len(here[key].t) > 1
        for group, arrays in here[key].arrays.items():
            for name, a in arrays.items():
                assert np.array_equal(pooled[key].arrays[group][name], a), (key, group, name)


def test_a_study_inside_a_check_gets_the_workers_the_evaluation_was_given(tmp_path, monkeypatch):
    """ch09's Monte Carlo runs on ``reproduce --workers`` processes, never a cluster of its own
    size: the check sees the evaluation's workers and hands them to the campaigns."""
    import obs_mujoco.chapters.ch09_mars_rendezvous_fdi.claims as ch09
    import obs_mujoco.chapters.ch09_mars_rendezvous_fdi.monte_carlo as mc
    import obs_mujoco.claims as claims
    asked = []
    monkeypatch.setattr(mc, "run_monte_carlo", lambda folder, workers: asked.append(workers))
    monkeypatch.setattr(ch09, "_monte_carlo", ch09._monte_carlo.__wrapped__)
    monkeypatch.setitem(claims._LEDGER, "zv", [])
    claims.declare("zv", Claim("V1", "a study", None, (),
                               lambda runs: ch09.monte_carlo() or Outcome("m", True)))
    for workers in (1, 3):
        claims.evaluate("zv", tmp_path / str(workers), workers=workers)
    assert asked == [1, 3] and claims.evaluation_workers() == 1


def test_every_error_pickles_whole_across_processes():
    """An error a worker raises arrives with its type, message and attributes, whatever its
    constructor takes (positional or keyword)."""
    import pickle

    import numpy as np

    from obs_mujoco.errors import (ModelError, ScenarioError, SimulationDiverged,
                                   SynthesisInfeasible)
    errors = [ModelError("model.xml: joint 'q9' not found"),
              ScenarioError("unknown setting 'kp2'", ["kp", "kd"]),
              SynthesisInfeasible("Theorem 1", "infeasible", solver="SCS"),
              SimulationDiverged(1.5, np.array([1e7, 2.0]), ["x", "v"], "|state| exceeds",
                                 run={"partial": True})]
    for exc in errors:
        back = pickle.loads(pickle.dumps(exc))
        assert type(back) is type(exc) and str(back) == str(exc)
        assert set(vars(back)) == set(vars(exc))
    assert back.run == {"partial": True} and np.array_equal(back.state, [1e7, 2.0])
    assert pickle.loads(pickle.dumps(errors[1])).valid == ["kp", "kd"]
    assert pickle.loads(pickle.dumps(errors[2])).solver == "SCS"
