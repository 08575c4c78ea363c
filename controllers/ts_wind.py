"""Chapter 2: Takagi-Sugeno pitch control of a wind turbine in full load.

* :class:`TSWindObserver`, TS-obs (2.56): x̂ = [dŵ, v̂],
      dŵ' = Σ h_j(v̂) [a_j dŵ + b_d,j (v̂ - v_0,j) + b_j (β_m - β_0,j) + L_j1 (dw_m - dŵ)]
      v̂'  = Σ h_j(v̂) [-(v̂ - v_0,j)/τ + L_j2 (dw_m - dŵ)]
  (the corrected wind model of README#g2 of chapter 2; ``literal=True`` is the printed (2.55):
  v̂' = Σ h_j [-v̂/τ + L_j2 (dw_m - dŵ)] and no pitch offset), integrated by RK4 over the control
  period with dw_m and β_m held;
* :func:`ts_v_law`, TS-v&obs (2.50): β_c = Σ h_j(v̂) (β_0,j - k_j dw_m) = β_FF + β_FB;
* :class:`TSIntegralControl`, TS-I (2.53): β_c = -Σ h_j(v̂_β) (k_j dw_m + k_I,j x_I), x_I' = dw_m,
  scheduled on the wind v̂_β = Φ⁻¹(β_m) inferred from the measured pitch, started bumpless;
* :class:`GainScheduledPI`, the NREL 5-MW baseline of Jonkman et al.: β_c = GK(β_m)(K_P e +
  K_I ∫e), e = N_g dw_m, GK = 1/(1 + β_m/θ_K).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .base import Controller, Observer

READS = ("dw_m", "beta_m")
COMMANDS = ("beta_c",)


class TSData(Protocol):
    """The TS model (2.49) the controllers read: operating points v_0,i, beta_0,i, slopes a_i,
    b_i, b_d,i, the memberships and the wind inferred from a pitch."""

    @property
    def v0(self) -> np.ndarray: ...
    @property
    def beta0(self) -> np.ndarray: ...
    @property
    def a(self) -> np.ndarray: ...
    @property
    def b(self) -> np.ndarray: ...
    @property
    def bd(self) -> np.ndarray: ...

    def weights(self, v: float) -> np.ndarray: ...
    def wind_from_pitch(self, beta: float) -> float: ...


@dataclass(frozen=True)
class TSGains:
    """The design of Table 2.1 (slow, nominal or fast): the scenario's synthesis."""

    design: str = field(
        default="nominal",
        metadata={"doc": "Table 2.1 design", "choices": ("slow", "nominal", "fast")},
    )


class TSWindObserver(Observer):
    name = "obs"
    reads, reads_u = READS, ()
    signal_units = {"dw_hat": "rad/s", "v_hat": "m/s"}

    def __init__(
        self,
        ts: TSData,
        L: list[np.ndarray],
        tau: float,
        Ts: float,
        v_hat0: float,
        literal: bool = False,
    ) -> None:
        self.ts, self.L = ts, np.array([np.asarray(l, float).ravel() for l in L])
        self.tau, self.Ts, self.v_hat0, self.literal = tau, Ts, v_hat0, literal

    def reset(self, t0: float, y0: np.ndarray) -> None:
        self.x = np.array([0.0, self.v_hat0])
        self._out: dict[str, float] = {}

    def estimates(self) -> dict[str, float]:
        return {"dw_hat": float(self.x[0]), "v_hat": float(self.x[1])}

    def rhs(self, x: np.ndarray, dw_m: float, beta_m: float) -> np.ndarray:
        """Σ h_j (A_j x̂ + B_j β_m + m_j) + L(v̂) (dw_m - dŵ); the literal (2.55) drops the pitch
        offset -b_j β_0,j and lets the wind model act on the absolute wind."""
        ts, h = self.ts, self.ts.weights(float(x[1]))
        beta0 = 0.0 if self.literal else ts.beta0
        v_rest = 0.0 if self.literal else h @ ts.v0
        innov = dw_m - x[0]
        d1 = h @ (ts.a * x[0] + ts.bd * (x[1] - ts.v0) + ts.b * (beta_m - beta0))
        d2 = -(x[1] - v_rest) / self.tau
        return np.array([d1 + (h @ self.L[:, 0]) * innov, d2 + (h @ self.L[:, 1]) * innov])

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        self._out = self.estimates()
        x, h, dw, beta = self.x, self.Ts, float(y[0]), float(y[1])
        k1 = self.rhs(x, dw, beta)
        k2 = self.rhs(x + 0.5 * h * k1, dw, beta)
        k3 = self.rhs(x + 0.5 * h * k2, dw, beta)
        k4 = self.rhs(x + h * k3, dw, beta)
        self.x = x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)

    def signals(self) -> dict[str, float]:
        return self._out


