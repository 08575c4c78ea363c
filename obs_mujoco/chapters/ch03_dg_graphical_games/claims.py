"""Claims ledger of chapter 3 (see README.md beside this file). The book's results section is
lost, so every row is about this project's reconstruction (status ``reconstructed``) except
where the book's own statement is measured and fails."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from controllers.kalman import steady_state_gain

from ...claims import Claim, Draw, Outcome, declare, describe
from ...figures import save_figure
from ...run import Run
from ...scenario import Scenario
from .learning import VARIANTS, Learning, learn
from .model import THETA, TS, DGNetwork
from .scenarios import UNITS

NET = DGNetwork()
T1, T5 = Scenario("ch03.t1"), Scenario("ch03.t5")
T6, T6_K0 = Scenario("ch03.t6"), Scenario("ch03.t6", "initial")
MS = 1e3 * TS  # one sample in ms


def dare_gain() -> tuple[np.ndarray, np.ndarray]:
    """Stationary gain and posterior covariance of a unit's filter."""
    return steady_state_gain(
        NET.A, np.eye(2), np.outer(NET.Bd, NET.Bd) * NET.sigma_w**2, NET.sigma_v**2 * np.eye(2)
    )


def pooled_sync_rms(run: Run, start: int = 300) -> float:
    """RMS over all units and both components of x_i - x_0 from sample ``start`` on (pu)."""
    x0 = run.stack("r", ["v0_a", "v0_b"])
    e = np.concatenate([(run.stack("state", [f"v{i}_a", f"v{i}_b"]) - x0)[start:] for i in UNITS])
    return float(np.sqrt(np.mean(e**2)))


def check_filter(runs: dict[str, Run]) -> Outcome:
    run = runs["T1"]
    _, Psi_ss = dare_gain()
    trace = run["signals/kf1.trace_Psi"]
    rel = float(np.max(np.abs(trace[50:] / np.trace(Psi_ss) - 1)))
    err = run["signals/kf1.x_hat"] - run.stack("state", ["v1_a", "v1_b"])
    late = float(np.sqrt(np.mean(err[-100:] ** 2)))
    return Outcome(
        f"trace Psi within {rel:.1e} (relative) of the Riccati value after 50 samples; "
        f"RMS estimation error over the last 100 samples {late:.4f} pu "
        f"(measurement noise 0.01)",
        rel < 0.01 and late < 0.01,
    )


def check_learning(runs: dict[str, Run]) -> Outcome:
    h = learn(NET, VARIANTS["reference"])
    ok = (
        max(h.rho) < 1 and h.dK[7] < 1e-3 and 0.950 <= h.rho[-1] <= 0.962 and max(h.residual) < 1e-8
    )
    return Outcome(
        f"max rho over the iterates {max(h.rho):.4f}, final {h.rho[-1]:.4f}; "
        f"max |dK| at iteration 8 {h.dK[7]:.1e}; critic residual {max(h.residual):.0e}",
        ok,
    )


def check_learning_filters(runs: dict[str, Run]) -> Outcome:
    h, ref = learn(NET, VARIANTS["filters"]), learn(NET, VARIANTS["reference"])
    gap = float(np.max(np.abs(h.K[-1] - ref.K[-1])))
    ok = max(h.rho) < 1 and h.dK[7] < 1e-2 and 0.950 <= h.rho[-1] <= 0.970 and gap < 0.3
    return Outcome(
        f"final rho {h.rho[-1]:.4f} (reference {ref.rho[-1]:.4f}); max |K - K_ref| = "
        f"{gap:.3f}; max |dK| at iteration 8 {h.dK[7]:.1e}",
        ok,
    )


def check_local(runs: dict[str, Run]) -> Outcome:
    h = learn(NET, VARIANTS["local"])
    return Outcome(
        f"critic residual {min(h.residual):.2f} to {max(h.residual):.2f} of the "
        f"stage cost (the global critic: 1e-14); the policies still settle, rho "
        f"{h.rho[-1]:.4f}",
        max(h.residual) < 1e-6,
    )


