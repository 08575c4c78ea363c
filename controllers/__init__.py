"""Observers and controllers, one module per method, plus baselines."""
from .base import Controller, Observer, ObserverBased

__all__ = ["Controller", "Observer", "ObserverBased"]
