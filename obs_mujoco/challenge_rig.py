"""Challenges applied to a built scenario: checked against its signals, inputs and parameters
(one line naming what does not apply and listing what does), added to its sensors and
actuators, its MuJoCo model scaled, and what was applied recorded as ground truth."""

from __future__ import annotations

import fnmatch
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import partial
from typing import Any

import mujoco
import numpy as np

from .challenge_stages import AddedNoise, Delay, Dropout, Limit, Quantize, Stage
from .challenges import KINDS, SIGNAL_UNIT, BuildChallenges, Challenge, PhysicalParameter
from .errors import ModelError, ScenarioError
from .plants.base import check_period
from .plants.mujoco_plant import MujocoPlant, Perturbation
from .plants.ode import OdePlant
from .plants.parameters import Scaled, model_parameters
from .rig import Rig, Setup
from .signals import Stuck


@dataclass(frozen=True)
class Offer:
    """A kind of challenge a scenario accepts: its pattern, the names it takes there (none
    for a fixed key), its unit, bounds and doc (``show`` lists them)."""

    pattern: str
    names: tuple[str, ...]
    unit: str
    bounds: str
    doc: str


def parameters_of(
    setup: Setup, declared: tuple[PhysicalParameter, ...]
) -> dict[str, tuple[str, str]]:
    """The physical parameters a built scenario exposes, name -> (unit, doc): a MuJoCo plant's
    by MJCF name, an ODE plant's as its chapter declares them."""
    plant = setup.rig.plant
    if isinstance(plant, MujocoPlant):
        return {n: (p.unit, p.doc) for n, p in model_parameters(plant.model).items()}
    return {p.name: (p.unit, p.doc) for p in declared}


def offers(setup: Setup, declared: tuple[PhysicalParameter, ...], fixed_rate: bool) -> list[Offer]:
    """Every kind of challenge the built scenario accepts, with the names it takes."""
    spec = setup.rig.plant.spec
    names = {
        "<signal>": spec.y.names,
        "<input>": spec.u.names,
        "<name>": tuple(parameters_of(setup, declared)),
    }
    out = []
    for kind in KINDS:
        tail = kind.pattern.partition(".")[2]
        taken = names.get(tail, ())
        if _refusal(kind.pattern, setup, fixed_rate) is not None or (tail in names and not taken):
            continue
        unit = {SIGNAL_UNIT: "the signal's", "time": setup.view.time_unit}.get(kind.unit, kind.unit)
        out.append(Offer(kind.pattern, taken, unit, kind.bounds(), kind.doc))
    return out


def _refusal(pattern: str, setup: Setup, fixed_rate: bool) -> str | None:
    """Why a kind of challenge does not apply to the scenario (None: it does)."""
    rig, plant = setup.rig, setup.rig.plant
    if pattern == "noise.scale" and rig.sensors.noise is None:
        return "the scenario has no sensor noise of its own: give noise.<signal>=std"
    if pattern == "limit.scale" and rig.actuators.saturation is None:
        return "the scenario has no actuator bounds: give limit.<input>=value"
    if pattern == "delay.compute" and not isinstance(plant, MujocoPlant):
        return "only a MuJoCo plant has physics substeps"
    if pattern == "rate.scale" and fixed_rate:
        return (
            "its control period is fixed by its model (a discrete-time model, or designs "
            "discretised at the book's period)"
        )
    return None


def apply_challenges(
    setup: Setup, build: BuildChallenges, scenario: str, declared: tuple[PhysicalParameter, ...]
) -> dict[str, Any]:
    """Apply ``build``'s challenges to the built ``setup``; returns what run.json records."""
    rig = setup.rig
    for c in build.challenges:
        why = _refusal(c.kind.pattern, setup, not build.period_scaled)
        if why is not None:
            raise ScenarioError(f"challenge '{c.key}' does not apply to {scenario}: {why}")
    _check_targets(setup, build.challenges, scenario, declared)
    _check_period(setup, build, scenario)
    _sensors(rig, build.challenges)
    _actuators(rig, build.challenges)
    plant = rig.plant
    compute = next((c for c in build.challenges if c.key == "delay.compute"), None)
    if compute is not None and isinstance(plant, MujocoPlant):
        _check_compute(plant, rig.Ts, compute, scenario)
        plant.compute_delay = int(compute.value)
    perturbed = dict(build.applied)
    if isinstance(plant, MujocoPlant):
        perturbed |= _scale_model(plant, build.params())
    _record(rig, build.challenges)
    shown = [c.key for c in build.challenges if not c.constant and c.kind.pattern != "param.<name>"]
    for name, by in matches(perturbed, build.params()).items():
        rig.truth[f"param.{name}"] = partial(level_product, by)
        rig.truth_units[f"param.{name}"] = "x"
        if not all(c.constant for c in by):
            shown.append(f"param.{name}")
    if shown:  # what follows a schedule, drawn in one panel of the run's figure
        overlay = ("scheduled challenges", tuple(f"signals/truth.{k}" for k in shown))
        setup.view.overlays = (*setup.view.overlays, overlay)
    rig.sensors.bind(plant.spec.y)
    rig.actuators.bind(plant.spec.u)
    return {"applied": {c.key: c.text for c in build.challenges}, "parameters": perturbed}