def check_sync(runs: dict[str, Run]) -> Outcome:
    rms = pooled_sync_rms(runs["T5"])
    return Outcome(
        f"RMS of x_i - x_0 over samples 300-600 (all units, both components) = {rms:.4f} pu",
        rms < 0.05,
    )


def check_faster(runs: dict[str, Run]) -> Outcome:
    late = max(float(runs["learned"][f"signals/sync_{i}"][200:].max()) for i in UNITS)
    k0 = max(float(runs["K0"][f"signals/sync_{i}"][200]) for i in UNITS)
    return Outcome(
        f"noise-free, from sample 200: max |x_i - x_0| = {late:.4f} pu with the "
        f"learned gains, {k0:.3f} pu with K0 at sample 200",
        late < 0.01 and k0 > 0.05,
    )


#: V^(l+1) <= V^l: λ_max(P^(l+1) - P^l) at most this fraction of λ_max(P^l) (roundoff)
MONOTONE_RTOL = 1e-9
#: the learnings Theorem 1 part 2 is checked on: the reference and the book's local critic
MONOTONE_ON = ("reference", "local")


def value_increases(variant: str) -> np.ndarray:
    """λ_max(P_i^(l+1) - P_i^l) / λ_max(P_i^l) per iteration step l (rows) and unit i: positive
    where V_i^(l+1)(z) > V_i^l(z) for some z."""
    P = np.array(learn(NET, VARIANTS[variant]).P)
    return np.array(
        [
            [
                np.linalg.eigvalsh(P[l + 1, i] - P[l, i]).max() / np.linalg.eigvalsh(P[l, i]).max()
                for i in range(NET.N)
            ]
            for l in range(len(P) - 1)
        ]
    )


def check_values(runs: dict[str, Run]) -> Outcome:
    """Theorem 1 part 2: each unit's value function is non-increasing over the iterations."""
    parts, ok = [], True
    for v in MONOTONE_ON:
        up = value_increases(v)
        l, i = np.unravel_index(np.argmax(up), up.shape)
        steps = int(np.sum(up.max(axis=1) > MONOTONE_RTOL))
        parts.append(
            f"{v}: V_i^(l+1) > V_i^l somewhere in {steps} of {len(up)} iteration "
            f"steps, the largest λ_max(P^(l+1) - P^l) = {up[l, i]:.2g} λ_max(P^l) "
            f"(unit {i + 1}, l = {l})"
        )
        ok &= steps == 0
    return Outcome("; ".join(parts), ok)


#: the learning with filters that know no drift (a random-walk model, A = I) and with a 10 % wrong
#: one; the learning with the right drift is VARIANTS["filters"]
DRIFT_LEARNINGS = {
    "no drift (A = I)": Learning(filters=True, noise=True, filter_drift=0.0),
    "drift 10 % off": Learning(filters=True, noise=True, filter_drift=1.1 * THETA),
}
#: the gains count as the same as the reference's within this (PI-KF's tolerance)
SAME_GAINS = 0.3


def check_drift(runs: dict[str, Run]) -> Outcome:
    """(3.29) reads only B_i and the graph; the Kalman filters (3.11)-(3.20) predict with A."""
    ref = learn(NET, VARIANTS["reference"])
    parts, ok = [], True
    for name, L in DRIFT_LEARNINGS.items():
        h = learn(NET, L)
        gap = float(np.max(np.abs(h.K[-1] - ref.K[-1])))
        parts.append(f"filters with {name}: max rho {max(h.rho):.4f}, max |K - K_ref| {gap:.3f}")
        ok &= max(h.rho) < 1 and gap < SAME_GAINS
    return Outcome(
        "; ".join(parts) + " (the policy iteration itself reads only B_i and the graph)", ok
    )


