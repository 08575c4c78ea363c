"""Runs shared by the tests of one worker process: a scenario is simulated once, whichever test
(or claims ledger) asks first."""
from functools import lru_cache

from obs_mujoco import Run, Scenario, registry, run_scenario


@lru_cache(maxsize=None)
def shared_run(sc: Scenario) -> Run:
    """The run of ``sc`` (a diverged run is returned, not raised)."""
    return run_scenario(sc, raise_on_divergence=False)


def one_per_chapter() -> list[str]:
    """The first scenario (by name) of every chapter."""
    first: dict[str, str] = {}
    for name, d in sorted(registry().items()):
        first.setdefault(d.chapter, name)
    return sorted(first.values())
