"""Claims ledger of chapter 1 (see README.md beside this file). The source stops after Theorem 1:
the example, the power system, its data and every result are lost, so the rows on them are about
this project's reconstruction (``reconstructed``); Theorem 1 itself is checked as printed and
does not reproduce (README#g9-g11)."""

from __future__ import annotations

from collections.abc import Callable
from functools import cache, lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ...claims import Claim, Draw, Outcome, declare, describe
from ...figures import axis_label, save_figure
from ...metrics import settling_time
from ...run import Run
from ...scenario import Scenario
from ...synthesis import polynomial as poly
from .design import ALPHA_PS, BETA_PS, LocalGains, globalise, power_local, two_state
from .model import STATE_NAMES, random_deviations, taylor_relative_error, two_state_system
from .scenarios import POWER

SCALAR = poly.PolySystem(
    (np.array([[-1.0]]), np.zeros((1, 1)), np.array([[-1.0]])), np.eye(1), np.eye(1)
)
S2D = Scenario("ch01.s2d", "two_step")
S2D_OPEN = Scenario.make("ch01.s2d", "open_loop", {"x1_0": 0.3, "x2_0": 0.0})
PS = {c: Scenario("ch01.ps", c) for c in ("sf_poly", "obs_lin", "obs_poly")}
PS["open_loop"] = Scenario.make("ch01.ps", "open_loop", {"duration": 15.0})
LARGE = {
    (s, c): Scenario.make("ch01.ps-large", c, {"s": s})
    for s in (0.8, 1.0)
    for c in ("sf_lin", "sf_poly", "obs_lin", "obs_poly")
}
EQUILIBRIUM = np.array([1.3213, 0.1533])  # the unstable example's nonzero equilibrium
BAND = 0.01  # rad, |Δδ| settling band
THEOREM1 = (
    "Theorem 1 (1.43): if the LMI holds, Z = 0 of the augmented system is globally "
    "asymptotically stabilizable with K = μk^-1 K_δ, L = μl^-1 L_δ"
)


# ------------------------------------------------------------------ Theorem 1 as printed
@cache
def margins(system: str) -> dict[tuple[bool, str], poly.MarginResult]:
    """(slack, gains) -> Theorem 1's margin on the scalar plant or the two-state example."""
    sys = {"scalar": SCALAR, "stable": two_state_system(-1.0), "unstable": two_state_system(1.5)}[
        system
    ]
    return {
        (slack, gains): poly.theorem1(sys, slack=slack, gains=gains)
        for slack in (False, True)
        for gains in (("free", "zero") if system != "scalar" else ("free",))
    }


def largest_gain(r: poly.MarginResult) -> float:
    return max(float(np.abs(r.values[f"{k}{i}"]).max()) for k in "KL" for i in (1, 2, 3))


def check_scalar(runs: dict[str, Run]) -> Outcome:
    m = margins("scalar")
    return Outcome(
        f"x' = -x - x³ (globally stable): (1.43) t* = {m[(False, 'free')].margin:.3f} "
        f"(> 0: infeasible); with the Gram slack (not in the book) t* = "
        f"{m[(True, 'free')].margin:.3f}",
        m[(False, "free")].margin < 0,
    )


def check_gains(runs: dict[str, Run]) -> Outcome:
    m = margins("stable")
    gap = max(abs(m[(s, "free")].margin - m[(s, "zero")].margin) for s in (False, True))
    g = largest_gain(m[(True, "free")])
    return Outcome(
        f"two-state example, a = -1: t* = {m[(False, 'free')].margin:.3f} (faithful), "
        f"{m[(True, 'free')].margin:.3f} (slack); free gains against K = L = 0 differ "
        f"by {gap:.1e}; the solver's gains max |K_k|, |L_k| = {g:.1e}",
        g > 1e-6 and gap > 1e-4,
    )


def check_unstable(runs: dict[str, Run]) -> Outcome:
    m = margins("unstable")
    return Outcome(
        f"two-state example, a = 1.5: t* = {m[(False, 'free')].margin:.2f} "
        f"(faithful), {m[(True, 'free')].margin:.2f} (slack): no gains at all",
        min(r.margin for r in m.values()) < 0,
    )


