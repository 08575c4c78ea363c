"""Controller and observer interfaces.

Every controller and observer declares, by name, the measurements it reads (``reads``) and,
for a controller, the plant inputs it commands (``commands``); observers also name the inputs
they read (``reads_u``). The loop resolves these names once against the plant's signal spec and
hands each object its own vector in its own declared order: a controller never indexes ``y`` by
a position it did not declare by name.

A controller sees only its measurements and the reference ``r`` (``r[k]`` is the k-th derivative
of the reference), never the plant's state. Its own states (observers, adaptive gains) are
integrated inside ``__call__`` at the control period; each controller documents its scheme.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

#: named values a controller or observer reports (read only: a subclass may narrow the values)
Signals = Mapping[str, float | np.ndarray]


def write_flat(values: Signals, row: np.ndarray) -> None:
    """Write ``values`` into ``row``, each flattened, one after another in the dict's order."""
    a = 0
    for v in values.values():
        if type(v) is float:
            row[a] = v
            a += 1
        else:
            v = np.ravel(v)
            row[a : a + v.size] = v
            a += v.size


class ReportsSignals:
    """What the loop records of a controller or an observer at every sample. :meth:`signals`
    names the values (and, at the first sample, gives the record its layout: names, shapes);
    :meth:`write_signals` then writes the same values, each flattened, in the same order, into
    the row of the record the loop hands it, so that recording a sample needs no dict. The
    default flattens :meth:`signals`; an object on a hot path writes its row directly."""

    #: SI units of the entries of :meth:`signals`
    signal_units: dict[str, str] = {}

    def __init_subclass__(cls, **kwargs: object) -> None:
        """A class that redefines :meth:`signals` keeps the flattening writer or redefines
        :meth:`write_signals` with it: an inherited direct writer would write another layout."""
        super().__init_subclass__(**kwargs)
        if (
            "signals" in cls.__dict__
            and "write_signals" not in cls.__dict__
            and cls.write_signals is not ReportsSignals.write_signals
        ):
            raise TypeError(
                f"{cls.__name__} redefines signals() but inherits the row writer "
                f"of a base class: define write_signals() too"
            )

    def signals(self) -> Signals:
        """The signals of the last sample."""
        return {}

    def write_signals(self, row: np.ndarray) -> None:
        """Write :meth:`signals`, flattened in its order, into ``row``."""
        write_flat(self.signals(), row)


