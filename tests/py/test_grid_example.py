"""examples/grid_in_your_scene.py, the recipe for a geogrid in a scene of one's own, run on a
small sheet for a short while (the whole run to rest takes minutes: see docs/method.md): the
recipe builds a bonded sheet in one piece, the sheet holds the ball and keeps every bond."""
import os
import runpy
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLE = os.path.join(HERE, "..", "..", "examples", "grid_in_your_scene.py")


def _run(*args):
    saved = sys.argv
    sys.argv = [EXAMPLE, *args]
    try:
        # not as "__main__": run so, YADE's engine labels fail ("'dict' object has no
        # attribute 'collider'": it sets them on the builtins of the module __main__)
        return runpy.run_path(EXAMPLE, run_name="grid_in_your_scene")
    finally:
        sys.argv = saved


def test_the_sheet_holds_the_ball_and_keeps_its_bonds():
    g = _run("BG1", "100", "45", "10000")
    O, ball = g["O"], g["ball"]
    assert g["steps"] == 10000 and not g["at_rest"]
    assert g["n_bonds"] > 3 * len(g["gb"].ids) // 2 and g["bonds"].count_bonds() == g["n_bonds"]
    # the force of the sheet on the ball: a ball the sheet did not hold would get none (its
    # fall is all it would do); after 10,000 steps of the damped approach to rest the sheet
    # carries part of the weight, at least a tenth of it
    up = g["vertical_contact_force"]({ball})
    touching = sum(1 for I in O.bodies[ball].intrs() if I.isReal)
    weight = O.bodies[ball].state.mass * g["G"]
    assert touching >= 3 and up > 0.1 * weight
    assert g["sag"] > 0 and g["drop"] > 0


def test_bad_arguments_are_refused_before_any_step():
    with pytest.raises(ValueError, match="XX"):
        _run("XX")
    with pytest.raises(SystemExit, match="ball diameter 30.0 mm is invalid"):
        _run("BG1", "150", "30")
    with pytest.raises(SystemExit, match="side 60.0 mm is invalid"):
        _run("BG1", "60")
    with pytest.raises(SystemExit, match="MAX_STEPS 10 is invalid"):
        _run("BG1", "150", "60", "10")
