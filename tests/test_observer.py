"""The observer interface: which input sample an observer uses, composition with a law, and the
same object as a monitor."""
from math import exp

import numpy as np
import pytest

from controllers.base import Controller, Observer, ObserverBased
from obs_mujoco import simulate
from obs_mujoco.plants import OdePlant, PlantSpec, SignalGroup
from obs_mujoco.rig import Rig
from obs_mujoco.signals import Constant

TS = 0.01


def scalar_plant(a: float, x0: float) -> OdePlant:
    """x' = a x + u, y = x, RK4 at 1e-3 s."""
    spec = PlantSpec(u=SignalGroup.of(("u",), "1"), w=SignalGroup.of((), ""),
                     y=SignalGroup.of(("y",), "1"), state=SignalGroup.of(("x",), "1"))
    return OdePlant(spec, lambda t, x, u, w: a * x + u, lambda t, x, u: x.copy(),
                    np.array([x0]), 1e-3)


class ZohLuenberger(Observer):
    """x̂_{k+1} = e^{a Ts} x̂_k + (e^{a Ts} - 1)/a u_k + L (y_k - x̂_k): the exact zero-order-hold
    model of x' = a x + u with u_k held over [t_k, t_k + Ts)."""

    name, reads, reads_u = "luen", ("y",), ("u",)
    signal_units = {"x_hat": "1"}

    def __init__(self, a: float, L: float, x0: float) -> None:
        self.Ad, self.Bd = exp(a * TS), (exp(a * TS) - 1) / a
        self.L, self.x0 = L, x0

    def reset(self, t0, y0):
        self.x_hat = self.x0

    def estimates(self):
        return {"x_hat": self.x_hat}

    def update(self, t, y, u):
        self._out = {"x_hat": self.x_hat}
        self.x_hat = self.Ad * self.x_hat + self.Bd * float(u[0]) + self.L * (float(y[0]) - self.x_hat)

    def signals(self):
        return self._out


class Step(Controller):
    """u = 0 before 0.5 s, 1 after: an input step the observer must see at the right sample."""

    reads, commands = (), ("u",)

    def reset(self, t0, y0, r0): ...

    def __call__(self, t, y, r):
        return np.array([1.0 if t >= 0.5 else 0.0])


def rig(a: float, x0: float) -> Rig:
    return Rig(plant=scalar_plant(a, x0), Ts=TS, horizon=2.0, reference=Constant(("r",), (0.0,)))


def test_a_monitor_uses_the_input_held_after_its_sample():
    """With L = 0 the observer is the exact discrete model: it follows the plant through the
    input step only if it pairs y_k with u_k, the input held over [t_k, t_k+1)."""
    run = simulate(rig(-1.0, 0.3), Step(), monitors=[ZohLuenberger(-1.0, 0.0, 0.3)])
    err = np.abs(run["signals/luen.x_hat"] - run["state/x"])
    assert err.max() < 1e-10
    assert run["state/x"][-1] > 0.5          # the step did act


def test_pairing_with_the_previous_input_would_be_seen():
    """The same observer fed u_{k-1} (a one-sample delay) misses the step by about Bd."""
    class Late(ZohLuenberger):
        u_prev = 0.0

        def update(self, t, y, u):
            super().update(t, y, np.array([self.u_prev]))
            self.u_prev = float(u[0])

    run = simulate(rig(-1.0, 0.3), Step(), monitors=[Late(-1.0, 0.0, 0.3)])
    assert np.abs(run["signals/luen.x_hat"] - run["state/x"]).max() > 5e-3


def test_observer_based_control_stabilises_an_unstable_plant():
    """x' = x + u with u = -3 x̂; the observer starts 1 off and converges, then x decays like
    e^{-2t} (the closed loop x' = -2x): x(2 s) is about e^{-4} = 0.018."""
    obs = ZohLuenberger(1.0, 0.5, 0.0)
    ctrl = ObserverBased(obs, lambda t, y, r, est: np.array([-3.0 * est["x_hat"]]), (), ("u",))
    run = simulate(rig(1.0, 1.0), ctrl)
    e = run["signals/luen.x_hat"] - run["state/x"]
    assert abs(e[0]) == 1.0 and np.abs(e[run.t > 0.5]).max() < 1e-6
    assert 0.01 < run["state/x"][-1] < 0.025 and np.abs(run["state/x"]).max() < 1.2
    late = run.t >= 0.5
    rate = np.log(run["state/x"][late][-1] / run["state/x"][late][0]) / (2.0 - 0.5)
    assert abs(rate + 2.0) < 0.05   # -2.03: sampling at 100 Hz and the observer transient
    assert np.array_equal(run["u/u"], -3.0 * run["signals/luen.x_hat"])


def test_the_same_observer_class_inside_a_controller_and_as_a_monitor_agree():
    """One observer inside an observer-based controller, a second one of the same class beside
    the loop as a monitor: both see the same y_k and u_k, so their estimates are equal."""
    inside = ZohLuenberger(1.0, 0.5, 0.0)
    ctrl = ObserverBased(inside, lambda t, y, r, est: np.array([-3.0 * est["x_hat"]]), (), ("u",))
    beside = ZohLuenberger(1.0, 0.5, 0.0)
    beside.name = "beside"
    run = simulate(rig(1.0, 1.0), ctrl, monitors=[beside])
    assert np.array_equal(run["signals/luen.x_hat"], run["signals/beside.x_hat"])
    assert run.units["signals"]["beside.x_hat"] == "1"


