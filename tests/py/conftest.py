"""pytest on YADE's Python: one YADE per test session, the scene reset before each test.
Test files that need no YADE (plain Python on run folders) also run under a plain python3."""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "py"))

try:
    import yade  # noqa: E402,F401  (needs PYTHONPATH with YADE's py directory, set by CTest)
    from yade import O  # noqa: E402
except ImportError:   # plain python3: only the files that do not import YADE can run
    O = None
if O is not None and os.environ.get("GEOGRID_WITHOUT_YADE"):
    raise RuntimeError("GEOGRID_WITHOUT_YADE is set but YADE is importable: expected a python3 without YADE on its path")


@pytest.fixture(autouse=True)
def fresh_scene():
    if O is not None:
        O.reset()
    yield
    if O is not None:
        O.reset()
