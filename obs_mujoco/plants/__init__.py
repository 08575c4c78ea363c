"""Plants behind one interface: MuJoCo (MJCF) and ODE (book models)."""
from .base import Plant, PlantSpec, SignalGroup, check_period
from .mujoco_plant import ASSETS, ForceChannel, MujocoPlant, load_model, mjcf_path
from .ode import OdePlant

__all__ = ["ASSETS", "ForceChannel", "MujocoPlant", "OdePlant", "Plant", "PlantSpec",
           "SignalGroup", "check_period", "load_model", "mjcf_path"]
