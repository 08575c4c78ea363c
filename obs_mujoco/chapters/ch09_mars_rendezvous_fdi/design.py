"""Chapter 9's observer designs (README.md beside this file): the bank of seven UIOs of
Theorem 1 on the nominal 31-state model (9.32), the Padé-augmented variant (9.33)-(9.38), and the
Kalman filter of the substitute detector (README#g15).

The Padé filter runs on the commands outside the observers (u_d is known), so every UIO uses the
31-state model with the known input u_d and the fault signature B M (README#pade).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from functools import lru_cache

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from ...synthesis import cache
from ...synthesis.uio import HinfUIO, hinf_uio
from .model import DT, N_STATE, SETS, TAU0, Chaser, linear_model

ALPHA, ALPHA_MAX = 1e-3, 20.0  # 1/s: decay rate and speed limit of the UIOs
COM_GRID = 0.05  # m: the CoM points of the signature grid
SIGMA_TAU = 0.01  # N m: the detector filter's process-noise torque
IMU_R = 1e-5  # rad/s: its measurement noise
#: the version of the UIO construction (signature grid, directions, Theorem 1) in the key of a
#: cached design: raise it when any of them changes
CONSTRUCTION = 2
#: a cached design's gains must satisfy N = P A - (L1 + N L2) C to this fraction of |P A|
GAIN_RTOL = 1e-9


def signature_grid(p: Chaser, name: str) -> np.ndarray:
    """G = [K_S(c_1) ... K_S(c_7)]: the set's fault signatures B(c) M(c)[:, S] at the nominal
    CoM and ±5 cm along each axis (A nominal). Both factors move with the CoM: M through the
    thrusters' lever arms, B through the tanks' (r_i = tank_i - c in the sloshing rows of (9.32)),
    so a set's grid spans five directions (README#directions)."""
    cols = [k - 1 for k in SETS[name]]
    offsets = [np.zeros(3)] + [s * COM_GRID * e for e in np.eye(3) for s in (1, -1)]
    return np.hstack(
        [
            linear_model(replace(p, com=p.com + o))[1] @ p.thrust_matrix(p.com + o)[:, cols]
            for o in offsets
        ]
    )


