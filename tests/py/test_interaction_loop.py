"""PrefetchingInteractionLoop against YADE's InteractionLoop on the same scenes: every body's
state and every contact force equal to the last bit at every compared step (prefetching is
only a hint to the processor: the functors are called for the same interactions in the
same order), on a clump sample settling and then sheared, on a bonded grid under an impact,
and on the steps it leaves to InteractionLoop's own pass. The runs are on one thread, where
the order of the force sums is fixed (with more, OpenMP's guided schedule deals the
interactions out to the threads differently from one step to the next, in either loop)."""
import pytest
from yade import O
from yade.wrapper import InteractionLoop, PrefetchingInteractionLoop, SumIntrForcesCb

from helpers import clump_sample, compare_runs, loaded_grid
from yade_geogrid.scene import bonds


def the_loop():
    return bonds.engines_of("InteractionLoop")[0]


def test_the_package_engine_lists_use_it():
    assert [type(e) for e in bonds.engines() if isinstance(e, InteractionLoop)] == [PrefetchingInteractionLoop]


def test_a_settling_then_sheared_clump_sample_gets_the_forces_of_interaction_loop():
    # 15,000 steps damped under 10 g (in the build, compared at its end), then 5,000 sheared
    contacts = compare_runs((InteractionLoop, PrefetchingInteractionLoop),
                            lambda cls: clump_sample(settle_steps=15000, loop=cls), 5000, 250)
    loop = the_loop()
    assert type(loop) is PrefetchingInteractionLoop and loop.fastSteps == 15000 + 5000
    assert min(contacts) > 10   # contacts in play at every compared step


def test_a_bonded_grid_under_an_impact_gets_the_forces_of_interaction_loop():
    def build(cls):
        loaded_grid()
        bonds.replace_interaction_loop(cls)
    contacts = compare_runs((InteractionLoop, PrefetchingInteractionLoop), build, 6000, 500)
    assert the_loop().fastSteps == 6000
    assert min(contacts) == 2 * 16 * 15 and max(contacts) > 2 * 16 * 15   # the bonds, then the ball's contacts too


@pytest.mark.parametrize("setting", ["callbacks", "loopOnSortedInteractions"])
def test_steps_it_does_not_cover_are_interaction_loops_own(setting):
    def build(cls):
        clump_sample(settle_steps=1000, loop=cls)
        loop = the_loop()
        if setting == "callbacks":
            loop.callbacks = [SumIntrForcesCb()]
        else:
            loop.loopOnSortedInteractions = True
    compare_runs((InteractionLoop, PrefetchingInteractionLoop), build, 1000, 250)
    assert the_loop().fastSteps == 1000   # the settling's steps only


def test_replacing_the_loop_keeps_its_functors_and_settings():
    clump_sample(settle_steps=10)
    old = the_loop()
    old.loopOnSortedInteractions = True
    functors = [f.label for d in (old.geomDispatcher, old.physDispatcher, old.lawDispatcher) for f in d.functors]
    new = bonds.replace_interaction_loop("InteractionLoop")
    assert type(new) is InteractionLoop and new.loopOnSortedInteractions
    assert [f.label for d in (new.geomDispatcher, new.physDispatcher, new.lawDispatcher) for f in d.functors] == functors
    assert bonds.labelled("ig2ss") is new.geomDispatcher.functors[0]
    O.run(10, True)   # and the scene steps with it