@lru_cache(maxsize=1)
def gram_draws(n: int = 3, seed: int = 1) -> np.ndarray:
    """The quartic Gram diagonal of the decentralised power-system loop at the squares z_j²,
    for ``n`` random block-diagonal P and random decentralised gains (rows: draws)."""
    rng = np.random.default_rng(seed)
    template, _ = power_local(POWER)
    out = []
    for _ in range(n):
        blocks = [rng.normal(size=(3, 3)) for _ in range(4)]
        P = np.zeros((12, 12))
        for i, b in enumerate(blocks):
            P[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = b @ b.T + np.eye(3)
        local = tuple(
            LocalGains(
                tuple(rng.normal(size=k.shape) for k in g.K),
                tuple(rng.normal(size=l.shape) for l in g.L),
            )
            for g in template
        )
        AA = poly.augmented(POWER.polynomial, globalise(local), POWER.decentralized_model)
        out.append(poly.gram_diagonal(AA, P))
    return np.array(out)


Z_NAMES = STATE_NAMES + tuple(f"eps_{n[2:]}" for n in STATE_NAMES)
ZERO_SQUARES = (7, 8, 10, 11)  # ε_Δω1, ε_ΔE'1, ε_Δω2, ε_ΔE'2


def check_power_lmi(runs: dict[str, Run]) -> Outcome:
    d = gram_draws()
    zero = [Z_NAMES[j] for j in range(12) if np.all(d[:, j] == 0.0)]
    return Outcome(
        f"quartic Gram diagonal exactly 0 at the squares of {', '.join(zero)} in "
        f"{len(d)} random draws of P and decentralised gains (so (1.30) and (1.43) "
        f"are infeasible); the 714 x 714 LMI itself is not solved (size)",
        not zero,
    )


#: the agreement a quadratic form must have with V' to count as equal (relative)
FORM_RTOL = 1e-9


@lru_cache(maxsize=1)
def split_forms(n: int = 1000, seed: int = 2) -> dict[str, np.ndarray]:
    """On the two-state example's augmented system (its certified gains and P): V' = 2 Zᵀ P Z'
    and the quadratic form of (1.22)-(1.27) with the book's split (1, 1) and the exact (1/2,
    1/2), at ``n`` random Z, with the book's excess 2 Zᵀ P 𝔸2 Z^[2]."""
    from ...synthesis.kronecker import kron_power

    gains, _ = two_state(1.5)
    AA = poly.augmented(two_state_system(1.5), gains)
    P = poly.analysis(AA).values["P"]
    q = P.shape[0]
    SP = poly.script_P(P, q)
    ops = {s: poly.lyapunov_operator(AA, s) for s in ((1.0, 1.0), (0.5, 0.5))}
    rng = np.random.default_rng(seed)
    out: dict[str, list[float]] = {"vdot": [], "book": [], "exact": [], "excess": []}
    for Z in rng.normal(size=(n, q)):
        ZZ = np.concatenate([Z, kron_power(Z, 2)])
        out["vdot"].append(2 * Z @ P @ poly.augmented_rate(AA, Z))
        for key, s in (("book", (1.0, 1.0)), ("exact", (0.5, 0.5))):
            out[key].append(ZZ @ (SP @ ops[s] + ops[s].T @ SP) @ ZZ)
        out["excess"].append(2 * Z @ P @ AA[1] @ kron_power(Z, 2))
    return {k: np.array(v) for k, v in out.items()}


def check_split(runs: dict[str, Run]) -> Outcome:
    """(1.22)-(1.27) as printed put all of 𝔸2 in both off-diagonal blocks: their quadratic form
    is V' plus 2 Zᵀ P 𝔸2 Z^[2], not V' (README#g4)."""
    f = split_forms()
    scale = np.abs(f["vdot"]).max()
    book, exact = (float(np.abs(f[k] - f["vdot"]).max() / scale) for k in ("book", "exact"))
    excess = float(np.abs(f["book"] - f["vdot"] - f["excess"]).max() / scale)
    return Outcome(
        f"over {len(f['vdot'])} random Z: the printed form differs from V' by up to "
        f"{book:.2g} of max |V'| (the difference is 2 Zᵀ P 𝔸2 Z^[2] to {excess:.0e}); "
        f"the split (1/2, 1/2) matches V' to {exact:.0e}",
        book <= FORM_RTOL,
    )


def _split_figure(runs: dict[str, Run], path: Path) -> Path:
    f = split_forms()
    scale = np.abs(f["vdot"]).max()
    fig = Figure(figsize=(6.5, 4))
    a = fig.subplots()
    x = np.abs(f["vdot"]) / scale
    for key, label in (
        ("book", "printed (1.22)-(1.27): split (1, 1)"),
        ("exact", "split (1/2, 1/2)"),
    ):
        a.loglog(x, np.abs(f[key] - f["vdot"]) / scale + 1e-17, ".", ms=2, label=label)
    a.axhline(FORM_RTOL, color="r", ls="--", lw=0.8, label=f"criterion {FORM_RTOL:g}")
    a.set_xlabel("|V'(Z)| / max |V'| [1]")
    a.set_ylabel("|form - V'| / max |V'| [1]")
    a.legend(fontsize=7)
    fig.suptitle("ch01 (1.22)-(1.27): the quadratic term counted twice")
    return save_figure(fig, path)


#: the index pairs (i, j) on which Lemma 1 (1.34) is checked
LEMMA1_PAIRS = ((1, 1), (1, 2), (2, 1), (2, 2), (3, 1))


def lemma1_errors(
    n: int = 3, m: int = 4, seed: int = 3
) -> dict[tuple[int, int], tuple[bool, float]]:
    """Lemma 1 (1.34), M_ij(G H) = (G ⊗ I) M_ij(H), on random G (n × m), H (m × n^{i+j-1}): per
    (i, j), whether the printed factor I_{n^i} is conformable with M_ij(H), and the largest
    error with the corrected factor I_{n^{i-1}} (README#g8)."""
    from ...synthesis.kronecker import M_op

    rng = np.random.default_rng(seed)
    out = {}
    for i, j in LEMMA1_PAIRS:
        G, H = rng.normal(size=(n, m)), rng.normal(size=(m, n ** (i + j - 1)))
        printed = np.kron(G, np.eye(n**i)).shape[1] == M_op(H, i, j, n).shape[0]
        fixed = np.kron(G, np.eye(n ** (i - 1))) @ M_op(H, i, j, n)
        out[(i, j)] = (printed, float(np.abs(M_op(G @ H, i, j, n) - fixed).max()))
    return out


def check_lemma1(runs: dict[str, Run]) -> Outcome:
    e = lemma1_errors()
    conformable = [ij for ij, (ok, _) in e.items() if ok]
    return Outcome(
        f"(G ⊗ I_(n^i)) M_ij(H) as printed: conformable for {len(conformable)} of "
        f"{len(e)} index pairs {list(e)}; with I_(n^(i-1)) the identity holds to "
        f"{max(err for _, err in e.values()):.0e}",
        len(conformable) == len(e),
    )


def _lemma1_figure(runs: dict[str, Run], path: Path) -> Path:
    e = lemma1_errors()
    fig = Figure(figsize=(6.5, 3.4))
    a = fig.subplots()
    x = np.arange(len(e))
    a.bar(x, [err + 1e-17 for _, err in e.values()], label="error with I_(n^(i-1)) (corrected)")
    a.set_yscale("log")
    a.set_xticks(x, [f"(i, j) = {ij}" for ij in e], fontsize=7)
    a.set_ylabel("max |M_ij(GH) - (G ⊗ I) M_ij(H)| [1]")
    a.set_ylim(1e-18, 1.0)
    conformable = sum(ok for ok, _ in e.values())
    a.text(
        0.02,
        0.9,
        f"as printed, I_(n^i): conformable for {conformable} of {len(e)} pairs",
        transform=a.transAxes,
        fontsize=8,
        color="r",
    )
    a.legend(fontsize=7, loc="center right")
    fig.suptitle("ch01 Lemma 1 (1.34): the identity factor's index")
    return save_figure(fig, path)


#: the coefficient of one column of Z^[k] (a product with e factors ε): the block rows (X', ε')
Pattern = Callable[[poly.PolySystem, poly.PolyGains, int, int], tuple[np.ndarray, np.ndarray]]


def _feedback(sys: poly.PolySystem, gains: poly.PolyGains, k: int) -> tuple[np.ndarray, ...]:
    """A_k, B K_k and the error block F_k = A_k - L_k C^[k]."""
    from ...synthesis.kronecker import matrix_power

    A, BK = sys.A[k - 1], sys.B @ gains.K[k - 1]
    return A, BK, A - gains.L[k - 1] @ matrix_power(sys.C, k)


def exact_pattern(
    sys: poly.PolySystem, gains: poly.PolyGains, k: int, e: int
) -> tuple[np.ndarray, np.ndarray]:
    """With U = -K X̂ (1.7) and X^[k] - X̂^[k] of (1.9), (1.10): X' gets A_k - B K_k on X^[k] and
    (-1)^(e+1) B K_k on a column with e >= 1 factors ε; ε' gets (-1)^(e+1) F_k."""
    A, BK, F = _feedback(sys, gains, k)
    if e == 0:
        return A - BK, np.zeros_like(F)
    return (-1) ** (e + 1) * BK, (-1) ** (e + 1) * F


def printed_1_11(
    sys: poly.PolySystem, gains: poly.PolyGains, k: int, e: int
) -> tuple[np.ndarray, np.ndarray]:
    """(1.11) as printed: A_k + B K_k on X^[k] and (-1)^e B K_k elsewhere (U = +K X̂)."""
    A, BK, F = _feedback(sys, gains, k)
    if e == 0:
        return A + BK, np.zeros_like(F)
    return (-1) ** e * BK, (-1) ** (e + 1) * F


def printed_1_32(
    sys: poly.PolySystem, gains: poly.PolyGains, k: int, e: int
) -> tuple[np.ndarray, np.ndarray]:
    """(1.32) as printed, Ā_k = 𝒜_k + ℬ𝒦_k + ℒ_k 𝒞_k with 𝒜_k = [A_k 0 ... 0; 0 A_k ... A_k]:
    ε' gets A_k + (-1)^e L_k C^[k] on every column with e >= 1 factors ε."""
    A, BK, F = _feedback(sys, gains, k)
    if e == 0:
        return A - BK, np.zeros_like(F)
    return (-1) ** (e + 1) * BK, A + (-1) ** e * (A - F)


def augmented_from(
    pattern: Pattern, sys: poly.PolySystem, gains: poly.PolyGains
) -> tuple[np.ndarray, ...]:
    """Ā_k = Σ_c [X' block; ε' block](e_c) S_c over the 2^k columns c of Z^[k], Z = [X; ε],
    S_c the selector of the product z_c1 ⊗ ... ⊗ z_ck."""
    from itertools import product

    from ...synthesis.kronecker import selectors

    Ex, Ee, _ = selectors(sys.n)
    out = []
    for k in (1, 2, 3):
        Ak: Any = 0.0
        for c in product((0, 1), repeat=k):
            S = np.ones((1, 1))
            for factor in reversed(c):
                S = np.kron((Ex, Ee)[factor], S)
            Ak = Ak + np.vstack(pattern(sys, gains, k, sum(c))) @ S
        out.append(Ak)
    return tuple(out)


#: the (1.11) blocks readable in the source (the cubic block is garbled)
READABLE_1_11 = 2


@lru_cache(maxsize=1)
def printed_rates(n: int = 1000, seed: int = 4) -> dict[str, np.ndarray]:
    """On the two-state example's certified loop: per degree k, |Ā_k Z^[k] - 𝔸_k Z^[k]| / max
    |Z'| at ``n`` random Z for (1.11) and (1.32) as printed and for the signs of (1.7), (1.9),
    (1.10); and max Re eig of the linear blocks."""
    from ...synthesis.kronecker import kron_power

    sys = two_state_system(1.5)
    gains, _ = two_state(1.5)
    AA = poly.augmented(sys, gains)
    Zs = np.random.default_rng(seed).normal(size=(n, 2 * sys.n))
    scale = max(float(np.abs(poly.augmented_rate(AA, Z)).max()) for Z in Zs)
    out: dict[str, np.ndarray] = {}
    for name, pattern in (
        ("(1.11)", printed_1_11),
        ("(1.32)", printed_1_32),
        ("exact", exact_pattern),
    ):
        blocks = augmented_from(pattern, sys, gains)
        out[name] = (
            np.array(
                [
                    max(float(np.abs((Bk - Ak) @ kron_power(Z, k)).max()) for Z in Zs)
                    for k, (Bk, Ak) in enumerate(zip(blocks, AA), start=1)
                ]
            )
            / scale
        )
        out[name + " eig"] = np.array([np.linalg.eigvals(blocks[0]).real.max()])
    out["exact eig"] = np.array([np.linalg.eigvals(AA[0]).real.max()])
    return out


def check_sign_1_11(runs: dict[str, Run]) -> Outcome:
    """(1.11) prints A1 + B K1, -B K1 (U = +K X̂) where (1.7) has U = -K X̂ (README#g2)."""
    r = printed_rates()
    err = r["(1.11)"][:READABLE_1_11]
    return Outcome(
        f"at random Z on the certified two-state loop, the printed Ā1, Ā2 give Z' off "
        f"by up to {err.max():.2g} of max |Z'| (k = 1: {err[0]:.2g}, k = 2: "
        f"{err[1]:.2g}); the printed Ā1 has max Re eig {r['(1.11) eig'][0]:+.2f} "
        f"where the loop's is {r['exact eig'][0]:+.2f}; with U = -K X̂ the blocks "
        f"match to {r['exact'].max():.0e}",
        bool(err.max() <= FORM_RTOL),
    )


def check_sign_1_32(runs: dict[str, Run]) -> Outcome:
    """(1.32) prints 𝒜_2, 𝒜_3 with +A_k on every ε column: the minus signs of (1.9), (1.10) on
    the columns with two factors ε are lost (README#g3)."""
    r = printed_rates()
    err = r["(1.32)"]
    return Outcome(
        f"at random Z on the certified two-state loop, the printed Ā_k give Z' off "
        f"by {', '.join(f'k = {k}: {v:.2g}' for k, v in enumerate(err, start=1))} "
        f"of max |Z'| (the printed blocks differ on the columns with two factors ε); with the signs "
        f"of (1.9), (1.10) they match to {r['exact'].max():.0e}",
        bool(err.max() <= FORM_RTOL),
    )


def _signs_bars(printed: str, degrees: int) -> tuple[Figure, Any]:
    """The printed blocks' rate error per degree against those of (1.7), (1.9), (1.10)."""
    r = printed_rates()
    fig = Figure(figsize=(6.5, 4.2))
    a = fig.subplots()
    k = np.arange(1, degrees + 1)
    for i, (name, label) in enumerate(
        ((printed, f"{printed} as printed"), ("exact", "signs of (1.7), (1.9), (1.10)"))
    ):
        a.bar(k + (i - 0.5) * 0.35, r[name][:degrees] + 1e-17, width=0.35, label=label)
    a.axhline(FORM_RTOL, color="r", ls="--", lw=0.8, label=f"criterion {FORM_RTOL:g}")
    a.set_yscale("log")
    a.set_ylim(1e-18, 10.0)
    a.set_xticks(k, [f"Ā{i} Z^[{i}]" for i in k])
    a.set_ylabel("max |printed - Z'| / max |Z'| [1]")
    a.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3)
    return fig, a