class Controller(ReportsSignals, ABC):
    """``u = controller(t, y, r)`` at every sample; ``signals()`` reports what the book plots."""

    #: measurement names, in the order of the ``y`` the controller is given
    reads: tuple[str, ...] = ()
    #: plant input names, in the order of the ``u`` the controller returns
    commands: tuple[str, ...] = ()
    #: the record of the synthesis that produced the gains (certificate, learning history),
    #: saved in run.json
    synthesis: dict | None = None
    #: events the controller causes (label, time in the run's time unit), drawn beside the
    #: scenario's own (a switch-over of its law)
    events: tuple[tuple[str, float], ...] = ()

    @abstractmethod
    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        """Initialise internal states from the first measurement and reference."""

    @abstractmethod
    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The input to hold over the next control period."""


class Observer(ReportsSignals, ABC):
    """An estimator updated from the measurement ``y_k`` and the input ``u_k`` held over the
    coming period ``[t_k, t_k + Ts)``; it outputs named estimates only, never inputs.

    At sample k, :meth:`estimates` gives the estimates of the state at t_k from the data up to
    k - 1 (what a control law can use before u_k exists); :meth:`update` then takes y_k and u_k
    and advances to k + 1; :meth:`signals` afterwards reports the values of sample k (those
    estimates, and residuals or alarms that y_k gives). The same object serves inside an
    observer-based controller (:class:`ObserverBased`) and beside the loop as a monitor, its
    signals recorded as ``signals/<name>.<signal>``."""

    name: str = "observer"
    #: measurement names it reads, in the order of the ``y`` it is given
    reads: tuple[str, ...] = ()
    #: input names it reads, in the order of the ``u`` it is given
    reads_u: tuple[str, ...] = ()

    @abstractmethod
    def reset(self, t0: float, y0: np.ndarray) -> None:
        """Initialise from the first measurement."""

    @abstractmethod
    def estimates(self) -> Signals:
        """The estimates at the coming sample, before its :meth:`update`."""

    @abstractmethod
    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        """Take the sample ``y`` at ``t`` and the input ``u`` held after it; advance to the
        next sample."""

    @abstractmethod
    def signals(self) -> Signals:
        """The values of the sample last updated: its estimates, residuals, alarms."""


#: a control law on top of an observer: ``u = law(t, y, r, estimates)``
#: u = law(t, y, r, estimates), the estimates the observer's :meth:`Observer.estimates` (a law
#: reads them as its observer reports them, float or array)
Law = Callable[[float, np.ndarray, np.ndarray, Any], np.ndarray]


class ObserverBased(Controller):
    """An observer composed with a control law: at every sample the law reads the observer's
    :meth:`~Observer.estimates` of the current sample (from ``y_0..y_{k-1}`` and
    ``u_0..u_{k-1}``) and ``y_k``, then the observer takes ``y_k`` and the input just computed. The controller reads the union of the
    law's and the observer's measurements (``law_reads`` first)."""

    def __init__(
        self,
        observer: Observer,
        law: Law,
        law_reads: tuple[str, ...],
        commands: tuple[str, ...],
        law_units: dict[str, str] | None = None,
        law_signals: Callable[[], Signals] | None = None,
    ) -> None:
        if set(observer.reads_u) - set(commands):
            raise ValueError(
                f"observer '{observer.name}' reads inputs "
                f"{sorted(set(observer.reads_u) - set(commands))} the law does "
                f"not command"
            )
        self.observer, self.law = observer, law
        self.reads = law_reads + tuple(n for n in observer.reads if n not in law_reads)
        self.commands = tuple(commands)
        self._law_y = np.array([self.reads.index(n) for n in law_reads], dtype=int)
        self._obs_y = np.array([self.reads.index(n) for n in observer.reads], dtype=int)
        self._obs_u = np.array([self.commands.index(n) for n in observer.reads_u], dtype=int)
        self.signal_units = {
            f"{observer.name}.{k}": v for k, v in observer.signal_units.items()
        } | dict(law_units or {})
        self._law_signals = law_signals
        self._observer_width: int | None = None  # the observer's share of the signal row

    def reseed(self, seed: np.random.SeedSequence) -> None:
        """Hand the run's seed to an observer that draws random numbers (its initial estimate)."""
        if hasattr(self.observer, "reseed"):
            self.observer.reseed(seed)

    def drawn(self) -> dict:
        """What the observer drew (its initial estimate), if it draws."""
        return self.observer.drawn() if hasattr(self.observer, "drawn") else {}

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self.observer.reset(t0, y0[self._obs_y])

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        u = np.asarray(self.law(t, y[self._law_y], r, self.observer.estimates()), dtype=float)
        self.observer.update(t, y[self._obs_y], u[self._obs_u])
        return u

    def signals(self) -> Signals:
        out = {f"{self.observer.name}.{k}": v for k, v in self.observer.signals().items()}
        return {**out, **(self._law_signals() if self._law_signals is not None else {})}

    def write_signals(self, row: np.ndarray) -> None:
        """The observer's signals, then the law's, as in :meth:`signals`."""
        if self._observer_width is None:
            self._observer_width = sum(np.size(v) for v in self.observer.signals().values())
        a = self._observer_width
        self.observer.write_signals(row[:a])
        if self._law_signals is not None:
            write_flat(self._law_signals(), row[a:])


class JointErrorTracking(Controller):
    """Shared part of the joint-space baselines: it reads the joint positions ``q_names`` then
    the joint rates ``v_names`` and commands ``u_names``; e = q - qd, ė = q̇ - q̇d of the last
    sample are logged as signals."""

    signal_units = {"e": "rad", "e_dot": "rad/s"}

    def __init__(
        self, q_names: tuple[str, ...], v_names: tuple[str, ...], u_names: tuple[str, ...]
    ) -> None:
        if len(q_names) != len(v_names):
            raise ValueError(f"{len(q_names)} joint positions but {len(v_names)} rates")
        self.reads = tuple(q_names) + tuple(v_names)
        self.commands = tuple(u_names)
        self.n = len(q_names)
        self._e, self._ed = np.zeros(self.n), np.zeros(self.n)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self._e = np.zeros(self.n)
        self._ed = np.zeros(self.n)

    def errors(self, y: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) from the measurement; stores e and ė."""
        q, v = y[: self.n], y[self.n :]
        self._e = q - r[0]
        self._ed = v - r[1]
        return q, v

    def signals(self) -> Signals:
        return {"e": self._e, "e_dot": self._ed}

    def write_signals(self, row: np.ndarray) -> None:
        row[: self.n] = self._e
        row[self.n :] = self._ed
