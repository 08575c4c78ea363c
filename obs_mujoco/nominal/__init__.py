"""Nominal models for controllers (Pinocchio, built from the same MJCF as the plant)."""

from .cross_check import CrossCheck, cross_check, dof_permutation
from .pinocchio_model import Mismatch, NominalModel

__all__ = ["CrossCheck", "Mismatch", "NominalModel", "cross_check", "dof_permutation"]