def _sign_1_11_figure(runs: dict[str, Run], path: Path) -> Path:
    fig, a = _signs_bars("(1.11)", READABLE_1_11)
    r = printed_rates()
    a.set_title(
        f"max Re eig Ā1: printed {r['(1.11) eig'][0]:+.2f} 1/s, the loop's "
        f"{r['exact eig'][0]:+.2f} 1/s",
        fontsize=8,
    )
    fig.suptitle("ch01 (1.11): the sign of the feedback on the two-state loop (k = 3 garbled)")
    return save_figure(fig, path)


def _sign_1_32_figure(runs: dict[str, Run], path: Path) -> Path:
    fig, _ = _signs_bars("(1.32)", 3)
    fig.suptitle("ch01 (1.32): the lost minus signs on the two-state loop")
    return save_figure(fig, path)


# ------------------------------------------------------------------ the two-state example
@lru_cache(maxsize=1)
def certificates() -> dict[str, float]:
    """The two-step loop's analysis margins: split (1/2, 1/2) with and without slack, (1, 1)
    with slack."""
    gains, _ = two_state(1.5)
    AA = poly.augmented(two_state_system(1.5), gains)
    return {
        "half+slack": poly.analysis(AA).margin,
        "half": poly.analysis(AA, slack=False).margin,
        "book split+slack": poly.analysis(AA, split=(1.0, 1.0)).margin,
    }