def _values_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 5))
    axes = fig.subplots(len(MONOTONE_ON), 1, sharex=True)
    for a, v in zip(axes, MONOTONE_ON):
        up = value_increases(v)
        for i in range(NET.N):
            a.semilogy(
                range(len(up)),
                np.maximum(up[:, i], 1e-16),
                "o-",
                ms=3,
                lw=0.8,
                label=f"unit {i + 1}",
            )
        a.axhline(
            MONOTONE_RTOL,
            color="r",
            ls="--",
            lw=0.8,
            label=f"criterion {MONOTONE_RTOL:g} (above: V_i grew)",
        )
        a.set_ylabel(f"{v}: λ_max(ΔP)/λ_max(P) [1]", fontsize=8)
        a.legend(fontsize=6, ncol=3)
    axes[-1].set_xlabel("iteration step l -> l+1")
    fig.suptitle("ch03 Theorem 1 part 2: the value functions V_i^l over the policy iterations")
    return save_figure(fig, path)


def _drift_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 5))
    a, b = fig.subplots(2, 1, sharex=True)
    ref = learn(NET, VARIANTS["reference"])
    runs_ = {
        "filters with the drift": learn(NET, VARIANTS["filters"]),
        **{f"filters with {k}": learn(NET, L) for k, L in DRIFT_LEARNINGS.items()},
    }
    for name, h in runs_.items():
        a.plot(range(len(h.rho)), h.rho, "o-", ms=3, lw=0.8, label=name)
        b.semilogy(
            range(len(h.K)),
            [np.abs(K - ref.K[-1]).max() for K in h.K],
            "o-",
            ms=3,
            lw=0.8,
            label=name,
        )
    a.axhline(1.0, color="r", lw=0.8, label="admissibility limit rho = 1")
    a.set_ylabel("rho(M(K^l))")
    a.legend(fontsize=7)
    b.axhline(SAME_GAINS, color="r", ls="--", lw=0.8, label=f"criterion {SAME_GAINS:g}")
    b.set_ylabel("max |K^l - K_ref| [1]")
    b.set_xlabel("policy iteration l")
    b.legend(fontsize=7)
    fig.suptitle("ch03: Algorithm 1's filters need the drift A")
    return save_figure(fig, path)


def _filter_figure(runs: dict[str, Run], path: Path) -> Path:
    run, (_, Psi_ss) = runs["T1"], dare_gain()
    fig = Figure(figsize=(8, 5))
    a, b = fig.subplots(2, 1, sharex=True)
    k = np.arange(len(run.t))
    err = np.linalg.norm(run["signals/kf1.x_hat"] - run.stack("state", ["v1_a", "v1_b"]), axis=1)
    a.semilogy(k, err, lw=0.8, label="|x_1 - x̂_1|")
    a.axhline(0.01, color="k", ls=":", lw=0.8, label="measurement noise std 0.01")
    a.set_ylabel("estimation error [pu]")
    a.legend(fontsize=7)
    b.plot(k, run["signals/kf1.trace_Psi"], label="trace Psi(k|k)")
    b.axhline(np.trace(Psi_ss), color="k", ls="--", lw=0.8, label="Riccati (stationary) value")
    b.set_yscale("log")
    b.set_ylabel("trace Psi [pu^2]")
    b.set_xlabel(f"sample k (Ts = {MS:.3f} ms)")
    b.legend(fontsize=7)
    fig.suptitle(
        "ch03 T1 (reconstruction): one unit's Kalman filter converges to the stationary filter"
    )
    return save_figure(fig, path)


def _learning_figure(variants: tuple[str, ...], title: str) -> Draw:
    def draw(runs: dict[str, Run], path: Path) -> Path:
        fig = Figure(figsize=(8, 5))
        a, b = fig.subplots(2, 1, sharex=True)
        for v in variants:
            h = learn(NET, VARIANTS[v])
            a.plot(
                range(len(h.rho)),
                h.rho,
                "o-",
                ms=3,
                label=f"{v} critic" if v == "local" else f"global critic, {v}",
            )
            b.semilogy(range(1, len(h.dK) + 1), h.dK, "o-", ms=3, label=v)
        a.axhline(1.0, color="r", lw=0.8, label="admissibility limit rho = 1")
        a.set_ylabel("rho(M(K^l))")
        a.legend(fontsize=7)
        b.set_ylabel("max |K^l - K^(l-1)|")
        b.set_xlabel("policy iteration l")
        b.legend(fontsize=7)
        fig.suptitle(title)
        return save_figure(fig, path)

    return draw


