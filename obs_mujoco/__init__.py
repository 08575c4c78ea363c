"""obs-mujoco: the observer-based controllers of *New Trends in Observer-Based Control, Vol. 2*
run against their book ODE models and against MuJoCo physics."""
from .errors import (ModelError, ObsMujocoError, ScenarioError, SimulationDiverged,
                     SynthesisInfeasible)
from .loop import simulate
from .rig import Rig, Setup, View
from .run import Run
from .runner import run_scenario
from .scenario import Scenario, get, registry

__all__ = ["ModelError", "ObsMujocoError", "Rig", "Run", "Scenario", "ScenarioError", "Setup",
           "SimulationDiverged", "SynthesisInfeasible", "View", "get", "registry", "run_scenario",
           "simulate"]