def sampled_rate(n: int = 100_000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(||Z||, V'(Z) / ||Z||²) at n random Z, ||Z|| log-uniform on [1e-2, 1e2], with the
    certificate's P."""
    gains, _ = two_state(1.5)
    AA = poly.augmented(two_state_system(1.5), gains)
    P = poly.analysis(AA).values["P"]
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 4))
    r = 10 ** rng.uniform(-2, 2, n)
    Z = d / np.linalg.norm(d, axis=1, keepdims=True) * r[:, None]
    return r, poly.lyapunov_rate(AA, P, Z) / r**2


def check_certificate(runs: dict[str, Run]) -> Outcome:
    c = certificates()
    _, ratio = sampled_rate()
    return Outcome(
        f"t* = {c['half+slack']:.3f} (split 1/2 + slack), {c['half']:.3f} (no slack), "
        f"{c['book split+slack']:.3f} (split 1, 1 + slack); sampled V'/||Z||² <= "
        f"{ratio.max():.3g} on 1e5 points",
        c["half+slack"] <= -0.5 and c["half"] > 0 and c["book split+slack"] > 0 and ratio.max() < 0,
    )


def _norm(run: Run, names: tuple[str, ...]) -> np.ndarray:
    return np.linalg.norm(run.stack("state", list(names)), axis=1)


def check_two_state(runs: dict[str, Run]) -> Outcome:
    run, ol = runs["loop"], runs["open"]
    nx = _norm(run, ("x1", "x2"))
    t_in = settling_time(run.t, nx, 1e-2)
    eps5 = float(np.interp(5.0, run.t, run["signals/eps_norm"]))
    end = ol.stack("state", ["x1", "x2"])[-1]
    return Outcome(
        f"||x|| < 1e-2 from {t_in:.2f} s, ||x(10)|| = {nx[-1]:.1e}, ||ε(5)|| = "
        f"{eps5:.1e}, min x2 = {run['state/x2'].min():.2f}, max |u| = "
        f"{np.abs(run['u/u']).max():.1f}; open loop from (0.3, 0) ends at "
        f"({end[0]:.4f}, {end[1]:.4f})",
        t_in is not None
        and t_in <= 3.5
        and nx[-1] < 1e-6
        and eps5 < 1e-6
        and np.abs(end - EQUILIBRIUM).max() < 1e-3,
    )


