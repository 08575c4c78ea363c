"""obs-mujoco: the observer-based controllers of *New Trends in Observer-Based Control, Vol. 2*
run against their book ODE models and against MuJoCo physics."""
from .errors import (ModelError, ObsMujocoError, ScenarioError, SimulationDiverged,
                     SynthesisInfeasible)
from .loop import simulate
from .run import Run
from .scenario import Scenario, get, registry

__all__ = ["ModelError", "ObsMujocoError", "Run", "Scenario", "ScenarioError",
           "SimulationDiverged", "SynthesisInfeasible", "get", "registry", "simulate"]
