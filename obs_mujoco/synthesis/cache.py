"""Syntheses that take more than a second, cached on disk by a hash of their inputs.

A result (gains, attained levels, the poles that certify it, solver and status) is stored as
``<name>_<sha256 of the inputs>.json`` in the per-user cache
(``$XDG_CACHE_HOME/obs_mujoco/synthesis``): a JSON document ``{"key", "sha256", "result"}`` whose
``sha256`` is the hash of the result's canonical JSON. A result computed once and committed under
``assets/synthesis/`` seeds the cache of a fresh checkout (so the default test suite does not
solve for minutes). A stored result is used only when its key is the file's, its hash matches,
every number in it is finite and the caller's ``verify`` accepts it; any other outcome (a
damaged or truncated file, JSON of another shape, a changed number, a ``verify`` that raises)
is a damaged entry: the result is recomputed and the user's entry replaced. The slow tests
recompute the shipped results from scratch.

The inputs a key hashes must be the same on every machine: pass the problem's definition (the
parameters it is built from, see :func:`definition`) rather than matrices computed from it with
floating-point kernels that differ between processors.
"""

from __future__ import annotations

import hashlib
import json
import os
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..plants.mujoco_plant import ASSETS

SHIPPED = ASSETS.parent / "synthesis"
#: significant digits of a float in a problem's definition (:func:`definition`)
DEFINITION_DIGITS = 10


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


def definition(x: Any, digits: int = DEFINITION_DIGITS) -> Any:
    """A problem's definition as key inputs: every float (in arrays too) written with ``digits``
    significant digits, so that parameters built by arithmetic key alike on every machine."""
    if isinstance(x, np.ndarray):
        return [definition(v, digits) for v in x.tolist()] if x.ndim else definition(x.item())
    if isinstance(x, (list, tuple)):
        return [definition(v, digits) for v in x]
    if isinstance(x, dict):
        return {str(k): definition(v, digits) for k, v in x.items()}
    if isinstance(x, (float, np.floating)):
        return f"{float(x) + 0.0:.{digits}g}"  # -0.0 as 0
    return x.item() if isinstance(x, np.generic) else x


def content_hash(plain: Any) -> str:
    """SHA-256 of a stored result's canonical JSON."""
    return hashlib.sha256(json.dumps(plain, sort_keys=True).encode()).hexdigest()


def document(k: str, result: dict[str, Any]) -> dict[str, Any]:
    """What a cache file holds for ``result`` under key ``k``."""
    plain = _plain(result)
    return {"key": k, "sha256": content_hash(plain), "result": plain}


def _finite(x: Any) -> bool:
    if isinstance(x, np.ndarray):
        return not np.issubdtype(x.dtype, np.number) or bool(np.isfinite(x).all())
    if isinstance(x, dict):
        return all(_finite(v) for v in x.values())
    if isinstance(x, list):
        return all(_finite(v) for v in x)
    return not isinstance(x, float) or np.isfinite(x)


def _load(path: Path, k: str, verify: Callable[[dict[str, Any]], bool]) -> dict[str, Any] | None:
    """The verified result stored at ``path`` (None: missing or damaged in any way)."""
    try:
        doc = json.loads(path.read_text())
        if not (
            isinstance(doc, dict)
            and doc.get("key") == k
            and doc.get("sha256") == content_hash(doc.get("result"))
        ):
            return None
        result = _restore(doc["result"])
        return result if isinstance(result, dict) and _finite(result) and verify(result) else None
    except FileNotFoundError:
        return None
    except Exception:
        return None


def store(path: Path, k: str, result: dict[str, Any]) -> None:
    """Write ``result`` under key ``k`` atomically (a name unique to this process first)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{uuid.uuid4().hex[:8]}.partial")
    try:
        tmp.write_text(json.dumps(document(k, result)))
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def cached(
    name: str,
    inputs: dict[str, Any],
    compute: Callable[[], dict[str, Any]],
    verify: Callable[[dict[str, Any]], bool],
) -> dict[str, Any]:
    """The result of ``compute()`` for these inputs: from the cache (or the shipped seed) when
    present, intact and verified, else computed and stored (replacing a damaged entry)."""
    k = key(name, inputs)
    mine = cache_dir() / f"{k}.json"
    result = _load(mine, k, verify)
    if result is not None:
        return result
    result = _load(SHIPPED / f"{k}.json", k, verify)
    if result is None:
        result = compute()
    elif not mine.exists():
        return result
    store(mine, k, result)  # a new or a damaged entry of the user's: replaced
    return result