# ------------------------------------------------------------------ the power system
def check_model(runs: dict[str, Run]) -> Outcome:
    op, A1 = POWER.operating_point, POWER.polynomial.A[0]
    eig = np.linalg.eigvals(A1)
    pairs = eig[eig.imag > 0]
    zeta = -pairs.real / np.abs(pairs)
    err = np.median(taylor_relative_error(POWER, random_deviations(2000)))
    return Outcome(
        f"δ0 = {np.degrees(op['delta0'][0]):.1f}°, {np.degrees(op['delta0'][1]):.1f}°; "
        f"Ef0 = {op['Ef0'][0]:.3f}, {op['Ef0'][1]:.3f} pu; modes "
        f"{', '.join(f'{f:.2f} Hz (ζ {z:.3f})' for f, z in zip(pairs.imag / 2 / np.pi, zeta))}"
        f", Re(eig) in [{eig.real.min():.2f}, {eig.real.max():.2f}] 1/s; median "
        f"relative error of the cubic model {err:.1e}",
        len(pairs) == 2
        and zeta.max() < 0.07
        and eig.real.max() < -0.15
        and eig.real.min() > -0.5
        and err < 1e-4,
    )


@lru_cache(maxsize=1)
def power_spectra() -> dict[str, np.ndarray]:
    local, _ = power_local(POWER)
    sys = POWER.polynomial
    G = globalise(local)
    AA = poly.augmented(sys, G, POWER.decentralized_model)
    return {
        "A1 - B K1": np.linalg.eigvals(sys.A[0] - sys.B @ G.K[0]),
        "A1^D - L1 C": np.linalg.eigvals(POWER.decentralized_model[0] - G.L[0] @ sys.C),
        "augmented linear part": np.linalg.eigvals(AA[0]),
    }


def check_design(runs: dict[str, Run]) -> Outcome:
    s = {k: float(v.real.max()) for k, v in power_spectra().items()}
    return Outcome(
        "max Re(eig): " + ", ".join(f"{k} {v:.3f}" for k, v in s.items()) + " 1/s",
        s["A1 - B K1"] <= -ALPHA_PS
        and s["A1^D - L1 C"] <= -BETA_PS + 1e-4
        and s["augmented linear part"] < -0.5,
    )


def _settle(run: Run) -> tuple[float | None, float | None]:
    first, second = (settling_time(run.t, run[f"state/d_delta{i}"], BAND) for i in (1, 2))
    return first, second


def _fmt(t: float | None) -> str:
    return "never" if t is None else f"{t:.1f} s"


def check_simulation(runs: dict[str, Run]) -> Outcome:
    ol, sf = runs["open_loop"], runs["sf_poly"]
    parts, ok = [], True
    t_ol = _settle(ol)
    ok &= t_ol[0] is not None and t_ol[0] > 10 and 2.5 <= np.abs(ol["state/d_omega1"]).max() <= 2.8
    parts.append(f"open loop |Δδ| < {BAND} rad from {_fmt(t_ol[0])} / {_fmt(t_ol[1])}")
    t_sf = _settle(sf)
    ok &= all(t is not None and t <= 3.5 for t in t_sf)
    parts.append(f"SF-poly {_fmt(t_sf[0])} / {_fmt(t_sf[1])}")
    for key in ("obs_lin", "obs_poly"):
        run = runs[key]
        t = _settle(run)
        eps = settling_time(run.t, run["signals/eps_norm"], 0.02)
        umax = max(np.abs(run["u/u1"]).max(), np.abs(run["u/u2"]).max())
        xend = np.abs(run.stack("state", list(STATE_NAMES))[-1]).max()
        ok &= (
            all(s is not None and s <= 5 for s in t)
            and eps is not None
            and eps <= 6
            and umax < 6
            and xend < 1e-3
        )
        parts.append(
            f"{key} {_fmt(t[0])} / {_fmt(t[1])}, ||ε|| < 0.02 from {_fmt(eps)}, "
            f"max |u| {umax:.2f} pu, ||X(10)||∞ {xend:.1e}"
        )
    return Outcome("; ".join(parts), bool(ok))


def _final(run: Run) -> float:
    """||X(end)||∞ (inf for a run stopped by the divergence bound)."""
    if run.diverged_at is not None:
        return np.inf
    return float(np.abs(run.stack("state", list(STATE_NAMES))[-1]).max())


def check_large(runs: dict[str, Run]) -> Outcome:
    f = {k: _final(r) for k, r in runs.items()}
    text = "; ".join(f"{k}: ||X(15)||∞ = {v:.1e}" for k, v in f.items())
    ok = (
        f["0.8 obs_lin"] < 1e-3
        and f["0.8 obs_poly"] < 1e-3
        and f["0.8 sf_lin"] > 1
        and f["1.0 obs_lin"] < 1e-3
        and f["1.0 obs_poly"] > 1
    )
    return Outcome(text, ok)


# ------------------------------------------------------------------ figures
def _margins_figure(system: str, title: str) -> Draw:
    def draw(runs: dict[str, Run], path: Path) -> Path:
        m = margins(system)
        fig = Figure(figsize=(7, 3.4))
        a = fig.subplots()
        labels = [f"{'Gram slack' if s else 'as printed'}\n{g} gains" for s, g in m]
        values = [r.margin for r in m.values()]
        bars = a.bar(
            range(len(values)), values, color=["tab:red" if v >= 0 else "tab:green" for v in values]
        )
        a.bar_label(bars, [f"t* = {v:.3f}" for v in values], fontsize=7)
        a.axhline(0, color="k", lw=0.8, label="feasibility threshold t* = 0")
        a.set_xticks(range(len(values)), labels, fontsize=7)
        a.set_ylabel("LMI margin t* (< 0: feasible)")
        a.legend(fontsize=7)
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return draw


def _gains_figure(runs: dict[str, Run], path: Path) -> Path:
    m = margins("stable")
    fig = Figure(figsize=(8, 3.4))
    a, b = fig.subplots(1, 2)
    for s, label in ((False, "as printed"), (True, "Gram slack")):
        r = m[(s, "free")]
        a.bar(
            [f"{label}\n{k}{i}" for k in "KL" for i in (1, 2, 3)],
            [float(np.abs(r.values[f"{k}{i}"]).max()) + 1e-16 for k in "KL" for i in (1, 2, 3)],
            label=label,
            alpha=0.7,
        )
    a.set_yscale("log")
    a.axhline(1e-6, color="r", lw=0.8, label="1e-6")
    a.tick_params(axis="x", labelsize=5, rotation=90)
    a.set_ylabel("max |entry| of the returned gain\n(exact 0 drawn at 1e-16)", fontsize=8)
    a.legend(fontsize=6)
    gaps = [abs(m[(s, "free")].margin - m[(s, "zero")].margin) + 1e-16 for s in (False, True)]
    b.bar(["as printed", "Gram slack"], gaps, color="tab:gray", label="|t*(free) - t*(K=L=0)|")
    b.set_yscale("log")
    b.axhline(1e-4, color="r", lw=0.8, label="1e-4")
    b.set_ylabel("margin difference")
    b.legend(fontsize=6)
    fig.suptitle(
        "ch01 Theorem 1 on the stable two-state example: the gains are irrelevant", fontsize=9
    )
    return save_figure(fig, path)