class TSvLaw:
    """β_c = β_FF + β_FB of (2.50) from v̂ and the measured speed deviation."""

    signal_units = {"beta_FF": "rad", "beta_FB": "rad"}

    def __init__(self, ts: TSData, k: np.ndarray) -> None:
        self.ts, self.k = ts, np.asarray(k, float).ravel()
        self._out: dict[str, float] = {"beta_FF": 0.0, "beta_FB": 0.0}

    def __call__(
        self, t: float, y: np.ndarray, r: np.ndarray, estimates: dict[str, float]
    ) -> np.ndarray:
        h = self.ts.weights(estimates["v_hat"])
        ff, fb = float(h @ self.ts.beta0), -float(h @ self.k) * float(y[0])
        self._out = {"beta_FF": ff, "beta_FB": fb}
        return np.array([ff + fb])

    def signals(self) -> dict[str, float]:
        return self._out


class TSIntegralControl(Controller):
    reads, commands = READS, COMMANDS
    signal_units = {"beta_P": "rad", "beta_int": "rad", "v_hat_beta": "m/s", "x_I": "rad*s"}

    def __init__(self, ts: TSData, K: list[np.ndarray], Ts: float) -> None:
        self.ts, self.Ts = ts, Ts
        rows = np.array([np.asarray(k, float).ravel() for k in K])
        self.k, self.kI = rows[:, 0], rows[:, 1]

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        """Bumpless: x_I(0) = -β(0) / Σ h_j(Φ⁻¹(β(0))) k_I,j."""
        h = self.ts.weights(self.ts.wind_from_pitch(float(y0[1])))
        self.x_I = -float(y0[1]) / float(h @ self.kI)
        self._out: dict[str, float] = {}

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        dw, beta = float(y[0]), float(y[1])
        v_b = self.ts.wind_from_pitch(beta)
        h = self.ts.weights(v_b)
        p, i = -float(h @ self.k) * dw, -float(h @ self.kI) * self.x_I
        self._out = {"beta_P": p, "beta_int": i, "v_hat_beta": v_b, "x_I": self.x_I}
        self.x_I += self.Ts * dw
        return np.array([p + i])

    def signals(self) -> dict[str, float]:
        return self._out


@dataclass(frozen=True)
class GSPIGains:
    """Jonkman et al. (2009), NREL 5-MW baseline pitch controller."""

    K_P: float = field(default=0.01882681, metadata={"doc": "proportional gain (s)"})
    K_I: float = field(default=0.008068634, metadata={"doc": "integral gain"})
    theta_K_deg: float = field(
        default=6.302336,
        metadata={"doc": "gain-scheduling pitch (deg)", "minimum": 0.0, "exclusive": True},
    )


class GainScheduledPI(Controller):
    reads, commands = READS, COMMANDS
    signal_units = {"GK": "1"}

    def __init__(self, N_g: float, Ts: float, gains: GSPIGains) -> None:
        self.N_g, self.Ts, self.g = N_g, Ts, gains

    def _GK(self, beta: float) -> float:
        return 1.0 / (1.0 + beta / np.radians(self.g.theta_K_deg))

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self.int_e = float(y0[1]) / (self._GK(float(y0[1])) * self.g.K_I)  # bumpless
        self._gk = self._GK(float(y0[1]))

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        e, beta = self.N_g * float(y[0]), float(y[1])
        self._gk = self._GK(beta)
        u = self._gk * (self.g.K_P * e + self.g.K_I * self.int_e)
        self.int_e += self.Ts * e
        return np.array([u])

    def signals(self) -> dict[str, float]:
        return {"GK": self._gk}
