"""A Scenario built by any path rejects unknown names and invalid values, listing the valid ones."""
import pickle

import pytest

from obs_mujoco import Scenario, ScenarioError


def test_the_constructor_validates_names_and_values():
    with pytest.raises(ScenarioError, match="unknown setting 'kR'.*did you mean kr"):
        Scenario("ch07.mujoco", "agsmc", (("kR", 1.0),))
    with pytest.raises(ScenarioError, match="setting 'duration' must be >= 0.0, got -1.0"):
        Scenario("ch07.mujoco", "agsmc", (("duration", -1.0),))
    with pytest.raises(ScenarioError, match="no controller 'pid'"):
        Scenario("ch07.mujoco", "pid")
    with pytest.raises(ScenarioError, match="unknown scenario 'ch07.robot'"):
        Scenario("ch07.robot")
    with pytest.raises(ScenarioError, match="pairs"):
        Scenario("ch07.mujoco", "agsmc", ("kr",))


def test_the_constructor_parses_and_the_settings_record_what_runs():
    sc = Scenario("ch07.mujoco", "agsmc", (("kr", "1"), ("preset", "P2")))
    assert sc.overrides == (("kr", 1.0), ("preset", "P2"))
    assert sc.settings()["kr"] == 1.0
    assert Scenario("ch07.mujoco").controller == "agsmc"


def test_make_and_with_settings_validate():
    sc = Scenario.make("ch07.book", settings={"preset": "P3"})
    with pytest.raises(ScenarioError, match="has no value 'P9'; valid: P1, P2, P3, P4"):
        sc.with_settings(preset="P9")
    with pytest.raises(ScenarioError, match="must be finite"):
        Scenario.make("ch07.book", settings={"h": float("nan")})


def test_unpickling_goes_through_validation():
    sc = Scenario.make("ch07.book", settings={"preset": "P3"})
    assert pickle.loads(pickle.dumps(sc)) == sc
    forged = object.__new__(Scenario)
    for name, value in (("name", "ch07.book"), ("controller", "agsmc"),
                        ("overrides", (("kappa", -3.0),))):
        object.__setattr__(forged, name, value)
    with pytest.raises(ScenarioError, match="setting 'kappa' must be >= 0.0, got -3.0"):
        pickle.loads(pickle.dumps(forged))