def _gram_figure(runs: dict[str, Run], path: Path) -> Path:
    d = gram_draws()
    fig = Figure(figsize=(8, 3.6))
    a = fig.subplots()
    for k, row in enumerate(d):
        a.plot(range(12), np.abs(row) + 1e-18, "o", ms=5, alpha=0.7, label=f"draw {k + 1}")
    a.set_yscale("log")
    a.set_ylim(1e-19, None)
    a.axhline(1e-17, color="r", lw=0.8, label="exactly 0 (drawn at 1e-18)")
    a.set_xticks(range(12), [f"{n}²" for n in Z_NAMES], rotation=60, fontsize=7)
    a.set_ylabel("|diagonal of the quartic Gram block|")
    a.legend(fontsize=7)
    fig.suptitle(
        "ch01 power system: zeros on the quartic Gram diagonal make (1.43) infeasible", fontsize=9
    )
    return save_figure(fig, path)


def _certificate_figure(runs: dict[str, Run], path: Path) -> Path:
    r, ratio = sampled_rate(20_000)
    run = runs["loop"]
    fig = Figure(figsize=(9, 3.6))
    a, b = fig.subplots(1, 2)
    a.semilogx(r, ratio, ".", ms=1, alpha=0.4, label="V'(Z) / ||Z||², random Z")
    a.axhline(0, color="r", lw=0.8, label="0")
    a.set_xlabel("||Z||")
    a.set_ylabel("V' / ||Z||² [1/s]")
    a.legend(fontsize=7)
    b.semilogy(run.t, run["signals/V"], label="V(Z(t)) along the S-2D run")
    b.set_xlabel("t [s]")
    b.set_ylabel("V = Z^T P Z")
    b.legend(fontsize=7)
    c = certificates()
    fig.suptitle(
        f"ch01 two-step certificate: t* = {c['half+slack']:.2f} (split 1/2 + slack), "
        f"{c['half']:.2f} without slack",
        fontsize=9,
    )
    return save_figure(fig, path)


def _two_state_figure(runs: dict[str, Run], path: Path) -> Path:
    run, ol = runs["loop"], runs["open"]
    x_hat = run["signals/obs.x_hat"]
    fig = Figure(figsize=(9, 6))
    a, b, c = fig.subplots(3, 1, sharex=True)
    for i, n in enumerate(("x1", "x2")):
        (line,) = a.plot(run.t, run[f"state/{n}"], label=n)
        a.plot(run.t, x_hat[:, i], "--", color=line.get_color(), label=f"{n} estimate")
    a.set_ylabel("state")
    a.legend(fontsize=7, ncol=4)
    b.semilogy(
        run.t, np.linalg.norm(run.stack("state", ["x1", "x2"]), axis=1) + 1e-16, label="||x||"
    )
    b.semilogy(run.t, run["signals/eps_norm"] + 1e-16, label="||ε||")
    b.axhline(1e-2, color="k", ls=":", lw=0.8, label="1e-2")
    b.axvline(3.5, color="r", lw=0.8, label="3.5 s")
    b.set_ylabel("norm")
    b.legend(fontsize=7, ncol=4)
    for n in ("x1", "x2"):
        c.plot(ol.t, ol[f"state/{n}"], label=f"open loop {n} from (0.3, 0)")
    for v in EQUILIBRIUM:
        c.axhline(v, color="k", ls=":", lw=0.8)
    c.set_ylabel("state")
    c.set_xlabel("t [s]")
    c.legend(fontsize=7)
    fig.suptitle(
        "ch01 two-state example, a = 1.5: two-step observer-based loop (solid x, dashed "
        "x̂) and the open loop settling on (1.3213, 0.1533)",
        fontsize=9,
    )
    return save_figure(fig, path)


def _model_figure(runs: dict[str, Run], path: Path) -> Path:
    eig = np.linalg.eigvals(POWER.polynomial.A[0])
    err = taylor_relative_error(POWER, random_deviations(2000))
    fig = Figure(figsize=(9, 3.6))
    a, b = fig.subplots(1, 2)
    a.plot(eig.real, eig.imag / (2 * np.pi), "x", ms=8, label="eig(A1)")
    a.axvspan(-0.5, -0.15, color="0.9", label="Re in [-0.5, -0.15]")
    a.set_xlabel("Re [1/s]")
    a.set_ylabel("Im / 2π [Hz]")
    a.legend(fontsize=7)
    b.hist(np.log10(err), bins=40, label="2000 random deviations")
    b.axvline(-4, color="r", lw=0.8, label="median bound 1e-4")
    b.set_xlabel("log10 ||f_poly - f|| / ||f||")
    b.set_ylabel("count")
    b.legend(fontsize=7)
    fig.suptitle(
        "ch01 rebuilt three-machine model: linearisation and cubic Taylor model", fontsize=9
    )
    return save_figure(fig, path)


def _design_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 3.8))
    a = fig.subplots()
    for (k, v), m in zip(power_spectra().items(), "os^"):
        a.plot(v.real, v.imag, m, ms=6, fillstyle="none", label=k)
    a.axvline(-ALPHA_PS, color="tab:blue", ls=":", lw=0.8, label=f"-α = {-ALPHA_PS}")
    a.axvline(-BETA_PS, color="tab:orange", ls=":", lw=0.8, label=f"-β = {-BETA_PS}")
    a.set_xscale("symlog", linthresh=1)
    a.set_xlabel("Re [1/s]")
    a.set_ylabel("Im [1/s]")
    a.legend(fontsize=7)
    fig.suptitle("ch01 decentralised two-step design: closed-loop spectra", fontsize=9)
    return save_figure(fig, path)