def test_a_monitor_may_not_overwrite_a_controller_signal():
    import pytest
    from obs_mujoco.errors import ModelError
    ctrl = ObserverBased(ZohLuenberger(1.0, 0.5, 0.0),
                         lambda t, y, r, est: np.array([-3.0 * est["x_hat"]]), (), ("u",))
    with pytest.raises(ModelError, match="luen.x_hat"):
        simulate(rig(1.0, 1.0), ctrl, monitors=[ZohLuenberger(1.0, 0.5, 0.0)])


def test_an_observer_based_controller_hands_the_seed_to_its_observer():
    """A Kalman filter whose initial estimate is drawn from the run's seed, inside an
    observer-based controller: the same seed gives the same draw, another seed another."""
    from controllers.kalman import KalmanFilter
    Ad, Bd = exp(-TS), 1 - exp(-TS)

    def run_with(seed: int) -> float:
        kf = KalmanFilter("kf", np.array([[Ad]]), np.array([[Bd]]), np.zeros(1), np.eye(1),
                          np.array([[1e-6]]), np.array([[1e-4]]), np.zeros(1), np.eye(1),
                          ("y",), ("u",), init_std=0.5)
        ctrl = ObserverBased(kf, lambda t, y, r, est: np.zeros(1), (), ("u",))
        run = simulate(rig(-1.0, 0.3), ctrl, seed=seed)
        return float(run["signals/kf.x_hat"][0][0])

    assert run_with(1) == run_with(1) != run_with(2)


def test_the_luenberger_monitor_predicts_with_u_k_and_its_residual_uses_u_k_minus_1():
    """An input step at sample 3: the prediction to sample 4 moves by dt B u_3 at once, while
    the residual of sample 3 is still formed with the input held before it (u_2 = 0)."""
    from controllers.detector import ThresholdDetector
    from controllers.luenberger import LuenbergerObserver
    Z = np.zeros((2, 2))
    B, D = np.array([1.0, 2.0]), np.array([0.5, 0.0])
    obs = LuenbergerObserver(Z, B, Z, D, Z, 0.1, ThresholdDetector(np.ones(2), 0.0))
    obs.reset(0.0, np.zeros(2))
    u = [0.0, 0.0, 0.0, 1.0, 1.0]
    states, residuals = [], []
    for k, uk in enumerate(u):
        obs.update(0.1 * k, np.zeros(2), np.array([uk]))
        states.append(obs.x.copy())
        residuals.append(obs.signals()["res_ay"])
    assert np.array_equal(states[2], [0.0, 0.0])
    assert np.allclose(states[3], 0.1 * B, rtol=0, atol=1e-15)       # u_3 drives the prediction
    assert residuals[3] == 0.0 and residuals[4] == -0.5              # -D u_{k-1}


class Recorder(Observer):
    """An observer that records what it is given."""

    name, reads, reads_u = "rec", ("a", "c"), ("u2",)
    signal_units = {"x": "m"}

    def __init__(self) -> None:
        self.seen = []

    def reset(self, t0, y0):
        self.seen.append(("reset", t0, y0.copy()))

    def estimates(self):
        return {"x": 4.0}

    def update(self, t, y, u):
        self.seen.append(("update", t, y.copy(), u.copy()))

    def signals(self):
        return {"x": 5.0}


def test_observer_based_hands_each_part_its_own_names():
    """Law reads (b, a), observer reads (a, c) and input u2: the controller reads (b, a, c);
    the law gets y in its own order with r and the estimates, the observer y_k and u_k."""
    obs = Recorder()
    law_calls = []

    def law(t, y, r, est):
        law_calls.append((t, y.copy(), r, est))
        return [1, 2]                      # an integer list is a float input
    ctrl = ObserverBased(obs, law, ("b", "a"), ("u1", "u2"), law_units={"k": "1"},
                         law_signals=lambda: {"k": 3.0})
    assert ctrl.reads == ("b", "a", "c") and ctrl.commands == ("u1", "u2")
    assert ctrl.signal_units == {"rec.x": "m", "k": "1"}
    y = np.array([10.0, 20.0, 30.0])
    ctrl.reset(0.5, y, None)
    assert obs.seen[0][0:2] == ("reset", 0.5)
    np.testing.assert_array_equal(obs.seen[0][2], [20.0, 30.0])
    u = ctrl(0.7, y, "r")
    assert u.dtype == np.float64
    np.testing.assert_array_equal(u, [1.0, 2.0])
    (t, y_law, r, est), = law_calls
    assert (t, r, est) == (0.7, "r", {"x": 4.0})
    np.testing.assert_array_equal(y_law, [10.0, 20.0])
    kind, t, y_obs, u_obs = obs.seen[1]
    assert (kind, t) == ("update", 0.7)
    np.testing.assert_array_equal(y_obs, [20.0, 30.0])
    np.testing.assert_array_equal(u_obs, [2.0])
    assert ctrl.signals() == {"rec.x": 5.0, "k": 3.0}
    assert ObserverBased(Recorder(), law, ("b",), ("u2",)).signals() == {"rec.x": 5.0}


def test_an_observer_reading_no_input_and_no_measurement_composes():
    class Silent(Recorder):
        reads, reads_u = (), ()
    obs = Silent()
    ctrl = ObserverBased(obs, lambda t, y, r, est: [1.0], ("b",), ("u1",))
    ctrl.reset(0.0, np.array([3.0]), None)
    np.testing.assert_array_equal(ctrl(0.0, np.array([3.0]), None), [1.0])
    assert obs.seen[0][2].shape == (0,) and obs.seen[1][3].shape == (0,)


def test_observer_based_refuses_an_observer_of_an_input_the_law_does_not_command():
    with pytest.raises(ValueError, match=r"^observer 'rec' reads inputs \['u2'\] the law does "
                                         r"not command$"):
        ObserverBased(Recorder(), lambda *a: [0.0], ("b",), ("u1",))