def _check_targets(
    setup: Setup,
    challenges: tuple[Challenge, ...],
    scenario: str,
    declared: tuple[PhysicalParameter, ...],
) -> None:
    spec = setup.rig.plant.spec
    params = parameters_of(setup, declared)
    for c in challenges:
        tail = c.kind.pattern.partition(".")[2]
        if tail == "<signal>" and c.target not in spec.y.names:
            raise ScenarioError(
                f"challenge '{c.key}': {scenario} measures no signal '{c.target}'",
                list(spec.y.names),
                given=c.target,
            )
        if tail == "<input>" and c.target not in spec.u.names:
            raise ScenarioError(
                f"challenge '{c.key}': {scenario} has no input '{c.target}'",
                list(spec.u.names),
                given=c.target,
            )
        if tail == "<name>" and not any(fnmatch.fnmatchcase(n, c.target) for n in params):
            raise ScenarioError(
                f"challenge '{c.key}': {scenario} has no physical parameter "
                f"'{c.target}'" + ("" if params else " (it declares none)"),
                sorted(params),
                given=c.target,
                where=f"obs-mujoco show {scenario}",
            )


def _check_period(setup: Setup, build: BuildChallenges, scenario: str) -> None:
    """Under rate.scale: the new period a whole number of the plant's steps, and the
    controller's context built for it."""
    rate = build.get("rate.scale")
    if rate is None:
        return
    rig, plant = setup.rig, setup.rig.plant
    step = (
        plant.model.opt.timestep
        if isinstance(plant, MujocoPlant)
        else plant.step
        if isinstance(plant, OdePlant) and plant.method == "rk4"
        else None
    )
    if step is not None:
        try:
            check_period(rig.Ts, step, "the plant's step")
        except ModelError as exc:
            raise ScenarioError(
                f"challenge 'rate.scale={rate.text}' on {scenario}: {exc}"
            ) from None
    ctx_Ts = getattr(setup.context, "Ts", rig.Ts)
    if abs(ctx_Ts - rig.Ts) > 1e-12 * rig.Ts:
        raise ScenarioError(
            f"{scenario}: the controller's context has Ts={ctx_Ts:g}, the rig {rig.Ts:g} "
            f"under rate.scale (the builder must use control_period once)"
        )


def _check_compute(plant: MujocoPlant, Ts: float, c: Challenge, scenario: str) -> None:
    n = check_period(Ts, plant.model.opt.timestep, "physics_dt")
    if c.value >= n:
        raise ScenarioError(
            f"challenge '{c.key}={c.text}' on {scenario}: a control period has {n} physics "
            f"substep{'s' if n > 1 else ''}; the delay must leave at least one (set a smaller "
            f"physics step)"
        )


def _stages(challenges: tuple[Challenge, ...], patterns: tuple[str, ...]) -> list[Challenge]:
    """The challenges of ``patterns``, in the vocabulary's order."""
    order = {k.pattern: i for i, k in enumerate(KINDS)}
    return sorted(
        (c for c in challenges if c.kind.pattern in patterns), key=lambda c: order[c.kind.pattern]
    )


def _sensors(rig: Rig, challenges: tuple[Challenge, ...]) -> None:
    sensors = rig.sensors
    make: dict[str, Callable[[Challenge], Stage]] = {
        "noise.<signal>": AddedNoise,
        "quantize.<signal>": Quantize,
        "dropout.p": Dropout,
        "delay.observation": Delay,
    }
    for c in challenges:
        if c.key == "noise.scale":
            sensors.noise_gain = c.level
        if c.kind.pattern == "stuck.<signal>":
            sensors.faults = [*sensors.faults, Stuck(c.target, c.value)]
    for c in _stages(challenges, tuple(make)):
        sensors.stages[c.key] = make[c.kind.pattern](c)


