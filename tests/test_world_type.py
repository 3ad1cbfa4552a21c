"""Every run's World has one numba type, `world.WORLD_T`, which a sampler's entry takes
the run's world by (`world.sampler_args`): a field added to `World` without it, or a
space that packs an array of another type, would have the sampler read the wrong memory."""

import numpy as np
from numba import njit

import ncrrt
from ncrrt._kernels.link import MOVES
from ncrrt._kernels.run import RUN_T, entry_kernel
from ncrrt._kernels.world import WORLD_T, X_LEN, world_from_ctx


@njit
def _kind_of(c):
    return world_from_ctx(c).kind


def test_world_from_the_context_has_the_run_world_type():
    _kind_of(np.zeros(X_LEN, dtype=np.int64))
    (sig,) = _kind_of.overloads
    typemap = _kind_of.overloads[sig].type_annotation.typemap
    rebuilt = {t for t in typemap.values() if str(t).startswith("World(")}
    assert rebuilt == {WORLD_T}


def test_every_space_kind_packs_the_one_world_type(demo):
    arm = ncrrt.load_scenario("arm-slot-2")
    foot = ncrrt.load_scenario("piano-door")

    @njit(cache=False)
    def free(q):
        return q[0] < 0.4 or q[0] > 0.6

    box = ncrrt.BoxSpace([0, 0], [1, 1], free)
    for space, s, g in (
        (demo, (60, 250), (440, 250)),
        (arm.map, arm.start, arm.goal),
        (foot.map, foot.start, foot.goal),
        (box, (0.1, 0.5), (0.9, 0.5)),
    ):
        r = ncrrt.plan(space, s, g, planner="rrt-basic", seed=0, max_iterations=5)
        assert r.iterations >= 0
    assert RUN_T.types[RUN_T.fields.index("world")] == WORLD_T
    # every kind passed the entry the same argument types (an array of another type
    # would be written into the records as if it were the declared one), and every
    # move was compiled for the one run type
    assert len(entry_kernel.signatures) == 1, entry_kernel.signatures
    assert {key[1] for key in MOVES._made} == {RUN_T}
