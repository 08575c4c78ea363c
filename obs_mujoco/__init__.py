"""obs-mujoco: the observer-based controllers of *New Trends in Observer-Based Control, Vol. 2*
run against their book ODE models and against MuJoCo physics.

The public API (see the README's "In Python" section and ``examples/``):

* :class:`Scenario` - a registered scenario with its controller and settings (``Scenario.make``);
  :func:`registry`, :func:`get` - the registered scenarios;
* :func:`run_scenario` - build and simulate a scenario (optionally with your own controller);
  :func:`compare` - several controllers on one scenario in one call;
* :class:`Run` - the result: named arrays, units, metadata, ``metrics``, ``to_dataframe()``;
  :func:`save_run`, :func:`run_to_dir` - run folders with the rerun recording;
* :func:`simulate` with :class:`Rig`, :class:`Setup`, :class:`View` - the loop alone;
* :mod:`obs_mujoco.env` - dm_env environments (``obs_mujoco.env.make``);
* :func:`plot_run` - the figure of a run; the errors a caller can catch.
"""

from .compare import compare
from .errors import (
    ModelError,
    ObsMujocoError,
    OutputError,
    ScenarioError,
    SimulationDiverged,
    SynthesisInfeasible,
)
from .figures import plot_run
from .loop import simulate
from .outputs import run_to_dir, save_run
from .rig import Rig, Setup, View
from .run import Run
from .runner import run_scenario
from .scenario import Scenario, get, registry

__all__ = [
    "ModelError",
    "ObsMujocoError",
    "OutputError",
    "Rig",
    "Run",
    "Scenario",
    "ScenarioError",
    "Setup",
    "SimulationDiverged",
    "SynthesisInfeasible",
    "View",
    "compare",
    "get",
    "plot_run",
    "registry",
    "run_scenario",
    "run_to_dir",
    "save_run",
    "simulate",
]
