"""pytest on YADE's Python: one YADE per test session, the scene reset before each test."""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "py"))

import yade  # noqa: E402  (needs PYTHONPATH with YADE's py directory, set by CTest)
from yade import O  # noqa: E402


@pytest.fixture(autouse=True)
def fresh_scene():
    O.reset()
    yield
    O.reset()
