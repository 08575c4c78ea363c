"""What a campaign varies: ``--vary`` specifications parsed into grid axes and random draws.

* ``name=start:stop:num`` - ``num`` evenly spaced values from ``start`` to ``stop`` (inclusive);
* ``name=v1,v2,...``      - the listed values (a single value is a one-point axis);
* ``name~normal(mu,sd)``  - a normal draw per sample;
* ``name~uniform(a,b)``   - a uniform draw on [a, b] per sample.

Grid axes combine as a Cartesian product; draws are made jointly, ``samples`` of them, from one
generator seeded by the campaign's seed, so the same command gives the same points.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import ScenarioError

#: the most points one campaign may have (grid combinations x draws x seeds)
MAX_CAMPAIGN_POINTS = 20_000

_DRAW = re.compile(r"^(normal|uniform)\(\s*([^,()]+)\s*,\s*([^,()]+)\s*\)$")


@dataclass(frozen=True)
class Axis:
    """A grid axis: the values of one setting (strings are parsed by the setting)."""

    name: str
    values: tuple[Any, ...]


@dataclass(frozen=True)
class Draw:
    """A random setting: ``normal`` (mu, sd) or ``uniform`` (a, b)."""

    name: str
    law: str
    a: float
    b: float

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.law == "normal":
            return rng.normal(self.a, self.b, n)
        return rng.uniform(self.a, self.b, n)


def _number(text: str, spec: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ScenarioError(f"--vary '{spec}': '{text}' is not a number") from None


def parse(spec: str) -> Axis | Draw:
    """One ``--vary`` specification (see the module doc); a malformed one raises
    :class:`ScenarioError` naming it."""
    if "~" in spec and ("=" not in spec or spec.index("~") < spec.index("=")):
        name, _, law = spec.partition("~")
        m = _DRAW.match(law.strip())
        if not name.strip() or m is None:
            raise ScenarioError(
                f"--vary '{spec}': expected name~normal(mu,sd) or name~uniform(a,b)"
            )
        a, b = _number(m.group(2), spec), _number(m.group(3), spec)
        if not (np.isfinite(a) and np.isfinite(b)):
            raise ScenarioError(
                f"--vary '{spec}': the parameters of {m.group(1)}() must be finite numbers"
            )
        if m.group(1) == "normal" and b < 0:
            raise ScenarioError(f"--vary '{spec}': the standard deviation must be >= 0")
        if m.group(1) == "uniform" and b < a:
            raise ScenarioError(f"--vary '{spec}': uniform(a,b) needs a <= b")
        return Draw(name.strip(), m.group(1), a, b)
    name, eq, rest = spec.partition("=")
    if not eq or not name.strip() or not rest.strip():
        raise ScenarioError(
            f"--vary '{spec}': expected name=start:stop:num, name=v1,v2,... "
            f"or name~normal(mu,sd) / name~uniform(a,b)"
        )
    if ":" in rest:
        parts = rest.split(":")
        if len(parts) != 3:
            raise ScenarioError(f"--vary '{spec}': a range is start:stop:num")
        start, stop = _number(parts[0], spec), _number(parts[1], spec)
        try:
            num = int(parts[2])
        except ValueError:
            raise ScenarioError(f"--vary '{spec}': num must be an integer >= 1") from None
        if num < 1:
            raise ScenarioError(f"--vary '{spec}': num must be an integer >= 1")
        return Axis(name.strip(), tuple(float(v) for v in np.linspace(start, stop, num)))
    return Axis(name.strip(), tuple(v.strip() for v in rest.split(",")))


def check_count(n: int) -> None:
    """Refuse a campaign of more than :data:`MAX_CAMPAIGN_POINTS` points, before any is made."""
    if n > MAX_CAMPAIGN_POINTS:
        raise ScenarioError(
            f"the campaign would have {n:,} points, more than the limit of "
            f"{MAX_CAMPAIGN_POINTS:,}: use fewer values, --samples or --seeds "
            f"(or split it into several campaigns)"
        )


def combinations(specs: list[Axis | Draw], samples: int, seed: int) -> list[dict[str, Any]]:
    """Every grid combination times every joint draw (``samples`` of them when there are
    draws): the settings of each point, in a fixed order."""
    axes = [s for s in specs if isinstance(s, Axis)]
    draws = [s for s in specs if isinstance(s, Draw)]
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ScenarioError(f"--vary names a setting twice: {sorted(names)}")
    if draws and samples < 1:
        raise ScenarioError("a random draw (name~...) needs --samples N with N >= 1")
    if not draws and samples > 1:
        raise ScenarioError(
            "--samples needs at least one random draw (name~normal(mu,sd) or name~uniform(a,b))"
        )
    check_count(math.prod(len(ax.values) for ax in axes) * (samples if draws else 1))
    rng = np.random.default_rng(seed)
    drawn = (
        [
            dict(zip([d.name for d in draws], values))
            for values in zip(*(d.sample(rng, samples).tolist() for d in draws))
        ]
        if draws
        else [{}]
    )
    grid: list[dict[str, Any]] = [{}]
    for ax in axes:
        grid = [dict(g, **{ax.name: v}) for g in grid for v in ax.values]
    return [dict(g, **d) for g in grid for d in drawn]
