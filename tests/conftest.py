import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("RERUN_ANALYTICS", "0")

import re

import pytest

_CHAPTER = re.compile(r"(ch\d\d)")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Keep a chapter's tests and its ledger on one xdist worker (``--dist loadgroup``), so the
    runs they share are simulated once (``shared.shared_run`` caches per process)."""
    for item in items:
        name = item.path.name
        if name.startswith("test_ch") or name == "test_ledgers.py":
            found = _CHAPTER.search(name if name.startswith("test_ch") else item.name)
            if found:
                item.add_marker(pytest.mark.xdist_group(found.group(1)))