def _simulation_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(10, 9))
    axes = fig.subplots(4, 2, sharex=True)
    for col, i in enumerate((1, 2)):
        for row, n in enumerate((f"d_delta{i}", f"d_omega{i}", f"d_Eq{i}", f"u{i}")):
            a = axes[row, col]
            p = f"u/{n}" if n.startswith("u") else f"state/{n}"
            for key, run in runs.items():
                a.plot(run.t, run[p], lw=0.8, label=key)
            if row == 0:
                a.axhspan(-BAND, BAND, color="0.85", label=f"±{BAND} rad")
            a.set_ylabel(axis_label(runs["obs_poly"], p), fontsize=8)
            a.legend(fontsize=6, ncol=2)
        axes[0, col].set_title(f"machine {i}", fontsize=8)
        axes[-1, col].set_xlabel("t [s]")
        axes[-1, col].set_xlim(0, 15)
    fig.suptitle("ch01 three-machine system (rebuilt) from kicks (0.4, -0.3) rad", fontsize=9)
    return save_figure(fig, path)


def _large_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(9, 4))
    axes = fig.subplots(1, 2, sharey=True)
    for a, s in zip(axes, ("0.8", "1.0")):
        for key, run in runs.items():
            if key.startswith(s):
                X = run.stack("state", list(STATE_NAMES))
                a.semilogy(run.t, np.abs(X).max(axis=1) + 1e-16, lw=0.8, label=key[4:])
        a.axhline(1e-3, color="k", ls=":", lw=0.8, label="1e-3")
        a.set_title(f"s = {s}", fontsize=8)
        a.set_xlabel("t [s]")
        a.legend(fontsize=7)
    axes[0].set_ylabel("||X||∞ [mixed units]")
    fig.suptitle(
        "ch01 large kicks s (1, 0, 0, -0.75, 0, 0): the polynomial terms give no global benefit",
        fontsize=9,
    )
    return save_figure(fig, path)


