"""Chapter 10 (reconstructed): LPV unknown input observer with fault reconstruction.

Per sample t_k (period dt), with measurement y_k = [a_y, r, v_x] and the steering command:

* output filter (R10.8), exact for y held over the step:
  z_{k+1} = e^{-a dt} z_k + (1 - e^{-a dt}) y_k;
* observer (R10.10) with vertex gains blended by the weights mu_i(rho_k) (R10.7):
  zeta' = F(rho) zeta + T Bbar delta + K(rho) z, integrated by RK4 over the step with z
  interpolated linearly between z_k and z_{k+1} and rho held at its sample;
* state estimate Xhat = zeta + H z; fault estimate (R10.15)
  fhat = Df^{-1} [y - C(rho) xhat - D delta - (z - zhat)], with delta the input that was held
  while y was measured; low-pass fl_k = fl_{k-1} + dt/(tau_e + dt) (fhat_k - fl_{k-1});
* detection: |fl_j| > h_j for t > t_start.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import Observer
from .detector import ThresholdDetector


class LPVUnknownInputObserver(Observer):
    """Reads the lateral acceleration, the yaw rate and the speed (the scheduling variable), and
    the steering input."""

    name = "uio"
    reads = ("a_y", "r", "v_x")
    reads_u = ("delta",)
    signal_units = {
        "vy_hat": "m/s",
        "r_hat": "rad/s",
        "fa_hat": "rad",
        "fs_hat": "rad/s",
        "fa_lp": "rad",
        "fs_lp": "rad/s",
    }

    def __init__(
        self,
        design: Any,
        model: Any,
        dt: float,
        zeta0: np.ndarray,
        tau_e: float,
        detector: ThresholdDetector,
    ) -> None:
        """``design``: a UIODesign; ``model``: the chapter's nominal matrices (C(v), D, Df,
        weights, Bbar, filter bandwidths) as a :class:`VehicleModel`."""
        self.design, self.model, self.dt = design, model, float(dt)
        self.zeta0 = np.asarray(zeta0, dtype=float)
        self.tau_e = tau_e
        self.detector = detector
        a = np.array([model.p.a1, model.p.a2])
        self._decay = np.exp(-a * self.dt)
        self._F = np.array(design.F)
        self._K = np.array(design.K)
        self._TB = (design.T @ model.Bbar)[:, 0]
        self._Dfinv = np.linalg.inv(model.Df)
        self._lp = self.dt / (tau_e + self.dt)

    def reset(self, t0: float, y0: np.ndarray) -> None:
        self.zeta = self.zeta0.copy()
        self.z = np.zeros(2)
        self.fl = np.zeros(2)
        self.u_prev = 0.0
        self._out: dict[str, float | np.ndarray] = {}

    def _rhs(
        self, zeta: np.ndarray, z: np.ndarray, F: np.ndarray, K: np.ndarray, delta: float
    ) -> np.ndarray:
        return F @ zeta + self._TB * delta + K @ z

    def estimates(self) -> dict[str, float]:
        """x̂ = ζ + H z of the coming sample (its z is already known)."""
        X = self.zeta + self.design.H @ self.z
        return {"vy_hat": X[0], "r_hat": X[1]}

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        m, d = self.model, self.design
        vx = float(y[2])
        mu = m.weights(vx)
        F = np.tensordot(mu, self._F, axes=1)
        K = np.tensordot(mu, self._K, axes=1)
        ym = y[:2]
        X = self.zeta + d.H @ self.z
        xhat, zhat = X[:2], X[2:]
        fhat = self._Dfinv @ (ym - m.C(vx) @ xhat - m.D * self.u_prev - (self.z - zhat))
        self.fl = self.fl + self._lp * (fhat - self.fl)
        alarm = self.detector(t, self.fl)
        self._out = {
            "vy_hat": X[0],
            "r_hat": X[1],
            "fa_hat": fhat[0],
            "fs_hat": fhat[1],
            "fa_lp": self.fl[0],
            "fs_lp": self.fl[1],
            "alarm_a": alarm[0],
            "alarm_s": alarm[1],
        }
        # advance over [t, t + dt]: the filter exactly, the observer by RK4
        z_next = self._decay * self.z + (1 - self._decay) * ym
        delta, h, z0 = float(u[0]), self.dt, self.z
        zm = 0.5 * (z0 + z_next)
        k1 = self._rhs(self.zeta, z0, F, K, delta)
        k2 = self._rhs(self.zeta + 0.5 * h * k1, zm, F, K, delta)
        k3 = self._rhs(self.zeta + 0.5 * h * k2, zm, F, K, delta)
        k4 = self._rhs(self.zeta + h * k3, z_next, F, K, delta)
        self.zeta = self.zeta + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
        self.z = z_next
        self.u_prev = delta

    def signals(self) -> dict[str, float | np.ndarray]:
        return self._out