def _local_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 3.5))
    a = fig.subplots()
    for v, style in (("reference", "o-"), ("local", "s-")):
        h = learn(NET, VARIANTS[v])
        a.semilogy(
            range(1, len(h.residual) + 1),
            h.residual,
            style,
            ms=3,
            label=f"{'global' if v == 'reference' else 'local (book)'} critic",
        )
    a.set_ylabel("relative residual of (3.28)")
    a.set_xlabel("policy iteration l")
    a.legend(fontsize=7)
    fig.suptitle("ch03: the local critic cannot satisfy the coupled Bellman equation (3.28)")
    return save_figure(fig, path)


def _sync_figure(runs: dict[str, Run], path: Path) -> Path:
    run = runs["T5"]
    fig = Figure(figsize=(8, 5.5))
    a, b = fig.subplots(2, 1, sharex=True)
    t = 1e3 * run.t
    a.plot(t, run["r/v0_a"], "k--", lw=1.2, label="leader v0_alpha")
    for i in UNITS:
        a.plot(t, run[f"state/v{i}_a"], lw=0.7, label=f"unit {i}")
        b.semilogy(t, run[f"signals/sync_{i}"], lw=0.7, label=f"unit {i}")
    b.axhline(0.05, color="r", lw=0.8, label="0.05 pu")
    a.set_ylabel("v_alpha [pu]")
    a.legend(fontsize=6, ncol=3)
    b.set_ylabel("|x_i - x_0| [pu]")
    b.set_xlabel("t [ms]")
    b.legend(fontsize=6, ncol=3)
    fig.suptitle(
        "ch03 T5 (reconstruction): synchronisation to the 50 Hz leader with filters and noise"
    )
    return save_figure(fig, path)


def _faster_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 3.5))
    a = fig.subplots()
    for key, style in (("learned", "-"), ("K0", "--")):
        run = runs[key]
        worst = np.max([run[f"signals/sync_{i}"] for i in UNITS], axis=0)
        a.semilogy(1e3 * run.t, worst, style, label=f"max_i |x_i - x_0|, {key}")
    a.axvline(1e3 * 200 * TS, color="k", lw=0.6, label="sample 200")
    a.set_ylabel("[pu]")
    a.set_xlabel("t [ms]")
    a.legend(fontsize=7)
    fig.suptitle("ch03 T6 (noise-free): learned gains against the initial policy K0")
    return save_figure(fig, path)