describe(
    "ch01",
    "The source stops right after Theorem 1 (Section 2.3): the illustrative example, "
    "the interconnected theory, the three-machine power system with its data and every "
    "figure and table are lost. The example, the power-system model (a classical "
    "flux-decay benchmark as recalled, operating point chosen here) and the two-step "
    "design are this project's reconstruction (README#g1); rows about them are "
    "`reconstructed`. Theorem 1's LMI (1.43) is implemented as printed and checked.",
)
for claim in (
    Claim(
        "1.43-scalar",
        THEOREM1 + "; checked on x' = -x - x³",
        "“The equilibrium (Z = 0) of augmented system (1.12) is globally asymptotically "
        "stabilizable if there exist ... a symmetric positive definite matrix P, a control "
        "gain matrix K, an observation gain matrix L, and reals δk > 0 and δl > 0. such "
        "that” (1.43)",
        (),
        check_scalar,
        _margins_figure(
            "scalar",
            "ch01 Theorem 1 on x' = -x - x³: the fixed quartic Gram block makes (1.43) infeasible",
        ),
        note="The quartic block of (1.43) is a fixed Gram matrix; for this trivially stable "
        "plant its (xε, ε²) minor is indefinite for every P (README#g10).",
        where="Theorem 1, (1.43)",
        criterion="(1.43) feasible (margin t* < 0) on a globally stable plant",
    ),
    Claim(
        "1.43-gains",
        THEOREM1 + "; the gains it returns",
        "“with Kδ = δk−1 K and Lδ = δl−1 L” (the gains returned are K = δk Kδ and L = δl Lδ)",
        (),
        check_gains,
        _gains_figure,
        note="Young's inequality adds only positive semidefinite terms: (1.43) implies the "
        "same condition with K = L = 0, and the solver returns zero gains (README#g9).",
        where="Theorem 1, (1.43)",
        criterion="the returned gains are nonzero (max |K_k|, |L_k| > 1e-6) and fixing K = L "
        "= 0 changes the margin by more than 1e-4",
    ),
    Claim(
        "1.43-unstable",
        THEOREM1 + "; on an open-loop unstable plant",
        "“is globally asymptotically "
        "stabilizable if there exist ... a control gain matrix K, an observation gain matrix "
        "L” (Theorem 1, for any plant of the form (1.12))",
        (),
        check_unstable,
        _margins_figure(
            "unstable",
            "ch01 Theorem 1 on the unstable two-state example "
            "(a = 1.5): infeasible with or without slack",
        ),
        where="Theorem 1, (1.43)",
        criterion="(1.43) feasible (t* < 0) with or without the Gram slack",
    ),
    Claim(
        "1.11-sign",
        "the augmented system (1.11) is the closed loop of (1.4), (1.5), (1.7)",
        "“A1 + BK1 0 −BK1 A1 − L1 C” ... “A2 + BK2 0 −BK2 A2 − L2 C[2]” (Ā1, Ā2 of (1.11))",
        (),
        check_sign_1_11,
        _sign_1_11_figure,
        where="(1.11)",
        criterion=f"the printed Ā1, Ā2 give Z' to {FORM_RTOL:g} of max |Z'| at random Z (the "
        f"two-state example's certified loop)",
        note="A book erratum: (1.11) has the sign of U = +K X̂, (1.7) and (1.32) that of U = "
        "-K X̂; the project follows (1.7) (README#g2).",
    ),
    Claim(
        "1.32-signs",
        "(1.32) develops Ā1, Ā2, Ā3 of (1.11)",
        "“A2 0 0 0 0 , K2 = −K2 K2 K2 −K2 , L2 = , A2 = L2 0 A2 A2 A2” ... “A3 = 0 A3 A3 "
        "A3 A3 A3 A3 A3” (𝒜2, 𝒜3 of (1.32), as extracted)",
        (),
        check_sign_1_32,
        _sign_1_32_figure,
        where="(1.32)",
        criterion=f"the printed Ā_k = 𝒜_k + ℬ𝒦_k + ℒ_k 𝒞_k give Z' to {FORM_RTOL:g} of max "
        f"|Z'| at random Z (the two-state example's certified loop)",
        note="A book erratum: 𝒜_k loses the minus signs of (1.9), (1.10) on the columns with "
        "two factors ε; 𝒦_k and 𝒞_k keep them; the project uses them (README#g3).",
    ),
    Claim(
        "1.27-split",
        "the matrix inequality (1.22)-(1.27) is V' written as a quadratic form",
        "“(1.27) A1 M2,1 (A2 )” ... “M1,2 (A2 ) M2,2 (A3 )” (𝓜 with all of A2 in both "
        "off-diagonal blocks)",
        (),
        check_split,
        _split_figure,
        where="(1.22)-(1.27)",
        criterion=f"the printed form equals V' = 2 Zᵀ P Z' to {FORM_RTOL:g} of max |V'| at "
        f"random Z (the two-state example's certified loop)",
        note="A book erratum: the quadratic term is counted twice; Theorem 1 here keeps the "
        "printed split, the certificates use (1/2, 1/2) (README#g4).",
    ),
    Claim(
        "1.34-lemma1",
        "Lemma 1 (1.34) holds as printed",
        "“Let G ∈ Rn×m and H ∈ Rm×n , we have Mij (G.H) = (G ⊗ Ini )Mij (H)”",
        (),
        check_lemma1,
        _lemma1_figure,
        where="Lemma 1, (1.34)",
        criterion="(G ⊗ I_(n^i)) M_ij(H) is defined and equals M_ij(G H) for every checked (i, j)",
        note="A book erratum: the factor is I_(n^(i-1)); with it the lemma holds to machine "
        "precision, and the project uses it (README#g8).",
    ),
    Claim(
        "1.43-power",
        "Section 3-4 (lost): decentralised observer-based control of the power system from the LMI",
        "“globally asymptotically stabilizable” (Theorem 1)",
        (),
        check_power_lmi,
        _gram_figure,
        note="Δω enters no nonlinear term and is not measured (nor is ΔE'), so the quartic "
        "Gram diagonal at those error squares is 0 for any P and any gains (README#g11). "
        "The verdict rests on this reconstruction's measured outputs (the rotor angles "
        "only, README#g16); other output choices are not checked here. "
        "The full 714 x 714 LMI is not solved: CLARABEL fails on it (chordal "
        "decomposition panic, or about 520 GB without it); the structural check "
        "replaces it.",
        where="Theorem 1; Sections 3-4 (lost)",
        criterion="no square of the quartic Gram diagonal identically 0 (a necessary "
        "condition of (1.43))",
    ),
    Claim(
        "2d-certificate",
        "this project's two-step design on the two-state example (a = 1.5) is certified",
        None,
        (("loop", S2D),),
        check_certificate,
        _certificate_figure,
        reconstructed=True,
        note="Certificate of this project (Gram slack, exact split 1/2), not in the book "
        "(README#two-step).",
        where="not in the book (README#two-step)",
        criterion="t* <= -0.5 with split 1/2 and slack, > 0 without slack and with the book's "
        "split, and sampled V'/||Z||² < 0",
    ),
    Claim(
        "2d-loop",
        "the two-state example's observer-based loop converges; its open loop "
        "settles on a nonzero equilibrium",
        None,
        (("loop", S2D), ("open", S2D_OPEN)),
        check_two_state,
        _two_state_figure,
        reconstructed=True,
        where="not in the book (the example is lost)",
        criterion="||x|| < 1e-2 from 3.5 s, ||x(10)|| < 1e-6, ||ε(5)|| < 1e-6; open loop within "
        "1e-3 of (1.3213, 0.1533)",
    ),
    Claim(
        "ps-model",
        "Section 4.1-4.2 (lost): the three-machine model and its polynomial model",
        None,
        (),
        check_model,
        _model_figure,
        reconstructed=True,
        note="Substitute data (README#g1).",
        where="Sections 4.1-4.2 (lost)",
        criterion="two lightly damped electromechanical modes (ζ < 0.07), every mode in Re "
        "[-0.5, -0.15]; cubic model error median < 1e-4 at deviations (0.05 rad, "
        "0.25 rad/s, 0.01 pu)",
    ),
    Claim(
        "ps-design",
        "the decentralised two-step gains (α = 0.5, β = 2)",
        None,
        (),
        check_design,
        _design_figure,
        reconstructed=True,
        where="Section 4 (lost)",
        criterion="max Re eig(A1 - B K1) <= -α, of (A1^D - L1 C) <= -β, of the augmented "
        "linear part < -0.5",
    ),
    Claim(
        "ps-sim",
        "the observer-based design performs on the three-machine power system (no number survives)",
        "“Simulation studies on three machine power systems demonstrate "
        "the potential performances of the design approach”",
        tuple(PS.items()),
        check_simulation,
        _simulation_figure,
        reconstructed=True,
        where="Preface (chapter 1 summary)",
        criterion="open loop still outside 0.01 rad after 10 s with max |Δω1| in 2.5-2.8 "
        "rad/s; SF-poly inside from 3.5 s; both observer-based loops inside from 5 "
        "s, ||ε|| < 0.02 from 6 s, max |u| < 6 pu, ||X(10)||∞ < 1e-3",
    ),
    Claim(
        "ps-large",
        "Section 4 discussion (lost): large kicks, polynomial against linear terms",
        None,
        tuple((f"{s} {c}", sc) for (s, c), sc in LARGE.items()),
        check_large,
        _large_figure,
        reconstructed=True,
        note="The cancelling cubic terms of the truncated model hurt far from the operating point.",
        where="Section 4 (lost)",
        criterion="at s = 0.8 both observer-based loops end with ||X(15)||∞ < 1e-3 and linear "
        "state feedback loses synchronism (> 1); at s = 1.0 obs_lin converges and "
        "obs_poly does not",
    ),
):
    declare("ch01", claim)