def set_directions(p: Chaser, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(E_d, E_w) of (9.50): the r dominant output directions of the signature grid decoupled
    (r = 2 for S1, 1 otherwise), the rest attenuated (README#directions)."""
    G = signature_grid(p, name)
    C = linear_model(p)[2]
    _, _, Vt = np.linalg.svd(C @ G)
    r = 2 if name == "S1" else 1
    E_d = G @ Vt[:r].T
    Uw, sw, _ = np.linalg.svd(G @ Vt[r:].T, full_matrices=False)
    keep = sw > 1e-6 * sw.max()
    return _signed(E_d), _signed(Uw[:, keep] * sw[keep])


def _signed(E: np.ndarray) -> np.ndarray:
    """Each column with its largest entry positive (singular vectors have no sign of their
    own; this makes the directions, and the cache key, the same on every machine)."""
    return E * np.sign(E[np.argmax(np.abs(E), axis=0), np.arange(E.shape[1])])


@dataclass(frozen=True)
class BankMember:
    """One UIO of the bank, discretised at DT: z+ = Φ z + Γ [u_d; y], x̂ = z - L2 y."""

    name: str
    design: HinfUIO
    Phi: np.ndarray
    Gamma: np.ndarray


def _discretise(N: np.ndarray, inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ZOH: [Φ, Γ] = expm([[N, inputs], [0, 0]] DT)."""
    n, m = inputs.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = N, inputs
    E = expm(big * DT)
    return E[:n, :n], E[:n, n:]


def _uio_record(u: HinfUIO) -> dict:
    return {
        "N": u.N,
        "L1": u.L1,
        "L2": u.L2,
        "P": u.P,
        "beta": u.beta,
        "solver": u.certificate.solver,
        "status": u.certificate.status,
        "eig": u.certificate.eigenvalues,
        "decoupling": u.certificate.extra["decoupling"],
    }


def _uio_from(record: dict) -> HinfUIO:
    from ...synthesis.lmi import Certificate

    cert = Certificate(
        record["solver"],
        record["status"],
        -float(np.real(record["eig"]).max()),
        np.asarray(record["eig"]),
        {"decoupling": record["decoupling"]},
    )
    return HinfUIO(record["N"], record["L1"], record["L2"], record["P"], record["beta"], cert)


def design_uio(p: Chaser, name: str) -> HinfUIO:
    """Theorem 1 for one set, cached on disk under a key of its definition (the chaser's
    parameters, the set, the rates and :data:`CONSTRUCTION`: the same on every machine; a solve
    takes seconds). A cached design is used only when every matrix the observer uses checks out
    against the model: P = I + L2 C, P E_d = 0, the eigenvalues of N in [-α_max, -α] and
    N = P A - (L1 + N L2) C (the gain L1 through K = L1 + N L2 of (9.51))."""
    A, _, C = linear_model(p)
    E_d, E_w = set_directions(p, name)
    inputs = cache.definition(
        {
            "chaser": {f.name: getattr(p, f.name) for f in fields(p)},
            "set": name,
            "thrusters": SETS[name],
            "alpha": ALPHA,
            "alpha_max": ALPHA_MAX,
            "com_grid": COM_GRID,
            "construction": CONSTRUCTION,
        }
    )

    def verify(r: dict) -> bool:
        P, N, L1, L2 = (np.asarray(r[k], float) for k in ("P", "N", "L1", "L2"))
        eig = np.linalg.eigvals(N).real
        PA = P @ A
        scale = max(np.abs(PA).max(), np.abs(N).max())
        return bool(
            np.abs(P @ E_d).max() < 1e-10
            and eig.max() < -ALPHA + 1e-5
            and eig.min() > -ALPHA_MAX - 1e-5
            and np.allclose(P, np.eye(N_STATE) + L2 @ C)
            and np.abs(N - (PA - (L1 + N @ L2) @ C)).max() <= GAIN_RTOL * scale
            and float(r["beta"]) > 0
        )

    record = cache.cached(
        f"ch09_uio_{name}",
        inputs,
        lambda: _uio_record(
            hinf_uio(A, C, E_d, E_w, ALPHA, ALPHA_MAX, f"ch09 Theorem 1 UIO {name}")
        ),
        verify,
    )
    return _uio_from(record)


@lru_cache(maxsize=2)
def bank(p: Chaser | None = None) -> tuple[BankMember, ...]:
    """The seven UIOs, discretised (inputs [u_d; y], u_d the 12 Padé-filtered commands)."""
    p = p or Chaser()
    _, B, _ = linear_model(p)
    BM = B @ p.thrust_matrix()
    out = []
    for name in SETS:
        u = design_uio(p, name)
        Phi, Gamma = _discretise(u.N, np.hstack([u.P @ BM, u.L1]))
        out.append(BankMember(name, u, Phi, Gamma))
    return tuple(out)


@dataclass(frozen=True)
class KalmanDetector:
    """Steady-state predictor x+ = A_d x + B_u u_d + K ν, ν = y - C x; S the innovation
    covariance and W = chol(S)^-1 its whitening."""

    Ad: np.ndarray
    Bu: np.ndarray
    C: np.ndarray
    K: np.ndarray
    S: np.ndarray
    W: np.ndarray


@lru_cache(maxsize=2)
def kalman_detector(p: Chaser | None = None) -> KalmanDetector:
    """ZOH model at DT, process noise a white torque of std SIGMA_TAU, R = IMU_R² I."""
    p = p or Chaser()
    A, B, C = linear_model(p)
    Ad, Bd = _discretise(A, np.hstack([B @ p.thrust_matrix(), B[:, :3]]))
    Bu, Bw = Bd[:, :12], Bd[:, 12:]
    Q = Bw @ Bw.T * SIGMA_TAU**2 / DT
    R = IMU_R**2 * np.eye(3)
    Pp = solve_discrete_are(Ad.T, C.T, Q, R)
    S = C @ Pp @ C.T + R
    K = Ad @ Pp @ C.T @ np.linalg.inv(S)
    return KalmanDetector(Ad, Bu, C, K, S, np.linalg.inv(np.linalg.cholesky(S)))


def pade_step() -> tuple[float, float, float, float]:
    """The first-order Padé filter (9.34)-(9.36) per channel at τ0, exactly discretised at DT:
    x_d+ = a x_d + b u, u_d = c x_d + d u."""
    a = float(np.exp(-2 * DT / TAU0))
    return a, (1 - a) * TAU0 / 2, 4 / TAU0, -1.0


def pade_augmented(p: Chaser) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(9.38): Ā = [[A, B M C_d], [0, A_d]], K̄ = [B M D_d; B_d] (the fault signature on the
    commands), C̄ = [I_3 0] (43 states)."""
    A, B, C = linear_model(p)
    BM = B @ p.thrust_matrix()
    Ad, Bd, Cd, Dd = -(2 / TAU0) * np.eye(12), np.eye(12), (4 / TAU0) * np.eye(12), -np.eye(12)
    Abar = np.block([[A, BM @ Cd], [np.zeros((12, N_STATE)), Ad]])
    Kbar = np.vstack([BM @ Dd, Bd])
    Cbar = np.hstack([C, np.zeros((3, 12))])
    return Abar, Kbar, Cbar