describe(
    "ch03",
    "**The book's results section is lost** (the text stops in the proof of "
    "Theorem 1): the DG network, its numbers, the critic and the scenarios are this "
    "project's reconstruction (chapters/ch03_dg_graphical_games/README.md). Rows about the "
    "reconstruction are `reconstructed`; the book's own statements that can be measured "
    "are checked as such.",
)
for claim in (
    Claim(
        "R3-KF",
        "each unit's Kalman filter (3.11)-(3.20) converges to the stationary filter",
        None,
        (("T1", T1),),
        check_filter,
        _filter_figure,
        reconstructed=True,
        where="Section 3, (3.11)-(3.20); the results section is lost",
        criterion="trace Psi within 1 % of the Riccati value after 50 samples and the late "
        "estimation error below 0.01",
    ),
    Claim(
        "Thm1",
        "policy iteration from admissible policies keeps them admissible and "
        "converges (reference: noise-free, true states)",
        "“1. The optimal control values "
        "uoik , ∀i are stabilizing strategies. 2. The PI algorithm results in a set of value "
        "function sequences so that ... these sequences converge to the ... optimal value "
        "functions”",
        (),
        check_learning,
        _learning_figure(("reference",), "ch03: policy iteration, reference learning (Theorem 1)"),
        reconstructed=True,
        where="Theorem 1",
        criterion="every iterate's spectral radius < 1, gain change < 1e-3 by iteration 8, "
        "final rho in [0.950, 0.962] (this reconstruction), critic residual < 1e-8",
    ),
    Claim(
        "Thm1-values",
        "policy iteration gives every unit a non-increasing sequence of value functions",
        "“2. The PI algorithm results in a set of value function sequences so "
        "that ˜ l+1 ≤ V ˜ l , ∀i and these sequences converge”",
        (),
        check_values,
        _values_figure,
        reconstructed=True,
        where="Theorem 1, part 2",
        criterion=f"for the reference and the local learning, every unit and every iteration "
        f"step: λ_max(P_i^(l+1) - P_i^l) <= {MONOTONE_RTOL:g} λ_max(P_i^l) (V_i^(l+1) "
        f"<= V_i^l for every z)",
        note="Both learnings start from admissible policies and take R_ij = 0.1 R_jj "
        "(README#g9); each unit's value grows for some errors in the first iterations, "
        "while its neighbours' policies change.",
    ),
    Claim(
        "drift",
        "Algorithm 1 needs no drift dynamics, only the input matrices",
        "“The PI process does not require knowing and using the drift dynamics of the "
        "distributed generation units; it only uses the control input matrices.”",
        (),
        check_drift,
        _drift_figure,
        reconstructed=True,
        where="after (3.29)",
        criterion=f"with Kalman filters and noise, filters whose model has no drift (A = I) or "
        f"a 10 % wrong one still learn admissible gains within {SAME_GAINS:g} of the "
        f"reference",
        note="The policy evaluation and improvement read only B_i and the graph (tested); the "
        "whole scheme does not: the filters predict with A.",
    ),
    Claim(
        "PI-KF",
        "Algorithm 1 with Kalman filters and noise learns the same policy",
        None,
        (),
        check_learning_filters,
        _learning_figure(
            ("reference", "filters"), "ch03: learning with filters and noise against the reference"
        ),
        reconstructed=True,
        where="Algorithm 1 (Remark 2)",
        criterion="every iterate admissible, gain change < 1e-2 by iteration 8, final rho in "
        "[0.950, 0.970], max |K - K_ref| < 0.3",
    ),
    Claim(
        "local",
        "each unit learns with local neighbourhood information only (a value of its "
        "own error, (3.23)-(3.28))",
        "“solves the optimal control problem in a distributed fashion "
        "using the local neighborhood information”",
        (),
        check_local,
        _local_figure,
        where="Sections 4-5, (3.23)-(3.28)",
        criterion="the local critic fits the Bellman equation (3.28): residual < 1e-6 of the "
        "stage cost",
        note="A value that depends on eps_i alone cannot satisfy (3.28), because the "
        "neighbours' errors enter eps_i(k+1): the fit leaves most of the stage cost "
        "unexplained. The policies (local by construction) still settle here; the "
        "critic that makes (3.28) exact is quadratic in all units' errors (README#g6).",
    ),
    Claim(
        "sync",
        "units synchronise to the leader under noise",
        None,
        (("T5", T5),),
        check_sync,
        _sync_figure,
        reconstructed=True,
        where="the lost results section",
        criterion="RMS of x_i - x_0 over samples 300-600 < 0.05 pu",
        note="Per channel the RMS over samples 300-600 depends on the seed: 0.037 to 0.053 "
        "pu over seeds 0-5 (seed 0: 0.053 on unit 4's beta channel).",
    ),
    Claim(
        "faster",
        "the learned policies synchronise faster than the initial ones",
        None,
        (("learned", T6), ("K0", T6_K0)),
        check_faster,
        _faster_figure,
        reconstructed=True,
        where="the lost results section",
        criterion="noise-free, from sample 200 max |x_i - x_0| < 0.01 pu with the learned "
        "gains while K0's is above 0.05 pu",
    ),
):
    declare("ch03", claim)
