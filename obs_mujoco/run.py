"""The result of one simulation: named arrays on a common time axis, saved as npz + json."""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import ObsMujocoError, OutputError

if TYPE_CHECKING:
    import pandas as pd

GROUPS = ("state", "y", "u", "r", "w", "signals")

#: the note run.json gives a number it writes as null, unless the metrics say why
NOT_A_NUMBER = "null: not a number (NaN or infinite) in this run"
#: the samples a saved series keeps by default (run.npz and run.rrd): at most this many
MAX_POINTS = 20_000


def kept_samples(n: int, max_points: int = MAX_POINTS) -> np.ndarray:
    """Indices a saved series of ``n`` samples keeps: every k-th with k the smallest stride that
    leaves at most ``max_points`` of them, and always the last sample (where a run ended or
    diverged)."""
    k = max(1, -(-n // max(1, max_points)))
    while -(-n // k) + ((n - 1) % k > 0) > max(2, max_points):
        k += 1
    idx = np.arange(0, n, k)
    return idx if n == 0 or idx[-1] == n - 1 else np.append(idx, n - 1)


@dataclass
class Run:
    """``arrays[group][name]`` has time as its first axis, aligned with ``t``.

    Groups: ``state`` (ground truth), ``y`` (what the controller read), ``u`` (the controller's
    command, held over the next period), ``r`` (reference value ``<name>`` and derivatives
    ``<name>_d1``, ...), ``w`` (disturbance at the sample), ``signals`` (controller and monitor
    internals). ``meta`` is the run.json header.
    """

    t: np.ndarray
    arrays: dict[str, dict[str, np.ndarray]]
    units: dict[str, dict[str, str]] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, path: str) -> np.ndarray:
        """``run["state/q1"]``."""
        group, _, name = path.partition("/")
        try:
            return self.arrays[group][name]
        except KeyError:
            names = [f"{g}/{n}" for g, a in self.arrays.items() for n in a]
            raise ObsMujocoError(f"run has no array '{path}'; it has {', '.join(names)}") from None

    def stack(self, group: str, names: list[str] | tuple[str, ...]) -> np.ndarray:
        """Columns ``names`` of ``group`` side by side, shape (len(t), len(names))."""
        return np.column_stack([self.arrays[group][n] for n in names])

    @property
    def time_unit(self) -> str:
        """The unit of the run's time axis (s unless the scenario's model says otherwise)."""
        return str(self.meta.get("time_unit", "s"))

    @property
    def diverged_at(self) -> float | None:
        """The time the run left its bound (None: it ran to the horizon)."""
        return self.meta.get("diverged_at")

    @property
    def metrics(self) -> dict[str, Any]:
        """The run's metrics (tracking per pair, input, the scenario's own), as in run.json."""
        return self.meta.get("metrics", {})

    def to_dataframe(self) -> pd.DataFrame:
        """Every array as a column ``group/name`` (a vector signal as ``group/name[i]``),
        indexed by time; the units are in ``DataFrame.attrs["units"]``."""
        import pandas as pd

        cols: dict[str, np.ndarray] = {}
        units: dict[str, str] = {}
        for g, arrs in self.arrays.items():
            for n, a in arrs.items():
                unit = self.units.get(g, {}).get(n, "")
                flat = a.reshape(len(a), -1)
                names = (
                    [f"{g}/{n}"] if a.ndim == 1 else [f"{g}/{n}[{i}]" for i in range(flat.shape[1])]
                )
                for name, col in zip(names, flat.T):
                    cols[name], units[name] = col, unit
        df = pd.DataFrame(cols, index=pd.Index(self.t, name="t"))
        df.attrs["units"] = units
        return df

    def samples(self, idx: np.ndarray) -> Run:
        """The run at the samples ``idx`` only (same metadata and units)."""
        arrays = {g: {n: a[idx] for n, a in arrs.items()} for g, arrs in self.arrays.items()}
        return Run(self.t[idx], arrays, self.units, self.meta)

    def save(self, out_dir: str | Path, max_points: int | None = None) -> Path:
        """Write ``run.npz`` (``t`` and ``group/name``) and ``run.json`` atomically. With
        ``max_points`` a longer run keeps the samples of :func:`kept_samples` only, and run.json
        says so under ``saved`` (its metrics are those of the whole run)."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        n = len(self.t)
        idx = kept_samples(n, max_points) if max_points else np.arange(n)
        kept = self if len(idx) == n else self.samples(idx)
        flat = {"t": kept.t}
        for g, arrs in kept.arrays.items():
            for name, a in arrs.items():
                flat[f"{g}/{name}"] = a
        tmp = out / ".run.npz.partial"
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **flat)  # type: ignore[arg-type]  # numpy's stub types **kwds as bool
        os.replace(tmp, out / "run.npz")
        header = dict(self.meta, units=self.units)
        if len(idx) < n:
            header["saved"] = {
                "samples": len(idx),
                "of": n,
                "every": int(idx[1] - idx[0]),
                "note": "every k-th sample and the last; metrics are those of all samples",
            }
        header, nulls = strict(header)
        notes = header.setdefault("metric_notes", {})
        for path in nulls:
            notes.setdefault(path.removeprefix("metrics."), NOT_A_NUMBER)
        tmp = out / ".run.json.partial"
        tmp.write_text(json.dumps(header, indent=2, default=_jsonable, allow_nan=False))
        os.replace(tmp, out / "run.json")
        return out

    @classmethod
    def load(cls, out_dir: str | Path) -> Run:
        out = Path(out_dir)
        for f in ("run.npz", "run.json"):
            if not (out / f).is_file():
                raise ObsMujocoError(f"no {f} in {out}")
        try:
            header = json.loads((out / "run.json").read_text())
        except (OSError, ValueError) as exc:
            raise OutputError(f"{out / 'run.json'}: unreadable run header ({exc})") from None
        units = header.pop("units", {})
        if isinstance(header.get("metrics"), dict):
            header["metrics"] = _nan_for_null(header["metrics"])
        arrays: dict[str, dict[str, np.ndarray]] = {g: {} for g in GROUPS}
        try:
            with np.load(out / "run.npz") as npz:
                t = npz["t"]
                for key in npz.files:
                    if key != "t":
                        g, _, n = key.partition("/")
                        arrays.setdefault(g, {})[n] = npz[key]
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
            raise OutputError(f"{out / 'run.npz'}: damaged run file ({exc})") from None
        return cls(t, arrays, units, header)


def strict(x: Any, where: str = "") -> tuple[Any, list[str]]:
    """``x`` with every non-finite float (NaN, inf) replaced by None, so that strict JSON
    parsers read run.json, and the dotted paths of those replaced."""
    if isinstance(x, np.ndarray):
        return strict(x.tolist(), where)
    if isinstance(x, dict):
        out, nulls = {}, []
        for k, v in x.items():
            out[k], sub = strict(v, f"{where}.{k}" if where else str(k))
            nulls += sub
        return out, nulls
    if isinstance(x, (list, tuple)):
        pairs = [strict(v, f"{where}[{i}]") for i, v in enumerate(x)]
        return [v for v, _ in pairs], [n for _, sub in pairs for n in sub]
    if isinstance(x, (float, np.floating)) and not np.isfinite(x):
        return None, [where]
    return x, []


def _nan_for_null(x: Any) -> Any:
    """Metrics read back from run.json: a null is the NaN it was written for."""
    if isinstance(x, dict):
        return {k: _nan_for_null(v) for k, v in x.items()}
    return float("nan") if x is None else x


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")
