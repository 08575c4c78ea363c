"""Observers and controllers, one module per method, plus baselines."""
from .base import Controller, Monitor

__all__ = ["Controller", "Monitor"]
