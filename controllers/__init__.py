"""Observers and controllers, one module per method, plus baselines.

Adding a controller (``tests/test_layout.py`` checks the steps marked *):

1. * A module here that imports nothing from ``obs_mujoco.chapters`` (the book's model reaches
   it through its constructor: a nominal model, matrices, a synthesis).
2. A :class:`Controller` (``reads``, ``commands``, ``reset``, ``__call__``) or an
   :class:`Observer` combined with a law by :class:`ObserverBased`; ``signal_units`` names the
   unit of every signal it reports.
3. * Its gains as a frozen dataclass whose every field has a ``doc`` (and its bounds or choices):
   they become the controller's settings.
4. A :class:`~obs_mujoco.scenario.ControllerDef` in the scenarios it runs on, and a test of its
   law against the book's equation.
"""

from .base import Controller, Observer, ObserverBased

__all__ = ["Controller", "Observer", "ObserverBased"]