def _actuators(rig: Rig, challenges: tuple[Challenge, ...]) -> None:
    actuators, n = rig.actuators, len(rig.plant.spec.u)
    delay = next((c for c in challenges if c.key == "delay.action"), None)
    if delay is not None:
        actuators.stages[delay.key] = Delay(delay)
    scale = next((c for c in challenges if c.key == "limit.scale"), None)
    inputs = tuple(c for c in challenges if c.kind.pattern == "limit.<input>")
    if scale is None and not inputs:
        return
    sat = actuators.saturation
    lower = np.full(n, -np.inf) if sat is None else np.broadcast_to(sat.lower, (n,)).astype(float)
    upper = np.full(n, np.inf) if sat is None else np.broadcast_to(sat.upper, (n,)).astype(float)
    actuators.saturation = None  # the limit stage holds the scenario's bounds, scaled
    actuators.stages["limit"] = Limit(lower, upper, scale, inputs)


class _Scheduled(Perturbation):
    """A MuJoCo model's parameters following their challenges' schedules (before every
    substep); it adds no force and reports no truth of its own (the rig records the levels)."""

    adds_force = False

    def __init__(self, scaled: Scaled, levels: Callable[[float], list[float]]) -> None:
        self.scaled, self.levels = scaled, levels

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, t: float) -> None:
        self.scaled.set(self.levels(t))

    def truth(self, t: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> dict[str, np.ndarray]:
        return {}


def matches(names: Iterable[str], challenges: list[Challenge]) -> dict[str, tuple[Challenge, ...]]:
    """The parameters among ``names`` some ``param.<glob>`` challenge matches, with those that
    do."""
    out = {}
    for name in names:
        by = tuple(c for c in challenges if fnmatch.fnmatchcase(name, c.target))
        if by:
            out[name] = by
    return out


def level_product(by: tuple[Challenge, ...], t: float) -> float:
    """A parameter's scale at t: the product of the levels of the challenges matching it."""
    return float(np.prod([c.level(t) for c in by]))


def _scale_model(plant: MujocoPlant, challenges: list[Challenge]) -> dict[str, dict[str, Any]]:
    """Scale the plant's model parameters each challenge matches (the product where several
    match one); constant ones once, scheduled ones before every substep."""
    if not challenges:
        return {}
    catalogue = model_parameters(plant.model)
    matched = [(catalogue[n], by) for n, by in matches(catalogue, challenges).items()]
    scaled = Scaled(plant.model, [p for p, _ in matched])

    def levels(t: float) -> list[float]:
        return [level_product(by, t) for _, by in matched]

    full = [float(np.prod([c.value for c in by])) for _, by in matched]
    if all(c.constant for c in challenges):
        scaled.set(full)
        mujoco.mj_forward(plant.model, plant.data)
    else:
        plant.add_perturbation(_Scheduled(scaled, levels))
    return {
        p.name: {"nominal": nominal.tolist(), "plant": (nominal * k).tolist(), "unit": p.unit}
        for (p, _), nominal, k in zip(matched, scaled.nominal, full, strict=True)
    }


def _frozen(t: float, t0: float) -> float:
    """1 once a sensor stuck at t0 is frozen."""
    return float(t >= t0)


def _lost(dropout: Dropout, Ts: float, i: int, t: float) -> float:
    """1 where the dropout lost measurement i at the sample of time t."""
    return float(dropout.lost[int(round(t / Ts))][i])


def _record(rig: Rig, challenges: tuple[Challenge, ...]) -> None:
    """Each challenge's level at every sample as ``truth.<key>`` (a stuck sensor: 1 once
    frozen; a parameter's scale per parameter, ``truth.param.<name>``), and the dropout's lost
    samples as ``truth.dropout.<signal>``."""
    spec = rig.plant.spec
    units = dict(zip(spec.y.names, spec.y.units)) | dict(zip(spec.u.names, spec.u.units))
    for c in challenges:
        if c.kind.pattern == "param.<name>":
            continue  # recorded per parameter (apply_challenges)
        if c.kind.pattern == "stuck.<signal>":
            rig.truth[c.key] = partial(_frozen, t0=c.value)
            rig.truth_units[c.key] = "flag"
            continue
        rig.truth[c.key] = c.level
        unit = c.kind.unit
        rig.truth_units[c.key] = units.get(c.target, "") if unit == SIGNAL_UNIT else unit
    dropout = rig.sensors.stages.get("dropout.p")
    if isinstance(dropout, Dropout):
        Ts = rig.Ts
        for i, name in enumerate(spec.y.names):
            key = f"dropout.{name}"
            rig.truth[key] = partial(_lost, dropout, Ts, i)
            rig.truth_units[key] = "flag"
