"""Chapter 4: a continuous anaerobic digester, the two-step (acidogenesis, methanogenesis) mass
balance model with two feeds. The book's model section is lost: the equations are the AM2 model
and the parameters this project's reconstruction (README.md#g1-g3); time in days.

    S1' = u1 S1in - D S1 - k1 mu1 X1,   X1' = (mu1 - alpha D) X1                       (R4.3-4)
    S2' = u1 S2in - D S2 + k2 mu1 X1 - k3 mu2 X2,   X2' = (mu2 - alpha D) X2             (R4.5-6)
    C'  = u1 Cin1 + u2 Cin2 - D C - qc + k4 mu1 X1 + k5 mu2 X2                           (R4.7)
    Z'  = u1 Zin1 + u2 Zin2 - D Z,   D = u1 + u2                                         (R4.8)

with Monod mu1(S1), Haldane mu2(S2) (R4.1-2) and the CO2 gas flow qc of the gas phase
(R4.9-13). State x = [S1, X1, S2, X2, C, Z] = the book's x1..x6.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import sqrt

import numpy as np

X0 = np.array([1.8, 0.4, 12.0, 0.7, 109.15, 55.0])  # book
XHAT0 = np.array([1.8, 0.6, 12.0, 0.3, 45.0, 55.0])  # book, observer-based runs
XD = np.array([1.9572, 0.6058, 5.4, 1.3893, 242.8, 240.3413])  # book reference (constant)
UD = np.array([0.4966, 0.0436])  # book, 1/day
RHO_MIN, RHO_MAX = 0.1, 0.8  # book, 1/day
NAMES = ("x1", "x2", "x3", "x4", "x5", "x6")
UNITS = ("g/L", "g/L", "mmol/L", "g/L", "mmol/L", "mmol/L")


@dataclass(frozen=True)
class AM2:
    """Kinetic, yield and gas parameters (Bernard et al. 2001 values, KH and the feeds fitted to
    the book's reference and CO2 fractions, README#g3); Cin1 follows from the reference."""

    mu1max: float = 1.25
    KS1: float = 7.1
    mu2max: float = 0.74
    KS2: float = 9.28
    KI2: float = 256.0
    alpha: float = 0.5
    k1: float = 42.14
    k2: float = 116.5
    k3: float = 268.0
    k4: float = 50.6
    k5: float = 343.6
    k6: float = 453.0
    kLa: float = 19.8
    KH: float = 27.1
    PT: float = 1.013
    S1in: float = 16.0
    S2in: float = 170.0
    Zin1: float = 200.0
    Zin2: float = 700.0
    Cin2: float = 0.0
    Cin1: float = field(init=False)

    def __post_init__(self) -> None:
        """Cin1 makes the C balance (R4.7) exactly zero at (xd, ud)."""
        S1, X1, S2, X2, C, _ = XD
        u1, u2 = UD
        qc = self.gas(XD)[0]
        cin1 = (
            (u1 + u2) * C
            + qc
            - self.k4 * self.mu1(S1) * X1
            - self.k5 * self.mu2(S2) * X2
            - u2 * self.Cin2
        ) / u1
        object.__setattr__(self, "Cin1", float(cin1))

    def mu1(self, S1: float) -> float:
        """Monod (R4.1)."""
        return self.mu1max * S1 / (S1 + self.KS1)

    def mu2(self, S2: float) -> float:
        """Haldane (R4.2)."""
        return self.mu2max * S2 / (S2 + self.KS2 + S2 * S2 / self.KI2)

    def gas(self, x: np.ndarray) -> tuple[float, float, float]:
        """qc, qm (mmol/(L day)) and the CO2 fraction of the biogas (R4.9-14); dissolved CO2
        clamped at 0 and the discriminant of (R4.12) at 0."""
        co2 = max(float(x[4] + x[2] - x[5]), 0.0)
        qm = self.k6 * self.mu2(float(x[2])) * float(x[3])
        phi = co2 + self.KH * self.PT + qm / self.kLa
        Pc = (phi - sqrt(max(phi * phi - 4 * self.KH * self.PT * co2, 0.0))) / (2 * self.KH)
        qc = self.kLa * (co2 - self.KH * Pc)
        return qc, qm, qc / (qc + qm) if qc + qm > 0 else 0.0

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(R4.3)-(R4.8)."""
        S1, X1, S2, X2, C, Z = x
        u1, u2 = u
        D = u1 + u2
        r1, r2 = self.mu1(S1) * X1, self.mu2(S2) * X2
        qc = self.gas(x)[0]
        return np.array(
            [
                u1 * self.S1in - D * S1 - self.k1 * r1,
                (self.mu1(S1) - self.alpha * D) * X1,
                u1 * self.S2in - D * S2 + self.k2 * r1 - self.k3 * r2,
                (self.mu2(S2) - self.alpha * D) * X2,
                u1 * self.Cin1 + u2 * self.Cin2 - D * C - qc + self.k4 * r1 + self.k5 * r2,
                u1 * self.Zin1 + u2 * self.Zin2 - D * Z,
            ]
        )

    # ------------------------------------------------------------ LPV / DMVT form (4.21)
    @property
    def A1(self) -> np.ndarray:
        """A(rho) = rho A1 (A0 = 0)."""
        a = self.alpha
        return -np.diag([1.0, a, 1.0, a, 1.0, 1.0])

    @property
    def B(self) -> np.ndarray:
        return np.array(
            [
                [self.S1in, 0],
                [0, 0],
                [self.S2in, 0],
                [0, 0],
                [self.Cin1, self.Cin2],
                [self.Zin1, self.Zin2],
            ]
        )

    @property
    def E(self) -> np.ndarray:
        """qc enters as a measured input."""
        return np.array([0, 0, 0, 0, -1.0, 0])

    @property
    def G(self) -> np.ndarray:
        """Columns G_1, G_2 of the two nonlinearities gamma_i(H_i x) = mu_i(theta_1) theta_2."""
        return np.array(
            [[-self.k1, 1, self.k2, 0, self.k4, 0], [0, 0, -self.k3, 1, self.k5, 0]], dtype=float
        ).T

    def gamma(self, theta: np.ndarray) -> np.ndarray:
        """gamma_1(x1, x2) = mu1(x1) x2, gamma_2(x3, x4) = mu2(x3) x4, theta = [x1, x2, x3, x4]."""
        return np.array([self.mu1(theta[0]) * theta[1], self.mu2(theta[2]) * theta[3]])

    def phi(self, S1: np.ndarray, X1: np.ndarray, S2: np.ndarray, X2: np.ndarray) -> np.ndarray:
        """The DMVT slopes phi_ij = d gamma_i / d theta_ij: rows (11, 12, 21, 22)."""
        d2 = S2 + self.KS2 + S2**2 / self.KI2
        return np.array(
            [
                self.mu1max * self.KS1 * X1 / (self.KS1 + S1) ** 2,
                self.mu1max * S1 / (S1 + self.KS1),
                self.mu2max * X2 * (self.KS2 - S2**2 / self.KI2) / d2**2,
                self.mu2max * S2 / d2,
            ]
        )

    def phi_bounds(
        self, box: tuple[tuple[float, float], ...], n: int = 200
    ) -> tuple[np.ndarray, np.ndarray]:
        """Min and max of each phi_ij over a box of (S1, X1, S2, X2) (grid of n per axis; each
        phi depends on two of the four variables)."""
        g = [np.linspace(lo, hi, n) for lo, hi in box]
        S1, X1 = np.meshgrid(g[0], g[1])
        S2, X2 = np.meshgrid(g[2], g[3])
        vals = self.phi(S1, X1, S2, X2)
        return vals.reshape(4, -1).min(axis=1), vals.reshape(4, -1).max(axis=1)


#: rows h_ij: e1, e2 (gamma 1), e3, e4 (gamma 2); and which nonlinearity each belongs to
H_ROWS = np.eye(6)[[0, 1, 2, 3]]
H_OWNER = (0, 0, 1, 1)
C_OUT = np.eye(6)[[0, 2, 5]]  # y = [x1, x3, x6]
#: bound boxes of (S1, X1, S2, X2): the tracking envelope and the observer's (README#g8)
BOX_SF = ((1.8, 3.1), (0.39, 0.62), (5.3, 18.0), (0.68, 1.42))
BOX_OBS = ((0.0, 4.0), (0.0, 0.8), (0.0, 25.0), (0.0, 1.8))

# ------------------------------------------------------------------ the book's printed gains
K0_BOOK = np.array(
    [[0.0007, 0.0020, 0.0002, 0.0722, 0.0, -0.0001], [-0.0008, -0.0021, -0.0008, -0.0209, 0.0, 0.0]]
)  # Sections 5.1, 5.2.1
K0_BOOK_SIM = np.array(
    [
        [0.0019, 0.0061, 0.0007, 0.1989, 0.0, -0.0004],
        [-0.0005, -0.0017, -0.0002, -0.0571, 0.0, 0.0004],
    ]
)  # Section 5.2.2
L0_BOOK = np.array(
    [
        [77.0743, -29.9151, 0.0],
        [-1.9248, 0.7410, 0.0],
        [-36.2480, 429.9256, 0.0],
        [-0.7587, -1.4631, 0.0],
        [-318.3944, -408.7394, 0.0],
        [0.0, 0.0, 0.9954],
    ]
)
L1_BOOK = np.array(
    [
        [120.7145, 26.3467, 0.0],
        [-3.0766, -0.6662, 0.0],
        [133.0371, 90.6119, 0.0],
        [-2.0359, -0.7101, 0.0],
        [-751.4685, -243.3368, 0.0],
        [0.0, 0.0, -0.8690],
    ]
)
