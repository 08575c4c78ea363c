"""Syntheses that take more than a second, cached on disk by a hash of their inputs.

A result is a JSON document (gains, attained levels, the poles that certify it, solver and
status) stored as ``<name>_<sha256 of the inputs>.json`` in the per-user cache
(``$XDG_CACHE_HOME/obs_mujoco/synthesis``). A result computed once and committed under
``assets/synthesis/`` seeds the cache of a fresh checkout (so the default test suite does not
solve for minutes); every result read is verified again by the caller's ``verify`` before use,
and the slow tests recompute the shipped ones from scratch.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..plants.mujoco_plant import ASSETS

SHIPPED = ASSETS.parent / "synthesis"


def cache_dir() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "obs_mujoco" / "synthesis"


def _plain(x: Any) -> Any:
    if isinstance(x, np.ndarray) and np.iscomplexobj(x):
        return {"real": x.real.tolist(), "imag": x.imag.tolist()}
    if isinstance(x, np.ndarray):
        return {"array": x.tolist(), "dtype": str(x.dtype)}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    return x


def _restore(x: Any) -> Any:
    if isinstance(x, dict) and "array" in x:
        return np.array(x["array"], dtype=x["dtype"])
    if isinstance(x, dict) and "real" in x:
        return np.array(x["real"]) + 1j * np.array(x["imag"])
    if isinstance(x, dict):
        return {k: _restore(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_restore(v) for v in x]
    return x


def key(name: str, inputs: dict[str, Any]) -> str:
    text = json.dumps(_plain(inputs), sort_keys=True)
    return f"{name}_{hashlib.sha256(text.encode()).hexdigest()[:20]}"


def cached(name: str, inputs: dict[str, Any], compute: Callable[[], dict[str, Any]],
           verify: Callable[[dict[str, Any]], bool]) -> dict[str, Any]:
    """The result of ``compute()`` for these inputs: from the cache (or the shipped seed) when
    present and verified, else computed and stored."""
    k = key(name, inputs)
    for folder in (cache_dir(), SHIPPED):
        path = folder / f"{k}.json"
        if path.is_file():
            try:
                result = _restore(json.loads(path.read_text()))
            except ValueError:
                continue
            if verify(result):
                return result
    result = compute()
    path = cache_dir() / f"{k}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    tmp.write_text(json.dumps(_plain(result)))
    tmp.replace(path)
    return result
