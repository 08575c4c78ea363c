"""Plants behind one interface: MuJoCo (MJCF), ODE and discrete-time (book models)."""

from .base import Plant, PlantSpec, SignalGroup, check_period
from .discrete import DiscretePlant
from .mujoco_plant import ASSETS, ForceChannel, MujocoPlant, Perturbation, load_model, mjcf_path
from .ode import OdePlant

__all__ = [
    "ASSETS",
    "DiscretePlant",
    "ForceChannel",
    "MujocoPlant",
    "OdePlant",
    "Perturbation",
    "Plant",
    "PlantSpec",
    "SignalGroup",
    "check_period",
    "load_model",
    "mjcf_path",
]
